//! Narrow phase of the `rounded_plate` floe model: a floe is its core rectangle, of
//! (a - h) x (b - h) in its mid-plane, swept by a sphere of radius r = h/2 (so that its outline
//! is the a x b x h plate with rounded edges). Two rounded plates touch where their cores come
//! closer than 2r. The contact points are found among:
//!
//! - the 4 corners of each core against the other core (the closest point of a rectangle): a
//!   corner over the other plate's face gives a face contact (R* = r), near its rim an edge
//!   contact (R* = r/2);
//! - the 16 edge pairs whose closest points lie inside both edges (crossing rims, R* = r/2).
//!
//! A plate resting flat on another thus stands on up to 8 points, and two plates meeting side
//! by side touch at the corners that face the other's rim. Each candidate keeps its own
//! tangential history, keyed by its index (0-3 own corners, 4-7 the other's corners, 8-23
//! edge pairs). Walls touch the 4 corners; the hull is met by the floe's composite spheres
//! (the hull is curved, corners alone would miss a bow touching a plate's face).

use crate::math::{Real, Vector3};

/// A rounded plate's core in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Centre, m.
    pub c: Vector3,
    /// Unit vector along the core's length.
    pub u: Vector3,
    /// Unit vector along its width.
    pub v: Vector3,
    /// Unit normal.
    pub n: Vector3,
    /// Half length of the core, m.
    pub hx: Real,
    /// Half width of the core, m.
    pub hy: Real,
}

impl Plate {
    /// The core of an a x b x h floe (`size`) at centre `c` with body axes `axes` (x, y, z).
    pub fn new(c: Vector3, axes: [Vector3; 3], size: Vector3) -> Self {
        Plate {
            c,
            u: axes[0],
            v: axes[1],
            n: axes[2],
            hx: 0.5 * (size.x - size.z).max(0.0),
            hy: 0.5 * (size.y - size.z).max(0.0),
        }
    }

    /// The corners, counter-clockwise about n.
    pub fn corners(&self) -> [Vector3; 4] {
        let (a, b) = (self.u * self.hx, self.v * self.hy);
        [
            self.c - a - b,
            self.c + a - b,
            self.c + a + b,
            self.c - a + b,
        ]
    }

    /// Closest point of the core to `p`, and whether it lies strictly inside the core (not on
    /// its rim).
    pub fn closest(&self, p: &Vector3) -> (Vector3, bool) {
        let d = p - self.c;
        let (s, t) = (d.dot(&self.u), d.dot(&self.v));
        let (cs, ct) = (s.clamp(-self.hx, self.hx), t.clamp(-self.hy, self.hy));
        let inside = cs.abs() < self.hx && ct.abs() < self.hy && cs == s && ct == t;
        (self.c + self.u * cs + self.v * ct, inside)
    }
}

/// Closest points of segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection,
/// 5.1.9): the parameters s, t in [0, 1] and the points.
pub fn closest_on_segments(
    p1: &Vector3,
    q1: &Vector3,
    p2: &Vector3,
    q2: &Vector3,
) -> (Real, Real, Vector3, Vector3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-18;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (s, t, p1 + d1 * s, p2 + d2 * t)
}

/// One contact between two plates, seen from the first (`a`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlateContact {
    /// Candidate index (0-23), stable from step to step.
    pub id: u8,
    /// Unit normal from the second plate towards the first.
    pub normal: Vector3,
    /// Overlap 2r - distance of the cores, m.
    pub overlap: Real,
    /// Contact point (midway between the cores' closest points), m.
    pub point: Vector3,
    /// Effective radius of curvature, m.
    pub r_star: Real,
}

/// Largest number of simultaneous contacts kept for one plate pair.
pub const MAX_PLATE_CONTACTS: usize = 8;

/// Edges whose directions make a sine below this are parallel: their contacts are the
/// corners'.
const PARALLEL_SINE: Real = 1e-3;

