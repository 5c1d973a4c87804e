//! What the CFD is asked to sample each step, and how its answer becomes the flow the floes
//! feel (`coupling/PROTOCOL.md`, "step").
//!
//! - **The grid** lies in the ship's frame around the hull's waterline, [`ShipGrid::symmetric`]:
//!   it has a row on the centreline y = 0. On a half mesh (symmetry plane y = 0) only the rows
//!   y >= 0 are asked for and the port side is their mirror; the centreline row's v_y is set
//!   to 0, as the symmetry plane imposes, so the mirrored flow is continuous across y = 0.
//! - **The depth.** A floe floats with the surface: each node's point is placed
//!   `below_surface_m` (the floes' floating centre) below the free surface the CFD reported at
//!   that node on the step before (the calm level before the first), so the water sampled is
//!   the water at the floes' depth in a wave crest or trough alike. VOF smears the surface
//!   over a cell or two: where alpha.water at the point is below [`MIN_WATER_ALPHA`] the
//!   sample is not used and the node's point goes one surface-probe spacing deeper from then
//!   on, until it is in water (at most to the bottom of the surface probes).
//! - **The surface must be found.** The CFD reports the surface at the top of its probes when
//!   every probe it found was water, and at the bottom when every one was air
//!   (`coupling/PROTOCOL.md`): that is a bound, not a height. Beside the hull it is what a
//!   column whose upper probes fall inside the hull's flare gives (water up to the hull, no
//!   crossing), and a bound read as a height puts a wall of water beside a trough, a slope of
//!   1-1.5 that pushes the floes through the pressure-gradient and added-mass forces. Such a
//!   node is counted (`unbracketed`) and its sample not used; it keeps its last usable one.
//! - **A node's sample** is used when its velocity and surface height are finite and the
//!   point is in water; a node without a usable sample this step keeps its last usable one
//!   (the flow is steady in the ship's frame once the start is over), and has none before
//!   its first.
//! - **The guard.** A step on which fewer than `min_fraction` of the nodes asked came back
//!   with a velocity and a surface height is a failure of the CFD side (`alpha.water` not
//!   written, the grid outside the mesh, a wrong field name): [`SampleLayout::read`] says so,
//!   with the count of each cause, rather than let the floes feel still water.

use crate::coupling::protocol::NamedArray;
use crate::fluid::sampled::SampledField;
use crate::fluid::ship_grid::ShipGrid;
use crate::math::{Real, Vector2, Vector3};

/// A sample is the water's when alpha.water at its point is at least this.
pub const MIN_WATER_ALPHA: Real = 0.99;

/// The grid nodes the CFD is asked for and each node's sampling state (saved whole in a
/// coupled run's checkpoint).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleLayout {
    /// The grid in the ship's frame (x from the AP, y from the centreline).
    pub grid: ShipGrid,
    /// Whether only y >= 0 is asked for (half mesh) and y < 0 is its mirror.
    pub mirrored: bool,
    /// The floes' floating centre below the local surface, m.
    pub below_surface_m: Real,
    /// How much deeper a node's point goes after a sample out of the water, m.
    pub lower_step_m: Real,
    /// The deepest a point may go below the calm level (the lowest surface probe), m.
    pub deepest_z_m: Real,
    /// The highest surface probe, m: a surface reported there (or at the lowest) was not
    /// bracketed by the probes.
    pub highest_z_m: Real,
    /// Grid index of each node asked for, in the order of the points.
    asked: Vec<usize>,
    /// Per node asked: the surface height last reported, m.
    surface: Vec<Real>,
    /// Per node asked: how much deeper than `below_surface_m` its point is, m.
    extra: Vec<Real>,
    /// Per node asked: its last usable sample (velocity, surface height).
    held: Vec<Option<(Vector3, Real)>>,
    /// Per node asked: whether the last step read gave it a usable sample.
    fresh: Vec<bool>,
    /// Steps read.
    steps: usize,
}

