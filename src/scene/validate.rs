//! Rules that involve more than one key. Ranges of single values are checked while reading
//! (see `bounded.rs`); this is what is left.

use super::config::{Hull, SCENE_FORMAT_VERSION, Scene};
use super::flow::Flow;

/// A broken rule: the key to point at and what is wrong.
pub(super) struct Problem {
    pub key: String,
    pub message: String,
}

fn problem(key: impl Into<String>, message: impl Into<String>) -> Option<Problem> {
    Some(Problem {
        key: key.into(),
        message: message.into(),
    })
}

/// Tolerance on the sum of the class probabilities (they are usually written with 3 digits).
pub const PROBABILITY_SUM_TOLERANCE: f64 = 1e-6;

/// The first rule the scene breaks, if any.
pub(super) fn first_problem(s: &Scene) -> Option<Problem> {
    if s.version != SCENE_FORMAT_VERSION {
        return problem(
            "version",
            format!(
                "this packice reads scene format version {SCENE_FORMAT_VERSION}, the scene says {}",
                s.version
            ),
        );
    }
    ice_problem(s)
        .or_else(|| ship_problem(s))
        .or_else(|| resistance_problem(s))
        .or_else(|| flow_problem(s))
}

fn flow_problem(s: &Scene) -> Option<Problem> {
    match &s.flow {
        Flow::Recorded {
            path: Some(path),
            shipped: Some(set),
            ..
        } => problem(
            "flow.shipped",
            format!(
                "give `path` (the recordings at {}) or `shipped` (the set \"{}\" shipped with \
                 packice), not both",
                path.display(),
                set.name()
            ),
        ),
        _ => None,
    }
}

fn resistance_problem(s: &Scene) -> Option<Problem> {
    let [from, to] = s.resistance.bow_stretch_m?.map(|x| x.get());
    let field = &s.ice.field;
    let (ice_start, ice_end) = (
        field.x_start_m.get(),
        field.x_start_m.get() + field.length_m.get(),
    );
    if s.resistance.target_ci95_fraction.is_some() {
        return problem(
            "resistance.bow_stretch_m",
            "a stretch fixed in advance and the precision rule (target_ci95_fraction) both \
             end the window: give one",
        );
    }
    if from >= to {
        return problem(
            "resistance.bow_stretch_m",
            format!("the stretch must run forward: from {from} m to {to} m"),
        );
    }
    if from < ice_start || to > ice_end {
        return problem(
            "resistance.bow_stretch_m",
            format!(
                "the stretch ({from}-{to} m) must lie in the ice field ({ice_start}-{ice_end} m)"
            ),
        );
    }
    None
}

fn ice_problem(s: &Scene) -> Option<Problem> {
    let ice = &s.ice;
    let field = &ice.field;
    if ice.composite_sphere_spacing.get() > 1.0 {
        return problem(
            "ice.composite_sphere_spacing",
            format!(
                "at most 1 (touching spheres): a wider spacing leaves gaps in the floe's rim, the scene \
                 asks for {}",
                ice.composite_sphere_spacing
            ),
        );
    }
    if ice.classes.is_empty() {
        return problem("ice.classes", "at least one floe size class is needed");
    }
    let sum: f64 = ice.classes.iter().map(|c| c.probability.get()).sum();
    if (sum - 1.0).abs() > PROBABILITY_SUM_TOLERANCE {
        return problem(
            "ice.classes",
            format!("the class probabilities must sum to 1, they sum to {sum}"),
        );
    }
    let field_end = field.x_start_m.get() + field.length_m.get();
    if field_end > s.tank.length_m.get() {
        return problem(
            "ice.field.length_m",
            format!(
                "the ice field ends at x = {field_end} m, beyond the tank end at {} m",
                s.tank.length_m
            ),
        );
    }
    if field.width_m.get() > s.tank.width_m.get() {
        return problem(
            "ice.field.width_m",
            format!(
                "the ice field ({} m) is wider than the tank ({} m)",
                field.width_m, s.tank.width_m
            ),
        );
    }
    for (i, c) in ice.classes.iter().enumerate() {
        let (a, b) = (c.length_m.get(), c.width_m.get());
        if a.max(b) > field.length_m.get().min(field.width_m.get()) {
            return problem(
                format!("ice.classes[{i}].length_m"),
                format!(
                    "a {a} m x {b} m floe does not fit in any orientation into the {} m x {} m field",
                    field.length_m, field.width_m
                ),
            );
        }
        if ice.thickness_m.get() > a.min(b) {
            return problem(
                "ice.thickness_m",
                format!(
                    "the thickness ({} m) exceeds the smaller side ({} m) of class {i}; \
                     floes are plates",
                    ice.thickness_m,
                    a.min(b)
                ),
            );
        }
        if field.lattice_spacing_m.get() > 0.5 * a.min(b) {
            return problem(
                "ice.field.lattice_spacing_m",
                format!(
                    "the lattice spacing must be at most half the smallest floe side ({} m)",
                    0.5 * a.min(b)
                ),
            );
        }
    }
    None
}