/// The contacts of plate `a` with plate `b` (sweep radius `r` each), at most
/// [`MAX_PLATE_CONTACTS`] (the deepest when there are more), written to the front of `out` in
/// the order of their ids; returns how many.
pub fn plate_plate(
    a: &Plate,
    b: &Plate,
    r: Real,
    out: &mut [PlateContact; MAX_PLATE_CONTACTS],
) -> usize {
    let reach = 2.0 * r;
    // Separating axes of the two cores: cores farther apart than 2r along one of them cannot
    // touch (a quick, exact-in-one-direction rejection before the candidates; most pairs of
    // a neighbour list end here). In-plane axes first: level floes lie side by side.
    let d = b.c - a.c;
    let radius =
        |p: &Plate, axis: &Vector3| p.hx * p.u.dot(axis).abs() + p.hy * p.v.dot(axis).abs();
    for axis in [a.u, a.v, b.u, b.v, a.n, b.n] {
        if d.dot(&axis).abs() - radius(a, &axis) - radius(b, &axis) >= reach {
            return 0;
        }
    }
    // The deepest MAX_PLATE_CONTACTS candidates, in the order of their ids (candidates are
    // tried in increasing id order, so keeping order is appending).
    let mut count = 0;
    let mut push = |id: u8, pa: Vector3, pb: Vector3, on_face: bool, face_normal: Vector3| {
        let d = pa - pb;
        let dist2 = d.norm_squared();
        if dist2 >= reach * reach {
            return;
        }
        let dist = dist2.sqrt();
        let normal = if dist > 1e-12 { d / dist } else { face_normal };
        let c = PlateContact {
            id,
            normal,
            overlap: reach - dist,
            point: 0.5 * (pa + pb),
            r_star: if on_face { r } else { 0.5 * r },
        };
        if count < MAX_PLATE_CONTACTS {
            out[count] = c;
            count += 1;
            return;
        }
        // Full: the new one (the highest id so far) replaces the shallowest kept one if it is
        // deeper (ties go to the lower id, which is the kept one).
        let (k, shallowest) = out
            .iter()
            .enumerate()
            .min_by(|x, y| {
                x.1.overlap
                    .total_cmp(&y.1.overlap)
                    .then(y.1.id.cmp(&x.1.id))
            })
            .expect("MAX_PLATE_CONTACTS > 0");
        if c.overlap > shallowest.overlap {
            out.copy_within(k + 1.., k);
            out[MAX_PLATE_CONTACTS - 1] = c;
        }
    };
    // Which side of each plate the other lies on, for cores that touch (dist 0).
    let side_b = if (a.c - b.c).dot(&b.n) >= 0.0 {
        b.n
    } else {
        -b.n
    };
    let side_a = if (b.c - a.c).dot(&a.n) >= 0.0 {
        a.n
    } else {
        -a.n
    };
    let (ca, cb) = (a.corners(), b.corners());
    for (k, p) in ca.iter().enumerate() {
        let (q, inside) = b.closest(p);
        push(k as u8, *p, q, inside, side_b);
    }
    for (k, p) in cb.iter().enumerate() {
        let (q, inside) = a.closest(p);
        push(4 + k as u8, q, *p, inside, -side_a);
    }
    // Edges as midpoint and half length: an edge pair whose midpoints are farther apart than
    // the half lengths and the reach cannot touch (a margin keeps rounding from ever skipping
    // one that would).
    let edges = |p: &Plate, c: &[Vector3; 4]| {
        [0, 1, 2, 3].map(|i| {
            (
                0.5 * (c[i] + c[(i + 1) % 4]),
                if i % 2 == 0 { p.hx } else { p.hy },
            )
        })
    };
    let (ea, eb) = (edges(a, &ca), edges(b, &cb));
    let b_radius = b.hx.hypot(b.hy);
    let beyond = |d2: Real, reach_of: Real| d2 > (reach_of * (1.0 + 1e-9)).powi(2);
    for i in 0..4 {
        let (mid_a, half_a) = ea[i];
        if beyond((mid_a - b.c).norm_squared(), half_a + b_radius + reach) {
            continue;
        }
        let (p1, q1) = (ca[i], ca[(i + 1) % 4]);
        for j in 0..4 {
            let (mid_b, half_b) = eb[j];
            if beyond((mid_a - mid_b).norm_squared(), half_a + half_b + reach) {
                continue;
            }
            let (p2, q2) = (cb[j], cb[(j + 1) % 4]);
            let (e1, e2) = (q1 - p1, q2 - p2);
            let cross = e1.cross(&e2).norm();
            if cross <= PARALLEL_SINE * e1.norm() * e2.norm() {
                continue;
            }
            let (s, t, pa, pb) = closest_on_segments(&p1, &q1, &p2, &q2);
            if s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0 {
                let fallback = e1.cross(&e2) / cross;
                let fallback = if (a.c - b.c).dot(&fallback) >= 0.0 {
                    fallback
                } else {
                    -fallback
                };
                push(8 + (4 * i + j) as u8, pa, pb, false, fallback);
            }
        }
    }
    count
}

