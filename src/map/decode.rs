//! Each request map format's fields → an [`AnyGrid`]: the size and limit
//! checks made before anything large is decoded or allocated, base64
//! cells, ROS values, map_server images and rasterised obstacles, then
//! inflation by the robot radius — in one place, for every format, within
//! a [`WorkBudget`].
//!
//! The wire types (`api::map_spec`) only borrow their fields into a
//! [`MapFields`]; what the fields mean is decided here.

use base64::engine::general_purpose::{GeneralPurpose, GeneralPurposeConfig};
use base64::engine::DecodePaddingMode;
use base64::Engine;

use super::image::{decode_map_image, max_image_bytes, MapServerMeta};
use super::inflate::prepare_within;
use super::rasterize::{rasterize_2d, rasterize_3d};
use super::values::grid_from_values;
use super::{
    AnyGrid, Grid, MapError, MapLimits, MapOptions, WorkBudget, COSTMAP_UNKNOWN, MAX_CELL_COST,
};

/// Cell values as sent: a parsed array or base64 of the int8 bytes.
#[derive(Debug, Clone, Copy)]
pub enum Cells<'a> {
    /// `[0, 100, -1, …]`.
    Values(&'a [i8]),
    /// Base64 of the int8 bytes.
    Base64(&'a str),
}

/// The fields of a `grid` map.
#[derive(Debug, Clone, Copy)]
pub struct GridFields<'a> {
    /// Cells per axis (2 or 3 entries).
    pub size: &'a [u64],
    /// World units per cell.
    pub resolution: f64,
    /// Lower corner of cell 0 (default zeros).
    pub origin: Option<&'a [f64]>,
    /// `cells`, when given.
    pub cells: Option<&'a [i8]>,
    /// `cells_base64`, when given.
    pub cells_base64: Option<&'a str>,
}

/// The fields of an `occupancy_grid` map (ROS `nav_msgs/OccupancyGrid`).
#[derive(Debug, Clone, Copy)]
pub struct OccupancyFields<'a> {
    /// `info.width`.
    pub width: u64,
    /// `info.height`.
    pub height: u64,
    /// `info.resolution`.
    pub resolution: f64,
    /// `info.origin.position` (`z` ignored).
    pub position: [f64; 3],
    /// `info.origin.orientation` as `[x, y, z, w]`; must be the identity.
    pub orientation: [f64; 4],
    /// `data`.
    pub data: Cells<'a>,
}

/// Costmap values as sent: a parsed array or base64 of the uint8 bytes.
#[derive(Debug, Clone, Copy)]
pub enum CostCells<'a> {
    /// `[0, 50, 254, 255, …]`.
    Values(&'a [u8]),
    /// Base64 of the bytes.
    Base64(&'a str),
}

/// The fields of a `costmap` map (Nav2 `nav2_msgs/Costmap`).
#[derive(Debug, Clone, Copy)]
pub struct CostmapFields<'a> {
    /// `metadata.size_x`.
    pub size_x: u64,
    /// `metadata.size_y`.
    pub size_y: u64,
    /// `metadata.resolution`.
    pub resolution: f64,
    /// `metadata.origin.position` (`z` ignored).
    pub position: [f64; 3],
    /// `metadata.origin.orientation` as `[x, y, z, w]`; must be the identity.
    pub orientation: [f64; 4],
    /// `data`.
    pub data: CostCells<'a>,
}

/// The fields of an `obstacles` map.
#[derive(Debug, Clone, Copy)]
pub struct ObstacleFields<'a> {
    /// `[[min…], [max…]]`, 2 or 3 numbers per corner.
    pub bounds: &'a [Vec<f64>],
    /// World units per cell.
    pub resolution: f64,
    /// 2D `[x, y, r]`.
    pub circles: &'a [Vec<f64>],
    /// 2D `[x, y, w, h]`.
    pub rectangles: &'a [Vec<f64>],
    /// 3D `[x, y, z, r]`.
    pub spheres: &'a [Vec<f64>],
    /// 3D `[x, y, z, w, h, d]`.
    pub boxes: &'a [Vec<f64>],
}

