//! Scene files: every good scene in `tests/scenes/good` loads, and every bad scene in
//! `tests/scenes/bad` is refused with the file, the line, the key and the message that its
//! `#!` marker states (`#! key=<dotted key>: <expected message>` at the end of the faulty line).

use std::path::Path;

use packice::scene::{self, BUILTIN_SCENES, SceneError};

fn scene_files(dir: &str) -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes")
        .join(dir);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no scenes in {}", dir.display());
    files
}

#[test]
fn good_scenes_load() {
    for path in scene_files("good") {
        let loaded = scene::load(path.to_str().unwrap())
            .unwrap_or_else(|e| panic!("{} should load: {e}", path.display()));
        assert!(!loaded.scene.ice.classes.is_empty());
    }
}

#[test]
fn bad_scenes_are_refused_with_file_line_key_and_reason() {
    let mut failures = Vec::new();
    for path in scene_files("bad") {
        let text = std::fs::read_to_string(&path).unwrap();
        let (line, marker) = text
            .lines()
            .enumerate()
            .find_map(|(i, l)| l.split_once("#! ").map(|(_, m)| (i + 1, m.to_owned())))
            .unwrap_or_else(|| panic!("{} has no #! marker", path.display()));
        let (key, message) = marker
            .strip_prefix("key=")
            .and_then(|m| m.split_once(": "))
            .map(|(k, m)| (k.to_owned(), m.trim().to_owned()))
            .or_else(|| {
                marker
                    .strip_prefix("key=:")
                    .map(|m| (String::new(), m.trim().to_owned()))
            })
            .unwrap_or_else(|| panic!("{}: malformed marker {marker:?}", path.display()));
        let err = scene::load(path.to_str().unwrap())
            .err()
            .unwrap_or_else(|| panic!("{} should be refused", path.display()));
        let shown = err.to_string();
        let ok = match &err {
            SceneError::Invalid {
                line: got_line,
                key: got_key,
                message: got_message,
                ..
            } => *got_line == line && *got_key == key && got_message.contains(&message),
            _ => false,
        } && shown.contains(&path.display().to_string())
            && shown.contains(&format!("line {line}"));
        if !ok {
            failures.push(format!(
                "{}: expected line {line}, key `{key}`, message containing {message:?}; got\n{shown}",
                path.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn builtin_scenes_load_and_round_trip_through_toml() {
    for b in BUILTIN_SCENES {
        let loaded = scene::load(b.name).unwrap();
        assert_eq!(loaded.scene.name, b.name);
        // What `scene show` prints is the embedded text; writing the typed scene back out
        // must give a scene that loads to the same values.
        let again = toml::to_string(&loaded.scene).unwrap();
        let reloaded = scene::parse(&again, scene::SceneOrigin::Builtin(b.name)).unwrap();
        assert_eq!(
            serde_json::to_value(&reloaded.scene).unwrap(),
            serde_json::to_value(&loaded.scene).unwrap()
        );
    }
}

#[test]
fn paper_scene_has_the_papers_numbers() {
    let s = scene::load("paper-c60").unwrap().scene;
    assert_eq!((s.tank.length_m.get(), s.tank.width_m.get()), (57.0, 7.0));
    assert_eq!(
        (s.ice.field.length_m.get(), s.ice.field.width_m.get()),
        (21.0, 7.0)
    );
    assert_eq!(s.ice.field.concentration.get(), 0.60);
    assert_eq!(s.ice.thickness_m.get(), 0.02);
    assert_eq!(s.ice.density_kg_m3.get(), 917.0);
    assert_eq!(s.ice.youngs_modulus_pa.get(), 2.0e8);
    assert_eq!(s.ice.poisson_ratio.get(), 0.3);
    assert_eq!(s.contact.ship_ice.friction.get(), 0.40);
    assert_eq!(s.contact.ice_ice.friction.get(), 0.10);
    let speeds: Vec<f64> = s.ship.unwrap().speeds_mps.iter().map(|v| v.get()).collect();
    assert_eq!(speeds, vec![0.537, 0.690, 0.997, 1.304]);
    let tab2 = [
        (0.075, 0.075, 0.333),
        (0.10, 0.075, 0.240),
        (0.10, 0.10, 0.177),
        (0.125, 0.125, 0.102),
        (0.15, 0.125, 0.079),
        (0.15, 0.15, 0.069),
    ];
    for (c, (l, w, p)) in s.ice.classes.iter().zip(tab2) {
        assert_eq!(
            (c.length_m.get(), c.width_m.get(), c.probability.get()),
            (l, w, p)
        );
    }
}

#[test]
fn unknown_scene_name_lists_the_builtins() {
    let err = scene::load("no-such-scene").unwrap_err().to_string();
    assert!(err.contains("paper-c60") && err.contains("quick"), "{err}");
}
