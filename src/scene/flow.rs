//! The scene's `[flow]`: which flow model moves the water around the floes, and the coupled
//! mode's settings.

use serde::{Deserialize, Serialize};

use super::bounded::{NonNegative, OpenFraction, Positive};
use super::config::default_true;
use crate::math::Real;

/// The flow model that moves the water around the floes.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Flow {
    /// Calm water, no current.
    Still,
    /// Steady double-body potential flow around the hull.
    #[default]
    Potential,
    /// Steady wave-making potential flow around the hull: Dawson's linearised free surface
    /// about the double body (`fluid::dawson`), solved for each speed.
    Dawson,
    /// Coupled to OpenFOAM over ZeroMQ (`packice serve`; see `coupling/PROTOCOL.md`).
    Openfoam(OpenfoamFlow),
    /// The flow a coupled run recorded (`packice serve` writes `flow_U<speed>.json`),
    /// replayed at the cost of an embedded model.
    Recorded {
        /// A recording, or a folder of them (one per speed; each speed of the run uses the
        /// one recorded at that speed). A relative path is taken from the current folder.
        /// Without it, the recordings shipped with packice (`fluid::shipped`), the set
        /// `shipped` names.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        path: Option<std::path::PathBuf>,
        /// Which shipped recordings a flow with no `path` replays (`coarse` if neither is
        /// given; not with `path`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        shipped: Option<ShippedRecordings>,
        /// Fill the water the CFD could not sample between its samples (gaps enclosed by
        /// samples and the hull, e.g. the coarse mesh's mixed water ahead of the stem) by
        /// harmonic interpolation of their edges (`fluid::gap_fill`); off, a floe there feels
        /// still water.
        #[serde(default = "default_true")]
        fill_gaps: bool,
        /// Which flow gives the floes' water velocity: the recording's, the double-body
        /// potential flow's or the wave-making flow's (to tell which part of the water moves
        /// a result).
        #[serde(default, skip_serializing_if = "FlowPart::is_recorded")]
        velocity: FlowPart,
        /// Which flow gives the free surface and the pressure under it: the recording's
        /// surface heights with their slope's pressure gradient (-g grad eta), the double
        /// body's rigid lid at the calm level with its own pressure gradient (Du/Dt), or the
        /// wave-making flow's surface (its Bernoulli heights and their slope).
        #[serde(default, skip_serializing_if = "FlowPart::is_recorded")]
        surface: FlowPart,
    },
}

/// The sets of CFD recordings shipped with packice (embedded in the binary: `fluid::shipped`),
/// the open water around the paper's hull; docs/coupled.md says how each was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShippedRecordings {
    /// The coarse mesh (5-10 cm cells at the hull), heave and pitch free, the last second of
    /// 3-4.2 s runs: the paper's four speeds.
    #[default]
    Coarse,
    /// The refined mesh (1.25 cm cells at the hull, every sample in water), held at the
    /// settled sinkage and trim, averaged over a second from one hull length of flow after
    /// the start's ramp: the speeds recorded so far.
    RefinedHeld,
}

impl ShippedRecordings {
    /// Every set, in the order the docs list them.
    pub const ALL: [ShippedRecordings; 2] =
        [ShippedRecordings::Coarse, ShippedRecordings::RefinedHeld];

    /// Its name in a scene (`[flow] shipped`).
    pub fn name(self) -> &'static str {
        match self {
            ShippedRecordings::Coarse => "coarse",
            ShippedRecordings::RefinedHeld => "refined-held",
        }
    }

    /// Its mesh level and how it was made, in a few words.
    pub fn describe(self) -> &'static str {
        match self {
            ShippedRecordings::Coarse => "coarse mesh, open water",
            ShippedRecordings::RefinedHeld => "refined mesh, open water, held at the settled pose",
        }
    }
}

/// Where a recorded flow's recordings are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordingsSource<'a> {
    /// A recording, or a folder of them.
    Path(&'a std::path::Path),
    /// A set shipped with packice.
    Shipped(ShippedRecordings),
}

impl<'a> RecordingsSource<'a> {
    /// A recorded flow's `path` and `shipped`: the path if given, else the set (the coarse
    /// one if none is named).
    pub fn of(path: &'a Option<std::path::PathBuf>, shipped: Option<ShippedRecordings>) -> Self {
        match path {
            Some(path) => RecordingsSource::Path(path),
            None => RecordingsSource::Shipped(shipped.unwrap_or_default()),
        }
    }
}

/// The flow that gives one part of a recorded flow's water.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlowPart {
    /// The recording's.
    #[default]
    Recorded,
    /// The double-body potential flow's, as `model = "potential"` gives it.
    Potential,
    /// The wave-making potential flow's, as `model = "dawson"` gives it.
    Dawson,
}

