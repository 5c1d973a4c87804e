//! Broad phase: a uniform cell list builds a Verlet neighbour list (every pair closer than
//! r_i + r_j + skin, each row's neighbours in increasing index): a full list stores each pair
//! in both spheres' rows, a half list only in the lower one's. The
//! list is rebuilt only when some sphere has moved more than half the skin since the last build,
//! so between builds no contact can be missed. The tangential history of each contact lives in
//! the list's slot for that pair and is carried over to the new list at a rebuild.

use std::ops::Range;

use rayon::prelude::*;

use super::slices::disjoint_mut;

use crate::math::{Real, Vector3};

/// The part of a list to build (see [`NeighbourList::rebuild_rows`]): sorted, disjoint index
/// ranges.
#[derive(Clone, Copy, Debug)]
pub struct Part<'a> {
    /// The rows built.
    pub rows: &'a [Range<usize>],
    /// The entries that may be within reach of a row built.
    pub entries: &'a [Range<usize>],
}

/// A list entry whose neighbour's row does not list the entry's own sphere or floe (see
/// [`NeighbourList::mirrors`]).
pub const NO_MIRROR: u32 = u32::MAX;

/// Neighbour list in compressed rows: the neighbours of sphere `i` are
/// `index[offsets[i]..offsets[i + 1]]`, each slot with a contact history of type `H`
/// (a tangential spring for spheres; several for plates).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList<H = Vector3> {
    /// Row starts, one more than the sphere count.
    pub offsets: Vec<usize>,
    /// Neighbour indices.
    pub index: Vec<u32>,
    /// Contact history of each slot.
    pub history: Vec<H>,
    /// Positions at the last build.
    pub built_at: Vec<Vector3>,
    /// Verlet skin, m.
    pub skin: Real,
    /// Number of builds so far.
    pub builds: usize,
}

impl<H: Clone + Default + Send + Sync> NeighbourList<H> {
    /// An empty list with `skin` (m).
    pub fn new(skin: Real) -> Self {
        NeighbourList {
            offsets: Vec::new(),
            index: Vec::new(),
            history: Vec::new(),
            built_at: Vec::new(),
            skin,
            builds: 0,
        }
    }

    /// For each entry (i, j), the position of the entry (j, i) in j's row, or [`NO_MIRROR`]
    /// where j's row does not list i (a partial build gave j no row: it was asleep). The rows
    /// are ascending, so each is found by bisection.
    pub fn mirrors(&self) -> Vec<u32> {
        let (offsets, index) = (&self.offsets, &self.index);
        (0..offsets.len().saturating_sub(1))
            .into_par_iter()
            .flat_map_iter(|i| {
                (offsets[i]..offsets[i + 1]).map(move |e| {
                    let j = index[e] as usize;
                    index[offsets[j]..offsets[j + 1]]
                        .binary_search(&(i as u32))
                        .map_or(NO_MIRROR, |at| (offsets[j] + at) as u32)
                })
            })
            .collect()
    }

    /// Whether some sphere moved more than skin/2 since the last build (or there was none).
    pub fn needs_rebuild(&self, x: &[Vector3]) -> bool {
        if self.built_at.len() != x.len() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        x.par_iter()
            .zip(self.built_at.par_iter())
            .any(|(a, b)| (a - b).norm_squared() > limit)
    }

    /// [`Self::needs_rebuild`] for a list whose other entries have not moved since the last
    /// check: only the ranges `moved` of `x` are looked at.
    pub fn needs_rebuild_of(&self, x: &[Vector3], moved: &[Range<usize>]) -> bool {
        if self.built_at.len() != x.len() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        moved.par_iter().any(|r| {
            x[r.clone()]
                .iter()
                .zip(&self.built_at[r.clone()])
                .any(|(a, b)| (a - b).norm_squared() > limit)
        })
    }

    /// Rebuilds the list for positions `x` and radii `r`, keeping the history of every pair
    /// that stays listed. `same_body(i, j)` excludes pairs of one rigid body.
    pub fn rebuild(
        &mut self,
        x: &[Vector3],
        r: &[Real],
        same_body: impl Fn(usize, usize) -> bool + Sync,
    ) {
        self.rebuild_rows(x, r, same_body, None);
    }

    /// [`Self::rebuild`] as a half list: each pair only in the row of its lower index.
    pub fn rebuild_half(&mut self, x: &[Vector3], r: &[Real]) {
        self.rebuild_rows(x, r, |i, j| j < i, None);
    }

