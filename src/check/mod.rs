//! `packice check`: a short stress of a scene, to know before a long run whether its numbers
//! will hold. The scene's ship starts with its bow at the ice edge and sails into the ice at
//! the scene's fastest speed (the hardest impacts) for a short time, and every check below is
//! made on what it did:
//!
//! | check | passes when |
//! |---|---|
//! | ice field | the generator met every count (else refused, with the concentration it reached); no two floes overlap (checked here, independently of the generator) |
//! | time step | the step is at most its stable limit min(Rayleigh time, Hertz contact time / 10) (else refused, with the limit) |
//! | overlap | the deepest contact (floe-floe and hull-floe) is at most [`OVERLAP_LIMIT_OF_H`] of the thickness |
//! | finite state | no position, momentum or velocity turned NaN or infinite (the engine stops at the first) |
//! | fastest floe | no floe moved faster than [`runaway_bound`]: what a hull at U gives a floe it strikes, twice |
//! | energy | the audit's residual is within its first-order bound (dt / t_c) x (damping + friction + stiffening), plus (dt / t_c)^2 x the hull's work for contacts that dissipate nothing: see `tests/energy_audit.rs` |
//! | conservation | floes and ice mass at the end are those of the start |
//! | coasting | no coasting floe was touched before its interval ended |
//!
//! A check that finds nothing to test (the hull met no ice in the time given) fails: a
//! stress that did not stress proves nothing.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::dem::energy::EnergyAudit;
use crate::dem::timestep::StepLimits;
use crate::hull::ShipHull;
use crate::ice_field::IceField;
use crate::math::Real;
use crate::run::prepared::Prepared;
use crate::run::speed::{Advance, SpeedRunner};
use crate::run::speed_record::SpeedRun;
use crate::run::world;
use crate::scene::{LoadedScene, Positive, Scene};
use crate::{Error, Result};

mod field;
mod report;

pub use field::deepest_overlap;
pub use report::{CheckFigures, CheckReport, CheckRow, Verdict};

use field::{field_row, generate_field};

/// The deepest contact allowed, as a fraction of the ice thickness h. A fifth of h is two
/// fifths of a composite sphere's radius: past it the contact normal of two spheres, and the
/// side a sphere is pushed out of the hull, are no longer what the contact law assumes (the
/// stiff cases of `tests/stiff_cases.rs` hold the same limit). Hertz's small-strain range
/// ends earlier (about 0.05 h, where the contact radius against the hull is a third of the
/// sphere's, a fifth between two spheres): the
/// report says so when an overlap passes it.
pub const OVERLAP_LIMIT_OF_H: Real = 0.2;

/// Where Hertz's law of small strains ends, as a fraction of h (a note, not a failure).
pub const HERTZ_RANGE_OF_H: Real = 0.05;

/// Options of a check.
#[derive(Clone, Debug)]
pub struct CheckOptions {
    /// Ship speed, m/s; `None`: the scene's fastest.
    pub speed_mps: Option<Real>,
    /// Simulated time from the bow at the ice edge, s.
    pub duration_s: Real,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            speed_mps: None,
            duration_s: 1.0,
        }
    }
}

/// The fastest a floe may move in a stress at ship speed `u` with ship-ice restitution `e`,
/// m/s: a hull at U striking a floe at rest sends it off at most at (1 + e) U (the rebound
/// from a wall moving at U), and the bound allows that twice over, for a floe squeezed
/// between the hull and its neighbours or struck again. Faster, the energy came from
/// somewhere other than the hull: an overlap released at once, a step too long.
pub fn runaway_bound(u: Real, e: Real) -> Real {
    2.0 * (1.0 + e) * u
}

