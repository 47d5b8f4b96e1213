//! Validity and motion checking against an occupancy grid, with closed cells.
//!
//! Semantics (BENCHMARK.md): a point is free when every cell whose *closed*
//! square (cube) contains it is free, so a point on a cell's edge or corner
//! touches every cell meeting there; points outside the map or on its border
//! are never free. A segment is free when every point on it is free.
//!
//! The check is exact grid traversal by recursive slab clipping: clip the
//! segment to each closed slab `[i, i+1]` it meets along axis 0, then recurse
//! on the next axis with the clipped piece; the last axis enumerates cells.
//! Every interval is widened by [`CONTACT_EPS`] (in cell units) so that float
//! rounding can only make the planner *more* conservative than the exact
//! independent validator, never less.

use super::Point;
use crate::map::Grid;

/// Widening of every closed interval, in cells: contacts closer than this
/// count as touching.
pub const CONTACT_EPS: f64 = 1e-9;

/// The planner's view of the world: which states and straight motions are
/// valid. Implementations must be deterministic and side-effect free.
pub trait MotionValidator<const D: usize> {
    /// Whether a single state is valid (free).
    fn is_state_valid(&self, p: &Point<D>) -> bool;
    /// Whether the straight segment `a → b` is valid at every point.
    fn is_motion_valid(&self, a: &Point<D>, b: &Point<D>) -> bool;
}

/// Exact closed-cell checker over a [`Grid`].
#[derive(Debug, Clone)]
pub struct GridChecker<'g, const D: usize> {
    grid: &'g Grid<D>,
    inv_resolution: f64,
    origin: [f64; D],
    size: [i64; D],
    strides: [usize; D],
}

impl<'g, const D: usize> GridChecker<'g, D> {
    /// A checker over `grid` (already thresholded and inflated).
    pub fn new(grid: &'g Grid<D>) -> Self {
        let size_u = grid.size();
        let mut size = [0i64; D];
        let mut strides = [0usize; D];
        let mut stride = 1usize;
        for axis in 0..D {
            size[axis] = size_u[axis] as i64;
            strides[axis] = stride;
            stride *= size_u[axis];
        }
        Self {
            grid,
            inv_resolution: 1.0 / grid.resolution(),
            origin: grid.origin(),
            size,
            strides,
        }
    }

    /// The grid this checker reads.
    pub fn grid(&self) -> &'g Grid<D> {
        self.grid
    }

    #[inline]
    fn to_cell(&self, p: &Point<D>) -> [f64; D] {
        let mut c = [0.0; D];
        for (axis, v) in c.iter_mut().enumerate() {
            *v = (p[axis] - self.origin[axis]) * self.inv_resolution;
        }
        c
    }

    /// Whether the segment between two points in continuous cell coordinates
    /// is free.
    pub fn segment_free_cells(&self, a: [f64; D], b: [f64; D]) -> bool {
        if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
            return false;
        }
        let blocked = self.grid.blocked_cells();
        let last_axis = D - 1;
        for_each_touched_row(a, b, self.size, &mut |cell, first, last| {
            let mut base = 0usize;
            for axis in 0..last_axis {
                base += cell[axis] as usize * self.strides[axis];
            }
            let stride = self.strides[last_axis];
            (first..=last).all(|j| !blocked[base + j as usize * stride])
        })
    }
}

/// The first and last cell on one axis whose closed interval `[j, j + 1]`
/// meets `[lo, hi]` widened by [`CONTACT_EPS`].
#[inline]
fn first_cell(lo: f64) -> i64 {
    fast_ceil(lo - CONTACT_EPS) - 1
}

#[inline]
fn last_cell(hi: f64) -> i64 {
    fast_floor(hi + CONTACT_EPS)
}

