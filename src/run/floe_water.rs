//! The water the floes of one speed feel: the scene's flow model, set up for the ship's
//! speed and start.

use super::prepared::{Prepared, check_replay};
use super::recordings::recording_source;
use crate::fluid::dawson::{DawsonFlow, SurfaceDomain};
use crate::fluid::hull_flow::HullFlow;
use crate::fluid::sampled::ShipFrameFlow;
use crate::fluid::ship_grid::ShipGrid;
use crate::fluid::{FlowField, FluidSample, SplitFlow, StillWater, WAKE_FRACTION_OF_SHIP_SPEED};
use crate::hull::ShipHull;
use crate::hull::waterplane::WaterplaneSection;
use crate::ice_field::IceField;
use crate::math::{Real, Vector2, Vector3};
use crate::scene::{Flow, FlowPart, RecordingsSource, Scene};
use crate::{Error, Result};

/// The scene's flow at `speed` for a ship whose AP starts at tank x `ap_x` and whose frame
/// origin (the AP on the centreline, [`crate::fluid::sampled::SHIP_FRAME`]) starts at tank
/// (x, y) `start`. A recording is checked against the run before it is replayed. The coupled
/// mode starts in still water: its driver sets the CFD's samples every CFD step.
pub(super) fn flow_at_speed(
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
    prepared: &Prepared,
    speed: Real,
    ap_x: Real,
    start: Vector2,
) -> Result<Box<dyn FlowField + Send>> {
    let potential = || -> Result<HullFlow> {
        let table = prepared
            .unit_flow
            .clone()
            .ok_or_else(|| Error::Setup("the potential flow was not prepared".into()))?;
        Ok(HullFlow::with_table(table, speed, ap_x))
    };
    Ok(match &scene.flow {
        Flow::Still | Flow::Openfoam(_) => Box::new(StillWater),
        Flow::Potential => Box::new(potential()?),
        Flow::Dawson => Box::new(wave_making(hull, field, prepared, speed, start)?),
        Flow::Recorded {
            path,
            shipped,
            fill_gaps,
            velocity,
            surface,
        } => {
            let source = recording_source(RecordingsSource::of(path, *shipped));
            let recording = prepared.recording(speed).ok_or_else(|| {
                Error::Setup(format!(
                    "no flow recorded at {speed} m/s in {source}: it holds {:?} m/s",
                    prepared.recorded_speeds()
                ))
            })?;
            check_replay(recording, &source, scene, hull, field)?;
            let mut flow = recording.replay(start);
            if *fill_gaps {
                let section = WaterplaneSection::new(&hull.mesh, hull.draft_m);
                flow.field.fill_water_gaps(|x, y| section.contains(x, y));
            }
            let part = |p: FlowPart| -> Result<Box<dyn FlowField + Send>> {
                Ok(match p {
                    FlowPart::Recorded => Box::new(flow.clone()),
                    FlowPart::Potential => Box::new(potential()?),
                    FlowPart::Dawson => Box::new(wave_making(hull, field, prepared, speed, start)?),
                })
            };
            if velocity == surface {
                part(*velocity)?
            } else {
                Box::new(SplitFlow {
                    velocity: BoxedFlow(part(*velocity)?),
                    surface: BoxedFlow(part(*surface)?),
                })
            }
        }
    })
}

/// The wave-making flow at `speed`, solved and sampled on a ship-frame grid at the floes'
/// depth (the double body's table: 5 cm nodes, 1.5 m around the hull), for a ship whose frame
/// origin starts at tank (x, y) `start`.
fn wave_making(
    hull: &ShipHull,
    field: &IceField,
    prepared: &Prepared,
    speed: Real,
    start: Vector2,
) -> Result<ShipFrameFlow> {
    let panels = prepared
        .wetted_panels
        .as_ref()
        .ok_or_else(|| Error::Setup("the hull's panels were not prepared".into()))?;
    let waterline = WaterplaneSection::new(&hull.mesh, hull.draft_m);
    let (margin, step) = (1.5, 0.05);
    let domain = SurfaceDomain {
        aft_m: margin + 0.2,
        ahead_m: margin + 0.2,
        half_width_m: 0.5 * hull.beam_m + margin + 0.2,
    };
    let flow = DawsonFlow::solve(panels, &waterline, &domain, speed)?;
    let depth = field.spec.water_sampling_depth_m();
    let section = WaterplaneSection::new(&hull.mesh, hull.draft_m - depth);
    let (lo, hi) = hull.mesh.bounds();
    let grid = ShipGrid::covering(
        lo.x - margin,
        hi.x + margin,
        0.0,
        0.5 * hull.beam_m + margin,
        step,
    );
    Ok(ShipFrameFlow {
        field: flow.sampled_field(grid, depth, |x, y| section.contains(x, y)),
        origin: start,
        t0: 0.0,
        velocity: Vector2::new(speed, 0.0),
        wake_speed_mps: WAKE_FRACTION_OF_SHIP_SPEED * speed,
    })
}

/// A boxed flow field as a flow field (the floes' force model is generic over its flow).
pub(super) struct BoxedFlow(pub(super) Box<dyn FlowField + Send>);

impl FlowField for BoxedFlow {
    fn sample(&self, p: &Vector3, t: Real) -> FluidSample {
        self.0.sample(p, t)
    }

    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.0.moving_at(p, t)
    }

    fn water_acceleration(&self, p: &Vector3, t: Real) -> Vector3 {
        self.0.water_acceleration(p, t)
    }
}
