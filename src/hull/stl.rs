//! STL input and output. Binary STL is recognised by its size (84 + 50 n bytes for n
//! triangles), anything else is read as ASCII. Corners with bit-identical coordinates become one
//! vertex; the mesh is then checked (watertight, consistently oriented, non-degenerate). A
//! consistently inward-facing mesh is turned outwards; any other defect is an error.
//! A read hull is shifted vertically so that its lowest point is at z = 0 (the keel).

use std::io::Write;
use std::path::Path;

use crate::math::{Point3, Real, Vector3};

use super::HullError;
use super::mesh::{HullMesh, MeshBuilder};

/// STL flavour to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StlFormat {
    /// 50 bytes per triangle, single precision.
    Binary,
    /// Text.
    Ascii,
}

/// Writes `mesh` to `path`.
pub fn write(mesh: &HullMesh, path: &Path, format: StlFormat) -> Result<(), HullError> {
    let err = |e: std::io::Error| HullError::Stl {
        path: path.to_path_buf(),
        message: format!("writing: {e}"),
    };
    let file = std::fs::File::create(path).map_err(err)?;
    let mut out = std::io::BufWriter::new(file);
    let normal = |t: usize| -> Vector3 {
        let n = mesh.area_vector(t);
        let l = n.norm();
        if l > 0.0 { n / l } else { n }
    };
    match format {
        StlFormat::Binary => {
            let mut header = [b' '; 80];
            let title = b"packice hull, metres, body frame (x fwd from AP, y port, z up from keel)";
            header[..title.len()].copy_from_slice(title);
            out.write_all(&header).map_err(err)?;
            out.write_all(&(mesh.triangles.len() as u32).to_le_bytes())
                .map_err(err)?;
            for t in 0..mesh.triangles.len() {
                let n = normal(t);
                let mut record = Vec::with_capacity(50);
                for v in std::iter::once(Point3::from(n)).chain(mesh.corners(t)) {
                    for c in [v.x, v.y, v.z] {
                        record.extend_from_slice(&(c as f32).to_le_bytes());
                    }
                }
                record.extend_from_slice(&0u16.to_le_bytes());
                out.write_all(&record).map_err(err)?;
            }
        }
        StlFormat::Ascii => {
            writeln!(out, "solid packice_hull").map_err(err)?;
            for t in 0..mesh.triangles.len() {
                let n = normal(t);
                writeln!(out, "  facet normal {:e} {:e} {:e}", n.x, n.y, n.z).map_err(err)?;
                writeln!(out, "    outer loop").map_err(err)?;
                for v in mesh.corners(t) {
                    writeln!(out, "      vertex {:e} {:e} {:e}", v.x, v.y, v.z).map_err(err)?;
                }
                writeln!(out, "    endloop").map_err(err)?;
                writeln!(out, "  endfacet").map_err(err)?;
            }
            writeln!(out, "endsolid packice_hull").map_err(err)?;
        }
    }
    out.flush().map_err(err)
}

/// Reads, welds, checks and places (keel at z = 0) the hull in `path`.
pub fn read(path: &Path) -> Result<HullMesh, HullError> {
    let bytes = std::fs::read(path).map_err(|e| HullError::Stl {
        path: path.to_path_buf(),
        message: format!("reading: {e}"),
    })?;
    let triangles = parse(&bytes).map_err(|message| HullError::Stl {
        path: path.to_path_buf(),
        message,
    })?;
    let mut builder = MeshBuilder::new();
    let mut indices = Vec::with_capacity(triangles.len());
    for [a, b, c] in &triangles {
        indices.push([builder.vertex(*a), builder.vertex(*b), builder.vertex(*c)]);
    }
    let mut mesh = builder.finish();
    mesh.triangles = indices;
    let origin = format!("STL file `{}`", path.display());
    if mesh.signed_volume() < 0.0 && mesh.check(&origin).is_err() {
        let mut flipped = mesh.clone();
        flipped.flip();
        if flipped.check(&origin).is_ok() {
            mesh = flipped;
        }
    }
    mesh.check(&origin)?;
    let (lo, _) = mesh.bounds();
    for v in &mut mesh.vertices {
        v.z -= lo.z;
    }
    Ok(mesh)
}

/// The triangles of an STL file, as corner positions.
pub fn parse(bytes: &[u8]) -> Result<Vec<[Point3; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            return Ok(parse_binary(&bytes[84..], n));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        "neither binary STL (the size does not match the triangle count) nor ASCII STL (not text)"
            .to_owned()
    })?;
    parse_ascii(text)
}

fn parse_binary(body: &[u8], n: usize) -> Vec<[Point3; 3]> {
    let f = |o: usize| {
        Real::from(f32::from_le_bytes([
            body[o],
            body[o + 1],
            body[o + 2],
            body[o + 3],
        ]))
    };
    (0..n)
        .map(|t| {
            let base = 50 * t + 12;
            let v = |k: usize| {
                let o = base + 12 * k;
                Point3::new(f(o), f(o + 4), f(o + 8))
            };
            [v(0), v(1), v(2)]
        })
        .collect()
}

fn parse_ascii(text: &str) -> Result<Vec<[Point3; 3]>, String> {
    let mut triangles = Vec::new();
    let mut corners: Vec<Point3> = Vec::new();
    let mut saw_solid = false;
    for (number, line) in text.lines().enumerate() {
        let line_no = number + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("solid") => saw_solid = true,
            Some("vertex") => {
                let coords: Vec<Real> = words
                    .map(|w| w.parse::<Real>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        format!(
                            "line {line_no}: a vertex needs three numbers: `{}`",
                            line.trim()
                        )
                    })?;
                if coords.len() != 3 || coords.iter().any(|c| !c.is_finite()) {
                    return Err(format!(
                        "line {line_no}: a vertex needs three finite numbers: `{}`",
                        line.trim()
                    ));
                }
                corners.push(Point3::new(coords[0], coords[1], coords[2]));
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(format!(
                        "line {line_no}: a facet has {} vertices, 3 expected",
                        corners.len()
                    ));
                }
                triangles.push([corners[0], corners[1], corners[2]]);
                corners.clear();
            }
            Some("facet" | "outer" | "endloop" | "endsolid") | None => {}
            Some(other) => {
                return Err(format!("line {line_no}: unexpected `{other}` in ASCII STL"));
            }
        }
    }
    if !saw_solid {
        return Err(
            "not an STL file: no `solid` line, and the size is not that of a binary STL".into(),
        );
    }
    if triangles.is_empty() {
        return Err("no facets".into());
    }
    Ok(triangles)
}