#[inline]
fn min_max(a: f64, b: f64) -> (f64, f64) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Visits every cell whose closed square (cube), widened by
/// [`CONTACT_EPS`], meets the segment `a`–`b` (continuous cell
/// coordinates, finite, with every touched cell at non-negative
/// coordinates), in no particular order, possibly more than once; stops
/// early, returning `false`, as soon as `visit` does. See
/// [`for_each_touched_row`].
pub fn for_each_touched_cell<const D: usize>(
    a: [f64; D],
    b: [f64; D],
    visit: &mut impl FnMut([i64; D]) -> bool,
) -> bool {
    for_each_touched_row(a, b, [i64::MAX; D], &mut |cell, first, last| {
        let mut cell = *cell;
        (first..=last).all(|j| {
            cell[D - 1] = j;
            visit(cell)
        })
    })
}

/// The one closed-cell traversal of the crate (the planner's checker, the
/// reference planners' line of sight and their grid moves use it; the
/// independent validator does not): the cells touched by `a`–`b`, given as
/// runs along the last axis — `visit(cell, first, last)` covers `cell` with
/// its last coordinate from `first` to `last` (the other coordinates are
/// set, the last is not). Returns `false` without visiting further as soon
/// as a touched range leaves `0..size` on an axis (the outside of a map is
/// never free) or `visit` returns `false`.
///
/// Recursive slab clipping: clip the segment to each widened slab
/// `[j − ε, j + 1 + ε]` of axis 0, then of axis 1 inside that, …; on the
/// last axis the clipped piece's range gives the run. Proportional to the
/// number of cells touched.
pub fn for_each_touched_row<const D: usize>(
    a: [f64; D],
    b: [f64; D],
    size: [i64; D],
    visit: &mut impl FnMut(&[i64; D], i64, i64) -> bool,
) -> bool {
    if D == 0 {
        return true;
    }
    let mut cell = [0i64; D];
    clip_axis(0, a, b, &size, &mut cell, visit)
}

fn clip_axis<const D: usize>(
    axis: usize,
    a: [f64; D],
    b: [f64; D],
    size: &[i64; D],
    cell: &mut [i64; D],
    visit: &mut impl FnMut(&[i64; D], i64, i64) -> bool,
) -> bool {
    let (lo, hi) = min_max(a[axis], b[axis]);
    let (first, last) = (first_cell(lo), last_cell(hi));
    if first < 0 || last >= size[axis] {
        return false; // touches the outside
    }
    if axis == D - 1 {
        return visit(cell, first, last);
    }
    let delta = b[axis] - a[axis];
    for j in first..=last {
        let (ca, cb) = if delta.abs() < 1e-12 {
            (a, b)
        } else {
            let t0 = (j as f64 - CONTACT_EPS - a[axis]) / delta;
            let t1 = (j as f64 + 1.0 + CONTACT_EPS - a[axis]) / delta;
            let t_lo = t0.min(t1).max(0.0);
            let t_hi = t0.max(t1).min(1.0);
            if t_lo > t_hi {
                continue;
            }
            (lerp(&a, &b, t_lo), lerp(&a, &b, t_hi))
        };
        cell[axis] = j;
        if !clip_axis(axis + 1, ca, cb, size, cell, visit) {
            return false;
        }
    }
    true
}

/// `floor` without a libm call (baseline x86-64 has no `roundsd`); exact
/// for |x| < 2^52, and saturating casts keep huge values out of range.
#[inline]
fn fast_floor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t - 1
    } else {
        t
    }
}

/// `ceil` counterpart of [`fast_floor`].
#[inline]
fn fast_ceil(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) < x {
        t + 1
    } else {
        t
    }
}

#[inline]
fn lerp<const D: usize>(a: &[f64; D], b: &[f64; D], t: f64) -> [f64; D] {
    let mut p = [0.0; D];
    for axis in 0..D {
        p[axis] = a[axis] + t * (b[axis] - a[axis]);
    }
    p
}

