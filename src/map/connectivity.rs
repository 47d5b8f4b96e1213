//! [`connected`]: whether two cells of a grid are joined by free cells — the
//! exact test for "no path exists" under the planners' collision rule.
//!
//! A motion is free only when every cell its segment touches, boundaries
//! included, is free (the closed-cell rule of `planning::checker` and of the
//! independent validator). A segment that passes from a cell to a diagonal
//! neighbour through their shared corner touches the other cells around
//! that corner too, so the cells a valid path passes through always form a
//! chain of *face* neighbours (4-connectivity in 2D, 6 in 3D). Two cells
//! with no such chain of free cells have no valid path between them, at any
//! step size or budget; and a chain of free face neighbours is itself a
//! valid path through the cells' centres. So the test is exact, not a
//! heuristic: it lets a request whose goal is walled in be answered
//! `no_valid_path` in milliseconds instead of after its whole time budget.
//!
//! The search is two scanline floods, one from each end, taking turns: each
//! fills a whole run of free cells along x at a time and seeds the
//! neighbouring rows (y, and z in 3D) once per run, with one bit per cell
//! for its visited set. They stop when one reaches a cell the other filled
//! (connected) or when one runs dry (not connected): a goal walled into a
//! small pocket is answered after flooding the pocket, not the map.

use super::budget::{WorkBudget, CHECK_EVERY_CELLS};
use super::grid::Grid;
use super::MapError;

/// Whether free cells `from` and `to` are joined by a chain of free face
/// neighbours (see the module docs). A blocked or out-of-range end is never
/// connected.
///
/// # Errors
/// The budget's [`MapError::OutOfTime`] / [`MapError::Cancelled`] when it
/// runs out during the flood (the answer is then unknown).
pub fn connected<const D: usize>(
    grid: &Grid<D>,
    from: [usize; D],
    to: [usize; D],
    budget: &WorkBudget<'_>,
) -> Result<bool, MapError> {
    let size = grid.size();
    let as_i64 = |c: [usize; D]| c.map(|v| v as i64);
    let (Some(start), Some(goal)) = (grid.index(as_i64(from)), grid.index(as_i64(to))) else {
        return Ok(false);
    };
    let blocked = grid.blocked_cells();
    if blocked[start] || blocked[goal] {
        return Ok(false);
    }
    if start == goal {
        return Ok(true);
    }
    let mut strides = [1usize; D];
    for a in 1..D {
        strides[a] = strides[a - 1] * size[a - 1];
    }
    let mut floods = [
        Flood::new(start, blocked.len()),
        Flood::new(goal, blocked.len()),
    ];
    let mut filled = 0usize;
    let mut next_check = CHECK_EVERY_CELLS;
    // One run from each end in turn: an end shut in a small pocket is
    // found when its own (small) flood runs dry, without flooding the
    // rest of the map from the other end.
    for turn in 0.. {
        let (mine, theirs) = if turn % 2 == 0 {
            let [a, b] = &mut floods;
            (a, &*b)
        } else {
            let [a, b] = &mut floods;
            (b, &*a)
        };
        match mine.step(grid, &strides, &theirs.visited) {
            Step::Met => return Ok(true),
            Step::Exhausted => return Ok(false),
            Step::Filled(cells) => filled += cells,
        }
        if filled >= next_check {
            budget.check("checking that the goal can be reached on")?;
            next_check = filled + CHECK_EVERY_CELLS;
        }
    }
    unreachable!("the loop returns")
}

/// The label of a blocked cell in [`components`].
pub const BLOCKED: u32 = 0;

/// The face-connected components of the free cells (the connectivity of
/// [`connected`]): one label per cell, row-major, [`BLOCKED`] for obstacle
/// cells and equal labels (from 1) exactly for cells joined by free cells.
/// One scanline flood per component, `O(cells)`: worth it for a grid many
/// queries share (a stored map), where [`connected`] becomes a lookup.
pub fn components<const D: usize>(grid: &Grid<D>) -> Vec<u32> {
    let size = grid.size();
    let blocked = grid.blocked_cells();
    let mut strides = [1usize; D];
    for a in 1..D {
        strides[a] = strides[a - 1] * size[a - 1];
    }
    let mut labels = vec![BLOCKED; blocked.len()];
    let mut next = 1u32;
    let mut seeds = Vec::new();
    for start in 0..blocked.len() {
        if blocked[start] || labels[start] != BLOCKED {
            continue;
        }
        seeds.push(start);
        while let Some(seed) = seeds.pop() {
            if labels[seed] != BLOCKED {
                continue;
            }
            let (lo, hi) = run_of(blocked, seed, size[0]);
            labels[lo..=hi].fill(next);
            seed_neighbour_rows(grid, &strides, (lo, hi), &mut seeds, |n| {
                !blocked[n] && labels[n] == BLOCKED
            });
        }
        next += 1;
    }
    labels
}

