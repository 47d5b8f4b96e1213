//! The application layer: where a plan is put together. The CLI, the HTTP
//! service, planning sessions and the benchmark all plan through here; the
//! wire types stay in [`crate::api`], the algorithms in
//! [`crate::planning`], ONNX in [`crate::learned`].
//!
//! - [`context`]: [`PlanContext`], what the caller brings (limits, models,
//!   cancellation).
//! - [`job`]: [`PlanJob`], one query parsed once (grid, typed start and
//!   goal, planner, resolved parameters).
//! - [`map_store`]: [`MapStore`], maps stored once and planned on by id;
//!   [`resolve_map`] gives any request's map and its planning grid.
//! - [`solve`](mod@solve): planner assembly; the learned sampler is chosen and set up
//!   there only.
//! - [`plan()`]: solve, smooth, and the independent validation.
//! - [`respond`]: a [`Plan`] to its response body.
//! - [`error`]: [`EngineError`] and its one mapping to problem codes.
//!
//! # How a request flows
//! 1. [`execute`] checks the planner name (before a large map is decoded),
//!    reads the map options and decodes and inflates the map
//!    ([`crate::api::map_spec::MapSpec::to_grid`]), or takes a stored
//!    map's planning grid ([`resolve_map`]);
//! 2. [`planner_for`] picks the planner for the map's dimension;
//! 3. [`PlanJob::from_request_parts`] types start and goal, resolves the
//!    parameters and checks both ends against the grid;
//! 4. [`plan()`] runs [`solve()`] (problem, termination, sampler,
//!    `planning::plan_from`), smooths, and validates with
//!    [`crate::validate::validate_plan`];
//! 5. [`plan_response`] turns the [`Plan`] into the response body.

pub mod context;
pub mod error;
pub mod job;
pub mod map_store;
pub mod plan;
pub mod respond;
pub mod solve;

pub use context::PlanContext;
pub use error::{Blocker, End, EngineError};
pub use job::{planner_for, PlanJob};
pub use map_store::{MapStore, Owner, Precondition, StoreError};

pub use plan::{plan, Plan};
pub use respond::{plan_response, tree_edges, TreeEdges};
pub use solve::{free_volume, solve, LearnedReport, Solution, MAX_TREE_NODES};

use crate::api::nav_path::{NavPath, OutputFormat, Stamp};
use crate::api::planners::PlannerKind;
use crate::api::problem::ApiError;
use std::time::{Duration, Instant};

use crate::api::map_spec::MapSpec;
use crate::api::problem::ErrorCode;
use crate::api::request::{
    PlanParams, PlanQuery, PlanRequest, DEFAULT_MAX_TIME_MS, MAX_TIME_MS_LIMIT,
};
use crate::api::response::PlanResponse;
use crate::map::{AnyGrid, Grid, MapOptions};
use crate::on_dim;
use std::sync::Arc;

/// A finished request: the response plus what a drawing needs.
#[derive(Debug, Clone)]
pub struct PlanRun {
    /// The response body.
    pub response: PlanResponse,
    /// The parsed (inflated) map.
    pub grid: Arc<AnyGrid>,
    /// Tree edges, world coordinates (only with [`PlanContext::keep_tree`]).
    pub tree_edges: TreeEdges,
}

/// Runs one plan request end to end (see the module docs for the steps).
///
/// # Errors
/// An [`ApiError`] with the stable code of the first problem found; a path
/// that fails independent validation becomes `INTERNAL` (never returned).
pub fn execute(req: &PlanRequest, ctx: &PlanContext) -> Result<PlanRun, ApiError> {
    let (options, mut ctx) = before_the_map(&req.query(), ctx)?;
    ctx.keep_tree |= req.include_tree;
    let (spec, grid) = resolve_map(&req.map, &options, &ctx)?;
    let mut run = execute_with(&req.query(), &spec, grid, &ctx)?;
    if req.include_tree {
        let edges = run
            .tree_edges
            .iter()
            .map(|(a, b)| vec![a.clone(), b.clone()]);
        run.response.tree = Some(edges.collect());
    }
    Ok(run)
}

