//! The variety generators of the training mix (`variety2d`, `variety3d`) and
//! the conservative resampling of any grid onto the model's input grid.
//!
//! # Variety generators
//! One [`ChaCha8Rng`] per scene, `ChaCha8Rng::seed_from_u64(seed ^ SALT)`
//! with [`SALT_VARIETY2D`] (`b"dgvar2d\0"`) or [`SALT_VARIETY3D`]
//! (`b"dgvar3d\0"`), distinct from every benchmark family's salt. Draw order:
//! the map size (one `random::<f64>()`: below [`NATIVE_SIZE_FRACTION`] the
//! model size, otherwise one `random_range(lo..=hi)` per axis), then per
//! obstacle draw the count (`random_range`, scaled by area/volume relative to
//! the model size, at least 3), then per obstacle the kind
//! (`random::<f64>()` < 0.45: ball, else axis-aligned box), the size class
//! (`random::<f64>()`: < 0.5 small, < 0.85 medium, else large), the radius
//! (ball) or one half-extent per axis (box), then the centre (one
//! `random_range(0.0..=side)` per axis, so obstacles may cross the border and
//! are clipped). Start/goal: like `paper2d` — start then goal uniform per axis,
//! accepted with clearance ≥ 2 cells, distance ≥ a fraction of the map
//! diagonal and an [`astar`] path between their cells; [`PAIR_TRIES`] tries
//! per obstacle draw, up to [`VARIETY_REDRAWS`] draws, else `None`.
//!
//! Cells are occupied when their centre lies inside or on an obstacle, as in
//! the benchmark's rasteriser. Resolution 1, origin 0, so world = cell
//! coordinates.
//!
//! # Conservative resampling
//! [`to_model_grid`]: model cell `j` on an axis of source size `S` and model
//! size `M` covers source interval `[j·S/M, (j+1)·S/M)`; it is blocked when any
//! source cell that interval overlaps (with positive length) is blocked. For
//! `S = M` this is the identity. It never hides an obstacle from the model,
//! but it grows obstacles by up to one model cell when `S ≠ M`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::map::{distance, Grid};
use crate::scenes::clearance;
use crate::scenes::generate::PAIR_TRIES;
use crate::scenes::reference::astar;

/// RNG salt of `variety2d` (`b"dgvar2d\0"`).
pub const SALT_VARIETY2D: u64 = u64::from_be_bytes(*b"dgvar2d\0");
/// RNG salt of `variety3d` (`b"dgvar3d\0"`).
pub const SALT_VARIETY3D: u64 = u64::from_be_bytes(*b"dgvar3d\0");
/// Probability that a variety scene uses the model's own size.
pub const NATIVE_SIZE_FRACTION: f64 = 0.25;
/// Obstacle draws per variety scene before it is given up (`None`).
pub const VARIETY_REDRAWS: usize = 50;

/// An obstacle of the variety generators, cell coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape<const D: usize> {
    /// Circle / sphere.
    Ball {
        /// Centre.
        centre: [f64; D],
        /// Radius.
        radius: f64,
    },
    /// Axis-aligned rectangle / box.
    Box {
        /// Centre.
        centre: [f64; D],
        /// Half extent per axis.
        half: [f64; D],
    },
}

impl<const D: usize> Shape<D> {
    fn contains(&self, p: [f64; D]) -> bool {
        match self {
            Shape::Ball { centre, radius } => {
                (0..D).map(|a| (p[a] - centre[a]).powi(2)).sum::<f64>() <= radius * radius
            }
            Shape::Box { centre, half } => (0..D).all(|a| (p[a] - centre[a]).abs() <= half[a]),
        }
    }

    fn extent(&self) -> ([f64; D], [f64; D]) {
        let (c, h) = match self {
            Shape::Ball { centre, radius } => (*centre, [*radius; D]),
            Shape::Box { centre, half } => (*centre, *half),
        };
        let mut lo = [0.0; D];
        let mut hi = [0.0; D];
        for a in 0..D {
            lo[a] = c[a] - h[a];
            hi[a] = c[a] + h[a];
        }
        (lo, hi)
    }
}

