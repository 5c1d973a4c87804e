//! The water between samples: nodes of a sampled flow the CFD could not sample although they
//! lie in the water (a surface smeared over the floes' depth, mixed water every step: ahead of
//! the coarse mesh's stem), filled from the samples around them.
//!
//! A node is filled when it is missing, lies outside the hull's section at the design
//! waterline, and belongs to a gap (a 4-connected set of such nodes) that the grid's border
//! does not bound: every gap is enclosed by samples and the hull. Its velocity and surface
//! height are the discrete harmonic interpolation of the gap's edges (each value the mean of
//! its neighbours in the water, sampled or filled, solved by Gauss-Seidel sweeps in node
//! order): smooth, within the range of the samples around it, and exact for a field linear
//! in x and y. Without it a floe in a gap would feel still water at the calm waterline,
//! a step down from the bow wave around it.

use super::sampled::SampledField;
use crate::math::{Real, Vector3};

/// Largest change of a filled value between the last two sweeps, relative to the range of
/// the values (m/s or m), below which the fill has converged.
const FILL_TOLERANCE: Real = 1e-12;
/// Sweeps at most (a gap a few tens of nodes across converges in a few hundred).
const MAX_SWEEPS: usize = 20_000;

impl SampledField {
    /// Fills the field's water gaps (module docs), `in_hull(x, y)` telling the nodes inside
    /// the hull; returns the number of nodes filled.
    ///
    /// A mirrored field (a half-domain CFD's) stands for its mirror image at y < 0 too: a
    /// missing node there whose mirror image is sampled is first given the mirror's sample
    /// (v_y negated), so that a gap on the centreline is bounded by its own mirror image, as
    /// it is in a recording, which stores both halves. (The live coupled mode asks for y >= 0
    /// only; without this its centreline gaps would reach the grid's border and stay empty.)
    pub fn fill_water_gaps(&mut self, in_hull: impl Fn(Real, Real) -> bool) -> usize {
        if self.mirrored {
            self.mirror_into_port_side();
        }
        self.fill_bounded_gaps(in_hull)
    }

    /// Gives each missing node at y < 0 its mirror image's sample, v_y negated, where the
    /// grid holds the mirror image and it is sampled.
    fn mirror_into_port_side(&mut self) {
        let g = self.grid;
        for k in 0..g.len() {
            let (i, j) = (k % g.nx, k / g.nx);
            let y = g.y0 + j as Real * g.step;
            if y >= 0.0 || self.velocity[k].is_some() || self.surface_z[k].is_some() {
                continue;
            }
            let jm = ((-y - g.y0) / g.step).round();
            if !(0.0..g.ny as Real).contains(&jm) || (g.y0 + jm * g.step + y).abs() > 1e-9 * g.step
            {
                continue;
            }
            let m = jm as usize * g.nx + i;
            if let (Some(v), Some(z)) = (self.velocity[m], self.surface_z[m]) {
                self.velocity[k] = Some(Vector3::new(v.x, -v.y, v.z));
                self.surface_z[k] = Some(z);
            }
        }
    }

