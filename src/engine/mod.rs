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

use crate::api::nav_path::{NavPath, OutputFormat, Stamp};
use crate::api::planners::PlannerKind;
use crate::api::problem::ApiError;
use std::time::{Duration, Instant};

use crate::api::request::{PlanParams, PlanRequest, DEFAULT_MAX_TIME_MS, MAX_TIME_MS_LIMIT};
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
    if let Some(name) = req.planner_name() {
        PlannerKind::from_name(name)?;
    }
    let options = req.params.map_options()?;
    let ctx = &with_request_deadline(ctx, &req.params);
    let grid = req
        .map
        .to_grid_within(&options, &ctx.map, &ctx.work_budget())?;
    let kind = planner_for(req.planner_name(), &req.params, grid.dimension(), ctx)?;
    match grid {
        AnyGrid::D2(g) => execute_on(req, kind, g, ctx, AnyGrid::D2),
        AnyGrid::D3(g) => execute_on(req, kind, g, ctx, AnyGrid::D3),
    }
}

/// `ctx` with the deadline of a request that starts now: `max_time_ms`
/// (capped like the planner's budget) bounds the whole request, map
/// building included. A bad `max_time_ms` sets none here; parameter
/// resolution rejects it before planning.
pub fn with_request_deadline(ctx: &PlanContext, params: &PlanParams) -> PlanContext {
    let mut ms = params.max_time_ms.unwrap_or(DEFAULT_MAX_TIME_MS);
    if let Some(cap) = ctx.max_time_ms_cap {
        ms = ms.min(cap);
    }
    let mut ctx = ctx.clone();
    if ms.is_finite() && ms > 0.0 && ms <= MAX_TIME_MS_LIMIT {
        let deadline = Instant::now() + Duration::from_secs_f64(ms / 1e3);
        ctx.deadline = Some(ctx.deadline.map_or(deadline, |d| d.min(deadline)));
    }
    ctx
}

/// A start or goal refused as blocked by a cell that was sent as unknown
/// (−1) is said to be on an unknown cell, not on an obstacle.
fn name_unknown_blocker<const D: usize>(
    e: EngineError,
    req: &PlanRequest,
    grid: &Grid<D>,
    ctx: &PlanContext,
) -> EngineError {
    let EngineError::Blocked {
        end,
        point,
        blocker: blocker @ (Blocker::Obstacle | Blocker::Inflated),
    } = e
    else {
        return e;
    };
    let cell = grid.world_to_cell(std::array::from_fn(|a| point[a]));
    let unknown = grid
        .index(cell.map(|c| c.floor() as i64))
        .zip(req.map.fields().ok())
        .and_then(|(index, fields)| crate::map::decode::value_at(&fields, &ctx.map, index))
        == Some(-1);
    let blocker = if unknown { Blocker::Unknown } else { blocker };
    EngineError::Blocked {
        end,
        point,
        blocker,
    }
}

fn execute_on<const D: usize>(
    req: &PlanRequest,
    kind: PlannerKind,
    grid: Grid<D>,
    ctx: &PlanContext,
    wrap: fn(Grid<D>) -> AnyGrid,
) -> Result<PlanRun, ApiError> {
    let (start, goal) = req.ends(D)?;
    let job = PlanJob::from_request_parts(&grid, &start, &goal, kind, &req.params, ctx)
        .map_err(|e| name_unknown_blocker(e, req, &grid, ctx))?;
    let plan = plan(&job, ctx, None)?;
    let tree_edges = if ctx.keep_tree {
        tree_edges(&plan.tree)
    } else {
        Vec::new()
    };
    let mut response = plan_response(&plan);
    if req.output == OutputFormat::NavMsgsPath {
        response.ros_path = Some(NavPath::from_points(
            &response.path,
            grid.resolution(),
            req.map.frame_id(),
            req.goal.yaw(),
            Stamp::now(),
        ));
    }
    Ok(PlanRun {
        response,
        grid: wrap(grid),
        tree_edges,
    })
}
