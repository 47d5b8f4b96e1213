//! The application layer: where a plan is put together. The CLI, the HTTP
//! service, planning sessions and the benchmark all plan through here; the
//! wire types stay in [`crate::api`], the algorithms in
//! [`crate::planning`], ONNX in [`crate::learned`].
//!
//! - [`context`]: [`PlanContext`], what the caller brings (limits, models,
//!   cancellation).
//! - [`job`]: [`PlanJob`], one query parsed once (grid, typed start and
//!   goal, planner, resolved parameters).
//! - [`solve`](mod@solve): planner assembly; the learned sampler is chosen and set up
//!   there only.
//! - [`plan()`]: solve, smooth, and the independent validation.
//! - [`respond`]: a [`Plan`] to its response body.
//! - [`error`]: [`EngineError`] and its one mapping to problem codes.
//!
//! # How a request flows
//! 1. [`execute`] checks the planner name (before a large map is decoded),
//!    reads the map options and decodes and inflates the map
//!    ([`crate::api::map_spec::MapSpec::to_grid`]);
//! 2. [`planner_for`] picks the planner for the map's dimension;
//! 3. [`PlanJob::from_request_parts`] types start and goal, resolves the
//!    parameters and checks both ends against the grid;
//! 4. [`plan()`] runs [`solve()`] (problem, termination, sampler,
//!    `planning::plan_from`), smooths, and validates with
//!    [`crate::validate::validate_path`];
//! 5. [`plan_response`] turns the [`Plan`] into the response body.

pub mod context;
pub mod error;
pub mod job;
pub mod plan;
pub mod respond;
pub mod solve;

pub use context::PlanContext;
pub use error::{Blocker, End, EngineError};
pub use job::{planner_for, PlanJob};
pub use plan::{plan, Plan};
pub use respond::{plan_response, tree_edges, TreeEdges};
pub use solve::{free_volume, solve, LearnedReport, Solution, MAX_TREE_NODES};

use crate::api::planners::PlannerKind;
use crate::api::problem::ApiError;
use crate::api::request::PlanRequest;
use crate::api::response::PlanResponse;
use crate::map::{AnyGrid, Grid};

/// A finished request: the response plus what a drawing needs.
#[derive(Debug, Clone)]
pub struct PlanRun {
    /// The response body.
    pub response: PlanResponse,
    /// The parsed (inflated) map.
    pub grid: AnyGrid,
    /// Tree edges, world coordinates (only with [`PlanContext::keep_tree`]).
    pub tree_edges: TreeEdges,
}

/// Runs one plan request end to end (see the module docs for the steps).
///
/// # Errors
/// An [`ApiError`] with the stable code of the first problem found; a path
/// that fails independent validation becomes `INTERNAL` (never returned).
pub fn execute(req: &PlanRequest, ctx: &PlanContext) -> Result<PlanRun, ApiError> {
    // Reject an unknown name before the (possibly large) map is parsed.
    if let Some(name) = req.planner.as_deref() {
        PlannerKind::from_name(name)?;
    }
    let options = req.params.map_options()?;
    let grid = req.map.to_grid(&options, &ctx.map)?;
    let kind = planner_for(req.planner.as_deref(), &req.params, grid.dimension(), ctx)?;
    match grid {
        AnyGrid::D2(g) => execute_on(req, kind, g, ctx, AnyGrid::D2),
        AnyGrid::D3(g) => execute_on(req, kind, g, ctx, AnyGrid::D3),
    }
}

fn execute_on<const D: usize>(
    req: &PlanRequest,
    kind: PlannerKind,
    grid: Grid<D>,
    ctx: &PlanContext,
    wrap: fn(Grid<D>) -> AnyGrid,
) -> Result<PlanRun, ApiError> {
    let job = PlanJob::from_request_parts(&grid, &req.start, &req.goal, kind, &req.params, ctx)?;
    let plan = plan(&job, ctx, None)?;
    let tree_edges = if ctx.keep_tree {
        tree_edges(&plan.tree)
    } else {
        Vec::new()
    };
    let response = plan_response(&plan);
    Ok(PlanRun {
        response,
        grid: wrap(grid),
        tree_edges,
    })
}
