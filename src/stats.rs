//! The mean of a correlated time series and its 95 % interval by block averaging (Flyvbjerg
//! and Petersen 1989): the series is cut into `n` consecutive blocks of equal length, and the
//! interval is t(0.975, n-1) s / sqrt(n), s the standard deviation of the block means and
//! t Student's quantile, computed exactly ([`t_quantile`]). The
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

/// Student's t at 97.5 % (two-sided 95 %) for `dof` degrees of freedom, exact (see
/// [`t_quantile`]); 0 degrees of freedom are taken as 1.
pub fn t975(dof: usize) -> Real {
    t_quantile(0.975, dof.max(1))
}

/// The `p` quantile of Student's t with `dof` >= 1 degrees of freedom, 0 < `p` < 1: the root
/// of [`t_two_sided`] (which rises with t) at 2 p - 1, by doubling a bracket from [0, 1] and
/// then bisecting it until it is one float wide: within 1e-14 relative of the quantile (the
/// rounding of the distribution function's sum; no table, no asymptotic series, so as right
/// at 31 or 1000 degrees of freedom as at 3). The cost is some 60 evaluations of `dof / 2`
/// terms each.
pub fn t_quantile(p: Real, dof: usize) -> Real {
    assert!(p > 0.0 && p < 1.0, "t quantile at p = {p}, outside (0, 1)");
    assert!(dof >= 1, "t quantile with 0 degrees of freedom");
    if p < 0.5 {
        return -t_quantile(1.0 - p, dof);
    }
    let target = 2.0 * p - 1.0;
    let (mut lo, mut hi): (Real, Real) = (0.0, 1.0);
    // (Far enough into the tail that the sum cannot reach the target, the bracket runs off
    // to infinity and so does the answer.)
    while hi.is_finite() && t_two_sided(hi, dof) < target {
        lo = hi;
        hi *= 2.0;
    }
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return hi;
        }
        if t_two_sided(mid, dof) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// P(|T| < t), t >= 0, for Student's t with `dof` >= 1 degrees of freedom: the closed forms
/// of Abramowitz and Stegun (1964), Handbook of Mathematical Functions, 26.7.3 (odd `dof`)
/// and 26.7.4 (even `dof`), finite sums of positive terms in powers of cos(theta), theta =
/// atan(t / sqrt(dof)). For whole degrees of freedom they equal 1 - I_x(dof / 2, 1 / 2), the
/// regularised incomplete beta at x = dof / (dof + t^2), with no continued fraction to
/// truncate:
///
/// - odd: (2 / pi) (theta + sin cos (1 + 2/3 c^2 + (2 4)/(3 5) c^4 + ...)), the last power
///   c^(dof - 3), c = cos(theta) (just 2 theta / pi at 1 degree of freedom);
/// - even: sin (1 + 1/2 c^2 + (1 3)/(2 4) c^4 + ...), the last power c^(dof - 2).
pub fn t_two_sided(t: Real, dof: usize) -> Real {
    let theta = (t / (dof as Real).sqrt()).atan();
    let (sin, cos) = theta.sin_cos();
    let c2 = cos * cos;
    // 1 + sum over k = 1..=terms of prod over j = 1..=k of r_j c^2, r_j = 2 j / (2 j + 1)
    // (odd) or (2 j - 1) / (2 j) (even).
    let series = |terms: usize, odd: bool| {
        let (mut term, mut sum): (Real, Real) = (1.0, 1.0);
        for j in 1..=terms {
            let (num, den) = if odd {
                (2 * j, 2 * j + 1)
            } else {
                (2 * j - 1, 2 * j)
            };
            term *= num as Real / den as Real * c2;
            sum += term;
        }
        sum
    };
    if dof % 2 == 1 {
        let inner = if dof == 1 {
            0.0
        } else {
            sin * cos * series((dof - 3) / 2, true)
        };
        std::f64::consts::FRAC_2_PI * (theta + inner)
    } else {
        sin * series((dof - 2) / 2, false)
    }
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
/// freedom, exact at any n); `None` for fewer than 2 samples.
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
        let t3 = 3.1824463052837095;
        assert!((r.ci95 - t3 * (5.0_f64 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!(r.blocks, 4);
        assert!(mean_of_independent(&[7.0]).is_none());
    }

    #[test]
    fn t_quantile_matches_the_standard_table_at_and_beyond_30_dof() {
        // t(0.975, dof) as printed in standard t tables, to their three decimals.
        let table = [
            (1, 12.706),
            (2, 4.303),
            (5, 2.571),
            (10, 2.228),
            (30, 2.042),
            (31, 2.040),
            (40, 2.021),
            (60, 2.000),
            (100, 1.984),
            (120, 1.980),
            (1000, 1.962),
        ];
        for (dof, t) in table {
            assert!((t975(dof) - t).abs() <= 0.0005, "dof {dof}: {}", t975(dof));
        }
        // Beyond 30 it keeps falling towards the normal's 1.959964 (the old table stopped at
        // 30 and gave 2.042 for every larger dof).
        assert!(t975(31) < t975(30) && t975(1000) < t975(120));
        assert!(t975(100_000) > 1.959_963_984_540_054 && t975(100_000) < 1.959_99);
    }

    #[test]
    fn t_quantile_is_exact_to_1e_13() {
        // Closed forms: 1 dof is the Cauchy, tan(pi (p - 1/2)); 2 dof, t = a sqrt(2 / (1 - a^2))
        // with a = 2 p - 1.
        let rel = |a: Real, b: Real| ((a - b) / b).abs();
        let pi = std::f64::consts::PI;
        for p in [0.6, 0.9, 0.975, 0.995, 0.9995] {
            assert!(
                rel(t_quantile(p, 1), (pi * (p - 0.5)).tan()) < 1e-13,
                "p {p}"
            );
            let a: Real = 2.0 * p - 1.0;
            let t2 = a * (2.0 / (1.0 - a * a)).sqrt();
            assert!(rel(t_quantile(p, 2), t2) < 1e-13, "p {p}");
        }
        // Others from the incomplete beta at 30 digits (mpmath 1.3: findroot of
        // 1 - betainc(dof/2, 1/2, 0, dof/(dof + t^2), regularized) / 2 - p).
        let reference = [
            (0.975, 3, 3.1824463052837095),
            (0.975, 5, 2.5705818356363155),
            (0.975, 9, 2.2621571627982053),
            (0.975, 10, 2.228138851986275),
            (0.975, 30, 2.042272456301238),
            (0.975, 31, 2.0395134463964086),
            (0.975, 40, 2.0210753903062733),
            (0.975, 60, 2.0002978220142604),
            (0.975, 100, 1.9839715185235522),
            (0.975, 120, 1.979930405082441),
            (0.975, 1000, 1.9623390808264085),
            (0.995, 7, 3.499483297350494),
            (0.9, 4, 1.5332062740589438),
        ];
        for (p, dof, t) in reference {
            assert!(
                rel(t_quantile(p, dof), t) < 1e-13,
                "p {p} dof {dof}: {}",
                t_quantile(p, dof)
            );
            assert_eq!(t_quantile(1.0 - p, dof), -t_quantile(p, dof));
        }
        assert_eq!(t975(0), t975(1));
    }
}
