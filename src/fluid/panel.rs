//! The steady double-body potential flow around a hull (Hess and Smith 1967): constant-strength
//! source panels on the hull below the waterline, mirrored in the calm free surface (z = 0),
//! with strengths solved so that no fluid crosses any panel: the mean normal velocity over each
//! panel (a 3-point Gauss rule) equals the body's. Imposing it at the centroids alone
//! converges much more slowly (a sphere's far field is 1.5 % off with 1280 panels, against
//! 0.25 %).
//!
//! The velocity induced at p by a uniform source density sigma on a flat triangle S is
//! (sigma / 4 pi) integral_S (p - q) / |p - q|^3 dA. Its part normal to S is
//! (sigma / 4 pi) Omega(p), Omega the solid angle S subtends at p (van Oosterom and Strackee
//! 1983), which tends to sigma / 2 on the surface; its part in the plane is, by the divergence
//! theorem, (sigma / 4 pi) sum over the edges of m_e ln((r_a + r_b + d) / (r_a + r_b - d)), m_e
//! the edge's outward normal in the plane, r_a, r_b the distances to its ends, d its length.
//! Both are exact, near the panel as well as far from it.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use crate::hull::HullMesh;
use crate::math::{Point3, Real, Vector3};

/// A flat triangular panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Panel {
    /// Corners, counter-clockwise seen from the fluid.
    pub corners: [Vector3; 3],
    /// Centroid.
    pub centroid: Vector3,
    /// Unit normal into the fluid.
    pub normal: Vector3,
    /// Area, m^2.
    pub area: Real,
    /// Each edge k (corner k to corner k + 1): its outward normal in the panel's plane and
    /// its length, m (constants of the induced velocity, taken once).
    edges: [(Vector3, Real); 3],
}

impl Panel {
    /// The panel of triangle a-b-c (counter-clockwise seen from the fluid).
    pub fn new(a: Vector3, b: Vector3, c: Vector3) -> Self {
        let n = (b - a).cross(&(c - a));
        let area = 0.5 * n.norm();
        let normal = n / (2.0 * area);
        let corners = [a, b, c];
        let edges = std::array::from_fn(|k| {
            let edge = corners[(k + 1) % 3] - corners[k];
            let d = edge.norm();
            (edge.cross(&normal) / d, d)
        });
        Panel {
            corners,
            centroid: (a + b + c) / 3.0,
            normal,
            area,
            edges,
        }
    }

    /// The corners relative to `p` and their distances from it.
    fn relative_corners(&self, p: &Vector3) -> ([Vector3; 3], [Real; 3]) {
        let r = [
            self.corners[0] - p,
            self.corners[1] - p,
            self.corners[2] - p,
        ];
        (r, [r[0].norm(), r[1].norm(), r[2].norm()])
    }

    /// The solid angle the panel subtends at `p` (van Oosterom and Strackee 1983), signed:
    /// positive on the normal's side.
    fn signed_solid_angle(r: &[Vector3; 3], len: &[Real; 3]) -> Real {
        let numerator = -r[0].dot(&r[1].cross(&r[2]));
        let denominator = len[0] * len[1] * len[2]
            + r[0].dot(&r[1]) * len[2]
            + r[0].dot(&r[2]) * len[1]
            + r[1].dot(&r[2]) * len[0];
        2.0 * numerator.atan2(denominator)
    }

    /// The solid angle the panel subtends at `p`, positive on the normal's (the fluid's)
    /// side, in steradians.
    pub fn solid_angle(&self, p: &Vector3) -> Real {
        let (r, len) = self.relative_corners(p);
        Panel::signed_solid_angle(&r, &len)
    }

    /// The 3-point Gauss rule's points inside the panel (each weighs a third of its area):
    /// exact for the mean of a quadratic over the triangle.
    pub fn gauss_points(&self) -> [Vector3; 3] {
        let [a, b, c] = self.corners;
        [
            (4.0 * a + b + c) / 6.0,
            (a + 4.0 * b + c) / 6.0,
            (a + b + 4.0 * c) / 6.0,
        ]
    }

    /// Velocity induced at `p` by a unit source density (1 m^3/s per m^2) on the panel.
    pub fn unit_source_velocity(&self, p: &Vector3) -> Vector3 {
        self.unit_source_velocity_and_solid_angle(p).0
    }

