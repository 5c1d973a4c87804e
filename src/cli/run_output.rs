//! What `packice run` and `packice serve` write of a speed in its run folder: the frames
//! (floes and hull as VTK with their `.pvd` collection, the top view as PNG) and the time
//! series, and the results table they print at the end.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

use packice::hull::ShipHull;
use packice::ice_field::IceField;
use packice::math::{Real, Vector3};
use packice::output::Activity;
use packice::output::run_view;
use packice::output::vtk;
use packice::run::checkpoint::{FrameEntry, FrameLog};
use packice::run::prepared::Prepared;
use packice::run::speed::SpeedRunner;
use packice::run::speed_record::SpeedRun;
use packice::scene::Scene;

use super::run_folder::Summary;

/// What one speed needs from its run (`packice run` or `packice serve`): the scene's parts
/// it runs on, and where and how often it writes.
pub(super) struct Shared<'a> {
    pub(super) scene: &'a Scene,
    pub(super) hull: &'a ShipHull,
    pub(super) field: &'a IceField,
    pub(super) prepared: &'a Prepared,
    pub(super) duration: Option<Real>,
    pub(super) out: &'a Path,
    pub(super) checkpoint_every_s: Real,
}

/// Writes the next frame of a speed: floes and hull as VTK (and the `.pvd` collection
/// anew), the top view as PNG.
pub(super) fn write_frame(
    shared: &Shared,
    runner: &SpeedRunner,
    dir: &Path,
    tag: &str,
    frames: &mut FrameLog,
) -> Result<()> {
    let s = shared.scene;
    let k = frames.written;
    frames.written += 1;
    let t = runner.sim.time;
    let pose = runner.hull_pose();
    if s.output.vtk {
        let floes = format!("floes_{k:04}.vtp");
        let hull = format!("hull_{k:04}.vtp");
        vtk::write_floe_frame(&runner.sim, shared.field, &dir.join(&floes))?;
        let load = vtk::HullLoad {
            time_s: t,
            ice_force_n: runner.sim.hull_forces.force,
            contacts: runner.sim.hull_forces.contacts,
        };
        vtk::write_mesh(&shared.hull.mesh, &pose, Some(&load), &dir.join(&hull))?;
        for (part, file) in [(0, floes), (1, hull)] {
            frames.entries.push(FrameEntry {
                time_s: t,
                part,
                file: format!("frames/{tag}/{file}"),
            });
        }
        // The collection is current after every frame, so that a long run can be watched.
        vtk::write_pvd(
            &frames.entries,
            &shared.out.join(format!("frames_{tag}.pvd")),
        )?;
    }
    if s.output.png {
        let outline = run_view::waterline_outline(&shared.hull.mesh, shared.hull.draft_m, &pose);
        let bow = runner.bow_x_m();
        let length = shared.hull.mesh.bounds().1.x - shared.hull.mesh.bounds().0.x;
        let half = 0.5 * s.tank.width_m.get();
        let x = (
            (bow - length - 2.0).max(0.0),
            (bow + 2.0).min(s.tank.length_m.get()),
        );
        let activity: Vec<Activity> = (0..runner.sim.bodies.len())
            .map(|i| Activity::of(&runner.sim, i))
            .collect();
        run_view::write_top_view(
            &runner.floe_tops(),
            &activity,
            &outline,
            x,
            (-half, half),
            &run_view::TopViewLabel {
                scene: &s.name,
                speed_mps: runner.speed_mps,
                time_s: t,
            },
            &dir.join(format!("top_{k:04}.png")),
        )?;
    }
    Ok(())
}