/// A map in any request format, borrowed from the request.
#[derive(Debug, Clone)]
pub enum MapFields<'a> {
    /// `grid`.
    Grid(GridFields<'a>),
    /// `occupancy_grid`.
    OccupancyGrid(OccupancyFields<'a>),
    /// `costmap`.
    Costmap(CostmapFields<'a>),
    /// `image`: the base64 file and its map_server metadata.
    Image {
        /// Base64 of the PGM/PNG bytes.
        image_base64: &'a str,
        /// The map_server fields.
        meta: MapServerMeta,
    },
    /// `obstacles`.
    Obstacles(ObstacleFields<'a>),
}

/// Builds the grid: values → obstacles under `opts`, then inflation by
/// `opts.robot_radius`; limits are checked before decoding or allocating,
/// and `budget` between and inside the expensive steps.
///
/// # Errors
/// - [`MapError::Invalid`] for malformed input: size/cell-count mismatch,
///   bad base64, a bad image, wrong number of corner or shape coordinates,
///   non-finite numbers, rotated origins, cell values outside −1..=100, or a
///   negative/non-finite `opts.robot_radius`;
/// - [`MapError::TooLarge`] / [`MapError::TooComplex`] over `limits`;
/// - [`MapError::OutOfTime`] / [`MapError::Cancelled`] from `budget`.
pub fn decode(
    fields: &MapFields,
    opts: &MapOptions,
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<AnyGrid, MapError> {
    check_robot_radius(opts.robot_radius)?;
    let raw = decode_uninflated(fields, opts, limits, budget)?;
    budget.check("inflating")?;
    Ok(crate::map_dim!(raw, g => prepare_within(&g, opts, budget)?))
}

/// [`decode`] without the inflation (`opts.robot_radius` is ignored):
/// sessions keep this grid and inflate it after every edit.
///
/// # Errors
/// As [`decode`].
pub fn decode_uninflated(
    fields: &MapFields,
    opts: &MapOptions,
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<AnyGrid, MapError> {
    budget.check("decoding")?;
    match fields {
        MapFields::Grid(g) => grid(g, opts, limits),
        MapFields::OccupancyGrid(o) => occupancy_grid(o, opts, limits),
        MapFields::Costmap(c) => costmap(c, opts, limits),
        MapFields::Image { image_base64, meta } => image(image_base64, meta, opts, limits),
        MapFields::Obstacles(o) => obstacles(o, limits, budget),
    }
}

/// The value the map was sent with at row-major cell `index` (x fastest,
/// as in the grid built from it), or `None` for `obstacles` maps (no
/// values) and indices outside the map. For messages only: a base64 map is
/// decoded around the one cell, an image map is decoded again.
pub fn value_at(fields: &MapFields, limits: &MapLimits, index: usize) -> Option<i8> {
    let from_cells = |cells: Cells| match cells {
        Cells::Values(v) => v.get(index).copied(),
        Cells::Base64(text) => {
            // Each 4 characters hold 3 bytes.
            let chunk = text.get(index / 3 * 4..(index / 3 * 4 + 4).min(text.len()))?;
            B64.decode(chunk).ok()?.get(index % 3).map(|&b| b as i8)
        }
    };
    match fields {
        MapFields::Grid(g) => match (g.cells, g.cells_base64) {
            (Some(c), None) => from_cells(Cells::Values(c)),
            (None, Some(b)) => from_cells(Cells::Base64(b)),
            _ => None,
        },
        MapFields::OccupancyGrid(o) => from_cells(o.data),
        // Costmap values do not fit the ROS scale of the messages.
        MapFields::Costmap(_) => None,
        MapFields::Image { image_base64, meta } => {
            let bytes = B64.decode(image_base64).ok()?;
            let (_, values) = decode_map_image(&bytes, meta, limits).ok()?;
            values.get(index).copied()
        }
        MapFields::Obstacles(_) => None,
    }
}

/// The robot radius must be a finite number ≥ 0.
///
/// # Errors
/// [`MapError::Invalid`] otherwise.
fn check_robot_radius(radius: f64) -> Result<(), MapError> {
    if radius.is_finite() && radius >= 0.0 {
        Ok(())
    } else {
        Err(MapError::Invalid(format!(
            "robot_radius must be a finite number >= 0, got {radius}"
        )))
    }
}

/// Standard alphabet, padding optional.
const B64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
);

/// The longest base64 text that can decode to `bytes` bytes (padded).
fn b64_len_for(bytes: u64) -> u64 {
    bytes.div_ceil(3).saturating_mul(4)
}

/// Decodes base64 of exactly `cells` int8 values; the text length is
/// checked before decoding.
fn decode_cells_b64(text: &str, cells: u64, field: &str) -> Result<Vec<i8>, MapError> {
    let max = b64_len_for(cells);
    if text.len() as u64 > max {
        return Err(MapError::Invalid(format!(
            "{field} has {} characters but {cells} cells need at most {max}",
            text.len()
        )));
    }
    let bytes = B64
        .decode(text)
        .map_err(|e| MapError::Invalid(format!("{field} is not valid base64: {e}")))?;
    if bytes.len() as u64 != cells {
        return Err(MapError::Invalid(format!(
            "{field} decodes to {} values but the map has {cells} cells",
            bytes.len()
        )));
    }
    Ok(bytes.into_iter().map(|b| b as i8).collect())
}

/// Product of sizes; overflow counts as too large for dimension `dim`.
fn checked_cells(size: &[u64], dim: usize, limits: &MapLimits) -> Result<u64, MapError> {
    let cells = size
        .iter()
        .try_fold(1u64, |acc, &s| acc.checked_mul(s))
        .unwrap_or(u64::MAX);
    limits.check(dim, cells)?;
    Ok(cells)
}

fn to_usize(v: u64) -> Result<usize, MapError> {
    usize::try_from(v).map_err(|_| MapError::Invalid(format!("size {v} does not fit in memory")))
}

fn finite(name: &str, v: &[f64]) -> Result<(), MapError> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(MapError::Invalid(format!(
            "{name} must be finite numbers, got {v:?}"
        )));
    }
    Ok(())
}

/// Converts shape lists with arity checks.
fn shapes<const N: usize>(
    kind: &str,
    form: &str,
    list: &[Vec<f64>],
) -> Result<Vec<[f64; N]>, MapError> {
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            <[f64; N]>::try_from(s.as_slice()).map_err(|_| {
                MapError::Invalid(format!(
                    "{kind} {i} has {} numbers, expected {N}: {form}",
                    s.len()
                ))
            })
        })
        .collect()
}