    /// The fill of the module docs on the grid as it is.
    fn fill_bounded_gaps(&mut self, in_hull: impl Fn(Real, Real) -> bool) -> usize {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let n = nx * ny;
        let sampled = |k: usize| self.velocity[k].is_some() && self.surface_z[k].is_some();
        let candidate: Vec<bool> = (0..n)
            .map(|k| {
                let (x, y) = self.grid.node(k);
                !sampled(k) && !in_hull(x, y)
            })
            .collect();
        let neighbours = |k: usize| {
            let (i, j) = (k % nx, k / nx);
            let mut out = [None; 4];
            if i > 0 {
                out[0] = Some(k - 1);
            }
            if i + 1 < nx {
                out[1] = Some(k + 1);
            }
            if j > 0 {
                out[2] = Some(k - nx);
            }
            if j + 1 < ny {
                out[3] = Some(k + nx);
            }
            out
        };
        let on_border = |k: usize| {
            let (i, j) = (k % nx, k / nx);
            i == 0 || j == 0 || i + 1 == nx || j + 1 == ny
        };

        // The gaps: 4-connected sets of candidates, kept if none touches the border and one
        // touches a sample.
        let mut fill = vec![false; n];
        let mut seen = vec![false; n];
        for start in 0..n {
            if !candidate[start] || seen[start] {
                continue;
            }
            let mut gap = vec![start];
            seen[start] = true;
            let (mut bounded, mut fed) = (true, false);
            let mut next = 0;
            while next < gap.len() {
                let k = gap[next];
                next += 1;
                bounded &= !on_border(k);
                for m in neighbours(k).into_iter().flatten() {
                    if candidate[m] && !seen[m] {
                        seen[m] = true;
                        gap.push(m);
                    }
                    fed |= sampled(m);
                }
            }
            if bounded && fed {
                for k in gap {
                    fill[k] = true;
                }
            }
        }
        let filled: Vec<usize> = (0..n).filter(|&k| fill[k]).collect();
        if filled.is_empty() {
            return 0;
        }

        // Harmonic interpolation of (u, v, w, eta), starting from the mean of the samples.
        let mut value: Vec<[Real; 4]> = (0..n)
            .map(|k| match (self.velocity[k], self.surface_z[k]) {
                (Some(v), Some(z)) => [v.x, v.y, v.z, z],
                _ => [0.0; 4],
            })
            .collect();
        let known: Vec<usize> = (0..n).filter(|&k| sampled(k)).collect();
        let mut range = [0.0; 4];
        for (d, r) in range.iter_mut().enumerate() {
            let (lo, hi) = known
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |a, &k| {
                    (a.0.min(value[k][d]), a.1.max(value[k][d]))
                });
            *r = (hi - lo).max(Real::MIN_POSITIVE);
        }
        let water = |k: usize| sampled(k) || fill[k];
        for _ in 0..MAX_SWEEPS {
            let mut change: Real = 0.0;
            for &k in &filled {
                let (mut sum, mut count) = ([0.0; 4], 0);
                for m in neighbours(k).into_iter().flatten().filter(|&m| water(m)) {
                    for d in 0..4 {
                        sum[d] += value[m][d];
                    }
                    count += 1;
                }
                for d in 0..4 {
                    let new = sum[d] / count as Real;
                    change = change.max((new - value[k][d]).abs() / range[d]);
                    value[k][d] = new;
                }
            }
            if change < FILL_TOLERANCE {
                break;
            }
        }
        for &k in &filled {
            let [u, v, w, z] = value[k];
            self.velocity[k] = Some(Vector3::new(u, v, w));
            self.surface_z[k] = Some(z);
        }
        filled.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::ship_grid::ShipGrid;

    /// A 12 x 9 grid, 0.1 m apart from (0, 0), with a field linear in x and y.
    fn linear_field() -> SampledField {
        let grid = ShipGrid {
            x0: 0.0,
            y0: 0.0,
            step: 0.1,
            nx: 12,
            ny: 9,
        };
        let velocity = (0..grid.len())
            .map(|k| {
                let (x, y) = grid.node(k);
                Some(Vector3::new(1.0 + 0.5 * x - 0.2 * y, 0.3 * y, -0.1 * x))
            })
            .collect();
        let surface_z = (0..grid.len())
            .map(|k| {
                let (x, y) = grid.node(k);
                Some(0.02 * x - 0.01 * y)
            })
            .collect();
        SampledField {
            grid,
            velocity,
            surface_z,
            mirrored: false,
        }
    }

