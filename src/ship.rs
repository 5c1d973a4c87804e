//! The ship as a rigid body with six degrees of freedom, each fixed, prescribed or free
//! (OpenFOAM's sixDoF keeps state, restraints and constraints apart; so does this module: the
//! state is [`ShipState`], the body with its restoring and damping is [`ShipBody`], the modes
//! come from the scene).
//!
//! Frames: the hull mesh is in the body frame (x from the AP, z from the keel). The ship's
//! pose in the tank frame is given by its centre of gravity G (tank coordinates) and the
//! rotation angles roll, pitch (bow down positive) and yaw about G. The angles are integrated
//! independently with the principal moments, which holds for the small angles of a resistance
//! run (heave and pitch free, surge prescribed); large coupled rotations are out of scope.
//!
//! Forces on the free degrees of freedom: gravity, the hydrostatic buoyancy of the hull at its
//! current pose (from the mesh, `hydrostatics`), linear damping (a fraction of critical, the
//! hull's wave radiation not being modelled) and the ice contact force and moment.

use crate::hull::HullMesh;
use crate::hydrostatics::{self, Particulars};
use crate::math::{GRAVITY_MPS2, Real, Rotation, Vector2, Vector3};
use crate::scene::{DofMode, DofModes};

/// Default radii of gyration as fractions of B (roll) and Lpp (pitch, yaw): 0.35 B and
/// 0.25 Lpp, the usual values for merchant hulls (e.g. ITTC 7.5-02-07-02.1).
pub const ROLL_GYRADIUS_PER_BEAM: Real = 0.35;
/// See [`ROLL_GYRADIUS_PER_BEAM`].
pub const PITCH_GYRADIUS_PER_LENGTH: Real = 0.25;

/// Mass properties and modes of the ship.
#[derive(Clone, Debug)]
pub struct ShipBody {
    /// Mass, kg.
    pub mass_kg: Real,
    /// Principal moments of inertia about G (roll, pitch, yaw), kg m^2.
    pub inertia: Vector3,
    /// G in the body frame, m.
    pub cog_body: Vector3,
    /// Design draft, m (the keel at z = -T in the tank frame at rest, level).
    pub draft_m: Real,
    /// Reference lengths for the hydrostatics.
    pub particulars: Particulars,
    /// Degree-of-freedom modes.
    pub modes: DofModes,
    /// Prescribed surge speed, m/s.
    pub speed_mps: Real,
    /// Linear damping of heave, roll and pitch as a fraction of critical.
    pub damping_ratio: Real,
    /// Hydrostatic stiffness at the design draft: heave rho g A_wp (N/m), roll and pitch
    /// rho g V GM (N m/rad).
    pub stiffness: Vector3,
}

/// The ship's state in the tank frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShipState {
    /// Position of G, m.
    pub g: Vector3,
    /// Roll, pitch (bow down positive), yaw, rad.
    pub angles: Vector3,
    /// Velocity of G, m/s.
    pub v: Vector3,
    /// Angular rates, rad/s.
    pub w: Vector3,
}

impl ShipBody {
    /// A ship floating level at `draft_m` with G at LCB (so that it floats level) and KG
    /// `kg_m`; mass from the displacement.
    #[allow(clippy::too_many_arguments)]
    pub fn floating_at_design(
        mesh: &HullMesh,
        particulars: Particulars,
        draft_m: Real,
        kg_m: Real,
        water_density_kg_m3: Real,
        modes: DofModes,
        speed_mps: Real,
        damping_ratio: Real,
    ) -> Self {
        let h =
            hydrostatics::hydrostatics(mesh, particulars, draft_m, 0.0, water_density_kg_m3, kg_m);
        let m = h.displacement_kg;
        let weight = m * GRAVITY_MPS2;
        let (kxx, kyy) = (
            ROLL_GYRADIUS_PER_BEAM * particulars.beam_m,
            PITCH_GYRADIUS_PER_LENGTH * particulars.lpp_m,
        );
        ShipBody {
            mass_kg: m,
            inertia: Vector3::new(m * kxx * kxx, m * kyy * kyy, m * kyy * kyy),
            cog_body: Vector3::new(h.lcb_m, 0.0, kg_m),
            draft_m,
            particulars,
            modes,
            speed_mps,
            damping_ratio,
            stiffness: Vector3::new(
                water_density_kg_m3 * GRAVITY_MPS2 * h.waterplane_area_m2,
                weight * h.gm_t_m,
                weight * h.gm_l_m,
            ),
        }
    }

    /// Tank (x, y) of the ship frame's origin in `state`: the AP on the centreline, taken as
    /// G's (x, y) less G's body x. This is the contract between a recording and its replay
    /// ([`crate::fluid::sampled::SHIP_FRAME`]): the coupled mode records its samples and a
    /// replay places them about this point.
    pub fn frame_origin(&self, state: &ShipState) -> Vector2 {
        Vector2::new(state.g.x - self.cog_body.x, state.g.y)
    }

    /// The state at rest at the design draft with the AP at tank x = `ap_x_m`.
    pub fn at_rest(&self, ap_x_m: Real) -> ShipState {
        ShipState {
            g: Vector3::new(
                ap_x_m + self.cog_body.x,
                0.0,
                self.cog_body.z - self.draft_m,
            ),
            angles: Vector3::zeros(),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        }
    }

