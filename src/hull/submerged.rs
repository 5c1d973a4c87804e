//! The part of a closed hull mesh below a plane: its volume, moments, wetted and waterplane
//! areas and extent, exact for the triangulated surface (see [`crate::hydrostatics`] for the
//! method). The hull's construction needs the displaced volume and the waterline's extent,
//! and the hydrostatics build on the same integrals: they live here, beside the mesh, so
//! that `hull` does not import `hydrostatics` (which imports `hull`).

use super::HullMesh;
use crate::math::{Point3, Real, Vector3};

/// The waterplane as a frame: origin on the plane, z' along its upward normal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaneFrame {
    pub(crate) origin: Point3,
    pub(crate) ex: Vector3,
    pub(crate) ez: Vector3,
}

impl PlaneFrame {
    pub(crate) fn new(x_ref: Real, draft: Real, trim: Real) -> Self {
        let (s, c) = trim.sin_cos();
        PlaneFrame {
            origin: Point3::new(x_ref, 0.0, draft),
            ex: Vector3::new(c, 0.0, s),
            ez: Vector3::new(-s, 0.0, c),
        }
    }

    pub(crate) fn plane_coords(&self, p: &Point3) -> Point3 {
        let d = p - self.origin;
        Point3::new(d.dot(&self.ex), d.y, d.dot(&self.ez))
    }

    pub(crate) fn body_coords(&self, q: &Point3) -> Point3 {
        self.origin + self.ex * q.x + Vector3::y() * q.y + self.ez * q.z
    }
}

/// Integrals over the submerged part of the hull, in the plane frame.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Submerged {
    pub(crate) volume: Real,
    pub(crate) moment: Vector3,
    pub(crate) wetted_area: Real,
    pub(crate) cap_area: Real,
    pub(crate) cap_moment_x: Real,
    pub(crate) cap_xx: Real,
    pub(crate) cap_yy: Real,
    pub(crate) x_min: Real,
    pub(crate) x_max: Real,
    pub(crate) y_max: Real,
}

/// The most half-spaces a triangle is clipped to.
const MAX_SIDES: usize = 2;

/// Room for the corners of a triangle clipped to [`MAX_SIDES`] half-spaces. A clip keeps the
/// k corners inside and adds one per sign change around the polygon, at most 2 min(k, n - k):
/// a triangle gives at most 4 corners, a quadrilateral 6 (a convex one 5; rounding can make
/// a near-degenerate one alternate), so two sides need 6; one slot per corner of 3 per side.
const CAPACITY: usize = 3 + 3 * MAX_SIDES;

/// A polygon of at most [`CAPACITY`] corners, on the stack (the ship's body clips every
/// triangle of the hull every coupling interval).
#[derive(Clone, Copy)]
struct Polygon {
    corners: [Point3; CAPACITY],
    len: usize,
}

impl Polygon {
    fn triangle(corners: [Point3; 3]) -> Self {
        let mut p = Polygon {
            corners: [Point3::origin(); CAPACITY],
            len: 3,
        };
        p.corners[..3].copy_from_slice(&corners);
        p
    }

    fn as_slice(&self) -> &[Point3] {
        &self.corners[..self.len]
    }

    fn push(&mut self, p: Point3) {
        self.corners[self.len] = p;
        self.len += 1;
    }
}

/// Clips polygon `poly` to the half-space `side(p) <= 0`.
fn clip(poly: &Polygon, side: impl Fn(&Point3) -> Real) -> Polygon {
    let mut out = Polygon {
        corners: poly.corners,
        len: 0,
    };
    let corners = poly.as_slice();
    for i in 0..corners.len() {
        let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
        let (sa, sb) = (side(&a), side(&b));
        if sa <= 0.0 {
            out.push(a);
        }
        if (sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0) {
            out.push(a + (b - a) * (sa / (sa - sb)));
        }
    }
    out
}