/// Runs the check of `loaded` (its seed already chosen): the field, the step, the stress and
/// the audit of what it did, each adding its rows; a refused field or step, or a stress that
/// blew up, ends the report there.
pub fn check(loaded: &LoadedScene, options: &CheckOptions) -> Result<CheckReport> {
    let started = Instant::now();
    let (scene, speed) = stress_scene(loaded, options)?;
    let mut report = CheckReport {
        scene: scene.name.clone(),
        seed: scene.seed,
        speed_mps: speed,
        duration_s: options.duration_s,
        rows: Vec::new(),
        figures: CheckFigures {
            thickness_m: scene.ice.thickness_m.get(),
            ..Default::default()
        },
        wall_s: 0.0,
    };
    let finish = |mut report: CheckReport| {
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    };

    // The field.
    let field = match generate_field(&scene) {
        Ok(field) => field,
        Err(refused) => {
            report.rows.push(refused);
            return finish(report);
        }
    };
    report.figures.floes = field.floes.len();
    report.figures.concentration = field.report.concentration_achieved;
    report.rows.push(field_row(&field));

    // The step.
    let hull = world::ship_hull(loaded)
        .map_err(|e| Error::Setup(format!("the hull: {e}")))?
        .ok_or_else(|| Error::Setup("the scene has a ship without a hull".into()))?;
    let prepared = Prepared::new(&scene, &hull, &field)?;
    let limits = step_limits(&scene, &hull, &field, &prepared, speed, options.duration_s)?;
    report.figures.dt_limit_s = limits.limit_s;
    let requested = scene.time.dt_s.map(|d| d.get());
    if let Some(dt) = requested.filter(|&dt| dt > limits.limit_s) {
        report.figures.dt_s = dt;
        report.rows.push(step_refused(dt, &limits));
        return finish(report);
    }
    let runner = SpeedRunner::new(
        &scene,
        &hull,
        &field,
        &prepared,
        speed,
        Some(options.duration_s),
    )?;
    let dt = runner.sim.dt;
    report.figures.dt_s = dt;
    report.rows.push(step_row(dt, requested.is_some(), &limits));

    // The stress.
    let stress = stress(runner);
    report.figures.steps = stress.run.steps;
    report.figures.max_floe_overlap_m = stress.floe_overlap_m;
    report.figures.max_hull_overlap_m = stress.hull_overlap_m;
    report.figures.max_floe_speed_mps = stress.fastest_mps;
    report.rows.extend(stress_rows(&stress, &scene, speed));
    if stress.blowup.is_some() {
        return finish(report);
    }

    // The audit of what it did.
    let run = &stress.run;
    if let Some(audit) = &run.energy {
        let (row, bound_fraction) = energy_row(audit, dt / limits.contact_s, options.duration_s);
        report.figures.ship_work_j = audit.ship_work_j;
        report.figures.energy_residual_fraction = audit.residual_fraction;
        report.figures.energy_bound_fraction = bound_fraction;
        report.rows.push(row);
    }
    report.rows.push(conservation_row(run, field.floes.len()));
    report.rows.extend(bookkeeping_rows(&scene, run));
    finish(report)
}

/// The scene as the check runs it, and its speed (`options`' or the scene's fastest): the
/// bow starts 1 cm before the ice edge, so that the whole time given is spent in the ice.
/// Refuses a scene without a ship, a speed or duration that is not a positive number and
/// the coupled flow.
fn stress_scene(loaded: &LoadedScene, options: &CheckOptions) -> Result<(Scene, Real)> {
    let mut scene = loaded.scene.clone();
    let ship = scene.ship.as_mut().ok_or_else(|| {
        Error::Setup(format!("{} has no [ship]: nothing to check", loaded.origin))
    })?;
    let speed = match options.speed_mps {
        Some(u) => u,
        None => ship.speeds_mps.iter().map(|u| u.get()).fold(0.0, Real::max),
    };
    if !(speed > 0.0 && speed.is_finite()) {
        return Err(Error::Setup(format!("{speed} m/s is not a ship speed")));
    }
    if !(options.duration_s > 0.0 && options.duration_s.is_finite()) {
        return Err(Error::Setup(format!(
            "{} s is not a duration",
            options.duration_s
        )));
    }
    if matches!(scene.flow, crate::scene::Flow::Openfoam(_)) {
        return Err(Error::Setup(
            "the flow model `openfoam` runs coupled (`packice serve`); check the scene with \
             `still`, `potential` or `recorded`"
                .into(),
        ));
    }
    let edge = scene.ice.field.x_start_m.get();
    ship.start_bow_x_m = Positive::new((edge - 0.01).max(1e-3)).expect("positive");
    Ok((scene, speed))
}

/// The stable limit of the step at `speed`, from a runner of the scene on the automatic
/// step (dropped before the stress's own runner is built).
fn step_limits(
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
    prepared: &Prepared,
    speed: Real,
    duration_s: Real,
) -> Result<StepLimits> {
    let mut automatic = scene.clone();
    automatic.time.dt_s = None;
    let probe = SpeedRunner::new(&automatic, hull, field, prepared, speed, Some(duration_s))?;
    let ice = world::ice_elastic(scene);
    Ok(probe
        .sim
        .step_limits(ice.youngs_modulus_pa, ice.poisson_ratio, 2.0 * speed))
}

/// The "time step" row's limit.
fn step_limit_text(limits: &StepLimits) -> String {
    format!(
        "<= {:.3e} s (Rayleigh {:.3e} s, contact {:.3e} s / 10)",
        limits.limit_s, limits.rayleigh_s, limits.contact_s
    )
}

