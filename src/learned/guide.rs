//! The cost-to-go guide: the geodesic distance to the goal over the model's
//! own (resampled) occupancy grid, given to a guided model as a second
//! encoder channel and used by the learned sampler to pick the node it
//! extends.
//!
//! Why: the encoder's receptive field is about 20 model cells, so a model
//! that sees only occupancy cannot know which gap of a wall, which door of a
//! room or which corridor of a maze leads to the goal; it steers towards the
//! goal in a straight line and loses where the way out leads away from it
//! (issue 12: traps, rooms, mazes). The geodesic field carries that
//! topology, and its local slope is something a small CNN can read. It
//! costs one Dijkstra over the model grid (10 000 cells in 2D) per query,
//! a fraction of one model call.
//!
//! The distance is in model cells over the 3^D − 1 neighbourhood (octile in
//! 2D), with no corner cutting (a diagonal move needs every cell it passes
//! free), from the goal's model cell (seeded even when that cell is
//! blocked: the conservative resampling can close the goal's coarse cell).
//! The channel holds `min(distance / max(model size), GUIDE_CLIP)`; blocked
//! and unreachable cells hold [`GUIDE_CLIP`].
//!
//! Training (`rrtformer datagen`, `guides.npy`) and inference compute it
//! with this one function, so the model sees exactly what it was trained on.

use std::collections::VecDeque;

/// The channel's value on blocked and unreachable cells, and its ceiling
/// (a geodesic of four map widths is far longer than any benchmark's).
pub const GUIDE_CLIP: f32 = 4.0;

/// A cost-to-go field over the model grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Guide {
    size: Vec<usize>,
    values: Vec<f32>,
}

impl Guide {
    /// The field for `occupancy` (row-major, x fastest, 1.0 = blocked, as
    /// [`super::resample_occupancy`] returns it) of `size` cells per axis
    /// (x first), towards the goal at normalised coordinates `goal`.
    ///
    /// # Panics
    /// When `occupancy.len()` is not the product of `size`, or `goal` has
    /// another length than `size` (callers pass the model's own sizes).
    pub fn compute(occupancy: &[f32], size: &[usize], goal: &[f64]) -> Self {
        Self::search(occupancy, size, goal, None)
    }

    /// [`Guide::compute`]'s 2D field searched only as far as a tree: the
    /// search from the goal stops `margin` cells (of distance) after it
    /// settles the first cell `reached` flags (the cells round the tree's
    /// nodes), and every cell farther from the goal holds [`GUIDE_CLIP`],
    /// like an unreachable one. The cells it does hold have exactly
    /// [`Guide::compute`]'s values.
    ///
    /// Why: at the hand-over the sampler needs the field between the
    /// goal and the tree's nodes nearest it — to rank them and to draw
    /// down it — and a tree held up near the goal (a trap around it, the
    /// room with its door) meets the search long before it covers the
    /// map. The whole field, the model's input, comes with the first
    /// reply from the inference thread. Other dimensions get
    /// [`Guide::compute_for_draws`]'s whole field.
    ///
    /// # Panics
    /// As [`Guide::compute`], and when `reached` does not have one flag per
    /// cell.
    pub fn compute_towards(
        occupancy: &[f32],
        size: &[usize],
        goal: &[f64],
        reached: &[bool],
        margin: f64,
    ) -> Self {
        if size.len() != 2 {
            return Self::compute_for_draws(occupancy, size, goal);
        }
        assert_eq!(reached.len(), occupancy.len(), "one flag per cell");
        Self::search(occupancy, size, goal, Some((reached, margin)))
    }

    fn search(
        occupancy: &[f32],
        size: &[usize],
        goal: &[f64],
        stop: Option<(&[bool], f64)>,
    ) -> Self {
        let cells: usize = size.iter().product();
        assert_eq!(occupancy.len(), cells, "occupancy matches the size");
        assert_eq!(goal.len(), size.len(), "goal matches the dimension");
        let dim = size.len();
        let mut strides = [0usize; 3];
        let mut stride = 1usize;
        for a in 0..dim {
            strides[a] = stride;
            stride *= size[a];
        }
        let free: Vec<bool> = occupancy.iter().map(|&v| v < 0.5).collect();
        let source: usize = (0..dim)
            .map(|a| cell_of(goal[a], size[a]) * strides[a])
            .sum();
        let dist = if dim == 2 {
            distances_2d(&free, size[0], size[1], source, stop)
        } else {
            distances_padded(&free, size, source)
        };
        let scale = *size.iter().max().expect("at least one axis") as f64;
        let values = dist
            .iter()
            .enumerate()
            .map(|(i, &d)| {
                if !free[i] && i != source || !d.is_finite() {
                    GUIDE_CLIP
                } else {
                    ((d / scale) as f32).min(GUIDE_CLIP)
                }
            })
            .collect();
        Self {
            size: size.to_vec(),
            values,
        }
    }

