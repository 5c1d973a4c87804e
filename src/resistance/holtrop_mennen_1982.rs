//! Holtrop, J. and Mennen, G.G.J. (1982), "An approximate power prediction method",
//! International Shipbuilding Progress 29(335), 166-170: total calm-water resistance as
//!
//! R_total = R_F (1 + k1) + R_APP + R_W + R_B + R_TR + R_A
//!
//! with R_F from the ITTC-1957 line, the form factor 1 + k1, appendage resistance, wave
//! resistance (Fn <= 0.4 branch), bulb and transom pressure resistance and the model-ship
//! correlation allowance. The formulas are those of the 1982 paper, whose section-5 numerical
//! example is reproduced by the tests. At model scale the correlation allowance R_A (a
//! ship-scale correction) is left out: see [`HoltropInput::correlation_allowance`].

use serde::Serialize;

use super::ittc57;
use crate::math::Real;

/// Hull data for the method. Lengths in m, areas in m^2.
#[derive(Clone, Debug, PartialEq)]
pub struct HoltropInput {
    /// Waterline length L.
    pub length_m: Real,
    /// Moulded breadth B.
    pub beam_m: Real,
    /// Draft at the aft perpendicular.
    pub draft_aft_m: Real,
    /// Draft at the forward perpendicular.
    pub draft_fwd_m: Real,
    /// Displaced volume.
    pub volume_m3: Real,
    /// Longitudinal centre of buoyancy, % of L forward of L/2 (negative aft).
    pub lcb_pct: Real,
    /// Midship section coefficient.
    pub cm: Real,
    /// Waterplane coefficient.
    pub cwp: Real,
    /// Transverse area of the bulb at the FP.
    pub bulb_area_m2: Real,
    /// Height of the bulb area's centre above the keel.
    pub bulb_centre_m: Real,
    /// Immersed transom area at rest.
    pub transom_area_m2: Real,
    /// Wetted area of the appendages.
    pub appendage_area_m2: Real,
    /// Equivalent appendage form factor 1 + k2.
    pub appendage_form_factor: Real,
    /// Afterbody form: -25 pram with gondola, -10 V sections, 0 normal, 10 U sections with
    /// Hogner stern.
    pub stern_coefficient: Real,
    /// Wetted area of the bare hull; `None`: Holtrop and Mennen's estimate.
    pub wetted_area_m2: Option<Real>,
    /// Water density, kg/m^3.
    pub density_kg_m3: Real,
    /// Kinematic viscosity, m^2/s.
    pub kinematic_viscosity_m2_s: Real,
    /// Gravitational acceleration, m/s^2.
    pub gravity_mps2: Real,
    /// Include the correlation allowance R_A (ship scale: yes; model scale: no, since it
    /// corrects model-test extrapolation to full scale).
    pub correlation_allowance: bool,
}

/// The method's result at one speed, with its intermediate quantities.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoltropResult {
    /// Speed, m/s.
    pub speed_mps: Real,
    /// Froude number on L.
    pub froude: Real,
    /// Reynolds number on L.
    pub reynolds: Real,
    /// Block coefficient on L and the mean draft.
    pub cb: Real,
    /// Prismatic coefficient.
    pub cp: Real,
    /// Length of the run L_R, m.
    pub run_length_m: Real,
    /// Wetted area used, m^2.
    pub wetted_area_m2: Real,
    /// Half angle of entrance of the waterline, deg.
    pub half_entrance_angle_deg: Real,
    /// Form factor 1 + k1.
    pub form_factor: Real,
    /// ITTC-1957 friction coefficient.
    pub cf: Real,
    /// Correlation allowance coefficient (0 when left out).
    pub ca: Real,
    /// Coefficients of the wave resistance.
    pub c1: Real,
    /// Bulb effect on wave resistance.
    pub c2: Real,
    /// Bulb parameter.
    pub c3: Real,
    /// Transom effect on wave resistance.
    pub c5: Real,
    /// Wave-resistance exponent factors.
    pub m1: Real,
    /// Second wave-resistance exponent factor.
    pub m2: Real,
    /// Wave-resistance cosine factor.
    pub lambda: Real,
    /// Frictional resistance R_F (without the form factor), N.
    pub friction_n: Real,
    /// Appendage resistance, N.
    pub appendage_n: Real,
    /// Wave resistance, N.
    pub wave_n: Real,
    /// Bulb pressure resistance, N.
    pub bulb_n: Real,
    /// Transom pressure resistance, N.
    pub transom_n: Real,
    /// Correlation allowance resistance, N.
    pub correlation_n: Real,
    /// Total resistance, N.
    pub total_n: Real,
}

