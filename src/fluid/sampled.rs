//! Flow sampled by OpenFOAM on a grid in the ship's frame, as a [`FlowField`]: live (the
//! latest CFD step's samples, carried along with the ship until the next step) or recorded
//! (the samples of a coupled run averaged once the flow is steady, replayed by `packice run`
//! with `flow.model = "recorded"`). The coupling is one-way (paper §1.3), so the flow around
//! the ship at one speed is the same for every ice field: one recording serves them all.
//!
//! Nodes the CFD could not sample (inside the hull, outside the mesh) are missing: the
//! interpolation uses the corners that are present, with their weights renormalised, and the
//! water is still where none is. On a half-domain CFD mesh (symmetry plane y = 0) the grid
//! covers y >= 0 and the port side is its mirror image (v_y changes sign).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::ship_grid::ShipGrid;
use super::{FlowField, FluidSample, WAKE_FRACTION_OF_SHIP_SPEED};
use crate::hull::ShipHull;
use crate::math::{GRAVITY_MPS2, Real, Vector2, Vector3};
use crate::{Error, Result};

/// Values on the nodes of a ship-frame grid, some possibly missing.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledField {
    /// The grid (ship frame: x from the reference point, y from the centreline).
    pub grid: ShipGrid,
    /// Fluid velocity at each node (`None`: not sampled), m/s.
    pub velocity: Vec<Option<Vector3>>,
    /// Free-surface height at each node, m.
    pub surface_z: Vec<Option<Real>>,
    /// Whether the grid holds only y >= 0 and y < 0 is its mirror image.
    pub mirrored: bool,
}

impl SampledField {
    /// The water at (x, y) of the ship frame, if any node around it was sampled.
    pub fn at(&self, x: Real, y: Real) -> Option<FluidSample> {
        let (y, flip) = if self.mirrored && y < 0.0 {
            (-y, true)
        } else {
            (y, false)
        };
        let corners = self.grid.corners(x, y)?;
        let (mut v, mut z, mut w) = (Vector3::zeros(), 0.0, 0.0);
        for (k, weight) in corners {
            if let (Some(vk), Some(zk)) = (self.velocity[k], self.surface_z[k]) {
                v += vk * weight;
                z += zk * weight;
                w += weight;
            }
        }
        if w <= 0.0 {
            return None;
        }
        if w < 1.0 - 1e-12 {
            v /= w;
            z /= w;
        }
        if flip {
            v.y = -v.y;
        }
        Some(FluidSample {
            velocity: v,
            surface_z: z,
        })
    }

    /// The free surface's slope (d eta/dx, d eta/dy) at (x, y): the slope at each node
    /// (a central difference where both neighbours along an axis are in water, one-sided
    /// where one is, 0 where neither is) interpolated over the corners in water with their
    /// weights renormalised, as [`SampledField::at`] interpolates the heights. A planar
    /// surface's slope is exact everywhere, next to the hull too, where a cell has corners
    /// without water; differencing interpolated heights there would flatten it (a point on
    /// the hull's side has its height from the water corners only, so half the difference
    /// sees a flat surface). `(0, 0)` where no corner is in water.
    pub fn surface_slope(&self, x: Real, y: Real) -> Vector2 {
        let (y, flip) = if self.mirrored && y < 0.0 {
            (-y, true)
        } else {
            (y, false)
        };
        let Some(corners) = self.grid.corners(x, y) else {
            return Vector2::zeros();
        };
        let (mut slope, mut w) = (Vector2::zeros(), 0.0);
        for (k, weight) in corners {
            if let Some(s) = self.node_slope(k) {
                slope += s * weight;
                w += weight;
            }
        }
        if w <= 0.0 {
            return Vector2::zeros();
        }
        slope /= w;
        if flip {
            slope.y = -slope.y;
        }
        slope
    }

    /// The surface height at node (`i`, `j`) if it is in water (velocity and height both
    /// sampled); off the grid none, except that a mirrored field's row below y = 0 is the
    /// row at -y.
    fn node_height(&self, i: isize, j: isize) -> Option<Real> {
        let g = &self.grid;
        let mut j = j;
        if self.mirrored && g.y0 + j as Real * g.step < -1e-9 * g.step {
            j = ((-(g.y0 + j as Real * g.step) - g.y0) / g.step).round() as isize;
        }
        if i < 0 || j < 0 || i >= g.nx as isize || j >= g.ny as isize {
            return None;
        }
        let k = j as usize * g.nx + i as usize;
        self.velocity[k].and(self.surface_z[k])
    }

