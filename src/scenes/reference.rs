//! Reference planners for the benchmark: grid A* (8-connected in 2D,
//! 26-connected in 3D), any-angle Lazy Theta* followed by string pulling (the
//! benchmark's `reference_cost`), connected components of the free cells, and
//! the exact closed-cell line-of-sight test they all share — the planner's
//! own traversal ([`for_each_touched_cell`], [`GridChecker`]); only the
//! independent validator (`crate::validate`) has a traversal of its own.
//!
//! # Semantics
//! Closed cells, as in `BENCHMARK.md`: a segment is free iff no obstacle
//! cell's closed square (cube) meets it and it stays strictly inside the map.
//! The test works in cell coordinates and is conservative by [`LOS_EPS`]
//! (1e-9 cells): every cell's closed square is grown by that much, so a
//! segment that touches an obstacle's edge or corner exactly is never free.
//!
//! # Moves
//! A grid move goes from a cell to one of its 3^D − 1 neighbours; it is
//! allowed iff the segment between the two cell centres is free under the
//! semantics above (so diagonal moves never cut corners). The cells each move
//! touches are computed once per call by the same traversal that
//! [`line_of_sight`] uses (the set is translation invariant for
//! centre-to-centre segments), so the grid planners and the line-of-sight
//! test agree exactly.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::map::{distance, Grid};
use crate::planning::checker::{for_each_touched_cell, GridChecker, CONTACT_EPS};

/// How far (cells) every cell's closed square is grown by the line-of-sight
/// test, so that exact edge/corner contacts count as collisions: the
/// planner's [`CONTACT_EPS`] (the test is the planner's traversal).
pub const LOS_EPS: f64 = CONTACT_EPS;

/// The largest dimension the grid planners accept (the 3^D neighbourhood
/// must stay small); above it they report no path.
pub const MAX_DIM: usize = 6;

/// Component label of a blocked cell in [`free_components`].
pub const BLOCKED: usize = usize::MAX;

/// Line of sight in cell coordinates (see [`line_of_sight`]).
pub(crate) fn los_cells<const D: usize>(grid: &Grid<D>, a: [f64; D], b: [f64; D]) -> bool {
    D > 0 && GridChecker::new(grid).segment_free_cells(a, b)
}

/// Whether the segment `a`–`b` (world coordinates) is collision-free under the
/// closed-cell semantics: it stays strictly inside the map and no obstacle
/// cell's closed square (cube) meets it. Exact, and conservative by
/// [`LOS_EPS`] cells at exact edge/corner contacts. A degenerate segment
/// (`a == b`) is the point test. Non-finite input gives `false`.
pub fn line_of_sight<const D: usize>(grid: &Grid<D>, a: [f64; D], b: [f64; D]) -> bool {
    los_cells(grid, grid.world_to_cell(a), grid.world_to_cell(b))
}

/// One grid move: offset, length (cells) and the cells it touches, as indices
/// into the 3^D neighbourhood of the current cell.
#[derive(Debug, Clone)]
struct Move<const D: usize> {
    delta: [i64; D],
    cost: f64,
    touched: Vec<usize>,
}

/// Index of an offset in {−1, 0, 1}^D within the 3^D neighbourhood.
fn local_index<const D: usize>(o: [i64; D]) -> usize {
    let mut idx = 0usize;
    let mut stride = 1usize;
    for &v in &o {
        idx += (v + 1) as usize * stride;
        stride *= 3;
    }
    idx
}

/// Offset of a neighbourhood index.
fn local_offset<const D: usize>(mut idx: usize) -> [i64; D] {
    let mut o = [0i64; D];
    for v in o.iter_mut() {
        *v = (idx % 3) as i64 - 1;
        idx /= 3;
    }
    o
}

fn neighbourhood_len<const D: usize>() -> usize {
    3usize.pow(D as u32)
}

