//! Conservative coarsening of obstacle flags to another size per axis: a
//! coarse cell is blocked iff any source cell it overlaps is blocked, so no
//! obstacle disappears (thin walls survive; narrow gaps may close). The
//! learned sampler's model grid is such a coarsening of the map
//! ([`crate::learned::resample_occupancy`]); [`super::Grid::coarse_blocked`]
//! caches it per grid, so plans on a stored map do not redo it.

/// `blocked` (row-major, x fastest, `size` cells per axis, x first)
/// coarsened — or refined, where `to` is larger — to `to` cells per axis.
///
/// # Panics
/// When `size` and `to` differ in length, `blocked` does not hold
/// `size`'s product, or an entry of either is zero.
pub fn coarsen_blocked(blocked: &[bool], size: &[usize], to: &[usize]) -> Vec<bool> {
    assert_eq!(size.len(), to.len(), "one target size per axis");
    assert_eq!(
        blocked.len(),
        size.iter().product::<usize>(),
        "cells match the size"
    );
    assert!(!to.contains(&0) && !size.contains(&0), "no empty axis");
    let mut dims: Vec<usize> = size.to_vec();
    let mut data: std::borrow::Cow<'_, [bool]> = blocked.into();
    // The OR is separable, so the axes can go in any order: the outermost
    // first, where whole rows (planes) are ORed as contiguous slices, so the
    // large reductions run vectorised and the per-cell pass over the
    // innermost axis only sees what is left (the 1006 × 1674 warehouse map
    // to 100 × 100: 1.2 ms innermost-first, 0.38 ms this way).
    for axis in (0..size.len()).rev() {
        let (n, s) = (dims[axis], to[axis]);
        if n == s {
            continue;
        }
        let stride: usize = dims[..axis].iter().product();
        let outer: usize = dims[axis + 1..].iter().product();
        let ranges: Vec<(usize, usize)> = (0..s)
            .map(|j| {
                let lo = (j * n / s).min(n - 1);
                let hi = ((j + 1) * n).div_ceil(s).clamp(lo + 1, n);
                (lo, hi)
            })
            .collect();
        let mut out = vec![false; stride * s * outer];
        for o in 0..outer {
            for (j, &(lo, hi)) in ranges.iter().enumerate() {
                let base = o * n;
                if stride == 1 {
                    out[o * s + j] = data[base + lo..base + hi].contains(&true);
                    continue;
                }
                // OR whole source rows into the output row: contiguous
                // slices (this pass dominated the set-up on large maps
                // when it walked one column at a time).
                let dest = &mut out[(o * s + j) * stride..][..stride];
                for src in lo..hi {
                    let row = &data[(base + src) * stride..][..stride];
                    for (d, &b) in dest.iter_mut().zip(row) {
                        *d |= b;
                    }
                }
            }
        }
        dims[axis] = s;
        data = out.into();
    }
    data.into_owned()
}