impl<const D: usize> MotionValidator<D> for GridChecker<'_, D> {
    fn is_state_valid(&self, p: &Point<D>) -> bool {
        let c = self.to_cell(p);
        self.segment_free_cells(c, c)
    }

    fn is_motion_valid(&self, a: &Point<D>, b: &Point<D>) -> bool {
        self.segment_free_cells(self.to_cell(a), self.to_cell(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_with(blocked: &[[i64; 2]]) -> Grid<2> {
        let mut g = Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap();
        for &c in blocked {
            g.set_blocked(c, true);
        }
        g
    }

    fn p(x: f64, y: f64) -> Point<2> {
        Point::<2>::new(x, y)
    }

    #[test]
    fn fast_floor_and_ceil_match_std() {
        for x in [
            -2.5,
            -2.0,
            -1e-12,
            0.0,
            1e-12,
            0.5,
            1.0,
            3.999_999,
            4.0,
            1e15 + 0.5,
        ] {
            assert_eq!(fast_floor(x), x.floor() as i64, "{x}");
            assert_eq!(fast_ceil(x), x.ceil() as i64, "{x}");
        }
    }

    #[test]
    fn point_on_corner_touches_all_four_cells() {
        let g = grid_with(&[[4, 4]]);
        let c = GridChecker::new(&g);
        assert!(!c.is_state_valid(&p(5.0, 5.0)));
        assert!(!c.is_state_valid(&p(4.0, 4.0)));
        assert!(!c.is_state_valid(&p(4.5, 5.0)));
        assert!(c.is_state_valid(&p(5.01, 5.0)));
        assert!(c.is_state_valid(&p(3.5, 3.5)));
    }

    #[test]
    fn map_border_and_outside_are_never_free() {
        let g = grid_with(&[]);
        let c = GridChecker::new(&g);
        assert!(!c.is_state_valid(&p(0.0, 5.0)));
        assert!(!c.is_state_valid(&p(10.0, 5.0)));
        assert!(!c.is_state_valid(&p(-1.0, 5.0)));
        assert!(!c.is_state_valid(&p(f64::NAN, 5.0)));
        assert!(c.is_state_valid(&p(0.001, 9.999)));
        assert!(!c.is_motion_valid(&p(5.0, 5.0), &p(11.0, 5.0)));
    }

    #[test]
    fn diagonal_through_corner_collides_but_near_miss_is_free() {
        // Obstacle cells (5,4) and (4,5) meet only at the corner (5,5).
        let g = grid_with(&[[5, 4], [4, 5]]);
        let c = GridChecker::new(&g);
        assert!(!c.is_motion_valid(&p(3.0, 3.0), &p(7.0, 7.0)));
        // The anti-diagonal passes through both cells' shared corner too.
        assert!(!c.is_motion_valid(&p(6.5, 3.5), &p(3.5, 6.5)));
        // A segment grazing one cell's corner collides.
        let g = grid_with(&[[5, 5]]);
        let c = GridChecker::new(&g);
        assert!(!c.is_motion_valid(&p(3.0, 7.0), &p(7.0, 3.0)));
        assert!(c.is_motion_valid(&p(3.0, 6.99), &p(6.99, 3.0)));
    }

    #[test]
    fn segment_along_an_obstacle_edge_collides() {
        let g = grid_with(&[[5, 5]]);
        let c = GridChecker::new(&g);
        assert!(!c.is_motion_valid(&p(1.5, 5.0), &p(8.5, 5.0)));
        assert!(!c.is_motion_valid(&p(6.0, 1.5), &p(6.0, 8.5)));
        assert!(c.is_motion_valid(&p(1.5, 4.99), &p(8.5, 4.99)));
    }

    #[test]
    fn long_segment_through_a_thin_wall_collides() {
        let mut g = Grid::<3>::empty([20, 20, 20], 0.5, [-5.0, -5.0, -5.0]).unwrap();
        for y in 0..20 {
            for z in 0..20 {
                g.set_blocked([10, y, z], true);
            }
        }
        let c = GridChecker::new(&g);
        let a = Point::<3>::new(-4.0, -3.0, 2.0);
        let b = Point::<3>::new(4.0, 3.3, -2.7);
        assert!(!c.is_motion_valid(&a, &b));
        let b2 = Point::<3>::new(-0.1, 3.3, -2.7);
        assert!(c.is_motion_valid(&a, &b2));
    }
}
