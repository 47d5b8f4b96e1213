//! Deterministic scene generators for the benchmark families of
//! `BENCHMARK.md`.
//!
//! Each scene is a function of `(family, seed)` alone (plus the map list for
//! `nav2-real`). Randomness comes from one [`ChaCha8Rng`] per scene, created
//! with `ChaCha8Rng::seed_from_u64(seed ^ SALT)` where `SALT` is the family's
//! constant below (the ASCII bytes of a short family tag, big-endian), so the
//! families draw independent streams for the same seed.
//!
//! # Draw order (part of the contract: changing it changes every scene)
//! Balls (circles/spheres), see [`Ball`]: the count `n = random_range(lo..=hi)`,
//! then per ball the radius `r = random_range(r_lo..=r_hi)` followed by the
//! centre, one `random_range(r..=side − r)` per axis (x, y, z). A cell is
//! occupied when its centre lies inside or on a ball.
//!
//! Random start/goal (`paper2d`, `paper3d`): each try draws the start (one
//! `random_range(0.0..side)` per axis) and then the goal the same way; only
//! then is the pair checked (clearance of both, distance, solvability by
//! [`astar`] between the cells containing them). Up to [`PAIR_TRIES`] tries
//! per obstacle draw; after that the obstacles are redrawn from the same
//! stream, up to [`MAX_REDRAWS`] times.
//!
//! `paper2d-fixed`: see [`paper2d_fixed`] for the skipping rule.
//!
//! `nav2-real`: see [`nav2_real`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::reference::{astar, free_components, los_cells, BLOCKED};
use super::{clearance, Family, Scene};
use crate::map::{distance, Grid};

/// RNG salt of `paper2d` (`b"paper2d\0"`).
pub const SALT_PAPER2D: u64 = u64::from_be_bytes(*b"paper2d\0");
/// RNG salt of `paper2d-fixed` (`b"p2dfixed"`).
pub const SALT_PAPER2D_FIXED: u64 = u64::from_be_bytes(*b"p2dfixed");
/// RNG salt of `paper3d` (`b"paper3d\0"`).
pub const SALT_PAPER3D: u64 = u64::from_be_bytes(*b"paper3d\0");
/// RNG salt of `nav2-real` (`b"nav2real"`).
pub const SALT_NAV2_REAL: u64 = u64::from_be_bytes(*b"nav2real");

/// Start/goal tries per obstacle draw (`paper2d`, `paper3d`).
pub const PAIR_TRIES: usize = 1000;
/// Obstacle draws before the generators give up and use their fallback
/// (`paper2d`, `paper3d`); never reached in practice.
pub const MAX_REDRAWS: usize = 1000;
/// Obstacle attempts of `paper2d-fixed` before its fallback.
pub const MAX_FIXED_ATTEMPTS: u64 = 100_000;
/// Start/goal tries of `nav2-real` before it returns `None`.
pub const NAV2_TRIES: usize = 100_000;

/// A circle (2D) or sphere (3D) obstacle, cell coordinates (= world
/// coordinates for the paper families: resolution 1, origin 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball<const D: usize> {
    /// Centre.
    pub centre: [f64; D],
    /// Radius (≥ 0).
    pub radius: f64,
}

/// Draws `count_lo..=count_hi` balls in the cube `[0, side]^D` (see the module
/// docs for the order).
fn draw_balls<const D: usize>(
    rng: &mut ChaCha8Rng,
    side: f64,
    count: (usize, usize),
    radius: (f64, f64),
) -> Vec<Ball<D>> {
    let n = rng.random_range(count.0..=count.1);
    (0..n)
        .map(|_| {
            let r = rng.random_range(radius.0..=radius.1);
            let mut centre = [0.0; D];
            for c in centre.iter_mut() {
                *c = rng.random_range(r..=side - r);
            }
            Ball { centre, radius: r }
        })
        .collect()
}

