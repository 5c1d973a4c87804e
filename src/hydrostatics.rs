//! Hydrostatics of a closed hull mesh at a draft and trim, and its floating equilibrium.
//!
//! Every integral is exact for the triangulated surface, from the divergence theorem applied to
//! the submerged part of the hull closed by the waterplane: in a frame whose z' axis is normal to
//! the waterplane (z' = 0 on it), a volume integral of f becomes a surface integral of F with
//! dF_z'/dz' = f over the wetted triangles only (the waterplane has z' = 0). The integrands are
//! at most quadratic on a triangle, which the edge-midpoint rule integrates exactly. Waterplane
//! integrals follow the same way: the waterplane closes the wetted surface, so its integral of g
//! is minus the wetted surface's integral of g n_z'.
//!
//! Trim: positive bow down. The waterplane passes through (x_ref, 0, T) in the body frame,
//! x_ref = Lpp/2, and rises towards the bow by tan(trim) per metre.

use serde::Serialize;

use crate::hull::HullMesh;
use crate::hull::submerged::{PlaneFrame, Submerged, submerged};
pub use crate::hull::submerged::{displaced_volume, section_area, waterline_extent};
use crate::math::{Point3, Real};

/// The hydrostatic particulars at one floating position.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Hydrostatics {
    /// Draft at x_ref = Lpp/2, m.
    pub draft_m: Real,
    /// Trim angle, rad (positive bow down).
    pub trim_rad: Real,
    /// Displaced volume, m^3.
    pub volume_m3: Real,
    /// Displaced mass, kg.
    pub displacement_kg: Real,
    /// Wetted surface area (below the waterplane), m^2.
    pub wetted_area_m2: Real,
    /// Waterplane area, m^2.
    pub waterplane_area_m2: Real,
    /// Length of the submerged body, m.
    pub waterline_length_m: Real,
    /// Breadth of the submerged body, m.
    pub waterline_breadth_m: Real,
    /// Block coefficient V / (Lpp B T).
    pub cb: Real,
    /// Midship section coefficient A_m / (B T) (at x_ref, level waterline at T).
    pub cm: Real,
    /// Waterplane coefficient A_wp / (Lpp B).
    pub cwp: Real,
    /// Prismatic coefficient Cb / Cm.
    pub cp: Real,
    /// Longitudinal centre of buoyancy, x from the AP, m.
    pub lcb_m: Real,
    /// Longitudinal centre of flotation, x from the AP, m.
    pub lcf_m: Real,
    /// Height of the centre of buoyancy above the keel, m.
    pub kb_m: Real,
    /// Height of the centre of gravity above the keel used for GM, m.
    pub kg_m: Real,
    /// Transverse metacentric radius I_T / V, m.
    pub bm_t_m: Real,
    /// Longitudinal metacentric radius I_L / V, m.
    pub bm_l_m: Real,
    /// Transverse metacentric height KB + BM_T - KG, m.
    pub gm_t_m: Real,
    /// Longitudinal metacentric height KB + BM_L - KG, m.
    pub gm_l_m: Real,
}

/// Reference lengths the form coefficients are made with.
#[derive(Clone, Copy, Debug)]
pub struct Particulars {
    /// Length between perpendiculars, m.
    pub lpp_m: Real,
    /// Moulded breadth, m.
    pub beam_m: Real,
}

/// The hydrostatics at `draft_m` (at Lpp/2) and `trim_rad`.
pub fn hydrostatics(
    mesh: &HullMesh,
    particulars: Particulars,
    draft_m: Real,
    trim_rad: Real,
    water_density_kg_m3: Real,
    kg_m: Real,
) -> Hydrostatics {
    let Particulars { lpp_m, beam_m } = particulars;
    let x_ref = 0.5 * lpp_m;
    let (frame, s) = submerged_at(mesh, particulars, draft_m, trim_rad);
    let (v, centre) = (s.volume, centre_of_buoyancy(&frame, &s));
    let lcf_plane = if s.cap_area > 0.0 {
        s.cap_moment_x / s.cap_area
    } else {
        0.0
    };
    let lcf = frame.body_coords(&Point3::new(lcf_plane, 0.0, 0.0));
    let i_t = s.cap_yy;
    let i_l = s.cap_xx - s.cap_area * lcf_plane * lcf_plane;
    let (bm_t, bm_l) = if v > 0.0 {
        (i_t / v, i_l / v)
    } else {
        (0.0, 0.0)
    };
    let cb = v / (lpp_m * beam_m * draft_m);
    let cm = section_area(mesh, draft_m, x_ref) / (beam_m * draft_m);
    Hydrostatics {
        draft_m,
        trim_rad,
        volume_m3: v,
        displacement_kg: water_density_kg_m3 * v,
        wetted_area_m2: s.wetted_area,
        waterplane_area_m2: s.cap_area,
        waterline_length_m: (s.x_max - s.x_min).max(0.0),
        waterline_breadth_m: 2.0 * s.y_max,
        cb,
        cm,
        cwp: s.cap_area / (lpp_m * beam_m),
        cp: if cm > 0.0 { cb / cm } else { 0.0 },
        lcb_m: centre.x,
        lcf_m: lcf.x,
        kb_m: centre.z,
        kg_m,
        bm_t_m: bm_t,
        bm_l_m: bm_l,
        gm_t_m: centre.z + bm_t - kg_m,
        gm_l_m: centre.z + bm_l - kg_m,
    }
}