/// What one step's samples were.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleCounts {
    /// Nodes asked for.
    pub asked: usize,
    /// Nodes in no calculated cell (inside the hull, outside the mesh): no velocity.
    pub no_velocity: usize,
    /// Nodes with a velocity but no surface height (no alpha field, no crossing found).
    pub no_surface: usize,
    /// Nodes whose surface the probes did not bracket (reported at the top or the bottom of
    /// the probes: all water or all air).
    #[serde(default)]
    pub unbracketed: usize,
    /// Nodes sampled whose point was not in water (alpha.water below [`MIN_WATER_ALPHA`]).
    pub not_water: usize,
    /// Nodes whose sample is used this step.
    pub used: usize,
    /// The deepest extra lowering of any node's point so far, m.
    pub max_extra_depth_m: Real,
}

impl SampleCounts {
    /// Nodes that came back with a velocity and a surface height the probes bracketed.
    pub fn sampled(&self) -> usize {
        self.asked - self.no_velocity - self.no_surface - self.unbracketed
    }
}

impl SampleLayout {
    /// The nodes of `grid` to ask for: all, or those with y >= 0 when `mirrored`.
    pub fn new(
        grid: ShipGrid,
        mirrored: bool,
        below_surface_m: Real,
        lower_step_m: Real,
        (deepest_z_m, highest_z_m): (Real, Real),
    ) -> Self {
        let asked: Vec<usize> = (0..grid.len())
            .filter(|&k| !mirrored || grid.node(k).1 >= 0.0)
            .collect();
        let n = asked.len();
        SampleLayout {
            grid,
            mirrored,
            below_surface_m,
            lower_step_m,
            deepest_z_m,
            highest_z_m,
            asked,
            surface: vec![0.0; n],
            extra: vec![0.0; n],
            held: vec![None; n],
            fresh: vec![false; n],
            steps: 0,
        }
    }

    /// Steps after which every node could have been lowered to the deepest point: from then
    /// on, too few nodes holding a sample in water is a failure too (an `alpha` entry that
    /// names the wrong phase gives surface heights, but never water).
    pub fn lowering_steps(&self) -> usize {
        ((self.below_surface_m + self.surface_room()) / self.lower_step_m).ceil() as usize + 1
    }

    /// Whether a reported surface height lies strictly inside the probes' range.
    fn bracketed(&self, z: Real) -> bool {
        let tol = 1e-9 * (self.highest_z_m - self.deepest_z_m).abs().max(1.0);
        z > self.deepest_z_m + tol && z < self.highest_z_m - tol
    }

    fn surface_room(&self) -> Real {
        -self.deepest_z_m
    }

    /// The deepest extra lowering of any node so far, m.
    pub fn max_extra_depth_m(&self) -> Real {
        self.extra.iter().copied().fold(0.0, Real::max)
    }

    /// Nodes asked for.
    pub fn len(&self) -> usize {
        self.asked.len()
    }

    /// Whether no node is asked for.
    pub fn is_empty(&self) -> bool {
        self.asked.is_empty()
    }

