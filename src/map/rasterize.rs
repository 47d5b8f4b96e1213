//! Geometric obstacles (circles/rectangles, spheres/boxes) → occupancy grid.
//!
//! The grid covers `bounds = (min, max)`: its origin is `min` and it has
//! `ceil((max − min) / resolution − 1e-9)` cells per axis (the `1e-9` keeps
//! float noise such as `100 / 1` from adding a spurious extra cell), so the
//! last cell may stick out past `max` when the extent is not a multiple of the
//! resolution.
//!
//! A cell is occupied when its **centre** is inside or on the boundary of a
//! shape (with an absolute tolerance of 1e-9 world units):
//! - circle `[x, y, r]`, sphere `[x, y, z, r]`: centre and radius;
//! - rectangle `[x, y, w, h]`: lower-left corner `(x, y)`, width `w` (along x)
//!   and height `h` (along y), i.e. `[x, x + w] × [y, y + h]`;
//! - box `[x, y, z, w, h, d]`: lower corner and extents along x, y, z.
//!
//! Shapes may extend past the bounds (they are clipped). Each shape only
//! visits the rows of its own bounding box and fills each row's run of
//! inside cells at once, so many small obstacles are cheap. The work is
//! bounded before anything is allocated: the shapes' clipped bounding boxes
//! may cover at most [`MapLimits::max_raster_cells`] cells in total
//! ([`MapError::TooComplex`]), and a [`WorkBudget`] is checked between
//! shapes and every few thousand rows.

use super::budget::CHECK_EVERY_CELLS;
use super::{Grid, MapError, MapLimits, WorkBudget};

/// Absolute tolerance (world units) for "centre on the boundary".
const EPS: f64 = 1e-9;

/// Cells per axis for `bounds` at `resolution`, checked against `limits`
/// before anything is allocated.
fn grid_size<const D: usize>(
    min: [f64; D],
    max: [f64; D],
    resolution: f64,
    limits: &MapLimits,
) -> Result<[usize; D], MapError> {
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(MapError::Invalid(format!(
            "resolution must be a positive finite number, got {resolution}"
        )));
    }
    let mut size = [0usize; D];
    let mut cells: u64 = 1;
    for axis in 0..D {
        let (lo, hi) = (min[axis], max[axis]);
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(MapError::Invalid(format!(
                "bounds must be finite, got min {min:?} max {max:?}"
            )));
        }
        if lo >= hi {
            return Err(MapError::Invalid(format!(
                "bounds min must be below max on every axis, got min {min:?} max {max:?}"
            )));
        }
        let n = ((hi - lo) / resolution - 1e-9).ceil().max(1.0);
        // Anything this large is over every sane limit; avoid casting
        // absurd floats to integers.
        if !n.is_finite() || n > 1e15 {
            return Err(MapError::TooLarge {
                cells: u64::MAX,
                limit: if D == 3 {
                    limits.max_cells_3d
                } else {
                    limits.max_cells_2d
                },
            });
        }
        size[axis] = n as usize;
        cells = cells.saturating_mul(n as u64);
    }
    limits.check(D, cells)?;
    Ok(size)
}

fn check_finite(kind: &str, index: usize, values: &[f64]) -> Result<(), MapError> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(MapError::Invalid(format!(
            "{kind} {index} has a non-finite number: {values:?}"
        )));
    }
    Ok(())
}

fn check_non_negative(kind: &str, what: &str, index: usize, v: f64) -> Result<(), MapError> {
    if v < 0.0 {
        return Err(MapError::Invalid(format!(
            "{kind} {index} has a negative {what} ({v})"
        )));
    }
    Ok(())
}

/// Index range `lo..=hi` of cells on one axis whose centres may lie in
/// `[a, b]` (world), clipped to `0..n`; `None` when empty.
fn axis_range(a: f64, b: f64, origin: f64, resolution: f64, n: usize) -> Option<(usize, usize)> {
    // centre(i) = origin + (i + 0.5)·res ∈ [a − EPS, b + EPS]
    let lo = ((a - EPS - origin) / resolution - 0.5).ceil();
    let hi = ((b + EPS - origin) / resolution - 0.5).floor();
    let lo = lo.max(0.0);
    let hi = hi.min(n as f64 - 1.0);
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return None;
    }
    Some((lo as usize, hi as usize))
}

