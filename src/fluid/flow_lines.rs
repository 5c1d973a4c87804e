//! Two flows side by side on the lines where they matter to the floes: along the hull's side
//! 2, 5, 10 and 20 cm off it, ahead of the stem on the centreline, and across the bow wave,
//! all at the floes' depth (`packice flow-lines`). The lines are laid on the double body's
//! own section at that depth, so "2 cm off the hull" is 2 cm off the hull the panel flow
//! sees.

use super::panel::PanelSolution;
use super::sampled::SampledField;
use crate::math::{Real, Vector3};

/// The offsets of the lines along the hull's side, m.
pub const SIDE_OFFSETS_M: [Real; 4] = [0.02, 0.05, 0.10, 0.20];

/// Spacing of the points along a line, m.
pub const POINT_SPACING_M: Real = 0.02;

/// How far the lines ahead of the stem and across the bow wave reach, m.
pub const REACH_M: Real = 1.5;

/// How far aft of the stem the line across the bow wave lies, m.
pub const BOW_WAVE_LINE_AFT_M: Real = 0.3;

/// A point of a line, in the ship's frame (x from the AP, y to port), m.
#[derive(Clone, Debug, PartialEq)]
pub struct LinePoint {
    /// The line: `side_2cm` ... `side_20cm`, `ahead`, `bow_wave`.
    pub line: String,
    /// Distance along the line, m: x for the side lines, from the stem for `ahead`, from the
    /// hull's side for `bow_wave`.
    pub s_m: Real,
    /// x, m.
    pub x_m: Real,
    /// y, m.
    pub y_m: Real,
}

/// The lines round the body of `solution` at depth `depth_m` below the calm surface.
pub fn hull_lines(solution: &PanelSolution, depth_m: Real) -> Vec<LinePoint> {
    let (mut x_min, mut x_max) = (Real::INFINITY, Real::NEG_INFINITY);
    for p in &solution.panels {
        for c in &p.corners {
            x_min = x_min.min(c.x);
            x_max = x_max.max(c.x);
        }
    }
    let z = -depth_m;
    let far = 10.0 * (x_max - x_min).max(1.0);
    let steps = |length: Real| (length / POINT_SPACING_M).floor() as usize;
    let mut points = Vec::new();
    // The side: every x where the section at this depth has a breadth.
    let xs: Vec<Real> = (0..=steps(x_max - x_min))
        .map(|i| x_min + i as Real * POINT_SPACING_M)
        .collect();
    let breadths: Vec<(Real, Real)> = xs
        .iter()
        .filter_map(|&x| solution.half_breadth(x, z, far).map(|b| (x, b)))
        .collect();
    for d in SIDE_OFFSETS_M {
        let line = format!("side_{}cm", (d * 100.0).round());
        for &(x, b) in &breadths {
            points.push(LinePoint {
                line: line.clone(),
                s_m: x,
                x_m: x,
                y_m: b + d,
            });
        }
    }
    // The stem: the foremost x of the section.
    let stem = breadths.last().map_or(x_max, |&(x, _)| x);
    let stem = (0..40).fold(stem, |x, _| {
        let next = x + 0.25 * POINT_SPACING_M;
        if solution.contains(&Vector3::new(next, 0.0, z)) {
            next
        } else {
            x
        }
    });
    for i in 1..=steps(REACH_M) {
        let s = i as Real * POINT_SPACING_M;
        points.push(LinePoint {
            line: "ahead".into(),
            s_m: s,
            x_m: stem + s,
            y_m: 0.0,
        });
    }
    let x_wave = stem - BOW_WAVE_LINE_AFT_M;
    if let Some(b) = solution.half_breadth(x_wave, z, far) {
        for i in 1..=steps(REACH_M) {
            let s = i as Real * POINT_SPACING_M;
            points.push(LinePoint {
                line: "bow_wave".into(),
                s_m: s,
                x_m: x_wave,
                y_m: b + s,
            });
        }
    }
    points
}

/// Both flows at one point of a line (tank-frame water velocities, m/s).
#[derive(Clone, Debug, PartialEq)]
pub struct LineSample {
    /// The point.
    pub point: LinePoint,
    /// The double-body flow at the ship's speed.
    pub panel: Vector3,
    /// The recorded flow, where it has water.
    pub recorded: Option<Vector3>,
    /// The recorded free surface's height, m.
    pub surface_z_m: Option<Real>,
}

/// The double-body flow of `solution` at `speed_mps` and the recorded `field` at `points`,
/// `depth_m` below the calm surface (the recording is already at its depth below the local
/// surface).
pub fn sample_lines(
    points: Vec<LinePoint>,
    solution: &PanelSolution,
    depth_m: Real,
    speed_mps: Real,
    field: &SampledField,
) -> Vec<LineSample> {
    use rayon::prelude::*;
    points
        .into_par_iter()
        .map(|point| {
            let p = Vector3::new(point.x_m, point.y_m, -depth_m);
            let panel = solution.velocity(&p) * speed_mps;
            let recorded = field.at(point.x_m, point.y_m);
            LineSample {
                point,
                panel,
                recorded: recorded.map(|s| s.velocity),
                surface_z_m: recorded.map(|s| s.surface_z),
            }
        })
        .collect()
}
