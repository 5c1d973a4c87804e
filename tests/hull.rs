//! The parametric hull meets its target block coefficient (within 1 %, in fact 1e-5) at several
//! targets and resolutions, and is a closed, outward-oriented surface of sphere topology; STL
//! files round-trip; broken STL files (a hole, a flipped triangle, a degenerate triangle, bad
//! text) are refused with a message naming the defect; an inward-facing but consistent STL is
//! turned outwards; meshio, independently of the Rust code, finds the written hull watertight.

mod common;
use common::*;

use std::collections::HashSet;
use std::path::Path;

use packice::hull::stl::{self, StlFormat};
use packice::hull::{BulkerHull, HullError, HullMesh, ParametricHull};
use packice::hydrostatics::{Particulars, hydrostatics};

fn hull_with_cb(cb: f64, stations: usize) -> ParametricHull {
    ParametricHull {
        block_coefficient: cb,
        ..paper_hull(stations)
    }
}

fn euler_characteristic(mesh: &HullMesh) -> i64 {
    let mut edges = HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    mesh.vertices.len() as i64 - edges.len() as i64 + mesh.triangles.len() as i64
}

#[test]
fn parametric_hull_meets_the_target_cb_and_is_a_closed_outward_surface() {
    for (cb, stations) in [(0.85, 120), (0.85, 40), (0.80, 120), (0.75, 60)] {
        let spec = hull_with_cb(cb, stations);
        let hull = BulkerHull::build(&spec).unwrap();
        hull.mesh.check("parametric").unwrap();
        assert_eq!(euler_characteristic(&hull.mesh), 2, "sphere topology");
        let h = hydrostatics(
            &hull.mesh,
            Particulars {
                lpp_m: spec.lpp_m,
                beam_m: spec.beam_m,
            },
            spec.draft_m,
            0.0,
            1000.0,
            0.0,
        );
        assert!(
            ((h.cb - cb) / cb).abs() < 0.01,
            "Cb {} for target {cb}",
            h.cb
        );
        assert!((h.cb - cb).abs() < 1e-5, "Cb {} for target {cb}", h.cb);
        // Cm near its target (the bilge arc is a polygon of 8 chords).
        assert!((h.cm - 0.99).abs() < 2e-3, "Cm {}", h.cm);
        // Main particulars: flat keel at z = 0, breadth B, depth D, Loa at the deck.
        let (lo, hi) = hull.mesh.bounds();
        assert!(lo.z.abs() < 1e-12 && (hi.z - 0.45).abs() < 1e-12);
        assert!((hi.y - 0.36).abs() < 1e-12 && (lo.y + 0.36).abs() < 1e-12);
        assert!(((hi.x - lo.x) - 5.00).abs() < 1e-9, "Loa {}", hi.x - lo.x);
        assert!((h.waterline_length_m - 4.82).abs() < 1e-9);
        assert!(hull.mesh.to_trimesh().unwrap().triangles().count() == hull.mesh.triangles.len());
    }
}

#[test]
fn unreachable_cb_is_refused() {
    let err = BulkerHull::build(&hull_with_cb(0.6, 60)).unwrap_err();
    assert!(matches!(err, HullError::Form(_)));
    assert!(err.to_string().contains("out of reach"), "{err}");
}

fn write_ascii(path: &Path, triangles: &[[[f64; 3]; 3]]) {
    let mut s = String::from("solid test\n");
    for t in triangles {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for v in t {
            s.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid test\n");
    std::fs::write(path, s).unwrap();
}

/// The 12 outward triangles of the unit cube.
fn cube() -> Vec<[[f64; 3]; 3]> {
    let p = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    faces
        .iter()
        .flat_map(|f| [[p(f[0]), p(f[1]), p(f[2])], [p(f[0]), p(f[2]), p(f[3])]])
        .collect()
}

#[test]
fn cube_stl_reads_with_its_volume() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cube.stl");
    write_ascii(&path, &cube());
    let mesh = stl::read(&path).unwrap();
    assert_eq!(mesh.vertices.len(), 8);
    assert!((mesh.signed_volume() - 1.0).abs() < 1e-15);
}

#[test]
fn stl_with_a_hole_is_refused_with_the_count_of_open_edges() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hole.stl");
    let mut tris = cube();
    tris.remove(3);
    write_ascii(&path, &tris);
    let err = stl::read(&path).unwrap_err().to_string();
    assert!(err.contains("not watertight: 3 open edges"), "{err}");
    assert!(err.contains("hole.stl"), "{err}");
}

#[test]
fn stl_with_a_flipped_triangle_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flipped.stl");
    let mut tris = cube();
    tris[5].swap(1, 2);
    write_ascii(&path, &tris);
    let err = stl::read(&path).unwrap_err().to_string();
    assert!(err.contains("not consistently oriented: 3 edges"), "{err}");
    assert!(err.contains("triangle 5"), "{err}");
}

#[test]
fn stl_with_a_degenerate_triangle_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("degenerate.stl");
    let mut tris = cube();
    tris.push([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]]);
    write_ascii(&path, &tris);
    let err = stl::read(&path).unwrap_err().to_string();
    assert!(err.contains("1 degenerate triangles"), "{err}");
}

#[test]
fn inward_facing_stl_is_turned_outwards() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("inward.stl");
    let tris: Vec<_> = cube()
        .into_iter()
        .map(|mut t| {
            t.swap(1, 2);
            t
        })
        .collect();
    write_ascii(&path, &tris);
    let mesh = stl::read(&path).unwrap();
    assert!((mesh.signed_volume() - 1.0).abs() < 1e-15);
}

#[test]
fn bad_stl_text_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.stl");
    std::fs::write(
        &path,
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n",
    )
    .unwrap();
    let err = stl::read(&path).unwrap_err().to_string();
    assert!(
        err.contains("line 4") && err.contains("three numbers"),
        "{err}"
    );
}

#[test]
fn hull_round_trips_through_binary_and_ascii_stl() {
    let hull = BulkerHull::build(&hull_with_cb(0.85, 60)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for format in [StlFormat::Binary, StlFormat::Ascii] {
        let path = dir.path().join(format!("{format:?}.stl"));
        stl::write(&hull.mesh, &path, format).unwrap();
        let back = stl::read(&path).unwrap();
        assert_eq!(back.triangles.len(), hull.mesh.triangles.len());
        assert_eq!(back.vertices.len(), hull.mesh.vertices.len());
        // Binary STL is single precision: volume to 1e-6.
        let (a, b) = (back.signed_volume(), hull.mesh.signed_volume());
        assert!(((a - b) / b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn meshio_finds_the_written_hull_watertight_with_the_same_volume() {
    let hull = BulkerHull::build(&hull_with_cb(0.85, 60)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hull.stl");
    stl::write(&hull.mesh, &path, StlFormat::Binary).unwrap();
    let report = &assert_meshes_valid(&[&path])[0];
    let r = &report["reports"][0];
    assert_eq!(r["watertight"], true);
    assert_eq!(r["oriented"], true);
    let v = r["volume"].as_f64().unwrap();
    let expected = hull.mesh.signed_volume();
    assert!(
        ((v - expected) / expected).abs() < 1e-6,
        "{v} vs {expected}"
    );
}
