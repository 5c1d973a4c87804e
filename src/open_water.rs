//! Open-water (calm-water) resistance of the scene's hull at model scale: the bridge from the
//! hull's hydrostatics to the resistance methods.

use serde::Serialize;

use crate::hull::ShipHull;
use crate::hydrostatics::{self, Hydrostatics, Particulars};
use crate::math::{GRAVITY_MPS2, Real};
use crate::resistance::holtrop_mennen_1982::{self as hm, HoltropInput, HoltropResult, RangeCheck};
use crate::resistance::ittc57;
use crate::scene::Water;

/// Resistance at one speed by both methods.
#[derive(Clone, Debug, Serialize)]
pub struct OpenWaterPoint {
    /// Speed, m/s.
    pub speed_mps: Real,
    /// Froude number on Lpp, U / sqrt(g Lpp) (the paper's definition).
    pub froude_lpp: Real,
    /// ITTC-1957 flat-plate friction, 1/2 rho V^2 S C_F, N.
    pub ittc57_friction_n: Real,
    /// ITTC-1957 with the Holtrop-Mennen form factor, (1 + k1) R_F, N.
    pub ittc57_viscous_n: Real,
    /// Holtrop-Mennen (1982) total, N (the default open-water estimate).
    pub holtrop_mennen_n: Real,
    /// Holtrop-Mennen details.
    pub holtrop_mennen: HoltropResult,
    /// Holtrop-Mennen validity checks at this speed.
    pub validity: Vec<RangeCheck>,
}

/// The design-draft hydrostatics of a hull, floating level.
pub fn design_hydrostatics(hull: &ShipHull, water: &Water, kg_m: Real) -> Hydrostatics {
    hydrostatics::hydrostatics(
        &hull.mesh,
        Particulars {
            lpp_m: hull.lpp_m,
            beam_m: hull.beam_m,
        },
        hull.draft_m,
        0.0,
        water.density_kg_m3.get(),
        kg_m,
    )
}

/// The Holtrop-Mennen description of a hull at its design draft: no bulb, no transom, no
/// appendages, normal afterbody (C_stern = 0), model scale (no correlation allowance); the
/// wetted area is the mesh's.
pub fn holtrop_input(hull: &ShipHull, h: &Hydrostatics, water: &Water) -> HoltropInput {
    let (x0, length) = submerged_span(hull);
    HoltropInput {
        length_m: length,
        beam_m: hull.beam_m,
        draft_aft_m: hull.draft_m,
        draft_fwd_m: hull.draft_m,
        volume_m3: h.volume_m3,
        lcb_pct: 100.0 * (h.lcb_m - (x0 + 0.5 * length)) / length,
        cm: h.cm,
        cwp: h.waterplane_area_m2 / (length * hull.beam_m),
        bulb_area_m2: 0.0,
        bulb_centre_m: 0.0,
        transom_area_m2: 0.0,
        appendage_area_m2: 0.0,
        appendage_form_factor: 1.0,
        stern_coefficient: 0.0,
        wetted_area_m2: Some(h.wetted_area_m2),
        density_kg_m3: water.density_kg_m3.get(),
        kinematic_viscosity_m2_s: water.kinematic_viscosity_m2_s.get(),
        gravity_mps2: GRAVITY_MPS2,
        correlation_allowance: false,
    }
}

fn submerged_span(hull: &ShipHull) -> (Real, Real) {
    let mut lo = Real::INFINITY;
    let mut hi = Real::NEG_INFINITY;
    for v in &hull.mesh.vertices {
        if v.z <= hull.draft_m {
            lo = lo.min(v.x);
            hi = hi.max(v.x);
        }
    }
    (lo, hi - lo)
}

/// Resistance at each speed.
pub fn resistance_curve(
    hull: &ShipHull,
    h: &Hydrostatics,
    water: &Water,
    speeds_mps: &[Real],
) -> Vec<OpenWaterPoint> {
    let input = holtrop_input(hull, h, water);
    speeds_mps
        .iter()
        .map(|&u| {
            let r = hm::resistance(&input, u);
            let friction = ittc57::viscous_resistance(
                u,
                input.length_m,
                h.wetted_area_m2,
                1.0,
                input.density_kg_m3,
                input.kinematic_viscosity_m2_s,
            );
            OpenWaterPoint {
                speed_mps: u,
                froude_lpp: u / (GRAVITY_MPS2 * hull.lpp_m).sqrt(),
                ittc57_friction_n: friction,
                ittc57_viscous_n: friction * r.form_factor,
                holtrop_mennen_n: r.total_n,
                validity: hm::validity(&input, r.froude),
                holtrop_mennen: r,
            }
        })
        .collect()
}
