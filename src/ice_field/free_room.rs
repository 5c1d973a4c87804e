//! The room left between placed floes: the lattice of generation points with each point's
//! clearance, the grid of floe centres, and the random search of a free centre for one floe,
//! shared by the random stage (`packing.rs`) and the ordered domains' left-over floes
//! (`domains.rs`).

use super::counts::FloeClass;
use super::field::{FieldSpec, GeneratedFloe};
use crate::geometry::{Aabb2, OrientedRect};
use crate::math::{Point2, Real, Vector2};
use crate::rng::SeededRng;

/// Allowance for the single-precision clearances of the lattice, m: the clearance tests
/// err on the side of keeping a candidate (necessary test) or of running the exact test
/// (sufficient test).
const CLEARANCE_TOLERANCE_M: Real = 1e-6;
/// Random tries per floe when the ordered-domain stage places its left-over floes in the gaps.
pub const GAP_TRIES_PER_FLOE: usize = 2000;

/// Places the `extra` floes (id, class, yaw; a class's floes together) in the free room of
/// `field` by the random search of the random stage, without relaxation; returns the ids of
/// those that found no room.
pub(super) fn insert_floes(
    spec: &FieldSpec,
    field: &mut Vec<GeneratedFloe>,
    extra: &[(usize, usize, Real)],
    seed: u64,
) -> Vec<usize> {
    if extra.is_empty() {
        return Vec::new();
    }
    let mut rng = SeededRng::new(seed ^ GAP_STREAM);
    let gap = spec.min_gap_m;
    let max_half_diagonal = spec
        .classes
        .iter()
        .map(|c| 0.5 * c.length_m.hypot(c.width_m))
        .fold(0.0, Real::max);
    let cap = max_half_diagonal + gap;
    let mut grid = Grid::new(spec.area, 2.0 * max_half_diagonal + 1.5 * gap);
    let mut lattice = Lattice::new(spec.area, spec.lattice_spacing_m);
    for (i, f) in field.iter().enumerate() {
        lattice.record(&f.rect, cap);
        grid.insert(i, &f.rect.centre);
    }
    let mut neighbours = Vec::new();
    let mut unplaced = Vec::new();
    let mut candidates: Vec<usize> = Vec::new();
    let mut current_class = usize::MAX;
    for &(id, class, yaw) in extra {
        let c = &spec.classes[class];
        let inner_radius = 0.5 * c.length_m.min(c.width_m);
        if class != current_class {
            current_class = class;
            let shrunk = Aabb2::new(
                spec.area.min + Vector2::repeat(inner_radius),
                spec.area.max - Vector2::repeat(inner_radius),
            );
            candidates = lattice.points_with_clearance(&shrunk, inner_radius + gap);
        }
        let shape = OrientedRect::new(Point2::origin(), c.length_m, c.width_m, yaw);
        let region = centre_region(&spec.area, &shape);
        let found = Room {
            lattice: &lattice,
            grid: &grid,
            floes: field,
            gap,
        }
        .search(
            &mut rng,
            &mut candidates,
            c,
            &shape,
            &region,
            GAP_TRIES_PER_FLOE,
            &mut neighbours,
        )
        .free;
        match found {
            Some(centre) => {
                let rect = OrientedRect { centre, ..shape };
                lattice.record(&rect, cap);
                grid.insert(field.len(), &centre);
                field.push(GeneratedFloe { id, class, rect });
            }
            None => unplaced.push(id),
        }
    }
    unplaced
}

/// Seed offset of the gap search's random stream.
const GAP_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// The region the centre of `shape` may take so that the whole floe lies in `area`.
pub(super) fn centre_region(area: &Aabb2, shape: &OrientedRect) -> Aabb2 {
    let h = shape.aabb_half_extents();
    Aabb2::new(area.min + h, area.max - h)
}

fn region_contains(region: &Aabb2, p: &Point2) -> bool {
    p.x >= region.min.x && p.x <= region.max.x && p.y >= region.min.y && p.y <= region.max.y
}

pub(super) fn clamp_into(region: &Aabb2, p: Point2) -> Point2 {
    Point2::new(
        p.x.clamp(region.min.x, region.max.x.max(region.min.x)),
        p.y.clamp(region.min.y, region.max.y.max(region.min.y)),
    )
}

/// The placed floes, as the random search sees them.
pub(super) struct Room<'a> {
    pub(super) lattice: &'a Lattice,
    pub(super) grid: &'a Grid,
    pub(super) floes: &'a [GeneratedFloe],
    /// Least clearance between floes, m.
    pub(super) gap: Real,
}

