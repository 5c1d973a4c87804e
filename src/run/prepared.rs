//! What every speed of a run shares, computed once: the flow per unit speed or the recorded
//! flows, and the check that a recording can be replayed.

use std::sync::Arc;

use super::recordings::{load_recordings, recording_at};
use super::world;
use crate::fluid::hull_flow::UnitFlowTable;
use crate::fluid::panel::{Panel, PanelSolution, wetted_panels};
use crate::fluid::sampled::{RecordedHull, Recording};
use crate::hull::ShipHull;
use crate::ice_field::IceField;
use crate::math::Real;
use crate::scene::{DofMode, Scene};
use crate::{Error, Result};

/// What every speed of a run shares, computed once: the flow per unit speed.
pub struct Prepared {
    /// The potential flow around the hull per unit speed, if the scene's flow model needs it.
    pub unit_flow: Option<Arc<UnitFlowTable>>,
    /// The recorded flows, if the scene replays them.
    pub recordings: Vec<Recording>,
    /// The hull's wetted panels, if the scene's flow is solved for each speed (the
    /// wave-making flow).
    pub wetted_panels: Option<Vec<Panel>>,
}

impl Prepared {
    /// Solves and tabulates what the scene's flow model needs.
    pub fn new(scene: &Scene, hull: &ShipHull, field: &IceField) -> Result<Self> {
        let unit_flow = match &scene.flow {
            flow if flow.needs_potential() => {
                let panels = wetted_panels(&world::panel_mesh(hull)?, hull.draft_m);
                let solution = PanelSolution::solve(panels, true);
                // The double-body surface is the calm level.
                let depth = field.spec.water_sampling_depth_m();
                Some(Arc::new(UnitFlowTable::new(&solution, depth, 1.5, 0.05)))
            }
            _ => None,
        };
        let recordings = match scene.flow.recordings_source() {
            Some(source) => load_recordings(source)?,
            None => Vec::new(),
        };
        let wetted_panels = match &scene.flow {
            flow if flow.needs_wave_making() => {
                Some(wetted_panels(&world::panel_mesh(hull)?, hull.draft_m))
            }
            _ => None,
        };
        Ok(Prepared {
            unit_flow,
            recordings,
            wetted_panels,
        })
    }

    /// The recording made at `speed`, if there is one.
    pub fn recording(&self, speed: Real) -> Option<&Recording> {
        recording_at(&self.recordings, speed)
    }

    /// The speeds recorded, m/s.
    pub fn recorded_speeds(&self) -> Vec<Real> {
        self.recordings.iter().map(|r| r.speed_mps).collect()
    }
}

/// Why `recording` cannot be replayed in this run, if it cannot: a replay sails the recorded
/// hull straight along +x at the recorded speed from t = 0, with the samples at the floes'
/// depth below the surface.
pub(super) fn check_replay(
    recording: &Recording,
    source: &str,
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
) -> Result<()> {
    let refuse = |why: String| {
        Err(Error::Setup(format!(
            "the flow recorded in {source} (scene `{}`) cannot be replayed here: {why}",
            recording.scene
        )))
    };
    if let Some(m) = recording.hull.mismatch(&RecordedHull::of(hull)) {
        return refuse(format!("it was recorded around another hull ({m})"));
    }
    let depth = field.spec.water_sampling_depth_m();
    let gap = (recording.below_surface_m - depth).abs();
    if gap.is_nan() || gap > 1e-9 {
        return refuse(format!(
            "it was sampled {} m below the surface, this run's floes float with their centre \
             {depth} m below it (another ice thickness or density)",
            recording.below_surface_m
        ));
    }
    if let Some(ship) = &scene.ship {
        let d = &ship.dof;
        let straight = [
            ("surge", d.surge, DofMode::Prescribed),
            ("sway", d.sway, DofMode::Fixed),
            ("yaw", d.yaw, DofMode::Fixed),
        ];
        for (name, mode, needed) in straight {
            if mode != needed {
                return refuse(format!(
                    "a replay sails straight at the recorded speed, and the scene's ship has \
                     {name} `{mode:?}` (it needs `{needed:?}`)"
                ));
            }
        }
    }
    Ok(())
}