/// A cube grid of `side` cells per axis, resolution 1, origin 0, with every
/// cell whose centre is inside or on a ball blocked.
fn rasterise<const D: usize>(side: usize, balls: &[Ball<D>]) -> Grid<D> {
    let cells = side.pow(D as u32);
    let mut blocked = vec![false; cells];
    for b in balls {
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for axis in 0..D {
            // Centres c + 0.5 within [centre − r, centre + r].
            let l = (b.centre[axis] - b.radius - 0.5).ceil().max(0.0);
            let h = (b.centre[axis] + b.radius - 0.5)
                .floor()
                .min(side as f64 - 1.0);
            if l > h {
                lo[axis] = 1;
                hi[axis] = 0;
            } else {
                lo[axis] = l as usize;
                hi[axis] = h as usize;
            }
        }
        if (0..D).any(|a| lo[a] > hi[a]) {
            continue;
        }
        let r2 = b.radius * b.radius;
        let mut k = lo;
        'cells: loop {
            let mut d2 = 0.0;
            let mut idx = 0usize;
            let mut stride = 1usize;
            for (&ki, &ci) in k.iter().zip(&b.centre) {
                let d = ki as f64 + 0.5 - ci;
                d2 += d * d;
                idx += ki * stride;
                stride *= side;
            }
            if d2 <= r2 {
                blocked[idx] = true;
            }
            let mut axis = 0;
            loop {
                if axis == D {
                    break 'cells;
                }
                if k[axis] < hi[axis] {
                    k[axis] += 1;
                    break;
                }
                k[axis] = lo[axis];
                axis += 1;
            }
        }
    }
    // The size is positive and the cell count matches, so this cannot fail;
    // fall back to an empty grid rather than panic.
    Grid::from_blocked([side; D], 1.0, [0.0; D], blocked).unwrap_or_else(|_| {
        Grid::from_blocked([1; D], 1.0, [0.0; D], vec![false]).expect("1-cell grid is valid")
    })
}

/// Whether [`astar`] connects the cells containing two world points.
fn solvable<const D: usize>(grid: &Grid<D>, a: [f64; D], b: [f64; D]) -> bool {
    match (
        grid.containing_cell(grid.world_to_cell(a)),
        grid.containing_cell(grid.world_to_cell(b)),
    ) {
        (Some(ca), Some(cb)) => astar(grid, ca, cb).is_some(),
        _ => false,
    }
}

/// Parameters of a random-start/goal ball family.
struct BallFamily {
    side: usize,
    count: (usize, usize),
    radius: (f64, f64),
    min_clearance: f64,
    min_distance: f64,
}

/// The shared `paper2d` / `paper3d` loop. `None` only after [`MAX_REDRAWS`].
#[allow(clippy::type_complexity)]
fn random_pair_scene<const D: usize>(
    rng: &mut ChaCha8Rng,
    fam: &BallFamily,
) -> Option<(Grid<D>, Vec<Ball<D>>, [f64; D], [f64; D])> {
    let side = fam.side as f64;
    for _ in 0..MAX_REDRAWS {
        let balls = draw_balls::<D>(rng, side, fam.count, fam.radius);
        let grid = rasterise(fam.side, &balls);
        for _ in 0..PAIR_TRIES {
            let mut start = [0.0; D];
            let mut goal = [0.0; D];
            for c in start.iter_mut() {
                *c = rng.random_range(0.0..side);
            }
            for c in goal.iter_mut() {
                *c = rng.random_range(0.0..side);
            }
            if distance(start, goal) >= fam.min_distance
                && clearance(&grid, start, fam.min_clearance) >= fam.min_clearance
                && clearance(&grid, goal, fam.min_clearance) >= fam.min_clearance
                && solvable(&grid, start, goal)
            {
                return Some((grid, balls, start, goal));
            }
        }
    }
    None
}

