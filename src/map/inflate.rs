//! Inflation of obstacles by the robot radius (exact Euclidean).
//!
//! [`inflate`] marks every cell whose centre lies within Euclidean distance
//! `<= radius` (world units) of the centre of an obstacle cell. Distances are
//! computed with the exact separable squared Euclidean distance transform of
//! Felzenszwalb & Huttenlocher ("Distance Transforms of Sampled Functions",
//! 2012): one lower-envelope-of-parabolas pass per axis, `O(cells)` in total,
//! for any dimension `D`. The result is a true disc/ball, not a square kernel.
//!
//! The transform runs on integers (squared distances in cells² are
//! integers), exactly, in 4 bytes per cell: a partial distance above the
//! radius can only grow in later passes, so it is stored as "far"
//! ([`FAR`]), which keeps every stored value small. That is half the memory
//! of a float transform, which matters on the largest maps (16.7 M cells:
//! 67 MB instead of 134 MB).

use super::budget::CHECK_EVERY_CELLS;
use super::grid::MAX_CELL_COST;
use super::window::CellBox;
use super::{Grid, InflationLayer, MapError, MapOptions, WorkBudget};

/// Relative slack on the squared radius so that e.g. `0.1 / 0.05` cells,
/// which is not exactly 2 in floating point, still includes distance 2.
const RADIUS_SLACK: f64 = 1e-9;

/// A squared distance above the cap (or no obstacle at all).
pub const FAR: u32 = u32::MAX;

/// Squared Euclidean distance, in cells², from every cell centre to the
/// nearest obstacle cell centre when it is at most `cap`, [`FAR`] otherwise
/// (also when the grid has no obstacle). Row-major, x fastest, like
/// [`Grid::blocked_cells`]. Exact for any `cap < FAR`.
///
/// # Errors
/// [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`
/// (checked every few thousand cells).
pub fn capped_squared_distances<const D: usize>(
    grid: &Grid<D>,
    cap: u32,
    budget: &WorkBudget,
) -> Result<Vec<u32>, MapError> {
    let cap = cap.min(FAR - 1);
    let size = grid.size();
    let mut dist: Vec<u32> = grid
        .blocked_cells()
        .iter()
        .map(|&b| if b { 0 } else { FAR })
        .collect();
    let cells = dist.len();
    let mut stride = 1usize;
    let mut line_in = Vec::new();
    let mut line_out = Vec::new();
    let mut envelope = Envelope::default();
    let mut since_check = 0usize;
    for &n in size.iter() {
        let block = n * stride;
        line_in.resize(n, 0);
        line_out.resize(n, 0);
        let mut outer = 0;
        while outer < cells {
            for inner in 0..stride {
                since_check += n;
                if since_check >= CHECK_EVERY_CELLS {
                    since_check = 0;
                    budget.check("inflating")?;
                }
                let start = outer + inner;
                for (i, slot) in line_in.iter_mut().enumerate() {
                    *slot = dist[start + i * stride];
                }
                envelope.transform(&line_in, &mut line_out, cap);
                for (i, &d) in line_out.iter().enumerate() {
                    dist[start + i * stride] = d;
                }
            }
            outer += block;
        }
        stride = block;
    }
    Ok(dist)
}

/// Scratch space of the one-dimensional transform: the parabolas of the
/// lower envelope and the boundaries between them, kept as fractions
/// `num / den` (`den > 0`) so that every comparison is exact.
#[derive(Debug, Default)]
struct Envelope {
    vertices: Vec<usize>,
    starts: Vec<(i64, i64)>,
}