    /// A field for draws down it only, never a model's input: in 2D
    /// [`Guide::compute`]'s own; in 3D the geodesic over the six face
    /// neighbours (a breadth-first search, unit steps), because the exact
    /// 26-neighbour field costs about 10 ms at the 3D model's 50³ (more
    /// than `rrt_star` needs for most 3D queries) and this one about
    /// 1–2 ms. Its distances are longer off the axes, but it has the same
    /// blocked and unreachable cells and leads the same way round them,
    /// which is what a draw down it needs.
    pub fn compute_for_draws(occupancy: &[f32], size: &[usize], goal: &[f64]) -> Self {
        if size.len() != 3 {
            return Self::compute(occupancy, size, goal);
        }
        let cells: usize = size.iter().product();
        assert_eq!(occupancy.len(), cells, "occupancy matches the size");
        assert_eq!(goal.len(), 3, "goal matches the dimension");
        let (w, h, d) = (size[0], size[1], size[2]);
        let (pw, ph) = (w + 2, h + 2);
        let pad = |x: usize, y: usize, z: usize| ((z + 1) * ph + y + 1) * pw + x + 1;
        let mut pfree = vec![false; pw * ph * (d + 2)];
        for z in 0..d {
            for y in 0..h {
                for x in 0..w {
                    pfree[pad(x, y, z)] = occupancy[(z * h + y) * w + x] < 0.5;
                }
            }
        }
        let goal_cell = [0, 1, 2].map(|a| cell_of(goal[a], size[a]));
        let source = pad(goal_cell[0], goal_cell[1], goal_cell[2]);
        let mut dist = vec![u32::MAX; pfree.len()];
        dist[source] = 0;
        let mut queue = Vec::with_capacity(cells);
        queue.push(source as u32);
        let steps = [1isize, -1, pw as isize, -(pw as isize), (pw * ph) as isize];
        let steps = [steps[0], steps[1], steps[2], steps[3], steps[4], -steps[4]];
        let mut head = 0;
        while head < queue.len() {
            let i = queue[head] as usize;
            head += 1;
            let nd = dist[i] + 1;
            for s in steps {
                let j = (i as isize + s) as usize;
                if pfree[j] && dist[j] == u32::MAX {
                    dist[j] = nd;
                    queue.push(j as u32);
                }
            }
        }
        let scale = w.max(h).max(d) as f64;
        let mut values = Vec::with_capacity(cells);
        for z in 0..d {
            for y in 0..h {
                for x in 0..w {
                    let v = dist[pad(x, y, z)];
                    values.push(if v == u32::MAX {
                        GUIDE_CLIP
                    } else {
                        ((f64::from(v) / scale) as f32).min(GUIDE_CLIP)
                    });
                }
            }
        }
        Self {
            size: size.to_vec(),
            values,
        }
    }
}

/// The smallest of the queues' fronts (see [`distances_padded`]).
fn smallest_front(queues: &[VecDeque<(f64, u32)>]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (q, queue) in queues.iter().enumerate() {
        if let Some(&(d, _)) = queue.front() {
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((q, d));
            }
        }
    }
    best.map(|(q, _)| q)
}

