//! The JSON request/response contract, shared by `rrtformer plan`, the
//! benchmark runner and the HTTP service: DTOs, their validation into domain
//! types, planner assembly, and problem objects with stable error codes.
//!
//! Layout:
//! - [`map_spec`]: the map formats (grid, occupancy_grid, image, obstacles).
//! - [`request`] / [`response`]: the plan request and response.
//! - [`planners`]: the planners a request can name.
//! - [`plan`]: executing a request (validation, planning, independent check).
//! - [`problem`]: RFC 9457 problems and `ErrorCode`.

pub mod map_spec;
pub mod plan;
pub mod planners;
pub mod problem;
pub mod request;
pub mod response;
