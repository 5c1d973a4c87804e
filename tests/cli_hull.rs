//! `packice hull`, `hydrostatics` and `open-water` end to end: the STL written for the
//! parametric hull, read back through a scene of `type = "stl"`, gives the same hydrostatics;
//! the design mass floats level at the design draft; the open-water table has one row per speed
//! with resistance growing with speed.

mod common;

fn packice(args: &[&str]) -> (bool, String, String) {
    let out = common::packice().args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn stl_scene_reproduces_the_parametric_hydrostatics() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("bulker.stl");
    let (ok, _, err) = packice(&["hull", "paper-c60", "--out", stl.to_str().unwrap()]);
    assert!(ok, "{err}");
    let (ok, json, err) = packice(&["hydrostatics", "paper-c60", "--json"]);
    assert!(ok, "{err}");
    let parametric: serde_json::Value = serde_json::from_str(&json).unwrap();

    let scene = packice(&["scene", "show", "paper-c60"]).1;
    let start = scene.find("[ship.hull]").unwrap();
    let end = start + scene[start..].find("\n\n").unwrap();
    let scene = format!(
        "{}[ship.hull]\ntype = \"stl\"\npath = \"bulker.stl\"\ndraft_m = 0.28{}",
        &scene[..start],
        &scene[end..]
    );
    let scene_path = dir.path().join("stl_scene.toml");
    std::fs::write(&scene_path, scene).unwrap();
    let (ok, json, err) = packice(&["hydrostatics", scene_path.to_str().unwrap(), "--json"]);
    assert!(ok, "{err}");
    let from_stl: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in [
        "volume_m3",
        "waterplane_area_m2",
        "kb_m",
        "bm_t_m",
        "bm_l_m",
        "lcb_m",
        "cb",
    ] {
        let a = parametric["at_draft"][key].as_f64().unwrap();
        let b = from_stl["at_draft"][key].as_f64().unwrap();
        assert!(
            ((a - b) / a).abs() < 1e-5,
            "{key}: parametric {a}, from STL {b}"
        );
    }
    let eq = &parametric["equilibrium_for_design_mass"];
    assert!((eq["draft_m"].as_f64().unwrap() - 0.28).abs() < 1e-9);
    assert!(eq["trim_rad"].as_f64().unwrap().abs() < 1e-9);
}

#[test]
fn open_water_resistance_grows_with_speed() {
    let (ok, json, err) = packice(&["open-water", "paper-c60", "--json"]);
    assert!(ok, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&json).unwrap();
    assert_eq!(rows.len(), 4);
    let totals: Vec<f64> = rows
        .iter()
        .map(|r| r["holtrop_mennen_n"].as_f64().unwrap())
        .collect();
    assert!(totals.windows(2).all(|w| w[1] > w[0]), "{totals:?}");
    for r in &rows {
        // Holtrop-Mennen adds wave resistance to the same (1 + k1) R_F.
        let viscous = r["ittc57_viscous_n"].as_f64().unwrap();
        let hm = r["holtrop_mennen_n"].as_f64().unwrap();
        assert!(hm >= viscous);
        assert!(r["validity"].as_array().unwrap().len() == 4);
    }
}

#[test]
fn hydrostatics_refuses_a_scene_without_a_ship() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/good/minimal_ice_only.toml"
    );
    let (ok, _, err) = packice(&["hydrostatics", path]);
    assert!(!ok);
    assert!(err.contains("has no [ship]"), "{err}");
}
