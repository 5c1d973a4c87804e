//! The solver's hello (`coupling/PROTOCOL.md`, "hello"): its protocol and hull patches
//! checked, a half mesh only for a ship whose sway, roll and yaw are fixed; then the welcome
//! with the first motion and sample points.

use super::sample_points::sample_layout;
use super::{Answer, CoupledSpeed, refusal};
use crate::coupling::protocol::{
    self, Body, Hello, HullMotion, Message, NamedArray, SurfaceProbe, Symmetry,
};
use crate::scene::{DofMode, DofModes};

impl CoupledSpeed {
    pub(super) fn welcome(&mut self, version: u32, hello: &Hello) -> Answer {
        let checked = protocol::check_hello(version, hello, &self.cfg.hull_patch)
            .and_then(|()| half_mesh_dofs(hello.symmetry, &self.dofs))
            .and_then(|()| fresh_start(hello));
        if let Err(reason) = checked {
            return Answer::Last(refusal(&reason), format!("refused the solver: {reason}"));
        }
        self.welcomed = true;
        self.symmetry = hello.symmetry;
        if hello.symmetry == Symmetry::Y0 {
            self.layout = sample_layout(
                &self.cfg,
                self.layout.grid,
                true,
                self.layout.below_surface_m,
            );
        }
        self.solver = (hello.solver.clone(), hello.ranks);
        self.t0_cfd = hello.time;
        self.t_ref_cfd = hello.time;
        if let (Some(zone_max), Some(domain_max)) = (hello.zone_max, hello.domain_max) {
            self.zone_room_x = Some(domain_max[0] - zone_max[0]);
        }
        let body = self.runner.body();
        let motion = self
            .frame
            .motion(body, &self.runner.progress.ship, hello.time);
        let points = self.next_points(0.0);
        self.last_motion = Some(motion);
        Answer::Continue(self.welcome_message(motion, points))
    }

    /// The welcome with the first `motion` and `points`: the conventions, the scene and
    /// where to look for the surface.
    pub(super) fn welcome_message(&self, motion: HullMotion, points: NamedArray) -> Message {
        let range = self.cfg.surface_range_m.get();
        Message::new(Body::Welcome {
            units: protocol::UNITS.into(),
            frame: protocol::FRAME.into(),
            scene: self.scene_name.clone(),
            surface: SurfaceProbe {
                z_min: -range,
                z_max: range,
                n: self.cfg.surface_probes,
            },
            motion,
        })
        .with(points)
    }
}

/// Why a fresh run cannot answer this solver, if it cannot: one restarted from a written
/// time (its index is not 0) continues a run that only `packice serve --resume` can.
fn fresh_start(hello: &Hello) -> std::result::Result<(), String> {
    if hello.index == 0 {
        return Ok(());
    }
    Err(format!(
        "the solver restarted from step {} (t = {} s): continue its packice run with \
         `packice serve --resume {}` in the run's output folder (foam_case/Allrun --resume \
         does both), or start the case afresh",
        hello.index, hello.time, hello.index
    ))
}

/// Why a half mesh cannot serve a ship of these degrees of freedom, if it cannot: its
/// symmetry plane holds the hull upright on the centreline, so sway, roll and yaw must be
/// fixed.
fn half_mesh_dofs(symmetry: Symmetry, dofs: &DofModes) -> std::result::Result<(), String> {
    if symmetry != Symmetry::Y0 {
        return Ok(());
    }
    let free: Vec<&str> = [("sway", dofs.sway), ("roll", dofs.roll), ("yaw", dofs.yaw)]
        .into_iter()
        .filter(|(_, m)| *m != DofMode::Fixed)
        .map(|(name, _)| name)
        .collect();
    if free.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "the CFD mesh is a half tank (symmetry plane y = 0), but the scene's ship has {} \
             not fixed: set them `fixed` in [ship.dof], or mesh the whole tank",
            free.join(", ")
        ))
    }
}