/// Fallback of the paper families (never reached in practice): an empty cube
/// with start and goal on the main diagonal, 10 % in from the corners.
fn fallback<const D: usize>(side: usize) -> (Grid<D>, [f64; D], [f64; D]) {
    let s = side as f64;
    (rasterise::<D>(side, &[]), [0.1 * s; D], [0.9 * s; D])
}

const PAPER2D: BallFamily = BallFamily {
    side: 100,
    count: (16, 20),
    radius: (0.0, 12.0),
    min_clearance: 2.0,
    min_distance: 50.0,
};

const PAPER3D: BallFamily = BallFamily {
    side: 50,
    count: (6, 10),
    radius: (8.0, 12.0),
    min_clearance: 2.0,
    min_distance: 40.0,
};

/// [`paper2d`] together with the circles that were rasterised (empty only in
/// the never-reached fallback).
pub fn paper2d_with_obstacles(seed: u64) -> (Scene<2>, Vec<Ball<2>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_PAPER2D);
    let (grid, balls, start, goal) =
        random_pair_scene::<2>(&mut rng, &PAPER2D).unwrap_or_else(|| {
            let (g, s, t) = fallback::<2>(PAPER2D.side);
            (g, Vec::new(), s, t)
        });
    let scene = Scene {
        family: Family::Paper2d,
        seed,
        grid,
        start,
        goal,
    };
    (scene, balls)
}

/// The `paper2d` scene of `seed`: 100×100 cells (resolution 1, origin 0),
/// 16–20 circles with radius uniform in [0, 12] and centre uniform in
/// [r, 100 − r]²; start and goal uniform in free space with clearance ≥ 2
/// cells and distance ≥ 50, resampled (and the obstacles redrawn after
/// [`PAIR_TRIES`] failed pairs) until 8-connected [`astar`] joins the cells
/// containing them. RNG: `ChaCha8Rng::seed_from_u64(seed ^ SALT_PAPER2D)`,
/// draw order in the module docs. Always returns; after [`MAX_REDRAWS`]
/// obstacle draws (never seen) it returns an empty map with start (10, 10)
/// and goal (90, 90).
pub fn paper2d(seed: u64) -> Scene<2> {
    paper2d_with_obstacles(seed).0
}

/// [`paper2d_fixed`] together with its circles and the attempt `k` that was
/// accepted (`u64::MAX` for the never-reached fallback).
pub fn paper2d_fixed_with_obstacles(seed: u64) -> (Scene<2>, Vec<Ball<2>>, u64) {
    let start = [5.0, 5.0];
    let goal = [90.0, 90.0];
    let mut found = None;
    for k in 0..MAX_FIXED_ATTEMPTS {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_PAPER2D_FIXED);
        rng.set_stream(k);
        let balls = draw_balls::<2>(&mut rng, 100.0, PAPER2D.count, PAPER2D.radius);
        let grid = rasterise(PAPER2D.side, &balls);
        let free = |p: [f64; 2]| {
            let c = grid.world_to_cell(p);
            los_cells(&grid, c, c)
        };
        if free(start) && free(goal) && solvable(&grid, start, goal) {
            found = Some((grid, balls, k));
            break;
        }
    }
    let (grid, balls, k) =
        found.unwrap_or_else(|| (rasterise(PAPER2D.side, &[]), Vec::new(), u64::MAX));
    let scene = Scene {
        family: Family::Paper2dFixed,
        seed,
        grid,
        start,
        goal,
    };
    (scene, balls, k)
}

/// The `paper2d-fixed` scene of `seed`: `paper2d`'s obstacle distribution
/// with start (5, 5) and goal (90, 90), as in the paper's code.
///
/// Skipping rule: attempt `k = 0, 1, 2, …` draws the circles (same draw
/// order as `paper2d`) from `ChaCha8Rng::seed_from_u64(seed ^
/// SALT_PAPER2D_FIXED)` switched to ChaCha stream `k` (`set_stream(k)`); the
/// first attempt where both points are free (closed cells: (5, 5) and
/// (90, 90) are cell corners, so the four cells around each must be free) and
/// 8-connected [`astar`] joins cells (5, 5) and (90, 90) is the scene. The
/// returned `seed` is the requested one. Skipped attempts live on other ChaCha
/// streams, so they can never coincide with the scene of another seed (in
/// particular not with a training seed ≥ 1,000,000). After
/// [`MAX_FIXED_ATTEMPTS`] (never seen) it returns the empty map.
pub fn paper2d_fixed(seed: u64) -> Scene<2> {
    paper2d_fixed_with_obstacles(seed).0
}

