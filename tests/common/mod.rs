//! Materials and shapes shared by the physics tests.
#![allow(dead_code)]

use packice::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
use packice::hull::{HullMesh, Offsets, ParametricHull};
use packice::math::{Point3, Real};

/// Model ice of the paper: E = 200 MPa, nu = 0.3.
pub const ICE: Elastic = Elastic {
    youngs_modulus_pa: 2e8,
    poisson_ratio: 0.3,
};

/// A rigid body (walls, hull).
pub const RIGID: Elastic = Elastic {
    youngs_modulus_pa: Real::INFINITY,
    poisson_ratio: 0.3,
};

/// Ice of modulus `e`, Poisson 0.3.
pub fn ice(e: Real) -> Elastic {
    Elastic {
        youngs_modulus_pa: e,
        poisson_ratio: 0.3,
    }
}

/// Hertz-Mindlin pair with friction `mu`, restitution 0.5 (calibrated).
pub fn pair(a: Elastic, b: Elastic, mu: Real) -> MaterialPair {
    MaterialPair::new(
        StiffnessModel::HertzMindlin,
        a,
        b,
        mu,
        0.5,
        0.5,
        DampingRule::Calibrated,
    )
}

/// The paper's bulker particulars (Tab. 1, model scale), Cb 0.85, Cm 0.99.
pub fn paper_hull(stations: usize) -> ParametricHull {
    ParametricHull {
        loa_m: 5.00,
        lpp_m: 4.82,
        beam_m: 0.72,
        depth_m: 0.45,
        draft_m: 0.28,
        block_coefficient: 0.85,
        midship_coefficient: 0.99,
        stations,
    }
}

/// The contact tables of the test scenes: the paper's friction (ice-ice 0.1, ship-ice 0.4)
/// and restitution 0.5.
pub const CONTACT_TABLES: &str = "[contact.ice_ice]
friction = 0.10
normal_restitution = 0.5
tangential_restitution = 0.5

[contact.ship_ice]
friction = 0.40
normal_restitution = 0.5
tangential_restitution = 0.5
";

/// A short ship (1.6 m long, beam 0.3 m, draft 0.09 m) that starts 5 cm before a field of
/// 0.1 m x 0.1 m x 0.03 m floes, `field_length_m` long, as wide as the tank (`width_m`), at
/// `concentration`, with floe model `model` and flow model `flow`: a whole pass in seconds.
#[allow(dead_code)]
pub fn short_ship_scene(
    name: &str,
    seed: u64,
    width_m: Real,
    field_length_m: Real,
    concentration: Real,
    model: &str,
    flow: &str,
) -> String {
    format!(
        r#"
version = 1
name = "{name}"
seed = {seed}

[tank]
length_m = 10.0
width_m = {width_m}
water_depth_m = 2.0
air_height_m = 1.0

[ship]
speeds_mps = [0.8]
start_bow_x_m = 1.95

[ship.hull]
type = "parametric"
loa_m = 1.6
lpp_m = 1.55
beam_m = 0.30
depth_m = 0.15
draft_m = 0.09
block_coefficient = 0.80
stations = 30

[ice]
thickness_m = 0.03
density_kg_m3 = 917.0
youngs_modulus_pa = 2.0e8
poisson_ratio = 0.30
floe_model = "{model}"

[ice.field]
x_start_m = 2.0
length_m = {field_length_m}
width_m = {width_m}
concentration = {concentration}

[[ice.classes]]
length_m = 0.1
width_m = 0.1
probability = 1.0

{CONTACT_TABLES}
[flow]
model = "{flow}"
"#
    )
}