/// Parameters of one variety family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarietyParams<const D: usize> {
    /// The model grid size (used when the native size is drawn).
    pub model_size: [usize; D],
    /// Inclusive range of other map sizes, per axis.
    pub size_range: (usize, usize),
    /// Obstacle count range at the model size (scaled by area/volume).
    pub count: (usize, usize),
    /// Size classes (small, medium, large): radius / half-extent ranges at
    /// the model size, scaled by `min(size) / min(model_size)`.
    pub classes: [(f64, f64); 3],
    /// Minimum start–goal distance as a fraction of the map diagonal.
    pub min_distance_fraction: f64,
    /// Minimum clearance of start and goal, cells.
    pub min_clearance: f64,
    /// The RNG salt.
    pub salt: u64,
}

/// The 2D variety family: 64–160 cells per axis (non-square), 8–28
/// obstacles per 100×100, circles and rectangles of radius / half-extent
/// 1–4, 4–9 or 9–16 cells.
pub const VARIETY2D: VarietyParams<2> = VarietyParams {
    model_size: [100, 100],
    size_range: (64, 160),
    count: (8, 28),
    classes: [(1.0, 4.0), (4.0, 9.0), (9.0, 16.0)],
    min_distance_fraction: 0.35,
    min_clearance: 2.0,
    salt: SALT_VARIETY2D,
};

/// The 3D variety family: 40–64 cells per axis, 6–14 obstacles per 50³,
/// spheres and boxes of radius / half-extent 2–5, 5–9 or 8–12 cells.
pub const VARIETY3D: VarietyParams<3> = VarietyParams {
    model_size: [50, 50, 50],
    size_range: (40, 64),
    count: (6, 14),
    classes: [(2.0, 5.0), (5.0, 9.0), (8.0, 12.0)],
    min_distance_fraction: 0.45,
    min_clearance: 2.0,
    salt: SALT_VARIETY3D,
};

/// A variety scene: the grid (resolution 1, origin 0) and start/goal.
#[derive(Debug, Clone, PartialEq)]
pub struct VarietyScene<const D: usize> {
    /// The source grid.
    pub grid: Grid<D>,
    /// Start, cell (= world) coordinates.
    pub start: [f64; D],
    /// Goal.
    pub goal: [f64; D],
    /// The obstacles that were rasterised.
    pub shapes: Vec<Shape<D>>,
}

/// Rasterises shapes onto a `size` grid (cell blocked when its centre is
/// inside or on a shape). `None` only for a zero size.
pub fn rasterise<const D: usize>(size: [usize; D], shapes: &[Shape<D>]) -> Option<Grid<D>> {
    let mut grid = Grid::empty(size, 1.0, [0.0; D]).ok()?;
    for s in shapes {
        let (elo, ehi) = s.extent();
        let mut lo = [0i64; D];
        let mut hi = [0i64; D];
        for a in 0..D {
            lo[a] = ((elo[a] - 0.5).ceil().max(0.0)) as i64;
            hi[a] = ((ehi[a] - 0.5).floor().min(size[a] as f64 - 1.0)) as i64;
        }
        if (0..D).any(|a| lo[a] > hi[a]) {
            continue;
        }
        let mut k = lo;
        loop {
            let mut p = [0.0; D];
            for a in 0..D {
                p[a] = k[a] as f64 + 0.5;
            }
            if s.contains(p) {
                grid.set_blocked(k, true);
            }
            let mut a = 0;
            loop {
                if a == D {
                    break;
                }
                if k[a] < hi[a] {
                    k[a] += 1;
                    break;
                }
                k[a] = lo[a];
                a += 1;
            }
            if a == D {
                break;
            }
        }
    }
    Some(grid)
}

