//! VTK XML files for ParaView: floes as closed boxes (8 points and 6 outward-oriented quads
//! each, with the floe id and class as cell data), a triangle mesh (the hull) in a pose, and
//! the `.pvd` collection that strings frames into a time series.

use std::io::Write;
use std::path::Path;

use crate::hull::HullMesh;
use crate::ice_field::IceField;
use crate::math::{Point3, Pose, Real, Rotation, Vector3};
use crate::{Error, Result};

/// A box in the world: a floe's plate.
#[derive(Clone, Copy, Debug)]
pub struct PosedBox {
    /// Centre, m.
    pub centre: Vector3,
    /// Orientation (the box's local x along its length).
    pub rotation: Rotation,
    /// Length, width, thickness, m.
    pub size: Vector3,
    /// Floe id.
    pub id: u32,
    /// Size class.
    pub class: u32,
}

/// Writes the floes of `field` as boxes at their floating equilibrium.
pub fn write_floes(field: &IceField, path: &Path) -> Result<()> {
    let h = field.spec.thickness_m;
    let zc = field.spec.floating_centre_z_m();
    let boxes: Vec<PosedBox> = field
        .floes
        .iter()
        .map(|f| PosedBox {
            centre: Vector3::new(f.rect.centre.x, f.rect.centre.y, zc),
            rotation: Rotation::from_axis_angle(&Vector3::z_axis(), f.rect.yaw),
            size: Vector3::new(2.0 * f.rect.half_extents.x, 2.0 * f.rect.half_extents.y, h),
            id: f.id as u32,
            class: f.class as u32,
        })
        .collect();
    write_boxes(&boxes, path)
}

/// Writes `boxes` as PolyData.
pub fn write_boxes(boxes: &[PosedBox], path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    let n = boxes.len();
    write!(
        out,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
         <PolyData>\n\
         <Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        8 * n,
        6 * n
    )
    .map_err(io)?;
    for b in boxes {
        // Bottom corners counter-clockwise seen from above, then the top ones.
        let half = 0.5 * b.size;
        for z in [-half.z, half.z] {
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let p = b.centre + b.rotation * Vector3::new(sx * half.x, sy * half.y, z);
                writeln!(out, "{} {} {}", p.x, p.y, p.z).map_err(io)?;
            }
        }
    }
    out.write_all(
        b"</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
    )
    .map_err(io)?;
    // Faces with outward normals (right-hand rule): bottom, top, then the four sides.
    const FACES: [[usize; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    for k in 0..n {
        for face in FACES {
            let b = 8 * k;
            writeln!(
                out,
                "{} {} {} {}",
                b + face[0],
                b + face[1],
                b + face[2],
                b + face[3]
            )
            .map_err(io)?;
        }
    }
    out.write_all(b"</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n")
        .map_err(io)?;
    for k in 1..=6 * n {
        writeln!(out, "{}", 4 * k).map_err(io)?;
    }
    out.write_all(
        b"</DataArray>\n</Polys>\n<CellData Scalars=\"class\">\n\
          <DataArray type=\"Int32\" Name=\"floe_id\" format=\"ascii\">\n",
    )
    .map_err(io)?;
    for b in boxes {
        for _ in 0..6 {
            writeln!(out, "{}", b.id).map_err(io)?;
        }
    }
    out.write_all(b"</DataArray>\n<DataArray type=\"Int32\" Name=\"class\" format=\"ascii\">\n")
        .map_err(io)?;
    for b in boxes {
        for _ in 0..6 {
            writeln!(out, "{}", b.class).map_err(io)?;
        }
    }
    out.write_all(b"</DataArray>\n</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n")
        .map_err(io)?;
    out.flush().map_err(io)
}

/// Writes `mesh` moved by `pose` as PolyData triangles.
pub fn write_mesh(mesh: &HullMesh, pose: &Pose, path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    write!(
        out,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
         <PolyData>\n\
         <Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    )
    .map_err(io)?;
    for v in &mesh.vertices {
        let p: Point3 = pose * v;
        writeln!(out, "{} {} {}", p.x, p.y, p.z).map_err(io)?;
    }
    out.write_all(
        b"</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
    )
    .map_err(io)?;
    for t in &mesh.triangles {
        writeln!(out, "{} {} {}", t[0], t[1], t[2]).map_err(io)?;
    }
    out.write_all(b"</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n")
        .map_err(io)?;
    for k in 1..=mesh.triangles.len() {
        writeln!(out, "{}", 3 * k).map_err(io)?;
    }
    out.write_all(b"</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n")
        .map_err(io)?;
    out.flush().map_err(io)
}

/// One dataset of a `.pvd` collection: its time, its part number and its file (relative to
/// the collection).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PvdEntry {
    /// Simulated time, s.
    pub time_s: Real,
    /// Part (0: floes, 1: hull).
    pub part: u32,
    /// File name relative to the `.pvd`.
    pub file: String,
}

/// Writes a ParaView collection of `entries`.
pub fn write_pvd(entries: &[PvdEntry], path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n",
    );
    for e in entries {
        text += &format!(
            "<DataSet timestep=\"{}\" part=\"{}\" file=\"{}\"/>\n",
            e.time_s, e.part, e.file
        );
    }
    text += "</Collection>\n</VTKFile>\n";
    std::fs::write(path, text).map_err(io)
}
