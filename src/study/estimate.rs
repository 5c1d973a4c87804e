//! The study's estimates from its runs: each value's mean paired difference to the
//! reference with its t interval and, for a step size, Richardson's order and zero-step
//! limit (or why it cannot be made).

use super::{Knob, Richardson, Study, StudyRow, StudyRun};
use crate::math::Real;
use crate::stats::{self, MeanWithInterval};

/// Combines the runs into the study's rows (in the order of `values`), the reference at
/// `values[reference]`.
pub fn combine(
    scene: &str,
    knob: Knob,
    speed_mps: Real,
    values: &[String],
    reference: usize,
    runs: &[StudyRun],
) -> Study {
    // By seed, whatever order the runs finished in: the sums, and so the study, are the same
    // from one call to the next.
    let mut runs: Vec<&StudyRun> = runs.iter().collect();
    runs.sort_by_key(|r| r.seed);
    let resistance = |value: &str| -> Vec<(u64, Real)> {
        runs.iter()
            .filter(|r| r.value == value)
            .filter_map(|r| r.ice_resistance_n.map(|m| (r.seed, m.mean)))
            .collect()
    };
    let reference_runs = resistance(&values[reference]);
    let reference_mean = mean(reference_runs.iter().map(|p| p.1));
    let mut rows: Vec<StudyRow> = values
        .iter()
        .map(|value| {
            let mine = resistance(value);
            let of_value: Vec<&&StudyRun> = runs.iter().filter(|r| &r.value == value).collect();
            let ice = match mine.len() {
                0 => None,
                1 => of_value
                    .iter()
                    .find_map(|r| r.ice_resistance_n.filter(|_| r.seed == mine[0].0)),
                _ => stats::mean_of_independent(&mine.iter().map(|p| p.1).collect::<Vec<_>>()),
            };
            let differences: Vec<Real> = mine
                .iter()
                .filter_map(|&(seed, r)| {
                    reference_runs.iter().find(|p| p.0 == seed).map(|p| r - p.1)
                })
                .collect();
            let error = if value == &values[reference] {
                Some(MeanWithInterval {
                    mean: 0.0,
                    ci95: 0.0,
                    blocks: differences.len(),
                })
            } else {
                stats::mean_of_independent(&differences)
            };
            StudyRow {
                value: value.clone(),
                seeds: mine.iter().map(|p| p.0).collect(),
                ice_resistance_n: ice,
                wall_s: mean(of_value.iter().map(|r| r.wall_s)).unwrap_or(0.0),
                relative_error: error
                    .zip(reference_mean)
                    .map(|(e, m)| e.mean / m)
                    .filter(|r| r.is_finite()),
                significant: error.is_some_and(|e| e.mean.abs() > e.ci95 && e.ci95 > 0.0),
                error_n: error,
                error_vs_limit_n: None,
            }
        })
        .collect();
    let (richardson, richardson_note) = if knob.is_step_size() {
        match richardson(values, &rows) {
            Ok(r) => {
                for row in &mut rows {
                    row.error_vs_limit_n = row.ice_resistance_n.map(|m| m.mean - r.limit_n);
                }
                (Some(r), None)
            }
            Err(why) => (None, Some(why)),
        }
    } else {
        (None, None)
    };
    Study {
        scene: scene.to_owned(),
        knob,
        key: knob.key().to_owned(),
        speed_mps,
        reference: values[reference].clone(),
        rows,
        richardson,
        richardson_note,
    }
}

fn mean(values: impl Iterator<Item = Real>) -> Option<Real> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as Real)
}

