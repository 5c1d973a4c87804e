//! Where the CFD is asked to sample: the grid round the hull (its nodes' layout and state
//! in `run::cfd_samples`), placed where the ship will be after the next step, then the
//! probes.

use super::CoupledSpeed;
use crate::coupling::protocol::NamedArray;
use crate::fluid::ship_grid::ShipGrid;
use crate::hull::ShipHull;
use crate::math::{Real, Vector2};
use crate::run::cfd_samples::SampleLayout;
use crate::scene::OpenfoamFlow;

/// The sample grid of the coupled settings `cfg` round `hull`: the hull's length and half
/// beam widened by the sample margin, at the sample spacing.
pub(super) fn sample_grid(cfg: &OpenfoamFlow, hull: &ShipHull) -> ShipGrid {
    let (lo, hi) = hull.mesh.bounds();
    let margin = cfg.sample_margin_m.get();
    ShipGrid::symmetric(
        lo.x - margin,
        hi.x + margin,
        0.5 * hull.beam_m + margin,
        cfg.sample_spacing_m.get(),
    )
}

/// The sample layout of the coupled settings `cfg` on `grid`: points `below_surface_m` below
/// the local surface, lowered by one surface-probe spacing at a time, never below the lowest
/// probe.
pub(super) fn sample_layout(
    cfg: &OpenfoamFlow,
    grid: ShipGrid,
    mirrored: bool,
    below_surface_m: Real,
) -> SampleLayout {
    let range = cfg.surface_range_m.get();
    let probe_spacing = 2.0 * range / (cfg.surface_probes.max(2) - 1) as Real;
    SampleLayout::new(
        grid,
        mirrored,
        below_surface_m,
        probe_spacing,
        (-range, range),
    )
}

impl CoupledSpeed {
    /// The ship frame's origin now, tank frame ([`crate::ship::ShipBody::frame_origin`]).
    pub(super) fn ship_origin(&self) -> Vector2 {
        self.runner.body().frame_origin(&self.runner.progress.ship)
    }

    /// The points of the next request: the grid where the ship will be after a step as long
    /// as the last, then the probes.
    pub(super) fn next_points(&mut self, dt_guess: Real) -> NamedArray {
        let s = &self.runner.progress.ship;
        let ahead = self.ship_origin() + Vector2::new(s.v.x, s.v.y) * dt_guess;
        let at = Vector2::new(ahead.x - self.frame.ap_x0_m, ahead.y);
        self.sent_origin = Some(at);
        let mut points = self.layout.points(at);
        points.extend(self.probes.iter().map(|p| [p.x, p.y, p.z]));
        NamedArray::vectors("points", &points)
    }
}
