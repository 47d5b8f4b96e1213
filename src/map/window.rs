//! Boxes of cells ([`CellBox`]): a grid cropped to one, and one copied
//! back into a grid, row by row. A session edit re-prepares only the box
//! around what it changed ([`super::inflate::reprepare_within`]), so its
//! cost grows with the edit, not with the map.

use super::{Grid, MapError};

/// The cells `[lo, hi)` on every axis (cell indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellBox<const D: usize> {
    /// First cell on each axis.
    pub lo: [usize; D],
    /// One past the last cell on each axis.
    pub hi: [usize; D],
}

impl<const D: usize> CellBox<D> {
    /// The box `[lo, hi)`.
    pub fn new(lo: [usize; D], hi: [usize; D]) -> Self {
        Self { lo, hi }
    }

    /// Every cell of a grid of `size`.
    pub fn whole(size: [usize; D]) -> Self {
        Self::new([0; D], size)
    }

    /// The cells of the world box `[lo, hi]` of `grid`, and one more on
    /// each side (so a cell whose centre lies on the box's boundary, up to
    /// float noise, is in), clipped to the grid.
    pub fn around_world(grid: &Grid<D>, lo: [f64; D], hi: [f64; D]) -> Self {
        let size = grid.size();
        let (a, b) = (grid.world_to_cell(lo), grid.world_to_cell(hi));
        let clip = |v: f64, n: usize| {
            if v.is_nan() {
                0
            } else {
                v.clamp(0.0, n as f64) as usize
            }
        };
        Self::new(
            std::array::from_fn(|i| clip(a[i].floor() - 1.0, size[i])),
            std::array::from_fn(|i| clip(b[i].ceil() + 1.0, size[i])),
        )
    }

    /// Whether the box holds no cell.
    pub fn is_empty(&self) -> bool {
        (0..D).any(|a| self.lo[a] >= self.hi[a])
    }

    /// Cells in the box.
    pub fn cells(&self) -> usize {
        (0..D)
            .map(|a| self.hi[a].saturating_sub(self.lo[a]))
            .product()
    }

    /// The box grown by `by` cells on every side, clipped to a grid of
    /// `size`.
    pub fn grown(&self, by: usize, size: [usize; D]) -> Self {
        Self::new(
            std::array::from_fn(|a| self.lo[a].saturating_sub(by)),
            std::array::from_fn(|a| self.hi[a].saturating_add(by).min(size[a])),
        )
    }

    /// Calls `f` with the flat index, in a grid of `size`, of the first
    /// cell of each x-row of the box (rows of `hi[0] − lo[0]` cells), in
    /// row-major order. The box must lie inside the grid.
    fn for_each_row(&self, size: [usize; D], mut f: impl FnMut(usize)) {
        if self.is_empty() {
            return;
        }
        let mut c = self.lo;
        loop {
            let mut idx = 0;
            let mut stride = 1;
            for a in 0..D {
                idx += c[a] * stride;
                stride *= size[a];
            }
            f(idx);
            let mut a = 1;
            loop {
                if a == D {
                    return;
                }
                c[a] += 1;
                if c[a] < self.hi[a] {
                    break;
                }
                c[a] = self.lo[a];
                a += 1;
            }
        }
    }
}

impl<const D: usize> Grid<D> {
    /// The cells of `b` (inside the grid) as a grid of their own, placed
    /// where they are in the world, with their costs.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when `b` is empty or not inside the grid.
    pub fn crop(&self, b: &CellBox<D>) -> Result<Grid<D>, MapError> {
        let size = self.size();
        if b.is_empty() || (0..D).any(|a| b.hi[a] > size[a]) {
            return Err(MapError::Invalid(format!(
                "cell box {b:?} is not inside the map of {size:?} cells"
            )));
        }
        let row = b.hi[0] - b.lo[0];
        let mut blocked = Vec::with_capacity(b.cells());
        let mut costs = self.costs().map(|_| Vec::with_capacity(b.cells()));
        b.for_each_row(size, |i| {
            blocked.extend_from_slice(&self.blocked_cells()[i..i + row]);
            if let (Some(out), Some(all)) = (costs.as_mut(), self.costs()) {
                out.extend_from_slice(&all[i..i + row]);
            }
        });
        let res = self.resolution();
        let origin = self.origin();
        let grid = Grid::from_blocked(
            std::array::from_fn(|a| b.hi[a] - b.lo[a]),
            res,
            std::array::from_fn(|a| origin[a] + b.lo[a] as f64 * res),
            blocked,
        )?;
        match costs {
            Some(c) => grid.with_costs(c),
            None => Ok(grid),
        }
    }

