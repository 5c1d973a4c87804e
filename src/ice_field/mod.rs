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
//!    yaw distribution stays uniform), until no two floes overlap. If that stalls, the
//!    generator stops with [`GenerationShortfall`], naming each class's count.

mod counts;
mod packing;
mod report;

pub use counts::{CountPlan, FloeClass, target_counts};
pub use packing::{FieldSpec, GeneratedFloe, IceField, generate};
pub use report::{ClassReport, GenerationReport, GenerationShortfall};