/// Geodesic distances (cells) from `source` over the free cells, any
/// dimension ≤ 3, with a bounds check per move: the reference the fast
/// paths ([`distances_padded`], [`distances_2d`]) are tested against.
#[cfg(test)]
fn distances(
    free: &[bool],
    size: &[usize],
    strides: &[usize; 3],
    sizes: &[i64; 3],
    source: usize,
) -> Vec<f64> {
    let dim = size.len();
    let moves = moves(dim, strides);
    let mut dist = vec![f64::INFINITY; free.len()];
    dist[source] = 0.0;
    // Dijkstra with one FIFO queue per edge length (1, √2, √3): pops
    // come in non-decreasing distance, so each queue, fed with a
    // constant length, stays sorted, and the smallest front is the
    // heap's minimum. Same distances as a binary heap (each is the
    // minimum over the same relaxations), in linear time: a heap made
    // this 4 ms on 100 × 100.
    let mut queues: Vec<VecDeque<(f64, u32)>> = vec![VecDeque::new(); dim];
    queues[0].push_back((0.0, source as u32));
    while let Some(q) = smallest_front(&queues) {
        let (d, i) = queues[q].pop_front().expect("the queue is not empty");
        let i = i as usize;
        if d > dist[i] {
            continue;
        }
        let mut coord = [0i64; 3];
        let mut rest = i;
        for a in 0..dim {
            coord[a] = (rest % size[a]) as i64;
            rest /= size[a];
        }
        for m in &moves {
            if (0..dim).any(|a| {
                let c = coord[a] + m.delta[a];
                c < 0 || c >= sizes[a]
            }) {
                continue;
            }
            let j = (i as isize + m.offset) as usize;
            // No corner cutting: every cell the move's box touches.
            if !free[j] || m.corners.iter().any(|&c| !free[(i as isize + c) as usize]) {
                continue;
            }
            let nd = d + m.length;
            if nd < dist[j] {
                dist[j] = nd;
                queues[m.class].push_back((nd, j as u32));
            }
        }
    }
    dist
}

/// Geodesic distances (cells) from `source` over the free cells, any
/// dimension ≤ 3, on a copy of the grid with a blocked border, so no move
/// needs a bounds check (3D: 26 moves per cell, 125 000 cells at 50³).
/// Dijkstra with one FIFO queue per edge length (1, √2, √3): pops come in
/// non-decreasing distance, so each queue, fed with a constant length,
/// stays sorted, and the smallest front is the heap's minimum — linear
/// time (a binary heap made this 4 ms on 100 × 100). The tests check it
/// against the bounds-checked reference, bit for bit.
fn distances_padded(free: &[bool], size: &[usize], source: usize) -> Vec<f64> {
    let dim = size.len();
    let padded: Vec<usize> = size.iter().map(|n| n + 2).collect();
    let mut strides = [0usize; 3];
    let mut stride = 1usize;
    for a in 0..dim {
        strides[a] = stride;
        stride *= padded[a];
    }
    let pad = |i: usize| {
        let (mut rest, mut j) = (i, 0usize);
        for a in 0..dim {
            j += (rest % size[a] + 1) * strides[a];
            rest /= size[a];
        }
        j
    };
    let mut pfree = vec![false; stride];
    for (i, &f) in free.iter().enumerate() {
        pfree[pad(i)] = f;
    }
    let moves = moves(dim, &strides);
    let mut dist = vec![f64::INFINITY; stride];
    let ps = pad(source);
    dist[ps] = 0.0;
    let mut queues: Vec<VecDeque<(f64, u32)>> = vec![VecDeque::new(); dim];
    queues[0].push_back((0.0, ps as u32));
    while let Some(q) = smallest_front(&queues) {
        let (d, i) = queues[q].pop_front().expect("the queue is not empty");
        let i = i as usize;
        if d > dist[i] {
            continue;
        }
        for m in &moves {
            let j = (i as isize + m.offset) as usize;
            let nd = d + m.length;
            if !pfree[j] || nd >= dist[j] {
                continue;
            }
            if m.corners.iter().any(|&c| !pfree[(i as isize + c) as usize]) {
                continue;
            }
            dist[j] = nd;
            queues[m.class].push_back((nd, j as u32));
        }
    }
    (0..free.len()).map(|i| dist[pad(i)]).collect()
}