impl FlowPart {
    /// Whether it is the recording's (the default, not written out).
    pub fn is_recorded(&self) -> bool {
        *self == FlowPart::Recorded
    }
}

impl Flow {
    /// The flow model in a few words, for a run's first line.
    pub fn describe(&self) -> String {
        let model = match self {
            Flow::Still => "still water".to_owned(),
            Flow::Potential => "the double-body potential flow".to_owned(),
            Flow::Dawson => "the wave-making potential flow (Dawson)".to_owned(),
            Flow::Openfoam(_) => "OpenFOAM's flow, coupled".to_owned(),
            Flow::Recorded { path, shipped, .. } => match RecordingsSource::of(path, *shipped) {
                RecordingsSource::Path(p) => format!("the flow recorded in {}", p.display()),
                RecordingsSource::Shipped(set) => {
                    format!("the shipped CFD recordings ({})", set.describe())
                }
            },
        };
        model + &self.parts_described()
    }

    /// For a recorded flow that takes a part from another flow, which.
    fn parts_described(&self) -> String {
        let Flow::Recorded {
            velocity, surface, ..
        } = self
        else {
            return String::new();
        };
        let from = |part: &FlowPart| match part {
            FlowPart::Recorded => None,
            FlowPart::Potential => Some("the double body's"),
            FlowPart::Dawson => Some("the wave-making flow's"),
        };
        let surface_noun = match surface {
            FlowPart::Potential => "level surface and pressure",
            _ => "surface and pressure",
        };
        match (from(velocity), from(surface)) {
            (None, None) => String::new(),
            (Some(v), None) => format!(", with {v} velocity"),
            (None, Some(s)) => format!(", with {s} {surface_noun}"),
            (Some(v), Some(s)) if v == s => format!(", with {v} velocity, {surface_noun}"),
            (Some(v), Some(s)) => format!(", with {v} velocity and {s} {surface_noun}"),
        }
    }

    /// Where a recorded flow's recordings are (`path`, else the shipped set `shipped` names,
    /// else the coarse one); none for the other models.
    pub fn recordings_source(&self) -> Option<RecordingsSource<'_>> {
        match self {
            Flow::Recorded { path, shipped, .. } => Some(RecordingsSource::of(path, *shipped)),
            _ => None,
        }
    }

    /// Whether its water needs the double-body potential flow.
    pub fn needs_potential(&self) -> bool {
        match self {
            Flow::Potential => true,
            Flow::Recorded {
                velocity, surface, ..
            } => [velocity, surface].contains(&&FlowPart::Potential),
            _ => false,
        }
    }

    /// Whether its water needs the wave-making potential flow.
    pub fn needs_wave_making(&self) -> bool {
        match self {
            Flow::Dawson => true,
            Flow::Recorded {
                velocity, surface, ..
            } => [velocity, surface].contains(&&FlowPart::Dawson),
            _ => false,
        }
    }
}

/// The coupled mode's settings.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OpenfoamFlow {
    /// ZeroMQ endpoint packice listens on.
    #[serde(default = "default_endpoint")]
    pub endpoint: String,
    /// Seconds to wait for each message of the solver (the first included) before giving up.
    #[serde(default = "default_timeout")]
    pub timeout_s: Positive,
    /// The hull's patch in the CFD mesh.
    #[serde(default = "default_patch")]
    pub hull_patch: String,
    /// The surge speed rises from 0 to U over this time (half a cosine), and heave and pitch
    /// are held until it has: an impulsive start sends a pressure wave through the
    /// incompressible water that the ship's free modes should not feel.
    #[serde(default = "default_ramp")]
    pub ramp_s: NonNegative,
    /// Spacing of the grid of sample points in the ship's frame, m (about the CFD cells':
    /// finer sampling adds no information).
    #[serde(default = "default_sample_spacing")]
    pub sample_spacing_m: Positive,
    /// How far the sample grid reaches around the hull's waterline, m.
    #[serde(default = "default_sample_margin")]
    pub sample_margin_m: Positive,
    /// The free surface is looked for from -this to +this, m.
    #[serde(default = "default_surface_range")]
    pub surface_range_m: Positive,
    /// Probes of the surface on each vertical line.
    #[serde(default = "default_surface_probes")]
    pub surface_probes: u32,
    /// The flow is recorded (averaged), and the CFD's open-water resistance averaged, from
    /// this time on, s: once the start's transient has gone.
    #[serde(default = "default_record_after")]
    pub record_after_s: NonNegative,
    /// Extra points whose samples are written to `probes_U*.csv`, fixed in the CFD frame
    /// (origin at the AP of the ship at rest, on the calm waterline: `coupling/PROTOCOL.md`),
    /// so that they are the coordinates of OpenFOAM's own `probes` to compare with, m.
    #[serde(default)]
    pub probes: Vec<[Real; 3]>,
    /// A CFD step on which fewer than this share of the sample grid's nodes come back with
    /// a velocity and a surface height stops the run, naming the cause (the nodes inside the
    /// hull's waterline are never sampled: about a tenth of the default grid on `quick`).
    #[serde(default = "default_min_sampled_fraction")]
    pub min_sampled_fraction: OpenFraction,
    /// Fill the water the CFD could not sample between its samples for the floes, as a
    /// recorded flow does (`flow.fill_gaps` of `recorded`; `fluid::gap_fill`); a recording
    /// keeps the samples as they came.
    #[serde(default = "default_true")]
    pub fill_gaps: bool,
}

