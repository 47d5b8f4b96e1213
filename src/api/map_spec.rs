//! TEMPORARY (replaced by the maps branch): grid-only map DTO.
use serde::{Deserialize, Serialize};

use crate::map::{AnyGrid, Grid, MapError, MapLimits, MapOptions};

/// Map formats.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "format", rename_all = "snake_case")]
pub enum MapSpec {
    /// Cells.
    Grid(GridSpec),
}

/// Grid cells.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GridSpec {
    /// Size.
    pub size: Vec<usize>,
    /// Resolution.
    pub resolution: f64,
    /// Origin.
    pub origin: Vec<f64>,
    /// Cells.
    pub cells: Vec<i8>,
}

impl MapSpec {
    /// To grid.
    pub fn to_grid(&self, opts: &MapOptions, _limits: &MapLimits) -> Result<AnyGrid, MapError> {
        let MapSpec::Grid(g) = self;
        let blocked: Vec<bool> = g
            .cells
            .iter()
            .map(|&v| v >= opts.occupied_threshold || (v < 0 && !opts.allow_unknown))
            .collect();
        match g.size.len() {
            2 => Ok(AnyGrid::D2(Grid::from_blocked(
                [g.size[0], g.size[1]],
                g.resolution,
                [g.origin[0], g.origin[1]],
                blocked,
            )?)),
            _ => Ok(AnyGrid::D3(Grid::from_blocked(
                [g.size[0], g.size[1], g.size[2]],
                g.resolution,
                [g.origin[0], g.origin[1], g.origin[2]],
                blocked,
            )?)),
        }
    }
}