/// The results table of a run's speeds, each with its warning of a floe deep in the hull
/// and its energy line.
pub(super) fn print_table(summary: &Summary, thickness_m: Real) {
    println!(
        "{:>7}  {:>6}  {:>17}  {:>11}  {:>9}  {:>13}  {:>8}  {:>8}  {:>13}",
        "U (m/s)",
        "Fr",
        "ice R (N, 95 %)",
        "open R (N)",
        "total (N)",
        "window (s)",
        "steps",
        "wall (s)",
        "track/beside C"
    );
    for r in &summary.speeds {
        let ice = r
            .run
            .ice_resistance_n
            .map_or("-".to_owned(), |m| format!("{:.2} ± {:.2}", m.mean, m.ci95));
        let total = r
            .total_resistance_n
            .map_or("-".to_owned(), |t| format!("{t:.2}"));
        let channel = r.run.channel.map_or("-".to_owned(), |c| {
            format!(
                "{:.2} / {:.2}",
                c.track_concentration, c.beside_concentration
            )
        });
        println!(
            "{:>7.3}  {:>6.3}  {:>17}  {:>11.2}  {:>9}  {:>13}  {:>8}  {:>8.1}  {:>13}{}",
            r.run.speed_mps,
            r.froude,
            ice,
            r.open_water_resistance_n,
            total,
            if r.run.window_s.1 > r.run.window_s.0 {
                format!("{:.2}-{:.2}", r.run.window_s.0, r.run.window_s.1)
            } else {
                "-".to_owned()
            },
            r.run.steps,
            r.run.wall_s,
            channel,
            if r.run.finished {
                ""
            } else {
                "  (interrupted)"
            }
        );
        if r.run.max_hull_overlap_m > 0.25 * thickness_m {
            println!(
                "         warning: a floe reached {:.2e} m into the hull (over h/4)",
                r.run.max_hull_overlap_m
            );
        }
        if let Some(e) = &r.run.energy {
            println!("         {}", energy_line(e));
        }
    }
}

/// The energy audit of a speed in one line: the ship's work and where it went, J.
fn energy_line(e: &packice::dem::energy::EnergyAudit) -> String {
    format!(
        "energy {:.1}-{:.1} s: ship work {:.4} J = kinetic {:+.4} + potential {:+.4} + \
         elastic {:+.4} + damping {:.4} + friction {:.4} - stiffening {:.4} + water {:.4} + \
         pressure {:+.4} + sleeping {:.4} + residual {:+.2e} ({:+.2} %)",
        e.from_s,
        e.to_s,
        e.ship_work_j,
        e.kinetic_change_j,
        e.potential_change_j,
        e.elastic_change_j,
        e.contact_damping_j,
        e.contact_friction_j,
        e.contact_stiffening_j,
        e.water_j,
        e.pressure_j,
        e.sleeping_j,
        e.residual_j,
        100.0 * e.residual_fraction
    )
}

/// A buffered writer of a new file at `path`.
pub(super) fn create_buffered(path: &Path) -> Result<std::io::BufWriter<std::fs::File>> {
    let file =
        std::fs::File::create(path).with_context(|| format!("writing `{}`", path.display()))?;
    Ok(std::io::BufWriter::new(file))
}

/// Writes the time series of a speed as CSV, a line per sample.
pub(super) fn write_timeseries(path: &Path, r: &SpeedRun) -> Result<()> {
    let mut w = create_buffered(path)?;
    writeln!(
        w,
        "t_s,bow_x_m,heave_m,pitch_rad,ice_fx_n,ice_fy_n,ice_fz_n,ice_mx_nm,ice_my_nm,ice_mz_nm,hull_contacts,floes_awake,wall_s"
    )?;
    for x in &r.samples {
        let f = Vector3::from(x.ice_force_n);
        let m = Vector3::from(x.ice_moment_nm);
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            x.t_s,
            x.bow_x_m,
            x.heave_m,
            x.pitch_rad,
            f.x,
            f.y,
            f.z,
            m.x,
            m.y,
            m.z,
            x.hull_contacts,
            x.floes_awake,
            x.wall_s
        )?;
    }
    w.flush()?;
    Ok(())
}
