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

use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
        let cells: usize = size.iter().product();
        assert_eq!(occupancy.len(), cells, "occupancy matches the size");
        assert_eq!(goal.len(), size.len(), "goal matches the dimension");
        let dim = size.len();
        let mut strides = vec![1usize; dim];
        for a in 1..dim {
            strides[a] = strides[a - 1] * size[a - 1];
        }
        let free = |i: usize| occupancy[i] < 0.5;
        let offsets = neighbour_offsets(dim);
        let mut dist = vec![f64::INFINITY; cells];
        let source: usize = (0..dim)
            .map(|a| cell_of(goal[a], size[a]) * strides[a])
            .sum();
        dist[source] = 0.0;
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((Ord64(0.0), source)));
        let mut coord = vec![0usize; dim];
        while let Some(Reverse((Ord64(d), i))) = heap.pop() {
            if d > dist[i] {
                continue;
            }
            let mut rest = i;
            for a in 0..dim {
                coord[a] = rest % size[a];
                rest /= size[a];
            }
            'next: for (delta, len) in &offsets {
                let mut j = 0usize;
                for a in 0..dim {
                    let c = coord[a] as i64 + delta[a];
                    if c < 0 || c >= size[a] as i64 {
                        continue 'next;
                    }
                    j += c as usize * strides[a];
                }
                if !free(j) {
                    continue;
                }
                // No corner cutting: every cell the move's box touches.
                if delta.iter().filter(|&&v| v != 0).count() > 1 {
                    for mask in 1..(1usize << dim) - 1 {
                        let mut k = 0usize;
                        for a in 0..dim {
                            let step = if mask >> a & 1 == 1 { delta[a] } else { 0 };
                            k += ((coord[a] as i64 + step) as usize) * strides[a];
                        }
                        if !free(k) {
                            continue 'next;
                        }
                    }
                }
                let nd = d + len;
                if nd < dist[j] {
                    dist[j] = nd;
                    heap.push(Reverse((Ord64(nd), j)));
                }
            }
        }
        let scale = *size.iter().max().expect("at least one axis") as f64;
        let values = dist
            .iter()
            .enumerate()
            .map(|(i, &d)| {
                if !free(i) && i != source || !d.is_finite() {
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

    /// The channel values, row-major, x fastest.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The row-major index of the cell holding normalised coordinates `u`.
    pub fn cell_index(&self, u: &[f64]) -> usize {
        let mut idx = 0usize;
        let mut stride = 1usize;
        for (a, &n) in self.size.iter().enumerate() {
            idx += cell_of(u[a], n) * stride;
            stride *= n;
        }
        idx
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
}

/// The cell of a normalised coordinate along an axis of `n` cells.
fn cell_of(u: f64, n: usize) -> usize {
    ((u * n as f64).floor().max(0.0) as usize).min(n - 1)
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

/// A total order on the (finite, non-negative) distances of the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ord64(f64);

impl Eq for Ord64 {}

impl PartialOrd for Ord64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ord64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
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
    fn three_dimensions_use_the_26_neighbourhood() {
        let occ = vec![0.0; 5 * 5 * 5];
        let g = Guide::compute(&occ, &[5, 5, 5], &[0.1, 0.1, 0.1]);
        let far = 4 * 25 + 4 * 5 + 4;
        assert!((g.values()[far] as f64 - 4.0 * 3f64.sqrt() / 5.0).abs() < 1e-6);
    }
}
