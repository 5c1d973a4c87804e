//! Error against run time (`packice study`): the same scene run with one setting (a knob)
//! at several values, each on the same fields (seeds), and each value's ice resistance set
//! against the reference value's (the finest step, the paper's floe model, ...).
//!
//! The fields are the same for every value, so the error of a value is estimated from the
//! paired differences d_k = R(value, field k) - R(reference, field k): their mean with a
//! Student-t 95 % interval over the fields. Pairing takes out the part of the spread
//! between fields that both values share (which floe chains form); what is left is the
//! value's own effect and the run-to-run scatter a changed setting brings (the dynamics are
//! chaotic: a changed step changes which contacts happen). For a step size, Richardson
//! extrapolation of the mean resistances at three values in a constant ratio estimates the
//! order and the zero-step limit, when the differences are consistent (same sign, each
//! larger than its interval); otherwise it says why not.

use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::scene::set_key;
use crate::stats::{self, MeanWithInterval};

/// A setting `packice study` varies: a scene key and the values tried by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// `time.dt_safety_factor`: the DEM step as a fraction of the stable limit.
    Dt,
    /// `ice.floe_model`: composite particles or rounded plates.
    FloeModel,
    /// `ice.composite_sphere_spacing`: the composite floes' sphere spacing over h.
    SphereSpacing,
    /// `ice.field.length_m`: the ice field's length (the window grows with it).
    FieldLength,
    /// `flow.model`: the embedded flow (still water or the potential flow).
    Flow,
    /// `time.region_of_influence`: freezing the floes out of the hull's reach (off or on).
    Region,
    /// `ice.hydrodynamics.pressure_gradient`: the water's pressure-gradient force on the floes
    /// (off or on).
    PressureGradient,
    /// `ice.hydrodynamics.added_mass`: the floes' added mass (off or on).
    AddedMass,
}

/// How a knob's reference value is chosen among the values tried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Finest {
    /// The smallest number (a step or a spacing).
    Smallest,
    /// The largest number (a length).
    Largest,
    /// This value if tried, else the first one.
    Named(&'static str),
}

