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
//! - [`api`]: the wire types — the JSON request/response contract (shared by
//!   the CLI and the HTTP service), session DTOs, and the problem (error)
//!   objects with stable codes. No logic beyond parsing them.
//! - [`engine`]: the application layer — where a plan is put together
//!   (parse once, plan, validate, respond); the CLI, the service, sessions
//!   and the benchmark all plan through it.
//! - [`session`]: planning sessions on domain types (map, robot, goal,
//!   atomic updates, re-planning with tree repair); no HTTP.
//! - [`http`]: the service (router, worker pool, sessions' store and
//!   stream, OpenAPI/AsyncAPI documents, `serve`).
//! - [`bench`](mod@bench): the benchmark runner, the suite over every family, reports.
//! - [`datagen`]: training sets for the learned sampler.
//! - [`sim`]: `rrtformer sim`, a client that drives a planning session over
//!   its WebSocket with moving obstacles and a moving robot (test, benchmark,
//!   load generator).
//! - [`bundle`]: finds the files shipped beside the binary (models, Nav2
//!   maps, ONNX Runtime) from any working directory.
//! - [`learned`]: the learned (RRT*former) sampler — ONNX Runtime loading,
//!   the exported encoder/sampler graphs, and a [`planning::Sampler`] on top.
//!
//! Dependency direction: `http` → `session` → `engine` → (`api`, `learned`)
//! → `planning` → `map`; `bench` → `engine`. `api` names only `map` types;
//! nothing in `planning` or `map` knows about HTTP, async or ONNX; ONNX lives
//! only in `learned`.
//!
//! # How a request flows
//! `POST /v1/plan` → `http::routes::plan` (on a worker thread) →
//! [`engine::execute`]: planner name checked, map decoded and inflated
//! (`api::map_spec::MapSpec::to_grid`), [`engine::planner_for`],
//! [`engine::PlanJob::from_request_parts`] (typed ends, resolved
//! parameters, ends checked), [`engine::plan()`] ([`engine::solve()`] →
//! `planning::plan_from`, smoothing, [`validate::validate_path`]),
//! [`engine::plan_response`] → JSON. A failure on the way is an
//! [`engine::EngineError`], mapped once onto the wire's problem codes.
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