    /// The state at rest with the AP at tank x = `ap_x_m` (at rest), G then raised by
    /// `heave_m` and the hull pitched by `pitch_rad` about G (bow down positive): a ship
    /// starting at a sinkage and trim.
    pub fn at_pose(&self, ap_x_m: Real, heave_m: Real, pitch_rad: Real) -> ShipState {
        let mut s = self.at_rest(ap_x_m);
        s.g.z += heave_m;
        s.angles.y = pitch_rad;
        s
    }

    /// Body-to-tank rotation for the state's angles.
    pub fn rotation(&self, s: &ShipState) -> Rotation {
        Rotation::from_euler_angles(s.angles.x, s.angles.y, s.angles.z)
    }

    /// Tank position of a body-frame point.
    pub fn to_tank(&self, s: &ShipState, body: &Vector3) -> Vector3 {
        s.g + self.rotation(s) * (body - self.cog_body)
    }

    /// Buoyancy force and its moment about G at the state's pose (tank frame).
    pub fn hydrostatic(&self, mesh: &HullMesh, s: &ShipState, rho: Real) -> (Vector3, Vector3) {
        // The waterplane in body coordinates: the body point whose tank z is 0 above x_ref.
        let r = self.rotation(s);
        let up_body = r.inverse_transform_vector(&Vector3::z());
        let x_ref = 0.5 * self.particulars.lpp_m;
        // Solve tank_z(x_ref, 0, z) = 0 for z along the body z axis.
        let tank_z = |z: Real| self.to_tank(s, &Vector3::new(x_ref, 0.0, z)).z;
        let (z0, z1) = (tank_z(0.0), tank_z(1.0));
        let t_mid = -z0 / (z1 - z0);
        let trim = (-up_body.x / up_body.z).atan();
        let (volume, centre) = hydrostatics::buoyancy(mesh, self.particulars, t_mid, trim);
        let f = Vector3::new(0.0, 0.0, rho * GRAVITY_MPS2 * volume);
        let b = self.to_tank(s, &Vector3::new(centre.x, 0.0, centre.z));
        (f, (b - s.g).cross(&f))
    }

    /// Advances the state by `dt` under the hydrostatic, gravity, damping and `external`
    /// (force, moment about G) loads. Prescribed surge moves at the speed; fixed DOFs stay.
    pub fn step(
        &self,
        mesh: &HullMesh,
        s: &mut ShipState,
        rho: Real,
        external: (Vector3, Vector3),
        dt: Real,
    ) {
        let (fb, mb) = self.hydrostatic(mesh, s, rho);
        let weight = Vector3::new(0.0, 0.0, -self.mass_kg * GRAVITY_MPS2);
        let mut f = fb + weight + external.0;
        let mut m = mb + external.1;
        // Linear damping as a fraction of critical for heave, roll and pitch.
        let zeta = self.damping_ratio;
        f.z -= 2.0 * zeta * (self.stiffness.x * self.mass_kg).sqrt() * s.v.z;
        for k in 0..2 {
            let k_rot = self.stiffness[k + 1].max(0.0);
            m[k] -= 2.0 * zeta * (k_rot * self.inertia[k]).sqrt() * s.w[k];
        }
        // Symplectic Euler: velocities, then positions with the new velocities.
        self.kick(s, f, m, dt, self.speed_mps, &Inertia::of(self));
        Self::drift(s, dt);
    }

    /// The six modes in the order surge, sway, heave, roll, pitch, yaw.
    pub fn mode_list(&self) -> [DofMode; 6] {
        [
            self.modes.surge,
            self.modes.sway,
            self.modes.heave,
            self.modes.roll,
            self.modes.pitch,
            self.modes.yaw,
        ]
    }

    /// Updates the velocities over `dt` under the total force `f` and moment `m` about G
    /// (tank frame), with the masses and moments of inertia `inertia` of the free degrees of
    /// freedom; prescribed surge moves at `surge_mps`, prescribed or fixed others stay still.
    pub fn kick(
        &self,
        s: &mut ShipState,
        f: Vector3,
        m: Vector3,
        dt: Real,
        surge_mps: Real,
        inertia: &Inertia,
    ) {
        let modes = self.mode_list();
        for k in 0..3 {
            match modes[k] {
                DofMode::Fixed => s.v[k] = 0.0,
                DofMode::Prescribed => s.v[k] = if k == 0 { surge_mps } else { 0.0 },
                DofMode::Free => s.v[k] += dt * f[k] / inertia.mass_kg[k],
            }
            match modes[k + 3] {
                DofMode::Fixed | DofMode::Prescribed => s.w[k] = 0.0,
                DofMode::Free => s.w[k] += dt * m[k] / inertia.moment_kg_m2[k],
            }
        }
    }

    /// Moves the pose over `dt` with the current velocities.
    pub fn drift(s: &mut ShipState, dt: Real) {
        s.g += s.v * dt;
        s.angles += s.w * dt;
    }
}

/// The mass of each translation and the moment of inertia of each rotation that a force
/// accelerates (the body's own, or with an added-mass estimate in the coupled mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Surge, sway, heave, kg.
    pub mass_kg: Vector3,
    /// Roll, pitch, yaw about G, kg m^2.
    pub moment_kg_m2: Vector3,
}

impl Inertia {
    /// The body's own.
    pub fn of(body: &ShipBody) -> Self {
        Inertia {
            mass_kg: Vector3::repeat(body.mass_kg),
            moment_kg_m2: body.inertia,
        }
    }
}
