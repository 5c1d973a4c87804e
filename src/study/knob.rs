//! The settings a `packice study` varies (knobs): the scene key each sets, the values it
//! takes and which of them is the reference, and a value as a file-name part.

use serde::{Deserialize, Serialize};

use crate::scene::set_key;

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
    /// `flow.fill_gaps`: a sampled flow's water between its samples (off or on; a recorded
    /// or coupled scene's).
    FillGaps,
    /// `flow.velocity`: a recorded flow's water velocity from the recording or from the
    /// double body (a recorded scene's).
    FlowVelocity,
    /// `flow.surface`: a recorded flow's free surface and the pressure under it from the
    /// recording or from the double body's rigid lid (a recorded scene's).
    FlowSurface,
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
    pub const ALL: [Knob; 11] = [
        Knob::Dt,
        Knob::FloeModel,
        Knob::SphereSpacing,
        Knob::FieldLength,
        Knob::Flow,
        Knob::Region,
        Knob::PressureGradient,
        Knob::AddedMass,
        Knob::FillGaps,
        Knob::FlowVelocity,
        Knob::FlowSurface,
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
            Knob::FillGaps => "fill_gaps",
            Knob::FlowVelocity => "flow_velocity",
            Knob::FlowSurface => "flow_surface",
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
            Knob::FillGaps => "flow.fill_gaps",
            Knob::FlowVelocity => "flow.velocity",
            Knob::FlowSurface => "flow.surface",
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
            let recordings = match recorded_path(value) {
                Some(path) => Some(("path", path.to_owned())),
                None if value == "recorded" => own_recordings(source),
                None => None,
            };
            t.insert("model".to_owned(), v);
            if let Some((key, at)) = recordings {
                t.insert(key.to_owned(), at.into());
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
            Knob::Region | Knob::PressureGradient | Knob::AddedMass | Knob::FillGaps => {
                &["off", "on"]
            }
            Knob::FlowVelocity | Knob::FlowSurface => &["recorded", "potential"],
        }
    }

    /// The values a named knob takes: its defaults and, for the flow, `recorded` (with no
    /// path: the CFD recordings shipped with packice, which fit the paper's hull only, so it
    /// is tried only when asked for) and `dawson` (the wave-making flow, 10-30 s a speed to
    /// solve); the flow also takes `recorded:PATH`, the recordings in the file or folder PATH
    /// (e.g. another mesh level's); a recorded flow's parts also take `dawson`.
    pub fn allowed_values(self) -> &'static [&'static str] {
        match self {
            Knob::Flow => &["potential", "recorded", "still", "dawson"],
            Knob::FlowVelocity | Knob::FlowSurface => &["recorded", "potential", "dawson"],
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
            Knob::PressureGradient | Knob::AddedMass | Knob::FillGaps => Finest::Named("on"),
            // The recording's water whole is the reference.
            Knob::FlowVelocity | Knob::FlowSurface => Finest::Named("recorded"),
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
                Knob::Region | Knob::PressureGradient | Knob::AddedMass | Knob::FillGaps => {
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

/// Where the scene text's `[flow]` table takes its recordings where its model is `recorded`:
/// its `path` or its `shipped` set, as the key and its value.
fn own_recordings(source: &str) -> Option<(&'static str, String)> {
    let table: toml::Table = source.parse().ok()?;
    let flow = table.get("flow")?.as_table()?;
    if flow.get("model")?.as_str()? != "recorded" {
        return None;
    }
    ["path", "shipped"]
        .into_iter()
        .find_map(|key| Some((key, flow.get(key)?.as_str()?.to_owned())))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    /// The scene text `source` with `knob` at `value`, parsed.
    fn applied(knob: Knob, source: &str, value: &str) -> toml::Table {
        knob.apply(source, value).unwrap().parse().unwrap()
    }

    /// The scene text `source` with the flow knob at `value`, parsed.
    fn flow_table(source: &str, value: &str) -> toml::Table {
        applied(Knob::Flow, source, value)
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
        // And a shipped set it names.
        let refined = "[flow]\nmodel = \"recorded\"\nshipped = \"refined-held\"\n";
        let t = flow_table(refined, "recorded");
        assert_eq!(t["flow"].as_table().unwrap().len(), 2);
        assert_eq!(t["flow"]["shipped"].as_str(), Some("refined-held"));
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

    #[test]
    fn a_flow_part_is_set_in_the_recorded_flow_and_the_recording_is_its_reference() {
        let text = "[flow]\nmodel = \"recorded\"\npath = \"x\"\n";
        let t = applied(Knob::FlowVelocity, text, "potential");
        assert_eq!(t["flow"]["velocity"].as_str(), Some("potential"));
        assert_eq!(t["flow"]["path"].as_str(), Some("x"));
        let t = applied(Knob::FlowSurface, text, "recorded");
        assert_eq!(t["flow"]["surface"].as_str(), Some("recorded"));
        assert!(Knob::FlowSurface.value("still").is_err());
        let t = applied(Knob::FlowSurface, text, "dawson");
        assert_eq!(t["flow"]["surface"].as_str(), Some("dawson"));
        for knob in [Knob::FlowVelocity, Knob::FlowSurface] {
            let values = strings(knob.default_values());
            assert_eq!(values[knob.reference(&values, None).unwrap()], "recorded");
        }
    }
}
