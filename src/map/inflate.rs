//! Inflation of obstacles by the robot radius (exact Euclidean).
//!
//! [`inflate`] marks every cell whose centre lies within Euclidean distance
//! `<= radius` (world units) of the centre of an obstacle cell. Distances are
//! computed with the exact separable squared Euclidean distance transform of
//! Felzenszwalb & Huttenlocher ("Distance Transforms of Sampled Functions",
//! 2012): one lower-envelope-of-parabolas pass per axis, `O(cells)` in total,
//! for any dimension `D`. The result is a true disc/ball, not a square kernel.

use super::Grid;

/// Relative slack on the squared radius so that e.g. `0.1 / 0.05` cells,
/// which is not exactly 2 in floating point, still includes distance 2.
const RADIUS_SLACK: f64 = 1e-9;

/// Squared Euclidean distance, in cells², from every cell centre to the
/// nearest obstacle cell centre; `f64::INFINITY` when the grid has no
/// obstacle. Row-major, x fastest, like [`Grid::blocked_cells`].
pub fn squared_distance_transform<const D: usize>(grid: &Grid<D>) -> Vec<f64> {
    let size = grid.size();
    let mut dist: Vec<f64> = grid
        .blocked_cells()
        .iter()
        .map(|&b| if b { 0.0 } else { f64::INFINITY })
        .collect();
    let cells = dist.len();
    let mut stride = 1usize;
    let mut line_in = Vec::new();
    let mut line_out = Vec::new();
    let mut v = Vec::new();
    let mut z = Vec::new();
    for &n in size.iter() {
        let block = n * stride;
        line_in.resize(n, 0.0);
        line_out.resize(n, 0.0);
        let mut outer = 0;
        while outer < cells {
            for inner in 0..stride {
                let start = outer + inner;
                for (i, slot) in line_in.iter_mut().enumerate() {
                    *slot = dist[start + i * stride];
                }
                edt_1d(&line_in, &mut line_out, &mut v, &mut z);
                for (i, &d) in line_out.iter().enumerate() {
                    dist[start + i * stride] = d;
                }
            }
            outer += block;
        }
        stride = block;
    }
    dist
}

/// One-dimensional squared distance transform of a sampled function:
/// `d[q] = min_p (q − p)² + f[p]`, skipping `p` with infinite `f[p]`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut Vec<usize>, z: &mut Vec<f64>) {
    v.clear();
    z.clear();
    for (q, &fq) in f.iter().enumerate() {
        if !fq.is_finite() {
            continue;
        }
        let qf = q as f64;
        let hq = fq + qf * qf;
        loop {
            match (v.last(), z.last()) {
                (Some(&p), Some(&zk)) => {
                    let pf = p as f64;
                    let s = (hq - (f[p] + pf * pf)) / (2.0 * (qf - pf));
                    if s <= zk {
                        v.pop();
                        z.pop();
                        continue;
                    }
                    v.push(q);
                    z.push(s);
                }
                _ => {
                    v.push(q);
                    z.push(f64::NEG_INFINITY);
                }
            }
            break;
        }
    }
    if v.is_empty() {
        d.fill(f64::INFINITY);
        return;
    }
    let mut k = 0usize;
    for (q, out) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while k + 1 < v.len() && z[k + 1] < qf {
            k += 1;
        }
        let p = v[k];
        let dq = qf - p as f64;
        *out = dq * dq + f[p];
    }
}