/// The paper's hull (`stations` stations a side) at 0.5 m/s, its bow from x = 5.1 m into a
/// field of 0.1 m x 0.1 m x 0.02 m rounded plates that starts at x = 5.2 m, `field_length_m`
/// long and as wide as the 1.6 m tank, at `concentration` with gaps of at least `min_gap_m`,
/// in still water; `extra` is appended (e.g. an `[output]` table): the small scene of the
/// time-series tests.
#[allow(dead_code)]
pub fn small_run_scene(
    name: &str,
    stations: usize,
    field_length_m: Real,
    concentration: Real,
    min_gap_m: Real,
    extra: &str,
) -> String {
    format!(
        r#"
version = 1
name = "{name}"
seed = 5

[tank]
length_m = 14.0
width_m = 1.6
water_depth_m = 2.0
air_height_m = 1.0

[ship]
speeds_mps = [0.5]
start_bow_x_m = 5.1

[ship.hull]
type = "parametric"
loa_m = 5.00
lpp_m = 4.82
beam_m = 0.72
depth_m = 0.45
draft_m = 0.28
stations = {stations}

[ice]
thickness_m = 0.02
density_kg_m3 = 917.0
youngs_modulus_pa = 2.0e8
poisson_ratio = 0.30
floe_model = "rounded_plate"

[ice.field]
x_start_m = 5.2
length_m = {field_length_m:?}
width_m = 1.6
concentration = {concentration:?}
min_gap_m = {min_gap_m:?}

[[ice.classes]]
length_m = 0.1
width_m = 0.1
probability = 1.0

{CONTACT_TABLES}
[flow]
model = "still"
{extra}"#
    )
}

/// Runs `scripts/validate_mesh.py` (meshio, its own VTK reader and, where the wheel is
/// installed, Kitware's vtk readers) on `paths` with `--json`: every surface must be
/// watertight, oriented and outward, and vtk must read every VTK file as the script's reader
/// does. Returns its report on each file.
#[allow(dead_code)]
pub fn assert_meshes_valid(paths: &[&std::path::Path]) -> Vec<serde_json::Value> {
    validate_mesh(paths, &["--json"])
}

/// As [`assert_meshes_valid`], with each data array's values as the script and vtk read them
/// (`arrays` and `vtk` of each report; `vtk` is `{"skipped": why}` without the wheel).
#[allow(dead_code)]
pub fn read_vtk_arrays(path: &std::path::Path) -> serde_json::Value {
    validate_mesh(&[path], &["--json", "--arrays"]).remove(0)
}

fn validate_mesh(paths: &[&std::path::Path], options: &[&str]) -> Vec<serde_json::Value> {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/validate_mesh.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .args(paths)
        .args(options)
        .output()
        .expect("python3 runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !stderr.is_empty() {
        // The note that the vtk check was skipped, if it was.
        eprintln!("{stderr}");
    }
    assert!(
        out.status.success(),
        "validate_mesh.py failed (is meshio installed? scripts/test_all.sh installs it):\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|line| serde_json::from_str(line).expect("the script's JSON report"))
        .collect()
}

/// Each built-in scene's floe model with the safety factor of its automatic step
/// (`time.dt_safety_factor`): the stiff and restitution tests run every model at the step the
/// scenes that use it take.
pub fn shipped_steps() -> Vec<(&'static str, packice::dem::floes::FloeModel, Real)> {
    packice::scene::BUILTIN_SCENES
        .iter()
        .map(|b| b.name)
        .map(|name| {
            let s = packice::scene::load(name).expect("built-in scene").scene;
            (
                name,
                packice::run::world::floe_model(&s),
                s.time.dt_safety_factor.get(),
            )
        })
        .collect()
}

/// The packice binary under test, as a command to give arguments to.
pub fn packice() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_packice"))
}

/// Asserts that a finished command succeeded, showing its stderr if it did not.
#[allow(dead_code)]
pub fn assert_succeeded(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Asserts that a finished command failed, and returns its stderr (the message to check).
#[allow(dead_code)]
pub fn stderr_of_failure(out: &std::process::Output) -> String {
    assert!(
        !out.status.success(),
        "expected a failure; stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A ZeroMQ endpoint on a loopback port free now (for a `packice serve` of a test).
#[allow(dead_code)]
pub fn free_endpoint() -> String {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    format!("tcp://127.0.0.1:{port}")
}

/// A closed box 2 `half_length` x 2 `half_width` (m), its two end stations through the
/// heights `z` (m, ascending): the plough the floe tests drive through a field.
pub fn box_mesh(half_length: Real, half_width: Real, z: &[Real]) -> HullMesh {
    let station = |x: Real| z.iter().map(|&z| Point3::new(x, half_width, z)).collect();
    Offsets {
        points: vec![station(-half_length), station(half_length)],
    }
    .to_mesh()
}
