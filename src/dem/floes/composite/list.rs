//! The composite model's neighbour list upkeep: the rebuild (every sphere, or the rows of the
//! awake floes near another floe or a wall, found from their footprints), the rows of floes
//! woken since, and the live spheres of each floe.

use std::ops::Range;

use rayon::prelude::*;

use super::CompositeContacts;
use crate::dem::bodies::BodySet;
use crate::dem::floes::pose::FloeSpheres;
use crate::dem::footprints::{FloeGrid, Footprint};
use crate::dem::neighbours::Part;
use crate::dem::spheres::{walls_within, walls_within_reach};
use crate::dem::walls::Wall;
use crate::math::{Real, Vector3};

impl CompositeContacts {
    /// Rebuilds the list: with `awake`, the rows of those floes only.
    pub(super) fn rebuild(
        &mut self,
        b: &BodySet,
        size: &[Vector3],
        spheres: &FloeSpheres,
        walls: &[Wall],
        awake: Option<&[u32]>,
    ) {
        let sphere_body = &spheres.sphere_body;
        let s = &spheres.set;
        let Some(awake) = awake else {
            self.list
                .rebuild(&s.x, &s.radius, |i, j| sphere_body[i] == sphere_body[j]);
            self.near_walls = walls_within_reach(s, walls, self.list.skin);
            self.refresh_listed(spheres);
            return;
        };
        // Rows for the awake floes near another floe or a wall, from the spheres of the floes
        // they are near: only the spheres that may come within the skin of another floe.
        let (close, entries, partners, prints) = self.close_floes(b, size, walls, awake);
        let rows = spheres.ranges(&close);
        let (near_rows, near_entries) = if self.every_sphere {
            (rows.clone(), spheres.ranges(&entries))
        } else {
            self.spheres_near_partners(spheres, &close, &entries, &partners, &prints)
        };
        self.rows_built += near_rows.iter().map(|r| r.len()).sum::<usize>();
        self.list.rebuild_rows(
            &s.x,
            &s.radius,
            |i, j| sphere_body[i] == sphere_body[j],
            Some(Part {
                rows: &near_rows,
                entries: &near_entries,
            }),
        );
        // The walls near the awake spheres (the others' are read after they wake, and a
        // rebuild).
        let reach = self.list.skin;
        if self.near_walls.len() != s.len() {
            self.near_walls = vec![0; s.len()];
        }
        for r in spheres.ranges(awake) {
            self.near_walls[r].fill(0);
        }
        for r in rows {
            for i in r {
                self.near_walls[i] = walls_within(walls, &s.x[i], s.radius[i] + reach);
            }
        }
        self.refresh_listed(spheres);
    }

    /// Whether some sphere of floe `k` has a neighbour or a wall in the list built last.
    pub(super) fn listed(&self, k: usize) -> bool {
        !self.live[k].is_empty()
    }

    /// Recomputes [`Self::live`] from the neighbour list.
    pub(super) fn refresh_listed(&mut self, spheres: &FloeSpheres) {
        let floes = self.built_pose.len();
        self.live.resize(floes, Vec::new());
        if self.list.offsets.len() != spheres.len() + 1 || self.near_walls.len() != spheres.len() {
            // No list yet: every sphere may touch.
            for (k, live) in self.live.iter_mut().enumerate() {
                *live = spheres.of(k).map(|i| i as u32).collect();
            }
            return;
        }
        for k in 0..floes {
            self.refresh_live(spheres, k);
        }
    }

    /// Recomputes floe `k`'s live spheres: those with a neighbour or a wall in the list.
    fn refresh_live(&mut self, spheres: &FloeSpheres, k: usize) {
        let (offsets, near_walls) = (&self.list.offsets, &self.near_walls);
        let live = &mut self.live[k];
        live.clear();
        live.extend(
            spheres
                .of(k)
                .filter(|&i| offsets[i + 1] > offsets[i] || near_walls[i] != 0)
                .map(|i| i as u32),
        );
    }