/// One parameter of the method's validity range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangeCheck {
    /// The parameter.
    pub name: &'static str,
    /// Its value for this hull and speed.
    pub value: Real,
    /// Lower end of the range of the ships the regression was fitted to.
    pub min: Real,
    /// Upper end.
    pub max: Real,
    /// Whether the value lies in the range.
    pub inside: bool,
}

/// Validity range for tankers and bulk carriers, from Holtrop (1984), "A statistical
/// re-analysis of resistance and propulsion data", Int. Shipbuilding Progress 31(363), Tab. 1.
pub fn validity(input: &HoltropInput, froude: Real) -> Vec<RangeCheck> {
    let t = 0.5 * (input.draft_aft_m + input.draft_fwd_m);
    let cb = input.volume_m3 / (input.length_m * input.beam_m * t);
    let check = |name, value: Real, min, max| RangeCheck {
        name,
        value,
        min,
        max,
        inside: value >= min && value <= max,
    };
    vec![
        check("Fn", froude, 0.0, 0.24),
        check("Cp", cb / input.cm, 0.73, 0.85),
        check("L/B", input.length_m / input.beam_m, 5.1, 7.1),
        check("B/T", input.beam_m / t, 2.4, 3.2),
    ]
}

/// Holtrop and Mennen's wetted-area estimate, m^2.
pub fn wetted_area_estimate(input: &HoltropInput) -> Real {
    let (l, b) = (input.length_m, input.beam_m);
    let t = 0.5 * (input.draft_aft_m + input.draft_fwd_m);
    let cb = input.volume_m3 / (l * b * t);
    l * (2.0 * t + b)
        * input.cm.sqrt()
        * (0.4530 + 0.4425 * cb - 0.2862 * input.cm - 0.003467 * b / t + 0.3696 * input.cwp)
        + 2.38 * input.bulb_area_m2 / cb
}

