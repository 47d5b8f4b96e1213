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
//! - [`sim`]: `rrtformer sim`, a client that drives a planning session over
//!   its WebSocket with moving obstacles and a moving robot (test, benchmark,
//!   load generator).
//! - [`bundle`]: finds the files shipped beside the binary (models, Nav2
//!   maps, ONNX Runtime) from any working directory.
//! - [`learned`]: the learned (RRT*former) sampler — ONNX Runtime loading,
//!   the exported encoder/sampler graphs, and a [`planning::Sampler`] on top.
//!
//! Dependency direction: `api`/`bench` → `learned` → `planning` → `map`.
//! Nothing in `planning` or `map` knows about HTTP, async or ONNX; ONNX lives
//! only in `learned`.
//!
//! # Example
//!
//! A request, exactly as `rrtformer plan` or `POST /v1/plan` takes it:
//!
//! ```
//! use rrtformer::engine::{execute, PlanContext};
//! use rrtformer::api::request::PlanRequest;
//! use rrtformer::api::response::PlanStatus;
//!
//! let req: PlanRequest = serde_json::from_str(r#"{
//!     "map": {"format": "obstacles", "bounds": [[0, 0], [20, 20]], "resolution": 0.5,
//!             "circles": [[10, 10, 4]]},
//!     "start": [2, 2], "goal": [18, 18],
//!     "params": {"max_iterations": 2000, "seed": 1}
//! }"#).unwrap();
//! let run = execute(&req, &PlanContext::default()).unwrap();
//! assert_eq!(run.response.status, PlanStatus::Solved);
//! assert_eq!(run.response.path.last().unwrap(), &vec![18.0, 18.0]);
//! ```

// Geometry over `[f64; D]` indexes several arrays by axis in one loop;
// iterator zips would hide that, so index loops are the house style here.
#![allow(clippy::needless_range_loop)]

pub mod api;
pub mod bench;
pub mod bundle;
pub mod datagen;
pub mod engine;
pub mod http;
pub mod learned;
pub mod map;
pub mod planning;
pub mod render;
pub mod scenes;
pub mod session;
pub mod sim;
pub mod validate;
