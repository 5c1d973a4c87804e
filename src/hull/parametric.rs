//! A parametric full-form hull (a stand-in for the paper's bulker, whose lines are not
//! public), built from the main particulars and two form coefficients.
//!
//! The form, in the body frame (x from the AP, z from the keel):
//! - **Sections**: a rectangle of half-breadth b(x) with a bilge of radius r(x) and a flat
//!   bottom; wall-sided up to the deck at z = D. The midship bilge radius follows from the
//!   target midship coefficient, Cm = 1 - (4 - pi) r^2 / (2 B T); towards the ends
//!   r(x) = min(r_mid, b(x)), so the end sections turn U-shaped.
//! - **Waterlines**: b(x) = B/2 w(x) with a parallel midbody (w = 1) between a stern run of
//!   length L_R, w = 1 - xi^2 (parabolic, pointed at the AP), and a bow run of length L_E,
//!   w = sqrt(1 - xi^2) (elliptic: a blunt, rounded bow with a vertical stem at the FP); xi
//!   runs from 0 at the midbody to 1 at the perpendicular.
//! - **Run lengths**: L_E = 0.20 k Lpp and L_R = 0.30 k Lpp, with k solved by bisection on
//!   the mesh's own displaced volume so that the mesh's Cb = V / (Lpp B T) meets the target.
//! - **Ends above the waterline**: the stem and stern rake out linearly from the waterline
//!   to the deck, reaching Loa at z = D (half the overhang at each end). No bulb.

use crate::math::{Point3, Real};

use super::HullError;
use super::mesh::HullMesh;
use super::offsets::Offsets;

/// Share of Lpp of the bow run at k = 1 (typical full-form bulker: ~20 % entrance).
const BOW_RUN_SHARE: Real = 0.20;
/// Share of Lpp of the stern run at k = 1 (typical full-form bulker: ~30 % run).
const STERN_RUN_SHARE: Real = 0.30;
/// Tolerance on the achieved Cb of the bisection.
const CB_TOLERANCE: Real = 1e-6;
/// Segments of the bilge arc.
const BILGE_SEGMENTS: usize = 8;
/// Rows of the wall-sided side between the bilge and the waterline, and above it.
const SIDE_ROWS_BELOW: usize = 6;
const SIDE_ROWS_ABOVE: usize = 4;

/// The particulars and coefficients of a parametric hull.
#[derive(Clone, Debug, PartialEq)]
pub struct ParametricHull {
    /// Length over all, m.
    pub loa_m: Real,
    /// Length between perpendiculars, m.
    pub lpp_m: Real,
    /// Moulded breadth, m.
    pub beam_m: Real,
    /// Moulded depth, m.
    pub depth_m: Real,
    /// Design draft, m.
    pub draft_m: Real,
    /// Target block coefficient at the design draft.
    pub block_coefficient: Real,
    /// Target midship section coefficient.
    pub midship_coefficient: Real,
    /// Number of stations along the hull.
    pub stations: usize,
}

/// A built parametric hull.
#[derive(Clone, Debug)]
pub struct BulkerHull {
    /// The closed mesh.
    pub mesh: HullMesh,
    /// Bilge radius amidships, m.
    pub bilge_radius_m: Real,
    /// Length of the bow run, m.
    pub bow_run_m: Real,
    /// Length of the stern run, m.
    pub stern_run_m: Real,
}

