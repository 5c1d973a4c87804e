//! The scene as a run used it: every default that serde or the run fills in written out, so
//! that a run folder says everything it ran with (`scene.resolved.toml`, beside `run.json`,
//! which keeps the scene's text as written).
//!
//! Serde's defaults are filled by reading the scene; [`LoadedScene::resolved`] adds the ones
//! the run derives from other values, and makes paths absolute. What it leaves absent is
//! what has no single value or whose absence means something: `time.dt_s` (the stable step
//! the run computes, per speed in `summary.json`), `time.duration_s` when the run sails until
//! the bow has left the ice, `resistance.target_ci95_fraction` (no precision rule),
//! `resistance.bow_stretch_m` (the window from the whole hull in the ice until the bow leaves
//! it) and `contact.hull_youngs_modulus_pa` (a rigid hull).

use std::path::{Path, PathBuf};

use super::{DEFAULT_KG_FRACTION_OF_DEPTH, Flow, Hull, LoadedScene, Positive, Scene};
use crate::hull::ShipHull;

/// The file a run folder keeps the resolved scene in.
pub const RESOLVED_SCENE_FILE: &str = "scene.resolved.toml";

impl LoadedScene {
    /// This scene as a run with `hull` (built from it) uses it: besides serde's defaults,
    /// `contact.wall_ice` (the ice-ice pair when absent), `ship.kg_m` (0.55 of the hull's
    /// depth when absent), `resistance.min_window_m` (the hull's length along x when absent)
    /// and absolute paths for an STL hull (relative to the scene file when relative) and a
    /// recorded flow (relative to the current folder). The seed, speeds and duration are the
    /// scene's: set them to what the run was told (`--seed`, `--speeds`, `--duration`) first.
    pub fn resolved(&self, hull: &ShipHull) -> Scene {
        let mut s = self.scene.clone();
        if s.contact.wall_ice.is_none() {
            s.contact.wall_ice = Some(s.contact.ice_ice.clone());
        }
        if let Some(ship) = &mut s.ship {
            if ship.kg_m.is_none() {
                ship.kg_m = Positive::new(DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m);
            }
            if let Hull::Stl { path, .. } = &mut ship.hull {
                *path = absolute(&self.base_dir().join(&*path));
            }
        }
        if s.resistance.min_window_m.is_none() {
            let (lo, hi) = hull.mesh.bounds();
            s.resistance.min_window_m = Positive::new(hi.x - lo.x);
        }
        // A recorded flow's recordings, stated: the path made absolute, or the shipped set
        // (so that the resolved scene keeps replaying it if the default set changes).
        if let Flow::Recorded { path, shipped, .. } = &mut s.flow {
            match path {
                Some(path) => *path = absolute(path),
                None => *shipped = Some(shipped.unwrap_or_default()),
            }
        }
        s
    }
}

impl Scene {
    /// The scene as TOML that [`super::parse`] reads back to an equal [`Scene`], after
    /// `header` (each line written as a `#` comment).
    pub fn to_toml(&self, header: &str) -> Result<String, toml::ser::Error> {
        let body = toml::to_string(self)?;
        let mut text: String = header.lines().map(|l| format!("# {l}\n")).collect();
        text = text.replace("# \n", "#\n");
        if !text.is_empty() {
            text.push('\n');
        }
        text.push_str(&body);
        Ok(text)
    }
}

/// `path` made absolute against the current folder (as is, if that cannot be read).
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::super::{BUILTIN_SCENES, FlowPart, SceneOrigin, load, parse};
    use super::*;

    #[test]
    fn every_builtin_scene_resolves_and_reads_back_equal() {
        for b in BUILTIN_SCENES {
            let loaded = load(b.name).unwrap();
            let hull = crate::run::world::ship_hull(&loaded).unwrap().unwrap();
            let resolved = loaded.resolved(&hull);
            let ship = resolved.ship.as_ref().unwrap();
            assert_eq!(
                ship.kg_m.unwrap().get(),
                DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m
            );
            assert_eq!(
                resolved.contact.wall_ice,
                Some(loaded.scene.contact.ice_ice.clone())
            );
            assert!(resolved.resistance.min_window_m.unwrap().get() > hull.lpp_m);
            let text = resolved.to_toml("a header\n\nof two lines").unwrap();
            assert!(
                text.starts_with("# a header\n#\n# of two lines\n\n"),
                "{text}"
            );
            // Serde's defaults are written out too.
            for key in ["stations = ", "dt_safety_factor = ", "frame_interval_s = "] {
                assert!(text.contains(key), "{} lacks {key}", b.name);
            }
            let back = parse(&text, SceneOrigin::Builtin(b.name)).unwrap();
            assert_eq!(back.scene, resolved, "{}", b.name);
            // Resolving what is resolved changes nothing.
            assert_eq!(back.resolved(&hull), resolved, "{}", b.name);
        }
    }

    #[test]
    fn relative_paths_become_absolute_and_any_seed_reads_back() {
        let mut loaded = load("quick").unwrap();
        let hull = crate::run::world::ship_hull(&loaded).unwrap().unwrap();
        loaded.origin = SceneOrigin::File(PathBuf::from("some/where/scene.toml"));
        if let Some(ship) = &mut loaded.scene.ship {
            ship.hull = Hull::Stl {
                path: PathBuf::from("hull.stl"),
                draft_m: Positive::new(0.25).unwrap(),
            };
        }
        loaded.scene.flow = Flow::Recorded {
            path: Some(PathBuf::from("flows")),
            shipped: None,
            fill_gaps: true,
            velocity: FlowPart::Potential,
            surface: FlowPart::Recorded,
        };
        let resolved = loaded.resolved(&hull);
        let cwd = std::env::current_dir().unwrap();
        let Hull::Stl { path, .. } = &resolved.ship.as_ref().unwrap().hull else {
            panic!("an STL hull")
        };
        assert_eq!(*path, cwd.join("some/where/hull.stl"));
        assert_eq!(
            resolved.flow,
            Flow::Recorded {
                path: Some(cwd.join("flows")),
                shipped: None,
                fill_gaps: true,
                velocity: FlowPart::Potential,
                surface: FlowPart::Recorded,
            }
        );
        let text = resolved.to_toml("").unwrap();
        let back = parse(&text, SceneOrigin::Builtin("quick")).unwrap();
        assert_eq!(back.scene, resolved);

        // Any u64 seed (`--seed` takes them all) is written and read back, past i64::MAX.
        let mut huge = resolved.clone();
        huge.seed = u64::MAX;
        let text = huge.to_toml("").unwrap();
        assert!(text.contains("seed = 18446744073709551615\n"), "{text}");
        let back = parse(&text, SceneOrigin::Builtin("quick")).unwrap();
        assert_eq!(back.scene, huge);
    }
}
