//! Disjoint mutable views of a slice, for working in parallel on the parts of a field that
//! move (the spheres of the active floes) while the rest is left alone.

use std::ops::Range;

/// The subslices `v[r]` for `ranges`, which must be sorted and disjoint (each start at or
/// after the previous end, each end within `v`).
pub fn disjoint_mut<T>(
    mut v: &mut [T],
    ranges: impl IntoIterator<Item = Range<usize>>,
) -> Vec<&mut [T]> {
    let mut out = Vec::new();
    let mut at = 0;
    for r in ranges {
        let rest = std::mem::take(&mut v);
        let (_, rest) = rest.split_at_mut(r.start - at);
        let (part, rest) = rest.split_at_mut(r.len());
        out.push(part);
        v = rest;
        at = r.end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_the_ranges_asked_for() {
        let mut v: Vec<u32> = (0..10).collect();
        let parts = disjoint_mut(&mut v, [1..3, 3..4, 7..10]);
        let got: Vec<Vec<u32>> = parts.iter().map(|p| p.to_vec()).collect();
        assert_eq!(got, vec![vec![1, 2], vec![3], vec![7, 8, 9]]);
        for p in disjoint_mut(&mut v, [0..2, 8..10]) {
            p.fill(0);
        }
        assert_eq!(v, vec![0, 0, 2, 3, 4, 5, 6, 7, 0, 0]);
    }
}
