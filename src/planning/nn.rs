//! Nearest-neighbour index over tree nodes: a uniform bucket grid (grid hash).
//!
//! `near` queries scan only the buckets overlapping the query ball. `nearest`
//! scans rings of buckets outward and stops once no closer point can exist;
//! when the tree is small compared with the buckets a ring search would visit
//! (early on a large map), it falls back to a scan of the point list, so a
//! query never costs more than about twice a linear scan.

use super::Point;

/// Most buckets the index allocates; the bucket side grows to respect it.
const MAX_BUCKETS: usize = 1 << 20;

/// Below this many points a linear scan beats walking buckets.
const LINEAR_BELOW: usize = 64;

/// A dynamic point set with nearest and radius queries.
#[derive(Debug, Clone)]
pub struct GridIndex<const D: usize> {
    lo: [f64; D],
    bucket_side: f64,
    dims: [usize; D],
    buckets: Vec<Vec<(u32, [f64; D])>>,
    /// Dense list of all entries, for the linear fallback.
    entries: Vec<(u32, [f64; D])>,
    /// Position of each id in `entries` (`u32::MAX` when absent).
    slot: Vec<u32>,
}

impl<const D: usize> GridIndex<D> {
    /// An index over the box `[lo, hi]` with buckets of about `bucket_side`.
    pub fn new(lo: [f64; D], hi: [f64; D], bucket_side: f64) -> Self {
        let mut side = if bucket_side.is_finite() && bucket_side > 0.0 {
            bucket_side
        } else {
            1.0
        };
        let extent: Vec<f64> = (0..D).map(|a| (hi[a] - lo[a]).max(1e-9)).collect();
        let count = |side: f64| -> usize {
            extent
                .iter()
                .map(|e| ((e / side).ceil() as usize).max(1))
                .fold(1usize, |acc, n| acc.saturating_mul(n))
        };
        while count(side) > MAX_BUCKETS {
            side *= 1.5;
        }
        let mut dims = [1usize; D];
        for a in 0..D {
            dims[a] = ((extent[a] / side).ceil() as usize).max(1);
        }
        Self {
            lo,
            bucket_side: side,
            dims,
            buckets: vec![Vec::new(); count(side)],
            entries: Vec::new(),
            slot: Vec::new(),
        }
    }

    /// Number of points stored.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    #[inline]
    fn bucket_coords(&self, p: &[f64; D]) -> [usize; D] {
        let mut b = [0usize; D];
        for a in 0..D {
            let v = ((p[a] - self.lo[a]) / self.bucket_side).floor();
            b[a] = if v.is_nan() || v < 0.0 {
                0
            } else {
                (v as usize).min(self.dims[a] - 1)
            };
        }
        b
    }

    #[inline]
    fn flat(&self, b: &[usize; D]) -> usize {
        let mut idx = 0;
        let mut stride = 1;
        for a in 0..D {
            idx += b[a] * stride;
            stride *= self.dims[a];
        }
        idx
    }

    /// Adds point `id` at `p`. Ids must be unique among stored points.
    pub fn insert(&mut self, id: u32, p: &Point<D>) {
        let arr: [f64; D] = (*p).into();
        let b = self.bucket_coords(&arr);
        let flat = self.flat(&b);
        self.buckets[flat].push((id, arr));
        let idx = id as usize;
        if self.slot.len() <= idx {
            self.slot.resize(idx + 1, u32::MAX);
        }
        self.slot[idx] = self.entries.len() as u32;
        self.entries.push((id, arr));
    }

    /// Removes point `id` that was inserted at `p`; returns whether it was found.
    pub fn remove(&mut self, id: u32, p: &Point<D>) -> bool {
        let arr: [f64; D] = (*p).into();
        let b = self.bucket_coords(&arr);
        let flat = self.flat(&b);
        let bucket = &mut self.buckets[flat];
        let Some(pos) = bucket.iter().position(|e| e.0 == id) else {
            return false;
        };
        bucket.swap_remove(pos);
        let slot = self.slot[id as usize] as usize;
        self.entries.swap_remove(slot);
        if let Some(moved) = self.entries.get(slot) {
            self.slot[moved.0 as usize] = slot as u32;
        }
        self.slot[id as usize] = u32::MAX;
        true
    }

