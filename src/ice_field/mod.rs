//! The pack-ice field generator (paper §3.2), and what it reports (paper Tab. 3).
//!
//! The paper's four steps, and what packice adds to meet every target count:
//! 1. **Generation area**: an axis-aligned rectangle, centred on the tank centreline.
//! 2. **Generation points**: a square lattice of spacing `lattice_spacing_m` over the area.
//! 3. **Counts per class** from the probabilities and the target concentration
//!    ([`target_counts`]), generated larger floes first.
//! 4. **Search and generate**: each floe gets one yaw drawn uniformly in [0, pi) and is tried at
//!    randomly drawn generation points; a try is rejected when the floe would leave the area or
//!    overlap a floe already placed (exact separating-axis test). packice adds: a floe that finds
//!    no free point goes to its least-overlapping try, and the overlaps are then removed by
//!    pushing the floes concerned apart along their minimum translation vectors (yaw kept, so the
//!    yaw distribution stays uniform), until no two floes overlap.
//!
//! **Above what random placement reaches** (about 70-72 % with the paper's classes), the
//! random stage's relaxation stalls (or is not tried: more than 30 % of the floes found no
//! free point, and such relaxations never came free) and packice builds
//! the field in **ordered domains** instead (`domains.rs`): every floe still draws one yaw
//! uniform in [0, pi) (so the set of yaws is a uniform sample as before), but where it goes is
//! chosen so that floes of nearly the same yaw (modulo pi/2) lie side by side. The area is cut
//! into an nx x ny grid of equal cells; the floes, sorted by yaw modulo pi/2, are cut into as
//! many groups, each with the ice of one cell; each group fills a cell (in a seeded random
//! order) in rows along its mean orientation, each row drawn from one height of floe in
//! proportion to the ice of that height still to place (so that sizes mix over the cell), each
//! floe slid along its row up to its exact separation from the floes before it; what a cell
//! cannot hold is placed in the field's gaps by the random stage's search. Of the grids tried,
//! the one whose every cell fits the largest even extra spacing is kept, and each cell spreads
//! its spare room as that spacing. With the paper's classes on the paper's field this reaches
//! about 91 % (docs/generator.md gives the measured ceiling).
//!
//! Why not compaction of a random field: packice measured it before choosing. Growing every
//! floe from a shrunk random field (all sides scaled, overlaps removed after each growth step
//! by minimising the overlap energy with FIRE, translations only) jams at 74-76 % with the
//! paper's classes and uniform yaws, whatever the number of iterations or the start; letting
//! the floes turn under the same energy gave 75 %, and even all floes aligned to within 2-5 deg
//! jammed at 77 %: random packings of rectangles jam there, and only ordered rows go beyond.
//! The price is a field of visible domains with rows; the counts, the yaws' distribution, the
//! area and the gap are exactly those asked.
//!
//! When even that falls short, the generator stops with [`GenerationShortfall`], naming each
//! class's count and the concentration of the best field without overlap it built.

mod counts;
mod domains;
mod field;
mod free_room;
mod packing;
mod report;

pub use counts::{CountPlan, FloeClass, target_counts};
pub use field::{FieldSpec, GeneratedFloe, IceField};
pub use packing::generate;
pub use report::{ClassReport, DomainReport, GenerationReport, GenerationShortfall};
