//! Hard benchmark families: walls with narrow gaps and U-shaped traps (2D),
//! slabs with small openings (3D), plus the rasterising and start/goal
//! helpers that [`super::indoor`] shares.
//!
//! Uniform sampling is cheap on blob-like obstacles; these families are built
//! so that it is not (see `BENCHMARK.md`, "Hard families"). Every scene is a
//! pure function of the seed, with the same seed rules as the paper families:
//! seeds 0–499 are for evaluation, training uses seeds ≥ 1,000,000 of the
//! same generators.
//!
//! | family | cells (resolution) | what makes it hard |
//! |---|---|---|
//! | `gaps2d` | 100 × 100 (1) | 2–4 walls across the map, each with 1–2 gaps 2–3 cells wide; start and goal on opposite sides |
//! | `trap-start2d` | 100 × 100 (1) | a 2-cell-thick cup around the start whose opening faces away from the goal, plus 3–6 circles |
//! | `trap-goal2d` | 100 × 100 (1) | the same cup around the goal, opening away from the start |
//! | `gaps3d` | 50 × 50 × 50 (1) | 2–3 slabs across the cube, each with 1–2 square holes 3–4 cells wide, plus 2–5 boxes |
//!
//! # Randomness and draw order
//! One [`ChaCha8Rng`] per scene, `ChaCha8Rng::seed_from_u64(seed ^ SALT)`
//! with the family's salt below (ASCII bytes, big-endian). Each family's doc
//! gives its draw order, which is part of the contract: changing it changes
//! every scene. Integer ranges are drawn with `random_range(lo..=hi)`, real
//! ones with `random_range(lo..hi)`. A try whose start/goal pair fails the
//! family's checks draws a new pair from the same stream (up to
//! [`PAIR_TRIES`] pairs per obstacle draw), then the obstacles are redrawn
//! from the same stream (up to [`MAX_REDRAWS`] times, never reached; the
//! fallback is the empty map with start and goal 10 % in from opposite
//! corners).
//!
//! Obstacles are axis-aligned boxes of whole cells and balls (a cell is
//! blocked when its centre lies inside or on the ball, as in
//! [`super::generate`]). Start and goal have clearance ([`super::clearance`])
//! of at least the family's minimum and 8/26-connected [`astar`] joins the
//! cells containing them.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::reference::{astar, line_of_sight};
use super::{clearance, Family, Scene};
use crate::map::{distance, Grid};

/// RNG salt of `gaps2d` (`b"gaps2d\0\0"`).
pub const SALT_GAPS2D: u64 = u64::from_be_bytes(*b"gaps2d\0\0");
/// RNG salt of `trap-start2d` (`b"trapst2d"`).
pub const SALT_TRAP_START2D: u64 = u64::from_be_bytes(*b"trapst2d");
/// RNG salt of `trap-goal2d` (`b"trapgl2d"`).
pub const SALT_TRAP_GOAL2D: u64 = u64::from_be_bytes(*b"trapgl2d");
/// RNG salt of `gaps3d` (`b"gaps3d\0\0"`).
pub const SALT_GAPS3D: u64 = u64::from_be_bytes(*b"gaps3d\0\0");

/// Start/goal pairs tried per obstacle draw.
pub const PAIR_TRIES: usize = 200;
/// Obstacle draws before a generator falls back to the empty map (never
/// reached in practice).
pub const MAX_REDRAWS: usize = 100;

/// Occupancy cells under construction: `size` cells per axis, x fastest,
/// resolution and origin applied only by [`Canvas::into_grid`].
#[derive(Debug, Clone)]
pub(super) struct Canvas<const D: usize> {
    size: [usize; D],
    blocked: Vec<bool>,
}

impl<const D: usize> Canvas<D> {
    /// An all-free canvas.
    pub(super) fn new(size: [usize; D]) -> Self {
        Self {
            size,
            blocked: vec![false; size.iter().product()],
        }
    }

