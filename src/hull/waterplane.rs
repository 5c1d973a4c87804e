//! The hull cut by a horizontal plane: its outline as 2-D segments, and whether a point of the
//! plane lies inside it (for the flows that must tell the hull from the water on their grid).

use super::HullMesh;
use crate::math::{Point2, Real};

/// The section of a closed hull mesh by the plane z = const (body frame): the segments where
/// its triangles cross the plane.
#[derive(Clone, Debug, PartialEq)]
pub struct WaterplaneSection {
    /// The outline's segments, (x, y) in m.
    segments: Vec<[Point2; 2]>,
}

impl WaterplaneSection {
    /// The section of `mesh` at height `z_m` above its baseline.
    pub fn new(mesh: &HullMesh, z_m: Real) -> Self {
        let mut segments = Vec::new();
        for t in 0..mesh.triangles.len() {
            let c = mesh.corners(t);
            // Where each edge crosses the plane (a vertex on it counts as above).
            let mut ends = Vec::with_capacity(2);
            for (a, b) in [(c[0], c[1]), (c[1], c[2]), (c[2], c[0])] {
                let (da, db) = (a.z - z_m, b.z - z_m);
                if (da >= 0.0) != (db >= 0.0) {
                    let s = da / (da - db);
                    ends.push(Point2::new(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)));
                }
            }
            if let [p, q] = ends[..] {
                segments.push([p, q]);
            }
        }
        WaterplaneSection { segments }
    }

    /// Whether (x, y) lies inside the section: a ray from it along +x crosses the outline an
    /// odd number of times (each segment counted half-open in y, so a ray through a shared
    /// end counts once).
    pub fn contains(&self, x: Real, y: Real) -> bool {
        let mut inside = false;
        for [p, q] in &self.segments {
            if (p.y > y) != (q.y > y) {
                let x_at = p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x);
                if x_at > x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Whether the plane cuts the hull at all.
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hull::MeshBuilder;
    use crate::math::Point3;

    /// A closed box [0, 2] x [-0.5, 0.5] x [0, 1], faces outward.
    fn box_mesh() -> HullMesh {
        let mut b = MeshBuilder::new();
        let p = |x: Real, y: Real, z: Real| Point3::new(x, y, z);
        let (x0, x1, y0, y1, z0, z1) = (0.0, 2.0, -0.5, 0.5, 0.0, 1.0);
        b.quad(p(x0, y0, z0), p(x0, y1, z0), p(x1, y1, z0), p(x1, y0, z0));
        b.quad(p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1));
        b.quad(p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1));
        b.quad(p(x0, y1, z0), p(x0, y1, z1), p(x1, y1, z1), p(x1, y1, z0));
        b.quad(p(x0, y0, z0), p(x0, y0, z1), p(x0, y1, z1), p(x0, y1, z0));
        b.quad(p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1), p(x1, y0, z1));
        b.finish()
    }

    #[test]
    fn a_box_section_holds_its_inside_and_not_its_outside() {
        let s = WaterplaneSection::new(&box_mesh(), 0.4);
        assert!(!s.is_empty());
        for (x, y) in [(1.0, 0.0), (0.01, 0.49), (1.99, -0.49), (0.5, 0.0)] {
            assert!(s.contains(x, y), "({x}, {y}) is inside");
        }
        for (x, y) in [
            (-0.01, 0.0),
            (2.01, 0.0),
            (1.0, 0.51),
            (1.0, -0.51),
            (3.0, 3.0),
        ] {
            assert!(!s.contains(x, y), "({x}, {y}) is outside");
        }
        // Above the box there is no section.
        assert!(WaterplaneSection::new(&box_mesh(), 1.5).is_empty());
    }
}