/// What one [`Flood::step`] did.
enum Step {
    /// Filled a run of this many cells.
    Filled(usize),
    /// Reached a cell the other flood had filled.
    Met,
    /// Nothing left to fill: this end's component is done.
    Exhausted,
}

/// A scanline flood from one end: the runs filled so far and the seeds of
/// runs still to fill.
struct Flood {
    visited: Bits,
    seeds: Vec<usize>,
}

impl Flood {
    fn new(from: usize, cells: usize) -> Self {
        Flood {
            visited: Bits::new(cells),
            seeds: vec![from],
        }
    }

    /// Fills the next run of free cells along x (skipping seeds already
    /// filled) and seeds the free, unfilled runs of its neighbouring rows.
    fn step<const D: usize>(&mut self, grid: &Grid<D>, strides: &[usize; D], other: &Bits) -> Step {
        let blocked = grid.blocked_cells();
        let size = grid.size();
        let width = size[0];
        let seed = loop {
            match self.seeds.pop() {
                None => return Step::Exhausted,
                Some(s) if self.visited.get(s) => continue,
                Some(s) => break s,
            }
        };
        // Runs are maximal, so a run the other flood touched is one it filled.
        if other.get(seed) {
            return Step::Met;
        }
        let (lo, hi) = run_of(blocked, seed, width);
        self.visited.set_range(lo, hi);
        let visited = &self.visited;
        seed_neighbour_rows(grid, strides, (lo, hi), &mut self.seeds, |n| {
            !blocked[n] && !visited.get(n)
        });
        Step::Filled(hi - lo + 1)
    }
}

/// The maximal run of free cells along x through free cell `seed`, as
/// flat indices `(lo, hi)` within its row of `width` cells.
fn run_of(blocked: &[bool], seed: usize, width: usize) -> (usize, usize) {
    let row = seed - seed % width;
    let (mut lo, mut hi) = (seed, seed);
    while lo > row && !blocked[lo - 1] {
        lo -= 1;
    }
    while hi + 1 < row + width && !blocked[hi + 1] {
        hi += 1;
    }
    (lo, hi)
}

/// Pushes one seed per run of `open` cells in the rows next to the run
/// `lo..=hi` (along y, and z in 3D): the scanline flood's step.
fn seed_neighbour_rows<const D: usize>(
    grid: &Grid<D>,
    strides: &[usize; D],
    (lo, hi): (usize, usize),
    seeds: &mut Vec<usize>,
    open: impl Fn(usize) -> bool,
) {
    let size = grid.size();
    let row = lo - lo % size[0];
    let cell = grid.cell_of_index(row);
    for a in 1..D {
        let below = (cell[a] > 0).then(|| row - strides[a]);
        let above = (cell[a] + 1 < size[a]).then(|| row + strides[a]);
        for next_row in [below, above].into_iter().flatten() {
            let mut in_run = false;
            for x in lo - row..=hi - row {
                let n = next_row + x;
                let is_open = open(n);
                if is_open && !in_run {
                    seeds.push(n);
                }
                in_run = is_open;
            }
        }
    }
}

/// One bit per cell.
struct Bits(Vec<u64>);

impl Bits {
    fn new(len: usize) -> Self {
        Bits(vec![0; len.div_ceil(64)])
    }

    fn get(&self, i: usize) -> bool {
        self.0[i / 64] & (1 << (i % 64)) != 0
    }