    /// Sets every cell `k` with `lo ≤ k < hi` (per axis, clipped to the
    /// canvas) to `value`.
    pub(super) fn fill_box(&mut self, lo: [i64; D], hi: [i64; D], value: bool) {
        let mut l = [0usize; D];
        let mut h = [0usize; D];
        for axis in 0..D {
            let s = self.size[axis] as i64;
            let (a, b) = (lo[axis].clamp(0, s), hi[axis].clamp(0, s));
            if a >= b {
                return;
            }
            l[axis] = a as usize;
            h[axis] = b as usize;
        }
        // Odometer over the rows (axes 1..D); each row is one slice on x.
        let mut k = l;
        loop {
            let mut idx = 0usize;
            let mut stride = 1usize;
            for axis in 0..D {
                if axis > 0 {
                    idx += k[axis] * stride;
                }
                stride *= self.size[axis];
            }
            self.blocked[idx + l[0]..idx + h[0]].fill(value);
            let mut axis = 1;
            loop {
                if axis >= D {
                    return;
                }
                if k[axis] + 1 < h[axis] {
                    k[axis] += 1;
                    break;
                }
                k[axis] = l[axis];
                axis += 1;
            }
        }
    }

    /// Blocks every cell whose centre lies inside or on the ball (cell
    /// coordinates).
    pub(super) fn fill_ball(&mut self, centre: [f64; D], radius: f64) {
        let mut lo = [0i64; D];
        let mut hi = [0i64; D];
        for axis in 0..D {
            lo[axis] = (centre[axis] - radius - 0.5).ceil() as i64;
            hi[axis] = (centre[axis] + radius - 0.5).floor() as i64 + 1;
        }
        let mut k = [0i64; D];
        let cells: i64 = (0..D).map(|a| (hi[a] - lo[a]).max(0)).product();
        for n in 0..cells {
            let mut rest = n;
            let mut d2 = 0.0;
            for axis in 0..D {
                let span = hi[axis] - lo[axis];
                k[axis] = lo[axis] + rest % span;
                rest /= span;
                let d = k[axis] as f64 + 0.5 - centre[axis];
                d2 += d * d;
            }
            if d2 <= radius * radius {
                self.fill_box(k, k.map(|c| c + 1), true);
            }
        }
    }

    /// The grid at `resolution`, origin 0.
    pub(super) fn into_grid(self, resolution: f64) -> Grid<D> {
        let size = self.size;
        Grid::from_blocked(size, resolution, [0.0; D], self.blocked)
            .expect("canvas sizes are positive and the resolution is a positive constant")
    }
}

/// One point, `random_range(lo[a]..hi[a])` per axis (x first), cell
/// coordinates.
pub(super) fn draw_point<const D: usize>(
    rng: &mut ChaCha8Rng,
    lo: [f64; D],
    hi: [f64; D],
) -> [f64; D] {
    let mut p = [0.0; D];
    for axis in 0..D {
        p[axis] = rng.random_range(lo[axis]..hi[axis]);
    }
    p
}

/// Whether [`astar`] connects the cells containing two world points.
pub(super) fn solvable<const D: usize>(grid: &Grid<D>, a: [f64; D], b: [f64; D]) -> bool {
    match (
        grid.containing_cell(grid.world_to_cell(a)),
        grid.containing_cell(grid.world_to_cell(b)),
    ) {
        (Some(ca), Some(cb)) => astar(grid, ca, cb).is_some(),
        _ => false,
    }
}

/// Whether both world points have clearance ≥ `min` (world units).
pub(super) fn clear_pair<const D: usize>(
    grid: &Grid<D>,
    a: [f64; D],
    b: [f64; D],
    min: f64,
) -> bool {
    clearance(grid, a, min) >= min && clearance(grid, b, min) >= min
}

/// The never-reached fallback: an empty map, start and goal 10 % in from
/// opposite corners (world coordinates).
pub(super) fn fallback<const D: usize>(
    family: Family,
    seed: u64,
    size: [usize; D],
    resolution: f64,
) -> Scene<D> {
    let grid = Canvas::new(size).into_grid(resolution);
    Scene {
        family,
        seed,
        start: size.map(|s| 0.1 * s as f64 * resolution),
        goal: size.map(|s| 0.9 * s as f64 * resolution),
        grid,
    }
}

// ---------------------------------------------------------------- gaps2d --

/// Side of `gaps2d` (cells).
const GAPS2D_SIDE: i64 = 100;