/// A shape: a ball (centre, radius) or an axis-aligned box (lower corner,
/// upper corner).
#[derive(Debug, Clone, Copy)]
enum Shape<const D: usize> {
    Ball([f64; D], f64),
    Box([f64; D], [f64; D]),
}

impl<const D: usize> Shape<D> {
    /// World-space bounding box.
    fn bounds(&self) -> ([f64; D], [f64; D]) {
        match *self {
            Shape::Ball(c, r) => (c.map(|v| v - r), c.map(|v| v + r)),
            Shape::Box(lo, hi) => (lo, hi),
        }
    }

    /// The exact rule: is the cell centre `p` inside (or on, within EPS)?
    fn contains(&self, p: &[f64; D]) -> bool {
        match self {
            Shape::Ball(c, r) => {
                let d2: f64 = (0..D).map(|a| (p[a] - c[a]) * (p[a] - c[a])).sum();
                d2 <= (r + EPS) * (r + EPS)
            }
            Shape::Box(lo, hi) => (0..D).all(|a| p[a] >= lo[a] - EPS && p[a] <= hi[a] + EPS),
        }
    }

    /// World x-interval that may hold inside centres on the row whose other
    /// coordinates are those of `p` (`None`: the row misses the shape).
    fn row_span(&self, p: &[f64; D]) -> Option<(f64, f64)> {
        match self {
            Shape::Ball(c, r) => {
                let rest: f64 = (1..D).map(|a| (p[a] - c[a]) * (p[a] - c[a])).sum();
                let limit = (r + EPS) * (r + EPS);
                // The full sum is never below `rest` (rounding is monotone),
                // so such a row has no inside centre.
                (rest <= limit).then(|| {
                    let half = (limit - rest).sqrt();
                    (c[0] - half, c[0] + half)
                })
            }
            Shape::Box(lo, hi) => Some((lo[0], hi[0])),
        }
    }
}

/// Index ranges per axis of the cells in `shape`'s clipped bounding box.
fn cell_ranges<const D: usize>(
    shape: &Shape<D>,
    size: [usize; D],
    origin: [f64; D],
    resolution: f64,
) -> Option<[(usize, usize); D]> {
    let (lo, hi) = shape.bounds();
    let mut ranges = [(0usize, 0usize); D];
    for axis in 0..D {
        ranges[axis] = axis_range(lo[axis], hi[axis], origin[axis], resolution, size[axis])?;
    }
    Some(ranges)
}

/// Cells of the clipped bounding boxes of all shapes, saturating.
fn raster_cost<const D: usize>(
    shapes: &[Shape<D>],
    size: [usize; D],
    origin: [f64; D],
    resolution: f64,
) -> u64 {
    shapes
        .iter()
        .filter_map(|s| cell_ranges(s, size, origin, resolution))
        .map(|r| {
            r.iter()
                .fold(1u64, |acc, (a, b)| acc.saturating_mul((b - a + 1) as u64))
        })
        .fold(0u64, u64::saturating_add)
}

