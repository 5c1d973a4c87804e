//! An ensemble of resistance runs on different fields of the same pack ice (`packice run
//! SCENE --seed K` for a few K): the fields are independent samples, so the mean of their ice
//! resistances has a 95 % interval from their spread (Student's t, n - 1 degrees of freedom).
//! One run's block-averaging interval holds only the noise of its own time series; the
//! spread between fields also holds which floe chains happen to form, and on short windows it
//! is the larger (see docs/resistance-run.md).

use serde::Serialize;

use crate::math::Real;
use crate::stats::{self, MeanWithInterval};

/// One field's finished result at one speed.
#[derive(Clone, Copy, Debug)]
pub struct FieldResult {
    /// Seed the field was generated from.
    pub seed: u64,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The run's ice resistance with its own (block-averaging) interval, N.
    pub ice_resistance_n: MeanWithInterval,
    /// Wall time of the run at this speed, s.
    pub wall_s: Real,
}

/// The ensemble at one speed.
#[derive(Clone, Debug, Serialize)]
pub struct SpeedEnsemble {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Seeds of the fields that finished this speed, in the order given.
    pub seeds: Vec<u64>,
    /// Mean over the fields, with the 95 % interval from their spread (`blocks` = fields);
    /// `None` for a single field.
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Standard deviation of the fields' ice resistances, N (`None` for a single field).
    pub between_field_sd_n: Option<Real>,
    /// The standard error one run's interval states (its ci95 / t), root mean square over
    /// the fields, N: set against `between_field_sd_n` it says how much one run's interval
    /// understates the uncertainty.
    pub one_run_standard_error_n: Real,
    /// Wall time of the fields at this speed together, s.
    pub wall_s: Real,
}

/// Groups the results by speed (ascending) and combines the fields at each.
pub fn combine(results: &[FieldResult]) -> Vec<SpeedEnsemble> {
    let mut speeds: Vec<Real> = results.iter().map(|r| r.speed_mps).collect();
    speeds.sort_by(Real::total_cmp);
    speeds.dedup();
    speeds
        .into_iter()
        .map(|u| {
            let at: Vec<&FieldResult> = results.iter().filter(|r| r.speed_mps == u).collect();
            let means: Vec<Real> = at.iter().map(|r| r.ice_resistance_n.mean).collect();
            let combined = stats::mean_of_independent(&means);
            let one_run_var = at
                .iter()
                .map(|r| {
                    let m = r.ice_resistance_n;
                    (m.ci95 / stats::t975(m.blocks.saturating_sub(1))).powi(2)
                })
                .sum::<Real>()
                / at.len() as Real;
            SpeedEnsemble {
                speed_mps: u,
                seeds: at.iter().map(|r| r.seed).collect(),
                ice_resistance_n: combined,
                between_field_sd_n: combined.map(|c| stats::sample_variance(&means, c.mean).sqrt()),
                one_run_standard_error_n: one_run_var.sqrt(),
                wall_s: at.iter().map(|r| r.wall_s).sum(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(seed: u64, speed_mps: Real, mean: Real, ci95: Real) -> FieldResult {
        FieldResult {
            seed,
            speed_mps,
            ice_resistance_n: MeanWithInterval {
                mean,
                ci95,
                blocks: 10,
            },
            wall_s: 100.0,
        }
    }

    #[test]
    fn five_fields_give_the_t_interval_of_their_spread() {
        // The five `quick` fields at 1.304 m/s of docs/resistance-run.md. t(0.975) at 4 and 9
        // degrees of freedom, from the incomplete beta at 30 digits (mpmath 1.3), as in
        // src/stats.rs.
        let (t4, t9) = (2.7764451051977943, 2.2621571627982053);
        let r = [20.65, 17.57, 18.61, 13.99, 18.17];
        let fields: Vec<FieldResult> = r
            .iter()
            .zip([1, 2, 3, 4, 2024])
            .map(|(&m, k)| field(k, 1.304, m, t9 * 1.2))
            .collect();
        let e = combine(&fields);
        assert_eq!(e.len(), 1);
        let e = &e[0];
        let mean = r.iter().sum::<Real>() / 5.0;
        let sd = (r.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / 4.0).sqrt();
        let c = e.ice_resistance_n.unwrap();
        assert!((c.mean - 17.798).abs() < 1e-9, "{}", c.mean);
        assert!((e.between_field_sd_n.unwrap() - sd).abs() < 1e-12);
        assert!((sd - 2.4229).abs() < 1e-3, "{sd}");
        assert!((c.ci95 - t4 * sd / 5.0_f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.blocks, 5);
        // Each run stated ± t9 x 1.2 with 10 blocks: a standard error of 1.2 N.
        assert!((e.one_run_standard_error_n - 1.2).abs() < 1e-12);
        assert_eq!(e.seeds, vec![1, 2, 3, 4, 2024]);
        assert_eq!(e.wall_s, 500.0);
    }

    #[test]
    fn speeds_are_grouped_and_a_lone_field_has_no_interval() {
        let e = combine(&[
            field(1, 1.304, 18.0, 3.0),
            field(1, 0.537, 3.0, 0.5),
            field(2, 1.304, 20.0, 3.0),
        ]);
        assert_eq!(
            e.iter().map(|s| s.speed_mps).collect::<Vec<_>>(),
            [0.537, 1.304]
        );
        assert!(e[0].ice_resistance_n.is_none() && e[0].between_field_sd_n.is_none());
        assert_eq!(e[0].seeds, vec![1]);
        let c = e[1].ice_resistance_n.unwrap();
        // Two fields, 18 and 20: mean 19, s = sqrt(2), half-width t(0.975, 1) s / sqrt(2),
        // t at one degree of freedom the Cauchy's tan(0.475 pi) = 12.7062.
        assert_eq!(c.mean, 19.0);
        assert!((c.ci95 - (0.475 * std::f64::consts::PI).tan()).abs() < 1e-12);
    }
}
