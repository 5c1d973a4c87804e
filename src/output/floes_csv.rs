//! `floes.csv`: one line per floe.
//!
//! Header: `id,class,length_m,width_m,thickness_m,x_m,y_m,z_m,yaw_rad`. x, y: floe centre in
//! the tank frame; z: its centre at floating equilibrium; yaw: about +z, in [0, pi); class:
//! 0-based index into the scene's `ice.classes`. Numbers are written in Rust's shortest
//! round-trip form, so reading them back gives the same bits.

use std::io::Write;
use std::path::Path;

use crate::ice_field::IceField;
use crate::{Error, Result};

/// The header line, without the newline.
pub const HEADER: &str = "id,class,length_m,width_m,thickness_m,x_m,y_m,z_m,yaw_rad";

/// Writes the field's floes to `path`.
pub fn write(field: &IceField, path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    writeln!(out, "{HEADER}").map_err(io)?;
    let h = field.spec.thickness_m;
    let z = field.spec.floating_centre_z_m();
    for f in &field.floes {
        let r = &f.rect;
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            f.id,
            f.class,
            2.0 * r.half_extents.x,
            2.0 * r.half_extents.y,
            h,
            r.centre.x,
            r.centre.y,
            z,
            r.yaw
        )
        .map_err(io)?;
    }
    out.flush().map_err(io)
}