impl Knob {
    /// Every knob, in the order `--help` lists them.
    pub const ALL: [Knob; 8] = [
        Knob::Dt,
        Knob::FloeModel,
        Knob::SphereSpacing,
        Knob::FieldLength,
        Knob::Flow,
        Knob::Region,
        Knob::PressureGradient,
        Knob::AddedMass,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Knob::Dt => "dt",
            Knob::FloeModel => "floe_model",
            Knob::SphereSpacing => "sphere_spacing",
            Knob::FieldLength => "field_length",
            Knob::Flow => "flow",
            Knob::Region => "region",
            Knob::PressureGradient => "pressure_gradient",
            Knob::AddedMass => "added_mass",
        }
    }

    /// The knob of a command-line name.
    pub fn from_name(name: &str) -> Option<Knob> {
        Knob::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The scene key it sets (dotted TOML path).
    pub fn key(self) -> &'static str {
        match self {
            Knob::Dt => "time.dt_safety_factor",
            Knob::FloeModel => "ice.floe_model",
            Knob::SphereSpacing => "ice.composite_sphere_spacing",
            Knob::FieldLength => "ice.field.length_m",
            Knob::Flow => "flow.model",
            Knob::Region => "time.region_of_influence",
            Knob::PressureGradient => "ice.hydrodynamics.pressure_gradient",
            Knob::AddedMass => "ice.hydrodynamics.added_mass",
        }
    }

    /// The scene key the value replaces: the knob's key, or for the flow the whole `[flow]`
    /// table (a recorded or coupled flow's other keys do not belong to another model).
    fn replaced_key(self) -> &'static str {
        match self {
            Knob::Flow => "flow",
            k => k.key(),
        }
    }

    /// The scene text `source` with the knob at `value`.
    pub fn apply(self, source: &str, value: &str) -> Result<String, String> {
        let mut v = self.value(value)?;
        if self == Knob::Flow {
            let mut t = toml::Table::new();
            // `recorded` keeps a recorded scene's own recordings (as `flow-lines` does).
            let path = match recorded_path(value) {
                Some(path) => Some(path.to_owned()),
                None if value == "recorded" => own_recordings(source),
                None => None,
            };
            t.insert("model".to_owned(), v);
            if let Some(path) = path {
                t.insert("path".to_owned(), path.into());
            }
            v = toml::Value::Table(t);
        }
        set_key(source, self.replaced_key(), v)
    }

    /// The values tried when none are given.
    pub fn default_values(self) -> &'static [&'static str] {
        match self {
            Knob::Dt => &["0.1", "0.2", "0.4"],
            Knob::FloeModel => &["composite", "rounded_plate"],
            Knob::SphereSpacing => &["0.5", "1.0"],
            Knob::FieldLength => &["6", "9", "12"],
            Knob::Flow => &["potential", "still"],
            Knob::Region | Knob::PressureGradient | Knob::AddedMass => &["off", "on"],
        }
    }

    /// The values a named knob takes: its defaults and, for the flow, `recorded` (with no
    /// path: the CFD recordings shipped with packice, which fit the paper's hull only, so it
    /// is tried only when asked for); the flow also takes `recorded:PATH`, the recordings
    /// in the file or folder PATH (e.g. another mesh level's).
    pub fn allowed_values(self) -> &'static [&'static str] {
        match self {
            Knob::Flow => &["potential", "recorded", "still"],
            k => k.default_values(),
        }
    }

    /// Whether the values are numbers (else names).
    pub fn is_numeric(self) -> bool {
        matches!(self, Knob::Dt | Knob::SphereSpacing | Knob::FieldLength)
    }

    /// Whether the knob is a step size, for which Richardson extrapolation applies.
    pub fn is_step_size(self) -> bool {
        matches!(self, Knob::Dt)
    }

    fn finest(self) -> Finest {
        match self {
            Knob::Dt | Knob::SphereSpacing => Finest::Smallest,
            Knob::FieldLength => Finest::Largest,
            Knob::FloeModel => Finest::Named("composite"),
            // The CFD's water (the paper's CFD-DEM model) where it is tried, else the
            // double body (the first value).
            Knob::Flow => Finest::Named("recorded"),
            Knob::Region => Finest::Named("off"),
            // The complete force model is the reference.
            Knob::PressureGradient | Knob::AddedMass => Finest::Named("on"),
        }
    }

    /// The value `text` as it goes into the scene (a number or a string), or why not.
    pub fn value(self, text: &str) -> Result<toml::Value, String> {
        if self.is_numeric() {
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(toml::Value::Float(v)),
                _ => Err(format!(
                    "`{text}` is not a positive number (knob {})",
                    self.name()
                )),
            }
        } else {
            let allowed = self.allowed_values();
            if self == Knob::Flow && text.starts_with(RECORDED_AT) {
                return match recorded_path(text) {
                    Some(_) => Ok(toml::Value::String("recorded".to_owned())),
                    None => Err(format!(
                        "`{text}`: name the recordings' file or folder after `{RECORDED_AT}`"
                    )),
                };
            }
            if !allowed.contains(&text) {
                let extra = if self == Knob::Flow {
                    format!(", or {RECORDED_AT}PATH")
                } else {
                    String::new()
                };
                return Err(format!(
                    "`{text}` is not a value of knob {} (one of: {}{extra})",
                    self.name(),
                    allowed.join(", ")
                ));
            }
            Ok(match self {
                Knob::Region | Knob::PressureGradient | Knob::AddedMass => {
                    toml::Value::Boolean(text == "on")
                }
                _ => toml::Value::String(text.to_owned()),
            })
        }
    }

    /// The index of the reference among `values`: the finest, or `chosen` if given.
    pub fn reference(self, values: &[String], chosen: Option<&str>) -> Result<usize, String> {
        if let Some(c) = chosen {
            return values
                .iter()
                .position(|v| v == c)
                .ok_or_else(|| format!("the reference `{c}` is not among the values tried"));
        }
        let numbers: Vec<f64> = values
            .iter()
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        let pick = |better: fn(f64, f64) -> bool| {
            (0..numbers.len()).fold(0, |k, i| if better(numbers[i], numbers[k]) { i } else { k })
        };
        Ok(match self.finest() {
            Finest::Smallest => pick(|a, b| a < b),
            Finest::Largest => pick(|a, b| a > b),
            Finest::Named(name) => values.iter().position(|v| v == name).unwrap_or(0),
        })
    }
}

