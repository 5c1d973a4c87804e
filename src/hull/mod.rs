//! The ship's hull as a closed triangle mesh: a parametric full-form hull built from the main
//! particulars, or a user's STL; checks, STL input and output, and the parry `TriMesh`.
//!
//! Body frame: x forward from the aft perpendicular (AP, x = 0; FP at x = Lpp), y to port
//! (centreline y = 0), z up from the keel (baseline z = 0).

mod mesh;
mod offsets;
mod parametric;
pub mod stl;
pub mod submerged;
pub mod waterplane;

pub use mesh::{DEGENERATE_AREA_FRACTION, HullMesh, MeshBuilder};
pub use offsets::Offsets;
pub use parametric::{BulkerHull, ParametricHull};

use std::path::{Path, PathBuf};

use crate::math::Real;

/// What can be wrong with a hull.
#[derive(Debug, thiserror::Error)]
pub enum HullError {
    /// The mesh is not a closed, consistently oriented, non-degenerate surface.
    #[error("{origin}: {what}{}", if example.is_empty() { String::new() } else { format!("; {example}") })]
    Defect {
        /// The file or generator.
        origin: String,
        /// What is wrong, with counts.
        what: String,
        /// Where, with coordinates.
        example: String,
    },
    /// An STL file that cannot be read.
    #[error("STL file `{}`: {message}", path.display())]
    Stl {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        message: String,
    },
    /// The parametric hull cannot reach the requested form.
    #[error("parametric hull: {0}")]
    Form(String),
    /// parry refused the mesh.
    #[error("building the contact mesh: {0}")]
    TriMesh(String),
}

/// A hull ready for use: its mesh and the particulars its coefficients refer to.
#[derive(Clone, Debug)]
pub struct ShipHull {
    /// The closed mesh in the body frame.
    pub mesh: HullMesh,
    /// Length between perpendiculars, m (for an STL: its waterline length at the design draft).
    pub lpp_m: Real,
    /// Moulded breadth, m (for an STL: its waterline breadth at the design draft).
    pub beam_m: Real,
    /// Design draft, m.
    pub draft_m: Real,
    /// Moulded depth, m (for an STL: its height).
    pub depth_m: Real,
    /// Where it came from.
    pub origin: String,
    /// The parametric description, for a parametric hull.
    pub parametric: Option<ParametricHull>,
}

impl ShipHull {
    /// Builds the parametric hull `spec` describes.
    pub fn parametric(spec: ParametricHull) -> Result<Self, HullError> {
        let hull = BulkerHull::build(&spec)?;
        Ok(ShipHull {
            mesh: hull.mesh,
            lpp_m: spec.lpp_m,
            beam_m: spec.beam_m,
            draft_m: spec.draft_m,
            depth_m: spec.depth_m,
            origin: "parametric hull".to_owned(),
            parametric: Some(spec),
        })
    }

    /// Reads and checks the STL hull at `path`, floating at `draft_m` (m above its lowest
    /// point): its length and breadth are its waterline's there.
    pub fn from_stl(path: &Path, draft_m: Real) -> Result<Self, HullError> {
        let mesh = stl::read(path)?;
        let (lo, hi) = mesh.bounds();
        let wl = submerged::waterline_extent(&mesh, draft_m);
        Ok(ShipHull {
            mesh,
            lpp_m: wl.0,
            beam_m: wl.1,
            draft_m,
            depth_m: hi.z - lo.z,
            origin: path.display().to_string(),
            parametric: None,
        })
    }
}