/// Marks the cells whose centres are inside `shape`: per row of its
/// bounding box, the analytic span (widened by a cell) is trimmed and
/// grown with the exact [`Shape::contains`] rule, then filled at once.
fn mark<const D: usize>(
    grid: &mut Grid<D>,
    shape: &Shape<D>,
    budget: &WorkBudget,
) -> Result<(), MapError> {
    let size = grid.size();
    let origin = grid.origin();
    let res = grid.resolution();
    let Some(ranges) = cell_ranges(shape, size, origin, res) else {
        return Ok(());
    };
    let (x_lo, x_hi) = ranges[0];
    let rows_between_checks = (CHECK_EVERY_CELLS / (x_hi - x_lo + 1)).max(1);
    let mut cell = ranges.map(|r| r.0);
    let mut rows = 0usize;
    loop {
        rows += 1;
        if rows.is_multiple_of(rows_between_checks) {
            budget.check("rasterising")?;
        }
        let mut row_start = 0usize;
        let mut stride = size[0];
        for axis in 1..D {
            row_start += cell[axis] * stride;
            stride *= size[axis];
        }
        let mut centre = grid.cell_center(cell);
        let inside = |x: usize, centre: &mut [f64; D]| {
            centre[0] = origin[0] + (x as f64 + 0.5) * res;
            shape.contains(centre)
        };
        let span = shape
            .row_span(&centre)
            .and_then(|(a, b)| axis_range(a, b, origin[0], res, size[0]));
        if let Some((a, b)) = span {
            let (mut a, mut b) = (a.saturating_sub(1).max(x_lo), (b + 1).min(x_hi));
            while a <= b && !inside(a, &mut centre) {
                a += 1;
            }
            while b > a && !inside(b, &mut centre) {
                b -= 1;
            }
            if a <= b {
                while a > x_lo && inside(a - 1, &mut centre) {
                    a -= 1;
                }
                while b < x_hi && inside(b + 1, &mut centre) {
                    b += 1;
                }
                grid.blocked_cells_mut()[row_start + a..=row_start + b].fill(true);
            }
        }
        // Odometer increment over the outer axes' ranges.
        let mut axis = 1;
        loop {
            if axis >= D {
                return Ok(());
            }
            if cell[axis] < ranges[axis].1 {
                cell[axis] += 1;
                break;
            }
            cell[axis] = ranges[axis].0;
            axis += 1;
        }
    }
}

