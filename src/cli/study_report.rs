//! What `packice study` writes of a study: the table (printed and `study.md`), `study.csv`
//! and the chart of error against wall time (`pareto.png`, `pareto.svg`).

use std::path::Path;

use anyhow::{Context, Result};
use plotters::prelude::*;

use packice::math::Real;
use packice::output::font;
use packice::study::Study;

use super::run_output::create_buffered;

/// Writes the study's table (`study.md`, and prints it), `study.csv` and its chart into `out`.
pub fn write(s: &Study, out: &Path) -> Result<()> {
    write_csv(s, &out.join("study.csv"))?;
    let table = table(s);
    std::fs::write(out.join("study.md"), markdown(s, &table))
        .with_context(|| format!("writing `{}`", out.join("study.md").display()))?;
    pareto(s, &out.join("pareto.svg"), &out.join("pareto.png"))?;
    print!("{table}");
    Ok(())
}

/// `mean ± ci95`, or `-`.
pub fn interval(m: Option<packice::stats::MeanWithInterval>) -> String {
    m.map_or("-".to_owned(), |m| format!("{:.2} ± {:.2}", m.mean, m.ci95))
}

/// The printed table (also the body of `study.md`).
fn table(s: &Study) -> String {
    // The first column as wide as the longest value (a recorded:PATH value is long).
    let w = s
        .rows
        .iter()
        .map(|r| r.value.chars().count())
        .chain([s.knob.name().len(), 14])
        .max()
        .unwrap_or(14);
    let mut t = format!(
        "{:<w$} {:>7}  {:>18}  {:>22}  {:>9}  {:>10}\n",
        s.knob.name(),
        "fields",
        "ice R (N, 95 %)",
        format!("error vs {} (N)", s.reference),
        "relative",
        "wall (s)"
    );
    for r in &s.rows {
        t += &format!(
            "{:<w$} {:>7}  {:>18}  {:>22}  {:>9}  {:>10.1}\n",
            r.value,
            r.seeds.len(),
            interval(r.ice_resistance_n),
            interval(r.error_n) + if r.significant { " *" } else { "  " },
            r.relative_error
                .map_or("-".to_owned(), |e| format!("{:+.1} %", 100.0 * e)),
            r.wall_s
        );
    }
    t += "ice R: mean over the fields, 95 % t interval of their spread (one field: its own \
          interval); error: mean of the paired differences on the same fields, 95 % t \
          interval (* excludes 0); wall: one run, one thread.\n";
    match (&s.richardson, &s.richardson_note) {
        (Some(r), _) => {
            t += &format!(
                "Richardson ({} = {}, {}, {}; ratio {}): order {:.2}, zero-step limit {:.2} N; \
                 error against it:",
                s.knob.name(),
                r.values[0],
                r.values[1],
                r.values[2],
                r.ratio,
                r.order,
                r.limit_n
            );
            for row in &s.rows {
                if let Some(e) = row.error_vs_limit_n {
                    t += &format!(" {} {e:+.2} N", row.value);
                }
            }
            t += "\n";
        }
        (None, Some(why)) => t += &format!("Richardson: not estimated: {why}.\n"),
        (None, None) => {}
    }
    t
}

fn markdown(s: &Study, table: &str) -> String {
    format!(
        "# Study of `{}`: {} (`{}`) at {} m/s\n\n```\n{table}```\n\n![error against wall \
         time](pareto.png)\n",
        s.scene,
        s.knob.name(),
        s.key,
        s.speed_mps
    )
}

fn write_csv(s: &Study, path: &Path) -> Result<()> {
    use std::io::Write;
    let mut w = create_buffered(path)?;
    let cell = |v: Option<Real>| v.map_or(String::new(), |v| format!("{v}"));
    writeln!(
        w,
        "knob,value,fields,seeds,ice_resistance_n,ice_ci95_n,error_n,error_ci95_n,\
         relative_error,significant,wall_s,error_vs_richardson_limit_n"
    )?;
    for r in &s.rows {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            s.knob.name(),
            r.value,
            r.seeds.len(),
            r.seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            cell(r.ice_resistance_n.map(|m| m.mean)),
            cell(r.ice_resistance_n.map(|m| m.ci95)),
            cell(r.error_n.map(|m| m.mean)),
            cell(r.error_n.map(|m| m.ci95)),
            cell(r.relative_error),
            r.significant,
            r.wall_s,
            cell(r.error_vs_limit_n)
        )?;
    }
    w.flush()
        .with_context(|| format!("writing `{}`", path.display()))
}

/// The chart: |error| against the wall time of one run, with the error's 95 % interval,
/// each point labelled with its value. SVG and PNG alike.
fn pareto(s: &Study, svg: &Path, png: &Path) -> Result<()> {
    font::register();
    draw(s, SVGBackend::new(svg, (900, 600)).into_drawing_area())
        .with_context(|| format!("drawing `{}`", svg.display()))?;
    draw(s, BitMapBackend::new(png, (900, 600)).into_drawing_area())
        .with_context(|| format!("drawing `{}`", png.display()))
}

