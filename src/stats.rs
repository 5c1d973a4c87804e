//! The mean of a correlated time series and its 95 % interval by block averaging (Flyvbjerg
//! and Petersen 1989): the series is cut into `n` consecutive blocks of equal length, and the
//! interval is t(0.975, n-1) s / sqrt(n), s the standard deviation of the block means. The
//! rule used by packice: n = 10 blocks (blocks long against the force's correlation time when
//! the averaging window spans several ship lengths), never fewer than 2 samples a block.

use serde::Serialize;

use crate::math::Real;

/// A mean with its 95 % confidence half-width.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct MeanWithInterval {
    /// Mean.
    pub mean: Real,
    /// Half-width of the 95 % interval.
    pub ci95: Real,
    /// Blocks used (independent samples, for [`mean_of_independent`]).
    pub blocks: usize,
}

/// Student's t at 97.5 % for 1..=30 degrees of freedom (two-sided 95 %).
const T975: [Real; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// Student's t at 97.5 % for `dof` >= 1 degrees of freedom (the value at 30 beyond it).
pub fn t975(dof: usize) -> Real {
    T975[dof.clamp(1, 30) - 1]
}

/// Blocks used by [`block_average`] when the series is long enough.
pub const BLOCKS: usize = 10;

/// Mean and 95 % interval of `samples` by block averaging with up to [`BLOCKS`] blocks;
/// `None` for fewer than 4 samples.
pub fn block_average(samples: &[Real]) -> Option<MeanWithInterval> {
    if samples.len() < 4 {
        return None;
    }
    let n = BLOCKS.min(samples.len() / 2);
    let len = samples.len() / n;
    let used = &samples[samples.len() - n * len..];
    let means: Vec<Real> = used
        .chunks(len)
        .map(|b| b.iter().sum::<Real>() / len as Real)
        .collect();
    mean_of_independent(&means)
}

/// Mean and 95 % interval of independent samples (Student's t with n - 1 degrees of
/// freedom, 2.042 beyond 30, a little wide there); `None` for fewer than 2 samples.
pub fn mean_of_independent(samples: &[Real]) -> Option<MeanWithInterval> {
    let n = samples.len();
    if n < 2 {
        return None;
    }
    let mean = samples.iter().sum::<Real>() / n as Real;
    Some(MeanWithInterval {
        mean,
        ci95: t975(n - 1) * (sample_variance(samples, mean) / n as Real).sqrt(),
        blocks: n,
    })
}

/// Unbiased variance of `samples` about their `mean` (n - 1 in the denominator; at least
/// two samples).
pub fn sample_variance(samples: &[Real], mean: Real) -> Real {
    samples.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (samples.len() - 1) as Real
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SeededRng;

    #[test]
    fn interval_covers_the_true_mean_about_95_percent_of_the_time() {
        // AR(1) noise (correlation 0.9 step to step) around 3.0: over 400 series the interval
        // must cover 3.0 in 95 % +- 3.3 % (3 sigma of a binomial at 400 trials).
        let mut rng = SeededRng::new(11);
        let mut covered = 0;
        let trials = 400;
        for _ in 0..trials {
            let mut x = 0.0;
            let series: Vec<Real> = (0..5000)
                .map(|_| {
                    let e = (0..12).map(|_| rng.uniform()).sum::<Real>() - 6.0;
                    x = 0.9 * x + e;
                    3.0 + x
                })
                .collect();
            let r = block_average(&series).unwrap();
            if (r.mean - 3.0).abs() <= r.ci95 {
                covered += 1;
            }
        }
        let rate = covered as Real / trials as Real;
        assert!((rate - 0.95).abs() < 0.033, "coverage {rate}");
    }

    #[test]
    fn constant_series_has_no_spread_and_short_ones_none() {
        let r = block_average(&[2.5; 100]).unwrap();
        assert_eq!((r.mean, r.ci95, r.blocks), (2.5, 0.0, 10));
        assert!(block_average(&[1.0, 2.0, 3.0]).is_none());
        assert_eq!(block_average(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap().blocks, 2);
    }

    #[test]
    fn independent_samples_get_the_t_interval() {
        // 1, 2, 3, 4: mean 2.5, s^2 = 5/3, half-width t(0.975, 3) sqrt(5/12).
        let r = mean_of_independent(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(r.mean, 2.5);
        assert!((r.ci95 - 3.182 * (5.0_f64 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!(r.blocks, 4);
        assert!(mean_of_independent(&[7.0]).is_none());
    }
}