/// All 3^D − 1 moves, their touched cells computed by the line-of-sight
/// traversal between the centres of a base cell and its neighbour.
fn moves<const D: usize>() -> Vec<Move<D>> {
    let base = 2i64;
    let mut out = Vec::new();
    for li in 0..neighbourhood_len::<D>() {
        let delta = local_offset::<D>(li);
        if delta.iter().all(|&v| v == 0) {
            continue;
        }
        let a = [base as f64 + 0.5; D];
        let mut b = a;
        for axis in 0..D {
            b[axis] += delta[axis] as f64;
        }
        let mut touched = Vec::new();
        for_each_touched_cell(a, b, &mut |k| {
            let mut o = [0i64; D];
            for axis in 0..D {
                o[axis] = k[axis] - base;
            }
            // Centre-to-centre segments between neighbours stay inside the
            // 3^D block; anything else would be a traversal bug.
            if o.iter().all(|v| (-1..=1).contains(v)) {
                let l = local_index(o);
                if !touched.contains(&l) {
                    touched.push(l);
                }
            }
            true
        });
        let nonzero = delta.iter().filter(|&&v| v != 0).count();
        out.push(Move {
            delta,
            cost: (nonzero as f64).sqrt(),
            touched,
        });
    }
    out
}

/// Blocked flags of the 3^D neighbourhood of `cell` (outside = blocked).
fn fill_neighbourhood<const D: usize>(grid: &Grid<D>, cell: [usize; D], buf: &mut [bool]) {
    for (li, slot) in buf.iter_mut().enumerate() {
        let o = local_offset::<D>(li);
        let mut k = [0i64; D];
        for axis in 0..D {
            k[axis] = cell[axis] as i64 + o[axis];
        }
        *slot = grid.is_blocked(k);
    }
}

/// The neighbour reached by `m` from `cell`, if that move is allowed.
#[inline]
fn apply_move<const D: usize>(
    grid: &Grid<D>,
    cell: [usize; D],
    m: &Move<D>,
    nbhd: &[bool],
) -> Option<(usize, [usize; D])> {
    if m.touched.iter().any(|&l| nbhd[l]) {
        return None;
    }
    let mut k = [0i64; D];
    let mut ku = [0usize; D];
    for axis in 0..D {
        k[axis] = cell[axis] as i64 + m.delta[axis];
        ku[axis] = k[axis] as usize;
    }
    grid.index(k).map(|i| (i, ku))
}

/// The octile-style heuristic in D dimensions: the exact length of the
/// shortest 3^D-connected path between two cells on an empty grid. With the
/// absolute differences sorted descending `d1 ≥ d2 ≥ … ≥ dD`, it is
/// `Σ_k (d_k − d_{k+1})·√k` (`d_{D+1} = 0`). It never overestimates the cost
/// of any allowed path (obstacles only remove moves), and it is consistent.
fn octile<const D: usize>(a: [usize; D], b: [usize; D]) -> f64 {
    let mut d = [0.0f64; D];
    for axis in 0..D {
        d[axis] = (a[axis] as f64 - b[axis] as f64).abs();
    }
    d.sort_unstable_by(|x, y| y.total_cmp(x));
    let mut h = 0.0;
    for k in 0..D {
        let next = if k + 1 < D { d[k + 1] } else { 0.0 };
        h += (d[k] - next) * ((k + 1) as f64).sqrt();
    }
    h
}

/// A heap entry; the heap pops the smallest `f`, ties to the largest `g`.
#[derive(Debug, Clone, Copy)]
struct Open {
    f: f64,
    g: f64,
    idx: usize,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.idx.cmp(&self.idx))
    }
}

fn cell_index<const D: usize>(grid: &Grid<D>, cell: [usize; D]) -> Option<usize> {
    let mut k = [0i64; D];
    for axis in 0..D {
        k[axis] = i64::try_from(cell[axis]).ok()?;
    }
    grid.index(k)
}

/// Shortest grid path between two free cells: A* over the free cells,
/// 8-connected in 2D and 26-connected in 3D (3^D − 1 neighbours in general),
/// no corner cutting (a move is allowed iff the segment between the two cell
/// centres is free, see the module docs).
///
/// Returns the cells from `start` to `goal` inclusive and the cost in cells
/// (steps of length 1, √2, √3). `None` when either cell is outside the map or
/// blocked, or no path exists. The heuristic is the octile distance
/// generalised to D dimensions, which is admissible (never overestimates) and
/// consistent, so the cost is optimal. Uses a binary heap and flat per-cell
/// arrays, so memory is O(cells) and a 1.7 M-cell map is fine. `D` must be
/// 1 to [`MAX_DIM`] (2 and 3 are the ones in use); otherwise `None`.
pub fn astar<const D: usize>(
    grid: &Grid<D>,
    start: [usize; D],
    goal: [usize; D],
) -> Option<(Vec<[usize; D]>, f64)> {
    astar_by(grid, start, goal, |_, _, length| length)
}

