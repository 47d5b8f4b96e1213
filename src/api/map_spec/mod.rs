//! The `"map"` object of a plan request: four JSON map formats, internally
//! tagged by `"format"`, and their conversion to an [`AnyGrid`].
//!
//! | `format` | shape |
//! |---|---|
//! | `grid` | `{"size":[w,h(,d)],"resolution":1.0,"origin":[..],"cells":[..]}` or `"cells_base64"` |
//! | `occupancy_grid` | ROS `nav_msgs/OccupancyGrid` as rosbridge serialises it |
//! | `image` | a base64 PGM/PNG plus map_server fields, or plus `"yaml"` |
//! | `obstacles` | `bounds`, `resolution` and circles/rectangles or spheres/boxes |
//!
//! Conventions shared by all formats:
//! - cells are row-major with **x fastest** and **y up**: value `i` is cell
//!   `(i % w, i / w)` (3D: `(i % w, (i / w) % h, i / (w·h))`), and cell
//!   `(0, 0)` sits at `origin` (its lower-left corner);
//! - cell values are ROS occupancy values, interpreted by
//!   [`crate::map::values::grid_from_values`] with the caller's
//!   [`MapOptions`] (threshold, unknown handling); obstacles are then
//!   inflated by `MapOptions::robot_radius`;
//! - [`MapLimits`] are checked from the declared sizes before cell arrays
//!   are decoded or allocated (note that a JSON `cells`/`data` array has
//!   already been parsed by then: large maps should use the base64 forms,
//!   and request bodies should be size-limited by the transport).
//!
//! `occupancy_grid` details: `header`, `info.map_load_time` and any other
//! extra fields are accepted and ignored. `info.origin.position.z` is
//! ignored. A non-identity `orientation` (|x|, |y| or |z| > 1e-9, or
//! ||w| − 1| > 1e-9) is rejected. rosbridge only base64-encodes `uint8[]` and
//! `char[]` fields, so `int8[] data` normally arrives as a JSON array of
//! numbers; a base64 string of the int8 bytes is accepted as well.
//!
//! `image` defaults: `origin` `[0, 0, 0]`, `negate` 0, `occupied_thresh`
//! 0.65, `free_thresh` 0.25, `mode` `trinary`; `resolution` is required (see
//! [`crate::map::image`] for the pixel semantics). With `"yaml"`, the fields
//! come from the YAML text (its `image` key is ignored) and the separate
//! fields must be absent.
//!
//! `obstacles`: `bounds` is `[[min…], [max…]]` with 2 or 3 numbers per corner,
//! which fixes the dimension; rectangles are `[x, y, w, h]` (lower-left
//! corner, width, height) and boxes `[x, y, z, w, h, d]` (see
//! [`crate::map::rasterize`]).

mod de;

use serde::{Deserialize, Serialize};

use crate::api::integral;
use crate::api::maps::MapRef;
use crate::api::pose::DEFAULT_MAP_FRAME;
use crate::map::decode::{
    self, Cells, CostCells, CostmapFields, GridFields, MapFields, ObstacleFields, OccupancyFields,
};
use crate::map::image::{MapMode, MapServerMeta, NegateFlag};
use crate::map::{AnyGrid, MapError, MapLimits, MapOptions, WorkBudget};

// `Deserialize` is in `de` (one pass, no untyped buffer), `Serialize`
// below (a stored map's reference has no `format`).
/// A map in one of the supported request formats, or a reference to a
/// stored one.
#[derive(Debug, Clone, PartialEq, utoipa::ToSchema)]
pub enum MapSpec {
    /// Raw ROS values on a 2D or 3D grid.
    Grid(GridSpec),
    /// A ROS `nav_msgs/OccupancyGrid` (rosbridge JSON).
    OccupancyGrid(OccupancyGridSpec),
    /// A Nav2 costmap (`nav2_msgs/Costmap`, rosbridge JSON): costs 0–252,
    /// 253 inscribed, 254 lethal, 255 unknown.
    Costmap(CostmapSpec),
    /// A map_server image (PGM/PNG) and its metadata.
    Image(ImageSpec),
    /// Geometric obstacles rasterised onto a grid.
    Obstacles(ObstaclesSpec),
    /// `{"id": …}`: a map stored with `PUT /v1/maps/{id}`, resolved by the
    /// engine before anything reads the map.
    Stored(MapRef),
}

