//! Maps: the occupancy [`Grid`] every input format becomes, the ROS-style
//! interpretation of cell values, inflation by the robot radius, and limits
//! that keep a request from allocating unbounded memory.
//!
//! Layout:
//! - [`grid`]: the grid type and world ↔ cell coordinates.
//! - [`coarsen`]: obstacle flags at another size per axis, conservatively
//!   (the learned sampler's model grid).
//! - [`point`]: world points as `[f64; D]` and their distance.
//! - [`dim`]: [`ByDim`], the one dispatch over the dimension (2D or 3D).
//! - [`values`]: ROS `nav_msgs/OccupancyGrid` values (−1, 0–100) → obstacles
//!   and costs.
//! - [`inflate`]: exact Euclidean inflation by the robot radius, and Nav2's
//!   inflation-layer costs.
//! - [`rasterize`]: circles/rectangles and spheres/boxes → grid.
//! - [`image`]: PGM/PNG images and map_server YAML, read like nav2's
//!   `map_server`.
//! - [`decode`]: each request map format's fields → an inflated grid.
//! - [`budget`]: the deadline and cancellation that bound map building.
//! - [`connectivity`]: whether two cells are joined by free cells (the
//!   exact "no path exists" test).

pub mod budget;
pub mod coarsen;
pub mod connectivity;
pub mod decode;
pub mod dim;
pub mod grid;
pub mod image;
pub mod inflate;
pub mod point;
pub mod rasterize;
pub mod values;
pub mod window;

pub use budget::WorkBudget;
pub use dim::ByDim;
pub use grid::{cost_fraction, AnyGrid, Grid, MAX_CELL_COST};
pub use point::distance;
pub use window::CellBox;

/// Why a map was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// The map is malformed: sizes, cells, encodings, image or YAML fields.
    #[error("invalid map: {0}")]
    Invalid(String),
    /// The map has more cells (or image pixels) than the configured limit.
    #[error("map too large: {cells} cells exceeds the limit of {limit}")]
    TooLarge {
        /// Cells (or pixels) the map asked for.
        cells: u64,
        /// The configured maximum.
        limit: u64,
    },
    /// Geometric obstacles whose bounding boxes cover more grid cells, all
    /// shapes together, than the configured limit: refused before any work.
    #[error(
        "the obstacles' bounding boxes cover {cells} grid cells in total, more than the limit \
         of {limit} (max_raster_cells); use fewer or smaller shapes, or a coarser resolution"
    )]
    TooComplex {
        /// Cells the shapes' bounding boxes cover, summed over shapes.
        cells: u64,
        /// The configured maximum.
        limit: u64,
    },
    /// The request's time budget ran out while the map was being built.
    #[error(
        "the time budget (max_time_ms) ran out while {stage} the map; raise max_time_ms, \
         or send a smaller or coarser map"
    )]
    OutOfTime {
        /// What was being done (e.g. `"inflating"`).
        stage: &'static str,
    },
    /// The caller cancelled (the client went away).
    #[error("cancelled while building the map")]
    Cancelled,
}

/// How cell values become obstacles and costs, and how far obstacles are
/// inflated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapOptions {
    /// A cell with value ≥ this (0–100) is an obstacle. ROS costmaps use 65;
    /// a binary 0/1 map uses 1.
    pub occupied_threshold: i8,
    /// A `costmap` cell (Nav2 `nav2_msgs/Costmap` values) with value ≥ this
    /// is an obstacle; [`DEFAULT_LETHAL_COST`] by default. 255 (unknown)
    /// follows `allow_unknown` instead.
    pub lethal_cost: u8,
    /// Treat unknown cells (−1, or 255 in a costmap) as free at cost 0
    /// instead of as obstacles.
    pub allow_unknown: bool,
    /// Robot radius in world units; obstacles grow by it (Euclidean). It is
    /// also the inflation layer's inscribed radius.
    pub robot_radius: f64,
    /// Nav2's inflation layer: costs that decay with the distance to the
    /// nearest obstacle; `None` adds none.
    pub inflation: Option<InflationLayer>,
}

/// Nav2 `inflation_layer` parameters: a free cell whose centre lies at
/// distance `d` (world units, centre to centre) from the nearest obstacle
/// cell, with `robot_radius < d <= radius`, costs at least
/// `252 · exp(−cost_scaling_factor · (d − robot_radius))` (truncated, as
/// Nav2's `InflationLayer::computeCost`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InflationLayer {
    /// `inflation_radius`, world units.
    pub radius: f64,
    /// `cost_scaling_factor`, per world unit.
    pub cost_scaling_factor: f64,
}

/// Nav2's inscribed cost (253): costmap cells from it up are obstacles by
/// default (the robot's centre there means a collision).
pub const DEFAULT_LETHAL_COST: u8 = 253;

/// The costmap value of an unknown cell (Nav2 `NO_INFORMATION`).
pub const COSTMAP_UNKNOWN: u8 = 255;

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            occupied_threshold: 65,
            lethal_cost: DEFAULT_LETHAL_COST,
            allow_unknown: false,
            robot_radius: 0.0,
            inflation: None,
        }
    }
}

/// Size limits, checked before any large allocation or image decode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapLimits {
    /// Maximum cells of a 2D map.
    pub max_cells_2d: u64,
    /// Maximum cells of a 3D map.
    pub max_cells_3d: u64,
    /// Maximum grid cells that an `obstacles` map's shapes may cover with
    /// their (clipped) bounding boxes, summed over shapes: the work of
    /// rasterising them.
    pub max_raster_cells: u64,
}

/// Default [`MapLimits::max_raster_cells`]: 16 full 4096² maps' worth,
/// about 0.1 s of rasterising.
pub const DEFAULT_MAX_RASTER_CELLS: u64 = 16 * 4096 * 4096;

impl Default for MapLimits {
    fn default() -> Self {
        Self {
            max_cells_2d: 4096 * 4096,
            max_cells_3d: 256 * 256 * 256,
            max_raster_cells: DEFAULT_MAX_RASTER_CELLS,
        }
    }
}

impl MapLimits {
    /// Checks a cell count for a map of dimension `dim`.
    ///
    /// # Errors
    /// [`MapError::TooLarge`] when `cells` exceeds the limit for `dim`.
    pub fn check(&self, dim: usize, cells: u64) -> Result<(), MapError> {
        let limit = if dim == 3 {
            self.max_cells_3d
        } else {
            self.max_cells_2d
        };
        if cells > limit {
            Err(MapError::TooLarge { cells, limit })
        } else {
            Ok(())
        }
    }
}
