//! The precision rule: the resistance's interval small enough ends a speed early.

use crate::math::Real;
use crate::stats::block_average;

/// The rule that may end a speed before the bow leaves the ice (see
/// [`crate::scene::config::Resistance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PrecisionRule {
    /// Largest 95 % half-width, as a fraction of the mean.
    pub(super) fraction: Real,
    /// Shortest window, s.
    pub(super) min_window_s: Real,
}

/// How often the rule looks, s of window.
const PRECISION_CHECK_S: Real = 0.1;

impl PrecisionRule {
    /// Whether the window so far (`window_s` long, one sample of `resistance` per coupling
    /// interval `interval_s`) meets the rule; looked at every [`PRECISION_CHECK_S`].
    pub(super) fn met(&self, window_s: Real, resistance: &[Real], interval_s: Real) -> bool {
        let every = ((PRECISION_CHECK_S / interval_s).round() as usize).max(1);
        if window_s < self.min_window_s || !resistance.len().is_multiple_of(every) {
            return false;
        }
        block_average(resistance).is_some_and(|r| r.ci95 <= self.fraction * r.mean.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_precision_rule_waits_for_the_window_and_the_interval() {
        let rule = PrecisionRule {
            fraction: 0.1,
            min_window_s: 1.0,
        };
        let dt = 1e-3;
        // A steady force: met once the window is long enough, at a look (every 0.1 s).
        let steady = vec![10.0; 1000];
        assert!(rule.met(1.0, &steady, dt));
        assert!(!rule.met(0.999, &steady[..999], dt));
        assert!(!rule.met(1.001, &steady[..999], dt));
        // Blocks of 100 samples alternating 5 and 15 N: the mean is 10 N, the interval
        // t(0.975, 9) * 5.27 / sqrt(10) = 3.8 N, wider than 1 N.
        let noisy: Vec<Real> = (0..1000)
            .map(|k| if (k / 100) % 2 == 0 { 5.0 } else { 15.0 })
            .collect();
        assert!(!rule.met(1.0, &noisy, dt));
        let loose = PrecisionRule {
            fraction: 0.5,
            ..rule
        };
        assert!(loose.met(1.0, &noisy, dt));
    }
}