/// Tangential histories of the contacts of one plate pair, by candidate index.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlateHistory {
    ids: [u8; MAX_PLATE_CONTACTS],
    springs: [Vector3; MAX_PLATE_CONTACTS],
    len: u8,
}

impl PlateHistory {
    /// The history of candidate `id` (zero if it was not in contact).
    pub fn get(&self, id: u8) -> Vector3 {
        (0..self.len as usize)
            .find(|&k| self.ids[k] == id)
            .map_or(Vector3::zeros(), |k| self.springs[k])
    }

    /// Replaces the histories with those of this step's contacts.
    pub fn set(&mut self, entries: &[(u8, Vector3)]) {
        self.len = entries.len().min(MAX_PLATE_CONTACTS) as u8;
        for (k, (id, h)) in entries.iter().take(MAX_PLATE_CONTACTS).enumerate() {
            self.ids[k] = *id;
            self.springs[k] = *h;
        }
    }

    /// Whether no contact is remembered.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;

    fn flat(c: Vector3, a: Real, b: Real, h: Real) -> Plate {
        Plate::new(
            c,
            [Vector3::x(), Vector3::y(), Vector3::z()],
            Vector3::new(a, b, h),
        )
    }

    #[test]
    fn plate_resting_on_a_larger_one_stands_on_its_four_corners() {
        let r = 0.01;
        let below = flat(Vector3::zeros(), 0.3, 0.3, 2.0 * r);
        // 2r - 1 mm apart: overlap 1 mm.
        let above = flat(Vector3::new(0.0, 0.0, 2.0 * r - 0.001), 0.1, 0.1, 2.0 * r);
        let mut c = [PlateContact::default(); MAX_PLATE_CONTACTS];
        let n = plate_plate(&above, &below, r, &mut c);
        assert_eq!(n, 4);
        for c in &c[..n] {
            assert!(c.id < 4);
            assert!((c.overlap - 0.001).abs() < 1e-12);
            assert!((c.normal - Vector3::z()).norm() < 1e-12);
            assert_eq!(c.r_star, r);
        }
    }

    #[test]
    fn plates_side_by_side_touch_at_the_facing_corners() {
        let r = 0.01;
        let a = flat(Vector3::zeros(), 0.1, 0.1, 2.0 * r);
        // Cores 0.08 wide: centres 0.08 + 2r - 0.002 apart along x, offset 0.02 in y.
        let b = flat(
            Vector3::new(0.08 + 2.0 * r - 0.002, 0.02, 0.0),
            0.1,
            0.1,
            2.0 * r,
        );
        let mut c = [PlateContact::default(); MAX_PLATE_CONTACTS];
        let n = plate_plate(&a, &b, r, &mut c);
        assert!(n >= 2, "{n} contacts");
        for c in &c[..n] {
            assert!((c.normal + Vector3::x()).norm() < 1e-9, "{c:?}");
            assert!((c.overlap - 0.002).abs() < 1e-9);
        }
    }