/// Richardson's estimate from the three smallest values, or why it cannot be made.
fn richardson(values: &[String], rows: &[StudyRow]) -> Result<Richardson, String> {
    let mut points: Vec<(Real, MeanWithInterval)> = values
        .iter()
        .zip(rows)
        .filter_map(|(v, row)| Some((v.parse::<Real>().ok()?, row.ice_resistance_n?)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    if points.len() < 3 {
        return Err(format!(
            "needs three values with a result, has {}",
            points.len()
        ));
    }
    let [(h1, r1), (h2, r2), (h3, r3)] = [points[0], points[1], points[2]];
    let ratio = h2 / h1;
    if ((h3 / h2) / ratio - 1.0).abs() > 1e-6 {
        return Err(format!(
            "the three smallest values ({h1}, {h2}, {h3}) are not in a constant ratio"
        ));
    }
    let (d1, d2) = (r2.mean - r1.mean, r3.mean - r2.mean);
    // Each difference against the intervals of its two ends (added in quadrature): a
    // difference inside it is noise, and an order from it would be noise too.
    let noise = |a: MeanWithInterval, b: MeanWithInterval| a.ci95.hypot(b.ci95);
    if d1.abs() <= noise(r1, r2) || d2.abs() <= noise(r2, r3) {
        return Err(format!(
            "the changes between the values ({d1:+.2} N, {d2:+.2} N) are within their 95 % \
             intervals ({:.2} N, {:.2} N): the step's effect is not resolved by these fields",
            noise(r1, r2),
            noise(r2, r3)
        ));
    }
    if d1.signum() != d2.signum() {
        return Err(format!(
            "the changes between the values ({d1:+.2} N, {d2:+.2} N) differ in sign: not in \
             the asymptotic range"
        ));
    }
    let order = (d2 / d1).ln() / ratio.ln();
    let limit_n = r1.mean - d1 / (ratio.powf(order) - 1.0);
    if !(order.is_finite() && limit_n.is_finite()) || order <= 0.0 {
        return Err(format!(
            "the changes ({d1:+.2} N, {d2:+.2} N) shrink towards the larger step: no positive \
             order"
        ));
    }
    Ok(Richardson {
        values: [h1, h2, h3],
        ratio,
        order,
        limit_n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(value: &str, seed: u64, r: Real, wall: Real) -> StudyRun {
        StudyRun {
            value: value.to_owned(),
            seed,
            speed_mps: 1.0,
            duration_s: None,
            ice_resistance_n: Some(MeanWithInterval {
                mean: r,
                ci95: 0.01,
                blocks: 10,
            }),
            wall_s: wall,
            steps: 1,
            dt_s: 1e-5,
            scene_source: String::new(),
            build: String::new(),
        }
    }

    fn strings(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn paired_differences_remove_what_the_fields_share() {
        // Fields differ by 0, 5, 10 N; the coarse value adds 1.0, 1.2, 0.8 N to each.
        let runs = [
            run("0.1", 1, 10.0, 100.0),
            run("0.1", 2, 15.0, 100.0),
            run("0.1", 3, 20.0, 100.0),
            run("0.2", 1, 11.0, 50.0),
            run("0.2", 2, 16.2, 50.0),
            run("0.2", 3, 20.8, 50.0),
        ];
        let values = strings(&["0.2", "0.1"]);
        let reference = Knob::Dt.reference(&values, None).unwrap();
        assert_eq!(reference, 1, "the smallest step is the reference");
        let s = combine("x", Knob::Dt, 1.0, &values, reference, &runs);
        let e = s.rows[0].error_n.unwrap();
        assert!((e.mean - 1.0).abs() < 1e-12);
        // sd of (1.0, 1.2, 0.8) = 0.2; t(0.975, 2) = 0.95 sqrt(2 / (1 - 0.95^2)) = 4.3027;
        // / sqrt(3).
        let t2 = 0.95 * (2.0_f64 / (1.0 - 0.95 * 0.95)).sqrt();
        assert!((e.ci95 - t2 * 0.2 / 3f64.sqrt()).abs() < 1e-9, "{e:?}");
        assert!(s.rows[0].significant);
        assert!((s.rows[0].relative_error.unwrap() - 1.0 / 15.0).abs() < 1e-12);
        assert_eq!(s.rows[1].error_n.unwrap().mean, 0.0);
        assert_eq!(s.rows[0].wall_s, 50.0);
        // Unpaired, the spread between fields (sd 5 N) would hide the 1 N effect.
        let unpaired = s.rows[0].ice_resistance_n.unwrap();
        assert!(unpaired.ci95 > 10.0);
    }

    #[test]
    fn richardson_recovers_a_known_order_and_limit() {
        // R(h) = 20 + 300 h^2 at h = 0.1, 0.2, 0.4: 23, 32, 68.
        let runs = [
            run("0.1", 1, 23.0, 4.0),
            run("0.2", 1, 32.0, 2.0),
            run("0.4", 1, 68.0, 1.0),
        ];
        let values = strings(&["0.1", "0.2", "0.4"]);
        let s = combine("x", Knob::Dt, 1.0, &values, 0, &runs);
        let r = s.richardson.expect("an estimate");
        assert!((r.order - 2.0).abs() < 1e-9, "{r:?}");
        assert!((r.limit_n - 20.0).abs() < 1e-9, "{r:?}");
        assert!((s.rows[0].error_vs_limit_n.unwrap() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn richardson_refuses_noise() {
        let mut runs = vec![
            run("0.1", 1, 20.0, 4.0),
            run("0.2", 1, 20.5, 2.0),
            run("0.4", 1, 21.0, 1.0),
        ];
        for r in &mut runs {
            r.ice_resistance_n.as_mut().unwrap().ci95 = 2.0;
        }
        let values = strings(&["0.1", "0.2", "0.4"]);
        let s = combine("x", Knob::Dt, 1.0, &values, 0, &runs);
        assert!(s.richardson.is_none());
        assert!(s.richardson_note.unwrap().contains("within their 95 %"));
    }
}