/// [`paper3d`] together with its spheres (empty only in the fallback).
pub fn paper3d_with_obstacles(seed: u64) -> (Scene<3>, Vec<Ball<3>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_PAPER3D);
    let (grid, balls, start, goal) =
        random_pair_scene::<3>(&mut rng, &PAPER3D).unwrap_or_else(|| {
            let (g, s, t) = fallback::<3>(PAPER3D.side);
            (g, Vec::new(), s, t)
        });
    let scene = Scene {
        family: Family::Paper3d,
        seed,
        grid,
        start,
        goal,
    };
    (scene, balls)
}

/// The `paper3d` scene of `seed`: 50×50×50 cells (resolution 1, origin 0),
/// 6–10 spheres with radius uniform in [8, 12] and centre uniform in
/// [r, 50 − r]³; start and goal with clearance ≥ 2, distance ≥ 40, joined by
/// 26-connected [`astar`]. RNG `ChaCha8Rng::seed_from_u64(seed ^
/// SALT_PAPER3D)`; otherwise exactly like [`paper2d`] (fallback: empty cube,
/// start (5, 5, 5), goal (45, 45, 45)).
pub fn paper3d(seed: u64) -> Scene<3> {
    paper3d_with_obstacles(seed).0
}

/// Minimum start/goal clearance of `nav2-real`, world units (metres).
pub const NAV2_MIN_CLEARANCE: f64 = 0.3;
/// Minimum start–goal distance of `nav2-real` as a fraction of the map
/// diagonal — measured over the mapped area (the bounding box of the free
/// cells), since a map_server image is often mostly unknown padding
/// (tb3_sandbox: 19.2 m square image, 5.4 m × 5 m of free space).
pub const NAV2_MIN_DISTANCE_FRACTION: f64 = 0.4;