    /// [`Panel::unit_source_velocity`] at `p` and [`Panel::solid_angle`] there, from one
    /// evaluation.
    fn unit_source_velocity_and_solid_angle(&self, p: &Vector3) -> (Vector3, Real) {
        let four_pi = 4.0 * std::f64::consts::PI;
        let (r, len) = self.relative_corners(p);
        let omega = Panel::signed_solid_angle(&r, &len);
        let mut v = self.normal * omega;
        for (k, &(outward, d)) in self.edges.iter().enumerate() {
            let (ra, rb) = (len[k], len[(k + 1) % 3]);
            let sum = ra + rb;
            if sum - d > 1e-14 * sum {
                v += outward * ((sum + d) / (sum - d)).ln();
            }
        }
        (v / four_pi, omega)
    }
}

/// The wetted panels of `mesh` placed with its keel at z = -`draft_m` (body frame x, y kept),
/// that is, the triangles below z = 0 clipped at the waterline.
pub fn wetted_panels(mesh: &HullMesh, draft_m: Real) -> Vec<Panel> {
    let mut panels = Vec::new();
    for t in 0..mesh.triangles.len() {
        let c: Vec<Vector3> = mesh
            .corners(t)
            .iter()
            .map(|p| Vector3::new(p.x, p.y, p.z - draft_m))
            .collect();
        let mut poly = Vec::with_capacity(4);
        for i in 0..3 {
            let (a, b) = (c[i], c[(i + 1) % 3]);
            if a.z <= 0.0 {
                poly.push(a);
            }
            if (a.z < 0.0 && b.z > 0.0) || (a.z > 0.0 && b.z < 0.0) {
                poly.push(a + (b - a) * (a.z / (a.z - b.z)));
            }
        }
        for k in 1..poly.len().saturating_sub(1) {
            let p = Panel::new(poly[0], poly[k], poly[k + 1]);
            if p.area > 1e-14 {
                panels.push(p);
            }
        }
    }
    panels
}

/// Source panels solved for a body moving at unit speed along +x through still water
/// (equivalently, fixed in a stream of -1 m/s along x).
pub struct PanelSolution {
    /// The panels (below the mirror plane when mirrored).
    pub panels: Vec<Panel>,
    /// Source density of each panel for unit speed, m/s.
    pub sigma: Vec<Real>,
    /// Whether the mirror images in z = 0 are part of the body (double body).
    pub mirrored: bool,
    /// The panels' mirror images in z = 0 when mirrored (else none), taken once.
    images: Vec<Panel>,
}

/// Whether a total solid angle `omega` (steradians) subtended by a closed surface whose
/// normals point outwards is that at a point inside it (-4 pi; 0 outside).
fn encloses(omega: Real) -> bool {
    omega < -2.0 * std::f64::consts::PI
}

fn mirror(p: &Panel) -> Panel {
    let m = |v: &Vector3| Vector3::new(v.x, v.y, -v.z);
    // Reflection reverses the orientation: swap two corners.
    Panel::new(m(&p.corners[0]), m(&p.corners[2]), m(&p.corners[1]))
}