/// The `gaps2d` scene of `seed`: 100 × 100 cells, resolution 1, origin 0.
///
/// 2–4 straight walls cross the whole map perpendicular to one axis, each
/// 1–3 cells thick with 1–2 gaps 2–3 cells wide; start and goal lie beyond
/// the first and the last wall, so every path threads one gap per wall and
/// the straight segment between them is blocked. Uniform sampling rarely
/// lands where an edge through a gap is possible.
///
/// Draw order (RNG `seed ^ SALT_GAPS2D`), per obstacle draw: the axis the
/// walls cut, `a = random_range(0..=1)` (0: walls at fixed x); which side the
/// start is on, `random_range(0..=1)` (0: low); the wall count
/// `n = random_range(2..=4)`; per wall `i`: thickness `t = random_range(1..=3)`,
/// position `u = random_range(0.2..0.8)` (the wall's first cell is
/// `floor(15 + (i + u)·70/n − t/2)`), gap count `g = random_range(1..=2)`, and
/// per gap `j` its width `w = random_range(2..=3)` and first cell
/// `random_range(lo + 1..=hi − 1 − w)` inside the `j`-th of `g` equal pieces
/// `[lo, hi)` of the wall. Then per pair try: the start, then the goal, each
/// `(along, across)` with `along` uniform in [1, 12) on the low side or
/// [88, 99) on the high side and `across` uniform in [1, 99) (mapped to
/// (x, y) by `a`). A pair is kept when both points have clearance ≥ 1, the
/// segment between them is blocked ([`line_of_sight`] false) and [`astar`]
/// joins them.
pub fn gaps2d(seed: u64) -> Scene<2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_GAPS2D);
    let side = GAPS2D_SIDE;
    for _ in 0..MAX_REDRAWS {
        let a = rng.random_range(0..=1usize);
        let start_low = rng.random_range(0..=1u8) == 0;
        let n = rng.random_range(2..=4i64);
        let slot = 70.0 / n as f64;
        let mut canvas = Canvas::<2>::new([side as usize; 2]);
        // Boxes in (along, across) order, mapped to (x, y) by `a`.
        let put = |c: &mut Canvas<2>, lo: [i64; 2], hi: [i64; 2], v: bool| {
            if a == 0 {
                c.fill_box(lo, hi, v);
            } else {
                c.fill_box([lo[1], lo[0]], [hi[1], hi[0]], v);
            }
        };
        for i in 0..n {
            let t = rng.random_range(1..=3i64);
            let u = rng.random_range(0.2..0.8);
            let at = (15.0 + (i as f64 + u) * slot - t as f64 / 2.0).floor() as i64;
            put(&mut canvas, [at, 0], [at + t, side], true);
            let g = rng.random_range(1..=2i64);
            for j in 0..g {
                let (lo, hi) = (j * side / g, (j + 1) * side / g);
                let w = rng.random_range(2..=3i64);
                let o = rng.random_range(lo + 1..=hi - 1 - w);
                put(&mut canvas, [at, o], [at + t, o + w], false);
            }
        }
        let grid = canvas.into_grid(1.0);
        let to_xy = |p: [f64; 2]| if a == 0 { p } else { [p[1], p[0]] };
        let (low, high) = (([1.0, 1.0], [12.0, 99.0]), ([88.0, 1.0], [99.0, 99.0]));
        let (s_box, g_box) = if start_low { (low, high) } else { (high, low) };
        for _ in 0..PAIR_TRIES {
            let start = to_xy(draw_point(&mut rng, s_box.0, s_box.1));
            let goal = to_xy(draw_point(&mut rng, g_box.0, g_box.1));
            if clear_pair(&grid, start, goal, 1.0)
                && !line_of_sight(&grid, start, goal)
                && solvable(&grid, start, goal)
            {
                return Scene {
                    family: Family::Gaps2d,
                    seed,
                    grid,
                    start,
                    goal,
                };
            }
        }
    }
    fallback(Family::Gaps2d, seed, [side as usize; 2], 1.0)
}

// ----------------------------------------------------------------- traps --

/// Where the cup of a trap family ended up (cell = world coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trap {
    /// The cup's outer box, `lo` inclusive, `hi` exclusive (cells).
    pub lo: [i64; 2],
    /// See [`Trap::lo`].
    pub hi: [i64; 2],
    /// Unit axis direction the opening faces (away from the other end).
    pub opening: [f64; 2],
}

/// Side of the trap families (cells).
const TRAP_SIDE: i64 = 100;
/// Cup wall thickness (cells).
const TRAP_WALL: i64 = 2;

/// Rotates cell `(x, y)` of a `side`-square map by `k` quarter turns
/// counter-clockwise about the map centre (continuous coordinates).
fn rotate(p: [f64; 2], k: u8, side: f64) -> [f64; 2] {
    (0..k).fold(p, |[x, y], _| [side - y, x])
}