/// The waterplane at draft `draft_m` (m, at mid-Lpp) and trim `trim_rad`, and the integrals
/// of the hull below it.
fn submerged_at(
    mesh: &HullMesh,
    particulars: Particulars,
    draft_m: Real,
    trim_rad: Real,
) -> (PlaneFrame, Submerged) {
    let frame = PlaneFrame::new(0.5 * particulars.lpp_m, draft_m, trim_rad);
    let s = submerged(mesh, &frame);
    (frame, s)
}

/// The centre of the submerged volume in body coordinates (the plane's origin when none).
fn centre_of_buoyancy(frame: &PlaneFrame, s: &Submerged) -> Point3 {
    if s.volume > 0.0 {
        frame.body_coords(&Point3::from(s.moment / s.volume))
    } else {
        frame.origin
    }
}

/// The displaced volume (m^3) and the centre of buoyancy (body coordinates, m) at draft
/// `draft_m` (m, at mid-Lpp) and trim `trim_rad`: the part of [`hydrostatics`] the ship's
/// body needs every step, without the section and waterplane figures.
pub fn buoyancy(
    mesh: &HullMesh,
    particulars: Particulars,
    draft_m: Real,
    trim_rad: Real,
) -> (Real, Point3) {
    let (frame, s) = submerged_at(mesh, particulars, draft_m, trim_rad);
    (s.volume, centre_of_buoyancy(&frame, &s))
}

/// Why a floating equilibrium was not found.
#[derive(Debug, thiserror::Error)]
#[error("no floating equilibrium for a mass of {mass_kg} kg with LCG {lcg_m} m: {reason}")]
pub struct NoEquilibrium {
    /// The mass asked for, kg.
    pub mass_kg: Real,
    /// The LCG asked for, m from the AP.
    pub lcg_m: Real,
    /// What went wrong.
    pub reason: String,
}

/// Draft (at Lpp/2) and trim at which a hull of mass `mass_kg` with its centre of gravity at
/// x = `lcg_m`, z = `kg_m` floats freely: displacement equals mass, and the centre of buoyancy
/// is on the vertical through the centre of gravity. Newton iterations from the level draft
/// that displaces the mass.
pub fn floating_equilibrium(
    mesh: &HullMesh,
    particulars: Particulars,
    mass_kg: Real,
    lcg_m: Real,
    kg_m: Real,
    water_density_kg_m3: Real,
) -> Result<Hydrostatics, NoEquilibrium> {
    let fail = |reason: String| NoEquilibrium {
        mass_kg,
        lcg_m,
        reason,
    };
    let (lo, hi) = mesh.bounds();
    let depth = hi.z - lo.z;
    let x_ref = 0.5 * particulars.lpp_m;
    let target_volume = mass_kg / water_density_kg_m3;
    let residual = |t: Real, trim: Real| -> [Real; 2] {
        let frame = PlaneFrame::new(x_ref, t, trim);
        let s = submerged(mesh, &frame);
        let g = frame.plane_coords(&Point3::new(lcg_m, 0.0, kg_m));
        let xb = if s.volume > 0.0 {
            s.moment.x / s.volume
        } else {
            0.0
        };
        [
            (s.volume - target_volume) / target_volume,
            (xb - g.x) / particulars.lpp_m,
        ]
    };
    // Level draft first, by bisection on the volume.
    let (mut a, mut b) = (lo.z, hi.z);
    if displaced_volume(mesh, b) < target_volume {
        return Err(fail(format!(
            "the hull displaces only {:.6} kg when immersed to the deck",
            water_density_kg_m3 * displaced_volume(mesh, b)
        )));
    }
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if displaced_volume(mesh, m) < target_volume {
            a = m;
        } else {
            b = m;
        }
    }
    let (mut t, mut trim) = (0.5 * (a + b), 0.0);
    let (dt, dtrim) = (1e-7 * depth, 1e-7);
    for _ in 0..50 {
        let r = residual(t, trim);
        if r[0].abs() < 1e-12 && r[1].abs() < 1e-12 {
            let h = hydrostatics(mesh, particulars, t, trim, water_density_kg_m3, kg_m);
            return Ok(h);
        }
        let rt = residual(t + dt, trim);
        let rr = residual(t, trim + dtrim);
        let j = [
            [(rt[0] - r[0]) / dt, (rr[0] - r[0]) / dtrim],
            [(rt[1] - r[1]) / dt, (rr[1] - r[1]) / dtrim],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() < 1e-300 || !det.is_finite() {
            return Err(fail("singular hydrostatic stiffness".into()));
        }
        let step_t = (r[0] * j[1][1] - r[1] * j[0][1]) / det;
        let step_trim = (j[0][0] * r[1] - j[1][0] * r[0]) / det;
        t -= step_t;
        trim -= step_trim;
        if !(t > lo.z && t < hi.z) || trim.abs() > 0.5 {
            return Err(fail(format!(
                "the iterations left the hull (draft {t:.4} m, trim {trim:.4} rad)"
            )));
        }
    }
    Err(fail("Newton iterations did not converge".into()))
}