impl PanelSolution {
    /// Solves for the panels of a closed body (or the wetted half of a double body, with
    /// `mirrored`).
    pub fn solve(panels: Vec<Panel>, mirrored: bool) -> Self {
        let n = panels.len();
        let images: Vec<Panel> = if mirrored {
            panels.iter().map(mirror).collect()
        } else {
            Vec::new()
        };
        // NOTE: the condition is imposed on each panel's mean normal velocity (3-point
        // Gauss rule inside the panel) rather than at its centroid alone, so that the flux
        // through every panel vanishes to the rule's order.
        let rows: Vec<Vec<Real>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let normal = panels[i].normal;
                let points = panels[i].gauss_points();
                (0..n)
                    .map(|j| {
                        let mut v = if i == j {
                            // The limit on the fluid side: sigma/2 along the normal.
                            normal * 0.5
                        } else {
                            points
                                .iter()
                                .map(|p| panels[j].unit_source_velocity(p))
                                .sum::<Vector3>()
                                / 3.0
                        };
                        if mirrored {
                            v += points
                                .iter()
                                .map(|p| images[j].unit_source_velocity(p))
                                .sum::<Vector3>()
                                / 3.0;
                        }
                        v.dot(&normal)
                    })
                    .collect()
            })
            .collect();
        let a = DMatrix::from_fn(n, n, |i, j| rows[i][j]);
        // The body moves at +1 m/s along x: the fluid at the wall must move with it normally,
        // induced . n = x . n.
        let rhs = DVector::from_fn(n, |i, _| panels[i].normal.x);
        let sigma = a
            .lu()
            .solve(&rhs)
            .map(|s| s.iter().copied().collect())
            .unwrap_or_else(|| vec![0.0; n]);
        PanelSolution {
            panels,
            sigma,
            mirrored,
            images,
        }
    }

    /// Fluid velocity at `p` (body frame) for unit body speed: the induced part only (the fluid
    /// at rest far away).
    pub fn velocity(&self, p: &Vector3) -> Vector3 {
        let mut v = Vector3::zeros();
        for (k, (panel, s)) in self.panels.iter().zip(&self.sigma).enumerate() {
            v += panel.unit_source_velocity(p) * *s;
            if let Some(image) = self.images.get(k) {
                v += image.unit_source_velocity(p) * *s;
            }
        }
        v
    }

    /// Whether `p` lies inside the body (the double body, when mirrored): the panels, whose
    /// normals point into the fluid, subtend a total solid angle of -4 pi at a point inside
    /// a closed surface and 0 outside it (its winding number), so the test has no special
    /// cases at edges or vertices.
    pub fn contains(&self, p: &Vector3) -> bool {
        let mut omega = 0.0;
        for (k, panel) in self.panels.iter().enumerate() {
            omega += panel.solid_angle(p);
            if let Some(image) = self.images.get(k) {
                omega += image.solid_angle(p);
            }
        }
        encloses(omega)
    }

    /// The body's half-breadth at (x, z): the y > 0 where a line from the centreline to
    /// `y_far` leaves it (bisection on [`PanelSolution::contains`] to 1e-9 m), or `None` where
    /// (x, 0, z) is not inside or (x, y_far, z) is not outside.
    pub fn half_breadth(&self, x: Real, z: Real, y_far: Real) -> Option<Real> {
        let inside = |y: Real| self.contains(&Vector3::new(x, y, z));
        let (mut lo, mut hi) = (0.0, y_far);
        if !inside(lo) || inside(hi) {
            return None;
        }
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if inside(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(hi)
    }

    /// The fluid velocity at `p` as [`PanelSolution::velocity`], or `None` where `p` lies
    /// inside the body ([`PanelSolution::contains`]): both from one pass over the panels.
    pub fn velocity_in_fluid(&self, p: &Vector3) -> Option<Vector3> {
        let (mut v, mut omega) = (Vector3::zeros(), 0.0);
        let mut add = |panel: &Panel, s: Real| {
            let (vk, ok) = panel.unit_source_velocity_and_solid_angle(p);
            v += vk * s;
            omega += ok;
        };
        for (k, (panel, s)) in self.panels.iter().zip(&self.sigma).enumerate() {
            add(panel, *s);
            if let Some(image) = self.images.get(k) {
                add(image, *s);
            }
        }
        (!encloses(omega)).then_some(v)
    }
}

/// The closed icosphere of radius `r` about `centre`, subdivided `levels` times (20 x 4^levels
/// outward triangles), for tests against the analytic sphere.
pub fn icosphere(centre: Point3, r: Real, levels: usize) -> Vec<Panel> {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vector3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vector3::new(x, y, z).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::BTreeMap::new();
        let mut midpoint = |a: usize, b: usize, v: &mut Vec<Vector3>| -> usize {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) * 0.5).normalize());
                v.len() - 1
            })
        };
        let mut next = Vec::with_capacity(4 * f.len());
        for [a, b, c] in f {
            let (ab, bc, ca) = (
                midpoint(a, b, &mut v),
                midpoint(b, c, &mut v),
                midpoint(c, a, &mut v),
            );
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    f.iter()
        .map(|&[a, b, c]| {
            Panel::new(
                centre.coords + v[a] * r,
                centre.coords + v[b] * r,
                centre.coords + v[c] * r,
            )
        })
        .collect()
}