/// The shared trap generator: the trapped point and the free one.
fn trap_scene(seed: u64, salt: u64, family: Family) -> (Scene<2>, Trap) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ salt);
    let side = TRAP_SIDE;
    let sf = side as f64;
    let w = TRAP_WALL;
    for _ in 0..MAX_REDRAWS {
        // Canonical frame: the opening faces +x, the free point lies left.
        let k = rng.random_range(0..=3u8);
        let iw = rng.random_range(12..=20i64);
        let id = rng.random_range(12..=20i64);
        let x0 = rng.random_range(45..=side - 8 - w - id);
        let y0 = rng.random_range(8..=side - 8 - iw - 2 * w);
        let (lo, hi) = ([x0, y0], [x0 + w + id, y0 + iw + 2 * w]);
        let mut canvas = Canvas::<2>::new([side as usize; 2]);
        let n = rng.random_range(3..=6usize);
        for _ in 0..n {
            let r: f64 = rng.random_range(3.0..8.0);
            let c = draw_point(&mut rng, [r, r], [sf - r, sf - r]);
            // Circles keep 4 cells away from the cup's box (so the way out
            // stays open); the rest are dropped.
            let keep = 4.0;
            let overlaps = (0..2)
                .all(|a| c[a] + r > (lo[a] as f64 - keep) && c[a] - r < (hi[a] as f64 + keep));
            if !overlaps {
                canvas.fill_ball(c, r);
            }
        }
        // The cup after the circles, so its walls are exact.
        canvas.fill_box(lo, hi, true);
        canvas.fill_box([x0 + w, y0 + w], [hi[0], y0 + w + iw], false);
        let cells = canvas.blocked;
        let mut rotated = vec![false; cells.len()];
        for (i, &b) in cells.iter().enumerate() {
            let (x, y) = (
                (i as i64 % side) as f64 + 0.5,
                (i as i64 / side) as f64 + 0.5,
            );
            let [rx, ry] = rotate([x, y], k, sf);
            rotated[(ry as i64 * side + rx as i64) as usize] = b;
        }
        let grid = Grid::from_blocked([side as usize; 2], 1.0, [0.0; 2], rotated)
            .expect("trap grid size is valid");
        let (a, b) = (
            rotate(lo.map(|v| v as f64), k, sf),
            rotate(hi.map(|v| v as f64), k, sf),
        );
        let trap = Trap {
            lo: [a[0].min(b[0]) as i64, a[1].min(b[1]) as i64],
            hi: [a[0].max(b[0]) as i64, a[1].max(b[1]) as i64],
            opening: rotate([sf / 2.0 + 1.0, sf / 2.0], k, sf).map(|v| (v - sf / 2.0).round()),
        };
        for _ in 0..PAIR_TRIES {
            let inside = draw_point(
                &mut rng,
                [(x0 + w + 1) as f64, (y0 + w + 1) as f64],
                [(x0 + w) as f64 + id as f64 / 2.0, (y0 + w + iw - 1) as f64],
            );
            let outside = draw_point(&mut rng, [1.0, 1.0], [20.0, sf - 1.0]);
            let (p, q) = (rotate(inside, k, sf), rotate(outside, k, sf));
            if distance(p, q) >= 40.0 && clear_pair(&grid, p, q, 1.0) && solvable(&grid, p, q) {
                let (start, goal) = if family == Family::TrapStart2d {
                    (p, q)
                } else {
                    (q, p)
                };
                let scene = Scene {
                    family,
                    seed,
                    grid,
                    start,
                    goal,
                };
                return (scene, trap);
            }
        }
    }
    let scene = fallback(family, seed, [side as usize; 2], 1.0);
    let trap = Trap {
        lo: [0; 2],
        hi: [0; 2],
        opening: [1.0, 0.0],
    };
    (scene, trap)
}

/// [`trap_start2d`] together with its cup.
pub fn trap_start2d_with_trap(seed: u64) -> (Scene<2>, Trap) {
    trap_scene(seed, SALT_TRAP_START2D, Family::TrapStart2d)
}

/// [`trap_goal2d`] together with its cup.
pub fn trap_goal2d_with_trap(seed: u64) -> (Scene<2>, Trap) {
    trap_scene(seed, SALT_TRAP_GOAL2D, Family::TrapGoal2d)
}