/// Grows every obstacle by `radius` world units (Euclidean, centre to centre).
///
/// A cell becomes an obstacle when its centre is within distance `<= radius`
/// of the centre of an obstacle cell (a tiny relative slack of 1e-9 absorbs
/// floating-point noise in `radius / resolution`). A `radius` that is `<= 0`
/// or NaN returns an unchanged clone. Never fails.
pub fn inflate<const D: usize>(grid: &Grid<D>, radius: f64) -> Grid<D> {
    let mut out = grid.clone();
    // NaN compares as neither greater nor less, so it is caught here too.
    if radius.is_nan() || radius <= 0.0 || grid.blocked_count() == 0 {
        return out;
    }
    let r_cells = radius / grid.resolution();
    let r2 = r_cells * r_cells;
    let limit = r2 + RADIUS_SLACK * r2.max(1.0);
    let dist = squared_distance_transform(grid);
    for (b, d) in out.blocked_cells_mut().iter_mut().zip(dist) {
        *b = d.is_finite() && d <= limit;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic xorshift for test grids.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    fn brute<const D: usize>(grid: &Grid<D>, radius_cells: f64) -> Vec<bool> {
        let obstacles: Vec<[usize; D]> = (0..grid.cell_count())
            .filter(|&i| grid.blocked_cells()[i])
            .map(|i| grid.cell_of_index(i))
            .collect();
        (0..grid.cell_count())
            .map(|i| {
                let c = grid.cell_of_index(i);
                obstacles.iter().any(|o| {
                    let d2: f64 = (0..D)
                        .map(|a| {
                            let d = c[a] as f64 - o[a] as f64;
                            d * d
                        })
                        .sum();
                    d2 <= radius_cells * radius_cells + 1e-9
                })
            })
            .collect()
    }

    #[test]
    fn single_cell_becomes_disc() {
        let mut g = Grid::<2>::empty([11, 11], 0.5, [0.0; 2]).unwrap();
        g.set_blocked([5, 5], true);
        let inf = inflate(&g, 1.0); // 2 cells
        assert!(inf.is_blocked([7, 5]));
        assert!(inf.is_blocked([5, 3]));
        assert!(inf.is_blocked([6, 6]));
        assert!(!inf.is_blocked([7, 6]), "sqrt(5) > 2");
        assert!(!inf.is_blocked([8, 5]));
        assert_eq!(inf.blocked_count(), 13);
    }

    #[test]
    fn single_cell_becomes_ball_3d() {
        let mut g = Grid::<3>::empty([9, 9, 9], 1.0, [0.0; 3]).unwrap();
        g.set_blocked([4, 4, 4], true);
        let inf = inflate(&g, 2.0);
        assert!(inf.is_blocked([6, 4, 4]));
        assert!(inf.is_blocked([4, 4, 2]));
        assert!(inf.is_blocked([5, 5, 5]), "sqrt(3) <= 2");
        assert!(!inf.is_blocked([6, 5, 4]), "sqrt(5) > 2");
        assert!(!inf.is_blocked([5, 5, 6]), "sqrt(6) > 2");
        // 1 + 6 (d=1) + 12 (d=√2) + 8 (d=√3) + 6 (d=2) = 33
        assert_eq!(inf.blocked_count(), 33);
    }

    #[test]
    fn non_positive_radius_is_identity() {
        let mut g = Grid::<2>::empty([4, 4], 1.0, [0.0; 2]).unwrap();
        g.set_blocked([1, 1], true);
        assert_eq!(inflate(&g, 0.0), g);
        assert_eq!(inflate(&g, -1.0), g);
        assert_eq!(inflate(&g, f64::NAN), g);
        let empty = Grid::<2>::empty([4, 4], 1.0, [0.0; 2]).unwrap();
        assert_eq!(inflate(&empty, 3.0), empty);
    }

    #[test]
    fn infinite_radius_blocks_everything() {
        let mut g = Grid::<2>::empty([4, 3], 1.0, [0.0; 2]).unwrap();
        g.set_blocked([0, 0], true);
        assert_eq!(inflate(&g, f64::INFINITY).blocked_count(), 12);
    }

    #[test]
    fn matches_brute_force_2d() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for trial in 0..30 {
            let w = 1 + (rng.next() % 17) as usize;
            let h = 1 + (rng.next() % 13) as usize;
            let mut g = Grid::<2>::empty([w, h], 1.0, [0.0; 2]).unwrap();
            let density = 1 + rng.next() % 20;
            for b in g.blocked_cells_mut() {
                *b = rng.next() % 100 < density;
            }
            let r = (rng.next() % 50) as f64 / 10.0;
            let got = inflate(&g, r);
            assert_eq!(
                got.blocked_cells(),
                brute(&g, r).as_slice(),
                "trial {trial}"
            );
        }
    }

    #[test]
    fn matches_brute_force_3d() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for trial in 0..20 {
            let size = [
                1 + (rng.next() % 8) as usize,
                1 + (rng.next() % 7) as usize,
                1 + (rng.next() % 9) as usize,
            ];
            let mut g = Grid::<3>::empty(size, 0.25, [0.0; 3]).unwrap();
            for b in g.blocked_cells_mut() {
                *b = rng.next() % 100 < 4;
            }
            let r_cells = (rng.next() % 40) as f64 / 10.0;
            let got = inflate(&g, r_cells * 0.25);
            assert_eq!(
                got.blocked_cells(),
                brute(&g, r_cells).as_slice(),
                "trial {trial}"
            );
        }
    }

    #[test]
    fn distance_transform_values() {
        let mut g = Grid::<2>::empty([5, 1], 1.0, [0.0; 2]).unwrap();
        g.set_blocked([1, 0], true);
        assert_eq!(
            squared_distance_transform(&g),
            vec![1.0, 0.0, 1.0, 4.0, 9.0]
        );
    }
}
