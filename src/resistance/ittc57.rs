//! The ITTC-1957 model-ship correlation line: C_F = 0.075 / (log10 Re - 2)^2.

use crate::math::Real;

/// Frictional resistance coefficient of the ITTC-1957 line at Reynolds number `re`.
pub fn friction_coefficient(re: Real) -> Real {
    0.075 / (re.log10() - 2.0).powi(2)
}

/// Viscous resistance (1 + k) C_F 1/2 rho V^2 S, N.
pub fn viscous_resistance(
    speed_mps: Real,
    length_m: Real,
    wetted_area_m2: Real,
    form_factor: Real,
    density_kg_m3: Real,
    kinematic_viscosity_m2_s: Real,
) -> Real {
    let re = speed_mps * length_m / kinematic_viscosity_m2_s;
    0.5 * density_kg_m3
        * speed_mps
        * speed_mps
        * wetted_area_m2
        * form_factor
        * friction_coefficient(re)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_line_at_hand_computed_points() {
        // Re = 1e7: log10 = 7, C_F = 0.075 / 25 = 0.003.
        assert!((friction_coefficient(1e7) - 0.003).abs() < 1e-15);
        // Re = 1e9: C_F = 0.075 / 49.
        assert!((friction_coefficient(1e9) - 0.075 / 49.0).abs() < 1e-15);
    }
}
