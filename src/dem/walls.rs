//! Flat walls: half-spaces whose boundary planes push spheres back inside.

use crate::math::{Point3, Real, Vector3};

/// A plane wall; the inside is where (x - point) . normal > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// A point of the plane, m.
    pub point: Point3,
    /// Unit normal pointing inside.
    pub normal: Vector3,
}

impl Wall {
    /// Signed distance of `x` from the plane, positive inside, m.
    #[inline]
    pub fn distance(&self, x: &Vector3) -> Real {
        (x - self.point.coords).dot(&self.normal)
    }

    /// The floor and four side walls of an open-topped box (no roof), as in the peer
    /// benchmark's data files.
    pub fn open_box(lo: Point3, hi: Point3) -> Vec<Wall> {
        vec![
            Wall {
                point: lo,
                normal: Vector3::z(),
            },
            Wall {
                point: lo,
                normal: Vector3::x(),
            },
            Wall {
                point: hi,
                normal: -Vector3::x(),
            },
            Wall {
                point: lo,
                normal: Vector3::y(),
            },
            Wall {
                point: hi,
                normal: -Vector3::y(),
            },
        ]
    }
}

/// Most walls a sphere system may have (the tangential history of each sphere against each
/// wall is stored inline).
pub const MAX_WALLS: usize = 6;