/// [`distances_padded`] for 2D, on a copy of the grid with a blocked border (no
/// bounds checks) and the eight moves unrolled: the same relaxations, so
/// the same distances, bit for bit.
///
/// With `stop = Some((reached, margin))` the search ends once it pops a
/// distance `margin` beyond the first cell `reached` flags, and cells
/// farther than that are infinite: pops come in non-decreasing distance,
/// so every cell up to that distance is settled, with its exact value.
fn distances_2d(
    free: &[bool],
    w: usize,
    h: usize,
    source: usize,
    stop: Option<(&[bool], f64)>,
) -> Vec<f64> {
    let pw = w + 2;
    let mut pfree = vec![false; pw * (h + 2)];
    for y in 0..h {
        pfree[(y + 1) * pw + 1..][..w].copy_from_slice(&free[y * w..][..w]);
    }
    let mut dist = vec![f64::INFINITY; pfree.len()];
    let ps = (source / w + 1) * pw + source % w + 1;
    dist[ps] = 0.0;
    let row = pw as isize;
    let straight = [1isize, -1, row, -row];
    // A diagonal and the two straight moves it passes between.
    let diagonal = [
        (1 + row, 1, row),
        (1 - row, 1, -row),
        (row - 1, -1, row),
        (-1 - row, -1, -row),
    ];
    // The two FIFO queues (one per move length, see `distances_padded`)
    // as plain buffers read from a head index: nothing is ever removed, so
    // `VecDeque`'s ring arithmetic bought nothing.
    let mut queues: [Vec<(f64, u32)>; 2] =
        [Vec::with_capacity(w * h), Vec::with_capacity(w * h / 2)];
    let mut heads = [0usize; 2];
    queues[0].push((0.0, ps as u32));
    let mut limit = f64::INFINITY;
    loop {
        // The smaller front (the straight queue's on a tie).
        let q = match (queues[0].get(heads[0]), queues[1].get(heads[1])) {
            (Some(a), Some(b)) => usize::from(b.0 < a.0),
            (Some(_), None) => 0,
            (None, Some(_)) => 1,
            (None, None) => break,
        };
        let (d, i) = queues[q][heads[q]];
        heads[q] += 1;
        let i = i as usize;
        if d > dist[i] {
            continue;
        }
        if d > limit {
            break;
        }
        if let Some((reached, margin)) = stop {
            if limit.is_infinite() && reached[(i / pw - 1) * w + i % pw - 1] {
                limit = d + margin;
            }
        }
        let at = |o: isize| (i as isize + o) as usize;
        let nd = d + 1.0;
        for o in straight {
            let j = at(o);
            // `&`, not `&&`: one branch per move instead of up to four;
            // along the wavefront each is a coin toss, and mispredicting
            // them was the search's main cost.
            if pfree[j] & (nd < dist[j]) {
                dist[j] = nd;
                queues[0].push((nd, j as u32));
            }
        }
        let nd = d + std::f64::consts::SQRT_2;
        for (o, a, b) in diagonal {
            let j = at(o);
            if pfree[j] & pfree[at(a)] & pfree[at(b)] & (nd < dist[j]) {
                dist[j] = nd;
                queues[1].push((nd, j as u32));
            }
        }
    }
    // Row by row, without an index division per cell.
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        out.extend_from_slice(&dist[(y + 1) * pw + 1..][..w]);
    }
    if limit.is_finite() {
        // Cells queued but not settled when the search stopped.
        for d in &mut out {
            if *d > limit {
                *d = f64::INFINITY;
            }
        }
    }
    out
}

impl Guide {
    /// The channel values, row-major, x fastest.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The row-major index of the cell holding normalised coordinates `u`.
    pub fn cell_index(&self, u: &[f64]) -> usize {
        cell_index(u, &self.size)
    }

    /// The field at normalised coordinates `u` (its cell's value; for a
    /// blocked or unreachable cell, the best free neighbour's plus one
    /// cell, so a node in a cell the resampling closed still ranks by the
    /// way on from it).
    pub fn at(&self, u: &[f64]) -> f32 {
        let dim = self.size.len();
        let mut coord = [0i64; 3];
        for a in 0..dim {
            coord[a] = cell_of(u[a], self.size[a]) as i64;
        }
        let v = self.values[self.cell_index(u)];
        if v < GUIDE_CLIP {
            return v;
        }
        let step = 1.0 / *self.size.iter().max().expect("an axis") as f32;
        let mut best = GUIDE_CLIP;
        for (delta, _) in neighbour_offsets(dim) {
            let mut j = 0usize;
            let mut stride = 1usize;
            let mut inside = true;
            for a in 0..dim {
                let c = coord[a] + delta[a];
                inside &= c >= 0 && c < self.size[a] as i64;
                j += c.max(0) as usize * stride;
                stride *= self.size[a];
            }
            if inside {
                best = best.min(self.values[j] + step);
            }
        }
        best.min(GUIDE_CLIP)
    }

