//! Independent path validation.
//!
//! Every path the project reports counts only after this check. It shares no
//! code with the planner's collision checker (`planning::checker`, recursive
//! slab clipping with a conservative epsilon): for each segment it lists the
//! cells in the segment's bounding box (grown by one cell) and tests each
//! obstacle cell's *closed* box against the segment exactly with the
//! Liang–Barsky slab test, with no epsilon. The map's outside counts as
//! obstacle, so every vertex must lie strictly inside the map.
//!
//! It also recomputes the path's cost: the length, and on maps with cell
//! costs the integral of the cell cost along the path, by its own method
//! (the parameters where the segment crosses a cell boundary, sorted, and
//! the cell under the middle of each piece; the planner walks cells with
//! Amanatides–Woo), and rejects a claimed cost that differs.

use crate::map::{cost_fraction, Grid};

/// Why a path failed validation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathDefect {
    /// No waypoints.
    #[error("path is empty")]
    Empty,
    /// A coordinate is NaN or infinite.
    #[error("waypoint {0} is not finite")]
    NotFinite(usize),
    /// The first waypoint is not the start.
    #[error("path does not start at the start")]
    WrongStart,
    /// The last waypoint is not the goal.
    #[error("path does not end at the goal")]
    WrongEnd,
    /// A waypoint lies on or outside the map border.
    #[error("waypoint {0} is on or outside the map border")]
    OutsideMap(usize),
    /// A segment touches an obstacle cell.
    #[error("segment {segment} touches obstacle cell {cell:?}")]
    Collision {
        /// Index of the first vertex of the segment.
        segment: usize,
        /// The obstacle cell it touches.
        cell: Vec<i64>,
    },
    /// The claimed cost differs from the path's cost recomputed here.
    #[error("claimed cost {claimed} but the path costs {actual}")]
    CostMismatch {
        /// Cost reported by the planner.
        claimed: f64,
        /// The objective recomputed: length + weight × cost integral.
        actual: f64,
    },
}

/// What the validator measured on an accepted path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMeasures {
    /// Summed Euclidean segment lengths, world units.
    pub length: f64,
    /// ∫ c ds along the path, world units (c: the cell cost as a fraction
    /// of the worst free cell; 0 on maps without costs).
    pub cost_integral: f64,
    /// The highest cell cost fraction the path runs through (over a
    /// stretch of positive length).
    pub max_cell_cost: f64,
}

impl PathMeasures {
    /// The length-weighted mean cell cost fraction along the path.
    pub fn mean_cell_cost(&self) -> f64 {
        if self.length > 0.0 {
            self.cost_integral / self.length
        } else {
            0.0
        }
    }

    /// The objective: `length + cost_weight × cost_integral`.
    pub fn cost(&self, cost_weight: f64) -> f64 {
        if cost_weight > 0.0 {
            self.length + cost_weight * self.cost_integral
        } else {
            self.length
        }
    }
}

/// Checks that `path` runs from `start` to `goal` through free space and that
/// `claimed_cost` is its length (relative tolerance 1e-6).
///
/// # Errors
/// The first [`PathDefect`] found.
pub fn validate_path<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    path: &[[f64; D]],
    claimed_cost: f64,
) -> Result<(), PathDefect> {
    validate_plan(grid, start, goal, path, 0.0, claimed_cost).map(|_| ())
}