    /// Copies the cells (obstacle flags and costs) of box `b` of this grid
    /// from `from`, whose cell `at` is this grid's cell `b.lo`. Both boxes
    /// must lie inside their grids.
    pub fn copy_box_from(&mut self, from: &Grid<D>, at: [usize; D], b: &CellBox<D>) {
        let (size, from_size) = (self.size(), from.size());
        let src = CellBox::new(at, std::array::from_fn(|a| at[a] + b.hi[a] - b.lo[a]));
        debug_assert!((0..D).all(|a| b.hi[a] <= size[a] && src.hi[a] <= from_size[a]));
        let row = b.hi[0].saturating_sub(b.lo[0]);
        // The two boxes have the same shape: their rows pair up in order.
        let mut pairs = Vec::new();
        b.for_each_row(size, |d| pairs.push((d, 0)));
        let mut k = 0;
        src.for_each_row(from_size, |s| {
            pairs[k].1 = s;
            k += 1;
        });
        let blocked = self.blocked_cells_mut();
        for &(d, s) in &pairs {
            blocked[d..d + row].copy_from_slice(&from.blocked_cells()[s..s + row]);
        }
        if self.has_costs() || from.has_costs() {
            let from_costs = from.costs();
            let costs = self.costs_mut();
            for &(d, s) in &pairs {
                match from_costs {
                    Some(c) => costs[d..d + row].copy_from_slice(&c[s..s + row]),
                    None => costs[d..d + row].fill(0),
                }
            }
            self.compact_costs();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbered() -> Grid<3> {
        let blocked = (0..60).map(|i| i % 3 == 0).collect();
        Grid::from_blocked([5, 4, 3], 0.5, [1.0, 2.0, 3.0], blocked)
            .unwrap()
            .with_costs((0..60).map(|i| i as u8).collect())
            .unwrap()
    }

    #[test]
    fn crop_keeps_cells_costs_and_world_placement() {
        let g = numbered();
        let b = CellBox::new([1, 1, 1], [4, 3, 3]);
        let c = g.crop(&b).unwrap();
        assert_eq!(c.size(), [3, 2, 2]);
        assert_eq!(c.origin(), [1.5, 2.5, 3.5]);
        for z in 0..2 {
            for y in 0..2 {
                for x in 0..3 {
                    let (big, small) = ([x + 1, y + 1, z + 1], [x, y, z]);
                    let i = |s: [usize; 3], n: [usize; 3]| s[0] + n[0] * (s[1] + n[1] * s[2]);
                    let (bi, si) = (i(big, [5, 4, 3]), i(small, [3, 2, 2]));
                    assert_eq!(c.blocked_cells()[si], g.blocked_cells()[bi]);
                    assert_eq!(c.cost_at(si), g.cost_at(bi));
                    assert_eq!(c.cell_center(small), g.cell_center(big));
                }
            }
        }
        assert!(g.crop(&CellBox::new([0, 0, 0], [6, 1, 1])).is_err());
        assert!(g.crop(&CellBox::new([2, 0, 0], [2, 1, 1])).is_err());
    }

    #[test]
    fn copy_box_from_writes_that_box_only() {
        let g = numbered();
        let mut blank = Grid::<3>::empty([5, 4, 3], 0.5, [1.0, 2.0, 3.0]).unwrap();
        let b = CellBox::new([1, 0, 2], [3, 4, 3]);
        let part = g.crop(&b).unwrap();
        blank.copy_box_from(&part, [0, 0, 0], &b);
        for i in 0..60 {
            let c = g.cell_of_index(i);
            let inside = (0..3).all(|a| c[a] >= b.lo[a] && c[a] < b.hi[a]);
            let (want_b, want_c) = if inside {
                (g.blocked_cells()[i], g.cost_at(i))
            } else {
                (false, 0)
            };
            assert_eq!(
                (blank.blocked_cells()[i], blank.cost_at(i)),
                (want_b, want_c),
                "{c:?}"
            );
        }
    }

    #[test]
    fn boxes_grow_clip_and_come_from_world_boxes() {
        let b = CellBox::new([1, 2], [3, 4]).grown(2, [4, 10]);
        assert_eq!(b, CellBox::new([0, 0], [4, 6]));
        assert_eq!(b.cells(), 24);
        let g = Grid::<2>::empty([10, 10], 0.5, [0.0, 0.0]).unwrap();
        let w = CellBox::around_world(&g, [1.0, 1.2], [2.0, 9.0]);
        assert_eq!(w, CellBox::new([1, 1], [5, 10]));
        assert!(CellBox::new([3, 0], [3, 5]).is_empty());
    }
}