/// The derived form of the inline formats (`format` tag first).
#[derive(Serialize)]
#[serde(tag = "format", rename_all = "snake_case")]
enum TaggedRef<'a> {
    Grid(&'a GridSpec),
    OccupancyGrid(&'a OccupancyGridSpec),
    Costmap(&'a CostmapSpec),
    Image(&'a ImageSpec),
    Obstacles(&'a ObstaclesSpec),
}

impl Serialize for MapSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MapSpec::Grid(g) => TaggedRef::Grid(g).serialize(s),
            MapSpec::OccupancyGrid(o) => TaggedRef::OccupancyGrid(o).serialize(s),
            MapSpec::Costmap(c) => TaggedRef::Costmap(c).serialize(s),
            MapSpec::Image(i) => TaggedRef::Image(i).serialize(s),
            MapSpec::Obstacles(o) => TaggedRef::Obstacles(o).serialize(s),
            MapSpec::Stored(r) => r.serialize(s),
        }
    }
}

fn default_resolution() -> f64 {
    1.0
}

/// `{"format":"grid", …}`: explicit cell values, 2D or 3D. Give exactly one
/// of `cells` and `cells_base64`. Cells are row-major with x fastest and y
/// up: value `i` is cell `(i % w, i / w)` (3D: `(i % w, (i / w) % h,
/// i / (w·h))`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Cells per axis: `[w, h]` or `[w, h, d]`.
    #[schema(min_items = 2, max_items = 3, example = json!([20, 15]))]
    #[serde(deserialize_with = "integral::vec")]
    pub size: Vec<u64>,
    /// World units per cell (default 1).
    #[serde(default = "default_resolution")]
    #[schema(default = 1.0, exclusive_minimum = 0.0)]
    pub resolution: f64,
    /// Lower corner of cell 0 (default zeros).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Vec<f64>>,
    /// ROS values (−1, 0–100), row-major, x fastest.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option_vec"
    )]
    pub cells: Option<Vec<i8>>,
    /// The same values as base64 of the int8 bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells_base64: Option<String>,
}

/// `{"format":"occupancy_grid", …}`: ROS `nav_msgs/OccupancyGrid` as
/// rosbridge serialises it; `header` and other extra fields are ignored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct OccupancyGridSpec {
    /// `std_msgs/Header`: its `frame_id` is the map's frame (default
    /// `map`), which `PoseStamped` ends must name; the rest is ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<serde_json::Value>,
    /// `nav_msgs/MapMetaData`.
    pub info: MapMetaData,
    /// ROS values, row-major, x fastest, y up.
    pub data: OccupancyData,
}

/// ROS `nav_msgs/MapMetaData`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MapMetaData {
    /// Ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_load_time: Option<serde_json::Value>,
    /// Metres per cell.
    pub resolution: f64,
    /// Cells along x.
    #[serde(deserialize_with = "integral::value")]
    pub width: u64,
    /// Cells along y.
    #[serde(deserialize_with = "integral::value")]
    pub height: u64,
    /// Pose of cell (0, 0)'s lower-left corner.
    pub origin: Pose,
}

/// ROS `geometry_msgs/Pose` as a map's origin (lenient: every number
/// defaults). Named `MapOrigin` in the OpenAPI document, apart from the
/// strict `Pose` of a `PoseStamped` end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = MapOrigin)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation; must be the identity.
    #[serde(default)]
    pub orientation: Quaternion,
}

/// ROS `geometry_msgs/Point` of a map's origin (`MapOriginPoint` in the
/// OpenAPI document).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = MapOriginPoint)]
pub struct Point {
    /// x.
    #[serde(default)]
    pub x: f64,
    /// y.
    #[serde(default)]
    pub y: f64,
    /// z (ignored).
    #[serde(default)]
    pub z: f64,
}

/// ROS `geometry_msgs/Quaternion` of a map's origin (`MapOriginQuaternion`
/// in the OpenAPI document).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = MapOriginQuaternion)]
pub struct Quaternion {
    /// x.
    #[serde(default)]
    pub x: f64,
    /// y.
    #[serde(default)]
    pub y: f64,
    /// z.
    #[serde(default)]
    pub z: f64,
    /// w.
    #[serde(default = "default_resolution")]
    #[schema(default = 1.0)]
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `{"format":"costmap", …}`: a Nav2 `nav2_msgs/Costmap` as rosbridge
/// serialises it; `header` gives the frame, other extra fields are
/// ignored. Values: 0 free, 1–252 traversal cost, 253 inscribed, 254
/// lethal, 255 unknown. Cells at or above `params.lethal_threshold`
/// (default 253) are obstacles; 255 is an obstacle unless
/// `params.allow_unknown` (then free at cost 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CostmapSpec {
    /// `std_msgs/Header`: its `frame_id` is the map's frame (default
    /// `map`); the rest is ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<serde_json::Value>,
    /// `nav2_msgs/CostmapMetaData`.
    pub metadata: CostmapMetaData,
    /// Costs, row-major, x fastest, y up.
    pub data: CostmapData,
}

/// `nav2_msgs/CostmapMetaData`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CostmapMetaData {
    /// Ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_load_time: Option<serde_json::Value>,
    /// Ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub update_time: Option<serde_json::Value>,
    /// Ignored (e.g. `master`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layer: Option<String>,
    /// Metres per cell.
    pub resolution: f64,
    /// Cells along x.
    #[serde(deserialize_with = "integral::value")]
    pub size_x: u64,
    /// Cells along y.
    #[serde(deserialize_with = "integral::value")]
    pub size_y: u64,
    /// Pose of cell (0, 0)'s lower-left corner.
    pub origin: Pose,
}