    /// Gives the floes `woken` (ascending; asleep or awake at the last build, asleep since,
    /// and woken) the rows that build would have given them, when they have none. Every floe
    /// is where that build saw it (its pose kept then): it is the same build for the new
    /// rows and for the others, which already hold the woken floes' spheres among their
    /// entries, and the list holds as long as no sphere has moved half the skin from it.
    /// The walls near the woken spheres are found afresh as well.
    pub(super) fn add_rows(&mut self, spheres: &FloeSpheres, walls: &[Wall], woken: &[u32]) {
        let sphere_ranges = spheres.ranges(woken);
        let need: Vec<usize> = (0..woken.len())
            .filter(|&w| {
                let r = &sphere_ranges[w];
                self.list.offsets[r.end] == self.list.offsets[r.start]
            })
            .collect();
        if need.is_empty() {
            return;
        }
        let (skin, built_pose) = (self.list.skin, &self.built_pose);
        let (offset, radius) = (&spheres.sphere_offset, &spheres.set.radius);
        // Where each sphere was at the last build: as `pose_floes` put it there.
        let built_at = |i: usize| {
            let (x, q) = &built_pose[spheres.sphere_body[i] as usize];
            x + q * offset[i]
        };
        let bound = |k: usize| spheres.reach[k] + spheres.of(k).next().map_or(0.0, |i| radius[i]);
        let per_floe: Vec<(Vec<Vec<u32>>, Vec<Vector3>)> = need
            .par_iter()
            .map(|&w| {
                let kw = woken[w] as usize;
                let cw = built_pose[kw].0;
                // The floes whose spheres may be within reach of this one's.
                let near: Vec<usize> = (0..built_pose.len())
                    .filter(|&k| {
                        let reach = bound(kw) + bound(k) + skin;
                        k != kw && (built_pose[k].0 - cw).norm_squared() < reach * reach
                    })
                    .collect();
                let at: Vec<Vector3> = sphere_ranges[w].clone().map(built_at).collect();
                let rows = sphere_ranges[w]
                    .clone()
                    .zip(&at)
                    .map(|(i, xi)| {
                        let mut row = Vec::new();
                        for &k in &near {
                            for j in spheres.of(k) {
                                let cut = radius[i] + radius[j] + skin;
                                if (xi - built_at(j)).norm_squared() < cut * cut {
                                    row.push(j as u32);
                                }
                            }
                        }
                        row
                    })
                    .collect();
                (rows, at)
            })
            .collect();
        let ranges: Vec<_> = need.iter().map(|&w| sphere_ranges[w].clone()).collect();
        let (rows, at): (Vec<_>, Vec<_>) = per_floe.into_iter().unzip();
        let (rows, at) = (rows.concat(), at.concat());
        for (i, x) in ranges.iter().flat_map(|r| r.clone()).zip(&at) {
            self.near_walls[i] = walls_within(walls, x, radius[i] + skin);
        }
        self.list.replace_rows(&ranges, &rows, &at);
        for &w in &need {
            let k = woken[w] as usize;
            self.refresh_live(spheres, k);
        }
        self.rows_added += need.len();
    }

    /// The spheres of the floes `entries` (ascending, with their footprints `prints`; `close`
    /// among them) that may come within the skin of a floe they are paired with in
    /// `partners` (the close floes' partners, in the order of `close`), as sorted runs: those
    /// of the close floes (whose rows are built) and those of all of `entries`. A sphere
    /// farther than the skin from every paired floe's footprint ([`Footprint::gap_to_ball`])
    /// has no neighbour within r_i + r_j + skin (a composite floe's spheres stay inside its
    /// footprint): a floe's interior spheres, and its rim away from its neighbours, take no
    /// part in the build, which finds the same entries.
    fn spheres_near_partners(
        &self,
        spheres: &FloeSpheres,
        close: &[u32],
        entries: &[u32],
        partners: &[Vec<u32>],
        prints: &[Footprint],
    ) -> (Vec<Range<usize>>, Vec<Range<usize>>) {
        let skin = self.list.skin;
        // Each entry floe's pairs (both ways: an asleep partner is paired with the close
        // floes that found it).
        let mut paired: Vec<Vec<usize>> = vec![Vec::new(); entries.len()];
        let at = |k: u32| {
            entries
                .binary_search(&k)
                .expect("a pair's floes are entries")
        };
        for (&a, ps) in close.iter().zip(partners) {
            for &p in ps {
                let (a, p) = (at(a), at(p));
                paired[a].push(p);
                paired[p].push(a);
            }
        }
        let (x, radius) = (&spheres.set.x, &spheres.set.radius);
        let runs: Vec<Vec<Range<usize>>> = entries
            .par_iter()
            .zip(&paired)
            .with_min_len(16)
            .map(|(&k, pairs)| {
                let prints: Vec<&Footprint> = pairs.iter().map(|&p| &prints[p]).collect();
                let mut runs: Vec<Range<usize>> = Vec::new();
                for i in spheres.of(k as usize) {
                    if prints
                        .iter()
                        .any(|p| p.gap_to_ball(&x[i], radius[i]) < skin)
                    {
                        match runs.last_mut() {
                            Some(r) if r.end == i => r.end = i + 1,
                            _ => runs.push(i..i + 1),
                        }
                    }
                }
                runs
            })
            .collect();
        let mut close_at = close.iter().peekable();
        let mut rows = Vec::new();
        for (&k, r) in entries.iter().zip(&runs) {
            if close_at.next_if(|&&c| c == k).is_some() {
                rows.extend(r.iter().cloned());
            }
        }
        (rows, runs.concat())
    }