    /// Sets bits `lo..=hi`.
    fn set_range(&mut self, lo: usize, hi: usize) {
        for i in lo..=hi {
            self.0[i / 64] |= 1 << (i % 64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_2d(w: usize, h: usize, blocked: impl Fn(usize, usize) -> bool) -> Grid<2> {
        let cells = (0..w * h).map(|i| blocked(i % w, i / w)).collect();
        Grid::from_blocked([w, h], 1.0, [0.0, 0.0], cells).unwrap()
    }

    fn check(g: &Grid<2>, a: [usize; 2], b: [usize; 2]) -> bool {
        connected(g, a, b, &WorkBudget::unlimited()).unwrap()
    }

    #[test]
    fn an_open_map_is_connected_and_a_wall_separates() {
        let open = grid_2d(20, 10, |_, _| false);
        assert!(check(&open, [0, 0], [19, 9]));
        let wall = grid_2d(20, 10, |x, _| x == 10);
        assert!(!check(&wall, [0, 0], [19, 9]));
        assert!(check(&wall, [0, 0], [9, 9]));
        // One gap in the wall joins the halves.
        let gap = grid_2d(20, 10, |x, y| x == 10 && y != 7);
        assert!(check(&gap, [0, 0], [19, 9]));
    }

    #[test]
    fn a_diagonal_squeeze_between_two_corners_does_not_connect() {
        // Free cells (0,0) and (1,1) touch only at a corner whose other two
        // cells are blocked: a segment through the corner touches them.
        let g = grid_2d(2, 2, |x, y| x != y);
        assert!(!check(&g, [0, 0], [1, 1]));
    }

    #[test]
    fn a_walled_in_goal_and_blocked_or_outside_ends_are_not_connected() {
        // A ring of obstacles around (10, 10).
        let ring = grid_2d(21, 21, |x, y| {
            let (dx, dy) = (x.abs_diff(10), y.abs_diff(10));
            dx.max(dy) == 2
        });
        assert!(!check(&ring, [0, 0], [10, 10]));
        assert!(check(&ring, [10, 10], [11, 11]));
        assert!(!check(&ring, [0, 0], [10, 8])); // blocked end
        assert!(!check(&ring, [0, 0], [21, 0])); // outside
        assert!(check(&ring, [3, 3], [3, 3]));
    }

    #[test]
    fn three_dimensional_slabs_need_a_hole() {
        let (w, h, d) = (8usize, 8usize, 8usize);
        let slab = |hole: bool| {
            let cells = (0..w * h * d)
                .map(|i| {
                    let (x, y, z) = (i % w, (i / w) % h, i / (w * h));
                    z == 4 && !(hole && x == 6 && y == 1)
                })
                .collect();
            Grid::<3>::from_blocked([w, h, d], 1.0, [0.0; 3], cells).unwrap()
        };
        let b = WorkBudget::unlimited();
        assert!(!connected(&slab(false), [0, 0, 0], [7, 7, 7], &b).unwrap());
        assert!(connected(&slab(true), [0, 0, 0], [7, 7, 7], &b).unwrap());
    }

    /// A plain breadth-first search over face neighbours, the definition.
    fn reference<const D: usize>(g: &Grid<D>, from: [usize; D], to: [usize; D]) -> bool {
        let key = |c: [usize; D]| c.map(|v| v as i64);
        if g.is_blocked(key(from)) || g.is_blocked(key(to)) {
            return false;
        }
        let mut seen = std::collections::HashSet::from([from]);
        let mut queue = std::collections::VecDeque::from([from]);
        while let Some(c) = queue.pop_front() {
            if c == to {
                return true;
            }
            for a in 0..D {
                for d in [-1i64, 1] {
                    let mut n = key(c);
                    n[a] += d;
                    if !g.is_blocked(n) {
                        let n = n.map(|v| v as usize);
                        if seen.insert(n) {
                            queue.push_back(n);
                        }
                    }
                }
            }
        }
        false
    }

    #[test]
    fn the_scanline_flood_agrees_with_a_plain_search_on_random_maps() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let b = WorkBudget::unlimited();
        for trial in 0..300 {
            let density = rng.random_range(0.2..0.6);
            let (w, h) = (rng.random_range(1..24), rng.random_range(1..24));
            let cells = (0..w * h).map(|_| rng.random::<f64>() < density).collect();
            let g = Grid::<2>::from_blocked([w, h], 1.0, [0.0; 2], cells).unwrap();
            let a = [rng.random_range(0..w), rng.random_range(0..h)];
            let z = [rng.random_range(0..w), rng.random_range(0..h)];
            assert_eq!(
                connected(&g, a, z, &b).unwrap(),
                reference(&g, a, z),
                "2D trial {trial}"
            );
            // The labels say the same as the search.
            let labels = components(&g);
            let label = |c: [usize; 2]| labels[c[0] + w * c[1]];
            let same = label(a) != BLOCKED && label(a) == label(z);
            assert_eq!(same, reference(&g, a, z), "2D labels, trial {trial}");
            let size = [
                rng.random_range(1..9),
                rng.random_range(1..9),
                rng.random_range(1..9),
            ];
            let cells = (0..size.iter().product())
                .map(|_| rng.random::<f64>() < density)
                .collect();
            let g3 = Grid::<3>::from_blocked(size, 1.0, [0.0; 3], cells).unwrap();
            let pick = |rng: &mut rand_chacha::ChaCha8Rng| size.map(|n| rng.random_range(0..n));
            let (a, z) = (pick(&mut rng), pick(&mut rng));
            assert_eq!(
                connected(&g3, a, z, &b).unwrap(),
                reference(&g3, a, z),
                "3D trial {trial}"
            );
            let labels = components(&g3);
            let index = |c: [usize; 3]| c[0] + size[0] * (c[1] + size[1] * c[2]);
            let same = labels[index(a)] != BLOCKED && labels[index(a)] == labels[index(z)];
            assert_eq!(same, reference(&g3, a, z), "3D labels, trial {trial}");
        }
    }

    #[test]
    fn a_spent_budget_is_an_error_not_an_answer() {
        let open = grid_2d(600, 600, |_, _| false);
        let past = std::time::Instant::now() - std::time::Duration::from_millis(1);
        let spent = WorkBudget::new(Some(past), None);
        // A wall down the middle: both floods fill half the map.
        let walled = grid_2d(600, 600, |x, _| x == 300);
        assert!(matches!(
            connected(&walled, [0, 0], [599, 0], &spent),
            Err(MapError::OutOfTime { .. })
        ));
        // Close ends are found before the first check.
        assert!(connected(&open, [0, 0], [1, 0], &spent).unwrap());
    }
}