    /// The cell reached from normalised `u` by walking at most `cells`
    /// cells down the field (each move to the lowest neighbour, a diagonal
    /// only between two free cells, as the field itself was computed), as
    /// its row-major coordinates. From a blocked or unreachable cell the
    /// first move is to its best neighbour that has a way on (the
    /// neighbour [`Guide::at`] reads); `None` when there is none (or
    /// `cells` is 0 there), so the field says nothing about the way on.
    pub fn descend(&self, u: &[f64], cells: usize) -> Option<[usize; 3]> {
        let dim = self.size.len();
        let mut coord = [0i64; 3];
        for a in 0..dim {
            coord[a] = cell_of(u[a], self.size[a]) as i64;
        }
        let index = |c: &[i64; 3]| -> Option<usize> {
            let mut j = 0usize;
            let mut stride = 1usize;
            for a in 0..dim {
                if c[a] < 0 || c[a] >= self.size[a] as i64 {
                    return None;
                }
                j += c[a] as usize * stride;
                stride *= self.size[a];
            }
            Some(j)
        };
        let free = |c: &[i64; 3]| index(c).is_some_and(|j| self.values[j] < GUIDE_CLIP);
        let offsets = neighbour_offsets(dim);
        // The in-range neighbours of a cell: (cell, move, flat index).
        let index_of = &index;
        let neighbours = |c: [i64; 3]| {
            offsets.iter().filter_map(move |(delta, _)| {
                let mut next = c;
                for a in 0..dim {
                    next[a] += delta[a];
                }
                index_of(&next).map(|j| (next, *delta, j))
            })
        };
        let mut here = self.values[index(&coord)?];
        let mut moves = cells;
        if here >= GUIDE_CLIP {
            // A blocked or unreachable cell: the first move is to its best
            // neighbour on the field, as `at` ranks it. Tree nodes are free
            // on the real map but often sit in cells the conservative
            // resampling closed (next to a wall, which is where the node
            // nearest the goal usually is), and a draw from there would
            // otherwise get no way on at all.
            let mut best: Option<([i64; 3], f32)> = None;
            for (next, _, j) in neighbours(coord) {
                let v = self.values[j];
                if v < GUIDE_CLIP && best.is_none_or(|(_, b)| v < b) {
                    best = Some((next, v));
                }
            }
            let (next, v) = best?;
            if moves == 0 {
                return None;
            }
            coord = next;
            here = v;
            moves -= 1;
        }
        for _ in 0..moves {
            let mut best: Option<([i64; 3], f32)> = None;
            for (next, delta, j) in neighbours(coord) {
                let v = self.values[j];
                if v >= here || best.is_some_and(|(_, b)| v >= b) {
                    continue;
                }
                // No corner cutting: every axis-aligned part of the move
                // must be free too.
                let axes: Vec<usize> = (0..dim).filter(|&a| delta[a] != 0).collect();
                let corners_free = (1..(1usize << axes.len()) - 1).all(|mask| {
                    let mut part = coord;
                    for (k, &a) in axes.iter().enumerate() {
                        if mask >> k & 1 == 1 {
                            part[a] += delta[a];
                        }
                    }
                    free(&part)
                });
                if corners_free {
                    best = Some((next, v));
                }
            }
            let Some((next, v)) = best else { break };
            coord = next;
            here = v;
        }
        let mut out = [0usize; 3];
        for a in 0..dim {
            out[a] = coord[a] as usize;
        }
        Some(out)
    }

    /// Cells per axis (x first).
    pub fn size(&self) -> &[usize] {
        &self.size
    }
}

/// The row-major index of the cell holding normalised `u` on a grid of
/// `size` cells per axis (x first); the goal's cell of a guide.
pub(crate) fn cell_index(u: &[f64], size: &[usize]) -> usize {
    let mut idx = 0usize;
    let mut stride = 1usize;
    for (a, &n) in size.iter().enumerate() {
        idx += cell_of(u[a], n) * stride;
        stride *= n;
    }
    idx
}

/// The cell of a normalised coordinate along an axis of `n` cells.
pub(crate) fn cell_of(u: f64, n: usize) -> usize {
    ((u * n as f64).floor().max(0.0) as usize).min(n - 1)
}

