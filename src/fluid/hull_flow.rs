//! The potential flow around a hull sailing at constant speed along +x, as a [`FlowField`]:
//! the panel solution for unit speed, scaled by the speed, tabulated once on a horizontal grid
//! in the ship's frame at the depth of the floes' centres and interpolated bilinearly. Outside
//! the grid the disturbance is taken as zero (the grid reaches `margin_m` around the hull,
//! where a full form's disturbance has fallen to a few per cent of the speed).
//!
//! The water's acceleration is tabulated beside it. The flow is steady in the ship's frame,
//! u(x, y, t) = U f(x - X(t), y) with X' = U, so in the tank frame
//! Du/Dt = du/dt + (u . grad) u = U^2 ((f_x - 1) df/dxi + f_y df/dy): the table holds the
//! bracket per unit speed squared, from differences of the tabulated velocities between
//! neighbouring nodes in water, central where both hold water and one-sided beside the hull
//! (the rigid lid carries no surface slope: the double-body pressure gradient is all in this
//! acceleration). Nodes inside the hull's section at the table's depth hold nothing. Within a
//! few centimetres of the stem the acceleration changes by metres per second squared a
//! centimetre, finer than the table resolves; there it is the table's smoothed value.

use std::sync::Arc;

use rayon::prelude::*;

use super::panel::PanelSolution;
use super::ship_grid::ShipGrid;
use super::{FlowField, FluidSample, WAKE_FRACTION_OF_SHIP_SPEED};
use crate::math::{Real, Vector3};

/// The tabulated flow around a hull moving at `speed_mps` along +x.
pub struct HullFlow {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// x of the hull frame's origin (the AP) at t = 0 in the tank frame, m.
    pub start_x_m: Real,
    /// The flow per unit speed.
    pub table: Arc<UnitFlowTable>,
}

/// The induced velocity per unit ship speed on a horizontal grid in the hull's frame (the same
/// for every speed: the double-body flow scales with it). Nodes inside the hull hold no value:
/// a source panel solution has a velocity there, but not the water's, and interpolating it
/// into the nodes outside would put it on the floes beside the hull.
pub struct UnitFlowTable {
    /// Depth of the tabulated points below the calm surface, m.
    pub depth_m: Real,
    grid: ShipGrid,
    /// Induced velocity per unit speed at the grid points (row-major in x); `None` inside the
    /// hull.
    values: Vec<Option<Vector3>>,
    /// The water's horizontal acceleration per unit speed squared at the grid points, 1/m;
    /// `None` inside the hull and where no derivative can be formed from the water's nodes.
    accelerations: Vec<Option<Vector3>>,
}

/// The derivative of `f` at node `k` along a row or column, from its neighbours `before` and
/// `after` (`None` past the grid's edge) that hold water: central where both do, one-sided
/// from `k` where one does, `None` where neither does. `step` is the node spacing, m.
fn derivative(
    f: &[Option<Vector3>],
    k: usize,
    before: Option<usize>,
    after: Option<usize>,
    step: Real,
) -> Option<Vector3> {
    let at = |n: Option<usize>| n.and_then(|n| f[n]);
    match (at(before), f[k], at(after)) {
        (Some(lo), _, Some(hi)) => Some((hi - lo) / (2.0 * step)),
        (Some(lo), Some(here), None) => Some((here - lo) / step),
        (None, Some(here), Some(hi)) => Some((hi - here) / step),
        _ => None,
    }
}

/// The water's acceleration per unit speed squared at the nodes of `grid`, from the unit
/// velocities `f` there (`None` inside the hull): (f_x - 1) df/dxi + f_y df/dy by differences
/// between the neighbouring nodes in water, horizontal.
fn unit_accelerations(grid: &ShipGrid, f: &[Option<Vector3>]) -> Vec<Option<Vector3>> {
    let (nx, ny) = (grid.nx, grid.ny);
    (0..grid.len())
        .map(|k| {
            let here = f[k]?;
            let (i, j) = (k % nx, k / nx);
            let (left, right) = ((i > 0).then(|| k - 1), (i + 1 < nx).then(|| k + 1));
            let (below, above) = ((j > 0).then(|| k - nx), (j + 1 < ny).then(|| k + nx));
            let d_dx = derivative(f, k, left, right, grid.step)?;
            let d_dy = derivative(f, k, below, above, grid.step)?;
            let mut a = d_dx * (here.x - 1.0) + d_dy * here.y;
            a.z = 0.0;
            Some(a)
        })
        .collect()
}