/// The `trap-start2d` scene of `seed`: 100 × 100 cells, resolution 1,
/// origin 0, with the start inside a U-shaped cup whose opening faces away
/// from the goal.
///
/// The cup has 2-cell-thick walls, an interior 12–20 cells wide and 12–20
/// deep, and the start sits in its closed half; the goal lies on the far
/// side of the closed end, at least 40 cells away. The straight segment is
/// blocked and the way out leads away from the goal, so goal-biased
/// extensions keep hitting the cup's back wall (a trap for greedy and
/// learned samplers alike; uniform sampling may find it easy). 3–6 circles
/// (radius 3–8) lie elsewhere, at least 4 cells from the cup's box.
///
/// Draw order (RNG `seed ^ SALT_TRAP_START2D`), per obstacle draw, in a
/// canonical frame where the opening faces +x: the rotation
/// `k = random_range(0..=3)` (quarter turns counter-clockwise applied to the
/// whole scene at the end); interior width (y) `random_range(12..=20)`;
/// interior depth (x) `random_range(12..=20)`; the cup's outer corner
/// `x0 = random_range(45..=92 − 2 − depth)`,
/// `y0 = random_range(8..=92 − width − 4)`; the circle count
/// `random_range(3..=6)` and per circle the radius `random_range(3.0..8.0)`
/// and centre `random_range(r..100 − r)` per axis (circles reaching within 4
/// cells of the cup's box are dropped). Then per pair try: the trapped point,
/// uniform over the closed half of the interior (1 cell from the walls), then
/// the free point, x in [1, 20), y in [1, 99). Kept when they are ≥ 40 apart,
/// both have clearance ≥ 1 and [`astar`] joins them.
pub fn trap_start2d(seed: u64) -> Scene<2> {
    trap_start2d_with_trap(seed).0
}

/// The `trap-goal2d` scene of `seed`: as [`trap_start2d`] with the roles
/// swapped — the goal is inside the cup, whose opening faces away from the
/// start — and RNG `seed ^ SALT_TRAP_GOAL2D` (same draw order; the trapped
/// point is the goal).
pub fn trap_goal2d(seed: u64) -> Scene<2> {
    trap_goal2d_with_trap(seed).0
}

// ---------------------------------------------------------------- gaps3d --

/// Side of `gaps3d` (cells).
const GAPS3D_SIDE: i64 = 50;