    /// The slope at node `k` from its neighbours in water, or `None` if `k` is not.
    fn node_slope(&self, k: usize) -> Option<Vector2> {
        let (i, j) = ((k % self.grid.nx) as isize, (k / self.grid.nx) as isize);
        let here = self.node_height(i, j)?;
        let h = self.grid.step;
        let along = |before: Option<Real>, after: Option<Real>| match (before, after) {
            (Some(a), Some(b)) => (b - a) / (2.0 * h),
            (None, Some(b)) => (b - here) / h,
            (Some(a), None) => (here - a) / h,
            (None, None) => 0.0,
        };
        Some(Vector2::new(
            along(self.node_height(i - 1, j), self.node_height(i + 1, j)),
            along(self.node_height(i, j - 1), self.node_height(i, j + 1)),
        ))
    }
}

/// A [`SampledField`] that moves with the ship: its frame's origin is at tank (`x`, `y`) =
/// `origin` at time `t0` and moves at `velocity`.
#[derive(Clone, Debug, PartialEq)]
pub struct ShipFrameFlow {
    /// The samples.
    pub field: SampledField,
    /// Tank position of the frame's origin at `t0`, m.
    pub origin: Vector2,
    /// Time of `origin`, s.
    pub t0: Real,
    /// Horizontal velocity of the frame, m/s.
    pub velocity: Vector2,
    /// Floes are woken where the fluid moves faster than this, m/s.
    pub wake_speed_mps: Real,
}

impl ShipFrameFlow {
    /// (x, y) in the ship frame of tank point `p` at time `t`.
    pub fn local(&self, p: &Vector3, t: Real) -> (Real, Real) {
        let o = self.origin + self.velocity * (t - self.t0);
        (p.x - o.x, p.y - o.y)
    }
}

impl FlowField for ShipFrameFlow {
    fn sample(&self, p: &Vector3, t: Real) -> FluidSample {
        let (x, y) = self.local(p, t);
        self.field.at(x, y).unwrap_or(FluidSample {
            velocity: Vector3::zeros(),
            surface_z: 0.0,
        })
    }

    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.sample(p, t).velocity.norm() > self.wake_speed_mps
    }

    /// -g grad eta: below the local free surface the pressure is hydrostatic at a floe's
    /// depth (kd << 1 for the ship's waves), so its horizontal gradient is the slope's.
    fn water_acceleration(&self, p: &Vector3, t: Real) -> Vector3 {
        let (x, y) = self.local(p, t);
        let s = self.field.surface_slope(x, y);
        Vector3::new(-GRAVITY_MPS2 * s.x, -GRAVITY_MPS2 * s.y, 0.0)
    }
}

/// The format name written into every recording.
pub const RECORDING_FORMAT: &str = "packice recorded flow";
/// Its version (2: the samples at a depth below the local surface, with the hull and frame).
pub const RECORDING_VERSION: u32 = 2;
/// The ship frame of a recording's grid, the contract between a coupled run and its replay:
/// the grid's origin is where [`Recording::replay`]'s `start` is put.
pub const SHIP_FRAME: &str = "x from the AP, y from the centreline, tank axes; ship at rest height";

/// The hull a flow was recorded around: a replay checks it against its own.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordedHull {
    /// Length between perpendiculars, m.
    pub lpp_m: Real,
    /// Beam, m.
    pub beam_m: Real,
    /// Design draft, m.
    pub draft_m: Real,
    /// Length of the mesh along x, m.
    pub length_m: Real,
    /// Volume of the closed mesh, m^3.
    pub volume_m3: Real,
}

impl RecordedHull {
    /// The particulars of `hull`.
    pub fn of(hull: &ShipHull) -> Self {
        let (lo, hi) = hull.mesh.bounds();
        RecordedHull {
            lpp_m: hull.lpp_m,
            beam_m: hull.beam_m,
            draft_m: hull.draft_m,
            length_m: hi.x - lo.x,
            volume_m3: hull.mesh.signed_volume(),
        }
    }

    /// The first particular in which `other` differs from this hull by more than a part in
    /// a million, as "name: this against other".
    pub fn mismatch(&self, other: &RecordedHull) -> Option<String> {
        [
            ("Lpp", self.lpp_m, other.lpp_m, "m"),
            ("beam", self.beam_m, other.beam_m, "m"),
            ("draft", self.draft_m, other.draft_m, "m"),
            ("length", self.length_m, other.length_m, "m"),
            ("volume", self.volume_m3, other.volume_m3, "m^3"),
        ]
        .into_iter()
        .find(|(_, a, b, _)| {
            let gap = (a - b).abs();
            gap.is_nan() || gap > 1e-6 * a.abs().max(b.abs())
        })
        .map(|(name, a, b, unit)| format!("{name} {a} {unit} against {b} {unit}"))
    }
}

