//! Pictures of a resistance run: the ice around the ship seen from above (like the paper's
//! Fig. 9), labelled, and the history of the ice force on the hull (like its Fig. 6).

use std::path::Path;

use plotters::prelude::*;

use crate::hull::HullMesh;
use crate::math::{Point3, Pose, Real};
use crate::output::Activity;
use crate::run::channel::FloeTop;
use crate::run::speed_record::Sample;
use crate::{Error, Result};

/// Pixels per metre of the top view.
const PX_PER_M: Real = 160.0;

fn plot_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Plot {
        path: path.to_path_buf(),
        message,
    }
}

/// The hull's waterline outline in the tank's plane: the widest half-breadth below `draft_m`
/// over bins of x, mirrored, moved by `pose`.
pub fn waterline_outline(mesh: &HullMesh, draft_m: Real, pose: &Pose) -> Vec<(Real, Real)> {
    const BINS: usize = 80;
    let (lo, hi) = mesh.bounds();
    let dx = (hi.x - lo.x) / BINS as Real;
    let mut half = [0.0 as Real; BINS + 1];
    for v in mesh.vertices.iter().filter(|v| v.z <= draft_m + 1e-9) {
        let k = (((v.x - lo.x) / dx).round() as usize).min(BINS);
        half[k] = half[k].max(v.y.abs());
    }
    let port = (0..=BINS).map(|k| (lo.x + k as Real * dx, half[k]));
    let starboard = (0..=BINS).rev().map(|k| (lo.x + k as Real * dx, -half[k]));
    port.chain(starboard)
        .map(|(x, y)| {
            let p = pose * Point3::new(x, y, draft_m);
            (p.x, p.y)
        })
        .collect()
}

/// What a top view is labelled with.
#[derive(Clone, Copy, Debug)]
pub struct TopViewLabel<'a> {
    /// The scene's name.
    pub scene: &'a str,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Simulated time, s.
    pub time_s: Real,
}

/// Height of the band above the picture (the caption), pixels.
const CAPTION_PX: u32 = 34;
/// Height of the band below it (scale bar and legend), pixels.
const LEGEND_PX: u32 = 34;
/// Text size, pixels.
const TEXT_PX: u32 = 18;
/// Open water.
const WATER: RGBColor = RGBColor(28, 78, 128);

/// The colour of a floe that is `activity`.
pub fn activity_colour(activity: Activity) -> RGBColor {
    match activity {
        Activity::Asleep => RGBColor(236, 240, 246),
        Activity::Coasting => RGBColor(140, 215, 160),
        Activity::Awake => RGBColor(255, 184, 77),
    }
}

/// The longest of 1, 2 and 5 times a power of ten, m, no longer than `max_m`.
fn scale_bar_m(max_m: Real) -> Real {
    let decade = (10.0 as Real).powf(max_m.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|f| f * decade)
        .find(|&l| l <= max_m)
        .unwrap_or(decade)
}