/// The values of `cells`, decoding base64 into `scratch`.
fn values_of<'v>(
    cells: Cells<'v>,
    count: u64,
    field: &str,
    scratch: &'v mut Vec<i8>,
) -> Result<&'v [i8], MapError> {
    match cells {
        Cells::Values(v) => Ok(v),
        Cells::Base64(b) => {
            *scratch = decode_cells_b64(b, count, field)?;
            Ok(scratch)
        }
    }
}

fn sized<const D: usize>(size: &[u64]) -> Result<[usize; D], MapError> {
    let mut out = [0usize; D];
    for (o, &s) in out.iter_mut().zip(size) {
        *o = to_usize(s)?;
    }
    Ok(out)
}

fn grid(g: &GridFields, opts: &MapOptions, limits: &MapLimits) -> Result<AnyGrid, MapError> {
    let dim = g.size.len();
    if dim != 2 && dim != 3 {
        return Err(MapError::Invalid(format!(
            "grid size must have 2 or 3 entries, got {dim}"
        )));
    }
    let cells = checked_cells(g.size, dim, limits)?;
    let origin = match g.origin {
        None => vec![0.0; dim],
        Some(o) if o.len() == dim => o.to_vec(),
        Some(o) => {
            return Err(MapError::Invalid(format!(
                "grid origin has {} numbers but the size has {dim}",
                o.len()
            )))
        }
    };
    finite("grid origin", &origin)?;
    let source = match (g.cells, g.cells_base64) {
        (Some(c), None) => Cells::Values(c),
        (None, Some(b)) => Cells::Base64(b),
        (Some(_), Some(_)) => {
            return Err(MapError::Invalid(
                "grid has both cells and cells_base64; give exactly one".into(),
            ))
        }
        (None, None) => return Err(MapError::Invalid("grid needs cells or cells_base64".into())),
    };
    let mut scratch = Vec::new();
    let values = values_of(source, cells, "cells_base64", &mut scratch)?;
    if values.len() as u64 != cells {
        return Err(MapError::Invalid(format!(
            "grid has {} cells but size {:?} needs {cells}",
            values.len(),
            g.size
        )));
    }
    if dim == 2 {
        let origin = [origin[0], origin[1]];
        let grid = grid_from_values(sized::<2>(g.size)?, g.resolution, origin, values, opts)?;
        Ok(AnyGrid::D2(grid))
    } else {
        let origin = [origin[0], origin[1], origin[2]];
        let grid = grid_from_values(sized::<3>(g.size)?, g.resolution, origin, values, opts)?;
        Ok(AnyGrid::D3(grid))
    }
}

