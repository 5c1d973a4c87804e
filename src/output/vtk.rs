//! VTK XML PolyData (`.vtp`) for ParaView: each floe as a closed box of 8 points and 6
//! outward-oriented quads, with the floe id and class as cell data.

use std::io::Write;
use std::path::Path;

use crate::ice_field::IceField;
use crate::{Error, Result};

/// Writes the floes of `field` as boxes at their floating equilibrium.
pub fn write_floes(field: &IceField, path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    let n = field.floes.len();
    let h = field.spec.thickness_m;
    let zc = field.spec.floating_centre_z_m();
    let (z0, z1) = (zc - 0.5 * h, zc + 0.5 * h);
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
    for f in &field.floes {
        // Bottom corners counter-clockwise seen from above, then the top ones.
        let corners = f.rect.corners();
        for z in [z0, z1] {
            for c in &corners {
                writeln!(out, "{} {} {}", c.x, c.y, z).map_err(io)?;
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
    for f in &field.floes {
        for _ in 0..6 {
            writeln!(out, "{}", f.id).map_err(io)?;
        }
    }
    out.write_all(b"</DataArray>\n<DataArray type=\"Int32\" Name=\"class\" format=\"ascii\">\n")
        .map_err(io)?;
    for f in &field.floes {
        for _ in 0..6 {
            writeln!(out, "{}", f.class).map_err(io)?;
        }
    }
    out.write_all(b"</DataArray>\n</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n")
        .map_err(io)?;
    out.flush().map_err(io)
}