/// A recorded flow as written to disk (JSON): the mean of the live samples over a window, on
/// the ship-frame grid of the coupled run, for one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// [`RECORDING_FORMAT`].
    pub format: String,
    /// [`RECORDING_VERSION`].
    pub version: u32,
    /// The scene of the coupled run.
    pub scene: String,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The ship frame of the grid ([`SHIP_FRAME`]).
    pub frame: String,
    /// The hull the flow was recorded around.
    pub hull: RecordedHull,
    /// The grid (ship frame: x from the AP at rest height, y from the centreline).
    pub grid: ShipGrid,
    /// Depth of the samples below the local free surface (the floes' floating centre), m.
    pub below_surface_m: Real,
    /// The deepest any node's point went below that, where the water at the floes' depth
    /// was a mixed cell's, m.
    #[serde(default)]
    pub max_extra_depth_m: Real,
    /// Whether only y >= 0 was sampled (half-domain CFD) and y < 0 is its mirror.
    pub mirrored: bool,
    /// Averaging window (first and last sample time), s.
    pub window_s: (Real, Real),
    /// CFD steps averaged.
    pub steps: usize,
    /// Mean velocity at each node (`null`: never sampled), m/s.
    pub velocity: Vec<Option<[Real; 3]>>,
    /// Mean free-surface height at each node, m.
    pub surface_z: Vec<Option<Real>>,
}

impl Recording {
    /// Reads a recording and checks that it is one.
    /// A file ending in `.gz` is read through gzip.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io("reading", path, e))?;
        let gzipped = path.extension().is_some_and(|e| e == "gz");
        Recording::decode(&bytes, gzipped, &format!("`{}`", path.display()))
    }

    /// A recording from a file's `bytes` (gzip-compressed JSON where `gzipped`, else JSON),
    /// checked; `origin` names it in the messages.
    pub fn decode(bytes: &[u8], gzipped: bool, origin: &str) -> Result<Self> {
        let inflated;
        let text = if gzipped {
            inflated = gunzip(bytes)
                .map_err(|e| Error::Setup(format!("{origin} does not decompress: {e}")))?;
            inflated.as_str()
        } else {
            std::str::from_utf8(bytes).map_err(|e| {
                Error::Setup(format!("{origin} is not a packice flow recording: {e}"))
            })?
        };
        Recording::parse(text, origin)
    }

    /// A recording from its JSON `text`, checked; `origin` names it in the messages.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        // The format and version first, so that another version gets that message rather
        // than a missing field's.
        #[derive(Deserialize)]
        struct Head {
            format: String,
            version: u32,
        }
        let not_one = |e: serde_json::Error| {
            Error::Setup(format!("{origin} is not a packice flow recording: {e}"))
        };
        let head: Head = serde_json::from_str(text).map_err(not_one)?;
        if head.format != RECORDING_FORMAT || head.version != RECORDING_VERSION {
            return Err(Error::Setup(format!(
                "{origin} is a {} version {}, this packice reads {RECORDING_FORMAT} version \
                 {RECORDING_VERSION} (version 1 sampled at a fixed depth below the calm \
                 level: record it again with `packice serve`)",
                head.format, head.version
            )));
        }
        let r: Recording = serde_json::from_str(text).map_err(not_one)?;
        if r.frame != SHIP_FRAME {
            return Err(Error::Setup(format!(
                "{origin} is recorded in the ship frame `{}`, this packice replays `{SHIP_FRAME}`",
                r.frame
            )));
        }
        if r.velocity.len() != r.grid.len() || r.surface_z.len() != r.grid.len() {
            return Err(Error::Setup(format!(
                "{origin}: {} velocities and {} heights for a grid of {} nodes",
                r.velocity.len(),
                r.surface_z.len(),
                r.grid.len()
            )));
        }
        Ok(r)
    }

    /// Writes it (through a temporary file).
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).expect("a recording serialises");
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, text).map_err(|e| Error::io("writing", &tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io("writing", path, e))
    }

    /// The recording as a field on its grid.
    pub fn field(&self) -> SampledField {
        SampledField {
            grid: self.grid,
            velocity: self.velocity.iter().map(|v| v.map(Vector3::from)).collect(),
            surface_z: self.surface_z.clone(),
            mirrored: self.mirrored,
        }
    }

    /// The recording replayed for a ship whose frame origin starts at tank `start` and sails
    /// along +x at the recording's speed.
    pub fn replay(&self, start: Vector2) -> ShipFrameFlow {
        ShipFrameFlow {
            field: self.field(),
            origin: start,
            t0: 0.0,
            velocity: Vector2::new(self.speed_mps, 0.0),
            wake_speed_mps: WAKE_FRACTION_OF_SHIP_SPEED * self.speed_mps,
        }
    }
}

