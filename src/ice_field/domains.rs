//! The ordered-domain stage: what the generator does when random placement falls short (see
//! the module docs of [`crate::ice_field`]).
//!
//! Every floe keeps the yaw it draws, uniform in [0, pi); only where it goes is chosen. The
//! floes are sorted by their yaw modulo pi/2 (two rectangles whose yaws differ by a multiple of
//! pi/2 have parallel edges) and cut into as many groups as the area has domains (an nx x ny
//! grid of equal cells), each group holding the ice of one cell at the target concentration.
//! Each group fills its cell (groups to cells in a seeded random order) in rows along the
//! group's mean orientation. A row takes the floes of one nominal height (their side across
//! the rows), drawn in proportion to the ice of each height still to place, and is as high as
//! the highest of them; lower floes fill its end. Each floe slides along its row up to its
//! exact separation from the floes before it (separating-axis test with the gap), and every
//! floe's bounding box stays inside the cell. Floes left over by their cell are placed in the
//! gaps of the whole field by the random search of the random stage. Of the grids that place
//! every floe, the one that fits the largest even extra spacing in every cell is kept, and each
//! cell spreads its spare room as such a spacing between rows and between floes. Every field
//! is checked at the end by the exact test (no pair closer than the gap, every floe inside the
//! area) before it is returned.

use super::field::{FieldSpec, GeneratedFloe};
use super::free_room::{Grid, insert_floes};
use super::report::DomainReport;
use crate::geometry::{Aabb2, OrientedRect};
use crate::math::{Point2, Real, Vector2};
use crate::rng::SeededRng;

/// Clearance added to every separation the rows compute, m, so that rounding never turns a
/// touching pair into an overlapping one.
const TOLERANCE_M: Real = 1e-9;
/// Least number of floes per domain: grids with more cells are not tried.
const MIN_FLOES_PER_DOMAIN: usize = 40;
/// Longest side ratio of a cell.
const MAX_CELL_ASPECT: Real = 3.0;
/// Grids built in full (rows, spacing, gap filling, check), best first, before giving up.
const GRIDS_BUILT: usize = 6;
/// Bisection steps on a cell's extra spacing.
const SPACING_STEPS: usize = 12;
/// Floes before a new one in its row that it is separated from (those further back are
/// farther than a floe's width; the final exact check would catch any overlap).
const ROW_LOOKBACK: usize = 6;

/// A floe to place: its class and drawn yaw, and its index in the drawing order.
#[derive(Clone, Copy)]
struct Floe {
    class: usize,
    yaw: Real,
    rect: OrientedRect,
    axes: [Vector2; 2],
    /// yaw modulo pi/2.
    phase: Real,
}

/// What the stage reached when it could not place every floe: the best field without
/// overlap it built (all floes of the cells, those of the gaps that found room).
pub(super) struct Short {
    pub reached: Real,
    pub generated: Vec<usize>,
}

