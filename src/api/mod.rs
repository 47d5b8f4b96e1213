//! The JSON request/response contract shared by the CLI and the HTTP
//! service.
//!
//! - [`map_spec`]: the `"map"` object of a plan request (grid,
//!   occupancy_grid, image, obstacles) and its conversion to a grid.

pub mod map_spec;