/// The `nav2-real` scene of `seed` on `maps[seed % maps.len()]` (the caller
/// passes depot, tb3_sandbox, warehouse, in that order).
///
/// RNG `ChaCha8Rng::seed_from_u64(seed ^ SALT_NAV2_REAL)`. Each try draws the
/// start — a free cell `free[random_range(0..free.len())]` (free cells in
/// index order) and a point uniform in it, one `random::<f64>()` per axis —
/// then the goal the same way, so points are uniform over free space. The pair
/// is accepted when the distance is ≥ 40 % of the diagonal of the free
/// cells' bounding box (world units),
/// both points have clearance ≥ 0.3 world units, and the cells containing
/// them are in the same 8-connected component (computed once per call, moves
/// as in [`astar`], so A* finds a path). `None` when `maps` is empty, the map
/// has no free cell, or [`NAV2_TRIES`] tries fail.
///
/// Cost: one flood fill of the map plus O((0.6 / resolution)²) cells per
/// clearance test.
pub fn nav2_real(maps: &[Grid<2>], seed: u64) -> Option<Scene<2>> {
    if maps.is_empty() {
        return None;
    }
    let grid = &maps[(seed % maps.len() as u64) as usize];
    let blocked = grid.blocked_cells();
    let free: Vec<usize> = (0..grid.cell_count()).filter(|&i| !blocked[i]).collect();
    if free.is_empty() {
        return None;
    }
    let labels = free_components(grid);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in &free {
        let cell = grid.cell_of_index(i);
        for axis in 0..2 {
            lo[axis] = lo[axis].min(cell[axis] as f64);
            hi[axis] = hi[axis].max(cell[axis] as f64 + 1.0);
        }
    }
    let min_distance = NAV2_MIN_DISTANCE_FRACTION * distance(lo, hi) * grid.resolution();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_NAV2_REAL);
    let sample = |rng: &mut ChaCha8Rng| {
        let cell = grid.cell_of_index(free[rng.random_range(0..free.len())]);
        let mut c = [0.0; 2];
        for axis in 0..2 {
            c[axis] = cell[axis] as f64 + rng.random::<f64>();
        }
        grid.cell_to_world(c)
    };
    let label_of = |p: [f64; 2]| {
        grid.containing_cell(grid.world_to_cell(p))
            .and_then(|c| grid.index([c[0] as i64, c[1] as i64]))
            .map_or(BLOCKED, |i| labels[i])
    };
    for _ in 0..NAV2_TRIES {
        let start = sample(&mut rng);
        let goal = sample(&mut rng);
        if distance(start, goal) < min_distance
            || clearance(grid, start, NAV2_MIN_CLEARANCE) < NAV2_MIN_CLEARANCE
            || clearance(grid, goal, NAV2_MIN_CLEARANCE) < NAV2_MIN_CLEARANCE
        {
            continue;
        }
        let (ls, lg) = (label_of(start), label_of(goal));
        if ls != BLOCKED && ls == lg {
            return Some(Scene {
                family: Family::Nav2Real,
                seed,
                grid: grid.clone(),
                start,
                goal,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::reference::theta_star;

    fn cell_of<const D: usize>(g: &Grid<D>, p: [f64; D]) -> [usize; D] {
        g.containing_cell(g.world_to_cell(p)).unwrap()
    }

    #[test]
    fn salts_are_distinct_ascii_tags() {
        let s = [
            SALT_PAPER2D,
            SALT_PAPER2D_FIXED,
            SALT_PAPER3D,
            SALT_NAV2_REAL,
        ];
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                assert_ne!(s[i], s[j]);
            }
        }
        assert_eq!(SALT_PAPER2D, 0x7061_7065_7232_6400);
    }

    #[test]
    fn rasterise_uses_cell_centres_inside_or_on() {
        let b = Ball {
            centre: [5.0, 5.0],
            radius: 0.5f64.sqrt(),
        };
        let g = rasterise(10, &[b]);
        // Centres (4.5, 4.5), (5.5, 4.5), … are exactly on the circle.
        assert_eq!(g.blocked_count(), 4);
        assert!(g.is_blocked([4, 4]) && g.is_blocked([5, 5]));
        let g = rasterise(
            10,
            &[Ball {
                centre: [5.0, 5.0],
                radius: 0.0,
            }],
        );
        assert_eq!(g.blocked_count(), 0);
        // A ball reaching over the border is clipped, not a panic.
        let g = rasterise(
            4,
            &[Ball {
                centre: [0.0, 0.0],
                radius: 3.0,
            }],
        );
        assert!(g.is_blocked([0, 0]) && !g.is_blocked([3, 3]));
    }

    #[test]
    fn paper2d_is_deterministic_and_seeds_differ() {
        assert_eq!(paper2d(3), paper2d(3));
        assert_ne!(paper2d(3), paper2d(4));
        assert_ne!(paper2d(3).grid, paper2d(4).grid);
        assert_eq!(paper3d(1), paper3d(1));
        assert_ne!(paper3d(1).start, paper3d(2).start);
        assert_eq!(paper2d_fixed(5), paper2d_fixed(5));
        assert_ne!(paper2d_fixed(5).grid, paper2d_fixed(6).grid);
    }

    #[test]
    fn paper2d_statistics() {
        for seed in 0..50 {
            let (s, balls) = paper2d_with_obstacles(seed);
            assert_eq!(s.family, Family::Paper2d);
            assert_eq!(s.seed, seed);
            assert_eq!(s.grid.size(), [100, 100]);
            assert_eq!(s.grid.resolution(), 1.0);
            assert_eq!(s.grid.origin(), [0.0, 0.0]);
            assert!((16..=20).contains(&balls.len()), "{}", balls.len());
            for b in &balls {
                assert!((0.0..=12.0).contains(&b.radius));
                for c in b.centre {
                    assert!(c >= b.radius && c <= 100.0 - b.radius);
                }
            }
            assert_eq!(s.grid, rasterise(100, &balls));
            assert!(clearance(&s.grid, s.start, 2.0) >= 2.0);
            assert!(clearance(&s.grid, s.goal, 2.0) >= 2.0);
            assert!(distance(s.start, s.goal) >= 50.0);
            let a = astar(&s.grid, cell_of(&s.grid, s.start), cell_of(&s.grid, s.goal));
            assert!(a.is_some(), "seed {seed}");
        }
    }

    #[test]
    fn paper2d_fixed_points_and_solvable() {
        for seed in 0..10 {
            let (s, balls, _k) = paper2d_fixed_with_obstacles(seed);
            assert_eq!(s.family, Family::Paper2dFixed);
            assert_eq!(s.seed, seed);
            assert_eq!(s.start, [5.0, 5.0]);
            assert_eq!(s.goal, [90.0, 90.0]);
            assert!((16..=20).contains(&balls.len()));
            for c in [
                [4, 4],
                [4, 5],
                [5, 4],
                [5, 5],
                [89, 89],
                [89, 90],
                [90, 89],
                [90, 90],
            ] {
                assert!(!s.grid.is_blocked(c), "seed {seed} cell {c:?}");
            }
            assert!(astar(&s.grid, [5, 5], [90, 90]).is_some());
        }
    }

    #[test]
    fn paper2d_fixed_skips_blocked_attempts() {
        // Find a seed whose stream 0 is rejected and check the rule replays.
        let mut skipped = None;
        for seed in 0..200 {
            let (_, _, k) = paper2d_fixed_with_obstacles(seed);
            if k > 0 {
                skipped = Some((seed, k));
                break;
            }
        }
        let (seed, k) = skipped.expect("some seed among 0..200 skips an attempt");
        let (s, balls, _) = paper2d_fixed_with_obstacles(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_PAPER2D_FIXED);
        rng.set_stream(k);
        let again = draw_balls::<2>(&mut rng, 100.0, (16, 20), (0.0, 12.0));
        assert_eq!(again, balls);
        assert_eq!(s.grid, rasterise(100, &again));
    }

    #[test]
    fn paper3d_statistics() {
        for seed in 0..3 {
            let (s, balls) = paper3d_with_obstacles(seed);
            assert_eq!(s.family, Family::Paper3d);
            assert_eq!(s.grid.size(), [50, 50, 50]);
            assert!((6..=10).contains(&balls.len()));
            for b in &balls {
                assert!((8.0..=12.0).contains(&b.radius));
                for c in b.centre {
                    assert!(c >= b.radius && c <= 50.0 - b.radius);
                }
            }
            assert!(clearance(&s.grid, s.start, 2.0) >= 2.0);
            assert!(clearance(&s.grid, s.goal, 2.0) >= 2.0);
            assert!(distance(s.start, s.goal) >= 40.0);
            assert!(astar(&s.grid, cell_of(&s.grid, s.start), cell_of(&s.grid, s.goal)).is_some());
        }
    }

    #[test]
    fn theta_star_on_paper_scenes() {
        for seed in 0..8 {
            let s = paper2d(seed);
            let (path, cost) = theta_star(&s.grid, s.start, s.goal).expect("solvable");
            assert_eq!(path[0], s.start);
            assert_eq!(*path.last().unwrap(), s.goal);
            for w in path.windows(2) {
                assert!(super::super::line_of_sight(&s.grid, w[0], w[1]));
            }
            let (cs, cg) = (cell_of(&s.grid, s.start), cell_of(&s.grid, s.goal));
            let (_, ac) = astar(&s.grid, cs, cg).unwrap();
            let offs = distance(s.start, s.grid.cell_center(cs))
                + distance(s.goal, s.grid.cell_center(cg));
            assert!(
                cost <= ac * s.grid.resolution() + offs + 1e-9,
                "seed {seed}"
            );
            assert!(cost >= distance(s.start, s.goal) - 1e-9);
        }
        let s = paper3d(0);
        let (path, cost) = theta_star(&s.grid, s.start, s.goal).expect("solvable");
        for w in path.windows(2) {
            assert!(super::super::line_of_sight(&s.grid, w[0], w[1]));
        }
        let (cs, cg) = (cell_of(&s.grid, s.start), cell_of(&s.grid, s.goal));
        let (_, ac) = astar(&s.grid, cs, cg).unwrap();
        let offs =
            distance(s.start, s.grid.cell_center(cs)) + distance(s.goal, s.grid.cell_center(cg));
        assert!(cost <= ac + offs + 1e-9);
    }

    /// 200×120 cells at 0.05 m: outer walls, an inner wall with a door, and a
    /// sealed room that must never receive a start or goal paired with the
    /// outside.
    fn synthetic_map(origin: [f64; 2]) -> Grid<2> {
        let (w, h) = (200i64, 120i64);
        let mut g = Grid::<2>::empty([200, 120], 0.05, origin).unwrap();
        for x in 0..w {
            g.set_blocked([x, 0], true);
            g.set_blocked([x, h - 1], true);
        }
        for y in 0..h {
            g.set_blocked([0, y], true);
            g.set_blocked([w - 1, y], true);
            // Inner wall at x = 100 with a door y ∈ 50..70.
            if !(50..70).contains(&y) {
                g.set_blocked([100, y], true);
            }
        }
        // Sealed room x ∈ 20..50, y ∈ 80..110 (walls one cell thick).
        for x in 20..50 {
            g.set_blocked([x, 80], true);
            g.set_blocked([x, 109], true);
        }
        for y in 80..110 {
            g.set_blocked([20, y], true);
            g.set_blocked([49, y], true);
        }
        g
    }

    #[test]
    fn nav2_real_respects_constraints() {
        let maps = vec![
            synthetic_map([-3.0, -2.0]),
            synthetic_map([0.0, 0.0]),
            synthetic_map([1.5, -7.25]),
        ];
        assert_eq!(nav2_real(&[], 1), None);
        for seed in 0..12u64 {
            let s = nav2_real(&maps, seed).expect("scene");
            assert_eq!(s.family, Family::Nav2Real);
            assert_eq!(s.seed, seed);
            assert_eq!(s.grid, maps[(seed % 3) as usize]);
            let g = &s.grid;
            let (lo, hi) = g.world_bounds();
            assert!(distance(s.start, s.goal) >= 0.4 * distance(lo, hi));
            assert!(clearance(g, s.start, 0.3) >= 0.3);
            assert!(clearance(g, s.goal, 0.3) >= 0.3);
            assert!(astar(g, cell_of(g, s.start), cell_of(g, s.goal)).is_some());
            let (path, _) = theta_star(g, s.start, s.goal).expect("theta*");
            for w in path.windows(2) {
                assert!(super::super::line_of_sight(g, w[0], w[1]));
            }
        }
        assert_eq!(nav2_real(&maps, 4), nav2_real(&maps, 4));
        assert_ne!(nav2_real(&maps, 4), nav2_real(&maps, 7));
    }

    #[test]
    fn nav2_real_gives_up_on_hopeless_maps() {
        // Entirely blocked, and too cramped for 0.3 m clearance.
        let full = Grid::<2>::from_blocked([10, 10], 0.05, [0.0; 2], vec![true; 100]).unwrap();
        assert_eq!(nav2_real(&[full], 0), None);
        let tiny = Grid::<2>::empty([8, 8], 0.05, [0.0; 2]).unwrap();
        assert_eq!(nav2_real(&[tiny], 0), None);
    }
}