/// One move of the 3^D − 1 neighbourhood.
struct Move {
    /// The move per axis (the bounds-checked reference needs it; the
    /// padded paths never leave the border).
    #[cfg(test)]
    delta: [i64; 3],
    /// The row-major index offset of the move.
    offset: isize,
    /// The index offsets of the cells between (a diagonal move's box
    /// without its two ends), which must be free.
    corners: Vec<isize>,
    length: f64,
    /// Non-zero components − 1: the queue of this length.
    class: usize,
}

/// Every move of the 3^D − 1 neighbourhood on a grid of `strides`.
fn moves(dim: usize, strides: &[usize; 3]) -> Vec<Move> {
    let lin =
        |d: &[i64; 3]| -> isize { (0..dim).map(|a| d[a] as isize * strides[a] as isize).sum() };
    neighbour_offsets(dim)
        .into_iter()
        .map(|(delta, length)| {
            let axes: Vec<usize> = (0..dim).filter(|&a| delta[a] != 0).collect();
            let corners = (1..(1usize << axes.len()) - 1)
                .map(|mask| {
                    let mut part = [0i64; 3];
                    for (k, &a) in axes.iter().enumerate() {
                        if mask >> k & 1 == 1 {
                            part[a] = delta[a];
                        }
                    }
                    lin(&part)
                })
                .collect();
            Move {
                #[cfg(test)]
                delta,
                offset: lin(&delta),
                corners,
                length,
                class: axes.len() - 1,
            }
        })
        .collect()
}