/// Draws the floes `floes` within the tank window x in `x_m`, y in `y_m` (x to the right, y
/// up, 160 pixels a metre), coloured by their `activity` (one per floe), with the hull's
/// waterline `outline`, to the PNG `path`. A band above says the scene, the speed, the time
/// and how many floes are awake; a band below holds a scale bar, the window's x range and
/// the colours' legend with each one's count.
pub fn write_top_view(
    floes: &[FloeTop],
    activity: &[Activity],
    outline: &[(Real, Real)],
    x_m: (Real, Real),
    y_m: (Real, Real),
    label: &TopViewLabel<'_>,
    path: &Path,
) -> Result<()> {
    let err = plot_err(path);
    let w = ((x_m.1 - x_m.0) * PX_PER_M).ceil().max(1.0) as u32;
    let h = ((y_m.1 - y_m.0) * PX_PER_M).ceil().max(1.0) as u32;
    let to_px = |x: Real, y: Real| -> (i32, i32) {
        (
            ((x - x_m.0) * PX_PER_M).round() as i32,
            ((y_m.1 - y) * PX_PER_M).round() as i32,
        )
    };
    crate::output::font::register();
    let root = BitMapBackend::new(path, (w, CAPTION_PX + h + LEGEND_PX)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (caption, rest) = root.split_vertically(CAPTION_PX);
    let (ice, legend) = rest.split_vertically(h);
    ice.fill(&WATER).map_err(|e| err(e.to_string()))?;
    for (f, &a) in floes.iter().zip(activity) {
        let reach = 0.5 * f.size.0.hypot(f.size.1);
        if f.centre.x + reach < x_m.0
            || f.centre.x - reach > x_m.1
            || f.centre.y + reach < y_m.0
            || f.centre.y - reach > y_m.1
        {
            continue;
        }
        let (s, c) = f.yaw.sin_cos();
        let (a_half, b_half) = (0.5 * f.size.0, 0.5 * f.size.1);
        let pts: Vec<(i32, i32)> = [
            (-a_half, -b_half),
            (a_half, -b_half),
            (a_half, b_half),
            (-a_half, b_half),
        ]
        .iter()
        .map(|&(u, v)| to_px(f.centre.x + u * c - v * s, f.centre.y + u * s + v * c))
        .collect();
        ice.draw(&Polygon::new(pts, activity_colour(a).filled()))
            .map_err(|e| err(e.to_string()))?;
    }
    let hull: Vec<(i32, i32)> = outline.iter().map(|&(x, y)| to_px(x, y)).collect();
    ice.draw(&Polygon::new(hull.clone(), RGBColor(70, 70, 70).filled()))
        .map_err(|e| err(e.to_string()))?;
    ice.draw(&PathElement::new(hull, BLACK.stroke_width(2)))
        .map_err(|e| err(e.to_string()))?;

    let text = (crate::output::font::FAMILY, TEXT_PX)
        .into_font()
        .color(&BLACK);
    let count = |which: Activity| activity.iter().filter(|&&a| a == which).count();
    let (awake, coasting, asleep) = (
        count(Activity::Awake),
        count(Activity::Coasting),
        count(Activity::Asleep),
    );
    let baseline = |band: u32| ((band - TEXT_PX) / 2) as i32;
    caption
        .draw(&Text::new(
            format!(
                "{}   U = {:.3} m/s   t = {:.3} s   {} of {} floes awake ({awake} stepped, \
                 {coasting} coasting)",
                label.scene,
                label.speed_mps,
                label.time_s,
                awake + coasting,
                floes.len(),
            ),
            (10, baseline(CAPTION_PX)),
            &text,
        ))
        .map_err(|e| err(e.to_string()))?;

    // Scale bar: at most a fifth of the width.
    let bar_m = scale_bar_m(0.2 * (x_m.1 - x_m.0).max(1e-3));
    let bar_px = (bar_m * PX_PER_M).round() as i32;
    let mid = (LEGEND_PX / 2) as i32;
    let x0 = 10;
    legend
        .draw(&Rectangle::new(
            [(x0, mid - 3), (x0 + bar_px, mid + 3)],
            BLACK.filled(),
        ))
        .map_err(|e| err(e.to_string()))?;
    for x in [x0, x0 + bar_px] {
        legend
            .draw(&PathElement::new(
                vec![(x, mid - 8), (x, mid + 8)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    let bar_text = if bar_m >= 1.0 {
        format!("{bar_m} m")
    } else {
        format!("{} cm", (bar_m * 100.0).round())
    };
    legend
        .draw(&Text::new(
            format!(
                "{bar_text}    x {:.2} to {:.2} m, y {:.2} to {:.2} m",
                x_m.0, x_m.1, y_m.0, y_m.1
            ),
            (x0 + bar_px + 12, baseline(LEGEND_PX)),
            &text,
        ))
        .map_err(|e| err(e.to_string()))?;
    // The legend, right-aligned: a swatch and its name with the count, per activity.
    let entries = [
        (Activity::Awake, awake),
        (Activity::Coasting, coasting),
        (Activity::Asleep, asleep),
    ];
    let mut x = w as i32 - 10;
    for (a, n) in entries.iter().rev() {
        let words = format!("{} {n}", a.label());
        let (tw, _) = legend
            .estimate_text_size(&words, &text)
            .map_err(|e| err(e.to_string()))?;
        x -= tw as i32;
        legend
            .draw(&Text::new(words, (x, baseline(LEGEND_PX)), &text))
            .map_err(|e| err(e.to_string()))?;
        x -= 24;
        legend
            .draw(&Rectangle::new(
                [(x, mid - 8), (x + 18, mid + 8)],
                activity_colour(*a).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
        legend
            .draw(&Rectangle::new([(x, mid - 8), (x + 18, mid + 8)], BLACK))
            .map_err(|e| err(e.to_string()))?;
        x -= 22;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Draws the ice resistance (minus the longitudinal ice force on the hull, the mean of each
/// coupling interval) against time, with the averaging window shaded and its mean, to the SVG
/// `path`.
pub fn write_force_history(
    samples: &[Sample],
    window_s: (Real, Real),
    mean_n: Option<Real>,
    title: &str,
    path: &Path,
) -> Result<()> {
    let err = plot_err(path);
    crate::output::font::register();
    let root = SVGBackend::new(path, (1200, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let t_end = samples.last().map_or(1.0, |s| s.t_s).max(1e-3);
    let resistance: Vec<(Real, Real)> =
        samples.iter().map(|s| (s.t_s, -s.ice_force_n[0])).collect();
    let top = resistance
        .iter()
        .map(|p| p.1)
        .fold(1.0 as Real, Real::max)
        .max(1.0);
    let bottom = resistance.iter().map(|p| p.1).fold(0.0 as Real, Real::min);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, bottom..1.05 * top)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("ice resistance -F_x (N)")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(window_s.0, bottom), (window_s.1.min(t_end), 1.05 * top)],
            RGBColor(255, 236, 200).filled(),
        )))
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(LineSeries::new(resistance, RGBColor(30, 80, 160)))
        .map_err(|e| err(e.to_string()))?;
    if let Some(m) = mean_n {
        chart
            .draw_series(LineSeries::new(
                [(window_s.0, m), (window_s.1.min(t_end), m)],
                RED.stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_bar_is_1_2_or_5_times_a_power_of_ten_within_the_room() {
        for (room, bar) in [
            (1.63, 1.0),
            (2.0, 2.0),
            (0.9, 0.5),
            (12.0, 10.0),
            (0.3, 0.2),
        ] {
            assert!(
                (scale_bar_m(room) - bar).abs() < 1e-12,
                "{room}: {}",
                scale_bar_m(room)
            );
        }
    }
}
