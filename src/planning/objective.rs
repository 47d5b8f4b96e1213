//! Optimisation objectives: what a motion, and so a path, costs.
//!
//! As OMPL's `OptimizationObjective`: the planner adds motion costs along
//! the tree and compares them. Two objectives:
//! - [`PathLength`]: the Euclidean length (OMPL's `PathLengthOptimizationObjective`).
//! - [`CostWeightedLength`]: length plus `weight × ∫ c ds`, where `c` is
//!   the traversal cost of the cell under the path as a fraction of the
//!   worst free cell ([`crate::map::cost_fraction`]); OMPL's path length
//!   plus state-cost integral, and Nav2's Smac/NavFn cost penalty
//!   (`cost_travel_multiplier`). Cells are half-open here: a point on a
//!   cell boundary belongs to the cell above it on that axis (`floor`).
//!
//! Every objective must be at least the Euclidean length of the motion:
//! Informed RRT*'s ellipse and pruning use the length as a lower bound.

use super::Point;
use crate::map::{cost_fraction, Grid};

/// The cost of straight motions; a path costs the sum over its segments.
pub trait Objective<const D: usize> {
    /// The cost of the straight motion `a → b`: at least `|b − a|`, and
    /// additive (cutting a motion in two does not change its cost).
    fn motion_cost(&self, a: &Point<D>, b: &Point<D>) -> f64;

    /// Whether this is exactly the Euclidean length (so costs computed as
    /// lengths, e.g. by tree repair, are already right).
    fn is_length(&self) -> bool {
        false
    }

    /// The summed motion costs of a polyline.
    fn path_cost(&self, path: &[Point<D>]) -> f64 {
        path.windows(2)
            .map(|w| self.motion_cost(&w[0], &w[1]))
            .sum()
    }
}

/// The Euclidean length.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PathLength;

impl<const D: usize> Objective<D> for PathLength {
    #[inline]
    fn motion_cost(&self, a: &Point<D>, b: &Point<D>) -> f64 {
        (b - a).norm()
    }

    fn is_length(&self) -> bool {
        true
    }
}

/// Length plus `weight ×` the integral of the cell cost fraction along the
/// motion (exact for piecewise-constant cells). With `weight == 0` or a
/// grid without costs it is exactly [`PathLength`], bit for bit.
#[derive(Debug, Clone)]
pub struct CostWeightedLength<'g, const D: usize> {
    grid: &'g Grid<D>,
    weight: f64,
    inv_resolution: f64,
    size: [usize; D],
}

impl<'g, const D: usize> CostWeightedLength<'g, D> {
    /// The objective on `grid`'s costs with `weight` (finite, ≥ 0).
    pub fn new(grid: &'g Grid<D>, weight: f64) -> Self {
        Self {
            grid,
            weight,
            inv_resolution: 1.0 / grid.resolution(),
            size: grid.size(),
        }
    }

    /// Whether the costs count at all (otherwise this is the length).
    pub fn uses_costs(&self) -> bool {
        self.weight > 0.0 && self.grid.has_costs()
    }

    /// `∫ c ds` over `a → b` in world units (`c` in `[0, 1]`), by
    /// Amanatides–Woo traversal of the cells the segment crosses.
    pub fn cost_integral(&self, a: &Point<D>, b: &Point<D>) -> f64 {
        let Some(costs) = self.grid.costs() else {
            return 0.0;
        };
        let length = (b - a).norm();
        if length <= 0.0 || !length.is_finite() {
            return 0.0;
        }
        let origin = self.grid.origin();
        let mut cell = [0usize; D];
        let mut step = [0isize; D];
        let mut t_max = [f64::INFINITY; D];
        let mut t_delta = [f64::INFINITY; D];
        for axis in 0..D {
            let from = (a[axis] - origin[axis]) * self.inv_resolution;
            let to = (b[axis] - origin[axis]) * self.inv_resolution;
            let floor = from.floor();
            let last = self.size[axis] as f64 - 1.0;
            cell[axis] = floor.clamp(0.0, last) as usize;
            let d = to - from;
            if d > 0.0 {
                step[axis] = 1;
                t_delta[axis] = 1.0 / d;
                t_max[axis] = (floor + 1.0 - from) / d;
            } else if d < 0.0 {
                step[axis] = -1;
                t_delta[axis] = -1.0 / d;
                t_max[axis] = (from - floor) / -d;
            }
        }
        let strides = strides(self.size);
        let mut t = 0.0;
        let mut sum = 0.0;
        loop {
            let (axis, &next) = t_max
                .iter()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(y.1))
                .expect("D >= 1");
            let until = next.min(1.0);
            let idx: usize = (0..D).map(|k| cell[k] * strides[k]).sum();
            sum += (until - t) * cost_fraction(costs[idx]);
            if next >= 1.0 {
                break;
            }
            t = until;
            t_max[axis] += t_delta[axis];
            let moved = cell[axis] as isize + step[axis];
            // Float noise at the far end can step one cell past the map:
            // stay on the border cell.
            if moved >= 0 && (moved as usize) < self.size[axis] {
                cell[axis] = moved as usize;
            }
        }
        sum * length
    }
}