    #[test]
    fn a_gap_in_a_linear_field_is_filled_with_the_field() {
        let exact = linear_field();
        let mut f = exact.clone();
        // A 3 x 4 gap in the middle, a "hull" of 2 x 2 nodes beside it, and a gap that
        // reaches the border.
        let gap: Vec<usize> = (3..6)
            .flat_map(|i| (2..6).map(move |j| j * 12 + i))
            .collect();
        let hull = [(7, 3), (8, 3), (7, 4), (8, 4)].map(|(i, j)| j * 12 + i);
        let at_border = [0, 1, 12];
        for &k in gap.iter().chain(&hull).chain(&at_border) {
            f.velocity[k] = None;
            f.surface_z[k] = None;
        }
        let in_hull = |x: Real, y: Real| (0.65..0.85).contains(&x) && (0.25..0.45).contains(&y);
        assert_eq!(f.fill_water_gaps(in_hull), gap.len());
        for &k in &gap {
            let (v, z) = (f.velocity[k].unwrap(), f.surface_z[k].unwrap());
            let (ve, ze) = (exact.velocity[k].unwrap(), exact.surface_z[k].unwrap());
            assert!((v - ve).norm() < 1e-9, "node {k}: {v:?} against {ve:?}");
            assert!((z - ze).abs() < 1e-9, "node {k}: {z} against {ze}");
        }
        for &k in hull.iter().chain(&at_border) {
            assert!(
                f.velocity[k].is_none() && f.surface_z[k].is_none(),
                "node {k}"
            );
        }
        // Nothing more to fill.
        assert_eq!(f.fill_water_gaps(in_hull), 0);
    }

    #[test]
    fn a_half_field_fills_its_centreline_gap_as_the_whole_field_does() {
        // A symmetric grid (a row on y = 0) with a field even in y (v_y odd), and a gap on
        // the centreline: the whole field, as a recording stores it, and its y >= 0 half, as
        // the live coupled mode samples it, fill the gap alike.
        let grid = ShipGrid::symmetric(0.0, 1.1, 0.4, 0.1);
        let (velocity, surface_z) = (0..grid.len())
            .map(|k| {
                let (x, y) = grid.node(k);
                let v = Vector3::new(1.0 + 0.5 * x - 0.4 * y * y, 0.3 * y, -0.1 * x);
                (Some(v), Some(0.02 * x - 0.05 * y * y))
            })
            .unzip();
        let mut whole = SampledField {
            grid,
            velocity,
            surface_z,
            mirrored: true,
        };
        let centre = grid.ny / 2;
        assert_eq!(grid.node(centre * grid.nx).1, 0.0);
        let gap: Vec<usize> = (4..8)
            .flat_map(|i| (centre - 1..=centre + 1).map(move |j| j * grid.nx + i))
            .collect();
        for &k in &gap {
            whole.velocity[k] = None;
            whole.surface_z[k] = None;
        }
        let mut half = whole.clone();
        for k in 0..grid.len() {
            if grid.node(k).1 < 0.0 {
                half.velocity[k] = None;
                half.surface_z[k] = None;
            }
        }
        let mut unmirrored = half.clone();
        unmirrored.mirrored = false;
        assert_eq!(
            unmirrored.fill_water_gaps(|_, _| false),
            0,
            "the gap reaches y < 0"
        );
        assert_eq!(whole.fill_water_gaps(|_, _| false), gap.len());
        assert_eq!(half.fill_water_gaps(|_, _| false), gap.len());
        for x in [0.4, 0.45, 0.5, 0.6, 0.7] {
            for y in [-0.1, -0.05, 0.0, 0.05, 0.1] {
                let (a, b) = (whole.at(x, y).unwrap(), half.at(x, y).unwrap());
                assert!(
                    (a.velocity - b.velocity).norm() < 1e-9,
                    "({x}, {y}): {:?} against {:?}",
                    a.velocity,
                    b.velocity
                );
                assert!((a.surface_z - b.surface_z).abs() < 1e-9);
            }
        }
        // On the centreline the filled water crosses, it does not flow across.
        let k = centre * grid.nx + 5;
        assert!(half.velocity[k].unwrap().y.abs() < 1e-9);
    }

    #[test]
    fn a_filled_value_stays_within_the_samples_around_it() {
        // A bump: one node high, its ring sampled, the node itself missing.
        let mut f = linear_field();
        for k in 0..f.grid.len() {
            f.surface_z[k] = Some(0.0);
        }
        let centre = 4 * 12 + 5;
        f.surface_z[centre + 1] = Some(0.05);
        f.velocity[centre] = None;
        f.surface_z[centre] = None;
        assert_eq!(f.fill_water_gaps(|_, _| false), 1);
        assert!((f.surface_z[centre].unwrap() - 0.0125).abs() < 1e-12);
    }
}
