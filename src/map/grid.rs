//! The occupancy grid every map format is converted to.
//!
//! A [`Grid<D>`] is a `D`-dimensional array of blocked/free cells placed in the
//! world, with an optional traversal cost per cell (Nav2's 0–252 scale, see
//! [`MAX_CELL_COST`]): cell `c` covers `[origin + c·res, origin + (c+1)·res)` on each axis,
//! indexed row-major with x fastest (`x + w·y (+ w·h·z)`), exactly like ROS
//! `nav_msgs/OccupancyGrid`. Planning semantics (closed cells, outside is never
//! free) live in the planner's collision checker and in the independent
//! validator; this type only stores cells and converts coordinates.

use std::sync::{Arc, OnceLock};

use super::MapError;

/// A validated occupancy grid of dimension `D` (2 or 3).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid<const D: usize> {
    size: [usize; D],
    resolution: f64,
    origin: [f64; D],
    /// `true` = obstacle. One entry per cell, row-major, x fastest.
    blocked: Vec<bool>,
    /// Traversal cost of each cell, 0–[`MAX_CELL_COST`], same order; `None`
    /// when every cell costs 0 (pure occupancy), which costs no memory.
    costs: Option<Vec<u8>>,
    /// Facts computed from `blocked` on first use, reset by every mutable
    /// access to it: a grid many plans share (a stored map) computes them
    /// once.
    derived: Derived<D>,
}

/// See [`Grid::blocked_count`], [`Grid::free_world_bounds`],
/// [`Grid::components`] and [`Grid::coarse_blocked`].
#[derive(Clone, Debug, Default)]
struct Derived<const D: usize> {
    blocked_count: OnceLock<usize>,
    free_bounds: OnceLock<Option<([f64; D], [f64; D])>>,
    components: OnceLock<Arc<Vec<u32>>>,
    /// The first size asked of [`Grid::coarse_blocked`] (a process serves
    /// one model per dimension) and its flags.
    coarse: OnceLock<(Vec<usize>, Arc<[bool]>)>,
}

/// Caches are not part of a grid's value.
impl<const D: usize> PartialEq for Derived<D> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The highest traversal cost of a free cell: Nav2's costmap scale, where
/// 253 (inscribed) and 254 (lethal) are obstacles. A cell's cost as a
/// fraction of the worst free cell is `cost / MAX_CELL_COST`
/// ([`cost_fraction`]).
pub const MAX_CELL_COST: u8 = 252;

/// A cell cost as a fraction in `[0, 1]` of [`MAX_CELL_COST`].
#[inline]
pub fn cost_fraction(cost: u8) -> f64 {
    f64::from(cost.min(MAX_CELL_COST)) / f64::from(MAX_CELL_COST)
}

