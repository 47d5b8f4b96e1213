//! Indoor-style hard families: floor plans, warehouse aisles, mazes and a
//! large building map.
//!
//! Same rules as [`super::hard`] (whose helpers and retry constants they
//! share): one `ChaCha8Rng::seed_from_u64(seed ^ SALT)` per scene, a
//! documented draw order, start and goal with clearance and joined by
//! [`astar`](super::reference::astar), redrawn from the same stream until they
//! are.
//!
//! | family | cells (resolution) | world | what makes it hard |
//! |---|---|---|---|
//! | `rooms2d` | 200 × 200 (0.05 m) | 10 m × 10 m | rooms 1.5–3.1 m a side from recursive splitting, 2–3-cell walls, one 0.8–1.0 m door per wall; start and goal in different rooms, ≥ 40 % of the diagonal apart |
//! | `warehouse2d` | 400 × 300 (0.05 m) | 20 m × 15 m | parallel racks with 0.6–0.8 m aisles and 1–2 cross aisles; start and goal in different aisles, ≥ 40 % of the diagonal apart |
//! | `maze2d` | 74 × 74 (1) | — | a perfect maze (randomised depth-first search) on a 12 × 12 lattice, corridors 4 cells, walls 2; start and goal in opposite corners |
//! | `large2d` | 1200 × 1200 (0.05 m) | 60 m × 60 m | 4–9 halls behind walls with 2–4 m openings, 150–300 boxes; start and goal in different halls, ≥ 40 % of the diagonal apart |
//!
//! Sizes were tuned against uniform RRT* (`bench --stop-on-first-solution`,
//! step 4 cells): every family needs well over 1 ms to a first solution at
//! the median, and stays solved within the 1 s budget on the evaluation seeds
//! tried. A finer maze (24 × 24 lattice, 121 × 121 cells) or an office floor
//! of small rooms at the `large2d` size left uniform RRT* unsolved on a
//! fifth to a third of the seeds, so they were not used.
//!
//! Rooms, racks and walls are axis-aligned boxes of whole cells. Start/goal
//! clearance is 0.1 m (2 cells) on the metric maps and 1 cell on `maze2d`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::hard::{clear_pair, draw_point, fallback, solvable, Canvas, MAX_REDRAWS, PAIR_TRIES};
use super::reference::line_of_sight;
use super::{Family, Scene};
use crate::map::{distance, Grid};

/// RNG salt of `rooms2d` (`b"rooms2d\0"`).
pub const SALT_ROOMS2D: u64 = u64::from_be_bytes(*b"rooms2d\0");
/// RNG salt of `warehouse2d` (`b"wareh2d\0"`).
pub const SALT_WAREHOUSE2D: u64 = u64::from_be_bytes(*b"wareh2d\0");
/// RNG salt of `maze2d` (`b"maze2d\0\0"`).
pub const SALT_MAZE2D: u64 = u64::from_be_bytes(*b"maze2d\0\0");
/// RNG salt of `large2d` (`b"large2d\0"`).
pub const SALT_LARGE2D: u64 = u64::from_be_bytes(*b"large2d\0");

/// Resolution of the metric indoor maps (m per cell).
pub const INDOOR_RESOLUTION: f64 = 0.05;
/// Start/goal clearance on the metric indoor maps (m).
pub const INDOOR_CLEARANCE: f64 = 0.1;
/// Minimum start–goal distance of `rooms2d`, `warehouse2d` and `maze2d` as a
/// fraction of the map diagonal.
pub const MIN_DISTANCE_FRACTION: f64 = 0.4;

/// An axis-aligned box of cells, `lo` inclusive, `hi` exclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// First cell per axis.
    pub lo: [i64; 2],
    /// One past the last cell per axis.
    pub hi: [i64; 2],
}

impl Rect {
    /// Whether the rectangle holds the point (cell coordinates).
    pub fn contains(&self, c: [f64; 2]) -> bool {
        (0..2).all(|a| c[a] >= self.lo[a] as f64 && c[a] < self.hi[a] as f64)
    }
}

/// A door in a wall: the wall spans `wall` on axis `normal` and the opening
/// spans `span` on the other axis.
#[derive(Debug, Clone, Copy)]
struct Door {
    normal: usize,
    wall: (i64, i64),
    span: (i64, i64),
}

