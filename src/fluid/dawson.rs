//! The steady wave-making potential flow around a hull sailing at constant speed: Dawson's
//! (1977) linearised free surface about the double-body flow, solved by Rankine source panels
//! on the hull and on the calm surface around it.
//!
//! The double-body flow ([`super::panel`]) holds the calm surface as a rigid lid, so it has
//! no waves: its surface's pressure is the lid's. Dawson linearises the exact free-surface
//! condition, 1/2 grad phi . grad |grad phi|^2 + g phi_z = 0 on z = eta, about the double
//! body's potential Phi on z = 0; along Phi's streamlines l there,
//!
//!   (Phi_l^2 phi_l)_l + g phi_z = 2 Phi_l^2 Phi_ll,
//!
//! phi the total potential (ship frame: the water comes at -U along x). The unknowns are the
//! source densities of the hull's panels (mirrored in z = 0, as the double body's) and of
//! quadrilateral panels on z = 0, both mirrored in the centreline y = 0; the hull's panels
//! carry no flow through them (their mean normal velocity over a 3-point rule, as
//! [`super::panel`]), and each surface panel satisfies the condition above at its centre.
//!
//! l is the double body's streamline direction at each panel's centre, and the l-derivatives
//! are differences along lines of panels that follow the waterline near the hull and
//! straighten away from it, y = b(x) + (Y - b(x)) s_j (b the waterline's half-breadth), by a
//! second-order upstream difference over the panel and the two ahead of it (which lets no
//! wave travel ahead of the ship: the radiation condition), with the undisturbed water
//! (Phi_l = phi_l = U) ahead of the panelled surface. Two choices were measured on `quick`'s
//! hull at 1.304 m/s (docs/wave-making.md): taking l along the panel lines instead of the
//! streamlines makes the lines' bend at the bow and stern a forcing, which raises crests
//! across the whole surface, ahead of the Kelvin wedge too; and the four-point upstream
//! difference exact for cubics diverges on this panelling, as does the three-point one with
//! 16 panels a wave (the instability of Rankine panel methods with upstream differences that
//! Sclavounos and Nakos 1988 analysed).
//!
//! The panel length along x is a tenth of the transverse wave's length 2 pi U^2 / g (clamped
//! to [`MIN_STEP_M`], [`MAX_STEP_M`]); at the lowest speeds the waves are shorter than the
//! panels resolve, and the upstream difference damps them: the flow then tends to the double
//! body's, as it does when g -> infinity.
//!
//! The floes feel it through [`SampledField`]: the water's velocity at their depth on a
//! ship-frame grid, and the surface height from Bernoulli's equation there,
//! eta = (U^2 - |w|^2) / (2 g), w the ship-frame velocity (the pressure below a shallow floe is
//! hydrostatic from the local surface, kd << 1), so the floes' pressure-gradient force,
//! -g grad eta, is the steady flow's own, grad |w|^2 / 2 = (w . grad) w.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::panel::{Panel, PanelSolution};
use super::sampled::SampledField;
use super::ship_grid::ShipGrid;
use crate::hull::waterplane::WaterplaneSection;
use crate::math::{GRAVITY_MPS2, Real, Vector3};
use crate::{Error, Result};

/// Panels per transverse wavelength 2 pi U^2 / g along x.
pub const PANELS_PER_WAVE: Real = 10.0;
/// The shortest surface panel along x, m (the lowest speeds' waves are not resolved).
pub const MIN_STEP_M: Real = 0.06;
/// The longest surface panel along x, m.
pub const MAX_STEP_M: Real = 0.12;
/// Surface panels across, from the waterline to the domain's side.
pub const ROWS: usize = 18;

/// Points upstream of a panel in the l-derivative: two, a second-order upstream difference
/// (the four-point one exact for cubics diverges on this panelling: see the module's notes).
const UPSTREAM_POINTS: usize = 2;

/// Where a point just below the calm surface is taken, m: below the surface panels, on the
/// water's side, so that each panel's own normal velocity is its limit from the water.
const BELOW_SURFACE_M: Real = 1e-6;

/// The extent of the surface panelled around the hull (hull frame: x from the AP).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceDomain {
    /// From the stern's end aft, m.
    pub aft_m: Real,
    /// From the bow's end forward, m.
    pub ahead_m: Real,
    /// Half-width from the centreline, m.
    pub half_width_m: Real,
}