/// [`astar`] with the cost of each move given by `move_cost(from, to,
/// length)` (cells, and the move's length in cells) instead of its length:
/// e.g. the cell-cost objective between the two centres, as Nav2's grid
/// planners price moves. `move_cost` must be at least `length` (the octile
/// heuristic stays admissible) for the path to be optimal.
pub fn astar_by<const D: usize>(
    grid: &Grid<D>,
    start: [usize; D],
    goal: [usize; D],
    move_cost: impl Fn([usize; D], [usize; D], f64) -> f64,
) -> Option<(Vec<[usize; D]>, f64)> {
    if D == 0 || D > MAX_DIM {
        return None;
    }
    let s = cell_index(grid, start)?;
    let t = cell_index(grid, goal)?;
    let blocked = grid.blocked_cells();
    if blocked[s] || blocked[t] {
        return None;
    }
    if s == t {
        return Some((vec![start], 0.0));
    }
    let n = grid.cell_count();
    let moves = moves::<D>();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut nbhd = vec![false; neighbourhood_len::<D>()];
    let mut heap = BinaryHeap::new();
    g[s] = 0.0;
    heap.push(Open {
        f: octile(start, goal),
        g: 0.0,
        idx: s,
    });
    while let Some(Open { g: gv, idx, .. }) = heap.pop() {
        if closed[idx] || gv > g[idx] {
            continue;
        }
        closed[idx] = true;
        if idx == t {
            let mut path = vec![grid.cell_of_index(t)];
            let mut cur = t;
            while cur != s {
                cur = parent[cur];
                if cur == usize::MAX {
                    return None;
                }
                path.push(grid.cell_of_index(cur));
            }
            path.reverse();
            return Some((path, g[t]));
        }
        let cell = grid.cell_of_index(idx);
        fill_neighbourhood(grid, cell, &mut nbhd);
        for m in &moves {
            let Some((nb, nbc)) = apply_move(grid, cell, m, &nbhd) else {
                continue;
            };
            if closed[nb] {
                continue;
            }
            let ng = gv + move_cost(cell, nbc, m.cost);
            if ng < g[nb] {
                g[nb] = ng;
                parent[nb] = idx;
                heap.push(Open {
                    f: ng + octile(nbc, goal),
                    g: ng,
                    idx: nb,
                });
            }
        }
    }
    None
}

/// Connected components of the free cells under the grid planners' moves
/// (the same as [`astar`]'s: 8-connected in 2D, 26-connected in 3D, no corner
/// cutting). One label per cell, row-major like the grid; [`BLOCKED`] for
/// obstacle cells. Two free cells get the same label iff [`astar`] finds a
/// path between them. Iterative flood fill, O(cells). Every cell is labelled
/// [`BLOCKED`] when `D` is 0 or above [`MAX_DIM`].
pub fn free_components<const D: usize>(grid: &Grid<D>) -> Vec<usize> {
    let n = grid.cell_count();
    let mut label = vec![BLOCKED; n];
    if D == 0 || D > MAX_DIM {
        return label;
    }
    let blocked = grid.blocked_cells();
    let moves = moves::<D>();
    let mut nbhd = vec![false; neighbourhood_len::<D>()];
    let mut stack = Vec::new();
    let mut next = 0usize;
    for seed in 0..n {
        if blocked[seed] || label[seed] != BLOCKED {
            continue;
        }
        label[seed] = next;
        stack.push(seed);
        while let Some(idx) = stack.pop() {
            let cell = grid.cell_of_index(idx);
            fill_neighbourhood(grid, cell, &mut nbhd);
            for m in &moves {
                if let Some((nb, _)) = apply_move(grid, cell, m, &nbhd) {
                    if label[nb] == BLOCKED {
                        label[nb] = next;
                        stack.push(nb);
                    }
                }
            }
        }
        next += 1;
    }
    label
}