/// Builds the field for the `counts` (classes drawn in `order`) with `seed`.
pub(super) fn build(
    spec: &FieldSpec,
    counts: &[usize],
    order: &[usize],
    seed: u64,
) -> Result<(Vec<GeneratedFloe>, DomainReport), Short> {
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut rng = SeededRng::new(seed);
    let mut floes = Vec::new();
    for &class in order {
        let c = &spec.classes[class];
        for _ in 0..counts[class] {
            let yaw = rng.uniform() * std::f64::consts::PI;
            let rect = OrientedRect::new(Point2::origin(), c.length_m, c.width_m, yaw);
            floes.push(Floe {
                class,
                yaw,
                rect,
                axes: rect.axes(),
                phase: if yaw >= quarter { yaw - quarter } else { yaw },
            });
        }
    }
    let mut by_phase: Vec<usize> = (0..floes.len()).collect();
    by_phase.sort_by(|&a, &b| floes[a].phase.total_cmp(&floes[b].phase).then(a.cmp(&b)));
    let cell_order_seed = rng.uniform().to_bits();

    let size = spec.area.max - spec.area.min;
    let mut grids = Vec::new();
    for nx in 1..=floes.len().max(1) {
        if (nx as Real) > size.x / size.y * MAX_CELL_ASPECT + 1.0 {
            break;
        }
        for ny in 1..=floes.len().max(1) {
            let cells = nx * ny;
            if cells * MIN_FLOES_PER_DOMAIN > floes.len().max(MIN_FLOES_PER_DOMAIN) {
                break;
            }
            let aspect = (size.x / nx as Real) / (size.y / ny as Real);
            if !(1.0 / MAX_CELL_ASPECT..=MAX_CELL_ASPECT).contains(&aspect) {
                continue;
            }
            let layout = Layout::new(spec, &floes, &by_phase, nx, ny, cell_order_seed);
            let left: Real = layout
                .cells
                .iter()
                .map(|cell| {
                    cell.pack(spec, &floes, 0.0)
                        .1
                        .iter()
                        .map(|&k| floes[k].rect.area())
                        .sum::<Real>()
                })
                .sum();
            grids.push((left, std::cmp::Reverse(cells), nx, ny, layout));
        }
    }
    grids.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    // Of the grids whose every cell holds its group, the one that fits the largest even
    // extra spacing (bisection on the spacing, over the grids still fitting) comes first.
    let fits = |layout: &Layout, sigma: Real| {
        layout
            .cells
            .iter()
            .all(|cell| cell.pack(spec, &floes, sigma).1.is_empty())
    };
    let mut alive: Vec<usize> = (0..grids.len()).filter(|&g| grids[g].0 == 0.0).collect();
    if !alive.is_empty() {
        let (mut lo, mut hi) = (0.0, floes_min_side(&floes));
        for _ in 0..SPACING_STEPS {
            let mid = 0.5 * (lo + hi);
            let still: Vec<usize> = alive
                .iter()
                .copied()
                .filter(|&g| fits(&grids[g].4, mid))
                .collect();
            if still.is_empty() {
                hi = mid;
            } else {
                lo = mid;
                alive = still;
            }
        }
        let first = grids.remove(alive[0]);
        grids.insert(0, first);
    }

    let area_m2 = spec.area.area();
    let mut best_short = Short {
        reached: 0.0,
        generated: vec![0; spec.classes.len()],
    };
    for (tried, (_, _, nx, ny, layout)) in grids.into_iter().take(GRIDS_BUILT).enumerate() {
        let mut placed: Vec<(usize, Point2)> = Vec::with_capacity(floes.len());
        let mut left: Vec<usize> = Vec::new();
        let mut spacing = Real::INFINITY;
        for cell in &layout.cells {
            let (mut rows, mut rest) = cell.pack(spec, &floes, 0.0);
            let mut sigma = 0.0;
            if rest.is_empty() {
                // The largest even extra spacing that still fits the group.
                let (mut lo, mut hi) = (0.0, cell.min_side(&floes));
                for _ in 0..SPACING_STEPS {
                    let mid = 0.5 * (lo + hi);
                    let (r, l) = cell.pack(spec, &floes, mid);
                    if l.is_empty() {
                        lo = mid;
                        rows = r;
                    } else {
                        hi = mid;
                    }
                }
                sigma = lo;
                rest = Vec::new();
            }
            spacing = spacing.min(sigma);
            placed.extend(rows);
            left.extend(rest);
        }
        let mut field: Vec<GeneratedFloe> = placed
            .iter()
            .map(|&(k, centre)| GeneratedFloe {
                id: k,
                class: floes[k].class,
                rect: OrientedRect {
                    centre,
                    ..floes[k].rect
                },
            })
            .collect();
        let in_rows = field.len();
        left.sort_unstable();
        let extra: Vec<(usize, usize, Real)> = left
            .iter()
            .map(|&k| (k, floes[k].class, floes[k].yaw))
            .collect();
        let unplaced = insert_floes(spec, &mut field, &extra, seed);
        let valid = is_valid(spec, &field);
        if unplaced.is_empty() && valid {
            field.sort_by_key(|f| f.id);
            let report = DomainReport {
                domains_x: nx,
                domains_y: ny,
                orientation_spread_deg: layout.spread.to_degrees(),
                spacing_m: spacing,
                placed_in_rows: in_rows,
                placed_in_gaps: extra.len(),
                grids_tried: tried + 1,
            };
            return Ok((field, report));
        }
        if valid {
            let ice: Real = field.iter().map(|f| f.rect.area()).sum();
            if ice / area_m2 > best_short.reached {
                let mut generated = vec![0; spec.classes.len()];
                for f in &field {
                    generated[f.class] += 1;
                }
                best_short = Short {
                    reached: ice / area_m2,
                    generated,
                };
            }
        }
    }
    Err(best_short)
}

