//! The water around the floes (one-way coupling, paper §1.3: the ice does not change the flow).
//!
//! A flow model is a [`FlowField`]: the fluid velocity, the free-surface height and the
//! water's horizontal acceleration at a point. [`floe_forces::FloeFluidForces`] turns any flow
//! field into forces on the floes (buoyancy, form drag, skin friction, heave/roll/pitch
//! damping, the pressure-gradient force), so every flow model feeds the same force model:
//! still water, a uniform current, the potential flow around the hull, or values sampled by
//! OpenFOAM.

pub mod dawson;
pub mod floe_forces;
pub mod flow_lines;
pub mod gap_fill;
pub mod hull_flow;
pub mod panel;
pub mod sampled;
pub mod ship_grid;
pub mod shipped;

use crate::math::{Real, Vector3};

/// A ship's flow wakes a sleeping floe where the water moves faster than this fraction of
/// the ship's speed: the one wake rule of the panel flow, the recorded flows and the live
/// CFD's samples.
pub const WAKE_FRACTION_OF_SHIP_SPEED: Real = 0.01;

/// What the floe force model needs to know about the water at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidSample {
    /// Fluid velocity, m/s.
    pub velocity: Vector3,
    /// Height of the free surface above the calm level, m.
    pub surface_z: Real,
}

/// A flow model.
pub trait FlowField: Sync {
    /// The water at horizontal position (x, y) of the tank frame at time `t`.
    fn sample(&self, p: &Vector3, t: Real) -> FluidSample;

    /// Whether the water at `p` moves at time `t` (used to wake sleeping floes).
    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.sample(p, t).velocity != Vector3::zeros()
    }

    /// The horizontal acceleration of the water at `p` (z = 0), m/s^2: by Euler's equation
    /// the horizontal pressure gradient's, -grad_h p / rho_w, which pushes a floe as it pushes
    /// the water it displaces (see `docs/dem.md`, "The pressure-gradient force"). A flow with
    /// a free surface gives it from the surface's slope, -g grad eta (the pressure below a
    /// shallow floe is hydrostatic from the local surface); a rigid-lid flow from its own
    /// velocity field, Du/Dt. Zero by default (steady, uniform water under a level surface).
    fn water_acceleration(&self, _p: &Vector3, _t: Real) -> Vector3 {
        Vector3::zeros()
    }
}

/// Calm water: no current, flat surface at z = 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StillWater;

impl FlowField for StillWater {
    fn sample(&self, _: &Vector3, _: Real) -> FluidSample {
        FluidSample {
            velocity: Vector3::zeros(),
            surface_z: 0.0,
        }
    }

    fn moving_at(&self, _: &Vector3, _: Real) -> bool {
        false
    }
}

/// A uniform current with a flat surface at z = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformCurrent {
    /// Current velocity, m/s.
    pub velocity: Vector3,
}

impl FlowField for UniformCurrent {
    fn sample(&self, _: &Vector3, _: Real) -> FluidSample {
        FluidSample {
            velocity: self.velocity,
            surface_z: 0.0,
        }
    }
}

/// A uniform current under a level rigid lid, accelerating uniformly from `velocity` at
/// t = 0 (the horizontal pressure gradient -rho_w a drives it): an analytic case of the
/// pressure-gradient force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AcceleratingCurrent {
    /// Velocity at t = 0, m/s.
    pub velocity: Vector3,
    /// Horizontal acceleration, m/s^2.
    pub acceleration: Vector3,
}

impl FlowField for AcceleratingCurrent {
    fn sample(&self, _: &Vector3, t: Real) -> FluidSample {
        FluidSample {
            velocity: self.velocity + self.acceleration * t,
            surface_z: 0.0,
        }
    }

    fn water_acceleration(&self, _: &Vector3, _: Real) -> Vector3 {
        Vector3::new(self.acceleration.x, self.acceleration.y, 0.0)
    }
}

/// The water of two flow models in one: the velocity of `velocity`, and the free surface with
/// the pressure gradient under it of `surface` (to tell which part of a flow moves a result,
/// e.g. a recording's velocity under the double body's rigid lid). It wakes a floe where
/// either moves.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitFlow<V, S> {
    /// The flow whose velocity the floes feel.
    pub velocity: V,
    /// The flow whose surface height and pressure gradient the floes feel.
    pub surface: S,
}

impl<V: FlowField, S: FlowField> FlowField for SplitFlow<V, S> {
    fn sample(&self, p: &Vector3, t: Real) -> FluidSample {
        FluidSample {
            velocity: self.velocity.sample(p, t).velocity,
            surface_z: self.surface.sample(p, t).surface_z,
        }
    }

    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.velocity.moving_at(p, t) || self.surface.moving_at(p, t)
    }

    fn water_acceleration(&self, p: &Vector3, t: Real) -> Vector3 {
        self.surface.water_acceleration(p, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_flow_takes_the_velocity_of_one_flow_and_the_surface_of_the_other() {
        let current = UniformCurrent {
            velocity: Vector3::new(0.3, -0.1, 0.0),
        };
        let accelerating = AcceleratingCurrent {
            velocity: Vector3::new(-1.0, 2.0, 0.0),
            acceleration: Vector3::new(0.5, 0.25, 0.0),
        };
        let p = Vector3::new(1.0, 2.0, -0.01);
        let split = SplitFlow {
            velocity: current,
            surface: accelerating,
        };
        assert_eq!(split.sample(&p, 2.0).velocity, current.velocity);
        assert_eq!(split.water_acceleration(&p, 2.0), accelerating.acceleration);
        let swapped = SplitFlow {
            velocity: accelerating,
            surface: current,
        };
        assert_eq!(
            swapped.sample(&p, 2.0).velocity,
            Vector3::new(0.0, 2.5, 0.0)
        );
        assert_eq!(swapped.water_acceleration(&p, 2.0), Vector3::zeros());
        // The surface height is the surface flow's; either flow's motion wakes a floe.
        assert_eq!(split.sample(&p, 0.0).surface_z, 0.0);
        let calm = SplitFlow {
            velocity: StillWater,
            surface: StillWater,
        };
        assert!(!calm.moving_at(&p, 0.0));
        let moving = SplitFlow {
            velocity: StillWater,
            surface: current,
        };
        assert!(moving.moving_at(&p, 0.0));
    }
}
