//! Holtrop and Mennen (1982), "An approximate power prediction method", Int. Shipbuilding
//! Progress 29(335), section 5, numerical example: a 205 m single-screw ship at 25 kn in sea
//! water. The paper prints S = 7381.45 m^2, 1 + k1 = 1.156, L_R = 81.385 m, c12 = 0.5102,
//! C_F = 0.001390, i_E = 12.08 deg, c1 = 1.398, c2 = 0.7595, c3 = 0.02119, c5 = 0.9592,
//! m1 = -2.1274, m2 = -0.17087, lambda = 0.6513, C_A = 0.000352, R_F = 869.63 kN,
//! R_APP = 8.83 kN, R_W = 557.11 kN, R_B = 0.049 kN, R_A = 221.98 kN and a total of
//! 1793.26 kN.
//!
//! The form coefficients and intermediate quantities are checked to the digits printed (half a
//! unit of the last digit): all of them agree. The resistances are checked to 0.1 %: the paper
//! worked them out from intermediates rounded to four digits (c1 = 1.398 alone carries
//! +-3.6e-4), so its resistances are not reproducible to their last printed digit. Computed
//! here without rounding: R_F 869.64, R_APP 8.836, R_W 556.84, R_B 0.0492, R_A 222.07,
//! total 1793.48 kN (largest difference: R_APP, 7e-4).

use packice::resistance::holtrop_mennen_1982::{HoltropInput, resistance, wetted_area_estimate};

fn example() -> HoltropInput {
    HoltropInput {
        length_m: 205.0,
        beam_m: 32.0,
        draft_aft_m: 10.0,
        draft_fwd_m: 10.0,
        volume_m3: 37500.0,
        lcb_pct: -0.75,
        cm: 0.98,
        cwp: 0.75,
        bulb_area_m2: 20.0,
        bulb_centre_m: 4.0,
        transom_area_m2: 16.0,
        appendage_area_m2: 50.0,
        appendage_form_factor: 1.5,
        stern_coefficient: 10.0,
        wetted_area_m2: None,
        density_kg_m3: 1025.0,
        kinematic_viscosity_m2_s: 1.18831e-6,
        gravity_mps2: 9.81,
        correlation_allowance: true,
    }
}

fn close(name: &str, got: f64, printed: f64, half_unit: f64) {
    assert!(
        (got - printed).abs() <= half_unit,
        "{name}: computed {got}, the paper prints {printed} (+- {half_unit})"
    );
}

#[test]
fn reproduces_the_papers_numerical_example() {
    let input = example();
    close("S", wetted_area_estimate(&input), 7381.45, 0.005);
    let r = resistance(&input, 25.0 * 1852.0 / 3600.0);
    close("L_R", r.run_length_m, 81.385, 0.0005);
    close("1+k1", r.form_factor, 1.156, 0.0005);
    close("C_F", r.cf, 0.001390, 0.0000005);
    close("i_E", r.half_entrance_angle_deg, 12.08, 0.005);
    close("c1", r.c1, 1.398, 0.0005);
    close("c2", r.c2, 0.7595, 0.00005);
    close("c3", r.c3, 0.02119, 0.000005);
    close("c5", r.c5, 0.9592, 0.00005);
    close("m1", r.m1, -2.1274, 0.00005);
    close("m2", r.m2, -0.17087, 0.000005);
    close("lambda", r.lambda, 0.6513, 0.00005);
    close("C_A", r.ca, 0.000352, 0.0000005);
    let rel = |name: &str, got: f64, printed: f64| {
        assert!(
            ((got - printed) / printed).abs() <= 1e-3,
            "{name}: computed {got}, the paper prints {printed} (0.1 %)"
        );
    };
    rel("R_F", r.friction_n / 1e3, 869.63);
    rel("R_APP", r.appendage_n / 1e3, 8.83);
    rel("R_W", r.wave_n / 1e3, 557.11);
    close("R_B", r.bulb_n / 1e3, 0.049, 0.0005);
    assert_eq!(
        r.transom_n, 0.0,
        "transom Froude number above 5: no transom resistance"
    );
    rel("R_A", r.correlation_n / 1e3, 221.98);
    rel("R_total", r.total_n / 1e3, 1793.26);
    // The total is the sum of its parts.
    let sum = r.friction_n * r.form_factor
        + r.appendage_n
        + r.wave_n
        + r.bulb_n
        + r.transom_n
        + r.correlation_n;
    assert!((sum - r.total_n).abs() < 1e-6);
}

#[test]
fn correlation_allowance_is_left_out_at_model_scale() {
    let mut input = example();
    input.correlation_allowance = false;
    let r = resistance(&input, 25.0 * 1852.0 / 3600.0);
    assert_eq!(r.ca, 0.0);
    assert_eq!(r.correlation_n, 0.0);
}

#[test]
fn no_speed_no_resistance() {
    let r = resistance(&example(), 0.0);
    assert_eq!(r.wave_n, 0.0);
    assert_eq!(r.friction_n, 0.0);
}