impl Default for OpenfoamFlow {
    fn default() -> Self {
        OpenfoamFlow {
            endpoint: default_endpoint(),
            timeout_s: default_timeout(),
            hull_patch: default_patch(),
            ramp_s: default_ramp(),
            sample_spacing_m: default_sample_spacing(),
            sample_margin_m: default_sample_margin(),
            surface_range_m: default_surface_range(),
            surface_probes: default_surface_probes(),
            record_after_s: default_record_after(),
            probes: Vec::new(),
            min_sampled_fraction: default_min_sampled_fraction(),
            fill_gaps: true,
        }
    }
}

fn default_endpoint() -> String {
    "tcp://127.0.0.1:5555".to_owned()
}

fn default_timeout() -> Positive {
    Positive::new(120.0).expect("constant")
}

fn default_patch() -> String {
    "hull".to_owned()
}

fn default_ramp() -> NonNegative {
    NonNegative::new(0.5).expect("constant")
}

fn default_sample_spacing() -> Positive {
    Positive::new(0.1).expect("constant")
}

fn default_sample_margin() -> Positive {
    Positive::new(1.5).expect("constant")
}

fn default_surface_range() -> Positive {
    Positive::new(0.1).expect("constant")
}

fn default_surface_probes() -> u32 {
    21
}

fn default_min_sampled_fraction() -> OpenFraction {
    OpenFraction::new(0.5).expect("constant")
}

fn default_record_after() -> NonNegative {
    // NOTE: on the coarse case at 1.304 m/s the impulsive start's transient (-80 N on the
    // half hull at 0.4 s) has decayed by 2 s (docs/coupled.md).
    NonNegative::new(2.0).expect("constant")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(velocity: FlowPart, surface: FlowPart) -> Flow {
        Flow::Recorded {
            path: Some("x".into()),
            shipped: None,
            fill_gaps: true,
            velocity,
            surface,
        }
    }

    #[test]
    fn a_recorded_flow_without_a_path_replays_the_set_it_names_else_the_coarse_one() {
        let shipped = |set| Flow::Recorded {
            path: None,
            shipped: set,
            fill_gaps: true,
            velocity: FlowPart::Recorded,
            surface: FlowPart::Recorded,
        };
        let coarse = RecordingsSource::Shipped(ShippedRecordings::Coarse);
        assert_eq!(shipped(None).recordings_source(), Some(coarse));
        assert_eq!(
            shipped(None).describe(),
            "the shipped CFD recordings (coarse mesh, open water)"
        );
        let refined = shipped(Some(ShippedRecordings::RefinedHeld));
        assert_eq!(
            refined.recordings_source(),
            Some(RecordingsSource::Shipped(ShippedRecordings::RefinedHeld))
        );
        assert!(refined.describe().contains("refined mesh"));
        assert_eq!(
            parts(FlowPart::Recorded, FlowPart::Recorded).recordings_source(),
            Some(RecordingsSource::Path(std::path::Path::new("x")))
        );
        assert_eq!(Flow::Potential.recordings_source(), None);
    }

    #[test]
    fn a_recorded_flow_names_the_parts_it_takes_from_other_flows_and_needs_them() {
        use FlowPart::*;
        let whole = parts(Recorded, Recorded);
        assert_eq!(whole.describe(), "the flow recorded in x");
        assert!(!whole.needs_potential() && !whole.needs_wave_making());
        let lid = parts(Recorded, Potential);
        assert!(
            lid.describe()
                .ends_with(", with the double body's level surface and pressure")
        );
        assert!(lid.needs_potential() && !lid.needs_wave_making());
        let waves = parts(Recorded, Dawson);
        assert!(
            waves
                .describe()
                .ends_with(", with the wave-making flow's surface and pressure")
        );
        assert!(!waves.needs_potential() && waves.needs_wave_making());
        let mixed = parts(Potential, Dawson);
        assert!(mixed.describe().ends_with(
            ", with the double body's velocity and the wave-making flow's surface and pressure"
        ));
        assert!(mixed.needs_potential() && mixed.needs_wave_making());
        assert!(Flow::Dawson.needs_wave_making() && !Flow::Potential.needs_wave_making());
    }
}