/// [`validate_path`] for the cost-aware objective: `claimed_cost` must be
/// `length + cost_weight × ∫ c ds` (relative tolerance 1e-6); returns what
/// was measured.
///
/// # Errors
/// The first [`PathDefect`] found.
pub fn validate_plan<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    path: &[[f64; D]],
    cost_weight: f64,
    claimed_cost: f64,
) -> Result<PathMeasures, PathDefect> {
    let (Some(first), Some(last)) = (path.first(), path.last()) else {
        return Err(PathDefect::Empty);
    };
    for (i, p) in path.iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(PathDefect::NotFinite(i));
        }
    }
    let tol = 1e-9 * grid.resolution().max(1.0);
    if distance(first, &start) > tol {
        return Err(PathDefect::WrongStart);
    }
    if distance(last, &goal) > tol {
        return Err(PathDefect::WrongEnd);
    }
    let cells: Vec<[f64; D]> = path.iter().map(|p| grid.world_to_cell(*p)).collect();
    let size = grid.size();
    for (i, c) in cells.iter().enumerate() {
        if (0..D).any(|a| c[a] <= 0.0 || c[a] >= size[a] as f64) {
            return Err(PathDefect::OutsideMap(i));
        }
    }
    for (s, w) in cells.windows(2).enumerate() {
        if let Some(cell) = first_touched_obstacle(grid, &w[0], &w[1]) {
            return Err(PathDefect::Collision {
                segment: s,
                cell: cell.to_vec(),
            });
        }
    }
    let mut measures = PathMeasures {
        length: 0.0,
        cost_integral: 0.0,
        max_cell_cost: 0.0,
    };
    for (w, c) in path.windows(2).zip(cells.windows(2)) {
        let length = distance(&w[0], &w[1]);
        measures.length += length;
        if grid.has_costs() {
            let (integral, max) = segment_costs(grid, &c[0], &c[1]);
            measures.cost_integral += integral * length;
            measures.max_cell_cost = measures.max_cell_cost.max(max);
        }
    }
    let actual = measures.cost(cost_weight);
    if (actual - claimed_cost).abs() > 1e-6 * actual.max(1.0) {
        return Err(PathDefect::CostMismatch {
            claimed: claimed_cost,
            actual,
        });
    }
    Ok(measures)
}

/// The mean cell cost fraction along a segment (cell coordinates, inside
/// the map) per unit of its parameter, and the highest one met over a
/// piece of positive length. Cells are half-open (`floor`).
fn segment_costs<const D: usize>(grid: &Grid<D>, a: &[f64; D], b: &[f64; D]) -> (f64, f64) {
    let mut cuts = vec![0.0, 1.0];
    for x in 0..D {
        let d = b[x] - a[x];
        if d == 0.0 {
            continue;
        }
        let (lo, hi) = (a[x].min(b[x]), a[x].max(b[x]));
        let mut k = lo.floor() + 1.0;
        while k < hi {
            cuts.push((k - a[x]) / d);
            k += 1.0;
        }
    }
    cuts.sort_by(f64::total_cmp);
    let size = grid.size();
    let (mut integral, mut max) = (0.0, 0.0f64);
    for piece in cuts.windows(2) {
        let (t0, t1) = (piece[0], piece[1]);
        if t1 <= t0 {
            continue;
        }
        let mid = 0.5 * (t0 + t1);
        let mut cell = [0i64; D];
        for x in 0..D {
            let v = a[x] + mid * (b[x] - a[x]);
            cell[x] = (v.floor() as i64).clamp(0, size[x] as i64 - 1);
        }
        let c = grid
            .index(cell)
            .map_or(0.0, |i| cost_fraction(grid.cost_at(i)));
        integral += (t1 - t0) * c;
        max = max.max(c);
    }
    (integral, max)
}

/// Whether a segment (world coordinates) is free; see the module doc.
pub fn segment_is_free<const D: usize>(grid: &Grid<D>, a: [f64; D], b: [f64; D]) -> bool {
    let (ca, cb) = (grid.world_to_cell(a), grid.world_to_cell(b));
    let size = grid.size();
    let inside = |c: &[f64; D]| (0..D).all(|x| c[x] > 0.0 && c[x] < size[x] as f64);
    inside(&ca) && inside(&cb) && first_touched_obstacle(grid, &ca, &cb).is_none()
}

fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    (0..D).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// Scans the cells around the segment's bounding box for an obstacle whose
/// closed box meets the segment (cell coordinates).
fn first_touched_obstacle<const D: usize>(
    grid: &Grid<D>,
    a: &[f64; D],
    b: &[f64; D],
) -> Option<[i64; D]> {
    let size = grid.size();
    let mut lo = [0i64; D];
    let mut hi = [0i64; D];
    for x in 0..D {
        lo[x] = (a[x].min(b[x]).floor() as i64 - 1).max(0);
        hi[x] = (a[x].max(b[x]).floor() as i64 + 1).min(size[x] as i64 - 1);
    }
    let mut cur = lo;
    loop {
        if grid.is_blocked(cur) && segment_meets_closed_box(a, b, &cur) {
            return Some(cur);
        }
        let mut x = 0;
        loop {
            if x == D {
                return None;
            }
            if cur[x] < hi[x] {
                cur[x] += 1;
                break;
            }
            cur[x] = lo[x];
            x += 1;
        }
    }
}

