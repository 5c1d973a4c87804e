//! Placing the floes: random search on the lattice of generation points, then relaxation of
//! whatever did not fit; the ordered domains when that falls short (see the module docs of
//! [`crate::ice_field`]).

use std::time::Instant;

use super::counts::{FloeClass, target_counts};
use super::domains;
use super::field::{FieldSpec, GeneratedFloe, IceField};
use super::free_room::{Grid, Lattice, Room, centre_region, clamp_into, overlap_depth};
use super::report::{ClassReport, GenerationReport, GenerationShortfall};
use crate::geometry::{Aabb2, OrientedRect};
use crate::math::{Point2, Real, Vector2};
use crate::rng::SeededRng;

/// Random tries at generation points per floe before it is handed to the relaxation.
pub const TRIES_PER_FLOE: usize = 300;
/// Random points tried for a floe that found no free point, to start it where it overlaps
/// least.
pub const FALLBACK_TRIES: usize = 200;
/// Relaxation sweeps without fewer overlapping pairs after which the field is declared
/// infeasible.
pub const STALL_SWEEPS: usize = 400;
/// Upper bound on relaxation sweeps.
pub const MAX_SWEEPS: usize = 20_000;
/// Extra clearance the relaxation aims at beyond `min_gap_m`, m, so that a pushed pair ends
/// strictly apart despite rounding (1 micrometre, 1e-5 of a floe side).
const RELAXATION_SLACK_M: Real = 1e-6;
/// Share of the floes left to the relaxation above which the random stage gives up without
/// relaxing (the relaxation would stall) and the ordered-domain stage takes over.
pub const RELAXATION_MAX_DEFERRED: Real = 0.30;

/// Generates the field for `spec` with `seed`. Sequential, so the result depends on the seed
/// only, never on the thread count.
///
/// The random stage runs first; only when it falls short does the ordered-domain stage run
/// (see [`crate::ice_field`]), so a field the random stage reaches is the same as before that
/// stage existed.
pub fn generate(spec: &FieldSpec, seed: u64) -> Result<IceField, GenerationShortfall> {
    let start = Instant::now();
    let area_m2 = spec.area.area();
    let plan = target_counts(&spec.classes, area_m2, spec.concentration);
    let order = generation_order(&spec.classes);
    let class_rows = |generated: &[usize]| class_reports(spec, &plan.counts, generated);

    let mut random = random_stage(spec, &plan.counts, &order, seed);
    let outcome = std::mem::replace(&mut random.outcome, Relaxation::Done { sweeps: 0 });
    let (floes, placed_directly, placed_by_relaxation, relaxation_sweeps, domains) = match outcome {
        Relaxation::Done { sweeps } => (
            std::mem::take(&mut random.floes),
            random.placed_directly,
            random.deferred,
            sweeps,
            None,
        ),
        Relaxation::Stalled { .. } | Relaxation::Skipped => {
            match domains::build(spec, &plan.counts, &order, seed) {
                Ok((floes, report)) => (floes, plan.floes(), 0, 0, Some(report)),
                Err(short) => {
                    let random_best = random.best_valid(spec, &outcome, area_m2);
                    let (reached, generated) = if short.reached > random_best.0 {
                        (short.reached, short.generated)
                    } else {
                        random_best
                    };
                    return Err(GenerationShortfall {
                        target: spec.concentration,
                        reached,
                        classes: class_rows(&generated),
                    });
                }
            }
        }
    };

    let mut generated = vec![0; spec.classes.len()];
    for f in &floes {
        generated[f.class] += 1;
    }
    let ice: Real = floes.iter().map(|f| f.rect.area()).sum();
    let report = GenerationReport {
        seed,
        area_m2,
        concentration_target: spec.concentration,
        concentration_of_counts: plan.concentration,
        concentration_achieved: ice / area_m2,
        wall_s: start.elapsed().as_secs_f64(),
        placed_directly,
        placed_by_relaxation,
        relaxation_sweeps,
        domains,
        classes: class_rows(&generated),
    };
    Ok(IceField {
        floes,
        spec: spec.clone(),
        report,
    })
}

/// Larger classes first (by area, then length, then scene order).
fn generation_order(classes: &[FloeClass]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..classes.len()).collect();
    order.sort_by(|&a, &b| {
        let (ca, cb) = (&classes[a], &classes[b]);
        cb.area_m2()
            .total_cmp(&ca.area_m2())
            .then(cb.length_m.total_cmp(&ca.length_m))
            .then(a.cmp(&b))
    });
    order
}

fn class_reports(spec: &FieldSpec, targets: &[usize], generated: &[usize]) -> Vec<ClassReport> {
    spec.classes
        .iter()
        .enumerate()
        .map(|(k, c)| ClassReport {
            length_m: c.length_m,
            width_m: c.width_m,
            probability: c.probability,
            target: targets[k],
            generated: generated[k],
            error_pct: if targets[k] == 0 {
                0.0
            } else {
                100.0 * (generated[k] as Real - targets[k] as Real) / targets[k] as Real
            },
        })
        .collect()
}

