//! The report of `packice check`: its verdicts, rows and figures, and the table it prints.

use serde::Serialize;

use crate::math::Real;

/// The outcome of one check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within its limit.
    Pass,
    /// Outside its limit.
    Fail,
    /// The scene cannot be run as it is; the row says what would make it runnable.
    Refused,
}

impl Verdict {
    /// Pass when `within` holds, else fail.
    pub fn pass_if(within: bool) -> Verdict {
        if within { Verdict::Pass } else { Verdict::Fail }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Refused => "REFUSED",
        })
    }
}

/// One line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct CheckRow {
    /// What is checked.
    pub check: &'static str,
    /// What was measured.
    pub value: String,
    /// The limit it is held to.
    pub limit: String,
    /// Pass, fail or refused.
    pub verdict: Verdict,
    /// Why, or what to change.
    pub note: String,
}

/// The figures the rows were made from, for scripts and tests.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CheckFigures {
    /// Floes generated.
    pub floes: usize,
    /// Concentration reached.
    pub concentration: Real,
    /// Ice thickness h, m.
    pub thickness_m: Real,
    /// The DEM step, s.
    pub dt_s: Real,
    /// Its stable limit, s.
    pub dt_limit_s: Real,
    /// Deepest floe-floe overlap, m.
    pub max_floe_overlap_m: Real,
    /// Deepest hull-floe overlap, m.
    pub max_hull_overlap_m: Real,
    /// Fastest floe, m/s.
    pub max_floe_speed_mps: Real,
    /// Energy residual, fraction of the hull's work on the ice.
    pub energy_residual_fraction: Real,
    /// Its bound, same unit.
    pub energy_bound_fraction: Real,
    /// Hull's work on the ice, J.
    pub ship_work_j: Real,
    /// DEM steps run.
    pub steps: usize,
}

/// A check's report.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// The scene's name.
    pub scene: String,
    /// Its field's seed.
    pub seed: u64,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Simulated time asked for, s.
    pub duration_s: Real,
    /// The rows, in the order they were checked.
    pub rows: Vec<CheckRow>,
    /// The figures behind them.
    pub figures: CheckFigures,
    /// Wall time, s.
    pub wall_s: Real,
}

impl CheckReport {
    /// Fail if any row failed, else refused if any was refused, else pass.
    pub fn verdict(&self) -> Verdict {
        if self.rows.iter().any(|r| r.verdict == Verdict::Fail) {
            Verdict::Fail
        } else if self.rows.iter().any(|r| r.verdict == Verdict::Refused) {
            Verdict::Refused
        } else {
            Verdict::Pass
        }
    }

    /// The row of that check, if it was made.
    pub fn row(&self, check: &str) -> Option<&CheckRow> {
        self.rows.iter().find(|r| r.check == check)
    }

    /// The report as a table.
    pub fn table(&self) -> String {
        let mut out = format!(
            "packice check: {} (seed {}), ship at {} m/s from the ice edge for {} s\n",
            self.scene, self.seed, self.speed_mps, self.duration_s
        );
        let w = |f: fn(&CheckRow) -> &str| self.rows.iter().map(|r| f(r).len()).max().unwrap_or(0);
        let (wc, wv, wl) = (
            w(|r| r.check).max(5),
            w(|r| &r.value).max(5),
            w(|r| &r.limit).max(5),
        );
        out += &format!(
            "  {:wc$}  {:wv$}  {:wl$}  verdict\n",
            "check", "value", "limit"
        );
        for r in &self.rows {
            out += &format!(
                "  {:wc$}  {:wv$}  {:wl$}  {}\n",
                r.check, r.value, r.limit, r.verdict
            );
            if !r.note.is_empty() {
                out += &format!("  {:wc$}  {}\n", "", r.note);
            }
        }
        out += &format!(
            "verdict: {} ({} DEM steps, {:.1} s wall)\n",
            self.verdict(),
            self.figures.steps,
            self.wall_s
        );
        out
    }
}
