//! A closed hull surface from a grid of offsets: port-side points at stations (bow-wards) and
//! girth rows (keel to deck). The starboard side is the mirror image; a flat bottom strip joins
//! the keel rows, a flat deck strip the deck rows, and an end section with breadth gets a cap.
//! Points on the centreline (zero half-breadth) are shared by both sides, so pointed ends and
//! V keels close without slivers.

use crate::math::{Point3, Real};

use super::mesh::{HullMesh, MeshBuilder};

/// Port-side offsets: `points[i][j]` is station `i` (x increasing), girth row `j` (row 0 on
/// the keel or the bottom's edge, the last row at the deck edge), with y >= 0.
#[derive(Clone, Debug)]
pub struct Offsets {
    /// The grid, every station with the same number of rows.
    pub points: Vec<Vec<Point3>>,
}

impl Offsets {
    /// The closed, outward-oriented mesh.
    pub fn to_mesh(&self) -> HullMesh {
        let p = &self.points;
        let stations = p.len();
        let rows = p[0].len();
        let top = rows - 1;
        let s = |q: Point3| Point3::new(q.x, -q.y, q.z);
        let mut m = MeshBuilder::new();
        for i in 0..stations - 1 {
            for j in 0..top {
                // Port side faces +y, starboard -y.
                m.quad(p[i][j], p[i][j + 1], p[i + 1][j + 1], p[i + 1][j]);
                m.quad(
                    s(p[i][j]),
                    s(p[i + 1][j]),
                    s(p[i + 1][j + 1]),
                    s(p[i][j + 1]),
                );
            }
            m.quad(p[i][0], p[i + 1][0], s(p[i + 1][0]), s(p[i][0]));
            m.quad(p[i][top], s(p[i][top]), s(p[i + 1][top]), p[i + 1][top]);
        }
        for (i, outward_forward) in [(0, false), (stations - 1, true)] {
            let ring = &p[i];
            if ring.iter().all(|q| q.y == 0.0) {
                continue;
            }
            let n = ring.len() as Real;
            let c = Point3::new(
                ring.iter().map(|q| q.x).sum::<Real>() / n,
                0.0,
                ring.iter().map(|q| q.z).sum::<Real>() / n,
            );
            let mut tri = |a: Point3, b: Point3, d: Point3| {
                if outward_forward {
                    m.triangle(a, d, b);
                } else {
                    m.triangle(a, b, d);
                }
            };
            for j in 0..top {
                tri(c, ring[j + 1], ring[j]);
                tri(c, s(ring[j]), s(ring[j + 1]));
            }
            tri(c, ring[0], s(ring[0]));
            tri(c, s(ring[top]), ring[top]);
        }
        m.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_from_offsets_is_closed_with_the_box_volume() {
        // A 2 x 1 x 0.5 box: two stations, three rows (z = 0, 0.2, 0.5), half-breadth 0.5.
        let station = |x: Real| {
            [0.0, 0.2, 0.5]
                .iter()
                .map(|&z| Point3::new(x, 0.5, z))
                .collect()
        };
        let mesh = Offsets {
            points: vec![station(0.0), station(2.0)],
        }
        .to_mesh();
        mesh.check("box").unwrap();
        assert!((mesh.signed_volume() - 1.0).abs() < 1e-12);
        assert!((mesh.area() - 2.0 * (2.0 + 1.0 + 0.5)).abs() < 1e-12);
    }
}
