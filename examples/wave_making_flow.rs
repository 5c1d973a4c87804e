//! Writes the wave-making flow (`flow.model = "dawson"`) around `quick`'s hull at one speed in
//! the recording format, so that the tools that read recordings compare it with the CFD's:
//!
//! ```sh
//! cargo run --release --example wave_making_flow -- 1.304 /tmp/dawson/flow_U1.304.json
//! packice flow-lines quick --speed 1.304 --recording /tmp/dawson --out dawson.csv
//! ```

use anyhow::{Context, Result};

use packice::fluid::dawson::{DawsonFlow, SurfaceDomain};
use packice::fluid::panel::wetted_panels;
use packice::fluid::sampled::{
    RECORDING_FORMAT, RECORDING_VERSION, RecordedHull, Recording, SHIP_FRAME,
};
use packice::fluid::ship_grid::ShipGrid;
use packice::hull::waterplane::WaterplaneSection;
use packice::ice_field::FieldSpec;
use packice::run::world;
use packice::scene;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: wave_making_flow SPEED_MPS OUT.json";
    let speed: f64 = args.next().context(usage)?.parse().context(usage)?;
    let out = std::path::PathBuf::from(args.next().context(usage)?);
    let loaded = scene::load("quick")?;
    let hull = world::ship_hull(&loaded)?.context("quick has a hull")?;
    let panels = wetted_panels(&world::panel_mesh(&hull)?, hull.draft_m);
    let waterline = WaterplaneSection::new(&hull.mesh, hull.draft_m);
    // As a run solves it (src/run/floe_water.rs).
    let margin = 1.5;
    let domain = SurfaceDomain {
        aft_m: margin + 0.2,
        ahead_m: margin + 0.2,
        half_width_m: 0.5 * hull.beam_m + margin + 0.2,
    };
    let started = std::time::Instant::now();
    let flow = DawsonFlow::solve(&panels, &waterline, &domain, speed)?;
    let depth = FieldSpec::from_scene(&loaded.scene).water_sampling_depth_m();
    let section = WaterplaneSection::new(&hull.mesh, hull.draft_m - depth);
    let (lo, hi) = hull.mesh.bounds();
    let grid = ShipGrid::covering(
        lo.x - margin,
        hi.x + margin,
        0.0,
        0.5 * hull.beam_m + margin,
        0.05,
    );
    let field = flow.sampled_field(grid, depth, |x, y| section.contains(x, y));
    println!(
        "{} hull and {} surface panels, solved and sampled in {:.1} s",
        flow.hull_panels,
        flow.surface_panels,
        started.elapsed().as_secs_f64()
    );
    let recording = Recording {
        format: RECORDING_FORMAT.into(),
        version: RECORDING_VERSION,
        scene: "quick (wave-making flow)".into(),
        speed_mps: speed,
        frame: SHIP_FRAME.into(),
        hull: RecordedHull::of(&hull),
        grid,
        below_surface_m: depth,
        max_extra_depth_m: 0.0,
        mirrored: true,
        window_s: (0.0, 0.0),
        steps: 1,
        velocity: field
            .velocity
            .iter()
            .map(|v| v.map(|v| [v.x, v.y, v.z]))
            .collect(),
        surface_z: field.surface_z.clone(),
    };
    recording.write(&out)?;
    println!("wrote {}", out.display());
    Ok(())
}