fn centre<const D: usize>(cell: [usize; D]) -> [f64; D] {
    let mut c = [0.0; D];
    for axis in 0..D {
        c[axis] = cell[axis] as f64 + 0.5;
    }
    c
}

/// Any-angle shortest path between two world points: Lazy Theta* (Nash,
/// Koenig & Tovey 2010) over the cell centres, followed by a greedy
/// string-pulling pass (from each waypoint jump to the farthest later
/// waypoint in line of sight).
///
/// The path starts exactly at `start` and ends exactly at `goal` (world
/// coordinates); the continuous start/goal are joined to the centres of the
/// cells containing them (only if those segments are free), and the search
/// may connect any cell straight to the start point. Every segment of the
/// returned path passes [`line_of_sight`]. The cost is in world units.
/// `None` when either point is not free or no path exists (grid moves as in
/// [`astar`]). If `start`–`goal` is itself free, that straight segment is
/// returned.
///
/// The search heuristic is the Euclidean distance to the goal cell's centre,
/// which never overestimates any any-angle path. `D` must be 1 to
/// [`MAX_DIM`]; otherwise `None`.
pub fn theta_star<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
) -> Option<(Vec<[f64; D]>, f64)> {
    if D == 0 || D > MAX_DIM {
        return None;
    }
    let res = grid.resolution();
    let sc = grid.world_to_cell(start);
    let gc = grid.world_to_cell(goal);
    if los_cells(grid, sc, gc) {
        return Some((vec![start, goal], distance(sc, gc) * res));
    }
    let s0 = grid.containing_cell(sc)?;
    let t0 = grid.containing_cell(gc)?;
    if !los_cells(grid, sc, centre(s0)) || !los_cells(grid, centre(t0), gc) {
        return None;
    }
    let s = cell_index(grid, s0)?;
    let t = cell_index(grid, t0)?;
    let n = grid.cell_count();
    // Parent value meaning "the continuous start point".
    let vstart = n;
    let pos = |p: usize| -> [f64; D] {
        if p == vstart {
            sc
        } else {
            centre(grid.cell_of_index(p))
        }
    };
    let goal_centre = centre(t0);
    let moves = moves::<D>();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut nbhd = vec![false; neighbourhood_len::<D>()];
    let mut heap = BinaryHeap::new();
    g[s] = distance(sc, centre(s0));
    parent[s] = vstart;
    heap.push(Open {
        f: g[s] + distance(centre(s0), goal_centre),
        g: g[s],
        idx: s,
    });
    let mut found = false;
    while let Some(Open { g: gv, idx, .. }) = heap.pop() {
        if closed[idx] || gv != g[idx] {
            continue;
        }
        let cell = grid.cell_of_index(idx);
        let here = centre(cell);
        fill_neighbourhood(grid, cell, &mut nbhd);
        // SetVertex: verify the optimistic parent, else take the best closed
        // neighbour (the one that generated this cell is always a candidate).
        let p = parent[idx];
        if idx != s && !los_cells(grid, pos(p), here) {
            let mut best = f64::INFINITY;
            let mut best_p = usize::MAX;
            for m in &moves {
                if let Some((nb, _)) = apply_move(grid, cell, m, &nbhd) {
                    if closed[nb] && g[nb] + m.cost < best {
                        best = g[nb] + m.cost;
                        best_p = nb;
                    }
                }
            }
            if best_p == usize::MAX {
                continue;
            }
            g[idx] = best;
            parent[idx] = best_p;
        }
        closed[idx] = true;
        if idx == t {
            found = true;
            break;
        }
        let p = parent[idx];
        let gp = if p == vstart { 0.0 } else { g[p] };
        let pp = pos(p);
        for m in &moves {
            let Some((nb, nbc)) = apply_move(grid, cell, m, &nbhd) else {
                continue;
            };
            if closed[nb] {
                continue;
            }
            let c = centre(nbc);
            let cand = gp + distance(pp, c);
            if cand < g[nb] {
                g[nb] = cand;
                parent[nb] = p;
                heap.push(Open {
                    f: cand + distance(c, goal_centre),
                    g: cand,
                    idx: nb,
                });
            }
        }
    }
    if !found {
        return None;
    }
    // Waypoints in cell coordinates: start, cell centres, goal.
    let mut chain = Vec::new();
    let mut cur = t;
    loop {
        chain.push(centre(grid.cell_of_index(cur)));
        cur = parent[cur];
        if cur == vstart {
            break;
        }
        if cur >= n || chain.len() > n {
            return None;
        }
    }
    chain.push(sc);
    chain.reverse();
    chain.push(gc);
    let pulled = string_pull(grid, &chain);
    let cost: f64 = pulled.windows(2).map(|w| distance(w[0], w[1])).sum::<f64>() * res;
    let last = pulled.len() - 1;
    let path = pulled
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            if i == 0 {
                start
            } else if i == last {
                goal
            } else {
                grid.cell_to_world(c)
            }
        })
        .collect();
    Some((path, cost))
}