fn floes_min_side(floes: &[Floe]) -> Real {
    floes
        .iter()
        .map(|f| 2.0 * f.rect.half_extents.min())
        .fold(Real::INFINITY, Real::min)
}

/// The cells of an nx x ny grid and the group of floes each holds.
struct Layout {
    cells: Vec<Cell>,
    /// Largest spread of the yaws modulo pi/2 within a group, rad.
    spread: Real,
}

impl Layout {
    fn new(
        spec: &FieldSpec,
        floes: &[Floe],
        by_phase: &[usize],
        nx: usize,
        ny: usize,
        seed: u64,
    ) -> Self {
        let size = spec.area.max - spec.area.min;
        let mut boxes: Vec<Aabb2> = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let lo = Point2::new(
                    spec.area.min.x + size.x * i as Real / nx as Real,
                    spec.area.min.y + size.y * j as Real / ny as Real,
                );
                let hi = Point2::new(
                    if i + 1 == nx {
                        spec.area.max.x
                    } else {
                        spec.area.min.x + size.x * (i + 1) as Real / nx as Real
                    },
                    if j + 1 == ny {
                        spec.area.max.y
                    } else {
                        spec.area.min.y + size.y * (j + 1) as Real / ny as Real
                    },
                );
                boxes.push(Aabb2::new(lo, hi));
            }
        }
        SeededRng::new(seed).shuffle(&mut boxes);
        let total: Real = floes.iter().map(|f| f.rect.area()).sum();
        let mut cells = Vec::with_capacity(boxes.len());
        let mut spread: Real = 0.0;
        let (mut next, mut ice) = (0, 0.0);
        let n = boxes.len();
        for (k, cell) in boxes.into_iter().enumerate() {
            let share = total * (k + 1) as Real / n as Real;
            let mut members = Vec::new();
            while next < by_phase.len() {
                let a = floes[by_phase[next]].rect.area();
                if k + 1 < n && ice + 0.5 * a > share {
                    break;
                }
                members.push(by_phase[next]);
                ice += a;
                next += 1;
            }
            let (lo, hi) = match (members.first(), members.last()) {
                (Some(&a), Some(&b)) => (floes[a].phase, floes[b].phase),
                _ => (0.0, 0.0),
            };
            spread = spread.max(hi - lo);
            cells.push(Cell {
                bounds: cell,
                angle: 0.5 * (lo + hi),
                members,
                seed: seed.wrapping_add((k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15)),
            });
        }
        Layout { cells, spread }
    }
}

/// One domain: its cell, the orientation of its rows and its floes.
struct Cell {
    bounds: Aabb2,
    angle: Real,
    members: Vec<usize>,
    /// Seed of the draw of the rows' bins.
    seed: u64,
}

impl Cell {
    fn min_side(&self, floes: &[Floe]) -> Real {
        self.members
            .iter()
            .map(|&k| 2.0 * floes[k].rect.half_extents.min())
            .fold(Real::INFINITY, Real::min)
    }