/// Recursive-splitting parameters (cells).
struct Bsp {
    /// Smallest room side.
    min_room: i64,
    /// A rectangle is split while one side is at least this.
    split_min: i64,
    /// Wall thickness range.
    wall: (i64, i64),
    /// Door width range.
    door: (i64, i64),
}

/// Splits `rect` recursively (pre-order, lower part first), blocking walls
/// with one door each in `canvas` and collecting the leaf rooms.
///
/// Draw order per rectangle that can be split (a side ≥ `split_min`): the axis
/// only when both sides can be split and neither is ≥ 1.25 × the other
/// (`random_range(0..=1)`; otherwise the longer side is cut); the wall
/// thickness; up to 8 wall positions `random_range(lo + min_room..=hi −
/// min_room − t)` until one does not end in a door of the enclosing walls (2
/// cells of margin; if none, the rectangle stays a room); the door width and
/// its first cell `random_range(lo..=hi − width)` along the wall.
fn split_rooms(
    rng: &mut ChaCha8Rng,
    canvas: &mut Canvas<2>,
    rect: Rect,
    p: &Bsp,
    doors: &mut Vec<Door>,
    rooms: &mut Vec<Rect>,
) {
    let ext = [rect.hi[0] - rect.lo[0], rect.hi[1] - rect.lo[1]];
    let can = ext.map(|e| e >= p.split_min);
    let axis = match can {
        [false, false] => {
            rooms.push(rect);
            return;
        }
        [true, false] => 0,
        [false, true] => 1,
        [true, true] if ext[0] * 4 >= ext[1] * 5 => 0,
        [true, true] if ext[1] * 4 >= ext[0] * 5 => 1,
        [true, true] => rng.random_range(0..=1usize),
    };
    let other = 1 - axis;
    let t = rng.random_range(p.wall.0..=p.wall.1);
    let mut at = None;
    for _ in 0..8 {
        let s = rng.random_range(rect.lo[axis] + p.min_room..=rect.hi[axis] - p.min_room - t);
        let blocks_door = doors.iter().any(|d| {
            d.normal == other
                && (d.wall.1 == rect.lo[other] || d.wall.0 == rect.hi[other])
                && d.span.0 < s + t + 2
                && d.span.1 > s - 2
        });
        if !blocks_door {
            at = Some(s);
            break;
        }
    }
    let Some(s) = at else {
        rooms.push(rect);
        return;
    };
    let width = rng.random_range(p.door.0..=p.door.1);
    let o = rng.random_range(rect.lo[other]..=rect.hi[other] - width);
    let mut lo = rect.lo;
    let mut hi = rect.hi;
    lo[axis] = s;
    hi[axis] = s + t;
    canvas.fill_box(lo, hi, true);
    lo[other] = o;
    hi[other] = o + width;
    canvas.fill_box(lo, hi, false);
    doors.push(Door {
        normal: axis,
        wall: (s, s + t),
        span: (o, o + width),
    });
    let mut low = rect;
    low.hi[axis] = s;
    let mut high = rect;
    high.lo[axis] = s + t;
    split_rooms(rng, canvas, low, p, doors, rooms);
    split_rooms(rng, canvas, high, p, doors, rooms);
}

/// The room holding a point (cell coordinates), if any.
fn room_of(rooms: &[Rect], c: [f64; 2]) -> Option<usize> {
    rooms.iter().position(|r| r.contains(c))
}

/// The indoor families' pair test: at least `min_distance` apart, no line
/// of sight, clearance, and joined by A*.
fn far_hidden_clear_and_joined(
    grid: &Grid<2>,
    start: [f64; 2],
    goal: [f64; 2],
    min_distance: f64,
) -> bool {
    distance(start, goal) >= min_distance
        && !line_of_sight(grid, start, goal)
        && clear_pair(grid, start, goal, INDOOR_CLEARANCE)
        && solvable(grid, start, goal)
}

/// Up to [`PAIR_TRIES`] pairs drawn uniformly over the `side`-cell map
/// (start, then goal, per try) until both lie in different `rooms` and
/// pass [`far_hidden_clear_and_joined`]; world coordinates.
fn pair_in_different_rooms(
    rng: &mut ChaCha8Rng,
    grid: &Grid<2>,
    rooms: &[Rect],
    side: f64,
    min_distance: f64,
) -> Option<([f64; 2], [f64; 2])> {
    for _ in 0..PAIR_TRIES {
        let s = draw_point(rng, [0.0; 2], [side; 2]);
        let g = draw_point(rng, [0.0; 2], [side; 2]);
        let (start, goal) = (grid.cell_to_world(s), grid.cell_to_world(g));
        let (rs, rg) = (room_of(rooms, s), room_of(rooms, g));
        if rs.is_some()
            && rg.is_some()
            && rs != rg
            && far_hidden_clear_and_joined(grid, start, goal, min_distance)
        {
            return Some((start, goal));
        }
    }
    None
}