// `Deserialize` is in `de`.
/// `Costmap.data`: a JSON array of 0–255 or a base64 string of the bytes.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum CostmapData {
    /// `[0, 50, 254, 255, …]`.
    Values(Vec<u8>),
    /// Base64 of the uint8 bytes.
    Base64(String),
}

// `Deserialize` is in `de`.
/// `OccupancyGrid.data`: a JSON array or a base64 string of the int8 bytes.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum OccupancyData {
    /// `[0, 100, -1, …]`.
    Values(Vec<i8>),
    /// Base64 of the int8 bytes.
    Base64(String),
}

/// `{"format":"image", …}`: a map_server image (PGM or PNG, base64) with
/// its metadata, either as separate fields or as the map_server YAML text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// Base64 of the PGM (P5/P2) or PNG file bytes.
    pub image_base64: String,
    /// map_server YAML text, instead of the separate fields below.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaml: Option<String>,
    /// Metres per pixel (required without `yaml`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<f64>,
    /// `[x, y, yaw]` (or `[x, y]`); default zeros; yaw must be 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Vec<f64>>,
    /// 0/1 or false/true; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<NegateFlagSchema>)]
    pub negate: Option<NegateFlag>,
    /// Default 0.65.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = 0.65)]
    pub occupied_thresh: Option<f64>,
    /// Default 0.25.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = 0.25)]
    pub free_thresh: Option<f64>,
    /// Default trinary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<MapModeSchema>)]
    pub mode: Option<MapMode>,
}

// The wire schema of `map::image::MapMode` (the map module has no OpenAPI
// derives); never built or deserialised itself. Its doc is the schema's
// description.
/// How pixel shades become occupancy values (map_server's `mode`).
#[derive(utoipa::ToSchema)]
#[schema(as = MapMode)]
#[serde(rename_all = "lowercase")]
pub enum MapModeSchema {
    /// Occupied (100), free (0) or unknown (−1) by the two thresholds.
    Trinary,
    /// Like trinary at the ends, linear 0–100 in between; non-opaque → −1.
    Scale,
    /// The pixel value itself (0–100), −1 above 100.
    Raw,
}

// The wire schema of `map::image::NegateFlag`, as above.
/// map_server's `negate`, written either as 0/1 or as false/true.
#[derive(utoipa::ToSchema)]
#[schema(as = NegateFlag)]
#[serde(untagged)]
pub enum NegateFlagSchema {
    /// `true` / `false`.
    Bool(bool),
    /// `0` / `1`.
    Int(i64),
}

/// `{"format":"obstacles", …}`: shapes rasterised onto a grid. `bounds` fixes
/// the dimension: circles and rectangles for 2D, spheres and boxes for 3D.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesSpec {
    /// `[[xmin, ymin(, zmin)], [xmax, ymax(, zmax)]]`.
    pub bounds: Vec<Vec<f64>>,
    /// World units per cell (default 1).
    #[serde(default = "default_resolution")]
    #[schema(default = 1.0, exclusive_minimum = 0.0)]
    pub resolution: f64,
    /// 2D: `[x, y, r]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub circles: Vec<Vec<f64>>,
    /// 2D: `[x, y, w, h]`, lower-left corner, width, height.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rectangles: Vec<Vec<f64>>,
    /// 3D: `[x, y, z, r]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spheres: Vec<Vec<f64>>,
    /// 3D: `[x, y, z, w, h, d]`, lower corner and extents.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boxes: Vec<Vec<f64>>,
}

impl OccupancyData {
    fn cells(&self) -> Cells<'_> {
        match self {
            OccupancyData::Values(v) => Cells::Values(v),
            OccupancyData::Base64(b) => Cells::Base64(b),
        }
    }
}

impl ImageSpec {
    /// The metadata from `yaml` or from the separate fields.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when both or neither source is usable, or the
    /// metadata is invalid.
    pub fn meta(&self) -> Result<MapServerMeta, MapError> {
        let separate = self.resolution.is_some()
            || self.origin.is_some()
            || self.negate.is_some()
            || self.occupied_thresh.is_some()
            || self.free_thresh.is_some()
            || self.mode.is_some();
        match &self.yaml {
            Some(_) if separate => Err(MapError::Invalid(
                "image map has both yaml and separate map_server fields; give one".into(),
            )),
            Some(y) => MapServerMeta::from_yaml(y),
            None => MapServerMeta::from_parts(
                None,
                self.resolution,
                self.origin.as_deref(),
                self.negate,
                self.occupied_thresh,
                self.free_thresh,
                self.mode,
            ),
        }
    }
}

impl MapSpec {
    /// The map's frame: an `occupancy_grid`'s `header.frame_id` when it
    /// names one, otherwise `map` (ROS's global frame). `PoseStamped` ends
    /// must be in it.
    pub fn frame_id(&self) -> &str {
        match self {
            MapSpec::OccupancyGrid(OccupancyGridSpec { header, .. })
            | MapSpec::Costmap(CostmapSpec { header, .. }) => header
                .as_ref()
                .and_then(|h| h.get("frame_id"))
                .and_then(|f| f.as_str())
                .filter(|f| !f.is_empty())
                .unwrap_or(DEFAULT_MAP_FRAME),
            _ => DEFAULT_MAP_FRAME,
        }
    }

