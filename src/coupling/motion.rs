//! The hull zone's motion as both sides evaluate it (`coupling/PROTOCOL.md`, "The motion
//! object and the one-step lag"), and the map between the CFD frame and the tank frame.
//!
//! The CFD frame has its origin at the AP, on the centreline, on the calm waterline, with the
//! ship at rest; packice's tank frame has the AP at `ap_x0_m` at rest. The two differ by a
//! shift along x: axes and the calm level are the same.

use super::protocol::HullMotion;
use crate::math::{Real, Rotation, Vector3};
use crate::ship::{ShipBody, ShipState};

/// The map between the tank frame and the CFD frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CfdFrame {
    /// Tank x of the AP with the ship at rest, m.
    pub ap_x0_m: Real,
}

impl CfdFrame {
    /// A tank point in the CFD frame.
    pub fn to_cfd(&self, p: &Vector3) -> [Real; 3] {
        [p.x - self.ap_x0_m, p.y, p.z]
    }

    /// A CFD point in the tank frame.
    pub fn to_tank(&self, p: &[Real; 3]) -> Vector3 {
        Vector3::new(p[0] + self.ap_x0_m, p[1], p[2])
    }

    /// The motion that starts from `state` at CFD time `time_ref` with its velocities, for
    /// the ship `body` (whose G at rest is the rotation centre).
    pub fn motion(&self, body: &ShipBody, state: &ShipState, time_ref: Real) -> HullMotion {
        let rest = body.at_rest(self.ap_x0_m);
        HullMotion {
            time_ref,
            centre0: self.to_cfd(&rest.g),
            centre: self.to_cfd(&state.g),
            angles: state.angles.into(),
            velocity: state.v.into(),
            angular_rates: state.w.into(),
        }
    }
}

impl HullMotion {
    /// The rotation centre at CFD time `t`, CFD frame.
    pub fn centre_at(&self, t: Real) -> Vector3 {
        Vector3::from(self.centre) + Vector3::from(self.velocity) * (t - self.time_ref)
    }

    /// Roll, pitch and yaw at CFD time `t`.
    pub fn angles_at(&self, t: Real) -> Vector3 {
        Vector3::from(self.angles) + Vector3::from(self.angular_rates) * (t - self.time_ref)
    }

    /// The rotation at CFD time `t`: Rz(yaw) Ry(pitch) Rx(roll).
    pub fn rotation_at(&self, t: Real) -> Rotation {
        let a = self.angles_at(t);
        Rotation::from_euler_angles(a.x, a.y, a.z)
    }

    /// Where the zone's point of rest position `x0` (CFD frame) is at CFD time `t`.
    pub fn point_at(&self, x0: &Vector3, t: Real) -> Vector3 {
        self.centre_at(t) + self.rotation_at(t) * (x0 - Vector3::from(self.centre0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motion_extrapolates_at_constant_velocity_and_rotates_about_the_centre() {
        let m = HullMotion {
            time_ref: 1.0,
            centre0: [2.0, 0.0, -0.1],
            centre: [2.5, 0.0, -0.12],
            angles: [0.0, 0.01, 0.0],
            velocity: [1.0, 0.0, 0.02],
            angular_rates: [0.0, -0.01, 0.0],
        };
        // At the reference time the centre is where it was sent.
        assert_eq!(
            m.point_at(&Vector3::new(2.0, 0.0, -0.1), 1.0),
            Vector3::from(m.centre)
        );
        // A second later: moved by the velocity, level again (the pitch rate undid the pitch).
        let p = m.point_at(&Vector3::new(3.0, 0.0, -0.1), 2.0);
        assert!((p - Vector3::new(4.5, 0.0, -0.1)).norm() < 1e-15, "{p}");
        // Pitch bow down positive: a point ahead of the centre goes down.
        let q = m.point_at(&Vector3::new(3.0, 0.0, -0.1), 1.0);
        assert!((q.z - (-0.12 - 0.01_f64.sin())).abs() < 1e-15, "{q}");
    }
}