// --------------------------------------------------------------- rooms2d --

/// Side of `rooms2d` (cells).
const ROOMS2D_SIDE: i64 = 200;

const ROOMS2D_BSP: Bsp = Bsp {
    min_room: 30,
    split_min: 63,
    wall: (2, 3),
    door: (16, 20),
};

/// [`rooms2d`] together with its rooms (cells; empty only in the fallback).
pub fn rooms2d_with_rooms(seed: u64) -> (Scene<2>, Vec<Rect>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_ROOMS2D);
    let side = ROOMS2D_SIDE;
    let sf = side as f64;
    let res = INDOOR_RESOLUTION;
    let min_distance = MIN_DISTANCE_FRACTION * sf * 2f64.sqrt() * res;
    for _ in 0..MAX_REDRAWS {
        let mut canvas = Canvas::<2>::new([side as usize; 2]);
        let (mut doors, mut rooms) = (Vec::new(), Vec::new());
        let all = Rect {
            lo: [0, 0],
            hi: [side, side],
        };
        split_rooms(
            &mut rng,
            &mut canvas,
            all,
            &ROOMS2D_BSP,
            &mut doors,
            &mut rooms,
        );
        let grid = canvas.into_grid(res);
        if let Some((start, goal)) =
            pair_in_different_rooms(&mut rng, &grid, &rooms, sf, min_distance)
        {
            let scene = Scene {
                family: Family::Rooms2d,
                seed,
                grid,
                start,
                goal,
            };
            return (scene, rooms);
        }
    }
    let scene = fallback(Family::Rooms2d, seed, [side as usize; 2], res);
    (scene, Vec::new())
}

/// The `rooms2d` scene of `seed`: a 10 m × 10 m floor plan, 200 × 200 cells
/// at 0.05 m, origin 0.
///
/// The map is split recursively (see below) into rooms 30–62 cells
/// (1.5–3.1 m) a side (larger only where no wall position misses the doors
/// of the enclosing walls) by walls 2–3 cells thick, each wall with one door
/// 16–20 cells (0.8–1.0 m) wide, so the rooms form a tree and most pairs are
/// joined only through a chain of doors. Start and goal lie in different
/// rooms, at least 40 % of the map diagonal (5.66 m) apart, with clearance
/// ≥ 0.1 m.
///
/// Draw order (RNG `seed ^ SALT_ROOMS2D`), per obstacle draw: the recursive
/// split of the whole map (one wall per split; for each rectangle the draws
/// listed on the splitting helper: axis when the sides are within 25 %,
/// thickness `random_range(2..=3)`, up to 8 positions, door width
/// `random_range(16..=20)` and door offset), lower part first. Then per pair
/// try: start and goal, each uniform over the map (`random_range(0.0..200.0)`
/// per axis, cells); kept when both lie in rooms (not in a wall or door),
/// different ones, far enough apart, not in sight of each other (the
/// segment is blocked: no view through aligned doors), clear, and joined by
/// [`astar`](super::reference::astar).
pub fn rooms2d(seed: u64) -> super::Scene<2> {
    rooms2d_with_rooms(seed).0
}

// ----------------------------------------------------------- warehouse2d --

/// Size of `warehouse2d` (cells, x × y).
const WAREHOUSE_SIZE: [i64; 2] = [400, 300];