/// The prefix of a flow value naming recordings: `recorded:PATH`.
const RECORDED_AT: &str = "recorded:";

/// The recordings' path of a flow value `recorded:PATH` (not empty), else `None`.
fn recorded_path(value: &str) -> Option<&str> {
    value
        .strip_prefix(RECORDED_AT)
        .map(str::trim)
        .filter(|p| !p.is_empty())
}

/// The `path` of the scene text's `[flow]` table where its model is `recorded`.
fn own_recordings(source: &str) -> Option<String> {
    let table: toml::Table = source.parse().ok()?;
    let flow = table.get("flow")?.as_table()?;
    (flow.get("model")?.as_str()? == "recorded")
        .then(|| flow.get("path")?.as_str().map(str::to_owned))
        .flatten()
}

/// A value as a file-name part: letters, digits, `.`, `-` and `_` kept, the rest `_`
/// (`recorded:assets/flows/refined` → `recorded_assets_flows_refined`).
pub fn file_name_part(value: &str) -> String {
    value
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Two values of `values` (the same one given twice, or two that differ) that share a
/// [`file_name_part`]: their saved runs would overwrite each other.
pub fn file_name_clash(values: &[String]) -> Option<(&str, &str)> {
    values.iter().enumerate().find_map(|(i, a)| {
        values[i + 1..]
            .iter()
            .find(|b| file_name_part(a) == file_name_part(b))
            .map(|b| (a.as_str(), b.as_str()))
    })
}

/// One run of a study: a value on one field.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyRun {
    /// The knob's value, as given.
    pub value: String,
    /// The field's seed.
    pub seed: u64,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The simulated time asked for, s (`None`: until the bow left the ice).
    #[serde(default)]
    pub duration_s: Option<Real>,
    /// The run's ice resistance with its own (block-averaging) interval; `None` if its
    /// window was too short.
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Wall time of the run (one thread), s.
    pub wall_s: Real,
    /// DEM steps of the run.
    pub steps: usize,
    /// The DEM step, s.
    pub dt_s: Real,
    /// The variant's scene text (a saved run is reused only for the same text).
    pub scene_source: String,
}

/// One value's line of the study.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyRow {
    /// The knob's value.
    pub value: String,
    /// Seeds with a result, in order.
    pub seeds: Vec<u64>,
    /// Mean ice resistance over the fields, with the t interval of their spread (absent
    /// for a single field: then its own interval).
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Mean wall time of one run, s.
    pub wall_s: Real,
    /// Mean of the paired differences to the reference on the fields both have, with its t
    /// interval, N (zero for the reference; absent with fewer than two common fields).
    pub error_n: Option<MeanWithInterval>,
    /// `error_n` over the reference's mean.
    pub relative_error: Option<Real>,
    /// Whether the error's interval excludes zero.
    pub significant: bool,
    /// The error against the Richardson limit (step-size knobs), N.
    pub error_vs_limit_n: Option<Real>,
}

/// Richardson extrapolation of a step size: R(h) = R0 + C h^p from three values in a
/// constant ratio.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Richardson {
    /// The three values used, ascending.
    pub values: [Real; 3],
    /// Their ratio.
    pub ratio: Real,
    /// The observed order p.
    pub order: Real,
    /// The extrapolated zero-step ice resistance R0, N.
    pub limit_n: Real,
}