    /// The stored point nearest to `q` (ties: lowest scan order), or `None`.
    pub fn nearest(&self, q: &Point<D>) -> Option<u32> {
        if self.entries.is_empty() {
            return None;
        }
        let q: [f64; D] = (*q).into();
        if self.entries.len() <= LINEAR_BELOW {
            return self.linear_nearest(&q);
        }
        let center = self.bucket_coords(&q);
        let max_ring = (0..D).map(|a| self.dims[a]).max().unwrap_or(1);
        let mut best: Option<(f64, u32)> = None;
        let mut visited = 0usize;
        let budget = 2 * self.entries.len();
        for ring in 0..=max_ring {
            let mut bail = false;
            self.for_each_shell_bucket(&center, ring, &mut |flat| {
                visited += 1;
                for &(id, p) in &self.buckets[flat] {
                    let d = dist2(&p, &q);
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, id));
                    }
                }
                if visited > budget {
                    bail = true;
                }
            });
            if bail {
                return self.linear_nearest(&q);
            }
            if let Some((bd, id)) = best {
                // Points in rings beyond `ring` are at least `ring · side` away.
                let reach = ring as f64 * self.bucket_side;
                if bd <= reach * reach {
                    return Some(id);
                }
            }
        }
        best.map(|(_, id)| id)
    }

    fn linear_nearest(&self, q: &[f64; D]) -> Option<u32> {
        // A plain `<` loop: several times faster than `min_by(total_cmp)`;
        // distances are never NaN for finite stored points.
        let mut best = f64::INFINITY;
        let mut best_id = None;
        for (id, p) in &self.entries {
            let d = dist2(p, q);
            if d < best {
                best = d;
                best_id = Some(*id);
            }
        }
        best_id.or_else(|| self.entries.first().map(|e| e.0))
    }

    /// Appends to `out` every stored point within distance `r` of `q`.
    pub fn within(&self, q: &Point<D>, r: f64, out: &mut Vec<u32>) {
        let q: [f64; D] = (*q).into();
        let r2 = r * r;
        let (mut ql, mut qh) = (q, q);
        for a in 0..D {
            ql[a] -= r;
            qh[a] += r;
        }
        let lo = self.bucket_coords(&ql);
        let hi = self.bucket_coords(&qh);
        let buckets: usize = (0..D).map(|a| hi[a] - lo[a] + 1).product();
        if buckets >= self.entries.len() {
            // Fewer points than buckets to visit: scan the points.
            out.extend(
                self.entries
                    .iter()
                    .filter(|(_, p)| dist2(p, &q) <= r2)
                    .map(|(id, _)| *id),
            );
            return;
        }
        let mut cur = lo;
        loop {
            let flat = self.flat(&cur);
            for &(id, p) in &self.buckets[flat] {
                if dist2(&p, &q) <= r2 {
                    out.push(id);
                }
            }
            // Odometer over the bucket box.
            let mut axis = 0;
            loop {
                if axis == D {
                    return;
                }
                if cur[axis] < hi[axis] {
                    cur[axis] += 1;
                    break;
                }
                cur[axis] = lo[axis];
                axis += 1;
            }
        }
    }

    /// Calls `f` with every in-range bucket at Chebyshev distance exactly
    /// `ring` from `center`.
    fn for_each_shell_bucket(&self, center: &[usize; D], ring: usize, f: &mut impl FnMut(usize)) {
        let r = ring as i64;
        let mut lo = [0i64; D];
        let mut hi = [0i64; D];
        for a in 0..D {
            lo[a] = (center[a] as i64 - r).max(0);
            hi[a] = (center[a] as i64 + r).min(self.dims[a] as i64 - 1);
        }
        let c0 = center[0] as i64;
        // Odometer over axes 1..D; along axis 0 visit the whole row when
        // another axis sits on the shell, else only the row's two ends.
        let mut cur = lo;
        loop {
            let other_on_shell = (1..D).any(|a| (cur[a] - center[a] as i64).abs() == r);
            let mut visit = |x: i64, cur: &[i64; D]| {
                let mut b = [0usize; D];
                b[0] = x as usize;
                for a in 1..D {
                    b[a] = cur[a] as usize;
                }
                f(self.flat(&b));
            };
            if other_on_shell {
                for x in lo[0]..=hi[0] {
                    visit(x, &cur);
                }
            } else {
                if c0 - r >= lo[0] {
                    visit(c0 - r, &cur);
                }
                if r > 0 && c0 + r <= hi[0] {
                    visit(c0 + r, &cur);
                }
            }
            let mut axis = 1;
            loop {
                if axis >= D {
                    return;
                }
                if cur[axis] < hi[axis] {
                    cur[axis] += 1;
                    break;
                }
                cur[axis] = lo[axis];
                axis += 1;
            }
        }
    }
}