/// Accumulates live samples onto a fixed ship-frame grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlowRecorder {
    /// The grid.
    pub grid: ShipGrid,
    /// Sums of the velocity and of the surface height, and the samples, per node.
    sums: Vec<([Real; 3], Real, usize)>,
    /// First and last time added, s.
    window_s: Option<(Real, Real)>,
    steps: usize,
}

impl FlowRecorder {
    /// An empty recorder on `grid`.
    pub fn new(grid: ShipGrid) -> Self {
        FlowRecorder {
            grid,
            sums: vec![([0.0; 3], 0.0, 0); grid.len()],
            window_s: None,
            steps: 0,
        }
    }

    /// Adds `field` (one CFD step's samples, at time `t`) at the recorder's nodes.
    pub fn add(&mut self, field: &SampledField, t: Real) {
        for (k, sum) in self.sums.iter_mut().enumerate() {
            let (x, y) = self.grid.node(k);
            if let Some(s) = field.at(x, y) {
                for d in 0..3 {
                    sum.0[d] += s.velocity[d];
                }
                sum.1 += s.surface_z;
                sum.2 += 1;
            }
        }
        self.window_s = Some(self.window_s.map_or((t, t), |(a, _)| (a, t)));
        self.steps += 1;
    }

    /// CFD steps added.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The means as a recording.
    pub fn recording(
        &self,
        scene: &str,
        speed_mps: Real,
        below_surface_m: Real,
        mirrored: bool,
        hull: RecordedHull,
    ) -> Recording {
        let mean = |(v, z, n): &([Real; 3], Real, usize)| {
            let k = *n as Real;
            (*n > 0).then(|| ([v[0] / k, v[1] / k, v[2] / k], z / k))
        };
        let means: Vec<_> = self.sums.iter().map(mean).collect();
        Recording {
            format: RECORDING_FORMAT.into(),
            version: RECORDING_VERSION,
            scene: scene.into(),
            speed_mps,
            frame: SHIP_FRAME.into(),
            hull,
            grid: self.grid,
            below_surface_m,
            max_extra_depth_m: 0.0,
            mirrored,
            window_s: self.window_s.unwrap_or((0.0, 0.0)),
            steps: self.steps,
            velocity: means.iter().map(|m| m.map(|(v, _)| v)).collect(),
            surface_z: means.iter().map(|m| m.map(|(_, z)| z)).collect(),
        }
    }
}