/// [`warehouse2d`] together with its aisles (cells, between consecutive
/// racks; empty only in the fallback).
pub fn warehouse2d_with_aisles(seed: u64) -> (Scene<2>, Vec<Rect>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_WAREHOUSE2D);
    let size = WAREHOUSE_SIZE;
    let res = INDOOR_RESOLUTION;
    let diag = ((size[0] * size[0] + size[1] * size[1]) as f64).sqrt();
    let min_distance = MIN_DISTANCE_FRACTION * diag * res;
    let usize_size = size.map(|s| s as usize);
    for _ in 0..MAX_REDRAWS {
        let long = rng.random_range(0..=1usize);
        let cross = 1 - long;
        let (long_len, cross_len) = (size[long], size[cross]);
        // Boxes in (long, cross) order, mapped to (x, y).
        let xy = |l: i64, c: i64| {
            let mut v = [0; 2];
            v[long] = l;
            v[cross] = c;
            v
        };
        let end_lo = rng.random_range(0..=20i64);
        let end_hi = rng.random_range(0..=20i64);
        let margin = rng.random_range(8..=24i64);
        let rack = rng.random_range(16..=24i64);
        let aisle = rng.random_range(12..=16i64);
        let mut canvas = Canvas::<2>::new(usize_size);
        let mut racks = Vec::new();
        let mut c = margin;
        while c + rack <= cross_len - 8 {
            racks.push(c);
            canvas.fill_box(xy(end_lo, c), xy(long_len - end_hi, c + rack), true);
            c += rack + aisle;
        }
        let n_cross = rng.random_range(1..=2i64);
        let span = long_len - end_lo - end_hi;
        for i in 0..n_cross {
            let w = rng.random_range(14..=20i64);
            let jitter = rng.random_range(-15..=15i64);
            let centre = end_lo + span * (i + 1) / (n_cross + 1) + jitter;
            canvas.fill_box(
                xy(centre - w / 2, 0),
                xy(centre - w / 2 + w, cross_len),
                false,
            );
        }
        let aisles: Vec<Rect> = racks
            .windows(2)
            .map(|w| {
                let (a, b) = (xy(end_lo, w[0] + rack), xy(long_len - end_hi, w[1]));
                Rect { lo: a, hi: b }
            })
            .collect();
        let grid = canvas.into_grid(res);
        if aisles.len() < 2 {
            continue;
        }
        let point_in = |rng: &mut ChaCha8Rng, r: &Rect| {
            draw_point(rng, r.lo.map(|v| v as f64), r.hi.map(|v| v as f64))
        };
        for _ in 0..PAIR_TRIES {
            let i = rng.random_range(0..aisles.len());
            let s = point_in(&mut rng, &aisles[i]);
            let j = rng.random_range(0..aisles.len());
            let g = point_in(&mut rng, &aisles[j]);
            let (start, goal) = (grid.cell_to_world(s), grid.cell_to_world(g));
            if i != j && far_hidden_clear_and_joined(&grid, start, goal, min_distance) {
                let scene = Scene {
                    family: Family::Warehouse2d,
                    seed,
                    grid,
                    start,
                    goal,
                };
                return (scene, aisles);
            }
        }
    }
    (
        fallback(Family::Warehouse2d, seed, usize_size, res),
        Vec::new(),
    )
}

/// The `warehouse2d` scene of `seed`: a 20 m × 15 m warehouse floor,
/// 400 × 300 cells at 0.05 m, origin 0.
///
/// Parallel racks (long rectangles 16–24 cells = 0.8–1.2 m wide) run along
/// one axis with aisles 12–16 cells (0.6–0.8 m) between them; 1–2 cross
/// aisles 14–20 cells wide cut all racks, and the walkways at the racks' ends
/// are 0–20 cells (0 = racks touch the wall). Start and goal lie in different
/// aisles, at least 40 % of the diagonal (10 m) apart, so a path runs down
/// one narrow aisle, along a cross aisle or end walkway and up another —
/// long thin free regions that uniform sampling covers slowly.
///
/// Draw order (RNG `seed ^ SALT_WAREHOUSE2D`), per obstacle draw: the rack
/// axis `random_range(0..=1)` (0: racks run along x); the end walkways
/// `random_range(0..=20)` at the low and then the high end; the side margin
/// `random_range(8..=24)`; the rack width `random_range(16..=24)`; the aisle
/// width `random_range(12..=16)` (racks repeat from the margin while one fits
/// 8 cells from the far side); the cross-aisle count `random_range(1..=2)`
/// and per cross aisle its width `random_range(14..=20)` and the offset
/// `random_range(-15..=15)` of its centre from the `i + 1`-th of `count + 1`
/// equal divisions of the rack length. Per pair try: the start's aisle
/// `random_range(0..aisles)` and a point uniform in it, then the goal's the
/// same way; kept when the aisles differ, the points are far enough apart
/// and not in sight of each other,
/// both have clearance ≥ 0.1 m and [`astar`](super::reference::astar) joins
/// them.
pub fn warehouse2d(seed: u64) -> Scene<2> {
    warehouse2d_with_aisles(seed).0
}

// ---------------------------------------------------------------- maze2d --