    /// [`Self::rebuild`] for part of the entries: only the rows of `part.rows` are built (the
    /// others are left empty), from the neighbours among `part.entries` (which must hold every
    /// entry that may be within reach of a row built). A list for the moving part of a field
    /// at rest elsewhere: only the built rows' positions are recorded for the next check.
    pub fn rebuild_rows(
        &mut self,
        x: &[Vector3],
        r: &[Real],
        same_body: impl Fn(usize, usize) -> bool + Sync,
        part: Option<Part<'_>>,
    ) {
        let rows = part.map(|p| p.rows);
        let n = x.len();
        let r_max = r.iter().cloned().fold(0.0, Real::max);
        let cell = (2.0 * r_max + self.skin).max(1e-12);
        // The region searched: around the rows built, everything within reach of them.
        let mut lo = Vector3::repeat(Real::INFINITY);
        let mut hi = Vector3::repeat(Real::NEG_INFINITY);
        let all = std::iter::once(0..n).collect::<Vec<_>>();
        let built: &[Range<usize>] = rows.unwrap_or(&all);
        for range in built {
            for p in &x[range.clone()] {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        }
        if lo.x > hi.x {
            lo = Vector3::zeros();
            hi = Vector3::zeros();
        }
        if rows.is_some() {
            lo -= Vector3::repeat(cell);
            hi += Vector3::repeat(cell);
        }
        let dims = ((hi - lo) / cell).map(|d| (d.floor() as usize) + 1);
        let inside = |p: &Vector3| (0..3).all(|d| p[d] >= lo[d] && p[d] <= hi[d]);
        let cell_of = |p: &Vector3| -> [usize; 3] {
            let d = (p - lo) / cell;
            [
                (d.x.max(0.0) as usize).min(dims.x - 1),
                (d.y.max(0.0) as usize).min(dims.y - 1),
                (d.z.max(0.0) as usize).min(dims.z - 1),
            ]
        };
        let flat = |c: [usize; 3]| (c[2] * dims.y + c[1]) * dims.x + c[0];
        // Counting sort of the spheres in the region by cell.
        let n_cells = dims.x * dims.y * dims.z;
        let binned: Vec<(u32, usize)> = match part {
            None => x
                .iter()
                .enumerate()
                .map(|(i, p)| (i as u32, flat(cell_of(p))))
                .collect(),
            Some(Part { entries, .. }) => entries
                .iter()
                .flat_map(|e| e.clone())
                .filter(|&i| inside(&x[i]))
                .map(|i| (i as u32, flat(cell_of(&x[i]))))
                .collect(),
        };
        let mut start = vec![0usize; n_cells + 1];
        for &(_, c) in &binned {
            start[c + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0u32; binned.len()];
        for &(i, c) in &binned {
            sorted[fill[c]] = i;
            fill[c] += 1;
        }
        let skin = self.skin;
        let row_of = |i: usize| {
            let c = cell_of(&x[i]);
            let mut row = Vec::new();
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                        if q.iter().any(|&v| v < 0)
                            || q[0] >= dims.x as i64
                            || q[1] >= dims.y as i64
                            || q[2] >= dims.z as i64
                        {
                            continue;
                        }
                        let f = flat([q[0] as usize, q[1] as usize, q[2] as usize]);
                        for &j in &sorted[start[f]..start[f + 1]] {
                            let j = j as usize;
                            if j == i || same_body(i, j) {
                                continue;
                            }
                            let cut = r[i] + r[j] + skin;
                            if (x[i] - x[j]).norm_squared() < cut * cut {
                                row.push(j as u32);
                            }
                        }
                    }
                }
            }
            row.sort_unstable();
            row
        };
        let built_rows: Vec<Vec<u32>> = built
            .par_iter()
            .flat_map_iter(|range| range.clone())
            .map(row_of)
            .collect();
        // Row starts: the rows not built are empty.
        let mut lens = vec![0usize; n];
        for (i, row) in built.iter().flat_map(|r| r.clone()).zip(&built_rows) {
            lens[i] = row.len();
        }
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut total = 0;
        for len in lens {
            total += len;
            offsets.push(total);
        }
        let index: Vec<u32> = built_rows.concat();
        // Carry the history over, row by row (both rows sorted: a merge).
        let mut history = vec![H::default(); index.len()];
        if self.offsets.len() == n + 1 {
            let (old_off, old_idx, old_hist) = (&self.offsets, &self.index, &self.history);
            let rows_mut = disjoint_mut(
                &mut history,
                built.iter().map(|r| offsets[r.start]..offsets[r.end]),
            );
            built
                .par_iter()
                .zip(rows_mut)
                .with_min_len(16)
                .for_each(|(range, rows)| {
                    let base = offsets[range.start];
                    for i in range.clone() {
                        let new = &index[offsets[i]..offsets[i + 1]];
                        let row = &mut rows[offsets[i] - base..offsets[i + 1] - base];
                        let (o0, o1) = (old_off[i], old_off[i + 1]);
                        let old = &old_idx[o0..o1];
                        let (mut a, mut b) = (0, 0);
                        while a < new.len() && b < old.len() {
                            match new[a].cmp(&old[b]) {
                                std::cmp::Ordering::Less => a += 1,
                                std::cmp::Ordering::Greater => b += 1,
                                std::cmp::Ordering::Equal => {
                                    row[a] = old_hist[o0 + b].clone();
                                    a += 1;
                                    b += 1;
                                }
                            }
                        }
                    }
                });
        }
        self.offsets = offsets;
        self.index = index;
        self.history = history;
        if self.built_at.len() == n {
            for range in built {
                self.built_at[range.clone()].copy_from_slice(&x[range.clone()]);
            }
        } else {
            self.built_at = x.to_vec();
        }
        self.builds += 1;
    }

    /// Replaces the rows of the spheres in `rows` (sorted, disjoint ranges) by `new_rows`,
    /// one per sphere in order, each in increasing index, with fresh histories; `at` are
    /// those spheres' positions, recorded as where their rows were built. The other rows and
    /// their histories are kept. Not a build: [`Self::builds`] is unchanged.
    pub fn replace_rows(&mut self, rows: &[Range<usize>], new_rows: &[Vec<u32>], at: &[Vector3]) {
        let n = self.offsets.len().saturating_sub(1);
        let replaced: usize = rows.iter().map(|r| r.len()).sum();
        assert!(
            new_rows.len() == replaced && at.len() == replaced && rows.iter().all(|r| r.end <= n),
            "one new row and one position per sphere replaced, within the list"
        );
        let old_off = std::mem::take(&mut self.offsets);
        let old_index = std::mem::take(&mut self.index);
        let old_history = std::mem::take(&mut self.history);
        let added: usize = new_rows.iter().map(Vec::len).sum();
        let removed: usize = rows.iter().map(|r| old_off[r.end] - old_off[r.start]).sum();
        let len = old_index.len() + added - removed;
        let (mut offsets, mut index, mut history) = (
            Vec::with_capacity(n + 1),
            Vec::with_capacity(len),
            Vec::with_capacity(len),
        );
        offsets.push(0);
        // The kept rows from `from` up to `to`, shifted as a block.
        let copy_kept = |from: usize,
                         to: usize,
                         offsets: &mut Vec<usize>,
                         index: &mut Vec<u32>,
                         history: &mut Vec<H>| {
            let shift = index.len() as isize - old_off[from] as isize;
            offsets.extend(
                old_off[from + 1..=to]
                    .iter()
                    .map(|&o| (o as isize + shift) as usize),
            );
            index.extend_from_slice(&old_index[old_off[from]..old_off[to]]);
            history.extend_from_slice(&old_history[old_off[from]..old_off[to]]);
        };
        let mut next = 0;
        let mut new = new_rows.iter();
        for r in rows {
            copy_kept(next, r.start, &mut offsets, &mut index, &mut history);
            for row in new.by_ref().take(r.len()) {
                debug_assert!(row.windows(2).all(|w| w[0] < w[1]));
                index.extend_from_slice(row);
                history.resize(index.len(), H::default());
                offsets.push(index.len());
            }
            next = r.end;
        }
        copy_kept(next, n, &mut offsets, &mut index, &mut history);
        self.offsets = offsets;
        self.index = index;
        self.history = history;
        let mut at = at.iter();
        for r in rows {
            for (b, a) in self.built_at[r.clone()].iter_mut().zip(at.by_ref()) {
                *b = *a;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_entry_mirrors_its_neighbours_entry_for_it_or_none() {
        // Rows: 0 lists 1 and 2, 1 lists 0, 2 (asleep at the build) lists nothing.
        let mut list = NeighbourList::<Vector3>::new(0.01);
        list.offsets = vec![0, 2, 3, 3];
        list.index = vec![1, 2, 0];
        assert_eq!(list.mirrors(), vec![2, NO_MIRROR, 0]);
    }

    /// Spheres of radius 0.01 m on a jittered 0.021 m grid in a 30 x 30 patch.
    fn patch() -> (Vec<Vector3>, Vec<Real>) {
        let x: Vec<Vector3> = (0..900)
            .map(|k| {
                let (i, j) = ((k % 30) as Real, (k / 30) as Real);
                let jitter = 0.0015 * ((k as Real * 1.7).sin());
                Vector3::new(0.021 * i + jitter, 0.021 * j - jitter, 0.0)
            })
            .collect();
        (x, vec![0.01; 900])
    }

    fn row(list: &NeighbourList, i: usize) -> &[u32] {
        &list.index[list.offsets[i]..list.offsets[i + 1]]
    }

    #[test]
    fn a_partial_build_gives_the_full_rows_of_its_part_and_keeps_histories() {
        let (x, r) = patch();
        let mut full = NeighbourList::<Vector3>::new(0.002);
        full.rebuild(&x, &r, |_, _| false);
        // Rows 100..160 and 400..430, from the entries 60..200 and 360..470 (all those within
        // reach: the grid is 30 wide).
        let rows = [100..160, 400..430];
        let entries = [60..200, 360..470];
        let mut part = NeighbourList::<Vector3>::new(0.002);
        part.rebuild(&x, &r, |_, _| false);
        let slot = part.offsets[120];
        part.history[slot] = Vector3::new(1.0, 2.0, 3.0);
        part.rebuild_rows(
            &x,
            &r,
            |_, _| false,
            Some(Part {
                rows: &rows,
                entries: &entries,
            }),
        );
        for i in 0..x.len() {
            if rows.iter().any(|g| g.contains(&i)) {
                assert_eq!(row(&part, i), row(&full, i), "row {i}");
                assert!(!row(&part, i).is_empty());
            } else {
                assert!(row(&part, i).is_empty(), "row {i} should be empty");
            }
        }
        // The first slot of row 120 is the same pair as before: its history is kept.
        assert_eq!(part.history[part.offsets[120]], Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(part.builds, 2);
    }

    #[test]
    fn a_half_list_holds_each_pair_of_the_full_list_once_in_its_lower_row() {
        let (x, r) = patch();
        let mut full = NeighbourList::<Vector3>::new(0.002);
        full.rebuild(&x, &r, |_, _| false);
        let mut half = NeighbourList::<Vector3>::new(0.002);
        half.rebuild_half(&x, &r);
        for i in 0..x.len() {
            let upper: Vec<u32> = row(&full, i)
                .iter()
                .copied()
                .filter(|&j| j as usize > i)
                .collect();
            assert_eq!(row(&half, i), upper.as_slice(), "row {i}");
        }
        assert_eq!(2 * half.index.len(), full.index.len());
        // A rebuild keeps a pair's history in its slot.
        let slot = half.offsets[450];
        half.history[slot] = Vector3::new(1.0, 2.0, 3.0);
        half.rebuild_half(&x, &r);
        assert_eq!(half.history[half.offsets[450]], Vector3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn replaced_rows_are_the_built_ones_and_the_others_keep_their_histories() {
        let (x, r) = patch();
        let mut full = NeighbourList::<Vector3>::new(0.002);
        full.rebuild(&x, &r, |_, _| false);
        // A list missing rows 100..160 and 400..430, with a history on rows 90 and 500.
        let built = [0..100, 160..400, 430..900];
        let mut part = NeighbourList::<Vector3>::new(0.002);
        part.rebuild(&x, &r, |_, _| false);
        part.rebuild_rows(
            &x,
            &r,
            |_, _| false,
            Some(Part {
                rows: &built,
                entries: std::slice::from_ref(&(0..900)),
            }),
        );
        part.history[part.offsets[90]] = Vector3::new(1.0, 2.0, 3.0);
        part.history[part.offsets[500] + 1] = Vector3::new(4.0, 5.0, 6.0);
        let missing = [100..160, 400..430];
        let rows: Vec<Vec<u32>> = missing
            .iter()
            .flat_map(|m| m.clone())
            .map(|i| row(&full, i).to_vec())
            .collect();
        let at: Vec<Vector3> = missing.iter().flat_map(|m| x[m.clone()].to_vec()).collect();
        part.replace_rows(&missing, &rows, &at);
        assert_eq!(part.offsets, full.offsets);
        assert_eq!(part.index, full.index);
        assert_eq!(part.history[part.offsets[90]], Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(
            part.history[part.offsets[500] + 1],
            Vector3::new(4.0, 5.0, 6.0)
        );
        let set = part
            .history
            .iter()
            .filter(|h| **h != Vector3::zeros())
            .count();
        assert_eq!(set, 2, "the new rows start with no history");
        assert_eq!(part.builds, 2, "a replacement is not a build");
    }
}