/// The UTF-8 text of gzip-compressed `bytes`.
fn gunzip(bytes: &[u8]) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    flate2::read::GzDecoder::new(bytes).read_to_string(&mut text)?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field() -> SampledField {
        let grid = ShipGrid::covering(0.0, 1.0, 0.0, 0.5, 0.5);
        let n = grid.len();
        SampledField {
            grid,
            velocity: (0..n)
                .map(|k| (k != 1).then(|| Vector3::new(k as Real, 1.0, 0.0)))
                .collect(),
            surface_z: (0..n)
                .map(|k| (k != 1).then_some(0.01 * k as Real))
                .collect(),
            mirrored: true,
        }
    }

    #[test]
    fn missing_nodes_are_left_out_and_the_port_side_is_the_mirror() {
        let f = field();
        // Node (0, 0) itself.
        let s = f.at(0.0, 0.0).unwrap();
        assert_eq!(s.velocity, Vector3::new(0.0, 1.0, 0.0));
        // Halfway between node 0 and the missing node 1: node 0 alone (renormalised).
        let s = f.at(0.25, 0.0).unwrap();
        assert!((s.velocity - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        // The mirror: the same values, v_y flipped.
        let (a, b) = (f.at(0.7, 0.3).unwrap(), f.at(0.7, -0.3).unwrap());
        assert_eq!(a.velocity.x, b.velocity.x);
        assert_eq!(a.velocity.y, -b.velocity.y);
        assert_eq!(a.surface_z, b.surface_z);
        assert_eq!(f.at(1.2, 0.0), None);
    }

    /// A planar surface eta = a x + b y on a grid whose nodes inside a "hull" (a block of
    /// nodes) are missing.
    fn planar_beside_missing_nodes(mirrored: bool, b: Real) -> SampledField {
        let grid = ShipGrid::symmetric(0.0, 1.0, 0.5, 0.1);
        let a = 0.02;
        let hull = |x: Real, y: Real| (0.25..=0.65).contains(&x) && y.abs() <= 0.15;
        let (velocity, surface_z) = (0..grid.len())
            .map(|k| {
                let (x, y) = grid.node(k);
                let wet = !hull(x, y) && (!mirrored || y >= -1e-12);
                (
                    wet.then_some(Vector3::new(1.0, 0.0, 0.0)),
                    wet.then_some(a * x + b * if mirrored { y.abs() } else { y }),
                )
            })
            .unzip();
        SampledField {
            grid,
            velocity,
            surface_z,
            mirrored,
        }
    }

    #[test]
    fn a_planar_surface_keeps_its_slope_next_to_missing_nodes() {
        let f = planar_beside_missing_nodes(false, -0.01);
        // Points in cells with one or two corners inside the hull, and in open water.
        for (x, y) in [
            (0.25, 0.17),
            (0.45, 0.19),
            (0.63, 0.12),
            (0.65, -0.18),
            (0.1, 0.4),
        ] {
            let s = f.surface_slope(x, y);
            assert!(
                (s - Vector2::new(0.02, -0.01)).norm() < 1e-12,
                "({x}, {y}): {s}"
            );
        }
        // Differencing the interpolated heights flattens the slope beside the hull (to 0.4
        // of it at this point, where two corners of the lower cell are inside): the
        // rule this replaced would fail here.
        let d = 0.5 * f.grid.step;
        let eta = |x: Real, y: Real| f.at(x, y).unwrap().surface_z;
        let (x, y) = (0.45, 0.19);
        let central = (eta(x, y + d) - eta(x, y - d)) / (2.0 * d);
        assert!((central + 0.01).abs() > 1e-3, "{central}");
        // Inside the hull, no water: no slope.
        assert_eq!(f.surface_slope(0.45, 0.0), Vector2::zeros());
    }

    #[test]
    fn a_mirrored_surface_has_no_cross_slope_on_the_centreline_and_a_mirrored_one_to_port() {
        // eta = a x + b |y|: symmetric about y = 0, cross slope +b at y > 0, -b at y < 0.
        let f = planar_beside_missing_nodes(true, 0.01);
        let (s, p) = (f.surface_slope(0.15, 0.33), f.surface_slope(0.15, -0.33));
        assert!((s - Vector2::new(0.02, 0.01)).norm() < 1e-12, "{s}");
        assert!((p - Vector2::new(0.02, -0.01)).norm() < 1e-12, "{p}");
        // On the centreline node, the mirror's neighbour across it gives a central
        // difference of 0.
        let c = f.surface_slope(0.1, 0.0);
        assert!((c - Vector2::new(0.02, 0.0)).norm() < 1e-12, "{c}");
    }

    fn test_hull() -> RecordedHull {
        RecordedHull {
            lpp_m: 1.0,
            beam_m: 0.2,
            draft_m: 0.05,
            length_m: 1.05,
            volume_m3: 0.008,
        }
    }

    #[test]
    fn a_hull_that_differs_in_one_particular_is_named() {
        let h = test_hull();
        assert_eq!(h.mismatch(&h), None);
        let other = RecordedHull { draft_m: 0.06, ..h };
        assert_eq!(
            h.mismatch(&other).as_deref(),
            Some("draft 0.05 m against 0.06 m")
        );
    }

    #[test]
    fn a_recording_replayed_on_its_own_nodes_returns_the_recorded_values() {
        let f = field();
        let mut rec = FlowRecorder::new(f.grid);
        rec.add(&f, 1.0);
        rec.add(&f, 1.5);
        let r = rec.recording("test", 0.8, 0.01, true, test_hull());
        assert_eq!(r.window_s, (1.0, 1.5));
        assert_eq!(r.steps, 2);
        let flow = r.replay(Vector2::new(3.0, 0.0));
        let t = 2.5;
        for k in 0..r.grid.len() {
            let (x, y) = r.grid.node(k);
            if x >= 1.0 || y >= 0.5 {
                continue; // the far edges are outside the interpolation's cells
            }
            let p = Vector3::new(3.0 + 0.8 * t + x, y, -0.01);
            let s = flow.sample(&p, t);
            match (r.velocity[k], f.velocity[k]) {
                (Some(v), Some(orig)) => {
                    assert!((Vector3::from(v) - orig).norm() < 1e-14, "{k}");
                    assert!((s.velocity - orig).norm() < 1e-12, "node {k}: {s:?}");
                    assert!((s.surface_z - f.surface_z[k].unwrap()).abs() < 1e-12);
                }
                (None, None) => {}
                other => panic!("node {k}: {other:?}"),
            }
        }
    }
}