    /// The cells the map says it has, before decoding it (`None` for an
    /// `image`, whose size is in the file): the product of `size`, of
    /// `info.width · info.height`, or of the `obstacles` bounds over the
    /// resolution, saturating. For admission checks; decoding checks the
    /// real size.
    pub fn declared_cells(&self) -> Option<u64> {
        let product =
            |sizes: &mut dyn Iterator<Item = u64>| sizes.fold(1u64, |acc, s| acc.saturating_mul(s));
        match self {
            MapSpec::Grid(g) => Some(product(&mut g.size.iter().copied())),
            MapSpec::OccupancyGrid(o) => Some(o.info.width.saturating_mul(o.info.height)),
            MapSpec::Costmap(c) => Some(c.metadata.size_x.saturating_mul(c.metadata.size_y)),
            MapSpec::Image(_) | MapSpec::Stored(_) => None,
            MapSpec::Obstacles(o) => {
                let [lo, hi] = o.bounds.as_slice() else {
                    return None;
                };
                let per_axis = lo.iter().zip(hi).map(|(a, b)| {
                    let n = ((b - a) / o.resolution).ceil();
                    if n.is_finite() && n >= 1.0 {
                        n.min(u64::MAX as f64) as u64
                    } else {
                        1
                    }
                });
                Some(product(&mut per_axis.into_iter()))
            }
        }
    }

