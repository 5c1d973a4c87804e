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

use serde::Serialize;

use crate::geometry::OrientedRect;
use crate::ice_field::{self, FieldSpec, GeneratedFloe};
use crate::math::Real;
use crate::run::prepared::Prepared;
use crate::run::speed::{Advance, SpeedRunner};
use crate::run::world;
use crate::scene::{LoadedScene, Positive};
use crate::{Error, Result};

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

/// The outcome of one check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within its limit.
    Pass,
    /// Outside its limit.
    Fail,
    /// The scene cannot be run as it is; the row says what would make it runnable.
    Refused,
}

impl Verdict {
    /// Pass when `within` holds, else fail.
    pub fn pass_if(within: bool) -> Verdict {
        if within { Verdict::Pass } else { Verdict::Fail }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Refused => "REFUSED",
        })
    }
}

/// One line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct CheckRow {
    /// What is checked.
    pub check: &'static str,
    /// What was measured.
    pub value: String,
    /// The limit it is held to.
    pub limit: String,
    /// Pass, fail or refused.
    pub verdict: Verdict,
    /// Why, or what to change.
    pub note: String,
}

/// The figures the rows were made from, for scripts and tests.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CheckFigures {
    /// Floes generated.
    pub floes: usize,
    /// Concentration reached.
    pub concentration: Real,
    /// Ice thickness h, m.
    pub thickness_m: Real,
    /// The DEM step, s.
    pub dt_s: Real,
    /// Its stable limit, s.
    pub dt_limit_s: Real,
    /// Deepest floe-floe overlap, m.
    pub max_floe_overlap_m: Real,
    /// Deepest hull-floe overlap, m.
    pub max_hull_overlap_m: Real,
    /// Fastest floe, m/s.
    pub max_floe_speed_mps: Real,
    /// Energy residual, fraction of the hull's work on the ice.
    pub energy_residual_fraction: Real,
    /// Its bound, same unit.
    pub energy_bound_fraction: Real,
    /// Hull's work on the ice, J.
    pub ship_work_j: Real,
    /// DEM steps run.
    pub steps: usize,
}

/// A check's report.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// The scene's name.
    pub scene: String,
    /// Its field's seed.
    pub seed: u64,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Simulated time asked for, s.
    pub duration_s: Real,
    /// The rows, in the order they were checked.
    pub rows: Vec<CheckRow>,
    /// The figures behind them.
    pub figures: CheckFigures,
    /// Wall time, s.
    pub wall_s: Real,
}

impl CheckReport {
    /// Fail if any row failed, else refused if any was refused, else pass.
    pub fn verdict(&self) -> Verdict {
        if self.rows.iter().any(|r| r.verdict == Verdict::Fail) {
            Verdict::Fail
        } else if self.rows.iter().any(|r| r.verdict == Verdict::Refused) {
            Verdict::Refused
        } else {
            Verdict::Pass
        }
    }

    /// The row of that check, if it was made.
    pub fn row(&self, check: &str) -> Option<&CheckRow> {
        self.rows.iter().find(|r| r.check == check)
    }

