//! Writers of the files packice produces. Each reads the results, never recomputes physics.

pub mod floes_csv;
pub mod font;
pub mod hull_view;
pub mod run_view;
pub mod top_view;
pub mod vtk;

use crate::dem::floes::FloeSim;

/// What the DEM does with a floe now: the `activity` of the VTK frames (its integer value)
/// and the colours of the top views.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Activity {
    /// Asleep: frozen where it rests until something wakes it.
    Asleep = 0,
    /// Awake, but coasting through the coupling interval on its held force (no contacts).
    Coasting = 1,
    /// Awake and stepped: its contacts are computed every step.
    Awake = 2,
}

impl Activity {
    /// Floe `k`'s activity in `sim`.
    pub fn of(sim: &FloeSim, k: usize) -> Self {
        if !sim.is_awake(k) {
            Activity::Asleep
        } else if sim.is_coasting(k) {
            Activity::Coasting
        } else {
            Activity::Awake
        }
    }

    /// What it is called in the pictures' legends.
    pub fn label(self) -> &'static str {
        match self {
            Activity::Asleep => "asleep",
            Activity::Coasting => "coasting",
            Activity::Awake => "stepped",
        }
    }
}