/// Rasterises checked shapes onto a grid covering `bounds`: the size and
/// the work are checked against `limits` before allocating.
fn rasterize_shapes<const D: usize>(
    bounds: ([f64; D], [f64; D]),
    resolution: f64,
    shapes: &[Shape<D>],
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<Grid<D>, MapError> {
    let size = grid_size(bounds.0, bounds.1, resolution, limits)?;
    let cost = raster_cost(shapes, size, bounds.0, resolution);
    if cost > limits.max_raster_cells {
        return Err(MapError::TooComplex {
            cells: cost,
            limit: limits.max_raster_cells,
        });
    }
    budget.check("rasterising")?;
    let mut grid = Grid::empty(size, resolution, bounds.0)?;
    for shape in shapes {
        budget.check("rasterising")?;
        mark(&mut grid, shape, budget)?;
    }
    Ok(grid)
}

/// Checks `(centre, radius)` balls and `(corner, extents)` boxes (finite,
/// no negative radius or extent) and turns them into [`Shape`]s; `names`
/// are the ball and box kinds for messages (e.g. `("circle",
/// "rectangle")`).
fn checked_shapes<const D: usize>(
    balls: impl Iterator<Item = ([f64; D], f64)>,
    boxes: impl Iterator<Item = ([f64; D], [f64; D])>,
    names: (&str, &str),
    extent_names: [&str; D],
) -> Result<Vec<Shape<D>>, MapError> {
    let mut shapes = Vec::new();
    for (i, (centre, r)) in balls.enumerate() {
        check_finite(names.0, i, &centre)?;
        check_finite(names.0, i, &[r])?;
        check_non_negative(names.0, "radius", i, r)?;
        shapes.push(Shape::Ball(centre, r));
    }
    for (i, (corner, extent)) in boxes.enumerate() {
        check_finite(names.1, i, &corner)?;
        check_finite(names.1, i, &extent)?;
        for (what, v) in extent_names.iter().zip(extent) {
            check_non_negative(names.1, what, i, v)?;
        }
        let mut hi = corner;
        for axis in 0..D {
            hi[axis] += extent[axis];
        }
        shapes.push(Shape::Box(corner, hi));
    }
    Ok(shapes)
}

/// Rasterises 2D circles `[x, y, r]` and rectangles `[x, y, w, h]`
/// (lower-left corner, width, height) into a grid covering `bounds`.
///
/// See the module documentation for the size and centre-inside rules.
///
/// # Errors
/// - [`MapError::Invalid`] for a non-finite number, a negative radius, width
///   or height, `min >= max` on an axis, or a non-positive resolution;
/// - [`MapError::TooLarge`] when the cell count exceeds
///   `limits.max_cells_2d`, [`MapError::TooComplex`] when the shapes cover
///   more than `limits.max_raster_cells` (both checked before allocating);
/// - [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`.
pub fn rasterize_2d(
    bounds: ([f64; 2], [f64; 2]),
    resolution: f64,
    circles: &[[f64; 3]],
    rectangles: &[[f64; 4]],
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<Grid<2>, MapError> {
    let shapes = checked_shapes(
        circles.iter().map(|c| ([c[0], c[1]], c[2])),
        rectangles.iter().map(|r| ([r[0], r[1]], [r[2], r[3]])),
        ("circle", "rectangle"),
        ["width", "height"],
    )?;
    rasterize_shapes(bounds, resolution, &shapes, limits, budget)
}

/// Rasterises 3D spheres `[x, y, z, r]` and boxes `[x, y, z, w, h, d]`
/// (lower corner and extents along x, y, z) into a grid covering `bounds`.
///
/// See the module documentation for the size and centre-inside rules.
///
/// # Errors
/// As [`rasterize_2d`], with `limits.max_cells_3d`.
pub fn rasterize_3d(
    bounds: ([f64; 3], [f64; 3]),
    resolution: f64,
    spheres: &[[f64; 4]],
    boxes: &[[f64; 6]],
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<Grid<3>, MapError> {
    let shapes = checked_shapes(
        spheres.iter().map(|s| ([s[0], s[1], s[2]], s[3])),
        boxes
            .iter()
            .map(|b| ([b[0], b[1], b[2]], [b[3], b[4], b[5]])),
        ("sphere", "box"),
        ["width", "height", "depth"],
    )?;
    rasterize_shapes(bounds, resolution, &shapes, limits, budget)
}

/// Rasterises balls `(centre, radius)` and boxes `(lower corner,
/// extents)` of any dimension into a grid covering `bounds`: what
/// [`rasterize_2d`] (circles, rectangles) and [`rasterize_3d`] (spheres,
/// boxes) do, for callers that hold shapes typed by a const dimension
/// (planning sessions re-rasterise their edited obstacle set with it).
///
/// # Errors
/// As [`rasterize_2d`].
pub fn rasterize<const D: usize>(
    bounds: ([f64; D], [f64; D]),
    resolution: f64,
    balls: &[([f64; D], f64)],
    boxes: &[([f64; D], [f64; D])],
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<Grid<D>, MapError> {
    let shapes = checked_shapes(
        balls.iter().copied(),
        boxes.iter().copied(),
        ("ball", "box"),
        ["extent"; D],
    )?;
    rasterize_shapes(bounds, resolution, &shapes, limits, budget)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> MapLimits {
        MapLimits::default()
    }

    #[test]
    fn the_generic_rasteriser_matches_the_2d_and_3d_ones() {
        let circles = [[2.0, 2.0, 1.0], [7.3, 1.1, 0.0]];
        let rects = [[5.0, 5.0, 2.0, 3.0], [-1.0, 8.5, 4.0, 9.0]];
        let bounds = ([0.0, 0.0], [10.0, 10.5]);
        let flat = rasterize_2d(
            bounds,
            0.5,
            &circles,
            &rects,
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        let balls: Vec<_> = circles.iter().map(|c| ([c[0], c[1]], c[2])).collect();
        let boxes: Vec<_> = rects.iter().map(|r| ([r[0], r[1]], [r[2], r[3]])).collect();
        let generic = rasterize(
            bounds,
            0.5,
            &balls,
            &boxes,
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(generic.size(), flat.size());
        assert_eq!(generic.blocked_cells(), flat.blocked_cells());
        assert!(flat.blocked_count() > 0);

        let spheres = [[2.0, 2.0, 2.0, 1.5]];
        let cuboids = [[5.0, 1.0, 0.5, 2.0, 3.0, 1.0]];
        let bounds = ([0.0, 0.0, 0.0], [8.0, 6.0, 4.0]);
        let solid = rasterize_3d(
            bounds,
            0.5,
            &spheres,
            &cuboids,
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        let balls = [([2.0, 2.0, 2.0], 1.5)];
        let boxes = [([5.0, 1.0, 0.5], [2.0, 3.0, 1.0])];
        let generic = rasterize(
            bounds,
            0.5,
            &balls,
            &boxes,
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(generic.blocked_cells(), solid.blocked_cells());
        assert!(rasterize(
            bounds,
            0.5,
            &[([1.0, 1.0, 1.0], -1.0)],
            &[],
            &limits(),
            &WorkBudget::unlimited()
        )
        .is_err());
    }

    #[test]
    fn size_ignores_float_noise_and_rounds_up() {
        let g = rasterize_2d(
            ([0.0, 0.0], [100.0, 50.0]),
            1.0,
            &[],
            &[],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(g.size(), [100, 50]);
        let g = rasterize_2d(
            ([0.0, 0.0], [1.0, 0.3]),
            0.1,
            &[],
            &[],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(g.size(), [10, 3]);
        let g = rasterize_2d(
            ([-1.0, 2.0], [1.05, 3.0]),
            0.5,
            &[],
            &[],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(g.size(), [5, 2]);
        assert_eq!(g.origin(), [-1.0, 2.0]);
    }

    #[test]
    fn circle_marks_centres_inside_or_on() {
        // Circle at (5, 5) r = 2 with unit cells: centres at k + 0.5.
        let g = rasterize_2d(
            ([0.0, 0.0], [10.0, 10.0]),
            1.0,
            &[[5.5, 5.5, 2.0]],
            &[],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert!(g.is_blocked([5, 5]));
        assert!(g.is_blocked([7, 5]), "on the boundary");
        assert!(g.is_blocked([6, 6]));
        assert!(!g.is_blocked([7, 6]));
        assert_eq!(g.blocked_count(), 13);
    }

    #[test]
    fn rectangle_is_corner_width_height() {
        let g = rasterize_2d(
            ([0.0, 0.0], [10.0, 10.0]),
            1.0,
            &[],
            &[[2.0, 3.0, 4.0, 1.0]],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        // x centres 2.5..5.5 (4 cells), y centre 3.5 (1 cell).
        for x in 2..6 {
            assert!(g.is_blocked([x, 3]));
        }
        assert!(!g.is_blocked([6, 3]));
        assert!(!g.is_blocked([2, 4]));
        assert_eq!(g.blocked_count(), 4);
    }

    #[test]
    fn shapes_are_clipped_to_bounds() {
        let g = rasterize_2d(
            ([0.0, 0.0], [4.0, 4.0]),
            1.0,
            &[[-10.0, -10.0, 1.0], [0.0, 0.0, 1.0]],
            &[[3.0, -5.0, 100.0, 100.0]],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert!(g.is_blocked([0, 0]));
        assert!(!g.is_blocked([1, 0]));
        assert!(g.is_blocked([3, 0]) && g.is_blocked([3, 3]));
        assert_eq!(g.blocked_count(), 5);
    }

    #[test]
    fn sphere_and_box_3d() {
        let g = rasterize_3d(
            ([0.0; 3], [10.0, 10.0, 10.0]),
            1.0,
            &[[2.5, 2.5, 2.5, 1.0]],
            &[[5.0, 5.0, 5.0, 2.0, 1.0, 3.0]],
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        assert_eq!(g.size(), [10, 10, 10]);
        assert!(g.is_blocked([2, 2, 2]) && g.is_blocked([3, 2, 2]) && g.is_blocked([2, 2, 1]));
        assert!(!g.is_blocked([3, 3, 2]));
        assert!(g.is_blocked([5, 5, 5]) && g.is_blocked([6, 5, 7]));
        assert!(!g.is_blocked([7, 5, 5]) && !g.is_blocked([5, 6, 5]));
        assert_eq!(g.blocked_count(), 7 + 2 * 3);
    }

    #[test]
    fn matches_naive_rasterisation() {
        let circles = [[3.3, 4.1, 2.2], [8.0, 1.0, 0.7], [0.0, 9.9, 3.0]];
        let rects = [[1.2, 6.0, 3.3, 0.4], [7.0, 7.0, 0.0, 2.5]];
        let g = rasterize_2d(
            ([0.0, 0.0], [10.0, 10.0]),
            0.25,
            &circles,
            &rects,
            &limits(),
            &WorkBudget::unlimited(),
        )
        .unwrap();
        for i in 0..g.cell_count() {
            let c = g.cell_center(g.cell_of_index(i));
            let want = circles
                .iter()
                .any(|s| (c[0] - s[0]).powi(2) + (c[1] - s[1]).powi(2) <= s[2] * s[2] + 1e-9)
                || rects.iter().any(|r| {
                    c[0] >= r[0] && c[0] <= r[0] + r[2] && c[1] >= r[1] && c[1] <= r[1] + r[3]
                });
            assert_eq!(g.blocked_cells()[i], want, "cell {:?}", g.cell_of_index(i));
        }
    }

    #[test]
    fn rejects_bad_input() {
        let l = limits();
        let b = ([0.0, 0.0], [10.0, 10.0]);
        let inv = |r: Result<Grid<2>, MapError>| matches!(r, Err(MapError::Invalid(_)));
        assert!(inv(rasterize_2d(
            b,
            1.0,
            &[[1.0, 1.0, -1.0]],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            b,
            1.0,
            &[[f64::NAN, 1.0, 1.0]],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            b,
            1.0,
            &[],
            &[[1.0, 1.0, -1.0, 1.0]],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            b,
            1.0,
            &[],
            &[[1.0, 1.0, 1.0, f64::INFINITY]],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            ([0.0, 5.0], [10.0, 5.0]),
            1.0,
            &[],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            ([0.0, f64::NAN], [10.0, 5.0]),
            1.0,
            &[],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            b,
            0.0,
            &[],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(inv(rasterize_2d(
            b,
            -1.0,
            &[],
            &[],
            &l,
            &WorkBudget::unlimited()
        )));
        assert!(matches!(
            rasterize_3d(
                ([0.0; 3], [1.0; 3]),
                1.0,
                &[],
                &[[0.0, 0.0, 0.0, 1.0, 1.0, -1.0]],
                &l,
                &WorkBudget::unlimited()
            ),
            Err(MapError::Invalid(_))
        ));
    }

    /// Random shapes, including ones that stick out of the bounds and
    /// centres exactly on cell boundaries: the row-span fill gives exactly
    /// the per-cell rule.
    #[test]
    fn row_spans_match_the_per_cell_rule_in_2d_and_3d() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |scale: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 10_000) as f64 / 10_000.0 * scale
        };
        for round in 0..20 {
            let snap = |v: f64| {
                if round % 2 == 0 {
                    (v * 4.0).round() / 4.0
                } else {
                    v
                }
            };
            let balls: Vec<([f64; 3], f64)> = (0..6)
                .map(|_| {
                    (
                        [
                            snap(next(12.0) - 1.0),
                            snap(next(12.0) - 1.0),
                            snap(next(6.0)),
                        ],
                        snap(next(3.0)),
                    )
                })
                .collect();
            let boxes: Vec<([f64; 3], [f64; 3])> = (0..4)
                .map(|_| {
                    (
                        [snap(next(12.0) - 1.0), snap(next(12.0)), snap(next(6.0))],
                        [snap(next(4.0)), snap(next(4.0)), snap(next(2.0))],
                    )
                })
                .collect();
            let g = rasterize(
                ([0.0; 3], [10.0, 10.0, 5.0]),
                0.25,
                &balls,
                &boxes,
                &limits(),
                &WorkBudget::unlimited(),
            )
            .unwrap();
            for i in 0..g.cell_count() {
                let c = g.cell_center(g.cell_of_index(i));
                let want = balls.iter().any(|&(b, r)| Shape::Ball(b, r).contains(&c))
                    || boxes.iter().any(|&(lo, e)| {
                        Shape::Box(lo, [lo[0] + e[0], lo[1] + e[1], lo[2] + e[2]]).contains(&c)
                    });
                assert_eq!(
                    g.blocked_cells()[i],
                    want,
                    "round {round} cell {:?}",
                    g.cell_of_index(i)
                );
            }
            let flat: Vec<([f64; 2], f64)> =
                balls.iter().map(|(c, r)| ([c[0], c[1]], *r)).collect();
            let g = rasterize(
                ([0.0; 2], [10.0, 10.0]),
                0.1,
                &flat,
                &[],
                &limits(),
                &WorkBudget::unlimited(),
            )
            .unwrap();
            for i in 0..g.cell_count() {
                let c = g.cell_center(g.cell_of_index(i));
                let want = flat.iter().any(|&(b, r)| Shape::Ball(b, r).contains(&c));
                assert_eq!(
                    g.blocked_cells()[i],
                    want,
                    "round {round} 2D cell {:?}",
                    g.cell_of_index(i)
                );
            }
        }
    }

    /// The 10 KB request that froze the service: 200 circles of radius 3000
    /// on a 4096² grid is about 3.4e9 cells of work, refused before any.
    #[test]
    fn refuses_shapes_that_cover_too_many_cells_before_allocating() {
        let circles: Vec<[f64; 3]> = (0..200)
            .map(|i| [2048.0 + i as f64, 2048.0, 3000.0])
            .collect();
        let r = rasterize_2d(
            ([0.0; 2], [4096.0; 2]),
            1.0,
            &circles,
            &[],
            &limits(),
            &WorkBudget::unlimited(),
        );
        match r {
            Err(MapError::TooComplex { cells, limit }) => {
                assert_eq!(cells, 200 * 4096 * 4096);
                assert_eq!(limit, crate::map::DEFAULT_MAX_RASTER_CELLS);
            }
            other => panic!("{other:?}"),
        }
        // Within the limit it is rasterised.
        assert!(rasterize_2d(
            ([0.0; 2], [4096.0; 2]),
            1.0,
            &circles[..16],
            &[],
            &limits(),
            &WorkBudget::unlimited()
        )
        .is_ok());
    }

    #[test]
    fn stops_when_the_budget_runs_out() {
        let past = std::time::Instant::now() - std::time::Duration::from_millis(1);
        let r = rasterize_2d(
            ([0.0; 2], [100.0; 2]),
            1.0,
            &[[5.0, 5.0, 2.0]],
            &[],
            &limits(),
            &WorkBudget::new(Some(past), None),
        );
        assert_eq!(
            r.unwrap_err(),
            MapError::OutOfTime {
                stage: "rasterising"
            }
        );
    }

    #[test]
    fn rejects_too_large_before_allocating() {
        let l = MapLimits {
            max_cells_2d: 100,
            max_cells_3d: 1000,
            ..MapLimits::default()
        };
        assert!(rasterize_2d(
            ([0.0, 0.0], [10.0, 10.0]),
            1.0,
            &[],
            &[],
            &l,
            &WorkBudget::unlimited()
        )
        .is_ok());
        assert!(matches!(
            rasterize_2d(
                ([0.0, 0.0], [10.0, 10.1]),
                1.0,
                &[],
                &[],
                &l,
                &WorkBudget::unlimited()
            ),
            Err(MapError::TooLarge {
                cells: 110,
                limit: 100
            })
        ));
        // Would be ~1e24 cells: must fail fast without allocating.
        assert!(matches!(
            rasterize_3d(
                ([0.0; 3], [1e8; 3]),
                1.0,
                &[],
                &[],
                &l,
                &WorkBudget::unlimited()
            ),
            Err(MapError::TooLarge { .. })
        ));
        assert!(matches!(
            rasterize_2d(
                ([0.0, 0.0], [1e300, 1.0]),
                1e-300,
                &[],
                &[],
                &l,
                &WorkBudget::unlimited()
            ),
            Err(MapError::TooLarge { .. })
        ));
    }
}