    /// The report as a table.
    pub fn table(&self) -> String {
        let mut out = format!(
            "packice check: {} (seed {}), ship at {} m/s from the ice edge for {} s\n",
            self.scene, self.seed, self.speed_mps, self.duration_s
        );
        let w = |f: fn(&CheckRow) -> &str| self.rows.iter().map(|r| f(r).len()).max().unwrap_or(0);
        let (wc, wv, wl) = (
            w(|r| r.check).max(5),
            w(|r| &r.value).max(5),
            w(|r| &r.limit).max(5),
        );
        out += &format!(
            "  {:wc$}  {:wv$}  {:wl$}  verdict\n",
            "check", "value", "limit"
        );
        for r in &self.rows {
            out += &format!(
                "  {:wc$}  {:wv$}  {:wl$}  {}\n",
                r.check, r.value, r.limit, r.verdict
            );
            if !r.note.is_empty() {
                out += &format!("  {:wc$}  {}\n", "", r.note);
            }
        }
        out += &format!(
            "verdict: {} ({} DEM steps, {:.1} s wall)\n",
            self.verdict(),
            self.figures.steps,
            self.wall_s
        );
        out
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

/// Runs the check of `loaded` (its seed already chosen).
pub fn check(loaded: &LoadedScene, options: &CheckOptions) -> Result<CheckReport> {
    let started = Instant::now();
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
    // The bow starts 1 cm before the ice edge: the whole time given is spent in the ice.
    let edge = scene.ice.field.x_start_m.get();
    ship.start_bow_x_m = Positive::new((edge - 0.01).max(1e-3)).expect("positive");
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
    let h = report.figures.thickness_m;
    let finish = |mut report: CheckReport| {
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    };

    // The field.
    let spec = FieldSpec::from_scene(&scene);
    let field = match ice_field::generate(&spec, scene.seed) {
        Ok(field) => field,
        Err(short) => {
            let met = densest_met(&spec, scene.seed, short.reached);
            report.rows.push(CheckRow {
                check: "ice field",
                value: format!("C reached {:.4}, short of floes", short.reached),
                limit: format!("C = {:.4} asked", short.target),
                verdict: Verdict::Refused,
                note: match met {
                    Some(c) => format!(
                        "every count is met at C = {c:.2}, the highest in steps of 0.01 below \
                         what was reached (lower ones were not tried): set \
                         ice.field.concentration = {c:.2}, or use smaller floes"
                    ),
                    None => format!(
                        "no count plan within 0.1 below {:.4} is met: use smaller floes or a \
                         larger field",
                        short.reached
                    ),
                },
            });
            return finish(report);
        }
    };
    let worst = deepest_overlap(&field.floes);
    report.figures.floes = field.floes.len();
    report.figures.concentration = field.report.concentration_achieved;
    report.rows.push(CheckRow {
        check: "ice field",
        value: format!(
            "{} floes, C = {:.4}, deepest overlap {}",
            field.floes.len(),
            field.report.concentration_achieved,
            match worst {
                Some((_, _, d)) => format!("{:.3} mm", 1e3 * d),
                None => "none".into(),
            }
        ),
        limit: "exact counts, no overlap".into(),
        verdict: Verdict::pass_if(worst.is_none()),
        note: worst.map_or(String::new(), |(a, b, _)| {
            format!("floes {a} and {b} overlap as generated")
        }),
    });

    // The step.
    let hull = world::ship_hull(loaded)
        .map_err(|e| Error::Setup(format!("the hull: {e}")))?
        .ok_or_else(|| Error::Setup("the scene has a ship without a hull".into()))?;
    let prepared = Prepared::new(&scene, &hull, &field)?;
    let requested = scene.time.dt_s.map(|d| d.get());
    let mut automatic = scene.clone();
    automatic.time.dt_s = None;
    let probe = SpeedRunner::new(
        &automatic,
        &hull,
        &field,
        &prepared,
        speed,
        Some(options.duration_s),
    )?;
    let ice = world::ice_elastic(&scene);
    let limits = probe
        .sim
        .step_limits(ice.youngs_modulus_pa, ice.poisson_ratio, 2.0 * speed);
    drop(probe);
    report.figures.dt_limit_s = limits.limit_s;
    let limit_text = format!(
        "<= {:.3e} s (Rayleigh {:.3e} s, contact {:.3e} s / 10)",
        limits.limit_s, limits.rayleigh_s, limits.contact_s
    );
    if let Some(dt) = requested.filter(|&dt| dt > limits.limit_s) {
        report.figures.dt_s = dt;
        report.rows.push(CheckRow {
            check: "time step",
            value: format!("dt = {dt:.3e} s (time.dt_s)"),
            limit: limit_text,
            verdict: Verdict::Refused,
            note: format!(
                "set time.dt_s <= {:.3e} s, or leave it out for the automatic step \
                 (time.dt_safety_factor x the limit)",
                limits.limit_s
            ),
        });
        return finish(report);
    }
    let mut runner = SpeedRunner::new(
        &scene,
        &hull,
        &field,
        &prepared,
        speed,
        Some(options.duration_s),
    )?;
    let dt = runner.sim.dt;
    report.figures.dt_s = dt;
    report.rows.push(CheckRow {
        check: "time step",
        value: format!(
            "dt = {dt:.3e} s ({}, {:.2} of the limit)",
            if requested.is_some() {
                "time.dt_s"
            } else {
                "automatic"
            },
            dt / limits.limit_s
        ),
        limit: limit_text,
        verdict: Verdict::Pass,
        note: String::new(),
    });

    // The stress.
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
    let run = runner.finish();
    report.figures.steps = run.steps;
    report.figures.max_floe_overlap_m = floe_overlap;
    report.figures.max_hull_overlap_m = hull_overlap;
    report.figures.max_floe_speed_mps = fastest;

    report.rows.push(CheckRow {
        check: "finite state",
        value: match &blowup {
            Some(_) => format!("blew up after {} steps", run.steps),
            None => format!("finite through {} steps", run.steps),
        },
        limit: "no NaN, no Inf".into(),
        verdict: Verdict::pass_if(blowup.is_none()),
        note: blowup.clone().unwrap_or_default(),
    });
    let deepest = floe_overlap.max(hull_overlap);
    report.rows.push(CheckRow {
        check: "overlap",
        value: format!(
            "{:.2} % of h floe-floe, {:.2} % hull-floe",
            100.0 * floe_overlap / h,
            100.0 * hull_overlap / h
        ),
        limit: format!("<= {:.0} % of h", 100.0 * OVERLAP_LIMIT_OF_H),
        verdict: Verdict::pass_if(deepest <= OVERLAP_LIMIT_OF_H * h),
        note: overlap_note(deepest, h, scene.ice.youngs_modulus_pa.get(), speed),
    });
    let e_ship = scene.contact.ship_ice.normal_restitution.get();
    let bound = runaway_bound(speed, e_ship);
    report.rows.push(CheckRow {
        check: "fastest floe",
        value: format!("{fastest:.3} m/s ({:.2} U)", fastest / speed),
        limit: format!("<= 2 (1 + e) U = {bound:.3} m/s"),
        verdict: Verdict::pass_if(fastest <= bound),
        note: String::new(),
    });
    if blowup.is_some() {
        return finish(report);
    }

    if let Some(audit) = &run.energy {
        let through =
            audit.contact_damping_j + audit.contact_friction_j + audit.contact_stiffening_j;
        // The audit's first-order term, and a second-order floor for contacts that dissipate
        // nothing (e = 1, no friction), where the residual is the integrator's own.
        let ratio = dt / limits.contact_s;
        let bound_j = ratio * through + ratio * ratio * audit.ship_work_j.abs();
        report.figures.ship_work_j = audit.ship_work_j;
        report.figures.energy_residual_fraction = audit.residual_fraction;
        report.figures.energy_bound_fraction = if audit.ship_work_j != 0.0 {
            bound_j / audit.ship_work_j
        } else {
            0.0
        };
        let met_ice = audit.ship_work_j > 0.0;
        report.rows.push(CheckRow {
            check: "energy",
            value: format!(
                "residual {:+.3} % of the hull's work ({:.4} J)",
                100.0 * audit.residual_fraction,
                audit.ship_work_j
            ),
            limit: format!(
                "<= (dt / t_c) x dissipated + (dt / t_c)^2 x work = {:.3} %",
                100.0 * report.figures.energy_bound_fraction
            ),
            verdict: Verdict::pass_if(met_ice && audit.residual_j.abs() <= bound_j),
            note: if met_ice {
                String::new()
            } else {
                format!(
                    "the hull did no work on the ice in {} s: nothing was stressed; give a \
                     longer --duration",
                    options.duration_s
                )
            },
        });
    }
    let (m0, m1) = run.ice_mass_kg;
    let conserved = run.floes == field.floes.len() && (m1 - m0).abs() <= 1e-12 * m0;
    report.rows.push(CheckRow {
        check: "conservation",
        value: format!(
            "{} of {} floes, mass {:+.1e} of the start",
            run.floes,
            field.floes.len(),
            (m1 - m0) / m0
        ),
        limit: "all floes, mass to 1e-12".into(),
        verdict: Verdict::pass_if(conserved),
        note: String::new(),
    });
    if scene.time.coasting {
        report.rows.push(CheckRow {
            check: "coasting",
            value: format!("{} floes touched while coasting", run.coast_violations),
            limit: "0".into(),
            verdict: Verdict::pass_if(run.coast_violations == 0),
            note: String::new(),
        });
    }
    if scene.time.region_of_influence {
        report.rows.push(CheckRow {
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
    finish(report)
}

/// The highest concentration, in steps of 0.01 below `reached`, at which the generator meets
/// every count of `spec`'s classes with `seed` (a field short of floes at one target may be
/// whole at a lower one, but not always at `reached` itself: its count plan differs).
fn densest_met(spec: &FieldSpec, seed: u64, reached: Real) -> Option<Real> {
    let top = (reached * 100.0).floor() as i64;
    (top.saturating_sub(10).max(1)..=top).rev().find_map(|k| {
        let c = k as Real / 100.0;
        let trial = FieldSpec {
            concentration: c,
            ..spec.clone()
        };
        ice_field::generate(&trial, seed).ok().map(|_| c)
    })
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

/// The deepest overlap between two floes of a field, by a sweep over their x extents: the
/// pair (ids) and its depth, m.
pub fn deepest_overlap(floes: &[GeneratedFloe]) -> Option<(usize, usize, Real)> {
    let boxes: Vec<_> = floes.iter().map(|f| f.rect.aabb()).collect();
    let mut order: Vec<usize> = (0..floes.len()).collect();
    order.sort_by(|&a, &b| boxes[a].min.x.total_cmp(&boxes[b].min.x));
    let mut worst: Option<(usize, usize, Real)> = None;
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if boxes[b].min.x >= boxes[a].max.x {
                break;
            }
            if !boxes[a].intersects(&boxes[b]) {
                continue;
            }
            let (ra, rb): (&OrientedRect, &OrientedRect) = (&floes[a].rect, &floes[b].rect);
            if let Some(p) = ra.penetration(rb, 0.0)
                && worst.is_none_or(|w| p.depth > w.2)
            {
                worst = Some((
                    floes[a].id.min(floes[b].id),
                    floes[a].id.max(floes[b].id),
                    p.depth,
                ));
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point2;

    fn floe(id: usize, x: Real, y: Real, yaw: Real) -> GeneratedFloe {
        GeneratedFloe {
            id,
            class: 0,
            rect: OrientedRect::new(Point2::new(x, y), 0.1, 0.05, yaw),
        }
    }

    #[test]
    fn the_deepest_overlap_of_a_field_is_found() {
        let apart = [
            floe(0, 0.0, 0.0, 0.0),
            floe(1, 0.1, 0.0, 0.0),
            floe(2, 0.5, 0.0, 0.5),
        ];
        assert_eq!(deepest_overlap(&apart), None, "touching is not overlapping");
        let mut field = apart.to_vec();
        field.push(floe(3, 0.195, 0.0, 0.0)); // 5 mm into floe 1
        field.push(floe(4, 0.8, 0.0, 0.0));
        field.push(floe(5, 0.898, 0.0, 0.0)); // 2 mm into floe 4
        let (a, b, d) = deepest_overlap(&field).expect("overlaps");
        assert_eq!((a, b), (1, 3));
        assert!((d - 0.005).abs() < 1e-12, "{d}");
    }

    #[test]
    fn the_runaway_bound_is_twice_the_rebound_from_a_moving_wall() {
        assert_eq!(runaway_bound(1.0, 0.5), 3.0);
        assert_eq!(runaway_bound(2.0, 0.0), 4.0);
    }
}