impl BulkerHull {
    /// Builds the hull, meeting the target Cb on the mesh itself.
    pub fn build(p: &ParametricHull) -> Result<BulkerHull, HullError> {
        let (b, t) = (p.beam_m, p.draft_m);
        if p.stations < 8 {
            return Err(HullError::Form(format!(
                "at least 8 stations are needed, {} were asked for",
                p.stations
            )));
        }
        let r = ((1.0 - p.midship_coefficient) * 2.0 * b * t / (4.0 - std::f64::consts::PI)).sqrt();
        if r >= t.min(0.5 * b) {
            return Err(HullError::Form(format!(
                "the midship coefficient {} needs a bilge radius of {r:.4} m, more than the draft \
                 or the half-breadth",
                p.midship_coefficient
            )));
        }
        let cb_of = |k: Real| -> Result<(Real, HullMesh), HullError> {
            let mesh = offsets(p, r, k).to_mesh();
            let v = super::submerged::displaced_volume(&mesh, t);
            Ok((v / (p.lpp_m * b * t), mesh))
        };
        // Cb falls as the runs lengthen: k -> 0 is a box with bilges, k_max leaves no midbody.
        let k_max = 1.0 / (BOW_RUN_SHARE + STERN_RUN_SHARE);
        let (mut lo, mut hi) = (1e-3, k_max);
        let (cb_full, _) = cb_of(lo)?;
        let (cb_fine, _) = cb_of(hi)?;
        let target = p.block_coefficient;
        if target > cb_full || target < cb_fine {
            return Err(HullError::Form(format!(
                "a block coefficient of {target} is out of reach for this form: between {cb_fine:.4} \
                 (no parallel midbody) and {cb_full:.4} (no runs) at Cm = {}",
                p.midship_coefficient
            )));
        }
        let mut best = cb_of(0.5 * (lo + hi))?;
        for _ in 0..60 {
            let k = 0.5 * (lo + hi);
            best = cb_of(k)?;
            if (best.0 - target).abs() < CB_TOLERANCE {
                break;
            }
            if best.0 > target {
                lo = k;
            } else {
                hi = k;
            }
        }
        let k = 0.5 * (lo + hi);
        Ok(BulkerHull {
            mesh: best.1,
            bilge_radius_m: r,
            bow_run_m: BOW_RUN_SHARE * k * p.lpp_m,
            stern_run_m: STERN_RUN_SHARE * k * p.lpp_m,
        })
    }
}

/// Waterline shape w in [0, 1] at u = x / Lpp (below the waterline).
fn waterline(u: Real, k: Real) -> Real {
    let u_aft = STERN_RUN_SHARE * k;
    let u_fwd = 1.0 - BOW_RUN_SHARE * k;
    if u < u_aft {
        let xi = (u_aft - u) / u_aft;
        1.0 - xi * xi
    } else if u > u_fwd {
        let xi = ((u - u_fwd) / (1.0 - u_fwd)).min(1.0);
        (1.0 - xi * xi).max(0.0).sqrt()
    } else {
        1.0
    }
}

/// Station positions u in [0, 1]: uniform in each of the stern run, midbody and bow run, with
/// the runs' ends (where the form changes) as stations.
fn station_positions(n: usize, k: Real) -> Vec<Real> {
    let u_aft = STERN_RUN_SHARE * k;
    let u_fwd = 1.0 - BOW_RUN_SHARE * k;
    // Runs get twice the station density of the midbody, where the form does not change.
    let weights = [2.0 * u_aft, (u_fwd - u_aft).max(0.0), 2.0 * (1.0 - u_fwd)];
    let total: Real = weights.iter().sum();
    let bounds = [0.0, u_aft, u_fwd.max(u_aft), 1.0];
    let mut us = vec![0.0];
    for s in 0..3 {
        let count = ((weights[s] / total) * (n - 1) as Real).round().max(1.0) as usize;
        for c in 1..=count {
            us.push(bounds[s] + (bounds[s + 1] - bounds[s]) * c as Real / count as Real);
        }
    }
    us.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    us
}

fn offsets(p: &ParametricHull, r_mid: Real, k: Real) -> Offsets {
    let (t, d) = (p.draft_m, p.depth_m);
    let overhang = 0.5 * (p.loa_m - p.lpp_m).max(0.0);
    // Girth rows at one station: bilge arc, side up to the waterline, side up to the deck.
    let points = station_positions(p.stations, k)
        .into_iter()
        .map(|u| {
            let half = 0.5 * p.beam_m * waterline(u, k);
            let r = r_mid.min(half);
            let x_at = |z: Real| {
                let rake = if z > t { (z - t) / (d - t) } else { 0.0 };
                let (x_aft, x_fwd) = (-overhang * rake, p.lpp_m + overhang * rake);
                x_aft + u * (x_fwd - x_aft)
            };
            let mut row = Vec::new();
            for j in 0..=BILGE_SEGMENTS {
                let phi = 0.5 * std::f64::consts::PI * j as Real / BILGE_SEGMENTS as Real;
                let z = r * (1.0 - phi.cos());
                row.push(Point3::new(x_at(z), half - r + r * phi.sin(), z));
            }
            for j in 1..=SIDE_ROWS_BELOW {
                let z = r + (t - r) * j as Real / SIDE_ROWS_BELOW as Real;
                row.push(Point3::new(x_at(z), half, z));
            }
            for j in 1..=SIDE_ROWS_ABOVE {
                let z = t + (d - t) * j as Real / SIDE_ROWS_ABOVE as Real;
                row.push(Point3::new(x_at(z), half, z));
            }
            row
        })
        .collect();
    Offsets { points }
}
