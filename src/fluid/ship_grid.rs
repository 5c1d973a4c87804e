//! A horizontal grid in the ship's frame (x from the AP, y to port) and bilinear
//! interpolation on it: the tabulated potential flow, the flow sampled by OpenFOAM and its
//! recording all live on one.

use std::ops::{Add, Mul};

use serde::{Deserialize, Serialize};

use crate::math::Real;

/// A regular grid of `nx` x `ny` nodes, `step` apart, from (`x0`, `y0`); nodes row-major in x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShipGrid {
    /// x of the first node, m.
    pub x0: Real,
    /// y of the first node, m.
    pub y0: Real,
    /// Node spacing, m.
    pub step: Real,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
}

impl ShipGrid {
    /// The grid of spacing `step` from (`x0`, `y0`) that reaches at least (`x1`, `y1`).
    pub fn covering(x0: Real, x1: Real, y0: Real, y1: Real, step: Real) -> Self {
        ShipGrid {
            x0,
            y0,
            step,
            nx: ((x1 - x0) / step).ceil() as usize + 1,
            ny: ((y1 - y0) / step).ceil() as usize + 1,
        }
    }

    /// The grid of spacing `step` over x in [`x0`, at least `x1`] and |y| <= at least
    /// `half_width`, with a row on the centreline y = 0 exactly (the symmetry plane of a
    /// half-mesh CFD case: the mirrored flow needs its values there).
    pub fn symmetric(x0: Real, x1: Real, half_width: Real, step: Real) -> Self {
        let rows = (half_width / step).ceil() as usize;
        ShipGrid {
            x0,
            // Node `rows` is y0 + rows * step = 0 exactly: the same product, negated.
            y0: -(rows as Real * step),
            step,
            nx: ((x1 - x0) / step).ceil() as usize + 1,
            ny: 2 * rows + 1,
        }
    }

    /// Nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (x, y) of node `k`.
    pub fn node(&self, k: usize) -> (Real, Real) {
        let (i, j) = (k % self.nx, k / self.nx);
        (
            self.x0 + i as Real * self.step,
            self.y0 + j as Real * self.step,
        )
    }

    /// The four nodes around (x, y) with their bilinear weights, or `None` outside the grid.
    pub fn corners(&self, x: Real, y: Real) -> Option<[(usize, Real); 4]> {
        let (u, v) = ((x - self.x0) / self.step, (y - self.y0) / self.step);
        if u < 0.0
            || v < 0.0
            || u >= (self.nx.max(1) - 1) as Real
            || v >= (self.ny.max(1) - 1) as Real
        {
            return None;
        }
        let (i, j) = (u as usize, v as usize);
        let (fu, fv) = (u - i as Real, v - j as Real);
        let k = j * self.nx + i;
        Some([
            (k, (1.0 - fu) * (1.0 - fv)),
            (k + 1, fu * (1.0 - fv)),
            (k + self.nx, (1.0 - fu) * fv),
            (k + self.nx + 1, fu * fv),
        ])
    }

    /// `values` (one per node) interpolated at (x, y), or `None` outside the grid.
    pub fn interpolate<T>(&self, values: &[T], x: Real, y: Real) -> Option<T>
    where
        T: Copy + Mul<Real, Output = T> + Add<Output = T>,
    {
        let [a, b, c, d] = self.corners(x, y)?;
        Some(values[a.0] * a.1 + values[b.0] * b.1 + values[c.0] * c.1 + values[d.0] * d.1)
    }

    /// `values` interpolated at (x, y) over the corners that hold one, their bilinear
    /// weights renormalised to sum to 1; `None` outside the grid or where no corner holds a
    /// value.
    pub fn interpolate_known<T>(&self, values: &[Option<T>], x: Real, y: Real) -> Option<T>
    where
        T: Copy + Mul<Real, Output = T> + Add<Output = T>,
    {
        let mut sum: Option<T> = None;
        let mut weight = 0.0;
        for (k, w) in self.corners(x, y)? {
            if let Some(value) = values[k] {
                sum = Some(match sum {
                    Some(s) => s + value * w,
                    None => value * w,
                });
                weight += w;
            }
        }
        // A point on a node with no value, and its neighbours' weights all zero, has no
        // interpolant either.
        if weight <= 0.0 {
            return None;
        }
        sum.map(|s| s * (1.0 / weight))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_exact_for_a_bilinear_field_and_none_outside() {
        let g = ShipGrid::covering(-1.0, 2.0, -0.5, 0.5, 0.25);
        assert_eq!((g.nx, g.ny), (13, 5));
        let f = |x: Real, y: Real| 1.0 + 2.0 * x - 3.0 * y + 0.5 * x * y;
        let values: Vec<Real> = (0..g.len())
            .map(|k| {
                let (x, y) = g.node(k);
                f(x, y)
            })
            .collect();
        for (x, y) in [(0.1, 0.2), (-0.99, -0.49), (1.7, 0.3)] {
            let v = g.interpolate(&values, x, y).unwrap();
            assert!((v - f(x, y)).abs() < 1e-12, "{x} {y}: {v}");
        }
        assert_eq!(g.interpolate(&values, 2.0, 0.0), None);
        assert_eq!(g.interpolate(&values, 0.0, -0.6), None);
    }

    #[test]
    fn interpolation_over_known_nodes_renormalises_their_weights() {
        let g = ShipGrid::covering(0.0, 1.0, 0.0, 1.0, 1.0);
        // Nodes (0,0), (1,0), (0,1), (1,1); the last has no value.
        let values = [Some(1.0), Some(2.0), Some(3.0), None];
        let all = [Some(1.0), Some(2.0), Some(3.0), Some(4.0)];
        let full: Vec<Real> = all.iter().map(|v| v.unwrap()).collect();
        assert_eq!(
            g.interpolate_known(&all, 0.3, 0.6),
            g.interpolate(&full, 0.3, 0.6)
        );
        // Weights 0.28, 0.12, 0.42 over the known corners, renormalised by 0.82.
        let v = g.interpolate_known(&values, 0.3, 0.6).unwrap();
        let expected = (0.28 * 1.0 + 0.12 * 2.0 + 0.42 * 3.0) / 0.82;
        assert!((v - expected).abs() < 1e-12, "{v} vs {expected}");
        // On the unknown node itself the other weights are all zero: no value.
        assert_eq!(
            g.interpolate_known(&[None, Some(1.0), None, None], 0.0, 0.0),
            None
        );
        assert_eq!(g.interpolate_known(&values, 1.5, 0.5), None);
    }
}