impl<const D: usize> Grid<D> {
    /// Builds a grid from per-cell obstacle flags.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when a size is zero, the resolution is not a
    /// positive finite number, the origin is not finite, or `blocked.len()`
    /// differs from the product of `size`.
    pub fn from_blocked(
        size: [usize; D],
        resolution: f64,
        origin: [f64; D],
        blocked: Vec<bool>,
    ) -> Result<Self, MapError> {
        if size.contains(&0) {
            return Err(MapError::Invalid(format!(
                "map size must be positive on every axis, got {size:?}"
            )));
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::Invalid(format!(
                "resolution must be a positive finite number, got {resolution}"
            )));
        }
        if origin.iter().any(|o| !o.is_finite()) {
            return Err(MapError::Invalid(format!(
                "origin must be finite, got {origin:?}"
            )));
        }
        let cells = size
            .iter()
            .try_fold(1usize, |acc, &s| acc.checked_mul(s))
            .ok_or_else(|| MapError::Invalid("map cell count overflows".into()))?;
        if blocked.len() != cells {
            return Err(MapError::Invalid(format!(
                "map has {} cells but size {size:?} needs {cells}",
                blocked.len()
            )));
        }
        Ok(Self {
            size,
            resolution,
            origin,
            blocked,
            costs: None,
            derived: Derived::default(),
        })
    }

    /// The same grid with per-cell traversal costs (row-major, x fastest;
    /// values above [`MAX_CELL_COST`] are clamped to it). All-zero costs
    /// are stored as none.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when `costs.len()` differs from the cell count.
    pub fn with_costs(mut self, mut costs: Vec<u8>) -> Result<Self, MapError> {
        if costs.len() != self.blocked.len() {
            return Err(MapError::Invalid(format!(
                "map has {} cells but {} costs",
                self.blocked.len(),
                costs.len()
            )));
        }
        for c in costs.iter_mut() {
            *c = (*c).min(MAX_CELL_COST);
        }
        self.costs = costs.iter().any(|&c| c > 0).then_some(costs);
        Ok(self)
    }

    /// The traversal costs, row-major, x fastest; `None` when every cell
    /// costs 0.
    pub fn costs(&self) -> Option<&[u8]> {
        self.costs.as_deref()
    }

    /// Whether any cell has a non-zero traversal cost.
    pub fn has_costs(&self) -> bool {
        self.costs.is_some()
    }

    /// The traversal cost of the cell at flat index `i` (0 without costs).
    #[inline]
    pub fn cost_at(&self, i: usize) -> u8 {
        self.costs.as_ref().map_or(0, |c| c[i])
    }

    /// Mutable traversal costs, materialised (all zeros) when the grid had
    /// none. Values above [`MAX_CELL_COST`] read as it.
    pub fn costs_mut(&mut self) -> &mut [u8] {
        let n = self.blocked.len();
        self.costs.get_or_insert_with(|| vec![0; n])
    }

    /// Drops an all-zero cost layer (after edits through [`Grid::costs_mut`]).
    pub fn compact_costs(&mut self) {
        if self
            .costs
            .as_ref()
            .is_some_and(|c| c.iter().all(|&v| v == 0))
        {
            self.costs = None;
        }
    }

    /// An obstacle-free grid.
    ///
    /// # Errors
    /// As [`Grid::from_blocked`].
    pub fn empty(size: [usize; D], resolution: f64, origin: [f64; D]) -> Result<Self, MapError> {
        let cells = size
            .iter()
            .try_fold(1usize, |acc, &s| acc.checked_mul(s))
            .ok_or_else(|| MapError::Invalid("map cell count overflows".into()))?;
        Self::from_blocked(size, resolution, origin, vec![false; cells])
    }

    /// Cells per axis.
    pub fn size(&self) -> [usize; D] {
        self.size
    }

    /// World units per cell (the same on every axis).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// World position of cell 0's lower corner.
    pub fn origin(&self) -> [f64; D] {
        self.origin
    }

    /// Total number of cells.
    pub fn cell_count(&self) -> usize {
        self.blocked.len()
    }

    /// Number of obstacle cells (counted once).
    pub fn blocked_count(&self) -> usize {
        *self
            .derived
            .blocked_count
            .get_or_init(|| self.blocked.iter().filter(|&&b| b).count())
    }

    /// The face-connected components of the free cells
    /// ([`super::connectivity::components`]), labelled once.
    pub fn components(&self) -> &[u32] {
        self.derived
            .components
            .get_or_init(|| Arc::new(super::connectivity::components(self)))
    }

    /// [`Grid::components`] if they were already labelled.
    pub fn known_components(&self) -> Option<&[u32]> {
        self.derived.components.get().map(|c| c.as_slice())
    }

    /// The obstacle flags, row-major, x fastest.
    pub fn blocked_cells(&self) -> &[bool] {
        &self.blocked
    }

    /// The obstacle flags coarsened (conservatively: blocked iff any cell
    /// it overlaps is) to `size` cells per axis, x first
    /// ([`super::coarsen::coarsen_blocked`]). The first size asked is
    /// cached until the grid changes: an engaged learned plan needs the
    /// map at its model's size, and on a stored 1006 × 1674 map that pass
    /// costs about 0.4 ms per plan.
    ///
    /// # Panics
    /// When `size` does not hold `D` non-zero entries.
    pub fn coarse_blocked(&self, size: &[usize]) -> Arc<[bool]> {
        assert_eq!(size.len(), D, "one size per axis");
        let compute = || -> Arc<[bool]> {
            super::coarsen::coarsen_blocked(&self.blocked, &self.size, size).into()
        };
        let (cached_size, flags) = self
            .derived
            .coarse
            .get_or_init(|| (size.to_vec(), compute()));
        if cached_size == size {
            flags.clone()
        } else {
            compute()
        }
    }

    /// World-space bounds `(lower corner, upper corner)` of the whole map.
    pub fn world_bounds(&self) -> ([f64; D], [f64; D]) {
        let mut hi = self.origin;
        for (h, &s) in hi.iter_mut().zip(&self.size) {
            *h += s as f64 * self.resolution;
        }
        (self.origin, hi)
    }

    /// Flat index of an in-range cell, `None` when any coordinate is outside.
    #[inline]
    pub fn index(&self, cell: [i64; D]) -> Option<usize> {
        let mut idx = 0usize;
        let mut stride = 1usize;
        for (&c, &n) in cell.iter().zip(&self.size) {
            if c < 0 || c as usize >= n {
                return None;
            }
            idx += c as usize * stride;
            stride *= n;
        }
        Some(idx)
    }

    /// The cell containing a point given in cell coordinates (`floor` on
    /// each axis, as [`Grid::world_to_cell`] gives them), if that lies in
    /// the map.
    pub fn containing_cell(&self, c: [f64; D]) -> Option<[usize; D]> {
        let mut out = [0usize; D];
        for axis in 0..D {
            let f = c[axis].floor();
            if !(f >= 0.0 && f < self.size[axis] as f64) {
                return None;
            }
            out[axis] = f as usize;
        }
        Some(out)
    }

    /// Cell coordinates of a flat index.
    pub fn cell_of_index(&self, mut idx: usize) -> [usize; D] {
        let mut cell = [0usize; D];
        for (c, &n) in cell.iter_mut().zip(&self.size) {
            *c = idx % n;
            idx /= n;
        }
        cell
    }

    /// Mutable obstacle flags, row-major, x fastest (the length is fixed).
    pub fn blocked_cells_mut(&mut self) -> &mut [bool] {
        self.derived = Derived::default();
        &mut self.blocked
    }

    /// Whether a cell is an obstacle; cells outside the map count as obstacles.
    #[inline]
    pub fn is_blocked(&self, cell: [i64; D]) -> bool {
        match self.index(cell) {
            Some(i) => self.blocked[i],
            None => true,
        }
    }

    /// Marks one in-range cell; out-of-range cells are ignored.
    pub fn set_blocked(&mut self, cell: [i64; D], blocked: bool) {
        if let Some(i) = self.index(cell) {
            if self.blocked[i] != blocked {
                self.derived = Derived::default();
                self.blocked[i] = blocked;
            }
        }
    }

    /// Continuous cell coordinates of a world point (cell `c` spans `[c, c+1)`).
    #[inline]
    pub fn world_to_cell(&self, p: [f64; D]) -> [f64; D] {
        let mut c = [0.0; D];
        for axis in 0..D {
            c[axis] = (p[axis] - self.origin[axis]) / self.resolution;
        }
        c
    }

    /// World point of continuous cell coordinates.
    #[inline]
    pub fn cell_to_world(&self, c: [f64; D]) -> [f64; D] {
        let mut p = [0.0; D];
        for axis in 0..D {
            p[axis] = self.origin[axis] + c[axis] * self.resolution;
        }
        p
    }

    /// World position of a cell's centre.
    pub fn cell_center(&self, cell: [usize; D]) -> [f64; D] {
        let mut c = [0.0; D];
        for axis in 0..D {
            c[axis] = cell[axis] as f64 + 0.5;
        }
        self.cell_to_world(c)
    }

    /// World-space bounds of the free cells (`None` when every cell is
    /// blocked). No free point lies outside them, so a sampler loses nothing
    /// by staying inside — and on ROS maps, which are often mostly unknown
    /// padding, it wastes far fewer samples.
    pub fn free_world_bounds(&self) -> Option<([f64; D], [f64; D])> {
        *self
            .derived
            .free_bounds
            .get_or_init(|| self.scan_free_bounds())
    }

    fn scan_free_bounds(&self) -> Option<([f64; D], [f64; D])> {
        let mut lo = [usize::MAX; D];
        let mut hi = [0usize; D];
        let mut any = false;
        for (i, &b) in self.blocked.iter().enumerate() {
            if !b {
                any = true;
                let c = self.cell_of_index(i);
                for a in 0..D {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a] + 1);
                }
            }
        }
        if !any {
            return None;
        }
        let mut wlo = [0.0; D];
        let mut whi = [0.0; D];
        for a in 0..D {
            wlo[a] = self.origin[a] + lo[a] as f64 * self.resolution;
            whi[a] = self.origin[a] + hi[a] as f64 * self.resolution;
        }
        Some((wlo, whi))
    }

    /// Whether a world point lies inside the map's (half-open) extent.
    pub fn contains_world(&self, p: [f64; D]) -> bool {
        let c = self.world_to_cell(p);
        (0..D).all(|a| c[a].is_finite() && c[a] >= 0.0 && c[a] < self.size[a] as f64)
    }
}