/// A ROS map origin must be finite and unrotated.
fn check_origin(field: &str, p: &[f64; 3], q: &[f64; 4]) -> Result<(), MapError> {
    finite(&format!("{field}.orientation"), q)?;
    if q[0].abs() > 1e-9
        || q[1].abs() > 1e-9
        || q[2].abs() > 1e-9
        || (q[3].abs() - 1.0).abs() > 1e-9
    {
        return Err(MapError::Invalid(format!(
            "rotated map origins are not supported; {field}.orientation must be the \
             identity quaternion, got (x {}, y {}, z {}, w {})",
            q[0], q[1], q[2], q[3]
        )));
    }
    finite(&format!("{field}.position"), p)
}

/// A Nav2 costmap: values at or above `opts.lethal_cost` are obstacles,
/// 255 (unknown) too unless `opts.allow_unknown` (then free at cost 0),
/// and every other value is the cell's traversal cost.
fn costmap(c: &CostmapFields, opts: &MapOptions, limits: &MapLimits) -> Result<AnyGrid, MapError> {
    check_origin("metadata.origin", &c.position, &c.orientation)?;
    let cells = checked_cells(&[c.size_x, c.size_y], 2, limits)?;
    let decoded;
    let values: &[u8] = match c.data {
        CostCells::Values(v) => v,
        CostCells::Base64(text) => {
            let raw = decode_cells_b64(text, cells, "data")?;
            decoded = raw.into_iter().map(|b| b as u8).collect::<Vec<u8>>();
            &decoded
        }
    };
    if values.len() as u64 != cells {
        return Err(MapError::Invalid(format!(
            "costmap data has {} values but size_x·size_y is {cells}",
            values.len()
        )));
    }
    let blocked: Vec<bool> = values
        .iter()
        .map(|&v| match v {
            COSTMAP_UNKNOWN => !opts.allow_unknown,
            v => v >= opts.lethal_cost,
        })
        .collect();
    let costs: Vec<u8> = values
        .iter()
        .zip(&blocked)
        .map(|(&v, &b)| {
            if b || v == COSTMAP_UNKNOWN {
                0
            } else {
                v.min(MAX_CELL_COST)
            }
        })
        .collect();
    let size = [to_usize(c.size_x)?, to_usize(c.size_y)?];
    let origin = [c.position[0], c.position[1]];
    let grid = Grid::from_blocked(size, c.resolution, origin, blocked)?.with_costs(costs)?;
    Ok(AnyGrid::D2(grid))
}

fn occupancy_grid(
    o: &OccupancyFields,
    opts: &MapOptions,
    limits: &MapLimits,
) -> Result<AnyGrid, MapError> {
    check_origin("info.origin", &o.position, &o.orientation)?;
    let p = o.position;
    let cells = checked_cells(&[o.width, o.height], 2, limits)?;
    let mut scratch = Vec::new();
    let values = values_of(o.data, cells, "data", &mut scratch)?;
    if values.len() as u64 != cells {
        return Err(MapError::Invalid(format!(
            "occupancy grid data has {} values but width·height is {cells}",
            values.len()
        )));
    }
    let size = [to_usize(o.width)?, to_usize(o.height)?];
    let grid: Grid<2> = grid_from_values(size, o.resolution, [p[0], p[1]], values, opts)?;
    Ok(AnyGrid::D2(grid))
}