/// The whole study.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Study {
    /// The scene's name.
    pub scene: String,
    /// The setting varied.
    pub knob: Knob,
    /// The scene key it sets.
    pub key: String,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The reference value.
    pub reference: String,
    /// One line per value, in the order given.
    pub rows: Vec<StudyRow>,
    /// The step-size extrapolation, where it could be made.
    pub richardson: Option<Richardson>,
    /// Why there is no Richardson estimate (step-size knobs only).
    pub richardson_note: Option<String>,
}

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

    /// The scene text `source` with the flow knob at `value`, parsed.
    fn flow_table(source: &str, value: &str) -> toml::Table {
        Knob::Flow.apply(source, value).unwrap().parse().unwrap()
    }

    #[test]
    fn the_flow_replaces_the_whole_table() {
        let text = "[flow]\nmodel = \"recorded\"\npath = \"x\"\n";
        let t = flow_table(text, "still");
        assert_eq!(t["flow"].as_table().unwrap().len(), 1);
        assert_eq!(t["flow"]["model"].as_str(), Some("still"));
        // `recorded` keeps a recorded scene's own recordings; in another scene it is the
        // shipped ones (no path), the reference where tried.
        let t = flow_table(text, "recorded");
        assert_eq!(t["flow"].as_table().unwrap().len(), 2);
        assert_eq!(t["flow"]["model"].as_str(), Some("recorded"));
        assert_eq!(t["flow"]["path"].as_str(), Some("x"));
        let potential = "[flow]\nmodel = \"potential\"\n";
        let t = flow_table(potential, "recorded");
        assert_eq!(t["flow"].as_table().unwrap().len(), 1);
        assert_eq!(t["flow"]["model"].as_str(), Some("recorded"));
        let values = strings(Knob::Flow.allowed_values());
        assert_eq!(
            values[Knob::Flow.reference(&values, None).unwrap()],
            "recorded"
        );
        let values = strings(Knob::Flow.default_values());
        assert_eq!(
            values[Knob::Flow.reference(&values, None).unwrap()],
            "potential"
        );
    }

    #[test]
    fn a_flow_value_names_its_recordings() {
        let text = "[flow]\nmodel = \"potential\"\n";
        let t = flow_table(text, "recorded:assets/flows/refined");
        assert_eq!(t["flow"]["model"].as_str(), Some("recorded"));
        assert_eq!(t["flow"]["path"].as_str(), Some("assets/flows/refined"));
        assert!(Knob::Flow.value("recorded:").is_err());
        assert!(Knob::Flow.value("recorded:  ").is_err());
        assert_eq!(
            file_name_part("recorded:assets/flows/refined"),
            "recorded_assets_flows_refined"
        );
        let clash = strings(&["potential", "recorded:a/b", "recorded:a_b"]);
        assert_eq!(
            file_name_clash(&clash),
            Some(("recorded:a/b", "recorded:a_b"))
        );
        assert_eq!(
            file_name_clash(&strings(&["recorded:a/b", "recorded:a"])),
            None
        );
        assert_eq!(
            file_name_clash(&strings(&["a", "b", "a"])),
            Some(("a", "a"))
        );
        // `recorded` stays the reference beside a level's recordings.
        let values = strings(&["potential", "recorded:a", "recorded"]);
        assert_eq!(Knob::Flow.reference(&values, None).unwrap(), 2);
    }

    #[test]
    fn values_are_checked() {
        assert!(Knob::Dt.value("-1").is_err());
        assert!(Knob::Dt.value("abc").is_err());
        assert!(Knob::FloeModel.value("spheres").is_err());
        assert!(Knob::Flow.value("openfoam").is_err());
        assert_eq!(
            Knob::FloeModel
                .reference(&strings(&["rounded_plate", "composite"]), None)
                .unwrap(),
            1
        );
        assert_eq!(
            Knob::FieldLength
                .reference(&strings(&["6", "12", "9"]), None)
                .unwrap(),
            1
        );
        assert!(Knob::Dt.reference(&strings(&["0.1"]), Some("0.3")).is_err());
    }
}