/// What a query needs before its map is built, checked first so that a
/// bad name or parameter is refused before a (possibly large) map is
/// decoded: the planner name, the map options, and `ctx` with the
/// query's deadline ([`with_request_deadline`]).
///
/// # Errors
/// `UNKNOWN_PLANNER`, or `INVALID_PARAMETER` for the map options.
pub fn before_the_map(
    query: &PlanQuery<'_>,
    ctx: &PlanContext,
) -> Result<(MapOptions, PlanContext), ApiError> {
    if let Some(name) = query.planner_name() {
        PlannerKind::from_name(name)?;
    }
    let options = query.params.map_options()?;
    Ok((options, with_request_deadline(ctx, query.params)))
}

/// [`execute`] on a map already resolved (a batch builds it once for
/// all its queries): `spec` is the map `grid` was built from.
///
/// # Errors
/// As [`execute`].
pub fn execute_with(
    req: &PlanQuery<'_>,
    spec: &MapSpec,
    grid: Arc<AnyGrid>,
    ctx: &PlanContext,
) -> Result<PlanRun, ApiError> {
    let kind = planner_for(req.planner_name(), req.params, grid.dimension(), ctx)?;
    let response = on_dim!(&*grid, g => execute_on(req, spec, kind, g, ctx)?);
    Ok(PlanRun {
        tree_edges: response.1,
        response: response.0,
        grid,
    })
}

/// A request's map once resolved: the request's own, or a stored one.
#[derive(Debug)]
pub enum MapSource<'a> {
    /// Sent with the request.
    Inline(&'a MapSpec),
    /// Stored under the id the request named.
    Stored(Arc<MapSpec>),
}

impl std::ops::Deref for MapSource<'_> {
    type Target = MapSpec;

    fn deref(&self) -> &MapSpec {
        match self {
            MapSource::Inline(m) => m,
            MapSource::Stored(m) => m,
        }
    }
}

/// The map `map` stands for and its planning grid under `options`: an
/// inline map is decoded and inflated within the context's budget; a
/// stored one (`{"id": …}`) comes from the context's store, its grid built
/// at most once per set of options.
///
/// # Errors
/// Those of decoding; `MAP_NOT_FOUND` / `MAP_CHANGED` for stored maps.
pub fn resolve_map<'a>(
    map: &'a MapSpec,
    options: &MapOptions,
    ctx: &PlanContext,
) -> Result<(MapSource<'a>, Arc<AnyGrid>), ApiError> {
    match map {
        MapSpec::Stored(r) => {
            let store = ctx.maps.as_ref().ok_or_else(|| {
                ApiError::new(
                    ErrorCode::MapNotFound,
                    format!(
                        "no stored map {:?} here: maps by id are kept by `rrtformer serve` \
                         (PUT /v1/maps/{{id}}); send the map itself",
                        r.id
                    ),
                )
            })?;
            let (spec, grid) =
                store.resolve(ctx.owner, r, options, &ctx.map, &ctx.work_budget())?;
            Ok((MapSource::Stored(spec), grid))
        }
        inline => {
            let grid = inline.to_grid_within(options, &ctx.map, &ctx.work_budget())?;
            Ok((MapSource::Inline(inline), Arc::new(grid)))
        }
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
    spec: &MapSpec,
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
        .zip(spec.fields().ok())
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
    req: &PlanQuery<'_>,
    spec: &MapSpec,
    kind: PlannerKind,
    grid: &Grid<D>,
    ctx: &PlanContext,
) -> Result<(PlanResponse, TreeEdges), ApiError> {
    let (start, goal) = req.ends_in(D, spec.frame_id())?;
    let job = PlanJob::from_request_parts(grid, &start, &goal, kind, req.params, ctx)
        .map_err(|e| name_unknown_blocker(e, spec, grid, ctx))?;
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
            spec.frame_id(),
            req.goal.yaw(),
            Stamp::now(),
        ));
    }
    Ok((response, tree_edges))
}