/// What the random stage leaves.
struct RandomStage {
    floes: Vec<GeneratedFloe>,
    /// Per floe, whether it found a free generation point at its first search.
    direct: Vec<bool>,
    placed_directly: usize,
    deferred: usize,
    outcome: Relaxation,
}

impl RandomStage {
    /// The best state without overlap the random stage passed through, as its concentration
    /// and per-class counts: the floes placed directly (they were free of overlap where they
    /// were placed), or, if more, the stalled relaxation's floes less the later floe of each
    /// overlapping pair.
    fn best_valid(
        &self,
        spec: &FieldSpec,
        outcome: &Relaxation,
        area_m2: Real,
    ) -> (Real, Vec<usize>) {
        let overlapping: &[(usize, usize)] = match outcome {
            Relaxation::Stalled { overlapping } => overlapping,
            _ => &[],
        };
        let tally = |keep: &dyn Fn(usize) -> bool| -> (Real, Vec<usize>) {
            let mut generated = vec![0; spec.classes.len()];
            let mut ice = 0.0;
            for f in self.floes.iter().filter(|f| keep(f.id)) {
                generated[f.class] += 1;
                ice += f.rect.area();
            }
            (ice / area_m2, generated)
        };
        let mut dropped = vec![false; self.floes.len()];
        for &(i, j) in overlapping {
            if !dropped[i] && !dropped[j] {
                dropped[i.max(j)] = true;
            }
        }
        let direct = tally(&|id| self.direct[id]);
        if !matches!(outcome, Relaxation::Stalled { .. }) {
            return direct;
        }
        let relaxed = tally(&|id| !dropped[id]);
        if direct.0 > relaxed.0 {
            direct
        } else {
            relaxed
        }
    }
}

/// Steps 3 and 4 of the paper with packice's relaxation: places `counts[k]` floes of each
/// class `k` of `spec`, in `order`.
fn random_stage(spec: &FieldSpec, counts: &[usize], order: &[usize], seed: u64) -> RandomStage {
    let mut rng = SeededRng::new(seed);
    let max_half_diagonal = spec
        .classes
        .iter()
        .map(|c| 0.5 * c.length_m.hypot(c.width_m))
        .fold(0.0, Real::max);
    let mut grid = Grid::new(spec.area, 2.0 * max_half_diagonal + spec.min_gap_m);
    let mut lattice = Lattice::new(spec.area, spec.lattice_spacing_m);
    let mut floes: Vec<GeneratedFloe> = Vec::with_capacity(counts.iter().sum());
    let mut deferred: Vec<usize> = Vec::new();
    let mut neighbours = Vec::new();
    let gap = spec.min_gap_m;

    // Step 4: search generation points for each floe.
    for (rank, &class) in order.iter().enumerate() {
        let c = &spec.classes[class];
        let inner_radius = 0.5 * c.length_m.min(c.width_m);
        // Clearances above the largest outer radius still to come are never looked at again.
        let cap = order[rank..]
            .iter()
            .map(|&k| 0.5 * spec.classes[k].length_m.hypot(spec.classes[k].width_m))
            .fold(0.0, Real::max)
            + gap;
        let shrunk = Aabb2::new(
            spec.area.min + Vector2::repeat(inner_radius),
            spec.area.max - Vector2::repeat(inner_radius),
        );
        let mut candidates = lattice.points_with_clearance(&shrunk, inner_radius + gap);
        for _ in 0..counts[class] {
            let yaw = rng.uniform() * std::f64::consts::PI;
            let shape = OrientedRect::new(Point2::origin(), c.length_m, c.width_m, yaw);
            let region = centre_region(&spec.area, &shape);
            let id = floes.len();
            let search = Room {
                lattice: &lattice,
                grid: &grid,
                floes: &floes,
                gap,
            }
            .search(
                &mut rng,
                &mut candidates,
                c,
                &shape,
                &region,
                TRIES_PER_FLOE,
                &mut neighbours,
            );
            let placed = search.free.is_some();
            let mut best = search.free.map(|p| (0.0, p)).or(search.least_overlap);
            if !placed {
                // No point is free for this floe: find the least overlapping of random points
                // outside every floe, for the relaxation to push free.
                if let Some(((i0, i1), (j0, j1))) = lattice.index_ranges(&region) {
                    for _ in 0..FALLBACK_TRIES {
                        let i = i0 + rng.below(i1 - i0 + 1);
                        let j = j0 + rng.below(j1 - j0 + 1);
                        let point = j * lattice.nx + i;
                        if lattice.clearance(point) <= 0.0 {
                            continue;
                        }
                        let p = lattice.point(point);
                        let rect = OrientedRect { centre: p, ..shape };
                        let bound = best.map_or(Real::INFINITY, |b| b.0);
                        let depth =
                            overlap_depth(&rect, &floes, &grid, gap, bound, &mut neighbours);
                        if depth < bound {
                            best = Some((depth, p));
                        }
                    }
                }
            }
            let centre = match best {
                Some((_, p)) => p,
                None => clamp_into(
                    &region,
                    spec.area.min + 0.5 * (spec.area.max - spec.area.min),
                ),
            };
            let rect = OrientedRect { centre, ..shape };
            if !placed {
                deferred.push(id);
            }
            lattice.record(&rect, cap);
            grid.insert(id, &centre);
            floes.push(GeneratedFloe { id, class, rect });
        }
    }

    let mut direct = vec![true; floes.len()];
    for &id in &deferred {
        direct[id] = false;
    }
    let placed_directly = floes.len() - deferred.len();
    let n_deferred = deferred.len();
    // On the paper's classes, relaxations came free with up to 25 % of the floes left to them
    // and stalled from 24.5 % on: above RELAXATION_MAX_DEFERRED, do not try.
    let outcome = if n_deferred as Real > RELAXATION_MAX_DEFERRED * floes.len() as Real {
        Relaxation::Skipped
    } else {
        relax(&mut floes, &mut grid, spec, deferred)
    };
    RandomStage {
        floes,
        direct,
        placed_directly,
        deferred: n_deferred,
        outcome,
    }
}