/// What a random search found for one floe.
pub(super) struct Search {
    /// A centre where the floe overlaps nothing.
    pub(super) free: Option<Point2>,
    /// Else the centre tried where it overlapped least, with its overlap depth, m.
    pub(super) least_overlap: Option<(Real, Point2)>,
}

impl Room<'_> {
    /// Tries up to `max_tries` random points of `candidates` (lattice points that admitted
    /// the inner disc of `class`) as centres of `shape` (a floe of `class`) inside `region`,
    /// until one is free. A point whose clearance no longer admits the inner disc is dropped
    /// from `candidates` without counting as a try.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn search(
        &self,
        rng: &mut SeededRng,
        candidates: &mut Vec<usize>,
        class: &FloeClass,
        shape: &OrientedRect,
        region: &Aabb2,
        max_tries: usize,
        scratch: &mut Vec<u32>,
    ) -> Search {
        let inner_radius = 0.5 * class.length_m.min(class.width_m);
        let outer_radius = 0.5 * class.length_m.hypot(class.width_m);
        let gap = self.gap;
        let mut least: Option<(Real, Point2)> = None;
        let mut tries = 0;
        while tries < max_tries && !candidates.is_empty() {
            let k = rng.below(candidates.len());
            let point = candidates[k];
            let clearance = self.lattice.clearance(point);
            // A floe centred at p contains the disc of its inner radius around p, so any
            // other floe within inner radius + gap of p rules p out for this class.
            if clearance < inner_radius + gap - CLEARANCE_TOLERANCE_M {
                candidates.swap_remove(k);
                continue;
            }
            tries += 1;
            let p = self.lattice.point(point);
            if !region_contains(region, &p) {
                continue;
            }
            // ... and a floe whose outer radius fits is free without further test.
            let depth = if clearance >= outer_radius + gap + CLEARANCE_TOLERANCE_M {
                0.0
            } else {
                let rect = OrientedRect {
                    centre: p,
                    ..*shape
                };
                let bound = least.map_or(Real::INFINITY, |b| b.0);
                overlap_depth(&rect, self.floes, self.grid, gap, bound, scratch)
            };
            if depth == 0.0 {
                return Search {
                    free: Some(p),
                    least_overlap: None,
                };
            }
            if least.is_none_or(|b| depth < b.0) {
                least = Some((depth, p));
            }
        }
        Search {
            free: None,
            least_overlap: least,
        }
    }
}

/// Sum of the penetration depths of `rect` against the placed floes, stopping early once it
/// exceeds `bound`; 0 when it is free.
pub(super) fn overlap_depth(
    rect: &OrientedRect,
    floes: &[GeneratedFloe],
    grid: &Grid,
    gap: Real,
    bound: Real,
    scratch: &mut Vec<u32>,
) -> Real {
    grid.neighbours(&rect.centre, scratch);
    let aabb = rect.aabb();
    let mut depth = 0.0;
    for &j in scratch.iter() {
        let other = &floes[j as usize].rect;
        let o = other.aabb();
        let separated_by_aabb = o.min.x >= aabb.max.x + gap
            || aabb.min.x >= o.max.x + gap
            || o.min.y >= aabb.max.y + gap
            || aabb.min.y >= o.max.y + gap;
        if separated_by_aabb {
            continue;
        }
        if let Some(p) = rect.penetration(other, gap) {
            depth += p.depth;
            if depth >= bound {
                return depth;
            }
        }
    }
    depth
}

/// Uniform cells holding floe ids by the cell of their centre. With a cell side of at least
/// the largest floe diagonal plus the gap, every floe that can touch a given one has its
/// centre in the 3 x 3 block of cells around that one's centre.
pub(super) struct Grid {
    origin: Point2,
    cell: Real,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    pub(super) fn new(area: Aabb2, cell: Real) -> Self {
        let size = area.max - area.min;
        let nx = ((size.x / cell).ceil() as usize).max(1);
        let ny = ((size.y / cell).ceil() as usize).max(1);
        Grid {
            origin: area.min,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        }
    }

    fn cell_of(&self, p: &Point2) -> (usize, usize) {
        let d = (p - self.origin) / self.cell;
        let clamp = |v: Real, n: usize| (v.max(0.0) as usize).min(n - 1);
        (clamp(d.x, self.nx), clamp(d.y, self.ny))
    }

    pub(super) fn insert(&mut self, id: usize, p: &Point2) {
        let (i, j) = self.cell_of(p);
        self.cells[j * self.nx + i].push(id as u32);
    }

    pub(super) fn relocate(&mut self, id: usize, from: &Point2, to: &Point2) {
        let (a, b) = (self.cell_of(from), self.cell_of(to));
        if a == b {
            return;
        }
        let cell = &mut self.cells[a.1 * self.nx + a.0];
        if let Some(k) = cell.iter().position(|&x| x as usize == id) {
            cell.remove(k);
        }
        self.insert(id, to);
    }

