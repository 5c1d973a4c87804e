//! VTK XML files for ParaView: floes as closed boxes (8 points and 6 outward-oriented quads
//! each, with the floe id and class as cell data), a triangle mesh (the hull) in a pose, and
//! the `.pvd` collection that strings frames into a time series.

use std::io::Write;
use std::path::Path;

use crate::hull::HullMesh;
use crate::ice_field::IceField;
use crate::math::{Pose, Real, Rotation, Vector3};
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
    // Bottom corners counter-clockwise seen from above, then the top ones; faces with outward
    // normals (right-hand rule): bottom, top, then the four sides.
    const FACES: [[usize; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    let mut points = Vec::with_capacity(8 * boxes.len());
    for b in boxes {
        let half = 0.5 * b.size;
        for z in [-half.z, half.z] {
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                points.push(b.centre + b.rotation * Vector3::new(sx * half.x, sy * half.y, z));
            }
        }
    }
    let connectivity = (0..boxes.len())
        .flat_map(|k| {
            FACES
                .iter()
                .flat_map(move |f| f.iter().map(move |&c| 8 * k + c))
        })
        .collect();
    let per_face = |value: fn(&PosedBox) -> u32| -> Vec<u32> {
        boxes.iter().flat_map(|b| [value(b); 6]).collect()
    };
    write_polydata(
        &PolyData {
            points,
            connectivity,
            corners: 4,
            cell_data: vec![
                ("floe_id", per_face(|b| b.id)),
                ("class", per_face(|b| b.class)),
            ],
        },
        path,
    )
}

/// Writes `mesh` moved by `pose` as PolyData triangles.
pub fn write_mesh(mesh: &HullMesh, pose: &Pose, path: &Path) -> Result<()> {
    write_polydata(
        &PolyData {
            points: mesh
                .vertices
                .iter()
                .map(|v| (pose * v).coords)
                .collect::<Vec<Vector3>>(),
            connectivity: mesh
                .triangles
                .iter()
                .flat_map(|t| t.iter().map(|&i| i as usize))
                .collect(),
            corners: 3,
            cell_data: Vec::new(),
        },
        path,
    )
}

/// Polygons of `corners` points each, with integer cell data.
struct PolyData {
    points: Vec<Vector3>,
    connectivity: Vec<usize>,
    corners: usize,
    cell_data: Vec<(&'static str, Vec<u32>)>,
}

fn write_polydata(data: &PolyData, path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    let polys = data.connectivity.len() / data.corners;
    write!(
        out,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
         <PolyData>\n\
         <Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        data.points.len(),
        polys
    )
    .map_err(io)?;
    for p in &data.points {
        writeln!(out, "{} {} {}", p.x, p.y, p.z).map_err(io)?;
    }
    out.write_all(
        b"</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
    )
    .map_err(io)?;
    for poly in data.connectivity.chunks(data.corners) {
        let line: Vec<String> = poly.iter().map(|i| i.to_string()).collect();
        writeln!(out, "{}", line.join(" ")).map_err(io)?;
    }
    out.write_all(b"</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n")
        .map_err(io)?;
    for k in 1..=polys {
        writeln!(out, "{}", data.corners * k).map_err(io)?;
    }
    out.write_all(b"</DataArray>\n</Polys>\n").map_err(io)?;
    if let Some((first, _)) = data.cell_data.first() {
        // The last array is the active scalar (the class, for floes).
        writeln!(
            out,
            "<CellData Scalars=\"{}\">",
            data.cell_data.last().map_or(*first, |c| c.0)
        )
        .map_err(io)?;
        for (name, values) in &data.cell_data {
            writeln!(
                out,
                "<DataArray type=\"Int32\" Name=\"{name}\" format=\"ascii\">"
            )
            .map_err(io)?;
            for v in values {
                writeln!(out, "{v}").map_err(io)?;
            }
            out.write_all(b"</DataArray>\n").map_err(io)?;
        }
        out.write_all(b"</CellData>\n").map_err(io)?;
    }
    out.write_all(b"</Piece>\n</PolyData>\n</VTKFile>\n")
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