impl HullFlow {
    /// Tabulates `solution` (see [`UnitFlowTable::new`]) for a hull at `speed_mps` whose
    /// frame origin starts at x = `start_x_m`.
    pub fn new(
        solution: &PanelSolution,
        speed_mps: Real,
        start_x_m: Real,
        depth_m: Real,
        margin_m: Real,
        step_m: Real,
    ) -> Self {
        let table = UnitFlowTable::new(solution, depth_m, margin_m, step_m);
        HullFlow::with_table(Arc::new(table), speed_mps, start_x_m)
    }

    /// The flow of an already tabulated hull at `speed_mps`.
    pub fn with_table(table: Arc<UnitFlowTable>, speed_mps: Real, start_x_m: Real) -> Self {
        HullFlow {
            speed_mps,
            start_x_m,
            table,
        }
    }

    /// Induced velocity per unit speed at (x, y) of the hull frame, interpolated.
    pub fn unit_velocity(&self, x: Real, y: Real) -> Vector3 {
        self.table.unit_velocity(x, y)
    }

    /// x of the hull frame's origin at time `t`, m.
    pub fn hull_x(&self, t: Real) -> Real {
        self.start_x_m + self.speed_mps * t
    }
}

impl UnitFlowTable {
    /// Tabulates `solution` (hull frame: x from the AP, calm surface at z = 0) on a grid of
    /// spacing `step_m` covering x in [x_min - margin, x_max + margin] and |y| <= y_max +
    /// margin, at depth `depth_m` below the surface.
    pub fn new(solution: &PanelSolution, depth_m: Real, margin_m: Real, step_m: Real) -> Self {
        let (mut xmin, mut xmax, mut ymax) = (Real::INFINITY, Real::NEG_INFINITY, 0.0 as Real);
        for p in &solution.panels {
            for c in &p.corners {
                xmin = xmin.min(c.x);
                xmax = xmax.max(c.x);
                ymax = ymax.max(c.y.abs());
            }
        }
        let (x0, y0) = (xmin - margin_m, -(ymax + margin_m));
        let grid = ShipGrid::covering(x0, xmax + margin_m, y0, -y0, step_m);
        let z = -depth_m;
        let values: Vec<Option<Vector3>> = (0..grid.len())
            .into_par_iter()
            .map(|k| {
                let (x, y) = grid.node(k);
                solution.velocity_in_fluid(&Vector3::new(x, y, z))
            })
            .collect();
        let accelerations = unit_accelerations(&grid, &values);
        UnitFlowTable {
            depth_m,
            grid,
            values,
            accelerations,
        }
    }

    /// Induced velocity per unit speed at (x, y) of the hull frame, interpolated from the
    /// nodes in water around it; zero (water at rest) outside the grid and where every node
    /// around it lies inside the hull (a floe pushed under the bottom).
    pub fn unit_velocity(&self, x: Real, y: Real) -> Vector3 {
        self.grid
            .interpolate_known(&self.values, x, y)
            .unwrap_or_else(Vector3::zeros)
    }

    /// The water's horizontal acceleration per unit speed squared at (x, y) of the hull
    /// frame, interpolated like the velocity, 1/m.
    pub fn unit_acceleration(&self, x: Real, y: Real) -> Vector3 {
        self.grid
            .interpolate_known(&self.accelerations, x, y)
            .unwrap_or_else(Vector3::zeros)
    }
}

impl FlowField for HullFlow {
    fn sample(&self, p: &Vector3, t: Real) -> FluidSample {
        FluidSample {
            velocity: self.unit_velocity(p.x - self.hull_x(t), p.y) * self.speed_mps,
            surface_z: 0.0,
        }
    }

    fn water_acceleration(&self, p: &Vector3, t: Real) -> Vector3 {
        self.table.unit_acceleration(p.x - self.hull_x(t), p.y) * (self.speed_mps * self.speed_mps)
    }

    /// Wakes floes where the flow moves faster than [`WAKE_FRACTION_OF_SHIP_SPEED`] of the
    /// ship speed (the unit flow is the flow at 1 m/s).
    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.unit_velocity(p.x - self.hull_x(t), p.y).norm() > WAKE_FRACTION_OF_SHIP_SPEED
    }
}
