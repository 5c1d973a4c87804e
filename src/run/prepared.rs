//! What every speed of a run shares, computed once: the flow per unit speed or the recorded
//! flows, and the check that a recording can be replayed.

use std::sync::{Arc, Mutex, OnceLock};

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

/// The double-body flows per unit speed tabulated so far, for the runs of one process that
/// share them (a study's, whose runs differ in a knob or a field but mostly not in the hull):
/// a flow is solved once per wetted hull and sampling depth, the rest reuse it. The table is
/// a function of those alone, so a reused one is the one a run would make, to the bit.
#[derive(Default)]
pub struct UnitFlows {
    made: Mutex<Vec<(UnitFlowKey, Arc<SolvedOnce>)>>,
}

/// A flow's table, filled by the first run that asks for it.
type SolvedOnce = OnceLock<Arc<UnitFlowTable>>;

/// What a tabulated double-body flow depends on: the wetted panels and the depth, m.
#[derive(PartialEq)]
struct UnitFlowKey {
    panels: Vec<Panel>,
    depth_m: Real,
}

impl UnitFlows {
    /// The flow per unit speed around `panels` at `depth_m` below the calm surface: the one
    /// tabulated already, else solved and tabulated now (a run asking for it meanwhile waits
    /// for it).
    fn get(&self, panels: Vec<Panel>, depth_m: Real) -> Arc<UnitFlowTable> {
        let key = UnitFlowKey { panels, depth_m };
        let cell = {
            let mut made = self.made.lock().unwrap_or_else(|e| e.into_inner());
            match made.iter().find(|(k, _)| *k == key) {
                Some((_, cell)) => Arc::clone(cell),
                None => {
                    let cell = Arc::new(SolvedOnce::new());
                    made.push((
                        UnitFlowKey {
                            panels: key.panels.clone(),
                            depth_m,
                        },
                        Arc::clone(&cell),
                    ));
                    cell
                }
            }
        };
        Arc::clone(cell.get_or_init(|| {
            let solution = PanelSolution::solve(key.panels, true);
            // The double-body surface is the calm level.
            Arc::new(UnitFlowTable::new(&solution, depth_m, 1.5, 0.05))
        }))
    }

    /// How many flows were solved.
    pub fn solved(&self) -> usize {
        let made = self.made.lock().unwrap_or_else(|e| e.into_inner());
        made.iter().filter(|(_, cell)| cell.get().is_some()).count()
    }
}

impl Prepared {
    /// Solves and tabulates what the scene's flow model needs.
    pub fn new(scene: &Scene, hull: &ShipHull, field: &IceField) -> Result<Self> {
        Prepared::sharing(scene, hull, field, &UnitFlows::default())
    }

    /// As [`Prepared::new`], taking the double-body flow from `flows` where it was solved
    /// already (and leaving it there when it was not).
    pub fn sharing(
        scene: &Scene,
        hull: &ShipHull,
        field: &IceField,
        flows: &UnitFlows,
    ) -> Result<Self> {
        let unit_flow = match &scene.flow {
            flow if flow.needs_potential() => {
                let panels = wetted_panels(&world::panel_mesh(hull)?, hull.draft_m);
                Some(flows.get(panels, field.spec.water_sampling_depth_m()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::panel::icosphere;
    use crate::math::{Point3, Vector3};

    /// The lower half of a sphere of radius `r` m centred on the calm surface, as wetted panels.
    fn half_sphere(r: Real) -> Vec<Panel> {
        icosphere(Point3::new(0.0, 0.0, 0.0), r, 1)
            .into_iter()
            .filter(|p| p.centroid.z < 0.0)
            .collect()
    }

    #[test]
    fn a_double_body_flow_is_solved_once_per_hull_and_depth_and_is_the_one_a_run_makes() {
        let flows = UnitFlows::default();
        let first = flows.get(half_sphere(0.1), 0.01);
        let again = flows.get(half_sphere(0.1), 0.01);
        assert!(Arc::ptr_eq(&first, &again));
        assert_eq!(flows.solved(), 1);
        // Another depth or another hull is another flow.
        let deeper = flows.get(half_sphere(0.1), 0.02);
        let bigger = flows.get(half_sphere(0.12), 0.01);
        assert!(!Arc::ptr_eq(&first, &deeper) && !Arc::ptr_eq(&first, &bigger));
        assert_eq!(flows.solved(), 3);
        // The shared table is the one solved alone, to the bit.
        let alone = UnitFlows::default().get(half_sphere(0.1), 0.01);
        for (x, y) in [(0.12, 0.0), (0.0, 0.15), (-0.3, 0.2)] {
            assert_eq!(first.unit_velocity(x, y), alone.unit_velocity(x, y));
            assert_ne!(first.unit_velocity(x, y), Vector3::zeros());
        }
    }
}
