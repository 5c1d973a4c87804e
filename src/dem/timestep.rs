//! The stable DEM time step, computed from the stiffest and lightest contact of a scene.
//!
//! - Rayleigh time (the time a surface wave crosses a particle; Li et al. 2005):
//!   T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
//! - Hertz contact duration at impact speed v (Johnson 1985):
//!   t_H = 2.868 (m*^2 / (R* Y*^2 v))^(1/5).
//! - Linear spring contact duration: t_L = pi sqrt(m* / K_n).
//!
//! The stable limit is min(T_R, t_c / 10), t_c the contact duration of the model in use: a
//! contact must take at least ten steps and no step may exceed the Rayleigh time. The automatic
//! step is a safety factor (default 0.2) times that limit.

use crate::math::Real;

/// Steps a contact must take, at least.
pub const STEPS_PER_CONTACT: Real = 10.0;

/// Rayleigh time of a sphere of radius `r` (m), density `rho`, modulus `e`, Poisson `nu`, s.
pub fn rayleigh_time(r: Real, rho: Real, e: Real, nu: Real) -> Real {
    let g = e / (2.0 * (1.0 + nu));
    std::f64::consts::PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766)
}

/// Duration of a Hertz impact at speed `v` (m/s), s.
pub fn hertz_contact_time(m_star: Real, r_star: Real, y_star: Real, v: Real) -> Real {
    2.868 * (m_star * m_star / (r_star * y_star * y_star * v)).powf(0.2)
}

/// Duration of a linear-spring impact, s.
pub fn linear_contact_time(m_star: Real, k_n: Real) -> Real {
    std::f64::consts::PI * (m_star / k_n).sqrt()
}

/// The stable limit from a Rayleigh time and a contact duration, s.
pub fn stable_limit(rayleigh: Real, contact: Real) -> Real {
    rayleigh.min(contact / STEPS_PER_CONTACT)
}

/// A step that exceeds the stable limit.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "time step {dt_s:e} s exceeds the stable limit {limit_s:e} s (Rayleigh time {rayleigh_s:e} s, \
     contact duration {contact_s:e} s / {STEPS_PER_CONTACT}); use dt_s <= {limit_s:e} or leave it out \
     for the automatic step"
)]
pub struct UnstableStep {
    /// The step asked for, s.
    pub dt_s: Real,
    /// The limit, s.
    pub limit_s: Real,
    /// Rayleigh time, s.
    pub rayleigh_s: Real,
    /// Contact duration, s.
    pub contact_s: Real,
}

/// Checks a requested step against the limit.
pub fn check_step(dt: Real, rayleigh: Real, contact: Real) -> Result<Real, UnstableStep> {
    let limit = stable_limit(rayleigh, contact);
    if dt > limit || !dt.is_finite() || dt <= 0.0 {
        Err(UnstableStep {
            dt_s: dt,
            limit_s: limit,
            rayleigh_s: rayleigh,
            contact_s: contact,
        })
    } else {
        Ok(dt)
    }
}

/// The lightest mass a contact on an a x b x h floe of mass `m` sees: at its outermost sphere,
/// for a force normal to the plate, the rotation about both in-plane axes lightens it to
/// m / (1 + 3 (b-h)^2 / (b^2 + h^2) + 3 (a-h)^2 / (a^2 + h^2)) (up to m / 7).
pub fn floe_contact_mass(m: Real, a: Real, b: Real, h: Real) -> Real {
    m / (1.0 + 3.0 * (b - h).powi(2) / (b * b + h * h) + 3.0 * (a - h).powi(2) / (a * a + h * h))
}

/// The time scales behind a floe field's stable step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StepLimits {
    /// Rayleigh time of the spheres, s.
    pub rayleigh_s: Real,
    /// Shortest contact duration (lightest floes, stiffest pair, fastest impact), s.
    pub contact_s: Real,
    /// min(rayleigh, contact / 10), s.
    pub limit_s: Real,
}

impl StepLimits {
    /// Limits from a Rayleigh time and a contact duration.
    pub fn new(rayleigh_s: Real, contact_s: Real) -> Self {
        StepLimits {
            rayleigh_s,
            contact_s,
            limit_s: stable_limit(rayleigh_s, contact_s),
        }
    }

    /// The automatic step: `safety` times the limit.
    pub fn automatic(&self, safety: Real) -> Real {
        safety * self.limit_s
    }

    /// A requested step, if it is stable.
    pub fn check(&self, dt: Real) -> Result<Real, UnstableStep> {
        check_step(dt, self.rayleigh_s, self.contact_s)
    }
}