fn draw<DB: DrawingBackend>(s: &Study, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let points: Vec<(Real, Real, Real, &str)> = s
        .rows
        .iter()
        .filter_map(|r| {
            let e = r.error_n?;
            Some((r.wall_s.max(1e-3), e.mean.abs(), e.ci95, r.value.as_str()))
        })
        .collect();
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
    root.fill(&WHITE).map_err(err)?;
    let (w0, w1) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let top = points
        .iter()
        .map(|p| p.1 + p.2)
        .fold(0.0f64, f64::max)
        .max(1e-3)
        * 1.15;
    let caption = format!(
        "{}: |error in ice resistance| against wall time, {} at {} m/s",
        s.scene,
        s.knob.name(),
        s.speed_mps
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (font::FAMILY, 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (w0 / 1.5..w1 * 1.5)
                .log_scale()
                .with_key_points(log_ticks(w0 / 1.5, w1 * 1.5)),
            0.0..top,
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("wall time of one run (s, one thread)")
        .x_label_formatter(&|v| {
            if *v >= 10.0 {
                format!("{v:.0}")
            } else {
                format!("{v}")
            }
        })
        .y_desc(format!("|error| vs {} (N), 95 % interval", s.reference))
        .label_style((font::FAMILY, 14))
        .draw()
        .map_err(err)?;
    for &(w, e, ci, _) in &points {
        let lo = (e - ci).max(0.0);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(w, lo), (w, e + ci)],
                BLUE.stroke_width(2),
            )))
            .map_err(err)?;
    }
    let anchors: Vec<(i32, i32)> = points
        .iter()
        .map(|&(w, e, _, _)| chart.backend_coord(&(w, e)))
        .collect();
    let widths: Vec<i32> = points
        .iter()
        .map(|p| label_width_px(p.3, LABEL_FONT_PX))
        .collect();
    let offsets = label_offsets(&anchors, &widths, LABEL_FONT_PX + 3);
    chart
        .draw_series(
            points
                .iter()
                .zip(offsets)
                .map(|(&(w, e, _, value), offset)| {
                    EmptyElement::at((w, e))
                        + Circle::new((0, 0), 5, BLUE.filled())
                        + Text::new(value.to_owned(), offset, (font::FAMILY, LABEL_FONT_PX))
                }),
        )
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The points' labels' font size, px.
const LABEL_FONT_PX: i32 = 15;

/// A label's width in pixels at `font_px`: an upper bound of the chart font's mean advance.
fn label_width_px(text: &str, font_px: i32) -> i32 {
    (text.chars().count() as f64 * 0.6 * font_px as f64).ceil() as i32
}

/// Where each point's label goes, as an offset from its point (pixels, y down): above and
/// right of it (8, -18) unless that box (`widths[i]` by `height`) overlaps a label placed
/// before, then the nearest free row above or below, in steps of `height`.
fn label_offsets(anchors: &[(i32, i32)], widths: &[i32], height: i32) -> Vec<(i32, i32)> {
    let overlaps = |a: (i32, i32, i32), b: (i32, i32, i32)| {
        a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + height && b.1 < a.1 + height
    };
    let mut placed: Vec<(i32, i32, i32)> = Vec::new();
    let mut offsets = Vec::with_capacity(anchors.len());
    for (&(x, y), &w) in anchors.iter().zip(widths) {
        let base = (8, -18);
        let candidates = std::iter::once(0).chain((1..=8).flat_map(|k| [-k, k]));
        let offset = candidates
            .map(|k| (base.0, base.1 + k * height))
            .find(|&(dx, dy)| {
                let bx = (x + dx, y + dy, w);
                placed.iter().all(|&p| !overlaps(bx, p))
            })
            .unwrap_or(base);
        placed.push((x + offset.0, y + offset.1, w));
        offsets.push(offset);
    }
    offsets
}

/// Ticks of a log axis from `lo` to `hi`: 1, 2 and 5 times the powers of ten between them (a
/// range within one decade has no power of ten to label), and 1 to 9 times where those give
/// fewer than two.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let coarse = ticks_of(lo, hi, &[1.0, 2.0, 5.0]);
    if coarse.len() >= 2 {
        return coarse;
    }
    ticks_of(lo, hi, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
}

fn ticks_of(lo: f64, hi: f64, multiples: &[f64]) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.max(1e-12).log10().floor());
    while decade <= hi {
        for &m in multiples {
            let t = m * decade;
            if t >= lo && t <= hi {
                ticks.push(t);
            }
        }
        decade *= 10.0;
    }
    ticks
}

#[cfg(test)]
mod tests {
    use super::{label_offsets, log_ticks};

    #[test]
    fn labels_of_points_that_coincide_are_moved_apart_and_others_stay() {
        // Two points 10 px apart with long labels, and one far away.
        let anchors = [(100, 200), (110, 200), (600, 50)];
        let widths = [300, 300, 100];
        let off = label_offsets(&anchors, &widths, 18);
        assert_eq!(off[0], (8, -18));
        assert_eq!(off[2], (8, -18));
        let (a, b) = (
            (anchors[0].1 + off[0].1, anchors[0].0 + off[0].0),
            (anchors[1].1 + off[1].1, anchors[1].0 + off[1].0),
        );
        assert!((a.0 - b.0).abs() >= 18, "{off:?}");
        assert_eq!(b.1, 118);
    }

    #[test]
    fn a_log_axis_within_one_decade_still_gets_labels() {
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * y)
        };
        let t = log_ticks(126.0, 570.0);
        assert!(close(&t, &[200.0, 500.0]), "{t:?}");
        let t = log_ticks(0.5, 30.0);
        assert!(close(&t, &[0.5, 1.0, 2.0, 5.0, 10.0, 20.0]), "{t:?}");
        let t = log_ticks(2.13, 4.8);
        assert!(close(&t, &[3.0, 4.0]), "{t:?}");
    }
}
