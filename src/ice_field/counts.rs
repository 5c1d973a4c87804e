//! How many floes of each class (paper §3.2 step 3).
//!
//! The rule: N_i = round(p_i N), with the total N the integer that brings
//! sum_i N_i a_i b_i closest to C A (A the generation area, C the target concentration).
//! N is searched around the real solution N* = C A / sum_i p_i a_i b_i; a tie goes to the
//! smaller N. Rounding is half away from zero.

use crate::math::Real;

/// A floe size class.
#[derive(Clone, Debug, PartialEq)]
pub struct FloeClass {
    /// Side along the floe's x axis, m.
    pub length_m: Real,
    /// Side along the floe's y axis, m.
    pub width_m: Real,
    /// Probability by count.
    pub probability: Real,
}

impl FloeClass {
    /// Plan area a b, m^2.
    pub fn area_m2(&self) -> Real {
        self.length_m * self.width_m
    }
}

/// The counts the generator must meet.
#[derive(Clone, Debug, PartialEq)]
pub struct CountPlan {
    /// The real-valued total N* = C A / sum p_i a_i b_i.
    pub total_real: Real,
    /// The chosen integer N (the counts, being rounded, may sum to one or two less or more).
    pub total: usize,
    /// N_i per class, in the classes' order.
    pub counts: Vec<usize>,
    /// sum N_i a_i b_i / A: the concentration the counts give.
    pub concentration: Real,
}

impl CountPlan {
    /// Number of floes, sum N_i.
    pub fn floes(&self) -> usize {
        self.counts.iter().sum()
    }
}

/// The target count of each class for concentration `concentration` over `area_m2`.
pub fn target_counts(classes: &[FloeClass], area_m2: Real, concentration: Real) -> CountPlan {
    let mean_area: Real = classes.iter().map(|c| c.probability * c.area_m2()).sum();
    let target_ice = concentration * area_m2;
    let total_real = target_ice / mean_area;
    let counts_for = |n: usize| -> Vec<usize> {
        classes
            .iter()
            .map(|c| (c.probability * n as Real).round() as usize)
            .collect()
    };
    let ice_area = |counts: &[usize]| -> Real {
        classes
            .iter()
            .zip(counts)
            .map(|(c, &k)| k as Real * c.area_m2())
            .sum()
    };
    let lo = (total_real.floor() as usize).saturating_sub(2);
    let hi = total_real.ceil() as usize + 2;
    let total = (lo..=hi)
        .min_by(|&a, &b| {
            let ea = (ice_area(&counts_for(a)) - target_ice).abs();
            let eb = (ice_area(&counts_for(b)) - target_ice).abs();
            ea.total_cmp(&eb).then(a.cmp(&b))
        })
        .unwrap_or(0);
    let counts = counts_for(total);
    CountPlan {
        total_real,
        total,
        concentration: ice_area(&counts) / area_m2,
        counts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_classes() -> Vec<FloeClass> {
        [
            (0.075, 0.075, 0.333),
            (0.10, 0.075, 0.240),
            (0.10, 0.10, 0.177),
            (0.125, 0.125, 0.102),
            (0.15, 0.125, 0.079),
            (0.15, 0.15, 0.069),
        ]
        .iter()
        .map(|&(l, w, p)| FloeClass {
            length_m: l,
            width_m: w,
            probability: p,
        })
        .collect()
    }

    #[test]
    fn paper_field_counts_follow_the_rule() {
        // Hand computation: sum p_i a_i b_i = 0.010070625 m^2; C A = 0.6 * 147 = 88.2 m^2;
        // N* = 8758.146. Around it, N = 8759 gives round(p_i N) = 2917, 2102, 1550, 893, 692,
        // 604 with an ice area of 88.19125 m^2, the closest to 88.2 (N = 8758: 88.185625;
        // N = 8760: 88.216875). Those counts sum to 8758 floes.
        let plan = target_counts(&paper_classes(), 21.0 * 7.0, 0.60);
        assert!((plan.total_real - 88.2 / 0.010070625).abs() < 1e-9);
        assert_eq!(plan.total, 8759);
        assert_eq!(plan.counts, vec![2917, 2102, 1550, 893, 692, 604]);
        assert_eq!(plan.floes(), 8758);
        assert!((plan.concentration - 88.19125 / 147.0).abs() < 1e-12);
    }

    #[test]
    fn the_chosen_total_is_the_closest_to_the_target_area() {
        let classes = paper_classes();
        let area = 21.0 * 7.0;
        let plan = target_counts(&classes, area, 0.70);
        let err = |n: usize| -> Real {
            let a: Real = classes
                .iter()
                .map(|c| (c.probability * n as Real).round() * c.area_m2())
                .sum();
            (a - 0.7 * area).abs()
        };
        for n in plan.total - 20..plan.total + 20 {
            assert!(
                err(plan.total) <= err(n),
                "N = {n} is closer than {}",
                plan.total
            );
        }
    }
}