/// A grid of either supported dimension, as produced by the map parsers: a
/// 2D map (grid, OccupancyGrid, costmap, image or 2D obstacles) or a 3D one
/// (grid or 3D obstacles).
pub type AnyGrid = super::ByDim<Grid<2>, Grid<3>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_is_x_fastest_and_rejects_outside() {
        let g = Grid::<3>::empty([4, 3, 2], 0.5, [1.0, 2.0, 3.0]).unwrap();
        assert_eq!(g.index([1, 2, 1]), Some(1 + 4 * 2 + 12));
        assert_eq!(g.index([4, 0, 0]), None);
        assert_eq!(g.index([-1, 0, 0]), None);
        assert!(g.is_blocked([0, 3, 0]));
        assert_eq!(g.cell_of_index(1 + 4 * 2 + 12), [1, 2, 1]);
    }

    #[test]
    fn world_cell_round_trip_and_bounds() {
        let g = Grid::<2>::empty([10, 20], 0.05, [-1.0, 2.0]).unwrap();
        assert_eq!(g.world_bounds(), ([-1.0, 2.0], [-0.5, 3.0]));
        let c = g.world_to_cell([-0.975, 2.025]);
        assert!((c[0] - 0.5).abs() < 1e-9 && (c[1] - 0.5).abs() < 1e-9);
        assert!(g.contains_world([-1.0, 2.0]));
        assert!(!g.contains_world([-0.5, 2.5]));
    }

    #[test]
    fn coarse_flags_are_cached_and_follow_edits() {
        let mut g = Grid::<2>::empty([10, 4], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([3, 1], true);
        let count = |f: &[bool]| f.iter().filter(|&&b| b).count();
        let first = g.coarse_blocked(&[5, 2]);
        assert_eq!(count(&first), 1);
        assert!(Arc::ptr_eq(&first, &g.coarse_blocked(&[5, 2])), "cached");
        // Another size is computed, and does not replace the cached one.
        assert_eq!(count(&g.coarse_blocked(&[10, 4])), 1);
        assert!(Arc::ptr_eq(&first, &g.coarse_blocked(&[5, 2])));
        // Every edit resets it: a cell in another coarse cell, then a raw
        // write through the mutable flags.
        g.set_blocked([9, 3], true);
        assert_eq!(count(&g.coarse_blocked(&[5, 2])), 2);
        g.blocked_cells_mut()[0] = true;
        assert_eq!(count(&g.coarse_blocked(&[5, 2])), 3);
    }

    #[test]
    fn free_bounds_cover_exactly_the_free_cells() {
        let mut g = Grid::<2>::from_blocked([4, 3], 0.5, [1.0, 1.0], vec![true; 12]).unwrap();
        assert_eq!(g.free_world_bounds(), None);
        g.set_blocked([1, 1], false);
        g.set_blocked([2, 2], false);
        assert_eq!(g.free_world_bounds(), Some(([1.5, 1.5], [2.5, 2.5])));
    }

    #[test]
    fn costs_are_optional_clamped_and_checked() {
        let g = Grid::<2>::empty([2, 2], 1.0, [0.0; 2]).unwrap();
        assert!(!g.has_costs());
        assert_eq!(g.cost_at(3), 0);
        let zero = g.clone().with_costs(vec![0; 4]).unwrap();
        assert_eq!(zero, g, "all-zero costs are no costs");
        let c = g.clone().with_costs(vec![0, 10, 252, 255]).unwrap();
        assert_eq!(c.costs(), Some(&[0, 10, 252, 252][..]));
        assert!(g.clone().with_costs(vec![0; 3]).is_err());
        assert_eq!(cost_fraction(126), 0.5);
        assert_eq!(cost_fraction(254), 1.0);
        let mut m = g;
        m.costs_mut()[1] = 5;
        assert_eq!(m.cost_at(1), 5);
        m.costs_mut()[1] = 0;
        m.compact_costs();
        assert!(!m.has_costs());
    }

    #[test]
    fn derived_facts_follow_every_edit() {
        let mut g = Grid::<2>::empty([4, 1], 1.0, [0.0; 2]).unwrap();
        assert_eq!((g.blocked_count(), g.components()), (0, &[1, 1, 1, 1][..]));
        g.set_blocked([1, 0], true);
        assert_eq!(g.known_components(), None, "reset by the edit");
        assert_eq!((g.blocked_count(), g.components()), (1, &[1, 0, 2, 2][..]));
        g.blocked_cells_mut()[1] = false;
        assert_eq!(g.blocked_count(), 0);
        assert_eq!(g.free_world_bounds(), Some(([0.0, 0.0], [4.0, 1.0])));
        g.blocked_cells_mut().fill(true);
        assert_eq!(g.free_world_bounds(), None);
    }

    #[test]
    fn rejects_mismatched_cells_and_bad_resolution() {
        assert!(Grid::<2>::from_blocked([2, 2], 1.0, [0.0; 2], vec![false; 3]).is_err());
        assert!(Grid::<2>::empty([2, 2], 0.0, [0.0; 2]).is_err());
        assert!(Grid::<2>::empty([2, 2], f64::NAN, [0.0; 2]).is_err());
        assert!(Grid::<2>::empty([0, 2], 1.0, [0.0; 2]).is_err());
    }
}