/// The `gaps3d` scene of `seed`: 50 × 50 × 50 cells, resolution 1, origin 0.
///
/// 2–3 slabs, 2 cells thick, cut the cube perpendicular to one axis; each has
/// 1–2 square holes 3–4 cells wide, and 2–5 boxes (3–8 cells per side) clutter
/// the cube away from the holes. Start and goal lie beyond the first and last
/// slab, so every path threads one hole per slab — a target of a few cells²
/// in a 2,500-cell² wall that uniform samples rarely line up with.
///
/// Draw order (RNG `seed ^ SALT_GAPS3D`), per obstacle draw: the slab axis
/// `a = random_range(0..=2)`; the start side `random_range(0..=1)` (0: low);
/// the slab count `n = random_range(2..=3)`; per slab `i`: position
/// `u = random_range(0.25..0.75)` (first cell `floor(10 + (i + u)·30/n) − 1`),
/// hole count `random_range(1..=2)`, per hole its side `s = random_range(3..=4)`
/// and first cell on the two other axes (in axis order after `a`, cyclic),
/// `random_range(1..=49 − s)` each; then the box count `random_range(2..=5)`
/// and per box its size per axis (x, y, z) `random_range(3..=8)` and first
/// cell per axis `random_range(0..=50 − size)` (boxes within 2 cells of a hole
/// are dropped). Per pair try: start, then goal, each `(along, across1,
/// across2)` with `along` uniform in [1, 7) on the low side or [43, 49) on
/// the high side and the others uniform in [1, 49). Kept when both have
/// clearance ≥ 1, the segment is blocked and 26-connected [`astar`] joins
/// them.
pub fn gaps3d(seed: u64) -> Scene<3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_GAPS3D);
    let side = GAPS3D_SIDE;
    let sf = side as f64;
    for _ in 0..MAX_REDRAWS {
        let a = rng.random_range(0..=2usize);
        let start_low = rng.random_range(0..=1u8) == 0;
        // (along, across1, across2) → (x, y, z).
        let to_xyz = |v: [i64; 3]| {
            let mut out = [0; 3];
            for (i, &c) in v.iter().enumerate() {
                out[(a + i) % 3] = c;
            }
            out
        };
        let n = rng.random_range(2..=3i64);
        let slot = 30.0 / n as f64;
        let mut canvas = Canvas::<3>::new([side as usize; 3]);
        let mut holes: Vec<([i64; 3], [i64; 3])> = Vec::new();
        for i in 0..n {
            let u = rng.random_range(0.25..0.75);
            let at = (10.0 + (i as f64 + u) * slot).floor() as i64 - 1;
            canvas.fill_box(to_xyz([at, 0, 0]), to_xyz([at + 2, side, side]), true);
            let h = rng.random_range(1..=2usize);
            for _ in 0..h {
                let s = rng.random_range(3..=4i64);
                let p = rng.random_range(1..=side - 1 - s);
                let q = rng.random_range(1..=side - 1 - s);
                holes.push((to_xyz([at, p, q]), to_xyz([at + 2, p + s, q + s])));
            }
        }
        let m = rng.random_range(2..=5usize);
        for _ in 0..m {
            let mut lo = [0i64; 3];
            let mut hi = [0i64; 3];
            let size: [i64; 3] = std::array::from_fn(|_| rng.random_range(3..=8i64));
            for axis in 0..3 {
                lo[axis] = rng.random_range(0..=side - size[axis]);
                hi[axis] = lo[axis] + size[axis];
            }
            let near_hole = holes
                .iter()
                .any(|(hl, hh)| (0..3).all(|ax| lo[ax] < hh[ax] + 2 && hi[ax] > hl[ax] - 2));
            if !near_hole {
                canvas.fill_box(lo, hi, true);
            }
        }
        for (hl, hh) in &holes {
            canvas.fill_box(*hl, *hh, false);
        }
        let grid = canvas.into_grid(1.0);
        let to_world = |v: [f64; 3]| {
            let mut out = [0.0; 3];
            for (i, &c) in v.iter().enumerate() {
                out[(a + i) % 3] = c;
            }
            out
        };
        let low = ([1.0, 1.0, 1.0], [7.0, sf - 1.0, sf - 1.0]);
        let high = ([sf - 7.0, 1.0, 1.0], [sf - 1.0, sf - 1.0, sf - 1.0]);
        let (s_box, g_box) = if start_low { (low, high) } else { (high, low) };
        for _ in 0..PAIR_TRIES {
            let start = to_world(draw_point(&mut rng, s_box.0, s_box.1));
            let goal = to_world(draw_point(&mut rng, g_box.0, g_box.1));
            if clear_pair(&grid, start, goal, 1.0)
                && !line_of_sight(&grid, start, goal)
                && solvable(&grid, start, goal)
            {
                return Scene {
                    family: Family::Gaps3d,
                    seed,
                    grid,
                    start,
                    goal,
                };
            }
        }
    }
    fallback(Family::Gaps3d, seed, [side as usize; 3], 1.0)
}

#[cfg(test)]
mod tests {
    use std::str::FromStr;

    use super::*;
    use crate::scenes::{generate, indoor, ParseFamilyError};

    fn cell_of<const D: usize>(g: &Grid<D>, p: [f64; D]) -> [usize; D] {
        g.containing_cell(g.world_to_cell(p)).unwrap()
    }

    fn assert_valid<const D: usize>(s: &Scene<D>, min_clearance: f64) {
        let g = &s.grid;
        assert!(
            clearance(g, s.start, min_clearance) >= min_clearance,
            "seed {}",
            s.seed
        );
        assert!(
            clearance(g, s.goal, min_clearance) >= min_clearance,
            "seed {}",
            s.seed
        );
        assert!(
            astar(g, cell_of(g, s.start), cell_of(g, s.goal)).is_some(),
            "seed {}",
            s.seed
        );
    }