    #[test]
    fn crossing_rims_meet_in_an_edge_pair() {
        let r = 0.01;
        let a = flat(Vector3::zeros(), 0.1, 0.1, 2.0 * r);
        // The second plate stands on edge, across the first one's rim at x = 0.04.
        let b = Plate::new(
            Vector3::new(0.04, 0.0, 0.04 + 2.0 * r - 0.001),
            [Vector3::y(), Vector3::z(), Vector3::x()],
            Vector3::new(0.1, 0.1, 2.0 * r),
        );
        let mut c = [PlateContact::default(); MAX_PLATE_CONTACTS];
        let n = plate_plate(&a, &b, r, &mut c);
        assert!(n >= 1);
        let deepest = c[..n]
            .iter()
            .max_by(|x, y| x.overlap.total_cmp(&y.overlap))
            .unwrap();
        assert!((deepest.overlap - 0.001).abs() < 1e-9, "{deepest:?}");
        assert!((deepest.normal + Vector3::z()).norm() < 1e-9);
    }

    #[test]
    fn with_more_candidates_than_kept_the_deepest_are_kept_in_id_order() {
        // Two equal plates stacked, one turned by 0.1 rad: 8 corners over the other's rim and
        // 8 crossing rims, 16 candidates for 8 places.
        let r = 0.01;
        let below = flat(Vector3::zeros(), 0.1, 0.1, 2.0 * r);
        let turn = Rotation::from_axis_angle(&Vector3::z_axis(), 0.1);
        let above = Plate::new(
            Vector3::new(0.001, -0.002, 2.0 * r - 0.001),
            [turn * Vector3::x(), turn * Vector3::y(), Vector3::z()],
            Vector3::new(0.1, 0.1, 2.0 * r),
        );
        // Every candidate's overlap, by id, the long way.
        let mut all: Vec<(u8, Real)> = Vec::new();
        let (ca, cb) = (above.corners(), below.corners());
        for k in 0..4 {
            let d = (ca[k] - below.closest(&ca[k]).0).norm();
            all.push((k as u8, 2.0 * r - d));
            let d = (cb[k] - above.closest(&cb[k]).0).norm();
            all.push((4 + k as u8, 2.0 * r - d));
        }
        for i in 0..4 {
            for j in 0..4 {
                let (s, t, pa, pb) =
                    closest_on_segments(&ca[i], &ca[(i + 1) % 4], &cb[j], &cb[(j + 1) % 4]);
                if s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0 {
                    all.push((8 + (4 * i + j) as u8, 2.0 * r - (pa - pb).norm()));
                }
            }
        }
        all.retain(|c| c.1 > 0.0);
        assert!(all.len() > MAX_PLATE_CONTACTS, "{} candidates", all.len());
        all.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
        let mut deepest: Vec<u8> = all[..MAX_PLATE_CONTACTS].iter().map(|c| c.0).collect();
        deepest.sort_unstable();
        let mut c = [PlateContact::default(); MAX_PLATE_CONTACTS];
        let n = plate_plate(&above, &below, r, &mut c);
        assert_eq!(n, MAX_PLATE_CONTACTS);
        let kept: Vec<u8> = c.iter().map(|c| c.id).collect();
        assert_eq!(kept, deepest);
        // The case is one where the first eight candidates tried are not the deepest.
        let mut first: Vec<u8> = all.iter().map(|c| c.0).collect();
        first.sort_unstable();
        assert_ne!(first[..MAX_PLATE_CONTACTS], deepest[..]);
    }

    #[test]
    fn far_plates_do_not_touch() {
        let r = 0.01;
        let a = flat(Vector3::zeros(), 0.1, 0.1, 2.0 * r);
        let b = flat(Vector3::new(0.2, 0.0, 0.0), 0.1, 0.1, 2.0 * r);
        let mut c = [PlateContact::default(); MAX_PLATE_CONTACTS];
        assert_eq!(plate_plate(&a, &b, r, &mut c), 0);
    }
}
