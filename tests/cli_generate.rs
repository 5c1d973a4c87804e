//! `packice generate` end to end: the files it writes, their exact header and fields, and that
//! what it writes describes the field it reports (counts, concentration, floating z).

mod common;
use common::packice;

#[test]
fn generate_quick_writes_csv_json_png_and_vtp_that_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = packice()
        .args(["generate", "quick", "--seed", "9", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("Target  Generated  Error (%)"), "{stdout}");

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("generation.json")).unwrap())
            .unwrap();
    assert_eq!(json["seed"], 9);
    assert_eq!(json["area_m2"], 6.0 * 3.5);
    assert_eq!(json["concentration_target"], 0.6);
    let achieved = json["concentration_achieved"].as_f64().unwrap();
    assert!((achieved - 0.6).abs() < 1e-3, "{achieved}");
    assert!(json["wall_s"].as_f64().unwrap() >= 0.0);
    let classes = json["classes"].as_array().unwrap();
    assert_eq!(classes.len(), 6);
    let mut total = 0;
    for c in classes {
        for key in [
            "length_m",
            "width_m",
            "probability",
            "target",
            "generated",
            "error_pct",
        ] {
            assert!(c.get(key).is_some(), "class lacks {key}: {c}");
        }
        assert_eq!(c["target"], c["generated"]);
        total += c["generated"].as_u64().unwrap();
    }

    let csv = std::fs::read_to_string(dir.path().join("floes.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,class,length_m,width_m,thickness_m,x_m,y_m,z_m,yaw_rad"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, total);
    let ice: f64 = rows.iter().map(|r| r[2] * r[3]).sum();
    assert!((ice / 21.0 - achieved).abs() < 1e-12);
    let z = 0.01 - 917.0 / 999.1 * 0.02;
    for r in &rows {
        assert_eq!(r[4], 0.02);
        assert!((r[7] - z).abs() < 1e-15);
        assert!((7.0..=13.0).contains(&r[5]) && r[6].abs() <= 1.75);
    }

    let png = std::fs::read(dir.path().join("field.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // Binary: the XML header is text, the appended data not.
    let vtp = std::fs::read(dir.path().join("floes.vtp")).unwrap();
    let vtp = String::from_utf8_lossy(&vtp);
    let n = rows.len();
    assert!(vtp.contains(&format!(
        "NumberOfPoints=\"{}\" NumberOfPolys=\"{}\"",
        8 * n,
        6 * n
    )));
}

#[test]
fn generate_reports_bad_concentration_and_missing_scene() {
    let out = packice()
        .args([
            "generate",
            "quick",
            "--concentration",
            "1.5",
            "--no-pictures",
        ])
        .output()
        .unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(err.contains("strictly between 0 and 1"), "{err}");

    let out = packice().args(["generate", "nope.toml"]).output().unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(
        err.contains("no scene file or built-in scene named `nope.toml`"),
        "{err}"
    );
}

#[test]
fn scene_show_prints_a_scene_that_loads() {
    let out = packice().args(["scene", "show", "quick"]).output().unwrap();
    assert!(out.status.success());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.toml");
    std::fs::write(&path, &out.stdout).unwrap();
    let loaded = packice::scene::load(path.to_str().unwrap()).unwrap();
    assert_eq!(loaded.scene.name, "quick");
    let list = packice().args(["scene", "list"]).output().unwrap();
    let list = String::from_utf8(list.stdout).unwrap();
    assert!(list.contains("paper-c60") && list.contains("quick"));
}

#[test]
fn a_scene_asking_for_an_unstable_step_is_refused_with_the_limit() {
    let scene = String::from_utf8(
        packice()
            .args(["scene", "show", "quick"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let scene = scene.replace("[time]\n", "[time]\ndt_s = 1e-3\n");
    assert!(scene.contains("dt_s = 1e-3"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("coarse.toml");
    std::fs::write(&path, scene).unwrap();
    let out = packice()
        .args(["bench", "--floes", path.to_str().unwrap(), "--steps", "1"])
        .output()
        .unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(
        err.contains("time.dt_s") && err.contains("exceeds the stable limit"),
        "{err}"
    );
}

#[test]
fn generate_paper_c60_at_80_percent_meets_every_count() {
    let dir = tempfile::tempdir().unwrap();
    let out = packice()
        .args([
            "generate",
            "paper-c60",
            "--concentration",
            "0.8",
            "--no-pictures",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("ordered domains:"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("generation.json")).unwrap())
            .unwrap();
    let achieved = json["concentration_achieved"].as_f64().unwrap();
    assert!((achieved - 0.8).abs() < 1e-4, "{achieved}");
    let mut total = 0;
    for c in json["classes"].as_array().unwrap() {
        assert_eq!(c["target"], c["generated"], "{c}");
        total += c["generated"].as_u64().unwrap();
    }
    assert_eq!(json["floes"].as_u64().unwrap(), total);
    assert!(json["domains"]["domains_x"].as_u64().unwrap() >= 1);
    let csv = std::fs::read_to_string(dir.path().join("floes.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, total + 1);
}

/// FNV-1a, 64 bits: a fingerprint of a file's exact bytes (no cryptographic need here).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

/// The field a seed names, pinned to the byte: `floes.csv` of `packice generate quick --seed 9`
/// through the random stage (the default 0.6) and through the ordered domains and their gaps
/// (0.8), each by its length, first and last rows and a hash of the whole file. A change of
/// the random stream (RNG crate, seeding) or of the generator shows here; update these only
/// deliberately, saying why in the commit, since every published seed then names another field.
#[test]
fn the_field_of_a_seed_is_pinned_to_the_byte() {
    let cases: [(&[&str], usize, &str, &str, u64); 2] = [
        (
            &[],
            1251,
            "0,5,0.15,0.15,0.02,12.6075,0.9424999999999999,-0.008356520868781902,0.35852719924314336",
            "1250,0,0.075,0.075,0.02,12.20323659139084,-0.20623062814211052,-0.008356520868781902,1.0589700678650003",
            0xa0607980b75bd0d8,
        ),
        (
            &["--concentration", "0.8"],
            1669,
            "0,5,0.15,0.15,0.02,8.098613547983117,-1.2276572765319211,-0.008356520868781902,0.35852719924314336",
            "1668,0,0.075,0.075,0.02,8.044380236022889,1.6272551484050366,-0.008356520868781902,0.18271838668796783",
            0xccfc8af99efc2a77,
        ),
    ];
    for (extra, floes, first, last, hash) in cases {
        let dir = tempfile::tempdir().unwrap();
        let out = packice()
            .args(["generate", "quick", "--seed", "9", "--no-pictures"])
            .args(extra)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        common::assert_succeeded(&out);
        let csv = std::fs::read(dir.path().join("floes.csv")).unwrap();
        let text = std::str::from_utf8(&csv).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), floes, "{extra:?}");
        assert_eq!(rows[0], first, "{extra:?}");
        assert_eq!(rows[rows.len() - 1], last, "{extra:?}");
        assert_eq!(fnv1a64(&csv), hash, "{extra:?}: floes.csv changed");
    }
}