impl Envelope {
    /// `d[q] = min_p (q − p)² + f[p]` over `p` with `f[p] != FAR`, then
    /// [`FAR`] where that exceeds `cap`.
    fn transform(&mut self, f: &[u32], d: &mut [u32], cap: u32) {
        let (v, z) = (&mut self.vertices, &mut self.starts);
        v.clear();
        z.clear();
        let height = |p: usize| f[p] as i64 + (p * p) as i64;
        for (q, &fq) in f.iter().enumerate() {
            if fq == FAR {
                continue;
            }
            let hq = height(q);
            // Pop parabolas that the new one hides from their start on.
            while let (Some(&p), Some(&(zn, zd))) = (v.last(), z.last()) {
                // Intersection of parabolas p and q: s = num / den.
                let (num, den) = (hq - height(p), 2 * (q - p) as i64);
                // The first parabola starts at −∞ (den 0 marks it).
                if zd != 0 && num * zd <= zn * den {
                    v.pop();
                    z.pop();
                    continue;
                }
                v.push(q);
                z.push((num, den));
                break;
            }
            if v.is_empty() {
                v.push(q);
                z.push((0, 0));
            }
        }
        if v.is_empty() {
            d.fill(FAR);
            return;
        }
        let mut k = 0usize;
        for (q, out) in d.iter_mut().enumerate() {
            // Advance while the next parabola starts before q: num/den < q.
            while k + 1 < v.len() && z[k + 1].0 < q as i64 * z[k + 1].1 {
                k += 1;
            }
            let p = v[k];
            let dq = q.abs_diff(p) as u64;
            let value = dq * dq + f[p] as u64;
            *out = if value <= cap as u64 {
                value as u32
            } else {
                FAR
            };
        }
    }
}

/// Grows every obstacle by `radius` world units (Euclidean, centre to centre).
///
/// A cell becomes an obstacle when its centre is within distance `<= radius`
/// of the centre of an obstacle cell (a tiny relative slack of 1e-9 absorbs
/// floating-point noise in `radius / resolution`). A `radius` that is `<= 0`
/// or NaN returns an unchanged clone. Never fails.
pub fn inflate<const D: usize>(grid: &Grid<D>, radius: f64) -> Grid<D> {
    match inflate_within(grid, radius, &WorkBudget::unlimited()) {
        Ok(g) => g,
        Err(_) => unreachable!("an unlimited budget never runs out"),
    }
}

/// [`inflate`] within `budget`.
///
/// # Errors
/// [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`.
pub fn inflate_within<const D: usize>(
    grid: &Grid<D>,
    radius: f64,
    budget: &WorkBudget,
) -> Result<Grid<D>, MapError> {
    let mut out = grid.clone();
    // NaN compares as neither greater nor less, so it is caught here too.
    if radius.is_nan() || radius <= 0.0 || grid.blocked_count() == 0 {
        return Ok(out);
    }
    let r_cells = radius / grid.resolution();
    let r2 = r_cells * r_cells;
    let limit = r2 + RADIUS_SLACK * r2.max(1.0);
    // Squared distances are integers: `d <= limit` ⇔ `d <= floor(limit)`.
    // A limit beyond u32 (or infinite) blocks every cell of a grid with an
    // obstacle, as no grid is that wide.
    if limit >= (FAR - 1) as f64 {
        out.blocked_cells_mut().fill(true);
        return Ok(out);
    }
    let cap = limit.floor() as u32;
    let dist = capped_squared_distances(grid, cap, budget)?;
    for (b, d) in out.blocked_cells_mut().iter_mut().zip(dist) {
        *b = d != FAR;
    }
    Ok(out)
}

/// The planning grid of an un-inflated map under `opts`: obstacles grown by
/// the robot radius ([`inflate_within`]), then, with `opts.inflation`,
/// Nav2's inflation-layer costs ([`add_inflation_costs`]). Every map format
/// and every session edit goes through here.
///
/// # Errors
/// [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`.
pub fn prepare_within<const D: usize>(
    base: &Grid<D>,
    opts: &MapOptions,
    budget: &WorkBudget,
) -> Result<Grid<D>, MapError> {
    let mut grid = inflate_within(base, opts.robot_radius, budget)?;
    if let Some(layer) = &opts.inflation {
        add_inflation_costs(base, &mut grid, opts.robot_radius, layer, budget)?;
    }
    Ok(grid)
}

