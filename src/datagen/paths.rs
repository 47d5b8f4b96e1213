//! Training paths on the model grid: a source-grid polyline resampled by
//! arc length, with corners kept where a chord is not free.

use super::to_model;
use crate::map::distance;
use crate::map::Grid;
use crate::validate::segment_is_free;

/// Resamples a polyline (source cells) at `step` by arc length, inserting
/// polyline vertices where a chord is not free on the model grid. Returns the
/// normalised points and the number of inserted vertices, or `None` when a
/// segment of the result is not free on the model grid.
pub(super) fn resample<const D: usize>(
    poly: &[[f64; D]],
    step: f64,
    src: [usize; D],
    model: &Grid<D>,
) -> Option<(Vec<[f32; D]>, usize)> {
    let msize = model.size();
    let goal = *poly.last()?;
    // Cumulative arc length at each vertex.
    let mut cum = vec![0.0];
    for w in poly.windows(2) {
        cum.push(cum.last()? + distance(w[0], w[1]));
    }
    let total = *cum.last()?;
    let point_at = |t: f64| -> [f64; D] {
        let mut i = 0;
        while i + 2 < cum.len() && cum[i + 1] < t {
            i += 1;
        }
        let len = cum[i + 1] - cum[i];
        let f = if len > 0.0 {
            ((t - cum[i]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut p = [0.0; D];
        for a in 0..D {
            p[a] = poly[i][a] + f * (poly[i + 1][a] - poly[i][a]);
        }
        p
    };
    // (arc length, point) samples.
    let mut samples: Vec<(f64, [f64; D])> = Vec::new();
    let mut k = 0u64;
    loop {
        let t = k as f64 * step;
        if t >= total - 1e-9 {
            break;
        }
        samples.push((t, point_at(t)));
        k += 1;
    }
    samples.push((total, goal));
    if poly.len() == 1 {
        samples = vec![(0.0, goal)];
    }
    let mut out: Vec<[f64; D]> = vec![samples[0].1];
    let mut corners = 0;
    for w in samples.windows(2) {
        let ((ta, a), (tb, b)) = (w[0], w[1]);
        let (_, ma) = to_model(a, src, msize);
        let (_, mb) = to_model(b, src, msize);
        if !segment_is_free(model, ma, mb) {
            for (i, &c) in cum.iter().enumerate() {
                if c > ta + 1e-12 && c < tb - 1e-12 {
                    out.push(poly[i]);
                    corners += 1;
                }
            }
        }
        out.push(b);
    }
    let pts: Vec<([f32; D], [f64; D])> = out.iter().map(|&p| to_model(p, src, msize)).collect();
    if pts.len() == 1 && !segment_is_free(model, pts[0].1, pts[0].1) {
        return None;
    }
    for w in pts.windows(2) {
        if !segment_is_free(model, w[0].1, w[1].1) {
            return None;
        }
    }
    Some((pts.into_iter().map(|p| p.0).collect(), corners))
}