    /// The points to sample, the ship-frame origin at CFD (x, y) = `at`: each node's point
    /// `below_surface_m` (and its extra lowering) below the surface last reported there.
    pub fn points(&self, at: Vector2) -> Vec<[Real; 3]> {
        self.asked
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                let (x, y) = self.grid.node(k);
                [x + at.x, y + at.y, self.point_z(i)]
            })
            .collect()
    }

    fn point_z(&self, i: usize) -> Real {
        (self.surface[i] - self.below_surface_m - self.extra[i]).max(self.deepest_z_m)
    }

    /// `field` (the last [`Self::read`]'s) with only the nodes whose sample that step gave:
    /// what a recording averages (a node's held sample from before the recording's window is
    /// not the window's water).
    pub fn fresh_part(&self, field: &SampledField) -> SampledField {
        let mut fresh = field.clone();
        for (i, &k) in self.asked.iter().enumerate() {
            if !self.fresh[i] {
                fresh.velocity[k] = None;
                fresh.surface_z[k] = None;
            }
        }
        fresh
    }

    /// Reads the grid part of a step's samples (the first [`Self::len`] rows of each array,
    /// in the order of [`Self::points`]) into the field on the grid shifted by `shift` (where
    /// the nodes were, relative to the ship now), updating each node's state; or why the
    /// step cannot be used, when fewer than `min_fraction` of the nodes were sampled.
    pub fn read(
        &mut self,
        velocity: &NamedArray,
        surface: &NamedArray,
        alpha: &NamedArray,
        shift: Vector2,
        min_fraction: Real,
    ) -> Result<(SampledField, SampleCounts), String> {
        let mut grid = self.grid;
        grid.x0 += shift.x;
        grid.y0 += shift.y;
        let mut v = vec![None; grid.len()];
        let mut z = vec![None; grid.len()];
        let mut counts = SampleCounts {
            asked: self.len(),
            ..SampleCounts::default()
        };
        for (i, &k) in self.asked.iter().enumerate() {
            let mut vk = Vector3::new(
                velocity.data[3 * i],
                velocity.data[3 * i + 1],
                velocity.data[3 * i + 2],
            );
            let (zk, ak) = (surface.data[i], alpha.data[i]);
            self.fresh[i] = false;
            if !vk.iter().all(|x| x.is_finite()) {
                counts.no_velocity += 1;
            } else if !zk.is_finite() {
                counts.no_surface += 1;
            } else if !self.bracketed(zk) {
                counts.unbracketed += 1;
            } else {
                self.surface[i] = zk;
                // (NaN alpha is not water either.)
                if ak >= MIN_WATER_ALPHA {
                    if self.mirrored && self.grid.node(k).1 == 0.0 {
                        vk.y = 0.0;
                    }
                    self.held[i] = Some((vk, zk));
                    self.fresh[i] = true;
                    counts.used += 1;
                } else {
                    counts.not_water += 1;
                    let room = (self.surface[i] - self.below_surface_m - self.deepest_z_m).max(0.0);
                    self.extra[i] = (self.extra[i] + self.lower_step_m).min(room);
                }
            }
            if let Some((vh, zh)) = self.held[i] {
                v[k] = Some(vh);
                z[k] = Some(zh);
            }
            counts.max_extra_depth_m = counts.max_extra_depth_m.max(self.extra[i]);
        }
        self.steps += 1;
        let sampled = counts.sampled();
        let holding = self.held.iter().filter(|h| h.is_some()).count();
        let enough = |n: usize| (n as Real) >= min_fraction * counts.asked as Real;
        if !enough(sampled) || (self.steps > self.lowering_steps() && !enough(holding)) {
            return Err(format!(
                "{sampled} of the {} sample points came back with a velocity and a surface \
                 height ({:.1} %) and {holding} hold a sample in water, fewer than \
                 flow.min_sampled_fraction = {min_fraction}: {} had no velocity (in no \
                 calculated cell: outside the mesh or inside the hull), {} a velocity but no \
                 surface height (is `alpha.water` written, and named in the function \
                 object's `alpha` entry?), {} a surface outside the probes (all water or all \
                 air between z = {} and {} m: is flow.surface_range_m too small?), {} were \
                 not in water (alpha < {MIN_WATER_ALPHA})",
                counts.asked,
                100.0 * sampled as Real / counts.asked.max(1) as Real,
                counts.no_velocity,
                counts.no_surface,
                counts.unbracketed,
                self.deepest_z_m,
                self.highest_z_m,
                counts.not_water
            ));
        }
        Ok((
            SampledField {
                grid,
                velocity: v,
                surface_z: z,
                mirrored: self.mirrored,
            },
            counts,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::FlowField;
    use crate::fluid::sampled::{FlowRecorder, RecordedHull};

    /// quick's defaults: the hull 0..5 m long and 0.72 m wide, margin 1.5 m, spacing 0.1 m.
    fn quick_grid() -> ShipGrid {
        ShipGrid::symmetric(-1.5, 6.5, 0.36 + 1.5, 0.1)
    }

    /// A half-mesh flow with v_y odd in y, as the symmetry plane makes it, sampled at every
    /// node asked for, all in water.
    fn answer(layout: &SampleLayout) -> (NamedArray, NamedArray, NamedArray) {
        let pts = layout.points(Vector2::zeros());
        let v: Vec<[Real; 3]> = pts
            .iter()
            .map(|p| [0.1 * p[0], 0.3 * p[1] + 1e-3 * p[0], 0.0])
            .collect();
        let z: Vec<Real> = pts.iter().map(|p| 0.002 * p[1] + 0.001 * p[0]).collect();
        let n = z.len();
        (
            NamedArray::vectors("velocity", &v),
            NamedArray::scalars("surface_z", z),
            NamedArray::scalars("alpha", vec![1.0; n]),
        )
    }

    #[test]
    fn the_grid_has_a_row_on_the_centreline_and_the_mirrored_flow_is_continuous_there() {
        let grid = quick_grid();
        let centre = (0..grid.len()).filter(|&k| grid.node(k).1 == 0.0).count();
        assert_eq!(centre, grid.nx, "a whole row at y = 0 exactly");
        let mut layout = SampleLayout::new(grid, true, 0.0083, 0.01, (-0.1, 0.1));
        let (v, z, a) = answer(&layout);
        let (field, counts) = layout
            .read(&v, &z, &a, Vector2::zeros(), 0.5)
            .expect("every node sampled");
        assert_eq!(counts.used, counts.asked);
        // Continuous across y = 0 (the mock's v_y at the centre, 1e-3 x, is the CFD's
        // round-off there: the symmetry plane imposes 0).
        for x in [0.55, 2.0, 4.93] {
            let (a, b) = (field.at(x, 1e-9).unwrap(), field.at(x, -1e-9).unwrap());
            assert!(
                (a.velocity - b.velocity).norm() < 1e-9,
                "x = {x}: {a:?} {b:?}"
            );
            let (a, b) = (field.at(x, 0.02).unwrap(), field.at(x, -0.02).unwrap());
            assert_eq!(a.velocity.x, b.velocity.x);
            assert_eq!(a.velocity.y, -b.velocity.y);
            // Between the centreline row (v_y = 0) and the next (0.03 + 1e-3 x).
            let expected = 0.2 * (0.03 + 1e-3 * x);
            assert!((a.velocity.y - expected).abs() < 1e-12, "{a:?}");
        }
        // The recording replays what the live field holds, off the centreline and on it.
        let mut rec = FlowRecorder::new(grid);
        rec.add(&field, 3.0);
        let replay = rec
            .recording(
                "test",
                1.0,
                0.0083,
                true,
                RecordedHull {
                    lpp_m: 4.82,
                    beam_m: 0.72,
                    draft_m: 0.28,
                    length_m: 5.0,
                    volume_m3: 0.83,
                },
            )
            .replay(Vector2::zeros());
        for (x, y) in [(2.0, 0.01), (2.0, -0.01), (3.33, 0.0), (1.05, -0.27)] {
            let live = field.at(x, y).unwrap();
            let played = replay.sample(&Vector3::new(x, y, 0.0), 0.0);
            assert!((live.velocity - played.velocity).norm() < 1e-12, "{x} {y}");
            assert!((live.surface_z - played.surface_z).abs() < 1e-12, "{x} {y}");
        }
    }

    /// A 3 x 3 grid 0.1 m apart, floes 8 mm deep, probes from -0.05 to 0.05 m 1 cm apart, and
    /// its nodes' velocity: 0.5 m/s along x at each.
    fn nine_nodes() -> (SampleLayout, NamedArray) {
        let grid = ShipGrid::symmetric(0.0, 0.2, 0.1, 0.1);
        let layout = SampleLayout::new(grid, false, 0.008, 0.01, (-0.05, 0.05));
        let v = NamedArray::vectors("velocity", &vec![[0.5, 0.0, 0.0]; layout.len()]);
        (layout, v)
    }

    #[test]
    fn points_follow_the_surface_and_go_deeper_where_the_water_is_mixed() {
        let (mut layout, v) = nine_nodes();
        let n = layout.len();
        assert_eq!(n, 9);
        // Before any step: the floes' depth below the calm level.
        assert!(
            layout
                .points(Vector2::zeros())
                .iter()
                .all(|p| p[2] == -0.008)
        );
        let z = NamedArray::scalars("surface_z", (0..n).map(|i| 0.001 * i as Real).collect());
        // Node 4 is in a mixed cell.
        let mut alpha = vec![1.0; n];
        alpha[4] = 0.7;
        let a = NamedArray::scalars("alpha", alpha);
        let (field, counts) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!((counts.used, counts.not_water), (8, 1));
        assert_eq!(field.velocity[4], None, "no usable sample yet");
        let p = layout.points(Vector2::zeros());
        for (i, q) in p.iter().enumerate() {
            let lowered = if i == 4 { 0.01 } else { 0.0 };
            let expected = 0.001 * i as Real - 0.008 - lowered;
            assert!((q[2] - expected).abs() < 1e-15, "node {i}: {q:?}");
        }
        // In water next step: used, and kept when a later step is mixed again.
        let a = NamedArray::scalars("alpha", vec![1.0; n]);
        let (field, _) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!(field.velocity[4], Some(Vector3::new(0.5, 0.0, 0.0)));
        let a = NamedArray::scalars("alpha", vec![0.2; n]);
        let (field, counts) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!(counts.used, 0);
        assert_eq!(field.velocity[4], Some(Vector3::new(0.5, 0.0, 0.0)));
        // Never below the deepest probe.
        for _ in 0..20 {
            layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        }
        assert!(
            layout
                .points(Vector2::zeros())
                .iter()
                .all(|p| p[2] >= -0.05)
        );
    }

    #[test]
    fn samples_that_are_never_in_water_stop_the_run_once_every_point_could_be_lowered() {
        let (mut layout, v) = nine_nodes();
        let n = layout.len();
        let z = NamedArray::scalars("surface_z", vec![0.0; n]);
        // The wrong phase: a surface, but alpha 0 everywhere.
        let a = NamedArray::scalars("alpha", vec![0.0; n]);
        let steps = layout.lowering_steps();
        assert_eq!(steps, 7, "(0.008 + 0.05) / 0.01, rounded up, + 1");
        for _ in 0..steps {
            layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        }
        let why = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap_err();
        assert!(why.contains("0 hold a sample in water"), "{why}");
        assert!(why.contains("9 were not in water"), "{why}");
    }

    #[test]
    fn a_step_without_surface_heights_is_refused_with_its_cause() {
        let (mut layout, v) = nine_nodes();
        let n = layout.len();
        let z = NamedArray::scalars("surface_z", vec![Real::NAN; n]);
        let a = NamedArray::scalars("alpha", vec![Real::NAN; n]);
        let why = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap_err();
        assert!(
            why.contains("0 of the 9") && why.contains("alpha.water"),
            "{why}"
        );
        assert!(why.contains("9 a velocity but no surface height"), "{why}");
    }

    #[test]
    fn a_surface_at_the_end_of_the_probes_is_a_bound_and_its_sample_is_not_used() {
        // Node 4 beside the hull: its upper probes inside the hull, every probe found is
        // water, and the CFD reports the top of the probes (`coupling/PROTOCOL.md`).
        let (mut layout, v) = nine_nodes();
        let n = layout.len();
        let a = NamedArray::scalars("alpha", vec![1.0; n]);
        let mut heights = vec![0.004; n];
        heights[4] = 0.05;
        heights[7] = -0.05;
        let z = NamedArray::scalars("surface_z", heights.clone());
        let (field, counts) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!(
            (counts.used, counts.unbracketed, counts.sampled()),
            (7, 2, 7)
        );
        assert_eq!(field.surface_z[4], None, "a bound is not a surface height");
        assert_eq!(field.surface_z[7], None);
        // Its point stays where it was (the calm level's floes' depth).
        assert_eq!(layout.points(Vector2::zeros())[4][2], -0.008);
        // A later step that finds the crossing is used, and a bound after it does not
        // replace it.
        heights[4] = 0.03;
        let z = NamedArray::scalars("surface_z", heights.clone());
        let (field, _) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!(field.surface_z[4], Some(0.03));
        heights[4] = 0.05;
        let z = NamedArray::scalars("surface_z", heights);
        let (field, _) = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap();
        assert_eq!(field.surface_z[4], Some(0.03));
        // The held sample is the floes', not a recording's: this step's samples are the others.
        let fresh = layout.fresh_part(&field);
        assert_eq!(fresh.surface_z[4], None);
        assert_eq!(fresh.surface_z[3], Some(0.004));
        // Every node at a bound: refused, naming the probes' range.
        let z = NamedArray::scalars("surface_z", vec![0.05; n]);
        let why = layout.read(&v, &z, &a, Vector2::zeros(), 0.5).unwrap_err();
        assert!(
            why.contains("9 a surface outside the probes") && why.contains("surface_range_m"),
            "{why}"
        );
    }
}