/// The refused "time step" row of a `time.dt_s` above its limit.
fn step_refused(dt: Real, limits: &StepLimits) -> CheckRow {
    CheckRow {
        check: "time step",
        value: format!("dt = {dt:.3e} s (time.dt_s)"),
        limit: step_limit_text(limits),
        verdict: Verdict::Refused,
        note: format!(
            "set time.dt_s <= {:.3e} s, or leave it out for the automatic step \
             (time.dt_safety_factor x the limit)",
            limits.limit_s
        ),
    }
}

/// The passed "time step" row of the step `dt` (`requested`: given as `time.dt_s`).
fn step_row(dt: Real, requested: bool, limits: &StepLimits) -> CheckRow {
    CheckRow {
        check: "time step",
        value: format!(
            "dt = {dt:.3e} s ({}, {:.2} of the limit)",
            if requested { "time.dt_s" } else { "automatic" },
            dt / limits.limit_s
        ),
        limit: step_limit_text(limits),
        verdict: Verdict::Pass,
        note: String::new(),
    }
}

/// What the stress did: its run, and the extremes seen after every step.
struct Stress {
    /// The run, to where it finished or blew up.
    run: SpeedRun,
    /// Deepest floe-floe overlap, m.
    floe_overlap_m: Real,
    /// Deepest hull-floe overlap, m.
    hull_overlap_m: Real,
    /// Fastest floe, m/s.
    fastest_mps: Real,
    /// The engine's error, if the state turned NaN or infinite.
    blowup: Option<String>,
}

/// Runs `runner` to its end one step at a time, or to the engine's first error.
fn stress(mut runner: SpeedRunner) -> Stress {
    let stop = AtomicBool::new(false);
    let (mut floe_overlap, mut hull_overlap, mut fastest): (Real, Real, Real) = (0.0, 0.0, 0.0);
    let mut blowup = None;
    loop {
        match runner.advance(1, &stop) {
            Ok(advance) => {
                floe_overlap = floe_overlap.max(runner.sim.stats.max_overlap_m);
                hull_overlap = hull_overlap.max(runner.sim.hull_forces.max_overlap_m);
                fastest = runner
                    .sim
                    .bodies
                    .v
                    .iter()
                    .map(|v| v.norm_squared())
                    .fold(fastest * fastest, Real::max)
                    .sqrt();
                if advance == Advance::Finished {
                    break;
                }
            }
            Err(e) => {
                blowup = Some(e.to_string());
                break;
            }
        }
    }
    Stress {
        run: runner.finish(),
        floe_overlap_m: floe_overlap,
        hull_overlap_m: hull_overlap,
        fastest_mps: fastest,
        blowup,
    }
}

/// The rows of the stress itself: "finite state", "overlap" and "fastest floe".
fn stress_rows(stress: &Stress, scene: &Scene, speed: Real) -> [CheckRow; 3] {
    let steps = stress.run.steps;
    let h = scene.ice.thickness_m.get();
    let (floe_overlap, hull_overlap) = (stress.floe_overlap_m, stress.hull_overlap_m);
    let deepest = floe_overlap.max(hull_overlap);
    let fastest = stress.fastest_mps;
    let bound = runaway_bound(speed, scene.contact.ship_ice.normal_restitution.get());
    [
        CheckRow {
            check: "finite state",
            value: match &stress.blowup {
                Some(_) => format!("blew up after {steps} steps"),
                None => format!("finite through {steps} steps"),
            },
            limit: "no NaN, no Inf".into(),
            verdict: Verdict::pass_if(stress.blowup.is_none()),
            note: stress.blowup.clone().unwrap_or_default(),
        },
        CheckRow {
            check: "overlap",
            value: format!(
                "{:.2} % of h floe-floe, {:.2} % hull-floe",
                100.0 * floe_overlap / h,
                100.0 * hull_overlap / h
            ),
            limit: format!("<= {:.0} % of h", 100.0 * OVERLAP_LIMIT_OF_H),
            verdict: Verdict::pass_if(deepest <= OVERLAP_LIMIT_OF_H * h),
            note: overlap_note(deepest, h, scene.ice.youngs_modulus_pa.get(), speed),
        },
        CheckRow {
            check: "fastest floe",
            value: format!("{fastest:.3} m/s ({:.2} U)", fastest / speed),
            limit: format!("<= 2 (1 + e) U = {bound:.3} m/s"),
            verdict: Verdict::pass_if(fastest <= bound),
            note: String::new(),
        },
    ]
}