/// Calls `f(a, b, c)` for the fan triangles of every triangle of `mesh` clipped, in the
/// coordinates `map`, to the half-spaces `sides(p) <= 0` (at most [`MAX_SIDES`]).
fn for_clipped_triangles(
    mesh: &HullMesh,
    map: impl Fn(&Point3) -> Point3,
    sides: &[&dyn Fn(&Point3) -> Real],
    mut f: impl FnMut(&Point3, &Point3, &Point3),
) {
    assert!(sides.len() <= MAX_SIDES, "at most {MAX_SIDES} half-spaces");
    for t in 0..mesh.triangles.len() {
        let mut poly = Polygon::triangle(mesh.corners(t).map(|p| map(&p)));
        for side in sides {
            if poly.len == 0 {
                break;
            }
            // Most triangles lie wholly on one side: kept or dropped as they are, without a
            // clip's copy (a clip of such a triangle gives the same corners).
            let (mut inside, mut outside) = (0, 0);
            for p in poly.as_slice() {
                let s = side(p);
                inside += usize::from(s <= 0.0);
                outside += usize::from(s > 0.0);
            }
            if inside == poly.len {
                continue;
            }
            if outside == poly.len {
                poly.len = 0;
                break;
            }
            poly = clip(&poly, side);
        }
        let corners = poly.as_slice();
        for k in 1..corners.len().saturating_sub(1) {
            f(&corners[0], &corners[k], &corners[k + 1]);
        }
    }
}

pub(crate) fn submerged(mesh: &HullMesh, frame: &PlaneFrame) -> Submerged {
    let mut s = Submerged {
        x_min: Real::INFINITY,
        x_max: Real::NEG_INFINITY,
        ..Default::default()
    };
    let below = |p: &Point3| p.z;
    for_clipped_triangles(
        mesh,
        |p| frame.plane_coords(p),
        &[&below],
        |a, b, c| {
            let n = 0.5 * (b - a).cross(&(c - a));
            let mids = [
                Point3::from((a.coords + b.coords) * 0.5),
                Point3::from((b.coords + c.coords) * 0.5),
                Point3::from((c.coords + a.coords) * 0.5),
            ];
            let mean = |g: &dyn Fn(&Point3) -> Real| mids.iter().map(g).sum::<Real>() / 3.0;
            s.volume += n.z * mean(&|m| m.z);
            s.moment += n.z
                * Vector3::new(
                    mean(&|m| m.x * m.z),
                    mean(&|m| m.y * m.z),
                    mean(&|m| 0.5 * m.z * m.z),
                );
            s.wetted_area += n.norm();
            s.cap_area -= n.z;
            s.cap_moment_x -= n.z * mean(&|m| m.x);
            s.cap_xx -= n.z * mean(&|m| m.x * m.x);
            s.cap_yy -= n.z * mean(&|m| m.y * m.y);
            for p in [a, b, c] {
                s.x_min = s.x_min.min(p.x);
                s.x_max = s.x_max.max(p.x);
                s.y_max = s.y_max.max(p.y.abs());
            }
        },
    );
    s
}

/// Displaced volume at a level draft, m^3.
pub fn displaced_volume(mesh: &HullMesh, draft_m: Real) -> Real {
    submerged(mesh, &PlaneFrame::new(0.0, draft_m, 0.0)).volume
}

/// Length and breadth of the submerged body at a level draft, m.
pub fn waterline_extent(mesh: &HullMesh, draft_m: Real) -> (Real, Real) {
    let s = submerged(mesh, &PlaneFrame::new(0.0, draft_m, 0.0));
    ((s.x_max - s.x_min).max(0.0), 2.0 * s.y_max)
}

/// Area of the transverse section at `x` below a level waterline at `draft_m`, m^2.
pub fn section_area(mesh: &HullMesh, draft_m: Real, x: Real) -> Real {
    let below = |p: &Point3| p.z - draft_m;
    let aft = |p: &Point3| p.x - x;
    let mut area = 0.0;
    // The part aft of x is closed by the section (normal +x) and the waterplane (normal +z).
    for_clipped_triangles(
        mesh,
        |p| *p,
        &[&below, &aft],
        |a, b, c| {
            area -= 0.5 * (b - a).cross(&(c - a)).x;
        },
    );
    area
}
