//! The channel the ship leaves behind it (the paper's Fig. 9): the ice concentration in the
//! ship's track behind the stern against the concentration beside it, measured on the floes'
//! top views (each floe's a x b rectangle at its centre and yaw) sampled on a lattice.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vector3};

/// Lattice spacing of the concentration measurement, m.
pub const SAMPLE_SPACING_M: Real = 0.005;

/// A horizontal rectangle of the tank, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// x range.
    pub x_m: (Real, Real),
    /// |y| range (both sides of the centreline).
    pub abs_y_m: (Real, Real),
}

/// Concentrations in the track and beside it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelReport {
    /// The track: behind the stern, within half a beam of the ship's centreline.
    pub track: Band,
    /// Ice area fraction in the track.
    pub track_concentration: Real,
    /// Beside it: over the same x range, from one beam beyond the ship's side to the field's
    /// edge.
    pub beside: Band,
    /// Ice area fraction beside the track.
    pub beside_concentration: Real,
}

/// One floe's top view: centre, yaw and size.
#[derive(Clone, Copy, Debug)]
pub struct FloeTop {
    /// Centre, m (z unused).
    pub centre: Vector3,
    /// Yaw of its length axis about +z, rad.
    pub yaw: Real,
    /// Length and width, m.
    pub size: (Real, Real),
}

/// Ice area fraction of the floes `floes` over `band`, sampled on a lattice of
/// [`SAMPLE_SPACING_M`] (a point covered by two floes counts once).
pub fn concentration(floes: &[FloeTop], band: &Band, centre_y: Real) -> Real {
    let h = SAMPLE_SPACING_M;
    let nx = ((band.x_m.1 - band.x_m.0) / h).floor() as usize;
    let ny = ((band.abs_y_m.1 - band.abs_y_m.0) / h).floor() as usize;
    if nx == 0 || ny == 0 {
        return 0.0;
    }
    // Two strips (port and starboard), ny rows each.
    let mut covered = vec![false; nx * ny * 2];
    for f in floes {
        let (c, s) = (f.yaw.cos(), f.yaw.sin());
        let (ha, hb) = (0.5 * f.size.0, 0.5 * f.size.1);
        let reach = ha.hypot(hb);
        let (fx, fy) = (f.centre.x, f.centre.y - centre_y);
        for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
            // The strip's y in [y0, y1] on this side.
            let (y0, y1) = (band.abs_y_m.0, band.abs_y_m.1);
            let ly = sign * fy;
            if ly + reach < y0 || ly - reach > y1 {
                continue;
            }
            if fx + reach < band.x_m.0 || fx - reach > band.x_m.1 {
                continue;
            }
            let i0 = (((fx - reach - band.x_m.0) / h).floor().max(0.0)) as usize;
            let i1 = ((((fx + reach - band.x_m.0) / h).ceil()) as usize).min(nx);
            let j0 = (((ly - reach - y0) / h).floor().max(0.0)) as usize;
            let j1 = ((((ly + reach - y0) / h).ceil()) as usize).min(ny);
            for j in j0..j1 {
                let py = sign * (y0 + (j as Real + 0.5) * h);
                for i in i0..i1 {
                    let px = band.x_m.0 + (i as Real + 0.5) * h;
                    let (dx, dy) = (px - fx, py - fy);
                    let u = dx * c + dy * s;
                    let v = -dx * s + dy * c;
                    if u.abs() <= ha && v.abs() <= hb {
                        covered[(side * ny + j) * nx + i] = true;
                    }
                }
            }
        }
    }
    covered.iter().filter(|&&c| c).count() as Real / covered.len() as Real
}

/// The channel report behind a ship whose stern is at `stern_x_m`, of beam `beam_m`, sailing
/// along y = `centre_y_m` through a field spanning x in `field_x_m` and |y - centre| up to
/// `field_half_width_m`. `None` while less than 0.3 m of the track lies in the field.
pub fn channel_report(
    floes: &[FloeTop],
    stern_x_m: Real,
    beam_m: Real,
    centre_y_m: Real,
    field_x_m: (Real, Real),
    field_half_width_m: Real,
) -> Option<ChannelReport> {
    // Keep clear of the field's upstream edge and of the water just behind the stern.
    let x = (field_x_m.0 + 0.1, stern_x_m.min(field_x_m.1) - 0.1);
    if x.1 - x.0 < 0.3 {
        return None;
    }
    let track = Band {
        x_m: x,
        abs_y_m: (0.0, 0.5 * beam_m),
    };
    let beside = Band {
        x_m: x,
        abs_y_m: (1.5 * beam_m, field_half_width_m - 0.1),
    };
    if beside.abs_y_m.1 - beside.abs_y_m.0 < 0.1 {
        return None;
    }
    Some(ChannelReport {
        track,
        track_concentration: concentration(floes, &track, centre_y_m),
        beside,
        beside_concentration: concentration(floes, &beside, centre_y_m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_floe_covering_a_band_gives_one_and_half_a_band_one_half() {
        let band = Band {
            x_m: (0.0, 1.0),
            abs_y_m: (0.0, 0.5),
        };
        let full = FloeTop {
            centre: Vector3::new(0.5, 0.0, 0.0),
            yaw: 0.0,
            size: (1.2, 1.2),
        };
        assert!((concentration(&[full], &band, 0.0) - 1.0).abs() < 1e-12);
        // Covers the port strip only.
        let port = FloeTop {
            centre: Vector3::new(0.5, 0.3, 0.0),
            yaw: 0.0,
            size: (1.2, 0.6),
        };
        assert!((concentration(&[port], &band, 0.0) - 0.5).abs() < 1e-12);
        // A square yawed by 45 degrees inside the band: its area, to the lattice's accuracy.
        let small = FloeTop {
            centre: Vector3::new(0.5, 0.25, 0.0),
            yaw: std::f64::consts::FRAC_PI_4,
            size: (0.2, 0.2),
        };
        let c = concentration(&[small], &band, 0.0);
        assert!((c - 0.04 / 1.0).abs() < 0.002, "{c}");
    }
}