/// Brings `grid` — the planning grid of `base` under `opts` as it was
/// before the cells of `base` in the boxes `changed` were edited — up to
/// date: afterwards it equals `prepare_within(base, opts, budget)`, at a
/// cost that grows with the changed boxes instead of the map.
///
/// Why it is exact: a cell's planning value (blocked by the robot radius,
/// its inflation-layer cost) depends only on the cells of `base` within
/// the larger of the two radii (the reach), so only the changed boxes
/// grown by the reach can change, and each of those is computed from
/// `base` cropped to the box grown by twice the reach (a crop's edge is
/// then at least a reach away from every cell copied back), one crop at a
/// time, so the memory is that of the largest crop. When the crops would
/// cover more than twice the map's cells, or the reach is not finite or
/// spans the map, the whole grid is prepared again.
///
/// # Errors
/// [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`
/// (`grid` may then be partly updated: callers stage it on a copy).
pub fn reprepare_within<const D: usize>(
    base: &Grid<D>,
    grid: &mut Grid<D>,
    opts: &MapOptions,
    changed: &[CellBox<D>],
    budget: &WorkBudget,
) -> Result<(), MapError> {
    let size = base.size();
    let radius = opts
        .inflation
        .as_ref()
        .map_or(0.0, |l| l.radius)
        .max(opts.robot_radius)
        .max(0.0);
    let reach_cells = (radius / base.resolution()).ceil() + 1.0;
    let longest = size.iter().copied().max().unwrap_or(0) as f64;
    // A box edited twice in one batch is re-prepared once.
    let mut boxes: Vec<CellBox<D>> = changed.iter().filter(|b| !b.is_empty()).copied().collect();
    boxes.sort_unstable_by_key(|b| (b.lo, b.hi));
    boxes.dedup();
    let crops: Vec<CellBox<D>> = boxes
        .iter()
        .map(|b| b.grown(2 * reach_cells.min(longest) as usize, size))
        .collect();
    let crop_cells: usize = crops.iter().map(CellBox::cells).sum();
    // Crop by crop, memory stays that of the largest crop; past twice the
    // map's cells, the whole map at once is the cheaper work.
    if !(reach_cells.is_finite() && 2.0 * reach_cells < longest)
        || crop_cells > base.cell_count().saturating_mul(2)
    {
        *grid = prepare_within(base, opts, budget)?;
        return Ok(());
    }
    let reach = reach_cells as usize;
    for (b, crop) in boxes.iter().zip(&crops) {
        budget.check("re-inflating the edited cells")?;
        let part = prepare_within(&base.crop(crop)?, opts, budget)?;
        let target = b.grown(reach, size);
        let at = std::array::from_fn(|a| target.lo[a] - crop.lo[a]);
        grid.copy_box_from(&part, at, &target);
    }
    Ok(())
}

/// [`prepare_within`] with no budget. Never fails.
pub fn prepare<const D: usize>(base: &Grid<D>, opts: &MapOptions) -> Grid<D> {
    match prepare_within(base, opts, &WorkBudget::unlimited()) {
        Ok(g) => g,
        Err(_) => unreachable!("an unlimited budget never runs out"),
    }
}