    /// Rows of the cell's floes with `sigma` of extra spacing: the centres of those placed,
    /// and those that did not fit.
    fn pack(
        &self,
        spec: &FieldSpec,
        floes: &[Floe],
        sigma: Real,
    ) -> (Vec<(usize, Point2)>, Vec<usize>) {
        let gap = spec.min_gap_m;
        let (s, c) = self.angle.sin_cos();
        let (e1, e2) = (Vector2::new(c, s), Vector2::new(-s, c));
        let to_uv = |p: Point2| Point2::new(p.coords.dot(&e1), p.coords.dot(&e2));
        let b = &self.bounds;
        let corners = [
            to_uv(b.min),
            to_uv(Point2::new(b.max.x, b.min.y)),
            to_uv(b.max),
            to_uv(Point2::new(b.min.x, b.max.y)),
        ];
        let v_min = corners.iter().map(|p| p.y).fold(Real::INFINITY, Real::min);
        let v_max = corners
            .iter()
            .map(|p| p.y)
            .fold(Real::NEG_INFINITY, Real::max);
        // The u-interval of the cell along the line v (a convex quadrilateral).
        let u_range = |v: Real| -> Option<(Real, Real)> {
            let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
            for k in 0..4 {
                let (p, q) = (corners[k], corners[(k + 1) % 4]);
                if (p.y - v) * (q.y - v) <= 0.0 && p.y != q.y {
                    let u = p.x + (v - p.y) / (q.y - p.y) * (q.x - p.x);
                    lo = lo.min(u);
                    hi = hi.max(u);
                }
            }
            (lo <= hi).then_some((lo, hi))
        };
        // Each floe's bounding box in the (e1, e2) frame.
        let extent = |f: &Floe| -> Vector2 {
            let [u, v] = f.axes;
            let h = f.rect.half_extents;
            Vector2::new(
                h.x * u.dot(&e1).abs() + h.y * v.dot(&e1).abs(),
                h.x * u.dot(&e2).abs() + h.y * v.dot(&e2).abs(),
            )
        };
        // The floes by nominal height across the rows (the side along e2 before the small
        // turn within the domain), tallest bin first, each bin tallest first.
        let mut bins: Vec<(Real, Vec<(usize, Vector2)>)> = Vec::new();
        for &k in &self.members {
            let f = &floes[k];
            let sides = 2.0 * f.rect.half_extents;
            let nominal = if f.yaw >= std::f64::consts::FRAC_PI_2 {
                sides.x
            } else {
                sides.y
            };
            let item = (k, extent(f));
            match bins.iter_mut().find(|b| b.0 == nominal) {
                Some(bin) => bin.1.push(item),
                None => bins.push((nominal, vec![item])),
            }
        }
        bins.sort_by(|a, b| b.0.total_cmp(&a.0));
        for bin in &mut bins {
            bin.1
                .sort_by(|a, b| b.1.y.total_cmp(&a.1.y).then(a.0.cmp(&b.0)));
        }
        let row_gap = gap * std::f64::consts::SQRT_2 + TOLERANCE_M + sigma;
        let mut placed: Vec<(usize, Point2)> = Vec::with_capacity(self.members.len());
        // The narrowest and lowest floes of the cell (those left can only be wider, higher).
        let all = || bins.iter().flat_map(|b| b.1.iter());
        let narrowest = all().map(|r| 2.0 * r.1.x).fold(Real::INFINITY, Real::min);
        let lowest = all().map(|r| 2.0 * r.1.y).fold(Real::INFINITY, Real::min);
        let mut rng = SeededRng::new(self.seed);
        let mut v = v_min + TOLERANCE_M;
        loop {
            // A row of the floes of one bin, drawn in proportion to the ice each has left
            // among those that still fit under the cell's top, so that sizes mix over the
            // cell; the row is as high as that bin's highest floe.
            let fitting: Vec<usize> = (0..bins.len())
                .filter(|&b| bins[b].1.first().is_some_and(|f| v + 2.0 * f.1.y <= v_max))
                .collect();
            let weight = |b: usize| -> Real { bins[b].1.iter().map(|r| r.1.x * r.1.y).sum() };
            let total: Real = fitting.iter().map(|&b| weight(b)).sum();
            if fitting.is_empty() {
                break;
            }
            let mut draw = rng.uniform() * total;
            let mut chosen = fitting[fitting.len() - 1];
            for &b in &fitting {
                if draw < weight(b) {
                    chosen = b;
                    break;
                }
                draw -= weight(b);
            }
            let height = 2.0 * bins[chosen].1[0].1.y;
            let range = match (u_range(v), u_range(v + height)) {
                (Some(r0), Some(r1)) => {
                    Some((r0.0.max(r1.0) + TOLERANCE_M, r0.1.min(r1.1) - TOLERANCE_M))
                }
                _ => None,
            };
            let mut row: Vec<(usize, Point2)> = Vec::new();
            if let Some((ua, ub)) = range.filter(|(ua, ub)| ub - ua >= narrowest) {
                // The chosen bin first, then the lower bins to fill the row's end.
                let order = std::iter::once(chosen)
                    .chain((0..bins.len()).filter(|&b| b != chosen && bins[b].0 < bins[chosen].0));
                for b in order.collect::<Vec<_>>() {
                    let mut rest = Vec::with_capacity(bins[b].1.len());
                    let items = std::mem::take(&mut bins[b].1);
                    for (n, &(k, half)) in items.iter().enumerate() {
                        let end = row.last().map_or(ua, |r| r.1.x);
                        if ub - end < 0.5 * narrowest {
                            // Not even the narrowest floe fits any more (a floe's centre
                            // comes after the centre of the floe before it).
                            rest.extend_from_slice(&items[n..]);
                            break;
                        }
                        if 2.0 * half.y > height {
                            rest.push((k, half));
                            continue;
                        }
                        let vc = v + half.y;
                        // The discs inscribed in two floes that do not overlap do not
                        // either.
                        if let Some(&(j, cj)) = row.last() {
                            let reach =
                                floes[j].rect.half_extents.min() + floes[k].rect.half_extents.min();
                            let dv = vc - cj.y;
                            if cj.x + (reach * reach - dv * dv).max(0.0).sqrt() + half.x > ub {
                                rest.push((k, half));
                                continue;
                            }
                        }
                        let mut uc = ua + half.x;
                        for &(j, cj) in row.iter().rev().take(ROW_LOOKBACK) {
                            uc = uc
                                .max(separation(&floes[j], cj, &floes[k], vc, e1, e2, gap) + sigma);
                        }
                        if uc + half.x <= ub {
                            row.push((k, Point2::new(uc, vc)));
                        } else {
                            rest.push((k, half));
                        }
                    }
                    bins[b].1 = rest;
                }
            }
            if row.is_empty() {
                v += 0.25 * lowest;
            } else {
                placed.extend(
                    row.into_iter()
                        .map(|(k, p)| (k, Point2::from(e1 * p.x + e2 * p.y))),
                );
                v += height + row_gap;
            }
        }
        let mut left: Vec<usize> = bins.into_iter().flat_map(|b| b.1).map(|(k, _)| k).collect();
        left.sort_unstable();
        (placed, left)
    }
}