/// Lattice cells per axis of `maze2d`.
pub const MAZE_CELLS: i64 = 12;
/// Corridor width of `maze2d` (cells).
pub const MAZE_CORRIDOR: i64 = 4;
/// Wall thickness of `maze2d` (cells).
pub const MAZE_WALL: i64 = 2;

/// The `maze2d` scene of `seed`: a perfect maze, 74 × 74 cells,
/// resolution 1, origin 0.
///
/// A 12 × 12 lattice of corridor cells 4 cells wide separated by walls 2
/// cells thick (`74 = 12·6 + 2`), carved by randomised depth-first search, so
/// exactly one corridor route joins any two places and it is long and
/// winding; start and goal lie in opposite corner cells. Uniform samples fall
/// all over the maze while only those along the one route help.
///
/// Draw order (RNG `seed ^ SALT_MAZE2D`): the search's root cell
/// `random_range(0..144)` (row-major, x fastest); at every step, the next
/// cell `random_range(0..k)` among the `k ≥ 1` unvisited neighbours in the
/// order +x, +y, −x, −y (no draw when `k = 0`: backtrack). Then the corner
/// diagonal `random_range(0..=1)` (0: (0, 0)–(11, 11), 1: (11, 0)–(0, 11)) and
/// whether to swap its ends `random_range(0..=1)`. Per pair try: start, then
/// goal, uniform over their corner cell's interior shrunk by 1 cell; kept when
/// both have clearance ≥ 1 and [`astar`](super::reference::astar) joins them
/// (always, the maze being connected).
pub fn maze2d(seed: u64) -> Scene<2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_MAZE2D);
    let (n, c, w) = (MAZE_CELLS, MAZE_CORRIDOR, MAZE_WALL);
    let side = n * (c + w) + w;
    let mut canvas = Canvas::<2>::new([side as usize; 2]);
    canvas.fill_box([0, 0], [side, side], true);
    let origin = |i: i64| w + i * (c + w);
    let carve = |canvas: &mut Canvas<2>, cell: [i64; 2]| {
        let lo = cell.map(origin);
        canvas.fill_box(lo, lo.map(|v| v + c), false);
    };
    let mut visited = vec![false; (n * n) as usize];
    let root = rng.random_range(0..n * n);
    let mut stack = vec![[root % n, root / n]];
    visited[root as usize] = true;
    carve(&mut canvas, stack[0]);
    const STEPS: [[i64; 2]; 4] = [[1, 0], [0, 1], [-1, 0], [0, -1]];
    while let Some(&cur) = stack.last() {
        let open: Vec<[i64; 2]> = STEPS
            .iter()
            .map(|d| [cur[0] + d[0], cur[1] + d[1]])
            .filter(|p| {
                p.iter().all(|&v| (0..n).contains(&v)) && !visited[(p[1] * n + p[0]) as usize]
            })
            .collect();
        if open.is_empty() {
            stack.pop();
            continue;
        }
        let next = open[rng.random_range(0..open.len())];
        visited[(next[1] * n + next[0]) as usize] = true;
        carve(&mut canvas, next);
        // The wall between the two cells.
        let (a, b) = (cur.map(origin), next.map(origin));
        let lo = [a[0].min(b[0]), a[1].min(b[1])];
        let hi = [a[0].max(b[0]) + c, a[1].max(b[1]) + c];
        canvas.fill_box(lo, hi, false);
        stack.push(next);
    }
    let grid = canvas.into_grid(1.0);
    let diagonal = rng.random_range(0..=1u8);
    let swap = rng.random_range(0..=1u8) == 1;
    let (mut a, mut b) = if diagonal == 0 {
        ([0, 0], [n - 1, n - 1])
    } else {
        ([n - 1, 0], [0, n - 1])
    };
    if swap {
        std::mem::swap(&mut a, &mut b);
    }
    let interior = |cell: [i64; 2]| {
        let lo = cell.map(|v| (origin(v) + 1) as f64);
        (lo, lo.map(|v| v + (c - 2) as f64))
    };
    let (sa, sb) = (interior(a), interior(b));
    for _ in 0..PAIR_TRIES {
        let start = draw_point(&mut rng, sa.0, sa.1);
        let goal = draw_point(&mut rng, sb.0, sb.1);
        if clear_pair(&grid, start, goal, 1.0) && solvable(&grid, start, goal) {
            return Scene {
                family: Family::Maze2d,
                seed,
                grid,
                start,
                goal,
            };
        }
    }
    fallback(Family::Maze2d, seed, [side as usize; 2], 1.0)
}