    #[test]
    fn every_family_name_round_trips() {
        let mut names: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        for f in Family::ALL {
            assert_eq!(Family::from_str(f.name()), Ok(f));
            assert!(f
                .name()
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-'));
            let msg = ParseFamilyError("x".into()).to_string();
            assert!(msg.contains(f.name()), "{msg} lacks {}", f.name());
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Family::ALL.len());
        assert!(Family::from_str("Gaps2d").is_err());
    }

    #[test]
    fn salts_are_distinct() {
        let s = [
            generate::SALT_PAPER2D,
            generate::SALT_PAPER2D_FIXED,
            generate::SALT_PAPER3D,
            generate::SALT_NAV2_REAL,
            SALT_GAPS2D,
            SALT_TRAP_START2D,
            SALT_TRAP_GOAL2D,
            SALT_GAPS3D,
            indoor::SALT_ROOMS2D,
            indoor::SALT_WAREHOUSE2D,
            indoor::SALT_MAZE2D,
            indoor::SALT_LARGE2D,
        ];
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                assert_ne!(s[i], s[j], "{i} {j}");
            }
        }
        assert_eq!(SALT_GAPS2D, 0x6761_7073_3264_0000);
    }

    #[test]
    fn canvas_boxes_clip_and_balls_use_centres() {
        let mut c = Canvas::<2>::new([6, 4]);
        c.fill_box([-2, 1], [3, 9], true);
        let g = c.clone().into_grid(1.0);
        assert_eq!(g.blocked_count(), 9);
        assert!(g.is_blocked([0, 1]) && g.is_blocked([2, 3]) && !g.is_blocked([3, 1]));
        c.fill_box([1, 2], [2, 3], false);
        assert_eq!(c.clone().into_grid(1.0).blocked_count(), 8);
        let mut c3 = Canvas::<3>::new([4, 4, 4]);
        c3.fill_box([1, 1, 1], [3, 3, 3], true);
        c3.fill_box([5, 0, 0], [6, 4, 4], true);
        assert_eq!(c3.into_grid(1.0).blocked_count(), 8);
        let mut b = Canvas::<2>::new([10, 10]);
        b.fill_ball([5.0, 5.0], 0.5f64.sqrt());
        let g = b.into_grid(1.0);
        assert_eq!(g.blocked_count(), 4);
        assert!(g.is_blocked([4, 4]) && g.is_blocked([5, 5]));
    }

    #[test]
    fn generators_are_deterministic_and_seeds_differ() {
        assert_eq!(gaps2d(7), gaps2d(7));
        assert_ne!(gaps2d(7).grid, gaps2d(8).grid);
        assert_eq!(trap_start2d(3), trap_start2d(3));
        assert_ne!(trap_start2d(3).grid, trap_start2d(4).grid);
        assert_eq!(trap_goal2d(3), trap_goal2d(3));
        assert_ne!(trap_goal2d(3).grid, trap_goal2d(4).grid);
        // Same seed, different families: independent streams.
        assert_ne!(trap_start2d(3).grid, trap_goal2d(3).grid);
        assert_eq!(gaps3d(2), gaps3d(2));
        assert_ne!(gaps3d(2).grid, gaps3d(3).grid);
        // Training seeds use the same generators.
        let t = gaps2d(1_000_000);
        assert_eq!(t.seed, 1_000_000);
        assert_valid(&t, 1.0);
    }

    #[test]
    fn gaps2d_paths_thread_narrow_gaps() {
        for seed in 0..20 {
            let s = gaps2d(seed);
            assert_eq!((s.family, s.seed), (Family::Gaps2d, seed));
            assert_eq!(s.grid.size(), [100, 100]);
            assert_eq!(s.grid.resolution(), 1.0);
            assert_valid(&s, 1.0);
            assert!(!line_of_sight(&s.grid, s.start, s.goal), "seed {seed}");
            assert!(distance(s.start, s.goal) >= 76.0, "seed {seed}");
            // Wall lines: columns (or rows) with at most 6 free cells. There
            // are 2–12 of them (2–4 walls, 1–3 thick), each with 2–6 free
            // cells (1–2 gaps of 2–3), and they separate start from goal.
            let free_in = |axis: usize, i: i64| {
                (0..100)
                    .filter(|&j| {
                        let c = if axis == 0 { [i, j] } else { [j, i] };
                        !s.grid.is_blocked(c)
                    })
                    .count()
            };
            let axis = (0..2)
                .find(|&a| (0..100).any(|i| free_in(a, i) <= 6))
                .expect("a wall line");
            let lines: Vec<i64> = (0..100).filter(|&i| free_in(axis, i) <= 6).collect();
            assert!((2..=12).contains(&lines.len()), "seed {seed}: {lines:?}");
            for &i in &lines {
                assert!((2..=6).contains(&free_in(axis, i)), "seed {seed} line {i}");
                let (a, b) = (s.start[axis], s.goal[axis]);
                assert!(a.min(b) < i as f64 && (i as f64) < a.max(b), "seed {seed}");
            }
        }
    }

    /// Checks the cup around `trapped`: every ray at ≥ 90° from the opening
    /// hits a wall within 30 cells, the ray out of the opening is free past
    /// the cup, and the other end lies behind the closed end.
    fn assert_trapped(s: &Scene<2>, trap: &Trap, trapped: [f64; 2], other: [f64; 2]) {
        let seed = s.seed;
        let g = &s.grid;
        for a in 0..2 {
            assert!(trap.lo[a] as f64 <= trapped[a] && trapped[a] < trap.hi[a] as f64);
        }
        let o = trap.opening;
        assert_eq!(o[0].abs() + o[1].abs(), 1.0);
        assert!(!line_of_sight(g, trapped, other), "seed {seed}");
        assert!((other[0] - trapped[0]) * o[0] + (other[1] - trapped[1]) * o[1] < 0.0);
        for k in 0..=32 {
            // Directions from +90° to +270° off the opening.
            let phi = std::f64::consts::FRAC_PI_2 * (1.0 + k as f64 / 16.0);
            let base = o[1].atan2(o[0]);
            let d = [(base + phi).cos(), (base + phi).sin()];
            let end = [trapped[0] + 30.0 * d[0], trapped[1] + 30.0 * d[1]];
            assert!(!line_of_sight(g, trapped, end), "seed {seed} ray {k}");
        }
        // Out through the opening: up to the cup's box edge plus 2 cells.
        let reach = (0..2)
            .map(|a| {
                if o[a] > 0.0 {
                    trap.hi[a] as f64 + 2.0 - trapped[a]
                } else if o[a] < 0.0 {
                    trapped[a] - (trap.lo[a] as f64 - 2.0)
                } else {
                    0.0
                }
            })
            .sum::<f64>();
        let out = [trapped[0] + reach * o[0], trapped[1] + reach * o[1]];
        assert!(line_of_sight(g, trapped, out), "seed {seed}");
    }

    #[test]
    fn trap_families_enclose_the_trapped_end() {
        for seed in 0..20 {
            let (s, trap) = trap_start2d_with_trap(seed);
            assert_eq!((s.family, s.seed), (Family::TrapStart2d, seed));
            assert_eq!(s.grid.size(), [100, 100]);
            assert_valid(&s, 1.0);
            assert!(distance(s.start, s.goal) >= 40.0);
            assert_trapped(&s, &trap, s.start, s.goal);
            let (s, trap) = trap_goal2d_with_trap(seed);
            assert_eq!((s.family, s.seed), (Family::TrapGoal2d, seed));
            assert_valid(&s, 1.0);
            assert_trapped(&s, &trap, s.goal, s.start);
        }
        // All four orientations occur.
        let mut seen: Vec<[i64; 2]> = (0..40)
            .map(|seed| trap_start2d_with_trap(seed).1.opening.map(|v| v as i64))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 4, "{seen:?}");
    }

    #[test]
    fn gaps3d_paths_thread_holes() {
        for seed in 0..10 {
            let s = gaps3d(seed);
            assert_eq!((s.family, s.seed), (Family::Gaps3d, seed));
            assert_eq!(s.grid.size(), [50, 50, 50]);
            assert_valid(&s, 1.0);
            assert!(!line_of_sight(&s.grid, s.start, s.goal), "seed {seed}");
            assert!(distance(s.start, s.goal) >= 36.0, "seed {seed}");
            // 2–3 slabs: planes with at most 2·16 free cells.
            let mut planes = 0;
            for axis in 0..3 {
                for i in 0..50i64 {
                    let mut free = 0;
                    for p in 0..50 {
                        for q in 0..50 {
                            let mut c = [0i64; 3];
                            c[axis] = i;
                            c[(axis + 1) % 3] = p;
                            c[(axis + 2) % 3] = q;
                            free += usize::from(!s.grid.is_blocked(c));
                        }
                    }
                    if free <= 32 {
                        assert!(free >= 9, "seed {seed}: a slab with a hole under 3×3");
                        planes += 1;
                    }
                }
            }
            assert!((4..=6).contains(&planes), "seed {seed}: {planes}");
        }
    }
}