/// The resistance at `speed_mps`.
pub fn resistance(input: &HoltropInput, speed_mps: Real) -> HoltropResult {
    let HoltropInput {
        length_m: l,
        beam_m: b,
        volume_m3: vol,
        lcb_pct: lcb,
        cm,
        cwp,
        bulb_area_m2: abt,
        bulb_centre_m: hb,
        transom_area_m2: at,
        draft_fwd_m: tf,
        density_kg_m3: rho,
        gravity_mps2: g,
        ..
    } = *input;
    let v = speed_mps;
    let t = 0.5 * (input.draft_aft_m + tf);
    let cb = vol / (l * b * t);
    let cp = cb / cm;
    let s = input
        .wetted_area_m2
        .unwrap_or_else(|| wetted_area_estimate(input));
    let q = 0.5 * rho * v * v;
    let froude = v / (g * l).sqrt();
    let reynolds = v * l / input.kinematic_viscosity_m2_s;
    let cf = ittc57::friction_coefficient(reynolds);

    // Form factor.
    let run_length_m = l * (1.0 - cp + 0.06 * cp * lcb / (4.0 * cp - 1.0));
    let t_l = t / l;
    let c12 = if t_l > 0.05 {
        t_l.powf(0.2228446)
    } else if t_l > 0.02 {
        48.20 * (t_l - 0.02).powf(2.078) + 0.479948
    } else {
        0.479948
    };
    let c13 = 1.0 + 0.003 * input.stern_coefficient;
    let form_factor = c13
        * (0.93
            + c12
                * (b / run_length_m).powf(0.92497)
                * (0.95 - cp).powf(-0.521448)
                * (1.0 - cp + 0.0225 * lcb).powf(0.6906));

    // Wave resistance, Fn <= 0.4 branch.
    let b_l = b / l;
    let c7 = if b_l < 0.11 {
        0.229577 * b_l.powf(1.0 / 3.0)
    } else if b_l < 0.25 {
        b_l
    } else {
        0.5 - 0.0625 / b_l
    };
    let ie = 1.0
        + 89.0
            * (-(l / b).powf(0.80856)
                * (1.0 - cwp).powf(0.30484)
                * (1.0 - cp - 0.0225 * lcb).powf(0.6367)
                * (run_length_m / b).powf(0.34574)
                * (100.0 * vol / l.powi(3)).powf(0.16302))
            .exp();
    let c1 = 2223105.0 * c7.powf(3.78613) * (t / b).powf(1.07961) * (90.0 - ie).powf(-1.37565);
    let c3 = 0.56 * abt.powf(1.5) / (b * t * (0.31 * abt.sqrt() + tf - hb));
    let c2 = (-1.89 * c3.sqrt()).exp();
    let c5 = 1.0 - 0.8 * at / (b * t * cm);
    let lambda = if l / b < 12.0 {
        1.446 * cp - 0.03 * l / b
    } else {
        1.446 * cp - 0.36
    };
    let c16 = if cp < 0.8 {
        8.07981 * cp - 13.8673 * cp * cp + 6.984388 * cp.powi(3)
    } else {
        1.73014 - 0.7067 * cp
    };
    let m1 = 0.0140407 * l / t - 1.75254 * vol.cbrt() / l - 4.79323 * b / l - c16;
    let l3_v = l.powi(3) / vol;
    let c15 = if l3_v < 512.0 {
        -1.69385
    } else if l3_v < 1727.0 {
        -1.69385 + (l / vol.cbrt() - 8.0) / 2.36
    } else {
        0.0
    };
    let d = -0.9;
    let (wave_n, m2) = if froude > 0.0 {
        let m2 = c15 * cp * cp * (-0.1 / (froude * froude)).exp();
        let rw = c1
            * c2
            * c5
            * vol
            * rho
            * g
            * (m1 * froude.powf(d) + m2 * (lambda / (froude * froude)).cos()).exp();
        (rw, m2)
    } else {
        (0.0, 0.0)
    };

    // Bulb near the surface.
    let bulb_n = if abt > 0.0 {
        let pb = 0.56 * abt.sqrt() / (tf - 1.5 * hb);
        let fni = v / (g * (tf - hb - 0.25 * abt.sqrt()) + 0.15 * v * v).sqrt();
        0.11 * (-3.0 / (pb * pb)).exp() * fni.powi(3) * abt.powf(1.5) * rho * g / (1.0 + fni * fni)
    } else {
        0.0
    };
    // Immersed transom.
    let transom_n = if at > 0.0 {
        let fnt = v / (2.0 * g * at / (b + b * cwp)).sqrt();
        let c6 = if fnt < 5.0 {
            0.2 * (1.0 - 0.2 * fnt)
        } else {
            0.0
        };
        q * at * c6
    } else {
        0.0
    };
    // Model-ship correlation allowance, on the wetted area of hull and appendages.
    let ca = if input.correlation_allowance {
        let c4 = (tf / l).min(0.04);
        0.006 * (l + 100.0).powf(-0.16) - 0.00205
            + 0.003 * (l / 7.5).sqrt() * cb.powi(4) * c2 * (0.04 - c4)
    } else {
        0.0
    };
    let friction_n = q * s * cf;
    let appendage_n = q * input.appendage_area_m2 * input.appendage_form_factor * cf;
    let correlation_n = q * (s + input.appendage_area_m2) * ca;
    let total_n =
        friction_n * form_factor + appendage_n + wave_n + bulb_n + transom_n + correlation_n;
    HoltropResult {
        speed_mps,
        froude,
        reynolds,
        cb,
        cp,
        run_length_m,
        wetted_area_m2: s,
        half_entrance_angle_deg: ie,
        form_factor,
        cf,
        ca,
        c1,
        c2,
        c3,
        c5,
        m1,
        m2,
        lambda,
        friction_n,
        appendage_n,
        wave_n,
        bulb_n,
        transom_n,
        correlation_n,
        total_n,
    }
}