// --------------------------------------------------------------- large2d --

/// Side of `large2d` (cells).
const LARGE_SIDE: i64 = 1200;

/// [`large2d`] together with its halls (cells, the rectangles between the
/// walls; empty only in the fallback).
pub fn large2d_with_halls(seed: u64) -> (Scene<2>, Vec<Rect>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_LARGE2D);
    let side = LARGE_SIDE;
    let sf = side as f64;
    let res = INDOOR_RESOLUTION;
    let min_distance = MIN_DISTANCE_FRACTION * sf * 2f64.sqrt() * res;
    for _ in 0..MAX_REDRAWS {
        let mut canvas = Canvas::<2>::new([side as usize; 2]);
        let t = rng.random_range(3..=4i64);
        let counts = [rng.random_range(1..=2i64), rng.random_range(1..=2i64)];
        // First cell of each wall, per axis it is normal to.
        let walls: [Vec<i64>; 2] = counts.map(|k| {
            (0..k)
                .map(|i| side * (i + 1) / (k + 1) + rng.random_range(-100..=100i64))
                .collect()
        });
        // [lo, hi) pieces of an axis between the walls normal to it.
        let pieces = |axis: usize| {
            let mut edges = vec![0];
            for &a in &walls[axis] {
                edges.extend([a, a + t]);
            }
            edges.push(side);
            edges.chunks(2).map(|e| (e[0], e[1])).collect::<Vec<_>>()
        };
        let mut openings: Vec<Rect> = Vec::new();
        for normal in 0..2 {
            let other = 1 - normal;
            for &a in &walls[normal] {
                let (mut lo, mut hi) = ([0; 2], [0; 2]);
                (lo[normal], hi[normal]) = (a, a + t);
                (lo[other], hi[other]) = (0, side);
                canvas.fill_box(lo, hi, true);
                // Two openings per wall segment between crossing walls, one
                // in each half of the segment.
                for (s0, s1) in pieces(other) {
                    for j in 0..2 {
                        let (h0, h1) = (s0 + (s1 - s0) * j / 2, s0 + (s1 - s0) * (j + 1) / 2);
                        let width = rng.random_range(40..=80i64);
                        let o = rng.random_range(h0 + 10..=h1 - 10 - width);
                        (lo[other], hi[other]) = (o, o + width);
                        openings.push(Rect { lo, hi });
                    }
                }
            }
        }
        for r in &openings {
            canvas.fill_box(r.lo, r.hi, false);
        }
        let mut halls = Vec::new();
        for &(y0, y1) in &pieces(1) {
            for &(x0, x1) in &pieces(0) {
                halls.push(Rect {
                    lo: [x0, y0],
                    hi: [x1, y1],
                });
            }
        }
        let boxes = rng.random_range(150..=300usize);
        for _ in 0..boxes {
            let size = [rng.random_range(10..=60i64), rng.random_range(10..=60i64)];
            let lo = [
                rng.random_range(0..=side - size[0]),
                rng.random_range(0..=side - size[1]),
            ];
            let hi = [lo[0] + size[0], lo[1] + size[1]];
            let near_opening = openings
                .iter()
                .any(|r| (0..2).all(|a| lo[a] < r.hi[a] + 12 && hi[a] > r.lo[a] - 12));
            if !near_opening {
                canvas.fill_box(lo, hi, true);
            }
        }
        let grid = canvas.into_grid(res);
        if let Some((start, goal)) =
            pair_in_different_rooms(&mut rng, &grid, &halls, sf, min_distance)
        {
            let scene = Scene {
                family: Family::Large2d,
                seed,
                grid,
                start,
                goal,
            };
            return (scene, halls);
        }
    }
    let scene = fallback(Family::Large2d, seed, [side as usize; 2], res);
    (scene, Vec::new())
}

