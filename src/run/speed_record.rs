//! What one speed records: a sample per coupling interval, the loop's state that a
//! checkpoint keeps, and the speed's outcome.

use serde::{Deserialize, Serialize};

use super::channel::ChannelReport;
use crate::dem::counters::StageSeconds;
use crate::dem::energy::{EnergyAudit, EnergySnapshot};
use crate::math::Real;
use crate::ship::ShipState;
use crate::stats::MeanWithInterval;

/// One recorded coupling interval: the means over its DEM steps.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Sample {
    /// Time at the end of the interval, s.
    pub t_s: Real,
    /// x of the bow, m.
    pub bow_x_m: Real,
    /// Heave of G from rest, m.
    pub heave_m: Real,
    /// Pitch, rad (bow down positive).
    pub pitch_rad: Real,
    /// Mean ice force on the hull over the interval, N.
    pub ice_force_n: [Real; 3],
    /// Its moment about G, N m.
    pub ice_moment_nm: [Real; 3],
    /// Sphere-hull contacts at the end of the interval.
    pub hull_contacts: usize,
    /// Floes awake at the end of the interval.
    pub floes_awake: usize,
    /// Wall time since the start of this speed, s.
    pub wall_s: Real,
}

/// The outcome of one speed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpeedRun {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Recorded samples, one per coupling interval (not in `summary.json`, whose line of a
    /// speed leaves them to the time series).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub samples: Vec<Sample>,
    /// Mean ice resistance (-x force on the hull) with its 95 % interval over the window.
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Averaging window (start, end), s.
    pub window_s: (Real, Real),
    /// DEM steps.
    pub steps: usize,
    /// Time step, s.
    pub dt_s: Real,
    /// Wall time, s (summed over resumed parts).
    pub wall_s: Real,
    /// Largest sphere-hull overlap, m.
    pub max_hull_overlap_m: Real,
    /// Floes at the end (conserved).
    pub floes: usize,
    /// Total floe mass at the start and at the end, kg (conserved).
    pub ice_mass_kg: (Real, Real),
    /// Wall time per stage of the DEM steps, s.
    pub stage_seconds: StageSeconds,
    /// Floe-steps done (awake floes), and of those the ones coasting.
    pub floe_steps: (u64, u64),
    /// Neighbour-list builds.
    pub neighbour_builds: usize,
    /// Woken floes given their neighbour rows without a build.
    #[serde(default)]
    pub woken_rows: usize,
    /// Coasting floes touched before their interval ended (should be 0).
    pub coast_violations: usize,
    /// Floes frozen at the end, out of the hull's reach (`time.region_of_influence`).
    #[serde(default)]
    pub floes_frozen: usize,
    /// Frozen floes found within the hull's reach at its searches (should be 0; counted
    /// since the last restart).
    #[serde(default)]
    pub frozen_near_hull: usize,
    /// The channel behind the ship at the end.
    pub channel: Option<ChannelReport>,
    /// Whether the speed ran to its end (not stopped).
    pub finished: bool,
    /// The ice's energy balance over the whole speed (see [`crate::dem::energy`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyAudit>,
}

/// The loop's own state (beside the floes and the ship): what a checkpoint must keep.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Progress {
    /// DEM steps done.
    pub step: usize,
    /// DEM steps since the ship's last step.
    pub since_ship: usize,
    /// Sums of the ice force and moment (about G) since the ship's last step.
    pub f_sum: [Real; 3],
    /// See `f_sum`.
    pub m_sum: [Real; 3],
    /// Samples so far.
    pub samples: Vec<Sample>,
    /// Mean ice resistance of each coupling interval inside the window, N.
    pub resistance: Vec<Real>,
    /// Largest sphere-hull overlap so far, m.
    pub max_overlap_m: Real,
    /// When the precision rule, or the bow's reaching the stretch's end, ended the window
    /// (and the speed), s.
    pub window_closed_s: Option<Real>,
    /// When the window's first sample was taken, s (read for a stretch, whose start is the
    /// bow's position rather than a time).
    #[serde(default)]
    pub window_opened_s: Option<Real>,
    /// Wall time of the parts before this one, s.
    pub wall_before_s: Real,
    /// The ship.
    pub ship: ShipState,
    /// The energy audit's state at the start of the speed.
    #[serde(default)]
    pub energy_start: Option<EnergySnapshot>,
}