/// The smallest u (along `e1`) of the centre of `b` at v = `vb` (along `e2`) that the
/// separating-axis test with `gap` (plus the tolerance) puts clear of `a`, centred at (u, v)
/// = `ca`: along each edge normal n (oriented so that n . e1 > 0), b clears a once
/// (centre_b - centre_a) . n reaches the sum of their projection radii plus the gap.
fn separation(
    a: &Floe,
    ca: Point2,
    b: &Floe,
    vb: Real,
    e1: Vector2,
    e2: Vector2,
    gap: Real,
) -> Real {
    let (axes_a, axes_b) = (a.axes, b.axes);
    let radius = |h: &Vector2, [u, v]: &[Vector2; 2], n: &Vector2| {
        h.x * n.dot(u).abs() + h.y * n.dot(v).abs()
    };
    let mut best = Real::INFINITY;
    for axis in [axes_a[0], axes_a[1], axes_b[0], axes_b[1]] {
        let k = axis.dot(&e1);
        if k.abs() < 1e-6 {
            continue;
        }
        let n = if k > 0.0 { axis } else { -axis };
        let k = k.abs();
        let reach =
            radius(&a.rect.half_extents, &axes_a, &n) + radius(&b.rect.half_extents, &axes_b, &n);
        // (u_b - u_a) e1 . n + (vb - v_a) e2 . n >= reach + gap + tolerance.
        let u = ca.x + (reach + gap + TOLERANCE_M - (vb - ca.y) * e2.dot(&n)) / k;
        best = best.min(u);
    }
    best
}

/// No two floes closer than the gap by the separating-axis test, every floe inside the area.
fn is_valid(spec: &FieldSpec, floes: &[GeneratedFloe]) -> bool {
    let area = &spec.area;
    let inside = floes.iter().all(|f| {
        let b = f.rect.aabb();
        b.min.x >= area.min.x
            && b.max.x <= area.max.x
            && b.min.y >= area.min.y
            && b.max.y <= area.max.y
    });
    if !inside {
        return false;
    }
    let gap = spec.min_gap_m;
    let diagonal = floes
        .iter()
        .map(|f| 2.0 * f.rect.half_extents.norm())
        .fold(0.0, Real::max);
    let mut grid = Grid::new(*area, diagonal + 1.5 * gap);
    for (i, f) in floes.iter().enumerate() {
        grid.insert(i, &f.rect.centre);
    }
    let mut neighbours = Vec::new();
    for (i, f) in floes.iter().enumerate() {
        grid.neighbours(&f.rect.centre, &mut neighbours);
        for &j in &neighbours {
            let j = j as usize;
            if j > i && f.rect.penetration(&floes[j].rect, gap).is_some() {
                return false;
            }
        }
    }
    true
}
