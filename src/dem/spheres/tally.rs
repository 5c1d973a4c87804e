//! What a sphere force stage counts: its contacts and their energy ([`ForceStats`]), the
//! sleep mask whose woken flags a contact sets, and the contacts one clump shares with others.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::dem::contact_law::ContactEnergy;
use crate::dem::walls::MAX_WALLS;
use crate::math::Real;

/// How many sphere contacts one rigid clump shares with another, and how many of its spheres
/// touch each wall: per clump, its touching neighbours `(clump, count)` and its wall counts.
pub type ClumpContacts = (Vec<(u32, u16)>, [u16; MAX_WALLS]);

/// Counts sphere `i`'s contact with sphere `j` in `stats` from `i`'s side: a sleeping `j` is
/// woken (through `sleeping`) and, only this side being evaluated, the contact counts once
/// with its whole energy; between two active spheres each side adds half the energy and the
/// pair is counted by its lower index.
pub fn tally_pair(
    stats: &mut ForceStats,
    sleeping: Option<&SleepMask>,
    i: usize,
    j: usize,
    energy: &ContactEnergy,
) {
    match sleeping {
        Some(mask) if !mask.active[j] => {
            mask.woken[j].store(true, Ordering::Relaxed);
            mask.any_woken.store(true, Ordering::Relaxed);
            stats.sphere_contacts += 1;
            stats.energy.add(energy, 1.0);
        }
        _ => {
            if i < j {
                stats.sphere_contacts += 1;
            }
            stats.energy.add(energy, 0.5);
        }
    }
}

/// Which spheres take part in a step (those of awake bodies), and the inactive spheres that
/// an active one touched (to be woken).
pub struct SleepMask {
    /// Per sphere: part of the step.
    pub active: Vec<bool>,
    /// Per sphere: an inactive sphere that was touched.
    pub woken: Vec<AtomicBool>,
    /// Whether any `woken` flag is set.
    pub any_woken: AtomicBool,
}

impl Clone for SleepMask {
    fn clone(&self) -> Self {
        let flag = |f: &AtomicBool| AtomicBool::new(f.load(Ordering::Relaxed));
        SleepMask {
            active: self.active.clone(),
            woken: self.woken.iter().map(flag).collect(),
            any_woken: flag(&self.any_woken),
        }
    }
}

/// Counts from one force stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceStats {
    /// Sphere-sphere contacts (each pair once).
    pub sphere_contacts: usize,
    /// Sphere-wall contacts.
    pub wall_contacts: usize,
    /// Largest overlap of any contact, m.
    pub max_overlap_m: Real,
    /// The contacts' energy split, each contact counted once (from a full list, a pair of
    /// moving spheres half from each side).
    pub energy: ContactEnergy,
}

impl ForceStats {
    /// The stats of `a` and `b` together.
    pub fn merged(a: ForceStats, b: ForceStats) -> ForceStats {
        let mut energy = a.energy;
        energy.add(&b.energy, 1.0);
        ForceStats {
            sphere_contacts: a.sphere_contacts + b.sphere_contacts,
            wall_contacts: a.wall_contacts + b.wall_contacts,
            max_overlap_m: a.max_overlap_m.max(b.max_overlap_m),
            energy,
        }
    }
}