/// The variety scene of `seed` (see the module docs), `None` when no
/// acceptable start/goal pair was found in [`VARIETY_REDRAWS`] draws.
pub fn variety<const D: usize>(params: &VarietyParams<D>, seed: u64) -> Option<VarietyScene<D>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ params.salt);
    let mut size = params.model_size;
    if rng.random::<f64>() >= NATIVE_SIZE_FRACTION {
        for s in size.iter_mut() {
            *s = rng.random_range(params.size_range.0..=params.size_range.1);
        }
    }
    let model_cells: f64 = params.model_size.iter().map(|&s| s as f64).product();
    let cells: f64 = size.iter().map(|&s| s as f64).product();
    let min_side = *size.iter().min()? as f64;
    let model_min = *params.model_size.iter().min()? as f64;
    let scale = min_side / model_min;
    let mut diag = 0.0;
    for &s in &size {
        diag += (s as f64).powi(2);
    }
    let min_distance = params.min_distance_fraction * diag.sqrt();
    for _ in 0..VARIETY_REDRAWS {
        let n = rng.random_range(params.count.0..=params.count.1);
        let n = ((n as f64 * cells / model_cells).round() as usize).max(3);
        let mut shapes = Vec::with_capacity(n);
        for _ in 0..n {
            let is_ball = rng.random::<f64>() < 0.45;
            let u = rng.random::<f64>();
            let (lo, hi) = params.classes[if u < 0.5 {
                0
            } else if u < 0.85 {
                1
            } else {
                2
            }];
            let (lo, hi) = (lo * scale, hi * scale);
            let shape = if is_ball {
                let radius = rng.random_range(lo..=hi);
                let mut centre = [0.0; D];
                for a in 0..D {
                    centre[a] = rng.random_range(0.0..=size[a] as f64);
                }
                Shape::Ball { centre, radius }
            } else {
                let mut half = [0.0; D];
                for h in half.iter_mut() {
                    *h = rng.random_range(lo..=hi);
                }
                let mut centre = [0.0; D];
                for a in 0..D {
                    centre[a] = rng.random_range(0.0..=size[a] as f64);
                }
                Shape::Box { centre, half }
            };
            shapes.push(shape);
        }
        let grid = rasterise(size, &shapes)?;
        for _ in 0..PAIR_TRIES {
            let mut start = [0.0; D];
            let mut goal = [0.0; D];
            for a in 0..D {
                start[a] = rng.random_range(0.0..size[a] as f64);
            }
            for a in 0..D {
                goal[a] = rng.random_range(0.0..size[a] as f64);
            }
            if distance(start, goal) < min_distance
                || clearance(&grid, start, params.min_clearance) < params.min_clearance
                || clearance(&grid, goal, params.min_clearance) < params.min_clearance
            {
                continue;
            }
            let cs = grid.containing_cell(grid.world_to_cell(start));
            let cg = grid.containing_cell(grid.world_to_cell(goal));
            if let (Some(cs), Some(cg)) = (cs, cg) {
                if astar(&grid, cs, cg).is_some() {
                    return Some(VarietyScene {
                        grid,
                        start,
                        goal,
                        shapes,
                    });
                }
            }
        }
    }
    None
}

/// Per-axis source-cell ranges (inclusive) overlapped by each model cell.
fn overlap_ranges(source: usize, model: usize) -> Vec<(usize, usize)> {
    (0..model)
        .map(|j| {
            let lo = j * source / model;
            let hi = ((j + 1) * source).div_ceil(model) - 1;
            (lo, hi.min(source - 1).max(lo))
        })
        .collect()
}