    /// The awake floes `awake` (ascending) that may touch another floe or a wall before the
    /// next build; those together with every floe (awake or asleep) they may touch,
    /// ascending; each close floe's partners (in the order of the close floes); and the
    /// footprints of the second (in their order). Pairs whose footprints are closer than the
    /// skin (see [`Footprint::gap`]; a composite floe's spheres stay inside its footprint),
    /// and floes closer to a wall than their reach plus the skin, are close.
    fn close_floes(
        &self,
        b: &BodySet,
        size: &[Vector3],
        walls: &[Wall],
        awake: &[u32],
    ) -> (Vec<u32>, Vec<u32>, Vec<Vec<u32>>, Vec<Footprint>) {
        let skin = self.list.skin;
        let reach_max = size.iter().map(|s| 0.5 * s.norm()).fold(0.0, Real::max);
        let cell = 2.0 * reach_max + skin;
        // The floes in the region the awake ones can reach.
        let (mut lo, mut hi) = (
            Vector3::repeat(Real::INFINITY),
            Vector3::repeat(-Real::INFINITY),
        );
        for &k in awake {
            lo = lo.inf(&b.x[k as usize]);
            hi = hi.sup(&b.x[k as usize]);
        }
        let (lo, hi) = (lo.xy().add_scalar(-cell), hi.xy().add_scalar(cell));
        let region: Vec<u32> = (0..b.len() as u32)
            .filter(|&k| {
                let p = b.x[k as usize].xy();
                p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y
            })
            .collect();
        let prints: Vec<Footprint> = region
            .iter()
            .map(|&k| Footprint::of(&b.x[k as usize], &b.q[k as usize], &size[k as usize]))
            .collect();
        let grid = FloeGrid::new(
            0..region.len() as u32,
            |r| b.x[region[r as usize] as usize],
            cell,
        );
        let found: Vec<(bool, Vec<u32>)> = awake
            .par_iter()
            .with_min_len(64)
            .map(|&a| {
                let at = region
                    .binary_search(&a)
                    .expect("an awake floe is in its region");
                let mut partners = Vec::new();
                grid.for_each_near(&b.x[a as usize], |r| {
                    if r as usize != at && prints[at].gap(&prints[r as usize]) < skin {
                        partners.push(region[r as usize]);
                    }
                });
                let reach = prints[at].reach + skin;
                let near_wall = walls.iter().any(|w| w.distance(&b.x[a as usize]) < reach);
                (near_wall || !partners.is_empty(), partners)
            })
            .collect();
        let mut close = Vec::new();
        let mut entries = Vec::new();
        let mut partners_of = Vec::new();
        for (&a, (is_close, partners)) in awake.iter().zip(found) {
            if is_close {
                close.push(a);
                entries.push(a);
                entries.extend_from_slice(&partners);
                partners_of.push(partners);
            }
        }
        entries.sort_unstable();
        entries.dedup();
        let entry_prints = entries
            .iter()
            .map(|k| {
                let r = region.binary_search(k).expect("a partner is in the region");
                prints[r]
            })
            .collect();
        (close, entries, partners_of, entry_prints)
    }
}
