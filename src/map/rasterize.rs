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
//! visits the cells of its own bounding box, so many small obstacles are
//! cheap.

use super::{Grid, MapError, MapLimits};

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

/// Marks cells whose centres are within `[lo, hi]` on every axis and pass
/// `inside` (given the centre), visiting only that box.
fn mark_box<const D: usize>(
    grid: &mut Grid<D>,
    lo: [f64; D],
    hi: [f64; D],
    inside: impl Fn(&[f64; D]) -> bool,
) {
    let size = grid.size();
    let origin = grid.origin();
    let res = grid.resolution();
    let mut ranges = [(0usize, 0usize); D];
    for axis in 0..D {
        match axis_range(lo[axis], hi[axis], origin[axis], res, size[axis]) {
            Some(r) => ranges[axis] = r,
            None => return,
        }
    }
    let mut cell = [0usize; D];
    for (axis, r) in ranges.iter().enumerate() {
        cell[axis] = r.0;
    }
    loop {
        let centre = grid.cell_center(cell);
        if inside(&centre) {
            let mut idx = 0usize;
            let mut stride = 1usize;
            for axis in 0..D {
                idx += cell[axis] * stride;
                stride *= size[axis];
            }
            if let Some(b) = grid.blocked_cells_mut().get_mut(idx) {
                *b = true;
            }
        }
        // Odometer increment over the ranges.
        let mut axis = 0;
        loop {
            if axis == D {
                return;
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

fn mark_ball<const D: usize>(grid: &mut Grid<D>, centre: [f64; D], r: f64) {
    let mut lo = centre;
    let mut hi = centre;
    for axis in 0..D {
        lo[axis] -= r;
        hi[axis] += r;
    }
    let limit = (r + EPS) * (r + EPS);
    mark_box(grid, lo, hi, |p| {
        let d2: f64 = (0..D)
            .map(|a| (p[a] - centre[a]) * (p[a] - centre[a]))
            .sum();
        d2 <= limit
    });
}

fn mark_aabb<const D: usize>(grid: &mut Grid<D>, corner: [f64; D], extent: [f64; D]) {
    let mut hi = corner;
    for axis in 0..D {
        hi[axis] += extent[axis];
    }
    mark_box(grid, corner, hi, |p| {
        (0..D).all(|a| p[a] >= corner[a] - EPS && p[a] <= hi[a] + EPS)
    });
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
///   `limits.max_cells_2d` (checked before allocating).
pub fn rasterize_2d(
    bounds: ([f64; 2], [f64; 2]),
    resolution: f64,
    circles: &[[f64; 3]],
    rectangles: &[[f64; 4]],
    limits: &MapLimits,
) -> Result<Grid<2>, MapError> {
    for (i, c) in circles.iter().enumerate() {
        check_finite("circle", i, c)?;
        check_non_negative("circle", "radius", i, c[2])?;
    }
    for (i, r) in rectangles.iter().enumerate() {
        check_finite("rectangle", i, r)?;
        check_non_negative("rectangle", "width", i, r[2])?;
        check_non_negative("rectangle", "height", i, r[3])?;
    }
    let size = grid_size(bounds.0, bounds.1, resolution, limits)?;
    let mut grid = Grid::empty(size, resolution, bounds.0)?;
    for c in circles {
        mark_ball(&mut grid, [c[0], c[1]], c[2]);
    }
    for r in rectangles {
        mark_aabb(&mut grid, [r[0], r[1]], [r[2], r[3]]);
    }
    Ok(grid)
}

/// Rasterises 3D spheres `[x, y, z, r]` and boxes `[x, y, z, w, h, d]`
/// (lower corner and extents along x, y, z) into a grid covering `bounds`.
///
/// See the module documentation for the size and centre-inside rules.
///
/// # Errors
/// - [`MapError::Invalid`] for a non-finite number, a negative radius or
///   extent, `min >= max` on an axis, or a non-positive resolution;
/// - [`MapError::TooLarge`] when the cell count exceeds
///   `limits.max_cells_3d` (checked before allocating).
pub fn rasterize_3d(
    bounds: ([f64; 3], [f64; 3]),
    resolution: f64,
    spheres: &[[f64; 4]],
    boxes: &[[f64; 6]],
    limits: &MapLimits,
) -> Result<Grid<3>, MapError> {
    for (i, s) in spheres.iter().enumerate() {
        check_finite("sphere", i, s)?;
        check_non_negative("sphere", "radius", i, s[3])?;
    }
    for (i, b) in boxes.iter().enumerate() {
        check_finite("box", i, b)?;
        for (what, v) in ["width", "height", "depth"].iter().zip(&b[3..]) {
            check_non_negative("box", what, i, *v)?;
        }
    }
    let size = grid_size(bounds.0, bounds.1, resolution, limits)?;
    let mut grid = Grid::empty(size, resolution, bounds.0)?;
    for s in spheres {
        mark_ball(&mut grid, [s[0], s[1], s[2]], s[3]);
    }
    for b in boxes {
        mark_aabb(&mut grid, [b[0], b[1], b[2]], [b[3], b[4], b[5]]);
    }
    Ok(grid)
}

/// Rasterises balls `(centre, radius)` and boxes `(lower corner,
/// extents)` of any dimension into a grid covering `bounds`: what
/// [`rasterize_2d`] (circles, rectangles) and [`rasterize_3d`] (spheres,
/// boxes) do, for callers that hold shapes typed by a const dimension
/// (planning sessions re-rasterise their edited obstacle set with it).
///
/// # Errors
/// As [`rasterize_2d`]: a non-finite number, a negative radius or extent,
/// bad bounds or resolution ([`MapError::Invalid`]); too many cells
/// ([`MapError::TooLarge`], checked before allocating).
pub fn rasterize<const D: usize>(
    bounds: ([f64; D], [f64; D]),
    resolution: f64,
    balls: &[([f64; D], f64)],
    boxes: &[([f64; D], [f64; D])],
    limits: &MapLimits,
) -> Result<Grid<D>, MapError> {
    for (i, (centre, r)) in balls.iter().enumerate() {
        check_finite("ball", i, centre)?;
        check_finite("ball", i, &[*r])?;
        check_non_negative("ball", "radius", i, *r)?;
    }
    for (i, (corner, extent)) in boxes.iter().enumerate() {
        check_finite("box", i, corner)?;
        check_finite("box", i, extent)?;
        for v in extent {
            check_non_negative("box", "extent", i, *v)?;
        }
    }
    let size = grid_size(bounds.0, bounds.1, resolution, limits)?;
    let mut grid = Grid::empty(size, resolution, bounds.0)?;
    for (centre, r) in balls {
        mark_ball(&mut grid, *centre, *r);
    }
    for (corner, extent) in boxes {
        mark_aabb(&mut grid, *corner, *extent);
    }
    Ok(grid)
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
        let flat = rasterize_2d(bounds, 0.5, &circles, &rects, &limits()).unwrap();
        let balls: Vec<_> = circles.iter().map(|c| ([c[0], c[1]], c[2])).collect();
        let boxes: Vec<_> = rects.iter().map(|r| ([r[0], r[1]], [r[2], r[3]])).collect();
        let generic = rasterize(bounds, 0.5, &balls, &boxes, &limits()).unwrap();
        assert_eq!(generic.size(), flat.size());
        assert_eq!(generic.blocked_cells(), flat.blocked_cells());
        assert!(flat.blocked_count() > 0);

        let spheres = [[2.0, 2.0, 2.0, 1.5]];
        let cuboids = [[5.0, 1.0, 0.5, 2.0, 3.0, 1.0]];
        let bounds = ([0.0, 0.0, 0.0], [8.0, 6.0, 4.0]);
        let solid = rasterize_3d(bounds, 0.5, &spheres, &cuboids, &limits()).unwrap();
        let balls = [([2.0, 2.0, 2.0], 1.5)];
        let boxes = [([5.0, 1.0, 0.5], [2.0, 3.0, 1.0])];
        let generic = rasterize(bounds, 0.5, &balls, &boxes, &limits()).unwrap();
        assert_eq!(generic.blocked_cells(), solid.blocked_cells());
        assert!(rasterize(bounds, 0.5, &[([1.0, 1.0, 1.0], -1.0)], &[], &limits()).is_err());
    }

    #[test]
    fn size_ignores_float_noise_and_rounds_up() {
        let g = rasterize_2d(([0.0, 0.0], [100.0, 50.0]), 1.0, &[], &[], &limits()).unwrap();
        assert_eq!(g.size(), [100, 50]);
        let g = rasterize_2d(([0.0, 0.0], [1.0, 0.3]), 0.1, &[], &[], &limits()).unwrap();
        assert_eq!(g.size(), [10, 3]);
        let g = rasterize_2d(([-1.0, 2.0], [1.05, 3.0]), 0.5, &[], &[], &limits()).unwrap();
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
        assert!(inv(rasterize_2d(b, 1.0, &[[1.0, 1.0, -1.0]], &[], &l)));
        assert!(inv(rasterize_2d(b, 1.0, &[[f64::NAN, 1.0, 1.0]], &[], &l)));
        assert!(inv(rasterize_2d(b, 1.0, &[], &[[1.0, 1.0, -1.0, 1.0]], &l)));
        assert!(inv(rasterize_2d(
            b,
            1.0,
            &[],
            &[[1.0, 1.0, 1.0, f64::INFINITY]],
            &l
        )));
        assert!(inv(rasterize_2d(
            ([0.0, 5.0], [10.0, 5.0]),
            1.0,
            &[],
            &[],
            &l
        )));
        assert!(inv(rasterize_2d(
            ([0.0, f64::NAN], [10.0, 5.0]),
            1.0,
            &[],
            &[],
            &l
        )));
        assert!(inv(rasterize_2d(b, 0.0, &[], &[], &l)));
        assert!(inv(rasterize_2d(b, -1.0, &[], &[], &l)));
        assert!(matches!(
            rasterize_3d(
                ([0.0; 3], [1.0; 3]),
                1.0,
                &[],
                &[[0.0, 0.0, 0.0, 1.0, 1.0, -1.0]],
                &l
            ),
            Err(MapError::Invalid(_))
        ));
    }

    #[test]
    fn rejects_too_large_before_allocating() {
        let l = MapLimits {
            max_cells_2d: 100,
            max_cells_3d: 1000,
        };
        assert!(rasterize_2d(([0.0, 0.0], [10.0, 10.0]), 1.0, &[], &[], &l).is_ok());
        assert!(matches!(
            rasterize_2d(([0.0, 0.0], [10.0, 10.1]), 1.0, &[], &[], &l),
            Err(MapError::TooLarge {
                cells: 110,
                limit: 100
            })
        ));
        // Would be ~1e24 cells: must fail fast without allocating.
        assert!(matches!(
            rasterize_3d(([0.0; 3], [1e8; 3]), 1.0, &[], &[], &l),
            Err(MapError::TooLarge { .. })
        ));
        assert!(matches!(
            rasterize_2d(([0.0, 0.0], [1e300, 1.0]), 1e-300, &[], &[], &l),
            Err(MapError::TooLarge { .. })
        ));
    }
}