fn strides<const D: usize>(size: [usize; D]) -> [usize; D] {
    let mut out = [1usize; D];
    for axis in 1..D {
        out[axis] = out[axis - 1] * size[axis - 1];
    }
    out
}

impl<const D: usize> Objective<D> for CostWeightedLength<'_, D> {
    #[inline]
    fn motion_cost(&self, a: &Point<D>, b: &Point<D>) -> f64 {
        let length = (b - a).norm();
        if self.uses_costs() {
            length + self.weight * self.cost_integral(a, b)
        } else {
            length
        }
    }

    fn is_length(&self) -> bool {
        !self.uses_costs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point<2> {
        Point::<2>::new(x, y)
    }

    /// 10 × 10, resolution 0.5, a band of cost 126 (one half) on column 4.
    fn banded() -> Grid<2> {
        let mut costs = vec![0u8; 100];
        for y in 0..10 {
            costs[4 + 10 * y] = 126;
        }
        Grid::<2>::empty([10, 10], 0.5, [0.0; 2])
            .unwrap()
            .with_costs(costs)
            .unwrap()
    }

    #[test]
    fn crossing_a_band_costs_its_width_times_its_cost() {
        let g = banded();
        let o = CostWeightedLength::new(&g, 2.0);
        // Horizontal: 0.5 m inside the band at c = 0.5.
        let (a, b) = (p(0.3, 1.1), p(4.7, 1.1));
        assert!((o.cost_integral(&a, &b) - 0.25).abs() < 1e-12);
        assert!((o.motion_cost(&a, &b) - (4.4 + 2.0 * 0.25)).abs() < 1e-12);
        // Reversed: the same.
        assert!((o.motion_cost(&b, &a) - o.motion_cost(&a, &b)).abs() < 1e-12);
        // Diagonal: the band's width along the segment grows by 1/cos.
        let (a, b) = (p(0.25, 0.25), p(4.25, 4.25));
        let expected = 0.5 * 0.5 * 2f64.sqrt();
        assert!((o.cost_integral(&a, &b) - expected).abs() < 1e-12);
        // Inside the band, along it.
        let (a, b) = (p(2.2, 0.3), p(2.2, 4.3));
        assert!((o.cost_integral(&a, &b) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn additive_and_never_below_the_length() {
        let g = banded();
        let o = CostWeightedLength::new(&g, 3.0);
        let (a, m, b) = (p(0.4, 0.7), p(2.3, 2.9), p(4.6, 3.1));
        let whole = o.motion_cost(&a, &b);
        let split =
            o.motion_cost(&a, &(a + (b - a) * 0.37)) + o.motion_cost(&(a + (b - a) * 0.37), &b);
        assert!((whole - split).abs() < 1e-12);
        for (x, y) in [(a, m), (m, b), (a, b)] {
            assert!(o.motion_cost(&x, &y) >= (y - x).norm());
        }
    }

    #[test]
    fn weight_zero_or_no_costs_is_the_length_bit_for_bit() {
        let g = banded();
        let (a, b) = (p(0.3, 1.1), p(4.7, 2.9));
        let length = PathLength.motion_cost(&a, &b);
        assert_eq!(CostWeightedLength::new(&g, 0.0).motion_cost(&a, &b), length);
        let plain = Grid::<2>::empty([10, 10], 0.5, [0.0; 2]).unwrap();
        assert_eq!(
            CostWeightedLength::new(&plain, 5.0).motion_cost(&a, &b),
            length
        );
        assert!(!CostWeightedLength::new(&plain, 5.0).uses_costs());
    }

    #[test]
    fn cells_are_half_open_on_boundaries() {
        // Along x = 2.0 (the lower edge of column 4): column 4 counts.
        let g = banded();
        let o = CostWeightedLength::new(&g, 1.0);
        let (a, b) = (p(2.0, 0.5), p(2.0, 3.5));
        assert!((o.cost_integral(&a, &b) - 1.5).abs() < 1e-12);
        // Along x = 2.5 (its upper edge): column 5, free.
        let (a, b) = (p(2.5, 0.5), p(2.5, 3.5));
        assert_eq!(o.cost_integral(&a, &b), 0.0);
    }

    #[test]
    fn three_dimensions() {
        let mut costs = vec![0u8; 27];
        costs[13] = 252; // the centre cell
        let g = Grid::<3>::empty([3, 3, 3], 1.0, [0.0; 3])
            .unwrap()
            .with_costs(costs)
            .unwrap();
        let o = CostWeightedLength::new(&g, 1.0);
        let (a, b) = (
            Point::<3>::new(0.5, 1.5, 1.5),
            Point::<3>::new(2.5, 1.5, 1.5),
        );
        assert!((o.cost_integral(&a, &b) - 1.0).abs() < 1e-12);
    }
}
