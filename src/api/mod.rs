//! The JSON request/response contract, shared by `rrtformer plan`, the
//! benchmark runner and the HTTP service: DTOs and problem objects with
//! stable error codes. Plans are put together in [`crate::engine`].
//!
//! Layout:
//! - [`map_spec`]: the map formats (grid, occupancy_grid, costmap, image,
//!   obstacles) and the reference to a stored map.
//! - [`maps`]: stored maps' metadata, the batch request and its results.
//! - [`request`] / [`response`]: the plan request and response.
//! - [`pose`] / [`nav_path`]: ROS shapes: `PoseStamped` ends, a
//!   `nav_msgs/Path` answer.
//! - [`planners`]: the planners a request can name.
//! - [`problem`]: RFC 9457 problems and `ErrorCode`.
//! - [`session`]: the planning-session bodies and stream messages.
//! - `de`: the shared part of the one-pass `Deserialize` of the tagged
//!   enums (`MapSpec`, `Update`).

mod de;
mod integral;
pub mod map_spec;
pub mod maps;
pub mod nav_path;
pub mod planners;
pub mod pose;
pub mod problem;
pub mod request;
pub mod response;
pub mod session;