enum Relaxation {
    Done {
        sweeps: usize,
    },
    Stalled {
        overlapping: Vec<(usize, usize)>,
    },
    /// Not run: too many floes found no free point ([`RELAXATION_MAX_DEFERRED`]).
    Skipped,
}

/// Pushes overlapping floes apart along their minimum translation vectors (Jacobi sweeps over
/// the floes that moved, larger floes moving less) until no pair is closer than `min_gap_m`.
fn relax(
    floes: &mut [GeneratedFloe],
    grid: &mut Grid,
    spec: &FieldSpec,
    mut active: Vec<usize>,
) -> Relaxation {
    let n = floes.len();
    let gap = spec.min_gap_m;
    let mut in_active = vec![false; n];
    let mut touched_flag = vec![false; n];
    let mut displacement = vec![Vector2::zeros(); n];
    let mut touched: Vec<usize> = Vec::new();
    let mut neighbours = Vec::new();
    let mut best_pairs = usize::MAX;
    let mut best_sweep = 0;
    for sweep in 0..MAX_SWEEPS {
        if active.is_empty() {
            return Relaxation::Done { sweeps: sweep };
        }
        for &i in &active {
            in_active[i] = true;
        }
        let mut overlapping = Vec::new();
        for &i in &active {
            let ri = floes[i].rect;
            grid.neighbours(&ri.centre, &mut neighbours);
            for &j in &neighbours {
                let j = j as usize;
                if j == i || (in_active[j] && j < i) {
                    continue;
                }
                let rj = floes[j].rect;
                let Some(p) = ri.penetration(&rj, gap) else {
                    continue;
                };
                overlapping.push((i.min(j), i.max(j)));
                let (ai, aj) = (ri.area(), rj.area());
                let push = p.normal * (p.depth + RELAXATION_SLACK_M);
                displacement[i] -= push * (aj / (ai + aj));
                displacement[j] += push * (ai / (ai + aj));
                for k in [i, j] {
                    if !touched_flag[k] {
                        touched_flag[k] = true;
                        touched.push(k);
                    }
                }
            }
        }
        for &i in &active {
            in_active[i] = false;
        }
        if overlapping.is_empty() {
            // Every pair that involves a moved floe is at least `min_gap_m` apart, and pairs
            // of unmoved floes were apart already: done (the slack pushes are not applied).
            for &k in &touched {
                displacement[k] = Vector2::zeros();
                touched_flag[k] = false;
            }
            return Relaxation::Done { sweeps: sweep + 1 };
        }
        if overlapping.len() < best_pairs {
            best_pairs = overlapping.len();
            best_sweep = sweep;
        } else if sweep - best_sweep > STALL_SWEEPS {
            overlapping.sort_unstable();
            overlapping.dedup();
            return Relaxation::Stalled { overlapping };
        }
        touched.sort_unstable();
        for &k in &touched {
            let rect = &mut floes[k].rect;
            let region = centre_region(&spec.area, rect);
            let old = rect.centre;
            rect.centre = clamp_into(&region, old + displacement[k]);
            grid.relocate(k, &old, &rect.centre);
            displacement[k] = Vector2::zeros();
            touched_flag[k] = false;
        }
        active = std::mem::take(&mut touched);
    }
    let mut overlapping = Vec::new();
    for (i, f) in floes.iter().enumerate() {
        grid.neighbours(&f.rect.centre, &mut neighbours);
        for &j in &neighbours {
            let j = j as usize;
            if j > i && f.rect.penetration(&floes[j].rect, gap).is_some() {
                overlapping.push((i, j));
            }
        }
    }
    Relaxation::Stalled { overlapping }
}