fn image(
    image_base64: &str,
    meta: &MapServerMeta,
    opts: &MapOptions,
    limits: &MapLimits,
) -> Result<AnyGrid, MapError> {
    let max = b64_len_for(max_image_bytes(limits));
    if image_base64.len() as u64 > max {
        return Err(MapError::Invalid(format!(
            "image_base64 has {} characters, more than a map within the limits can need ({max})",
            image_base64.len()
        )));
    }
    let bytes = B64
        .decode(image_base64)
        .map_err(|e| MapError::Invalid(format!("image_base64 is not valid base64: {e}")))?;
    let (size, values) = decode_map_image(&bytes, meta, limits)?;
    drop(bytes);
    let origin = [meta.origin[0], meta.origin[1]];
    let grid = grid_from_values(size, meta.resolution, origin, &values, opts)?;
    Ok(AnyGrid::D2(grid))
}

fn obstacles(
    o: &ObstacleFields,
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<AnyGrid, MapError> {
    let [lo, hi] = o.bounds else {
        return Err(MapError::Invalid(format!(
            "obstacles bounds must be [[min…], [max…]], got {} corners",
            o.bounds.len()
        )));
    };
    finite("obstacles bounds", lo)?;
    finite("obstacles bounds", hi)?;
    match (lo.as_slice(), hi.as_slice()) {
        (&[x0, y0], &[x1, y1]) => {
            if !(o.spheres.is_empty() && o.boxes.is_empty()) {
                return Err(MapError::Invalid(
                    "2D obstacles (2-number bounds) cannot have spheres or boxes".into(),
                ));
            }
            let circles = shapes::<3>("circle", "[x, y, r]", o.circles)?;
            let rects = shapes::<4>("rectangle", "[x, y, w, h]", o.rectangles)?;
            let bounds = ([x0, y0], [x1, y1]);
            let grid = rasterize_2d(bounds, o.resolution, &circles, &rects, limits, budget)?;
            Ok(AnyGrid::D2(grid))
        }
        (&[x0, y0, z0], &[x1, y1, z1]) => {
            if !(o.circles.is_empty() && o.rectangles.is_empty()) {
                return Err(MapError::Invalid(
                    "3D obstacles (3-number bounds) cannot have circles or rectangles".into(),
                ));
            }
            let spheres = shapes::<4>("sphere", "[x, y, z, r]", o.spheres)?;
            let boxes = shapes::<6>("box", "[x, y, z, w, h, d]", o.boxes)?;
            let bounds = ([x0, y0, z0], [x1, y1, z1]);
            let grid = rasterize_3d(bounds, o.resolution, &spheres, &boxes, limits, budget)?;
            Ok(AnyGrid::D3(grid))
        }
        _ => Err(MapError::Invalid(format!(
            "obstacles bounds corners must both have 2 or both have 3 numbers, got {} and {}",
            lo.len(),
            hi.len()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_at_reads_arrays_and_base64_around_one_cell() {
        let values: Vec<i8> = vec![0, -1, 100, 50, -1, 7, 0];
        let text = B64.encode(values.iter().map(|&v| v as u8).collect::<Vec<u8>>());
        let grid = |cells, b64| {
            MapFields::Grid(GridFields {
                size: &[7, 1],
                resolution: 1.0,
                origin: None,
                cells,
                cells_base64: b64,
            })
        };
        let limits = MapLimits::default();
        for (i, &v) in values.iter().enumerate() {
            assert_eq!(value_at(&grid(Some(&values), None), &limits, i), Some(v));
            assert_eq!(
                value_at(&grid(None, Some(&text)), &limits, i),
                Some(v),
                "cell {i}"
            );
        }
        assert_eq!(value_at(&grid(Some(&values), None), &limits, 7), None);
        assert_eq!(value_at(&grid(None, Some(&text)), &limits, 9), None);
    }
}