/// Greedy string pulling (shared with path smoothing) with this module's
/// line of sight. Consecutive input waypoints must be in line of sight.
fn string_pull<const D: usize>(grid: &Grid<D>, pts: &[[f64; D]]) -> Vec<[f64; D]> {
    crate::planning::smoothing::string_pull(pts, |a, b| los_cells(grid, *a, *b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const S2: f64 = std::f64::consts::SQRT_2;

    fn grid2(w: usize, h: usize, blocked: &[(i64, i64)]) -> Grid<2> {
        let mut g = Grid::<2>::empty([w, h], 1.0, [0.0; 2]).unwrap();
        for &(x, y) in blocked {
            g.set_blocked([x, y], true);
        }
        g
    }

    fn random_grid2(seed: u64, w: usize, h: usize, p: f64) -> Grid<2> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cells = (0..w * h).map(|_| rng.random::<f64>() < p).collect();
        Grid::from_blocked([w, h], 1.0, [0.0; 2], cells).unwrap()
    }

    #[test]
    fn move_cells_are_the_box_between_the_centres() {
        fn check<const D: usize>() {
            let ms = moves::<D>();
            assert_eq!(ms.len(), neighbourhood_len::<D>() - 1);
            for m in &ms {
                let mut want: Vec<usize> = (0..neighbourhood_len::<D>())
                    .filter(|&l| {
                        let o = local_offset::<D>(l);
                        (0..D).all(|a| o[a] == 0 || o[a] == m.delta[a])
                    })
                    .collect();
                let mut got = m.touched.clone();
                want.sort_unstable();
                got.sort_unstable();
                assert_eq!(got, want, "{:?}", m.delta);
            }
        }
        check::<2>();
        check::<3>();
    }

    #[test]
    fn los_corner_edge_and_near_misses() {
        // Obstacle cell (5, 5) = closed square [5, 6]².
        let g = grid2(10, 10, &[(5, 5)]);
        // Exactly through the corner (5, 5).
        assert!(!line_of_sight(&g, [4.0, 6.0], [6.0, 4.0]));
        assert!(!line_of_sight(&g, [3.0, 3.0], [5.0, 5.0]));
        // 0.01 away from the corner.
        assert!(line_of_sight(&g, [4.0, 6.0 - 0.02], [6.0 - 0.02, 4.0]));
        assert!(line_of_sight(&g, [3.0, 3.0], [4.99, 4.99]));
        // Along the obstacle's bottom edge y = 5, and along x = 6.
        assert!(!line_of_sight(&g, [2.0, 5.0], [8.0, 5.0]));
        assert!(!line_of_sight(&g, [6.0, 1.0], [6.0, 9.0]));
        // Parallel to the edge, 0.01 below it.
        assert!(line_of_sight(&g, [2.0, 4.99], [8.0, 4.99]));
        // Straight through.
        assert!(!line_of_sight(&g, [1.5, 5.5], [8.5, 5.5]));
        // Ending on the obstacle's edge.
        assert!(!line_of_sight(&g, [1.5, 5.5], [5.0, 5.5]));
        assert!(line_of_sight(&g, [1.5, 5.5], [4.99, 5.5]));
    }

    #[test]
    fn los_map_boundary_and_bad_input() {
        let g = grid2(10, 10, &[]);
        assert!(line_of_sight(&g, [0.5, 0.5], [9.5, 9.5]));
        assert!(line_of_sight(&g, [0.01, 0.01], [9.99, 9.99]));
        assert!(!line_of_sight(&g, [0.0, 5.0], [5.0, 5.0]));
        assert!(!line_of_sight(&g, [1.0, 10.0], [5.0, 5.0]));
        assert!(!line_of_sight(&g, [-1.0, 5.0], [5.0, 5.0]));
        assert!(!line_of_sight(&g, [1.0, 0.0], [9.0, 0.0]));
        assert!(!line_of_sight(&g, [f64::NAN, 5.0], [5.0, 5.0]));
        assert!(!line_of_sight(&g, [f64::INFINITY, 5.0], [5.0, 5.0]));
        // Degenerate segment = point test.
        assert!(line_of_sight(&g, [5.0, 5.0], [5.0, 5.0]));
    }

    #[test]
    fn los_3d_corner_and_world_coordinates() {
        let mut g = Grid::<3>::empty([6, 6, 6], 0.5, [-1.0, 0.0, 2.0]).unwrap();
        g.set_blocked([3, 3, 3], true);
        let w = |c: [f64; 3]| g.cell_to_world(c);
        // Through the corner (3, 3, 3) of the blocked cube.
        assert!(!line_of_sight(&g, w([2.0, 2.0, 2.0]), w([3.0, 3.0, 3.0])));
        assert!(!line_of_sight(&g, w([2.5, 2.5, 2.5]), w([4.5, 4.5, 4.5])));
        assert!(line_of_sight(&g, w([2.5, 2.5, 2.5]), w([2.99, 2.99, 2.99])));
        // Along an edge of the cube (x = 3, y = 3).
        assert!(!line_of_sight(&g, w([3.0, 3.0, 0.5]), w([3.0, 3.0, 5.5])));
        assert!(line_of_sight(
            &g,
            w([2.99, 2.99, 0.5]),
            w([2.99, 2.99, 5.5])
        ));
    }

    /// Brute force: sample the segment densely against the closed squares.
    fn los_brute(g: &Grid<2>, a: [f64; 2], b: [f64; 2]) -> bool {
        let [w, h] = g.size();
        let n = 4000;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            if p[0] <= 0.0 || p[1] <= 0.0 || p[0] >= w as f64 || p[1] >= h as f64 {
                return false;
            }
            let xs = [p[0].floor() as i64, p[0].ceil() as i64 - 1];
            let ys = [p[1].floor() as i64, p[1].ceil() as i64 - 1];
            for x in xs {
                for y in ys {
                    if g.is_blocked([x, y]) {
                        return false;
                    }
                }
            }
        }
        true
    }

    #[test]
    fn los_matches_sampling_on_random_segments() {
        let g = random_grid2(7, 20, 20, 0.08);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut disagreements = 0;
        for _ in 0..400 {
            let a = [rng.random_range(0.0..20.0), rng.random_range(0.0..20.0)];
            let b = [rng.random_range(0.0..20.0), rng.random_range(0.0..20.0)];
            let exact = line_of_sight(&g, a, b);
            let brute = los_brute(&g, a, b);
            // Sampling can only miss a collision (a grazing one), never
            // invent one.
            if exact && !brute {
                panic!("exact says free, sampling hit something: {a:?} {b:?}");
            }
            if exact != brute {
                disagreements += 1;
            }
        }
        assert!(disagreements <= 4, "{disagreements}");
    }

    #[test]
    fn astar_empty_map_is_octile() {
        let g = grid2(10, 10, &[]);
        let (path, cost) = astar(&g, [0, 0], [9, 9]).unwrap();
        assert!((cost - 9.0 * S2).abs() < 1e-9);
        assert_eq!(path.first(), Some(&[0, 0]));
        assert_eq!(path.last(), Some(&[9, 9]));
        assert_eq!(path.len(), 10);
        let (_, cost) = astar(&g, [0, 0], [9, 3]).unwrap();
        assert!((cost - (6.0 + 3.0 * S2)).abs() < 1e-9);
        assert_eq!(astar(&g, [4, 4], [4, 4]), Some((vec![[4, 4]], 0.0)));
        assert_eq!(astar(&g, [0, 0], [10, 0]), None);
        assert_eq!(astar(&g, [usize::MAX, 0], [1, 0]), None);
    }

    #[test]
    fn astar_no_corner_cutting_and_walls() {
        // Two blocked cells touching diagonally: (1,0) and (0,1) seal (0,0).
        let g = grid2(5, 5, &[(1, 0), (0, 1)]);
        assert_eq!(astar(&g, [0, 0], [4, 4]), None);
        // A wall with a gap: x = 5 blocked except y = 8.
        let wall: Vec<(i64, i64)> = (0..10).filter(|&y| y != 8).map(|y| (5, y)).collect();
        let g = grid2(10, 10, &wall);
        let (path, cost) = astar(&g, [0, 0], [9, 0]).unwrap();
        assert!(path.contains(&[5, 8]));
        // Known optimum: (0,0)→(4,7) diag 4 + straight 3 = 4√2+3... then
        // (4,7)→(5,8)? diagonal into the gap needs (5,7) free: it is not, so
        // (4,8)→(5,8)→(6,8). Octile (0,0)→(4,8) = 4√2 + 4, then 2 straight,
        // then (6,8)→(9,0): octile = 3√2 + 5.
        let want = 4.0 * S2 + 4.0 + 2.0 + 3.0 * S2 + 5.0;
        assert!((cost - want).abs() < 1e-9, "{cost} vs {want}");
        for w in path.windows(2) {
            let a = g.cell_center(w[0]);
            let b = g.cell_center(w[1]);
            assert!(line_of_sight(&g, a, b));
        }
        // Fully closed wall.
        let wall: Vec<(i64, i64)> = (0..10).map(|y| (5, y)).collect();
        let g = grid2(10, 10, &wall);
        assert_eq!(astar(&g, [0, 0], [9, 0]), None);
        assert_eq!(astar(&g, [5, 0], [9, 0]), None);
    }

    #[test]
    fn astar_3d_empty_is_octile() {
        let g = Grid::<3>::empty([8, 8, 8], 1.0, [0.0; 3]).unwrap();
        let (path, cost) = astar(&g, [0, 0, 0], [7, 4, 2]).unwrap();
        let want = 2.0 * 3f64.sqrt() + 2.0 * S2 + 3.0;
        assert!((cost - want).abs() < 1e-9, "{cost} vs {want}");
        assert_eq!(path.len(), 8);
    }

    #[test]
    fn astar_matches_dijkstra_on_random_maps() {
        for seed in 0..5 {
            let g = random_grid2(seed, 30, 30, 0.25);
            let comps = free_components(&g);
            let free: Vec<usize> = (0..g.cell_count())
                .filter(|&i| !g.blocked_cells()[i])
                .collect();
            let s = free[0];
            // Dijkstra from s with the same moves.
            let ms = moves::<2>();
            let mut dist = vec![f64::INFINITY; g.cell_count()];
            let mut done = vec![false; g.cell_count()];
            dist[s] = 0.0;
            let mut nb = vec![false; 9];
            while let Some(u) = (0..g.cell_count())
                .filter(|&i| !done[i] && dist[i].is_finite())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
            {
                done[u] = true;
                let c = g.cell_of_index(u);
                fill_neighbourhood(&g, c, &mut nb);
                for m in &ms {
                    if let Some((v, _)) = apply_move(&g, c, m, &nb) {
                        dist[v] = dist[v].min(dist[u] + m.cost);
                    }
                }
            }
            for &t in free.iter().step_by(7) {
                let r = astar(&g, g.cell_of_index(s), g.cell_of_index(t));
                assert_eq!(r.is_some(), comps[s] == comps[t]);
                assert_eq!(r.is_some(), dist[t].is_finite());
                if let Some((_, c)) = r {
                    assert!((c - dist[t]).abs() < 1e-9, "{c} vs {}", dist[t]);
                }
            }
        }
    }

    #[test]
    fn components_respect_corner_rule() {
        let g = grid2(3, 3, &[(1, 0), (0, 1), (2, 2)]);
        let c = free_components(&g);
        assert_eq!(c[g.index([1, 0]).unwrap()], BLOCKED);
        assert_ne!(c[0], c[g.index([1, 1]).unwrap()]);
        assert_eq!(c[g.index([1, 1]).unwrap()], c[g.index([2, 0]).unwrap()]);
    }

    #[test]
    fn theta_star_empty_map_is_straight() {
        let g = Grid::<2>::empty([50, 30], 0.1, [-2.0, 1.0]).unwrap();
        let a = [-1.93, 1.27];
        let b = [2.71, 3.88];
        let (path, cost) = theta_star(&g, a, b).unwrap();
        assert_eq!(path, vec![a, b]);
        let want = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        assert!((cost - want).abs() < 1e-9);
    }

    #[test]
    fn theta_star_goes_around_a_wall() {
        // Wall: cells x = 10, y = 0..15 (closed squares x ∈ [10, 11],
        // y ∈ [0, 15]); the path must go over the wall's top corners.
        let wall: Vec<(i64, i64)> = (0..15).map(|y| (10, y)).collect();
        let g = grid2(20, 20, &wall);
        let a = [5.0, 5.0];
        let b = [15.0, 5.0];
        let (path, cost) = theta_star(&g, a, b).unwrap();
        assert_eq!(path[0], a);
        assert_eq!(*path.last().unwrap(), b);
        for w in path.windows(2) {
            assert!(line_of_sight(&g, w[0], w[1]), "{w:?}");
        }
        // Lower bound: the taut string around the corners (10,15), (11,15).
        // Via the centres (9.5, 15.5) and (11.5, 15.5) it is 2·√130.5 + 2.
        let lb = 2.0 * (5.0f64.powi(2) + 10.0f64.powi(2)).sqrt() + 1.0;
        let via_centres = 2.0 * 130.5f64.sqrt() + 2.0;
        assert!(cost >= lb - 1e-9, "{cost} < {lb}");
        assert!(cost <= via_centres + 1e-9, "{cost} > {via_centres}");
    }

    #[test]
    fn theta_star_rejects_blocked_and_unsolvable() {
        let wall: Vec<(i64, i64)> = (0..10).map(|y| (5, y)).collect();
        let g = grid2(10, 10, &wall);
        assert_eq!(theta_star(&g, [1.5, 1.5], [8.5, 8.5]), None);
        assert_eq!(theta_star(&g, [5.5, 1.5], [1.5, 1.5]), None);
        assert_eq!(theta_star(&g, [5.0, 1.5], [1.5, 1.5]), None);
        assert_eq!(theta_star(&g, [-1.0, 1.5], [1.5, 1.5]), None);
        assert_eq!(theta_star(&g, [f64::NAN, 1.5], [1.5, 1.5]), None);
    }

    #[test]
    fn theta_star_beats_astar_on_random_maps() {
        for seed in 0..6 {
            let g = random_grid2(100 + seed, 40, 40, 0.2);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut tried = 0;
            while tried < 5 {
                let a = [rng.random_range(0.0..40.0), rng.random_range(0.0..40.0)];
                let b = [rng.random_range(0.0..40.0), rng.random_range(0.0..40.0)];
                let (Some(ca), Some(cb)) = (
                    g.containing_cell(g.world_to_cell(a)),
                    g.containing_cell(g.world_to_cell(b)),
                ) else {
                    continue;
                };
                if !line_of_sight(&g, a, g.cell_center(ca))
                    || !line_of_sight(&g, b, g.cell_center(cb))
                {
                    continue;
                }
                tried += 1;
                let th = theta_star(&g, a, b);
                let ast = astar(&g, ca, cb);
                assert_eq!(th.is_some(), ast.is_some(), "{a:?} {b:?}");
                if let (Some((path, tc)), Some((_, ac))) = (th, ast) {
                    let offs = distance(a, g.cell_center(ca)) + distance(b, g.cell_center(cb));
                    assert!(tc <= ac + offs + 1e-9, "{tc} > {ac} + {offs}");
                    assert_eq!(path[0], a);
                    assert_eq!(*path.last().unwrap(), b);
                    for w in path.windows(2) {
                        assert!(line_of_sight(&g, w[0], w[1]));
                    }
                    let len: f64 = path.windows(2).map(|w| distance(w[0], w[1])).sum();
                    assert!((len - tc).abs() < 1e-9);
                    // Never shorter than the straight line.
                    assert!(tc >= distance(a, b) - 1e-9);
                }
            }
        }
    }
}