/// Resamples `grid` onto a `model` grid (resolution 1, origin 0) with the
/// conservative rule of the module docs. `None` only for a zero size.
pub fn to_model_grid<const D: usize>(grid: &Grid<D>, model: [usize; D]) -> Option<Grid<D>> {
    let size = grid.size();
    if size == model {
        return Grid::from_blocked(model, 1.0, [0.0; D], grid.blocked_cells().to_vec()).ok();
    }
    let ranges: Vec<Vec<(usize, usize)>> =
        (0..D).map(|a| overlap_ranges(size[a], model[a])).collect();
    let mut out = Grid::empty(model, 1.0, [0.0; D]).ok()?;
    let cells = out.cell_count();
    for idx in 0..cells {
        let m = out.cell_of_index(idx);
        let mut lo = [0i64; D];
        let mut hi = [0i64; D];
        for a in 0..D {
            let (l, h) = ranges[a][m[a]];
            lo[a] = l as i64;
            hi[a] = h as i64;
        }
        let mut k = lo;
        let mut blocked = false;
        'scan: loop {
            if grid.is_blocked(k) {
                blocked = true;
                break 'scan;
            }
            let mut a = 0;
            loop {
                if a == D {
                    break 'scan;
                }
                if k[a] < hi[a] {
                    k[a] += 1;
                    break;
                }
                k[a] = lo[a];
                a += 1;
            }
        }
        if blocked {
            out.blocked_cells_mut()[idx] = true;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn salts_differ_from_benchmark_salts() {
        use crate::scenes::generate::*;
        for s in [SALT_VARIETY2D, SALT_VARIETY3D] {
            for b in [
                SALT_PAPER2D,
                SALT_PAPER2D_FIXED,
                SALT_PAPER3D,
                SALT_NAV2_REAL,
            ] {
                assert_ne!(s, b);
            }
        }
        assert_ne!(SALT_VARIETY2D, SALT_VARIETY3D);
    }

    #[test]
    fn overlap_ranges_cover_exactly() {
        assert_eq!(overlap_ranges(4, 4), vec![(0, 0), (1, 1), (2, 2), (3, 3)]);
        // 2 source cells onto 4 model cells: each model cell inside one.
        assert_eq!(overlap_ranges(2, 4), vec![(0, 0), (0, 0), (1, 1), (1, 1)]);
        // 3 onto 2: model cell 0 = [0, 1.5) overlaps 0 and 1.
        assert_eq!(overlap_ranges(3, 2), vec![(0, 1), (1, 2)]);
        assert_eq!(overlap_ranges(64, 100)[1], (0, 1));
    }

    #[test]
    fn conservative_resampling_never_hides_obstacles() {
        let mut g = Grid::<2>::empty([7, 5], 1.0, [0.0; 2]).unwrap();
        g.set_blocked([3, 2], true);
        let m = to_model_grid(&g, [10, 10]).unwrap();
        // Source cell 3 on x spans model [30/7, 40/7) = [4.29, 5.71): cells 4, 5.
        // y cell 2 spans [4, 6): cells 4, 5.
        for x in 0..10 {
            for y in 0..10 {
                let expect = (4..=5).contains(&x) && (4..=5).contains(&y);
                assert_eq!(m.is_blocked([x, y]), expect, "{x},{y}");
            }
        }
        assert_eq!(
            to_model_grid(&g, [7, 5]).unwrap().blocked_cells(),
            g.blocked_cells()
        );
        let big = Grid::<2>::from_blocked([200, 200], 1.0, [0.0; 2], {
            let mut v = vec![false; 40000];
            v[200 * 101 + 37] = true;
            v
        })
        .unwrap();
        let m = to_model_grid(&big, [100, 100]).unwrap();
        assert_eq!(m.blocked_count(), 1);
        assert!(m.is_blocked([18, 50]));
    }

    #[test]
    fn variety_is_deterministic_and_varied() {
        let a = variety(&VARIETY2D, 1_000_001);
        assert_eq!(a, variety(&VARIETY2D, 1_000_001));
        let mut sizes = std::collections::BTreeSet::new();
        let (mut balls, mut boxes) = (0, 0);
        for seed in 1_000_000..1_000_020u64 {
            let s = variety(&VARIETY2D, seed).expect("scene");
            sizes.insert(s.grid.size());
            for sh in &s.shapes {
                match sh {
                    Shape::Ball { .. } => balls += 1,
                    Shape::Box { .. } => boxes += 1,
                }
            }
            assert!(clearance(&s.grid, s.start, 2.0) >= 2.0);
            assert!(clearance(&s.grid, s.goal, 2.0) >= 2.0);
            assert_eq!(s.grid, rasterise(s.grid.size(), &s.shapes).unwrap());
        }
        assert!(sizes.len() > 5, "{sizes:?}");
        assert!(balls > 10 && boxes > 10);
        let s3 = variety(&VARIETY3D, 1_000_003).expect("3d scene");
        assert!(s3.grid.size().iter().all(|&s| (40..=64).contains(&s)));
    }
}