/// Every offset of the 3^D − 1 neighbourhood (D ≤ 3) with its length.
fn neighbour_offsets(dim: usize) -> Vec<([i64; 3], f64)> {
    let mut out = Vec::new();
    let total = 3usize.pow(dim as u32);
    for n in 0..total {
        let mut delta = [0i64; 3];
        let mut rest = n;
        for d in delta.iter_mut().take(dim) {
            *d = (rest % 3) as i64 - 1;
            rest /= 3;
        }
        if delta.iter().all(|&v| v == 0) {
            continue;
        }
        let len = (delta.iter().map(|&v| (v * v) as f64).sum::<f64>()).sqrt();
        out.push((delta, len));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(w: usize, h: usize, blocked: &[(usize, usize)]) -> Vec<f32> {
        let mut occ = vec![0.0; w * h];
        for &(x, y) in blocked {
            occ[y * w + x] = 1.0;
        }
        occ
    }

    #[test]
    fn the_field_towards_a_tree_stops_past_it_with_the_whole_fields_values() {
        // 40 × 40, a U-shaped trap round the goal at (20, 20), open to the
        // top; the tree's nearest cell is just outside the opening.
        let mut blocked = Vec::new();
        for i in 14..27 {
            blocked.extend([(14, i), (26, i), (i, 14)]);
        }
        let occ = grid(40, 40, &blocked);
        let (size, goal) = ([40usize, 40], [20.5 / 40.0, 20.5 / 40.0]);
        let whole = Guide::compute(&occ, &size, &goal);
        let mut reached = vec![false; 1600];
        reached[30 * 40 + 20] = true; // cell (20, 30), above the opening
        let part = Guide::compute_towards(&occ, &size, &goal, &reached, 4.0);
        let limit = whole.values()[30 * 40 + 20] + 4.0 / 40.0;
        let (mut held, mut cut) = (0, 0);
        for (i, (&p, &w)) in part.values().iter().zip(whole.values()).enumerate() {
            if p < GUIDE_CLIP {
                assert_eq!(p, w, "cell {i} holds the whole field's value");
                held += 1;
            } else if w < GUIDE_CLIP {
                assert!(
                    w > limit - 1e-6,
                    "cell {i} ({w}) is past the stop ({limit})"
                );
                cut += 1;
            }
        }
        assert!(
            part.values()[30 * 40 + 20] < GUIDE_CLIP,
            "the tree's cell is reached"
        );
        assert!(held > 100 && cut > 500, "held {held}, cut {cut}");
        // The walk down from the tree's cell gets into the trap as on the
        // whole field.
        let from = [20.5 / 40.0, 30.5 / 40.0];
        assert_eq!(part.descend(&from, 4), whole.descend(&from, 4));
        // No flagged cell: the whole field.
        let none = Guide::compute_towards(&occ, &size, &goal, &[false; 1600], 4.0);
        assert_eq!(none, whole);
    }

    #[test]
    fn an_open_map_gives_the_octile_distance() {
        let g = Guide::compute(&grid(10, 10, &[]), &[10, 10], &[0.05, 0.05]);
        // From cell (0, 0) to (3, 7): 3 diagonal + 4 straight moves.
        let expected = (3.0 * 2f64.sqrt() + 4.0) / 10.0;
        assert!((g.values()[7 * 10 + 3] as f64 - expected).abs() < 1e-6);
        assert_eq!(g.values()[0], 0.0);
    }

    #[test]
    fn a_wall_is_walked_around_and_blocked_cells_hold_the_clip() {
        // A wall at x = 5 from y = 0 to y = 8; the way from (0, 0) to
        // (9, 0) goes up past y = 8 and back down.
        let wall: Vec<(usize, usize)> = (0..9).map(|y| (5, y)).collect();
        let g = Guide::compute(&grid(10, 10, &wall), &[10, 10], &[0.95, 0.05]);
        let straight = 9.0 / 10.0;
        assert!(g.values()[0] as f64 > straight + 1.0);
        assert_eq!(g.values()[5], GUIDE_CLIP);
        // `at` on a blocked cell ranks by its best free neighbour.
        assert!(g.at(&[0.55, 0.05]) < GUIDE_CLIP);
    }

    #[test]
    fn no_corner_cutting_and_unreachable_cells_hold_the_clip() {
        // (1, 1) is enclosed diagonally by (0,1),(1,0) and (2,1),(1,2) walls.
        let ring = [(0, 1), (1, 0), (2, 1), (1, 2)];
        let g = Guide::compute(&grid(4, 4, &ring), &[4, 4], &[0.9, 0.9]);
        assert_eq!(g.values()[4 + 1], GUIDE_CLIP);
        assert!(g.values()[3 * 4 + 3] < 0.01);
    }

    #[test]
    fn the_2d_fast_path_equals_the_general_one_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            let (w, h) = (rng.random_range(1..40usize), rng.random_range(1..40usize));
            let free: Vec<bool> = (0..w * h).map(|_| rng.random::<f64>() > 0.3).collect();
            let source = rng.random_range(0..w * h);
            let general = distances(&free, &[w, h], &[1, w, 0], &[w as i64, h as i64, 1], source);
            let fast = distances_2d(&free, w, h, source, None);
            let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&general), bits(&fast), "{w}x{h} from {source}");
        }
    }

    #[test]
    fn descending_walks_around_a_wall_towards_the_goal() {
        // A wall at x = 5 from y = 0 to 7: the way from the left half to a
        // goal at the bottom right goes over its top.
        let blocked: Vec<(usize, usize)> = (0..8).map(|y| (5, y)).collect();
        let occ = grid(10, 10, &blocked);
        let g = Guide::compute(&occ, &[10, 10], &[0.95, 0.05]);
        let at = |c: [usize; 3]| [(c[0] as f64 + 0.5) / 10.0, (c[1] as f64 + 0.5) / 10.0];
        let from = [0.35, 0.15]; // cell (3, 1), left of the wall
        let one = g.descend(&from, 1).expect("a way on");
        assert!(g.at(&at(one)) < g.at(&from), "one cell downhill");
        // Three cells up along the wall, not through it.
        let three = g.descend(&from, 3).expect("a way on");
        assert!(three[0] <= 4 && three[1] >= 3, "{three:?}");
        // Far enough, it reaches the goal's cell and stops there.
        assert_eq!(g.descend(&from, 100), Some([9, 0, 0]));
    }

    #[test]
    fn descending_from_a_closed_cell_steps_to_its_best_neighbour_first() {
        // The wall at x = 5 again, goal at the bottom right: from inside the
        // wall at (5, 1), the first move is to the neighbour `at` reads
        // (on the goal's side), then on down the field.
        let blocked: Vec<(usize, usize)> = (0..8).map(|y| (5, y)).collect();
        let g = Guide::compute(&grid(10, 10, &blocked), &[10, 10], &[0.95, 0.05]);
        let inside = [0.55, 0.15];
        let first = g.descend(&inside, 1).expect("a way on");
        assert_eq!(first[0], 6, "to the goal's side of the wall: {first:?}");
        let at = |c: [usize; 3]| [(c[0] as f64 + 0.5) / 10.0, (c[1] as f64 + 0.5) / 10.0];
        let step = 0.1; // one cell, normalised by the longest axis
        assert!((g.at(&inside) - (g.at(&at(first)) + step)).abs() < 1e-6);
        assert_eq!(g.descend(&inside, 100), Some([9, 0, 0]));
        // Zero moves: no cell of its own to stay in.
        assert_eq!(g.descend(&inside, 0), None);
        // Deep inside a block whose every neighbour is blocked: no way on.
        let mut thick = Vec::new();
        for x in 3..8 {
            for y in 3..8 {
                thick.push((x, y));
            }
        }
        let g = Guide::compute(&grid(10, 10, &thick), &[10, 10], &[0.95, 0.05]);
        assert_eq!(g.descend(&[0.55, 0.55], 3), None);
        assert!(
            g.descend(&[0.35, 0.35], 3).is_some(),
            "an edge cell steps out"
        );
    }

    #[test]
    fn descending_never_cuts_a_corner() {
        // Two blocked cells touching at a corner: (4, 4) and (5, 5). The
        // diagonal (4, 5) -> (5, 4) would pass between them.
        let occ = grid(10, 10, &[(4, 4), (5, 5)]);
        let g = Guide::compute(&occ, &[10, 10], &[0.55, 0.45]);
        let next = g.descend(&[0.45, 0.55], 1).expect("a way on");
        assert_ne!(next, [5, 4, 0], "cut the corner");
    }

    #[test]
    fn the_padded_3d_path_equals_the_general_one_bit_for_bit() {
        let size = [9usize, 7, 5];
        let occ: Vec<f32> = (0..size.iter().product::<usize>())
            .map(|i| if (i * 7919) % 5 == 0 { 1.0 } else { 0.0 })
            .collect();
        let free: Vec<bool> = occ.iter().map(|&v| v < 0.5).collect();
        let (strides, sizes) = ([1, 9, 63], [9i64, 7, 5]);
        let source = 4 + 3 * 9 + 2 * 63;
        let general = distances(&free, &size, &strides, &sizes, source);
        let padded = distances_padded(&free, &size, source);
        assert_eq!(general.len(), padded.len());
        for (a, b) in general.iter().zip(&padded) {
            assert!(a.to_bits() == b.to_bits(), "{a} against {b}");
        }
        assert!(general.iter().filter(|d| d.is_finite()).count() > 100);
    }

    #[test]
    fn the_3d_field_for_draws_has_the_same_way_round_a_wall() {
        // 8³ with a wall at x = 4 except a hole at (4, 6, 6): both fields
        // are finite exactly on the same cells, and descending either from
        // behind the wall heads for the hole.
        let n = 8;
        let mut occ = vec![0.0f32; n * n * n];
        for z in 0..n {
            for y in 0..n {
                if (y, z) != (6, 6) {
                    occ[(z * n + y) * n + 4] = 1.0;
                }
            }
        }
        let size = [n, n, n];
        let goal = [0.9, 0.1, 0.1];
        let exact = Guide::compute(&occ, &size, &goal);
        let fast = Guide::compute_for_draws(&occ, &size, &goal);
        for (a, b) in exact.values().iter().zip(fast.values()) {
            assert_eq!(*a < GUIDE_CLIP, *b < GUIDE_CLIP);
            assert!(b >= a, "a longer metric never shortens a way");
        }
        let from = [0.1, 0.1, 0.1];
        for g in [&exact, &fast] {
            let c = g.descend(&from, 3).expect("a way on");
            assert!(c[1] >= 2 && c[2] >= 2, "towards the hole: {c:?}");
        }
    }

    #[test]
    fn three_dimensions_use_the_26_neighbourhood() {
        let occ = vec![0.0; 5 * 5 * 5];
        let g = Guide::compute(&occ, &[5, 5, 5], &[0.1, 0.1, 0.1]);
        let far = 4 * 25 + 4 * 5 + 4;
        assert!((g.values()[far] as f64 - 4.0 * 3f64.sqrt() / 5.0).abs() < 1e-6);
    }
}
