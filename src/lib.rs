//! rrtformer: transformer-guided RRT* (RRT*former) as a planning service.
//!
//! # Layout
//! - [`map`]: occupancy grids (2D/3D) in world coordinates, input formats,
//!   inflation, size limits.
//! - [`planning`]: the planning core — collision checking with closed cells,
//!   samplers, termination conditions, RRT* / Informed RRT*, smoothing.
//! - [`validate`]: an independent path validator that shares no code with the
//!   planner's collision checker; every path counts only after it passes.
//! - [`scenes`]: deterministic benchmark scene generators and reference
//!   planners (A*, Theta*).
//! - [`api`]: the JSON request/response contract (shared by the CLI and the
//!   HTTP service) and the problem (error) objects with stable codes.
//! - [`bench`]: the benchmark runner and its reports.
//!
//! Dependency direction: `api`/`bench` → `planning` → `map`. Nothing in
//! `planning` or `map` knows about HTTP, async or ONNX.

pub mod api;
pub mod map;