#[inline]
fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for i in 0..D {
        let d = a[i] - b[i];
        s += d * d;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_nearest(points: &[(u32, [f64; 2])], q: [f64; 2]) -> f64 {
        points
            .iter()
            .map(|(_, p)| dist2(p, &q))
            .fold(f64::INFINITY, f64::min)
    }

    proptest! {
        #[test]
        fn nearest_and_within_match_brute_force(
            pts in prop::collection::vec((0.0f64..100.0, 0.0f64..100.0), 1..300),
            queries in prop::collection::vec((-10.0f64..110.0, -10.0f64..110.0), 1..20),
            side in 0.5f64..20.0,
            r in 0.0f64..30.0,
            remove_every in 2usize..5,
        ) {
            let mut idx = GridIndex::<2>::new([0.0, 0.0], [100.0, 100.0], side);
            let mut live = Vec::new();
            for (i, &(x, y)) in pts.iter().enumerate() {
                idx.insert(i as u32, &Point::<2>::new(x, y));
                live.push((i as u32, [x, y]));
            }
            for (i, &(x, y)) in pts.iter().enumerate() {
                if i % remove_every == 0 && live.len() > 1 {
                    prop_assert!(idx.remove(i as u32, &Point::<2>::new(x, y)));
                    live.retain(|e| e.0 != i as u32);
                }
            }
            prop_assert_eq!(idx.len(), live.len());
            for &(qx, qy) in &queries {
                let q = Point::<2>::new(qx, qy);
                let got = idx.nearest(&q).unwrap();
                let gp = live.iter().find(|e| e.0 == got).unwrap().1;
                prop_assert!((dist2(&gp, &[qx, qy]) - brute_nearest(&live, [qx, qy])).abs() < 1e-9);
                let mut out = Vec::new();
                idx.within(&q, r, &mut out);
                out.sort();
                let mut want: Vec<u32> = live.iter().filter(|e| dist2(&e.1, &[qx, qy]) <= r * r).map(|e| e.0).collect();
                want.sort();
                prop_assert_eq!(out, want);
            }
        }
    }

    #[test]
    fn nearest_in_3d_matches_brute_force() {
        let mut idx = GridIndex::<3>::new([0.0; 3], [50.0; 3], 4.0);
        let mut pts = Vec::new();
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 50.0
        };
        for i in 0..500u32 {
            let p = [next(), next(), next()];
            idx.insert(i, &Point::<3>::from(p));
            pts.push(p);
        }
        for _ in 0..100 {
            let q = [next(), next(), next()];
            let got = idx.nearest(&Point::<3>::from(q)).unwrap() as usize;
            let best = pts
                .iter()
                .map(|p| dist2(p, &q))
                .fold(f64::INFINITY, f64::min);
            assert!((dist2(&pts[got], &q) - best).abs() < 1e-12);
        }
    }
}