/// The panelled calm surface: quadrilaterals (two triangles of one source density) on y >= 0.
struct SurfacePanels {
    /// Cells along x and across.
    nx: usize,
    /// The triangles of each cell, row-major in x.
    cells: Vec<[Panel; 2]>,
    /// Each cell's centre, just below the surface.
    centres: Vec<Vector3>,
    /// The direction l of each cell's derivative, downstream, in the plane: its line's
    /// tangent, until [`DawsonFlow::solve`] puts the double body's streamline in its place.
    tangents: Vec<Vector3>,
    /// Arc length of each cell's centre along its line, growing downstream, m.
    arc: Vec<Real>,
}

/// The waterline's half-breadth at `x` (0 outside the hull), by bisection on the section.
fn half_breadth(section: &WaterplaneSection, x: Real, y_far: Real) -> Real {
    if !section.contains(x, 0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, y_far);
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if section.contains(x, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

impl SurfacePanels {
    fn new(
        section: &WaterplaneSection,
        (x_lo, x_hi): (Real, Real),
        domain: &SurfaceDomain,
        step_x: Real,
    ) -> Self {
        let (x0, x1) = (x_lo - domain.aft_m, x_hi + domain.ahead_m);
        let nx = ((x1 - x0) / step_x).ceil() as usize;
        let dx = (x1 - x0) / nx as Real;
        let width = domain.half_width_m;
        let xs: Vec<Real> = (0..=nx).map(|i| x0 + i as Real * dx).collect();
        let b: Vec<Real> = xs
            .iter()
            .map(|&x| half_breadth(section, x, width))
            .collect();
        // Rows graded towards the hull, where the flow changes fastest.
        let s = |j: usize| (j as Real / ROWS as Real).powf(1.5);
        let y = |i: usize, j: usize| b[i] + (width - b[i]) * s(j);
        let mut cells = Vec::with_capacity(nx * ROWS);
        let mut centres = Vec::with_capacity(nx * ROWS);
        let mut tangents = Vec::with_capacity(nx * ROWS);
        for j in 0..ROWS {
            for i in 0..nx {
                let c = [
                    Vector3::new(xs[i], y(i, j), 0.0),
                    Vector3::new(xs[i + 1], y(i + 1, j), 0.0),
                    Vector3::new(xs[i + 1], y(i + 1, j + 1), 0.0),
                    Vector3::new(xs[i], y(i, j + 1), 0.0),
                ];
                // Normals into the water (-z): clockwise seen from above.
                cells.push([Panel::new(c[0], c[2], c[1]), Panel::new(c[0], c[3], c[2])]);
                let mut centre = (c[0] + c[1] + c[2] + c[3]) / 4.0;
                centre.z = -BELOW_SURFACE_M;
                centres.push(centre);
                let along = (c[0] + c[3]) / 2.0 - (c[1] + c[2]) / 2.0;
                tangents.push(along.normalize());
            }
        }
        let mut arc = vec![0.0; nx * ROWS];
        for j in 0..ROWS {
            // Downstream is -x: the arc grows from the last cell of the row to the first.
            for i in (0..nx - 1).rev() {
                let (k, up) = (j * nx + i, j * nx + i + 1);
                arc[k] = arc[up] + (centres[k] - centres[up]).norm();
            }
        }
        SurfacePanels {
            nx,
            cells,
            centres,
            tangents,
            arc,
        }
    }

    /// The l-derivative's stencil at cell `k`: `k` and the [`UPSTREAM_POINTS`] points
    /// upstream of it along its line, each with its weight and its cell, or `None` for a
    /// point past the domain's front (the water there is undisturbed: it comes at the ship's
    /// speed), taken a cell's length apart.
    fn upstream_difference(&self, k: usize) -> Vec<(Option<usize>, Real)> {
        let i = k % self.nx;
        let mut offsets = vec![0.0];
        let mut cells = vec![Some(k)];
        for m in 1..=UPSTREAM_POINTS {
            if i + m < self.nx {
                offsets.push(self.arc[k + m] - self.arc[k]);
                cells.push(Some(k + m));
            } else {
                let last = offsets[m - 1];
                let spacing = if m >= 2 {
                    offsets[m - 2] - last
                } else {
                    self.step_along(k)
                };
                offsets.push(last - spacing);
                cells.push(None);
            }
        }
        cells
            .into_iter()
            .zip(derivative_weights(&offsets))
            .collect()
    }

    /// The spacing along the line at cell `k`, to its downstream neighbour (or upstream one
    /// at the domain's aft end), m.
    fn step_along(&self, k: usize) -> Real {
        let i = k % self.nx;
        if i > 0 {
            self.arc[k - 1] - self.arc[k]
        } else {
            self.arc[k] - self.arc[k + 1]
        }
    }
}

/// The weights w_m with sum_m w_m f(l_m) = f'(0) for every polynomial f of degree below the
/// number of points, from the points' offsets l_m (distinct, one of them 0).
fn derivative_weights(offsets: &[Real]) -> Vec<Real> {
    let n = offsets.len();
    let a = DMatrix::from_fn(n, n, |p, m| offsets[m].powi(p as i32));
    let rhs = DVector::from_fn(n, |p, _| if p == 1 { 1.0 } else { 0.0 });
    let w = a.lu().solve(&rhs).expect("distinct points");
    w.iter().copied().collect()
}

/// The parts of `panels` on the side of y = 0 that `side` (+1 or -1) gives, the triangles
/// that cross it clipped there (and split into triangles).
fn half(panels: &[Panel], side: Real) -> Vec<Panel> {
    let mut out = Vec::new();
    for p in panels {
        let c = p.corners;
        let mut poly = Vec::with_capacity(4);
        for i in 0..3 {
            let (a, b) = (c[i], c[(i + 1) % 3]);
            let (da, db) = (side * a.y, side * b.y);
            if da >= 0.0 {
                poly.push(a);
            }
            if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
                poly.push(a + (b - a) * (da / (da - db)));
            }
        }
        for k in 1..poly.len().saturating_sub(1) {
            let t = Panel::new(poly[0], poly[k], poly[k + 1]);
            if t.area > 1e-12 {
                out.push(t);
            }
        }
    }
    out
}

fn mirror_z(p: &Panel) -> Panel {
    let m = |v: &Vector3| Vector3::new(v.x, v.y, -v.z);
    Panel::new(m(&p.corners[0]), m(&p.corners[2]), m(&p.corners[1]))
}

fn mirror_y(p: &Panel) -> Panel {
    let m = |v: &Vector3| Vector3::new(v.x, -v.y, v.z);
    Panel::new(m(&p.corners[0]), m(&p.corners[2]), m(&p.corners[1]))
}

/// A source of unit density spread over some triangles (a panel and its images).
struct Source {
    triangles: Vec<Panel>,
}

impl Source {
    fn velocity(&self, p: &Vector3) -> Vector3 {
        self.triangles
            .iter()
            .map(|t| t.unit_source_velocity(p))
            .sum()
    }
}

/// The wave-making flow around a hull at one speed.
pub struct DawsonFlow {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    sources: Vec<Source>,
    sigma: Vec<Real>,
    /// Surface panels (the last `sources`).
    pub surface_panels: usize,
    /// Hull panels on y > 0 (the first `sources`).
    pub hull_panels: usize,
    /// The acceleration of gravity the flow was solved in, m/s^2.
    pub gravity_mps2: Real,
}

impl DawsonFlow {
    /// Solves the flow around the hull whose wetted panels (hull frame, calm surface z = 0,
    /// both sides) are `panels` and whose waterline section is `section`, at `speed_mps`.
    pub fn solve(
        panels: &[Panel],
        section: &WaterplaneSection,
        domain: &SurfaceDomain,
        speed_mps: Real,
    ) -> Result<Self> {
        DawsonFlow::solve_in_gravity(panels, section, domain, speed_mps, GRAVITY_MPS2)
    }

    /// [`DawsonFlow::solve`] with the acceleration of gravity `g` (m/s^2): as g grows the
    /// surface condition tends to phi_z = 0, the double body's lid.
    pub fn solve_in_gravity(
        panels: &[Panel],
        section: &WaterplaneSection,
        domain: &SurfaceDomain,
        speed_mps: Real,
        g: Real,
    ) -> Result<Self> {
        if speed_mps.is_nan() || speed_mps <= 0.0 {
            return Err(Error::Setup(format!(
                "the wave-making flow needs a speed above 0 m/s, not {speed_mps}"
            )));
        }
        let starboard = half(panels, 1.0);
        let area = |half: &[Panel]| -> Real { half.iter().map(|p| p.area).sum() };
        let (stbd, port) = (area(&starboard), area(&half(panels, -1.0)));
        if (port - stbd).abs() > 1e-3 * (port + stbd) {
            return Err(Error::Setup(format!(
                "the wave-making flow takes a hull symmetric about its centreline: its wetted \
                 area is {stbd} m^2 on y > 0 and {port} m^2 on y < 0"
            )));
        }
        let (x_lo, x_hi) = panels
            .iter()
            .flat_map(|p| p.corners)
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.x), hi.max(c.x))
            });
        let wave_m = 2.0 * std::f64::consts::PI * speed_mps * speed_mps / g;
        let step = (wave_m / PANELS_PER_WAVE).clamp(MIN_STEP_M, MAX_STEP_M);
        let mut surface = SurfacePanels::new(section, (x_lo, x_hi), domain, step);

        let mut sources: Vec<Source> = starboard
            .iter()
            .map(|p| Source {
                triangles: vec![*p, mirror_z(p), mirror_y(p), mirror_z(&mirror_y(p))],
            })
            .collect();
        let hull_panels = sources.len();
        sources.extend(surface.cells.iter().map(|c| Source {
            triangles: vec![c[0], c[1], mirror_y(&c[0]), mirror_y(&c[1])],
        }));
        let n = sources.len();
        let surface_panels = n - hull_panels;

        // The double body's ship-frame velocity at the surface cells: Phi_l along each line.
        let double_body = PanelSolution::solve(panels.to_vec(), true);
        // The double body's streamline direction at each cell (downstream), where it moves;
        // the grid line's elsewhere.
        let (phi_l, tangents): (Vec<Real>, Vec<Vector3>) = surface
            .centres
            .par_iter()
            .zip(&surface.tangents)
            .map(|(c, t)| {
                let mut w = double_body.velocity(c) * speed_mps - Vector3::x() * speed_mps;
                w.z = 0.0;
                let t = if w.norm() > 1e-3 * speed_mps {
                    w.normalize()
                } else {
                    *t
                };
                (w.dot(&t), t)
            })
            .unzip();
        surface.tangents = tangents;

        // The system's rows, filled in place in one row-major buffer (read back as its
        // transpose, then turned): n^2 reals and no other table of that size.
        let mut buffer = vec![0.0; n * n];
        let (hull_rows, surface_rows) = buffer.split_at_mut(hull_panels * n);

        // Rows of the hull: the mean normal velocity over each panel, induced = U n_x.
        hull_rows
            .par_chunks_mut(n)
            .zip(&starboard)
            .enumerate()
            .for_each(|(i, (row, panel))| {
                let points = panel.gauss_points();
                for (k, r) in row.iter_mut().enumerate() {
                    let v: Vector3 = if k == i {
                        // The panel's own limit on the water's side, plus its images.
                        let images = Source {
                            triangles: sources[k].triangles[1..].to_vec(),
                        };
                        panel.normal * 0.5
                            + points.iter().map(|p| images.velocity(p)).sum::<Vector3>() / 3.0
                    } else {
                        points
                            .iter()
                            .map(|p| sources[k].velocity(p))
                            .sum::<Vector3>()
                            / 3.0
                    };
                    *r = v.dot(&panel.normal);
                }
            });
        let mut rhs: Vec<Real> = starboard.iter().map(|p| speed_mps * p.normal.x).collect();

        // Rows of the surface: (Phi_l^2 phi_l)_l + g phi_z = 2 Phi_l^2 Phi_ll, with phi_l =
        // t . (-U x + sum sigma_k v_k). A cell's stencil lies on its own line, so each line's
        // rows need the sources' velocities at that line's centres only.
        let nx = surface.nx;
        let surface_rhs: Vec<Vec<Real>> = surface_rows
            .par_chunks_mut(nx * n)
            .enumerate()
            .map(|(j, line_rows)| {
                let line = j * nx..(j + 1) * nx;
                // Per cell of the line: each source's phi_z and phi_l at its centre.
                let (phi_z, along): (Vec<Vec<Real>>, Vec<Vec<Real>>) = line
                    .clone()
                    .map(|m| {
                        let (c, t) = (surface.centres[m], surface.tangents[m]);
                        sources
                            .iter()
                            .map(|s| {
                                let v = s.velocity(&c);
                                (v.z, t.dot(&v))
                            })
                            .unzip()
                    })
                    .unzip();
                line.map(|k| {
                    let i = k - j * nx;
                    let row = &mut line_rows[i * n..(i + 1) * n];
                    for (r, vz) in row.iter_mut().zip(&phi_z[i]) {
                        *r = g * vz;
                    }
                    let (mut known, mut phi_ll) = (0.0, 0.0);
                    for (m, w) in surface.upstream_difference(k) {
                        let Some(m) = m else {
                            // Undisturbed water ahead: Phi_l = phi_l = U.
                            known += w * speed_mps.powi(3);
                            phi_ll += w * speed_mps;
                            continue;
                        };
                        let (t, q2) = (surface.tangents[m], phi_l[m] * phi_l[m]);
                        for (r, v) in row.iter_mut().zip(&along[m - j * nx]) {
                            *r += w * q2 * v;
                        }
                        known += w * q2 * (-speed_mps * t.x);
                        phi_ll += w * phi_l[m];
                    }
                    2.0 * phi_l[k] * phi_l[k] * phi_ll - known
                })
                .collect()
            })
            .collect();
        rhs.extend(surface_rhs.into_iter().flatten());
        let mut a = DMatrix::from_vec(n, n, buffer);
        a.transpose_mut();
        let sigma = a.lu().solve(&DVector::from_vec(rhs)).ok_or_else(|| {
            Error::Setup("the wave-making flow's panel system is singular".into())
        })?;
        Ok(DawsonFlow {
            speed_mps,
            sources,
            sigma: sigma.iter().copied().collect(),
            surface_panels,
            hull_panels,
            gravity_mps2: g,
        })
    }

    /// The water's velocity at `p` (hull frame, calm surface z = 0, p below it), tank frame
    /// (the water at rest far away), m/s.
    pub fn velocity(&self, p: &Vector3) -> Vector3 {
        self.sources
            .iter()
            .zip(&self.sigma)
            .map(|(s, sigma)| s.velocity(p) * *sigma)
            .sum()
    }

    /// The surface height above the calm level from Bernoulli's equation with the water's
    /// velocity at `p`, m.
    pub fn bernoulli_height(&self, p: &Vector3) -> Real {
        self.height_under(&self.velocity(p))
    }

    /// The surface height above the calm level over water moving at `velocity` (tank frame):
    /// Bernoulli's equation in the ship's frame, eta = (U^2 - |w|^2) / (2 g), m.
    fn height_under(&self, velocity: &Vector3) -> Real {
        let u = self.speed_mps;
        let w = velocity - Vector3::x() * u;
        (u * u - w.norm_squared()) / (2.0 * self.gravity_mps2)
    }

    /// The flow on the nodes of `grid` at y >= 0 (`grid` should have a row at y = 0) at
    /// `depth_m` below the calm level, as a mirrored sampled field; nodes where `inside`
    /// (the hull's section at that depth) hold nothing.
    pub fn sampled_field(
        &self,
        grid: ShipGrid,
        depth_m: Real,
        inside: impl Fn(Real, Real) -> bool + Sync,
    ) -> SampledField {
        let values: Vec<Option<(Vector3, Real)>> = (0..grid.len())
            .into_par_iter()
            .map(|k| {
                let (x, y) = grid.node(k);
                if y < -1e-9 * grid.step || inside(x, y) {
                    return None;
                }
                let p = Vector3::new(x, y, -depth_m);
                let v = self.velocity(&p);
                Some((v, self.height_under(&v)))
            })
            .collect();
        SampledField {
            grid,
            velocity: values.iter().map(|v| v.map(|v| v.0)).collect(),
            surface_z: values.iter().map(|v| v.map(|v| v.1)).collect(),
            mirrored: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_upstream_difference_is_exact_for_quadratics() {
        let offsets = [0.0, -0.1, -0.25];
        let w = derivative_weights(&offsets);
        let f = |l: Real| 2.0 - 3.0 * l + 0.5 * l * l;
        let d: Real = offsets.iter().zip(&w).map(|(l, w)| w * f(*l)).sum();
        assert!((d + 3.0).abs() < 1e-9, "{d}");
        // Not exact for a cubic: it is second order.
        let cubic: Real = offsets.iter().zip(&w).map(|(l, w)| w * l.powi(3)).sum();
        assert!(cubic.abs() > 1e-3, "{cubic}");
    }
}