    /// Ids in the 3 x 3 block of cells around `p`, in a fixed order.
    pub(super) fn neighbours(&self, p: &Point2, out: &mut Vec<u32>) {
        out.clear();
        let (ci, cj) = self.cell_of(p);
        for j in cj.saturating_sub(1)..=(cj + 1).min(self.ny - 1) {
            for i in ci.saturating_sub(1)..=(ci + 1).min(self.nx - 1) {
                out.extend_from_slice(&self.cells[j * self.nx + i]);
            }
        }
    }
}

/// The lattice of generation points, with each point's clearance: its distance to the
/// nearest floe placed so far (0 inside a floe), kept exact up to a cap that only decreases.
pub(super) struct Lattice {
    origin: Point2,
    spacing: Real,
    pub(super) nx: usize,
    ny: usize,
    clearance: Vec<f32>,
}

impl Lattice {
    pub(super) fn new(area: Aabb2, spacing: Real) -> Self {
        let size = area.max - area.min;
        let nx = ((size.x / spacing).floor() as usize).max(1);
        let ny = ((size.y / spacing).floor() as usize).max(1);
        Lattice {
            origin: area.min,
            spacing,
            nx,
            ny,
            clearance: vec![f32::INFINITY; nx * ny],
        }
    }

    pub(super) fn point(&self, index: usize) -> Point2 {
        let (i, j) = (index % self.nx, index / self.nx);
        self.origin
            + Vector2::new(
                (i as Real + 0.5) * self.spacing,
                (j as Real + 0.5) * self.spacing,
            )
    }

    pub(super) fn clearance(&self, index: usize) -> Real {
        Real::from(self.clearance[index])
    }

    /// Inclusive index ranges of the points inside `region`, if any.
    #[allow(clippy::type_complexity)]
    pub(super) fn index_ranges(&self, region: &Aabb2) -> Option<((usize, usize), (usize, usize))> {
        let first = |lo: Real, origin: Real| ((lo - origin) / self.spacing - 0.5).ceil().max(0.0);
        let last = |hi: Real, origin: Real, n: usize| {
            ((hi - origin) / self.spacing - 0.5)
                .floor()
                .min(n as Real - 1.0)
        };
        let (i0, i1) = (
            first(region.min.x, self.origin.x),
            last(region.max.x, self.origin.x, self.nx),
        );
        let (j0, j1) = (
            first(region.min.y, self.origin.y),
            last(region.max.y, self.origin.y, self.ny),
        );
        if i1 < i0 || j1 < j0 {
            return None;
        }
        Some(((i0 as usize, i1 as usize), (j0 as usize, j1 as usize)))
    }

    /// Indices of the points in `region` whose clearance is at least `min_clearance`.
    pub(super) fn points_with_clearance(&self, region: &Aabb2, min_clearance: Real) -> Vec<usize> {
        let Some(((i0, i1), (j0, j1))) = self.index_ranges(region) else {
            return Vec::new();
        };
        let threshold = (min_clearance - CLEARANCE_TOLERANCE_M) as f32;
        let mut out = Vec::new();
        for j in j0..=j1 {
            let row = j * self.nx;
            out.extend((row + i0..=row + i1).filter(|&k| self.clearance[k] >= threshold));
        }
        out
    }

    /// Lowers the clearances of the points within `cap` of the new floe `rect`.
    pub(super) fn record(&mut self, rect: &OrientedRect, cap: Real) {
        let reach = rect.aabb_half_extents() + Vector2::repeat(cap);
        let zone = Aabb2::new(rect.centre - reach, rect.centre + reach);
        let Some(((i0, i1), (j0, j1))) = self.index_ranges(&zone) else {
            return;
        };
        let [u, v] = rect.axes();
        let h = rect.half_extents;
        let first = self.point(j0 * self.nx + i0) - rect.centre;
        for j in j0..=j1 {
            let dy0 = first.y + (j - j0) as Real * self.spacing;
            let row = &mut self.clearance[j * self.nx + i0..=j * self.nx + i1];
            for (n, c) in row.iter_mut().enumerate() {
                let dx0 = first.x + n as Real * self.spacing;
                let along = ((dx0 * u.x + dy0 * u.y).abs() - h.x).max(0.0);
                let across = ((dx0 * v.x + dy0 * v.y).abs() - h.y).max(0.0);
                let dist = (along * along + across * across).sqrt() as f32;
                if dist < *c {
                    *c = dist;
                }
            }
        }
    }
}