/// The largest start pitch a scene may ask for, rad (about 5.7 degrees; the ship's small-angle
/// rotations, `crate::ship`).
const MAX_START_PITCH_RAD: f64 = 0.1;

fn ship_problem(s: &Scene) -> Option<Problem> {
    let ship = s.ship.as_ref()?;
    if ship.speeds_mps.is_empty() {
        return problem("ship.speeds_mps", "at least one speed is needed");
    }
    if ship.start_pitch_rad.get().abs() > MAX_START_PITCH_RAD {
        return problem(
            "ship.start_pitch_rad",
            format!(
                "the ship's angles are integrated as small angles: a start pitch of at most \
                 {MAX_START_PITCH_RAD} rad is supported"
            ),
        );
    }
    let loa = match &ship.hull {
        Hull::Parametric {
            loa_m,
            lpp_m,
            beam_m,
            depth_m,
            draft_m,
            stations,
            ..
        } => {
            if lpp_m.get() > loa_m.get() {
                return problem("ship.hull.lpp_m", "Lpp must not exceed Loa");
            }
            if draft_m.get() >= depth_m.get() {
                return problem("ship.hull.draft_m", "the draft must be less than the depth");
            }
            if !(8..=5000).contains(stations) {
                return problem(
                    "ship.hull.stations",
                    format!(
                        "between 8 and 5000 stations are supported, the scene asks for {stations}"
                    ),
                );
            }
            if beam_m.get() >= s.tank.width_m.get() {
                return problem("ship.hull.beam_m", "the ship is wider than the tank");
            }
            // The keel and the deck stay on their sides of the calm water at the ends (no
            // point of the hull is further than Loa from G).
            let (heave, pitch) = (ship.start_heave_m.get(), ship.start_pitch_rad.get());
            let room = draft_m.get().min(depth_m.get() - draft_m.get());
            if heave.abs() + loa_m.get() * pitch.abs() >= room {
                return problem(
                    "ship.start_heave_m",
                    format!(
                        "a start heave of {heave} m with a pitch of {pitch} rad moves the hull's \
                         ends by more than the least of its draft and freeboard ({room} m)"
                    ),
                );
            }
            loa_m.get()
        }
        Hull::Stl { draft_m, .. } => {
            // The keel stays below the calm water (the mesh's depth is known only once read).
            let heave = ship.start_heave_m.get();
            if heave >= draft_m.get() {
                return problem(
                    "ship.start_heave_m",
                    format!(
                        "a start heave of {heave} m lifts the keel out of the water (draft \
                         {draft_m} m)"
                    ),
                );
            }
            0.0
        }
    };
    let bow = ship.start_bow_x_m.get();
    if bow - loa < 0.0 {
        return problem(
            "ship.start_bow_x_m",
            format!("the stern would start outside the tank (bow at {bow} m, Loa {loa} m)"),
        );
    }
    if bow > s.ice.field.x_start_m.get() {
        return problem(
            "ship.start_bow_x_m",
            format!(
                "the ship must start in open water: its bow ({bow} m) is past the ice edge ({} m)",
                s.ice.field.x_start_m
            ),
        );
    }
    None
}

/// A key of the scene text's `[flow]` table that its model does not take: the still water and
/// the potential flows take none but `model` (the reader lets a model without keys pass any).
pub(super) fn flow_key_problem(source: &toml::Table, flow: &Flow) -> Option<Problem> {
    if !matches!(flow, Flow::Still | Flow::Potential | Flow::Dawson) {
        return None;
    }
    let table = source.get("flow")?.as_table()?;
    let extra = table.keys().find(|k| k.as_str() != "model")?;
    let model = table
        .get("model")
        .and_then(|m| m.as_str())
        .unwrap_or("potential");
    problem(
        format!("flow.{extra}"),
        format!(
            "`{extra}` is not a key of flow model \"{model}\", which takes no other key (it \
             belongs to \"recorded\" or \"openfoam\")"
        ),
    )
}