/// The `large2d` scene of `seed`: a 60 m × 60 m building floor, 1200 × 1200
/// cells (1.44 M) at 0.05 m, origin 0.
///
/// 1–2 walls (3–4 cells thick) cross the whole map on each axis, splitting it
/// into 4–9 halls; every wall segment between two crossings has two openings
/// 40–80 cells (2–4 m) wide, one in each half. 150–300 boxes (10–60 cells =
/// 0.5–3 m a side: racks, machines, furniture) stand everywhere except within
/// 12 cells of an opening. Start and goal lie in different halls, at least
/// 40 % of the diagonal (34 m) apart. The size is the difficulty: a path is
/// hundreds of 4-cell steps long, so the tree needs thousands of nodes and
/// nearest-neighbour and rewiring work grows with it, and the clutter and
/// walls stop greedy goal-biased growth.
///
/// Draw order (RNG `seed ^ SALT_LARGE2D`), per obstacle draw: the wall
/// thickness `random_range(3..=4)`; the wall counts normal to x, then y,
/// `random_range(1..=2)` each; the walls' first cells
/// `1200·(i + 1)/(count + 1) + random_range(-100..=100)`, x walls first. Then
/// per wall (x walls first) and per segment between crossing walls (in
/// increasing order), for each half `[h0, h1)` of the segment: the opening's
/// width `random_range(40..=80)` and first cell
/// `random_range(h0 + 10..=h1 − 10 − width)`. Then the box count
/// `random_range(150..=300)` and per box its size `random_range(10..=60)` on
/// x then y and first cell `random_range(0..=1200 − size)` on x then y. Per
/// pair try: start and goal uniform over the map (`random_range(0.0..1200.0)`
/// per axis, cells); kept when they lie in different halls (not in a wall),
/// are far enough apart and not in sight of each other, both have
/// clearance ≥ 0.1 m and
/// [`astar`](super::reference::astar) joins them.
///
/// Cost: generation takes a few tens of milliseconds in release builds,
/// mostly the one A* search.
pub fn large2d(seed: u64) -> Scene<2> {
    large2d_with_halls(seed).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::reference::{astar, free_components, BLOCKED};
    use crate::scenes::{clearance, line_of_sight};

    fn cell_of(g: &Grid<2>, p: [f64; 2]) -> [usize; 2] {
        g.containing_cell(g.world_to_cell(p)).unwrap()
    }

    fn assert_valid(s: &Scene<2>, min_clearance: f64, min_fraction: f64) {
        let g = &s.grid;
        let seed = s.seed;
        assert!(
            clearance(g, s.start, min_clearance) >= min_clearance,
            "seed {seed}"
        );
        assert!(
            clearance(g, s.goal, min_clearance) >= min_clearance,
            "seed {seed}"
        );
        let (lo, hi) = g.world_bounds();
        assert!(
            distance(s.start, s.goal) >= min_fraction * distance(lo, hi),
            "seed {seed}"
        );
        let path = astar(g, cell_of(g, s.start), cell_of(g, s.goal));
        assert!(path.is_some(), "seed {seed}");
    }

    /// Every room's centre cell is free and in one component with the start.
    fn assert_rooms_connected(s: &Scene<2>, rooms: &[Rect]) {
        let labels = free_components(&s.grid);
        let label = |c: [i64; 2]| labels[s.grid.index(c).unwrap()];
        let start = cell_of(&s.grid, s.start).map(|v| v as i64);
        let l0 = label(start);
        assert_ne!(l0, BLOCKED);
        for r in rooms {
            let c = [(r.lo[0] + r.hi[0]) / 2, (r.lo[1] + r.hi[1]) / 2];
            if s.grid.is_blocked(c) {
                continue; // furniture (large2d)
            }
            assert_eq!(label(c), l0, "seed {}: room {r:?} is cut off", s.seed);
        }
    }

    #[test]
    fn indoor_generators_are_deterministic_and_seeds_differ() {
        assert_eq!(rooms2d(5), rooms2d(5));
        assert_ne!(rooms2d(5).grid, rooms2d(6).grid);
        assert_eq!(warehouse2d(5), warehouse2d(5));
        assert_ne!(warehouse2d(5).grid, warehouse2d(6).grid);
        assert_eq!(maze2d(5), maze2d(5));
        assert_ne!(maze2d(5).grid, maze2d(6).grid);
        assert_eq!(large2d(1), large2d(1));
        assert_ne!(large2d(1).grid, large2d(2).grid);
        let t = rooms2d(1_000_000);
        assert_eq!(t.seed, 1_000_000);
        assert_valid(&t, INDOOR_CLEARANCE, MIN_DISTANCE_FRACTION);
    }

    #[test]
    fn rooms2d_joins_different_rooms_through_doors() {
        for seed in 0..20 {
            let (s, rooms) = rooms2d_with_rooms(seed);
            assert_eq!((s.family, s.seed), (Family::Rooms2d, seed));
            assert_eq!(s.grid.size(), [200, 200]);
            assert_eq!(s.grid.resolution(), INDOOR_RESOLUTION);
            assert_valid(&s, INDOOR_CLEARANCE, MIN_DISTANCE_FRACTION);
            assert!(rooms.len() >= 4, "seed {seed}: {} rooms", rooms.len());
            for r in &rooms {
                // Splits never leave a side under the minimum room size.
                for a in 0..2 {
                    assert!(r.hi[a] - r.lo[a] >= 30, "seed {seed}: {r:?}");
                }
            }
            let to_cell = |p| s.grid.world_to_cell(p);
            let (rs, rg) = (
                room_of(&rooms, to_cell(s.start)),
                room_of(&rooms, to_cell(s.goal)),
            );
            assert!(rs.is_some() && rg.is_some() && rs != rg, "seed {seed}");
            assert!(!line_of_sight(&s.grid, s.start, s.goal), "seed {seed}");
            assert_rooms_connected(&s, &rooms);
        }
    }

    #[test]
    fn warehouse2d_joins_different_aisles() {
        let mut orientations = [false; 2];
        for seed in 0..20 {
            let (s, aisles) = warehouse2d_with_aisles(seed);
            assert_eq!((s.family, s.seed), (Family::Warehouse2d, seed));
            assert_eq!(s.grid.size(), [400, 300]);
            assert_valid(&s, INDOOR_CLEARANCE, MIN_DISTANCE_FRACTION);
            assert!(aisles.len() >= 2);
            let to_cell = |p| s.grid.world_to_cell(p);
            let (a, b) = (
                room_of(&aisles, to_cell(s.start)),
                room_of(&aisles, to_cell(s.goal)),
            );
            assert!(a.is_some() && b.is_some() && a != b, "seed {seed}");
            assert!(!line_of_sight(&s.grid, s.start, s.goal), "seed {seed}");
            // Aisles are 12–16 cells across.
            let r = aisles[0];
            let across = usize::from(r.hi[0] - r.lo[0] > r.hi[1] - r.lo[1]);
            orientations[across] = true;
            for r in &aisles {
                assert!(
                    (12..=16).contains(&(r.hi[across] - r.lo[across])),
                    "seed {seed}"
                );
            }
        }
        assert_eq!(orientations, [true, true]);
    }

    #[test]
    fn maze2d_is_a_perfect_maze_between_corners() {
        let (n, c, w) = (MAZE_CELLS, MAZE_CORRIDOR, MAZE_WALL);
        let origin = |i: i64| w + i * (c + w);
        for seed in 0..20 {
            let s = maze2d(seed);
            assert_eq!((s.family, s.seed), (Family::Maze2d, seed));
            assert_eq!(s.grid.size(), [74, 74]);
            assert_valid(&s, 1.0, 0.75);
            // One component, and a spanning tree: n² − 1 open passages.
            let labels = free_components(&s.grid);
            assert!(
                labels.iter().all(|&l| l == 0 || l == BLOCKED),
                "seed {seed}"
            );
            let mut passages = 0;
            for i in 0..n {
                for j in 0..n {
                    let (x, y) = (origin(i), origin(j));
                    if i + 1 < n && !s.grid.is_blocked([x + c, y]) {
                        passages += 1;
                    }
                    if j + 1 < n && !s.grid.is_blocked([x, y + c]) {
                        passages += 1;
                    }
                }
            }
            assert_eq!(passages, n * n - 1, "seed {seed}");
        }
    }

    #[test]
    fn large2d_joins_different_halls() {
        for seed in 0..6 {
            let (s, halls) = large2d_with_halls(seed);
            assert_eq!((s.family, s.seed), (Family::Large2d, seed));
            assert_eq!(s.grid.size(), [1200, 1200]);
            assert_eq!(s.grid.resolution(), INDOOR_RESOLUTION);
            assert_valid(&s, INDOOR_CLEARANCE, MIN_DISTANCE_FRACTION);
            assert!((4..=9).contains(&halls.len()), "seed {seed}");
            let to_cell = |p| s.grid.world_to_cell(p);
            let (a, b) = (
                room_of(&halls, to_cell(s.start)),
                room_of(&halls, to_cell(s.goal)),
            );
            assert!(a.is_some() && b.is_some() && a != b, "seed {seed}");
            assert!(!line_of_sight(&s.grid, s.start, s.goal), "seed {seed}");
            assert_rooms_connected(&s, &halls);
        }
    }
}
