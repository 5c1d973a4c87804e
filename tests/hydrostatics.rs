//! Hydrostatics against closed-form values: a box barge (level and trimmed) and a Wigley hull
//! (volume, waterplane area, KB, BM_T, BM_L to 0.5 %), and the floating equilibrium of a box with
//! its centre of gravity off the middle, checked against the trapezoid's own centroid.

use packice::hull::{HullMesh, Offsets};
use packice::hydrostatics::{Particulars, floating_equilibrium, hydrostatics};
use packice::math::{Point3, Real};

const RHO: Real = 1000.0;

/// A box L x B x D with its keel at z = 0 and its aft end at x = 0.
fn box_barge(l: Real, b: Real, d: Real) -> HullMesh {
    let station = |x: Real| {
        [0.0, 0.25 * d, 0.5 * d, 0.75 * d, d]
            .iter()
            .map(|&z| Point3::new(x, 0.5 * b, z))
            .collect()
    };
    Offsets {
        points: vec![station(0.0), station(0.5 * l), station(l)],
    }
    .to_mesh()
}

/// Wigley hull y = B/2 (1 - xi^2)(1 - zeta^2), xi = 2x/L - 1 in [-1, 1], zeta = (z - T)/T in
/// [-1, 0] below the waterline; wall-sided above it up to D.
fn wigley(l: Real, b: Real, t: Real, d: Real, stations: usize, rows: usize) -> HullMesh {
    let points = (0..=stations)
        .map(|i| {
            // Cosine spacing resolves the pointed ends.
            let xi = -(std::f64::consts::PI * i as Real / stations as Real).cos();
            let x = 0.5 * l * (xi + 1.0);
            let mut row: Vec<Point3> = (0..=rows)
                .map(|j| {
                    let zeta = -1.0 + j as Real / rows as Real;
                    let y = 0.5 * b * (1.0 - xi * xi) * (1.0 - zeta * zeta);
                    Point3::new(x, y.max(0.0), t * (1.0 + zeta))
                })
                .collect();
            row.push(Point3::new(x, (0.5 * b * (1.0 - xi * xi)).max(0.0), d));
            row
        })
        .collect();
    Offsets { points }.to_mesh()
}

fn rel(name: &str, got: Real, expected: Real, tol: Real) {
    assert!(
        ((got - expected) / expected).abs() <= tol,
        "{name}: {got} against {expected} (tolerance {tol})"
    );
}

#[test]
fn box_barge_level() {
    let (l, b, d, t) = (10.0, 2.0, 2.0, 1.0);
    let mesh = box_barge(l, b, d);
    mesh.check("box").unwrap();
    let h = hydrostatics(
        &mesh,
        Particulars {
            lpp_m: l,
            beam_m: b,
        },
        t,
        0.0,
        RHO,
        0.8,
    );
    let tol = 1e-12;
    rel("V", h.volume_m3, l * b * t, tol);
    rel("Awp", h.waterplane_area_m2, l * b, tol);
    rel(
        "S",
        h.wetted_area_m2,
        l * b + 2.0 * l * t + 2.0 * b * t,
        tol,
    );
    rel("KB", h.kb_m, 0.5 * t, tol);
    rel("LCB", h.lcb_m, 0.5 * l, tol);
    rel("LCF", h.lcf_m, 0.5 * l, tol);
    rel("BM_T", h.bm_t_m, b * b / (12.0 * t), tol);
    rel("BM_L", h.bm_l_m, l * l / (12.0 * t), tol);
    rel("GM_T", h.gm_t_m, 0.5 * t + b * b / (12.0 * t) - 0.8, tol);
    for (name, c) in [("Cb", h.cb), ("Cm", h.cm), ("Cwp", h.cwp), ("Cp", h.cp)] {
        rel(name, c, 1.0, tol);
    }
}