/// Liang–Barsky: does `a + t (b − a)`, t ∈ [0, 1], meet `[cell, cell + 1]`?
fn segment_meets_closed_box<const D: usize>(a: &[f64; D], b: &[f64; D], cell: &[i64; D]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for x in 0..D {
        let (lo, hi) = (cell[x] as f64, cell[x] as f64 + 1.0);
        let d = b[x] - a[x];
        if d == 0.0 {
            if a[x] < lo || a[x] > hi {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo - a[x]) / d, (hi - a[x]) / d);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid<2> {
        let mut g = Grid::<2>::empty([10, 10], 1.0, [0.0, 0.0]).unwrap();
        g.set_blocked([5, 5], true);
        g
    }

    #[test]
    fn accepts_a_free_path_with_the_right_cost() {
        let g = grid();
        let path = [[1.0, 1.0], [4.0, 1.0], [4.0, 8.0]];
        assert_eq!(
            validate_path(&g, [1.0, 1.0], [4.0, 8.0], &path, 10.0),
            Ok(())
        );
    }

    #[test]
    fn recomputes_the_cost_integral_and_rejects_a_wrong_objective() {
        // Column 3 costs half of the worst free cell.
        let costs = (0..100)
            .map(|i| if i % 10 == 3 { 126 } else { 0 })
            .collect();
        let g = grid().with_costs(costs).unwrap();
        let path = [[1.0, 1.0], [6.0, 1.0]];
        let m = validate_plan(&g, path[0], path[1], &path, 2.0, 5.0 + 2.0 * 0.5).unwrap();
        assert!((m.length - 5.0).abs() < 1e-12);
        assert!((m.cost_integral - 0.5).abs() < 1e-12);
        assert_eq!(m.max_cell_cost, 0.5);
        assert!((m.mean_cell_cost() - 0.1).abs() < 1e-12);
        // The length alone is not the objective any more …
        assert!(matches!(
            validate_plan(&g, path[0], path[1], &path, 2.0, 5.0),
            Err(PathDefect::CostMismatch { .. })
        ));
        // … but it is with weight 0, and for validate_path.
        assert!(validate_plan(&g, path[0], path[1], &path, 0.0, 5.0).is_ok());
        assert_eq!(validate_path(&g, path[0], path[1], &path, 5.0), Ok(()));
        // Diagonal through the column: 1 cell wide, √2 long inside it.
        let diag = [[2.0, 1.0], [5.0, 4.0]];
        let m = validate_plan(&g, diag[0], diag[1], &diag, 1.0, 3.5 * 2f64.sqrt());
        assert!(m.is_ok(), "{m:?}");
    }

    #[test]
    fn rejects_corner_touch_edge_touch_border_and_bad_cost() {
        let g = grid();
        let corner = [[3.0, 7.0], [7.0, 3.0]]; // through the corner (5, 5)
        assert!(matches!(
            validate_path(&g, corner[0], corner[1], &corner, 32f64.sqrt()),
            Err(PathDefect::Collision { .. })
        ));
        let edge = [[1.5, 6.0], [8.5, 6.0]]; // along the top edge y = 6
        assert!(matches!(
            validate_path(&g, edge[0], edge[1], &edge, 7.0),
            Err(PathDefect::Collision { .. })
        ));
        let border = [[0.0, 1.0], [3.0, 1.0]];
        assert_eq!(
            validate_path(&g, border[0], border[1], &border, 3.0),
            Err(PathDefect::OutsideMap(0))
        );
        let ok = [[1.0, 1.0], [3.0, 1.0]];
        assert!(matches!(
            validate_path(&g, ok[0], ok[1], &ok, 2.5),
            Err(PathDefect::CostMismatch { .. })
        ));
        assert_eq!(
            validate_path(&g, [1.0, 1.0], [3.0, 2.0], &ok, 2.0),
            Err(PathDefect::WrongEnd)
        );
        assert_eq!(
            validate_path::<2>(&g, [1.0, 1.0], [3.0, 2.0], &[], 0.0),
            Err(PathDefect::Empty)
        );
    }
}