/// The "energy" row of the stress's audit, with `dt_over_contact` = dt / t_c, and its bound
/// as a fraction of the hull's work (0 when the hull did none).
fn energy_row(audit: &EnergyAudit, dt_over_contact: Real, duration_s: Real) -> (CheckRow, Real) {
    let through = audit.contact_damping_j + audit.contact_friction_j + audit.contact_stiffening_j;
    // The audit's first-order term, and a second-order floor for contacts that dissipate
    // nothing (e = 1, no friction), where the residual is the integrator's own.
    let ratio = dt_over_contact;
    let bound_j = ratio * through + ratio * ratio * audit.ship_work_j.abs();
    let bound_fraction = if audit.ship_work_j != 0.0 {
        bound_j / audit.ship_work_j
    } else {
        0.0
    };
    let met_ice = audit.ship_work_j > 0.0;
    let row = CheckRow {
        check: "energy",
        value: format!(
            "residual {:+.3} % of the hull's work ({:.4} J)",
            100.0 * audit.residual_fraction,
            audit.ship_work_j
        ),
        limit: format!(
            "<= (dt / t_c) x dissipated + (dt / t_c)^2 x work = {:.3} %",
            100.0 * bound_fraction
        ),
        verdict: Verdict::pass_if(met_ice && audit.residual_j.abs() <= bound_j),
        note: if met_ice {
            String::new()
        } else {
            format!(
                "the hull did no work on the ice in {duration_s} s: nothing was stressed; give \
                 a longer --duration"
            )
        },
    };
    (row, bound_fraction)
}

/// The "conservation" row: the run's floes and ice mass at the end against the `floes` of
/// the field and the mass at the start.
fn conservation_row(run: &SpeedRun, floes: usize) -> CheckRow {
    let (m0, m1) = run.ice_mass_kg;
    let conserved = run.floes == floes && (m1 - m0).abs() <= 1e-12 * m0;
    CheckRow {
        check: "conservation",
        value: format!(
            "{} of {} floes, mass {:+.1e} of the start",
            run.floes,
            floes,
            (m1 - m0) / m0
        ),
        limit: "all floes, mass to 1e-12".into(),
        verdict: Verdict::pass_if(conserved),
        note: String::new(),
    }
}

/// The rows of the engine's shortcuts the scene turns on: "coasting" (no coasting floe
/// touched) and "region of influence" (no frozen floe within the hull's reach).
fn bookkeeping_rows(scene: &Scene, run: &SpeedRun) -> Vec<CheckRow> {
    let mut rows = Vec::new();
    if scene.time.coasting {
        rows.push(CheckRow {
            check: "coasting",
            value: format!("{} floes touched while coasting", run.coast_violations),
            limit: "0".into(),
            verdict: Verdict::pass_if(run.coast_violations == 0),
            note: String::new(),
        });
    }
    if scene.time.region_of_influence {
        rows.push(CheckRow {
            check: "region of influence",
            value: format!(
                "{} times a frozen floe was within the hull's reach at one of its searches",
                run.frozen_near_hull
            ),
            limit: "0".into(),
            verdict: Verdict::pass_if(run.frozen_near_hull == 0),
            note: String::new(),
        });
    }
    rows
}

/// What the overlap row says beside its figure: past the limit, the Young's modulus and the
/// ship speed that would bring it back (a Hertz impact's deepest overlap goes as
/// E^(-2/5) and as v^(4/5)); past Hertz's range, that it is.
fn overlap_note(deepest_m: Real, h: Real, youngs_pa: Real, speed: Real) -> String {
    let limit = OVERLAP_LIMIT_OF_H * h;
    if deepest_m > limit {
        let ratio = deepest_m / limit;
        format!(
            "under {:.0} % of h needs, by the Hertz impact law, about \
             ice.youngs_modulus_pa >= {:.2e} (overlap ~ E^-2/5) or a ship speed <= {:.3} m/s \
             (~ U^4/5), or thicker floes",
            100.0 * OVERLAP_LIMIT_OF_H,
            youngs_pa * ratio.powf(2.5),
            speed / ratio.powf(1.25)
        )
    } else if deepest_m > HERTZ_RANGE_OF_H * h {
        format!(
            "beyond Hertz's small-strain range ({:.0} % of h): stiffer ice or a slower ship \
             keeps the contacts in it",
            100.0 * HERTZ_RANGE_OF_H
        )
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_runaway_bound_is_twice_the_rebound_from_a_moving_wall() {
        assert_eq!(runaway_bound(1.0, 0.5), 3.0);
        assert_eq!(runaway_bound(2.0, 0.0), 4.0);
    }
}