#[test]
fn box_barge_trimmed_keeps_its_volume_and_moves_its_centre_of_buoyancy_forward() {
    // Waterline through (L/2, T) rising by tan(theta) per metre: the submerged section is a
    // trapezoid with depths d0 = T - L/2 tan, d1 = T + L/2 tan; its centroid is at
    // x = L (d0 + 2 d1) / (3 (d0 + d1)), z = (d0^2 + d0 d1 + d1^2) / (3 (d0 + d1)).
    let (l, b, d, t, theta) = (10.0, 2.0, 2.0, 1.0, 0.02_f64);
    let mesh = box_barge(l, b, d);
    let h = hydrostatics(
        &mesh,
        Particulars {
            lpp_m: l,
            beam_m: b,
        },
        t,
        theta,
        RHO,
        0.8,
    );
    let (d0, d1) = (t - 0.5 * l * theta.tan(), t + 0.5 * l * theta.tan());
    rel("V", h.volume_m3, l * b * t, 1e-12);
    rel(
        "LCB",
        h.lcb_m,
        l * (d0 + 2.0 * d1) / (3.0 * (d0 + d1)),
        1e-12,
    );
    rel(
        "KB",
        h.kb_m,
        (d0 * d0 + d0 * d1 + d1 * d1) / (3.0 * (d0 + d1)),
        1e-12,
    );
    // The waterplane of a trimmed box is the box top cut obliquely: L / cos(theta) by B.
    rel("Awp", h.waterplane_area_m2, l * b / theta.cos(), 1e-12);
}

#[test]
fn box_floats_with_its_centre_of_buoyancy_under_its_centre_of_gravity() {
    let (l, b, d) = (10.0, 2.0, 2.0);
    let mesh = box_barge(l, b, d);
    let p = Particulars {
        lpp_m: l,
        beam_m: b,
    };
    let (mass, lcg, kg) = (RHO * l * b * 0.8, 5.4, 0.9);
    let h = floating_equilibrium(&mesh, p, mass, lcg, kg, RHO).unwrap();
    rel("mass", h.displacement_kg, mass, 1e-10);
    // Independent check from the trapezoid: B - G must be parallel to the vertical, whose
    // direction in the body frame is (-sin theta, 0, cos theta).
    let tan = h.trim_rad.tan();
    let (d0, d1) = (h.draft_m - 0.5 * l * tan, h.draft_m + 0.5 * l * tan);
    let xb = l * (d0 + 2.0 * d1) / (3.0 * (d0 + d1));
    let zb = (d0 * d0 + d0 * d1 + d1 * d1) / (3.0 * (d0 + d1));
    let misalignment = (xb - lcg) * h.trim_rad.cos() + (zb - kg) * h.trim_rad.sin();
    assert!(
        misalignment.abs() < 1e-9,
        "B is {misalignment} m off the vertical through G"
    );
    assert!(h.trim_rad > 0.0, "G forward of the middle: bow down");
    rel("mean draft", 0.5 * (d0 + d1), 0.8, 1e-10);
    // And with G amidships it floats level at the draft that displaces its mass.
    let level = floating_equilibrium(&mesh, p, mass, 5.0, kg, RHO).unwrap();
    assert!(level.trim_rad.abs() < 1e-10);
    rel("level draft", level.draft_m, 0.8, 1e-10);
}

#[test]
fn wigley_hull_matches_closed_form_to_half_a_percent() {
    // V = 4 L B T / 9, Awp = 2 L B / 3, KB = 5 T / 8, BM_T = 3 B^2 / (35 T),
    // BM_L = 3 L^2 / (40 T) (integrals of the Wigley polynomials, worked by hand).
    let (l, b, t, d) = (4.0, 0.4, 0.25, 0.4);
    let mesh = wigley(l, b, t, d, 160, 60);
    mesh.check("wigley").unwrap();
    let h = hydrostatics(
        &mesh,
        Particulars {
            lpp_m: l,
            beam_m: b,
        },
        t,
        0.0,
        RHO,
        0.0,
    );
    let tol = 5e-3;
    rel("V", h.volume_m3, 4.0 * l * b * t / 9.0, tol);
    rel("Awp", h.waterplane_area_m2, 2.0 * l * b / 3.0, tol);
    rel("KB", h.kb_m, 5.0 * t / 8.0, tol);
    rel("BM_T", h.bm_t_m, 3.0 * b * b / (35.0 * t), tol);
    rel("BM_L", h.bm_l_m, 3.0 * l * l / (40.0 * t), tol);
    rel("Cb", h.cb, 4.0 / 9.0, tol);
    // The quads are split along one diagonal everywhere, so the mesh is not exactly
    // symmetric fore and aft: LCB is at L/2 only to the same tolerance.
    rel("LCB", h.lcb_m, 0.5 * l, tol);
}
