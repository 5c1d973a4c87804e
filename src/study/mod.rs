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
//!
//! The parts: `knob` (the settings a study varies, their values and reference, a value as
//! a file-name part) and `estimate` (the paired errors and Richardson's limit from the
//! runs); the runs and the study's lines are here.

mod estimate;
mod knob;

pub use estimate::combine;
pub use knob::{Knob, file_name_clash, file_name_part};

use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::stats::MeanWithInterval;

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
    /// The packice build that made it (its version and executable's digest; empty for runs
    /// saved before builds were recorded): a saved run is reused only by the same build,
    /// unless the study is told otherwise.
    #[serde(default)]
    pub build: String,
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