/// Raises the cost of every free cell of `grid` within `layer.radius` of an
/// obstacle cell of `base` (centre to centre) to the inflation layer's
/// cost at that distance when that is higher (see [`InflationLayer`];
/// `inscribed` is the robot radius). `grid` is `base` after inflation by
/// `inscribed`, so cells at or inside it are already obstacles.
///
/// # Errors
/// [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`.
pub fn add_inflation_costs<const D: usize>(
    base: &Grid<D>,
    grid: &mut Grid<D>,
    inscribed: f64,
    layer: &InflationLayer,
    budget: &WorkBudget,
) -> Result<(), MapError> {
    let res = base.resolution();
    let r_cells = layer.radius / res;
    if r_cells.is_nan() || r_cells <= 0.0 || base.blocked_count() == 0 {
        return Ok(());
    }
    let r2 = r_cells * r_cells;
    let cap = (r2 + RADIUS_SLACK * r2.max(1.0))
        .min((FAR - 2) as f64)
        .floor() as u32;
    let dist = capped_squared_distances(base, cap, budget)?;
    // One exp per distinct squared distance: there are at most `cap + 1`.
    let mut by_d2: Vec<Option<u8>> = vec![None; cap as usize + 1];
    let blocked = grid.blocked_cells().to_vec();
    let costs = grid.costs_mut();
    for ((c, &d2), &b) in costs.iter_mut().zip(&dist).zip(&blocked) {
        if b || d2 == FAR {
            continue;
        }
        let inflated = *by_d2[d2 as usize].get_or_insert_with(|| {
            let d = f64::from(d2).sqrt() * res;
            let factor = (-layer.cost_scaling_factor * (d - inscribed)).exp();
            (f64::from(MAX_CELL_COST) * factor.min(1.0)) as u8
        });
        *c = (*c).max(inflated);
    }
    grid.compact_costs();
    Ok(())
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
    fn inflation_layer_costs_decay_like_nav2() {
        let mut base = Grid::<2>::empty([21, 21], 0.1, [0.0; 2]).unwrap();
        base.set_blocked([10, 10], true);
        let opts = MapOptions {
            robot_radius: 0.2,
            inflation: Some(InflationLayer {
                radius: 0.5,
                cost_scaling_factor: 5.0,
            }),
            ..MapOptions::default()
        };
        let g = prepare_within(&base, &opts, &WorkBudget::unlimited()).unwrap();
        let cost = |x: i64, y: i64| g.cost_at(g.index([x, y]).unwrap());
        assert!(g.is_blocked([12, 10]), "inside the inscribed radius");
        assert!(!g.is_blocked([13, 10]));
        // 252·exp(−5·(d − 0.2)), truncated.
        assert_eq!(cost(13, 10), (252.0 * (-5.0f64 * 0.1).exp()) as u8);
        assert_eq!(cost(15, 10), (252.0 * (-5.0f64 * 0.3).exp()) as u8);
        assert_eq!(cost(13, 14), (252.0 * (-5.0 * (0.5f64 - 0.2)).exp()) as u8);
        assert_eq!(cost(16, 10), 0, "beyond the inflation radius");
        // Costs already in the map stay when higher.
        let mut costly = base.clone().with_costs(vec![200; 441]).unwrap();
        costly.set_blocked([10, 10], true);
        let g = prepare_within(&costly, &opts, &WorkBudget::unlimited()).unwrap();
        assert_eq!(g.cost_at(g.index([13, 10]).unwrap()), 200);
        // No layer: only the robot radius.
        let plain = MapOptions {
            inflation: None,
            ..opts
        };
        let g = prepare_within(&base, &plain, &WorkBudget::unlimited()).unwrap();
        assert!(!g.has_costs());
        assert_eq!(g, inflate(&base, 0.2));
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
        let all = WorkBudget::unlimited();
        assert_eq!(
            capped_squared_distances(&g, 100, &all).unwrap(),
            vec![1, 0, 1, 4, 9]
        );
        assert_eq!(
            capped_squared_distances(&g, 4, &all).unwrap(),
            vec![1, 0, 1, 4, FAR]
        );
        let empty = Grid::<2>::empty([3, 2], 1.0, [0.0; 2]).unwrap();
        assert_eq!(
            capped_squared_distances(&empty, 100, &all).unwrap(),
            vec![FAR; 6]
        );
    }

    /// The exact squared distances (uncapped) against brute force, on
    /// grids with long runs where the envelope has many parabolas.
    #[test]
    fn capped_distances_match_brute_force() {
        let mut rng = Rng(0xDEAD_BEEF_0BAD_F00D);
        for trial in 0..20 {
            let size = [
                1 + (rng.next() % 40) as usize,
                1 + (rng.next() % 30) as usize,
            ];
            let mut g = Grid::<2>::empty(size, 1.0, [0.0; 2]).unwrap();
            for b in g.blocked_cells_mut() {
                *b = rng.next() % 100 < 3;
            }
            let cap = (rng.next() % 400) as u32;
            let got = capped_squared_distances(&g, cap, &WorkBudget::unlimited()).unwrap();
            for (i, &d) in got.iter().enumerate() {
                let c = g.cell_of_index(i);
                let best = (0..g.cell_count())
                    .filter(|&j| g.blocked_cells()[j])
                    .map(|j| {
                        let o = g.cell_of_index(j);
                        (c[0].abs_diff(o[0]).pow(2) + c[1].abs_diff(o[1]).pow(2)) as u32
                    })
                    .min();
                let want = best.filter(|&b| b <= cap).unwrap_or(FAR);
                assert_eq!(d, want, "trial {trial} cell {c:?} cap {cap}");
            }
        }
    }

    #[test]
    fn stops_when_the_budget_runs_out() {
        let mut g = Grid::<2>::empty([600, 600], 1.0, [0.0; 2]).unwrap();
        g.set_blocked([3, 3], true);
        let past = std::time::Instant::now() - std::time::Duration::from_millis(1);
        assert_eq!(
            inflate_within(&g, 2.0, &WorkBudget::new(Some(past), None)).unwrap_err(),
            MapError::OutOfTime { stage: "inflating" }
        );
    }

    /// Re-preparing only the boxes around the edits gives exactly the grid
    /// that preparing the whole map again gives: random maps with costs,
    /// random edits (near borders too), robot radius and inflation layer,
    /// in 2D and 3D, and edits that fall back to the whole map.
    #[test]
    fn reprepare_equals_preparing_everything_again() {
        fn trial<const D: usize>(rng: &mut Rng, size: [usize; D], opts: &MapOptions) {
            let cells: usize = size.iter().product();
            let blocked = (0..cells).map(|_| rng.next() % 100 < 4).collect();
            let costs = (0..cells).map(|_| (rng.next() % 3 * 40) as u8).collect();
            let mut base = Grid::from_blocked(size, 0.1, [0.0; D], blocked)
                .unwrap()
                .with_costs(costs)
                .unwrap();
            let mut grid = prepare(&base, opts);
            let mut boxes = Vec::new();
            for _ in 0..(1 + rng.next() % 3) {
                let lo: [usize; D] = std::array::from_fn(|a| (rng.next() as usize) % size[a]);
                let hi: [usize; D] =
                    std::array::from_fn(|a| (lo[a] + 1 + (rng.next() as usize) % 4).min(size[a]));
                let b = CellBox::new(lo, hi);
                for i in 0..cells {
                    let c = base.cell_of_index(i);
                    if (0..D).all(|a| c[a] >= lo[a] && c[a] < hi[a]) {
                        let v = rng.next() % 3;
                        base.blocked_cells_mut()[i] = v == 0;
                        base.costs_mut()[i] = if v == 1 { 100 } else { 0 };
                    }
                }
                base.compact_costs();
                boxes.push(b);
            }
            if rng.next().is_multiple_of(2) {
                boxes.push(boxes[0]); // the same box twice in a batch
            }
            reprepare_within(&base, &mut grid, opts, &boxes, &WorkBudget::unlimited()).unwrap();
            let want = prepare(&base, opts);
            assert_eq!(
                grid.blocked_cells(),
                want.blocked_cells(),
                "{size:?} {boxes:?}"
            );
            assert_eq!(grid.costs(), want.costs(), "{size:?} {boxes:?}");
        }
        let mut rng = Rng(0x5eed_1234);
        let layer = Some(InflationLayer {
            radius: 0.45,
            cost_scaling_factor: 3.0,
        });
        for (robot_radius, inflation) in [(0.0, None), (0.15, None), (0.1, layer), (0.0, layer)] {
            let opts = MapOptions {
                robot_radius,
                inflation,
                ..MapOptions::default()
            };
            for _ in 0..40 {
                trial(&mut rng, [40, 33], &opts);
            }
            for _ in 0..10 {
                trial(&mut rng, [14, 12, 11], &opts);
            }
            // Radii that reach across the map: the whole map again.
            let wide = MapOptions {
                robot_radius: 2.0,
                ..opts
            };
            trial(&mut rng, [40, 33], &wide);
        }
    }
}
