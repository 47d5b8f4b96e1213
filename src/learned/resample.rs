//! Resampling for the model: occupancy grids to the model's size
//! (conservatively) and branches to the training step.

use crate::map::{distance, Grid};

/// Resamples a grid's occupancy to the model's size (`model_size`, x
/// first), conservatively: a model cell is blocked iff any source cell it
/// overlaps is blocked ([`crate::map::coarsen`]; the grid caches the
/// coarse flags, so plans on a stored map share one pass over it).
/// Returns row-major values, x fastest (`[y, x]` / `[z, y, x]` arrays),
/// 1.0 = blocked.
///
/// # Panics
/// Never for a valid grid; `model_size` must have `D` non-zero entries
/// (checked by [`super::LearnedSampler::new`]).
pub fn resample_occupancy<const D: usize>(grid: &Grid<D>, model_size: &[usize]) -> Vec<f32> {
    grid.coarse_blocked(model_size)
        .iter()
        .map(|&b| if b { 1.0 } else { 0.0 })
        .collect()
}

/// Points along the polyline at arc-length multiples of `step` from its
/// first point, then its last point (unless it coincides with the previous
/// one). A single point stays a single point.
pub(crate) fn resample_polyline<const D: usize>(pts: &[[f64; D]], step: f64) -> Vec<[f64; D]> {
    let Some(&first) = pts.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    if !(step.is_finite() && step > 0.0) {
        out.extend_from_slice(&pts[1..]);
        return out;
    }
    let mut since = 0.0; // arc length since the last emitted point
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = distance(a, b);
        let mut t = 0.0; // distance along this segment already consumed
        while since + (len - t) >= step {
            t += step - since;
            since = 0.0;
            let f = t / len;
            let mut p = a;
            for i in 0..D {
                p[i] = a[i] + f * (b[i] - a[i]);
            }
            out.push(p);
        }
        since += len - t;
    }
    let last = pts[pts.len() - 1];
    if distance(*out.last().expect("non-empty"), last) > 1e-6 * step {
        out.push(last);
    } else {
        *out.last_mut().expect("non-empty") = last;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_resampling_keeps_ends_and_spacing() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]];
        let r = resample_polyline(&pts, 0.4);
        assert_eq!(r.first(), Some(&[0.0, 0.0]));
        assert_eq!(r.last(), Some(&[1.0, 0.5]));
        // Arc length 1.5 → points at 0, 0.4, 0.8, 1.2 and the end.
        assert_eq!(r.len(), 5);
        assert!((r[3][0] - 1.0).abs() < 1e-12 && (r[3][1] - 0.2).abs() < 1e-12);
        assert_eq!(resample_polyline(&[[0.3, 0.3]], 0.1), vec![[0.3, 0.3]]);
        // An end on the grid is not duplicated.
        assert_eq!(resample_polyline(&[[0.0, 0.0], [0.8, 0.0]], 0.4).len(), 3);
    }

    /// The definition, cell by cell: a model cell is blocked iff a source
    /// cell in its (per-axis) range is.
    fn naive_resample(grid: &Grid<2>, model: [usize; 2]) -> Vec<f32> {
        let [w, h] = grid.size();
        let range = |j: usize, n: usize, s: usize| {
            let lo = (j * n / s).min(n - 1);
            (lo, ((j + 1) * n).div_ceil(s).clamp(lo + 1, n))
        };
        let mut out = Vec::new();
        for y in 0..model[1] {
            for x in 0..model[0] {
                let (x0, x1) = range(x, w, model[0]);
                let (y0, y1) = range(y, h, model[1]);
                let any =
                    (y0..y1).any(|cy| (x0..x1).any(|cx| grid.is_blocked([cx as i64, cy as i64])));
                out.push(if any { 1.0 } else { 0.0 });
            }
        }
        out
    }

    proptest::proptest! {
        #[test]
        fn occupancy_resampling_matches_its_definition(
            w in 1usize..60, h in 1usize..60, mw in 1usize..30, mh in 1usize..30,
            seed in 0u64..1000,
        ) {
            let mut g = Grid::<2>::empty([w, h], 1.0, [0.0, 0.0]).unwrap();
            let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            for i in 0..w * h {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                if (x >> 60) == 0 {
                    g.set_blocked([(i % w) as i64, (i / w) as i64], true);
                }
            }
            proptest::prop_assert_eq!(resample_occupancy(&g, &[mw, mh]), naive_resample(&g, [mw, mh]));
        }
    }

    #[test]
    fn occupancy_resampling_is_conservative() {
        // 10 × 4 grid, one blocked cell at x = 3, y = 1 → 5 × 2 model.
        let mut g = Grid::<2>::empty([10, 4], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([3, 1], true);
        let occ = resample_occupancy(&g, &[5, 2]);
        assert_eq!(occ.len(), 10);
        let blocked: Vec<usize> = (0..10).filter(|&i| occ[i] == 1.0).collect();
        assert_eq!(blocked, vec![1]); // x = 1 (cells 2..4), y = 0 (cells 0..2)
                                      // Upsampling 3 → 4: source cell 1 spans model cells 1 and 2.
        let mut g = Grid::<2>::empty([3, 1], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([1, 0], true);
        assert_eq!(resample_occupancy(&g, &[4, 1]), vec![0.0, 1.0, 1.0, 0.0]);
        // Same size: identity.
        let mut g = Grid::<3>::empty([3, 2, 2], 1.0, [0.0, 0.0, 0.0]).unwrap();
        g.set_blocked([2, 1, 0], true);
        let occ = resample_occupancy(&g, &[3, 2, 2]);
        assert_eq!(occ.iter().filter(|&&v| v == 1.0).count(), 1);
        assert_eq!(occ[g.index([2, 1, 0]).unwrap()], 1.0);
    }
}
