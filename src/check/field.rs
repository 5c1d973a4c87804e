//! The ice field's check: the field generated (or refused, with the densest concentration
//! at which every count is met) and an overlap sweep independent of the generator.

use crate::geometry::OrientedRect;
use crate::ice_field::{self, FieldSpec, GeneratedFloe, IceField};
use crate::math::Real;
use crate::scene::Scene;

use super::report::{CheckRow, Verdict};

/// The scene's ice field, or the refused "ice field" row when the generator fell short of
/// floes (with the densest concentration at which it meets every count).
pub(super) fn generate_field(scene: &Scene) -> std::result::Result<IceField, CheckRow> {
    let spec = FieldSpec::from_scene(scene);
    ice_field::generate(&spec, scene.seed).map_err(|short| {
        let met = densest_met(&spec, scene.seed, short.reached);
        CheckRow {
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
        }
    })
}

/// The "ice field" row of a generated field: its floes, concentration and deepest overlap.
pub(super) fn field_row(field: &IceField) -> CheckRow {
    let worst = deepest_overlap(&field.floes);
    CheckRow {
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
    }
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
}