    /// The map's fields, borrowed, for [`crate::map::decode`].
    ///
    /// # Errors
    /// [`MapError::Invalid`] for `image` metadata that [`ImageSpec::meta`]
    /// rejects.
    pub fn fields(&self) -> Result<MapFields<'_>, MapError> {
        Ok(match self {
            MapSpec::Grid(g) => MapFields::Grid(GridFields {
                size: &g.size,
                resolution: g.resolution,
                origin: g.origin.as_deref(),
                cells: g.cells.as_deref(),
                cells_base64: g.cells_base64.as_deref(),
            }),
            MapSpec::OccupancyGrid(o) => {
                let (p, q) = (o.info.origin.position, o.info.origin.orientation);
                MapFields::OccupancyGrid(OccupancyFields {
                    width: o.info.width,
                    height: o.info.height,
                    resolution: o.info.resolution,
                    position: [p.x, p.y, p.z],
                    orientation: [q.x, q.y, q.z, q.w],
                    data: o.data.cells(),
                })
            }
            MapSpec::Costmap(c) => {
                let (p, q) = (c.metadata.origin.position, c.metadata.origin.orientation);
                MapFields::Costmap(CostmapFields {
                    size_x: c.metadata.size_x,
                    size_y: c.metadata.size_y,
                    resolution: c.metadata.resolution,
                    position: [p.x, p.y, p.z],
                    orientation: [q.x, q.y, q.z, q.w],
                    data: match &c.data {
                        CostmapData::Values(v) => CostCells::Values(v),
                        CostmapData::Base64(b) => CostCells::Base64(b),
                    },
                })
            }
            MapSpec::Image(i) => MapFields::Image {
                image_base64: &i.image_base64,
                meta: i.meta()?,
            },
            MapSpec::Stored(r) => {
                return Err(MapError::Invalid(format!(
                    "stored map {:?} must be resolved before it is read",
                    r.id
                )))
            }
            MapSpec::Obstacles(o) => MapFields::Obstacles(ObstacleFields {
                bounds: &o.bounds,
                resolution: o.resolution,
                circles: &o.circles,
                rectangles: &o.rectangles,
                spheres: &o.spheres,
                boxes: &o.boxes,
            }),
        })
    }

    /// Builds the (inflated) grid with [`crate::map::decode::decode`] and no
    /// time budget.
    ///
    /// # Errors
    /// As [`crate::map::decode::decode`].
    pub fn to_grid(&self, opts: &MapOptions, limits: &MapLimits) -> Result<AnyGrid, MapError> {
        self.to_grid_within(opts, limits, &WorkBudget::unlimited())
    }

    /// [`MapSpec::to_grid`] within `budget`.
    ///
    /// # Errors
    /// As [`crate::map::decode::decode`].
    pub fn to_grid_within(
        &self,
        opts: &MapOptions,
        limits: &MapLimits,
        budget: &WorkBudget,
    ) -> Result<AnyGrid, MapError> {
        decode::decode(&self.fields()?, opts, limits, budget)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::image::tests::{p5, png_bytes};
    use crate::map::Grid;
    use base64::Engine;
    use serde_json::json;

    fn parse(v: serde_json::Value) -> MapSpec {
        serde_json::from_value(v).unwrap()
    }

    fn build(v: serde_json::Value) -> Result<AnyGrid, MapError> {
        parse(v).to_grid(&MapOptions::default(), &MapLimits::default())
    }

    fn g2(r: Result<AnyGrid, MapError>) -> Grid<2> {
        match r.unwrap() {
            AnyGrid::D2(g) => g,
            AnyGrid::D3(_) => panic!("expected 2D"),
        }
    }

    fn g3(r: Result<AnyGrid, MapError>) -> Grid<3> {
        match r.unwrap() {
            AnyGrid::D3(g) => g,
            AnyGrid::D2(_) => panic!("expected 3D"),
        }
    }

    fn invalid(r: Result<AnyGrid, MapError>) -> String {
        match r {
            Err(MapError::Invalid(m)) => m,
            other => panic!("expected Invalid, got {other:?}"),
        }
    }

    fn too_large(r: Result<AnyGrid, MapError>) {
        assert!(matches!(r, Err(MapError::TooLarge { .. })), "{r:?}");
    }

    fn b64(bytes: &[u8]) -> String {
        base64::engine::general_purpose::STANDARD.encode(bytes)
    }

    fn round_trip(spec: &MapSpec) {
        let text = serde_json::to_string(spec).unwrap();
        let back: MapSpec = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, spec);
    }

    #[test]
    fn grid_2d_is_x_fastest_y_up() {
        let spec = parse(json!({
            "format": "grid", "size": [3, 2], "resolution": 0.5, "origin": [1.0, -1.0],
            "cells": [0, 100, 0, -1, 0, 64]
        }));
        round_trip(&spec);
        let g = g2(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.size(), [3, 2]);
        assert!(g.is_blocked([1, 0]));
        assert!(g.is_blocked([0, 1]), "unknown blocks by default");
        assert!(!g.is_blocked([2, 1]), "64 < 65");
        assert_eq!(g.blocked_count(), 2);
        // Cell (0, 1) is the upper-left one: world y above the origin.
        assert_eq!(g.cell_center([0, 1]), [1.25, -0.25]);
    }

    #[test]
    fn grid_defaults_binary_and_allow_unknown() {
        let v = json!({"format": "grid", "size": [2, 2], "cells": [0, 1, -1, 0]});
        let g = g2(build(v.clone()));
        assert_eq!(g.resolution(), 1.0);
        assert_eq!(g.origin(), [0.0, 0.0]);
        assert_eq!(g.blocked_cells(), &[false, false, true, false]);
        let binary = MapOptions {
            occupied_threshold: 1,
            ..MapOptions::default()
        };
        let g = g2(parse(v.clone()).to_grid(&binary, &MapLimits::default()));
        assert_eq!(g.blocked_cells(), &[false, true, true, false]);
        let lenient = MapOptions {
            occupied_threshold: 1,
            allow_unknown: true,
            ..MapOptions::default()
        };
        let g = g2(parse(v).to_grid(&lenient, &MapLimits::default()));
        assert_eq!(g.blocked_cells(), &[false, true, false, false]);
    }

    #[test]
    fn grid_3d_base64() {
        let mut cells = vec![0u8; 4 * 3 * 2];
        cells[1 + 4 * 2 + 12] = 100;
        cells[0] = 0xff; // −1
        let spec = parse(json!({
            "format": "grid", "size": [4, 3, 2], "origin": [0, 0, 10],
            "cells_base64": b64(&cells)
        }));
        round_trip(&spec);
        let g = g3(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert!(g.is_blocked([1, 2, 1]) && g.is_blocked([0, 0, 0]));
        assert_eq!(g.blocked_count(), 2);
        assert_eq!(g.origin(), [0.0, 0.0, 10.0]);
        // Unpadded base64 is accepted too.
        let unpadded = b64(&cells[..22]).trim_end_matches('=').to_string();
        assert!(
            build(json!({"format": "grid", "size": [11, 2], "cells_base64": unpadded})).is_ok()
        );
    }

    #[test]
    fn grid_robot_radius_inflates() {
        let mut cells = vec![0i8; 49];
        cells[3 + 7 * 3] = 100;
        let spec =
            parse(json!({"format": "grid", "size": [7, 7], "resolution": 0.1, "cells": cells}));
        let opts = MapOptions {
            robot_radius: 0.2,
            ..MapOptions::default()
        };
        let g = g2(spec.to_grid(&opts, &MapLimits::default()));
        assert_eq!(g.blocked_count(), 13);
        assert!(g.is_blocked([5, 3]) && !g.is_blocked([5, 4]));
        let bad = MapOptions {
            robot_radius: -1.0,
            ..MapOptions::default()
        };
        invalid(spec.to_grid(&bad, &MapLimits::default()));
    }

    #[test]
    fn grid_errors() {
        invalid(build(
            json!({"format": "grid", "size": [2, 2], "cells": [0, 0, 0]}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [2, 2, 2, 2], "cells": []}),
        ));
        invalid(build(json!({"format": "grid", "size": [2, 2]})));
        invalid(build(
            json!({"format": "grid", "size": [1, 1], "cells": [0], "cells_base64": "AA=="}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [2, 2], "cells_base64": "!!!!"}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [2, 2], "cells_base64": "AAAAAAAAAAAAAAAAAAAA"}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [2, 2], "cells_base64": "AAA="}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [1, 1], "cells": [101]}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [1, 1], "origin": [0], "cells": [0]}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [0, 1], "cells": []}),
        ));
        invalid(build(
            json!({"format": "grid", "size": [1, 1], "resolution": -1, "cells": [0]}),
        ));
        too_large(build(
            json!({"format": "grid", "size": [100000, 100000], "cells_base64": "AAAA"}),
        ));
        too_large(build(
            json!({"format": "grid", "size": [300, 300, 300], "cells": []}),
        ));
        too_large(build(
            json!({"format": "grid", "size": [u64::MAX, 3], "cells": []}),
        ));
        // Unknown fields and wrong types are parse errors.
        assert!(serde_json::from_value::<MapSpec>(
            json!({"format": "grid", "size": [1, 1], "cells": [0], "extra": 1})
        )
        .is_err());
        assert!(serde_json::from_value::<MapSpec>(json!({"format": "hexgrid"})).is_err());
        assert!(serde_json::from_value::<MapSpec>(
            json!({"format": "grid", "size": [1, 1], "cells": [200]})
        )
        .is_err());
    }

    fn rosbridge(data: serde_json::Value, orientation: serde_json::Value) -> serde_json::Value {
        json!({
            "format": "occupancy_grid",
            "header": {"stamp": {"sec": 12, "nanosec": 5}, "frame_id": "map"},
            "info": {
                "map_load_time": {"sec": 0, "nanosec": 0},
                "resolution": 0.05, "width": 3, "height": 2,
                "origin": {"position": {"x": -1.0, "y": 2.0, "z": 0.0}, "orientation": orientation}
            },
            "data": data
        })
    }

    #[test]
    fn occupancy_grid_rosbridge() {
        let id = json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0});
        let spec = parse(rosbridge(json!([0, 0, 100, -1, 0, 0]), id.clone()));
        round_trip(&spec);
        let g = g2(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.size(), [3, 2]);
        assert_eq!(g.origin(), [-1.0, 2.0]);
        assert_eq!(g.resolution(), 0.05);
        assert!(g.is_blocked([2, 0]) && g.is_blocked([0, 1]));
        assert_eq!(g.blocked_count(), 2);
        let c = g.cell_center([0, 1]);
        assert!((c[0] + 0.975).abs() < 1e-12 && (c[1] - 2.075).abs() < 1e-12);
        // Base64 data and w = −1 (also the identity rotation).
        let spec = parse(rosbridge(
            json!(b64(&[0, 0, 100, 0xff, 0, 0])),
            json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": -1.0}),
        ));
        round_trip(&spec);
        assert_eq!(
            g2(spec.to_grid(&MapOptions::default(), &MapLimits::default())),
            g
        );
        // Missing orientation defaults to identity; extra fields ignored.
        let mut v = rosbridge(json!([0, 0, 0, 0, 0, 0]), id);
        v["info"]["origin"]
            .as_object_mut()
            .unwrap()
            .remove("orientation");
        v["extra"] = json!("ignored");
        assert!(build(v).is_ok());
    }

    #[test]
    fn occupancy_grid_errors() {
        let id = json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0});
        let m = invalid(build(rosbridge(
            json!([0, 0, 0, 0, 0, 0]),
            json!({"x": 0.0, "y": 0.0, "z": 0.3826834, "w": 0.9238795}),
        )));
        assert!(m.contains("rotated map origins are not supported"), "{m}");
        invalid(build(rosbridge(json!([0, 0, 0, 0, 0]), id.clone())));
        invalid(build(rosbridge(json!([0, 0, 0, 0, 0, 120]), id.clone())));
        invalid(build(rosbridge(json!("not base64!"), id.clone())));
        invalid(build(rosbridge(json!(b64(&[0; 5])), id.clone())));
        let mut v = rosbridge(json!([]), id.clone());
        v["info"]["width"] = json!(1_000_000);
        v["info"]["height"] = json!(1_000_000);
        too_large(build(v));
        let mut v = rosbridge(json!([0, 0, 0, 0, 0, 0]), id);
        v["info"]["resolution"] = json!(0.0);
        invalid(build(v));
    }

    fn pgm_2x2() -> Vec<u8> {
        // Top row: occupied, free; bottom row: free, unknown.
        p5(&[&[0, 254], &[254, 150]])
    }

    #[test]
    fn costmap_values_become_obstacles_and_costs() {
        let map = |data: serde_json::Value| {
            json!({"format": "costmap",
                   "metadata": {"resolution": 0.5, "size_x": 6, "size_y": 1,
                                "origin": {"position": {"x": -1.0, "y": 2.0}}},
                   "data": data})
        };
        let values = json!([0, 100, 252, 253, 254, 255]);
        let g = g2(build(map(values.clone())));
        assert_eq!(g.origin(), [-1.0, 2.0]);
        assert_eq!(g.blocked_cells(), &[false, false, false, true, true, true]);
        assert_eq!(g.costs(), Some(&[0, 100, 252, 0, 0, 0][..]));
        // Unknown allowed (free at cost 0), and a lethal threshold of 254:
        // the inscribed cell becomes free at the highest cost.
        let lenient = MapOptions {
            allow_unknown: true,
            lethal_cost: 254,
            ..MapOptions::default()
        };
        let g = g2(parse(map(values)).to_grid(&lenient, &MapLimits::default()));
        assert_eq!(
            g.blocked_cells(),
            &[false, false, false, false, true, false]
        );
        assert_eq!(g.costs(), Some(&[0, 100, 252, 252, 0, 0][..]));
        // Base64 of the bytes reads the same.
        let g = g2(build(map(json!(b64(&[0, 100, 252, 253, 254, 255])))));
        assert_eq!(g.costs(), Some(&[0, 100, 252, 0, 0, 0][..]));
        assert!(invalid(build(map(json!([0, 1])))).contains("size_x·size_y is 6"));
    }

    #[test]
    fn scale_mode_images_carry_their_grey_levels_as_costs() {
        // Scale mode: darker is costlier; 254 is free, 0 occupied.
        let img = p5(&[&[0, 160, 190, 254]]);
        let v = json!({"format": "image", "image_base64": b64(&img), "resolution": 1.0,
                       "mode": "scale", "occupied_thresh": 0.65, "free_thresh": 0.196});
        let g = g2(build(v));
        assert_eq!(g.blocked_cells(), &[true, false, false, false]);
        let costs = g.costs().unwrap();
        assert!(
            costs[1] > costs[2] && costs[2] > 0 && costs[3] == 0,
            "{costs:?}"
        );
    }

    #[test]
    fn image_fields_and_row_flip() {
        let spec = parse(json!({
            "format": "image", "image_base64": b64(&pgm_2x2()), "resolution": 0.5,
            "origin": [-1.0, -2.0, 0.0], "negate": 0, "occupied_thresh": 0.65,
            "free_thresh": 0.25, "mode": "trinary"
        }));
        round_trip(&spec);
        let g = g2(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.size(), [2, 2]);
        assert_eq!(g.origin(), [-1.0, -2.0]);
        // Image row 0 (top) ↔ grid y = 1.
        assert!(g.is_blocked([0, 1]));
        assert!(!g.is_blocked([1, 1]));
        assert!(!g.is_blocked([0, 0]));
        assert!(g.is_blocked([1, 0]), "unknown");
        let lenient = MapOptions {
            allow_unknown: true,
            ..MapOptions::default()
        };
        let g = g2(spec.to_grid(&lenient, &MapLimits::default()));
        assert_eq!(g.blocked_count(), 1);
        // Defaults: only resolution needed.
        let g = g2(build(
            json!({"format": "image", "image_base64": b64(&pgm_2x2()), "resolution": 1}),
        ));
        assert_eq!(g.origin(), [0.0, 0.0]);
        assert_eq!(g.blocked_count(), 2);
        // negate as a bool.
        let g = g2(build(
            json!({"format": "image", "image_base64": b64(&pgm_2x2()), "resolution": 1, "negate": true}),
        ));
        assert!(!g.is_blocked([0, 1]) && g.is_blocked([1, 1]));
    }

    #[test]
    fn image_yaml_and_png() {
        let yaml = "image: x.pgm\nmode: trinary\nresolution: 0.05\norigin: [-10.000000, -10.000000, 0.000000]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let spec = parse(json!({"format": "image", "image_base64": b64(&pgm_2x2()), "yaml": yaml}));
        round_trip(&spec);
        let g = g2(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.origin(), [-10.0, -10.0]);
        assert_eq!(g.resolution(), 0.05);
        assert!(g.is_blocked([0, 1]) && !g.is_blocked([0, 0]));
        let png = png_bytes(
            2,
            2,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[0, 254, 254, 150],
            None,
        );
        let g_png = g2(build(
            json!({"format": "image", "image_base64": b64(&png), "yaml": yaml}),
        ));
        assert_eq!(g_png, g);
    }

    #[test]
    fn image_errors() {
        let img = b64(&pgm_2x2());
        invalid(build(json!({"format": "image", "image_base64": img})));
        invalid(build(
            json!({"format": "image", "image_base64": img, "yaml": "resolution: 1", "resolution": 1}),
        ));
        invalid(build(
            json!({"format": "image", "image_base64": img, "yaml": "resolution: [1"}),
        ));
        let m = invalid(build(
            json!({"format": "image", "image_base64": img, "resolution": 1, "origin": [0, 0, 1.57]}),
        ));
        assert!(m.contains("rotated map origins are not supported"), "{m}");
        invalid(build(
            json!({"format": "image", "image_base64": img, "resolution": 1, "free_thresh": 0.9}),
        ));
        invalid(build(
            json!({"format": "image", "image_base64": img, "resolution": 1, "negate": 3}),
        ));
        invalid(build(
            json!({"format": "image", "image_base64": "%%%", "resolution": 1}),
        ));
        invalid(build(
            json!({"format": "image", "image_base64": b64(b"GIF89a...."), "resolution": 1}),
        ));
        invalid(build(
            json!({"format": "image", "image_base64": b64(b"P5\n4 4\n255\n\0\0"), "resolution": 1}),
        ));
        too_large(build(
            json!({"format": "image", "image_base64": b64(b"P5\n99999 99999\n255\n"), "resolution": 1}),
        ));
        let tiny = MapLimits {
            max_cells_2d: 1,
            max_cells_3d: 1,
            ..MapLimits::default()
        };
        // Text far longer than any map within the limits could need.
        let long = "A".repeat(30 << 20);
        let spec = parse(json!({"format": "image", "image_base64": long, "resolution": 1}));
        invalid(spec.to_grid(&MapOptions::default(), &tiny));
        assert!(serde_json::from_value::<MapSpec>(
            json!({"format": "image", "image_base64": img, "resolution": 1, "scale": 2})
        )
        .is_err());
    }

    #[test]
    fn obstacles_2d_and_3d() {
        let spec = parse(json!({
            "format": "obstacles", "bounds": [[0, 0], [10, 5]], "resolution": 0.5,
            "circles": [[2.0, 2.0, 1.0]], "rectangles": [[6.0, 0.0, 1.0, 3.0]]
        }));
        round_trip(&spec);
        let g = g2(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.size(), [20, 10]);
        assert!(g.is_blocked([3, 3]) && g.is_blocked([4, 4]));
        assert!(g.is_blocked([12, 0]) && g.is_blocked([13, 5]) && !g.is_blocked([13, 6]));
        assert!(!g.is_blocked([0, 9]));
        let spec = parse(json!({
            "format": "obstacles", "bounds": [[0, 0, 0], [4, 4, 4]],
            "spheres": [[0.5, 0.5, 0.5, 0.1]], "boxes": [[2, 0, 0, 1, 4, 4]]
        }));
        round_trip(&spec);
        let g = g3(spec.to_grid(&MapOptions::default(), &MapLimits::default()));
        assert_eq!(g.size(), [4, 4, 4]);
        assert!(g.is_blocked([0, 0, 0]) && g.is_blocked([2, 3, 3]));
        assert_eq!(g.blocked_count(), 1 + 16);
    }

    #[test]
    fn obstacles_errors() {
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1]], "spheres": [[0, 0, 0, 1]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0, 0], [1, 1, 1]], "circles": [[0, 0, 1]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1, 1]]}),
        ));
        invalid(build(json!({"format": "obstacles", "bounds": [[0, 0]]})));
        invalid(build(json!({"format": "obstacles", "bounds": [[0], [1]]})));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1]], "circles": [[0, 0]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1]], "rectangles": [[0, 0, 1]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1]], "circles": [[0, 0, -1]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[1, 0], [1, 1]]}),
        ));
        invalid(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1, 1]], "resolution": 0}),
        ));
        too_large(build(
            json!({"format": "obstacles", "bounds": [[0, 0], [1e6, 1e6]], "resolution": 0.01}),
        ));
        too_large(build(
            json!({"format": "obstacles", "bounds": [[0, 0, 0], [1000, 1000, 1000]]}),
        ));
    }

    fn cell_of(g: &[f64], origin: &[f64], res: f64) -> Vec<i64> {
        g.iter()
            .zip(origin)
            .map(|(p, o)| ((p - o) / res).floor() as i64)
            .collect()
    }

    /// Every `examples/*.json` map parses and its start/goal are inside the
    /// map, in free cells with a free 1-cell neighbourhood.
    #[test]
    fn example_requests_parse() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let req: serde_json::Value = serde_json::from_str(&text).unwrap();
            let spec: MapSpec = serde_json::from_value(req["map"].clone())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            round_trip(&spec);
            let grid = spec
                .to_grid(&MapOptions::default(), &MapLimits::default())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let dim = grid.dimension();
            let points: Vec<Vec<f64>> = ["start", "goal"]
                .iter()
                .map(|k| {
                    let p: crate::api::pose::Position =
                        serde_json::from_value(req[*k].clone()).unwrap();
                    p.coords(dim)
                })
                .collect();
            for p in &points {
                let ok = match &grid {
                    AnyGrid::D2(g) => {
                        assert_eq!(p.len(), 2, "{}", path.display());
                        let c = cell_of(p, &g.origin(), g.resolution());
                        assert!(g.contains_world([p[0], p[1]]));
                        (-1..=1).all(|dx| (-1..=1).all(|dy| !g.is_blocked([c[0] + dx, c[1] + dy])))
                    }
                    AnyGrid::D3(g) => {
                        assert_eq!(p.len(), 3, "{}", path.display());
                        let c = cell_of(p, &g.origin(), g.resolution());
                        assert!(g.contains_world([p[0], p[1], p[2]]));
                        (-1..=1).all(|dx| {
                            (-1..=1).all(|dy| {
                                (-1..=1).all(|dz| !g.is_blocked([c[0] + dx, c[1] + dy, c[2] + dz]))
                            })
                        })
                    }
                };
                assert!(ok, "{}: {p:?} is not clear", path.display());
            }
            // Pinned to the default planner (by name, or by Nav2's id).
            assert!(
                req["planner"] == "rrt_star" || req["planner_id"] == "GridBased",
                "{}",
                path.display()
            );
            seen += 1;
        }
        assert!(seen >= 8, "only {seen} examples");
    }
}
