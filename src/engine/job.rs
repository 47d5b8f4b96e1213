//! [`PlanJob`]: one query, parsed once — the grid it runs on, typed start
//! and goal checked against it, the planner, resolved parameters. Whatever
//! holds a `PlanJob` never re-checks its inputs (parse, don't validate).

use super::context::PlanContext;
use super::error::{Blocker, End, EngineError};
use crate::api::planners::PlannerKind;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::{PlanParams, ResolvedParams};
use crate::map::Grid;
use crate::planning::{GridChecker, MotionValidator, Point};

/// A query ready to plan: every field already checked.
#[derive(Debug, Clone)]
pub struct PlanJob<'g, const D: usize> {
    grid: &'g Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    kind: PlannerKind,
    params: ResolvedParams,
}

impl<'g, const D: usize> PlanJob<'g, D> {
    /// A job on `grid` (already inflated by the robot radius, which
    /// `inflated` says for the messages).
    ///
    /// # Errors
    /// [`EngineError::OutsideMap`] when an end is not strictly inside the
    /// map, [`EngineError::Blocked`] when it touches a blocked cell.
    pub fn new(
        grid: &'g Grid<D>,
        start: [f64; D],
        goal: [f64; D],
        kind: PlannerKind,
        params: ResolvedParams,
        inflated: bool,
    ) -> Result<Self, EngineError> {
        let checker = GridChecker::new(grid);
        for (end, p) in [(End::Start, start), (End::Goal, goal)] {
            if !strictly_inside(grid, p) {
                return Err(EngineError::OutsideMap {
                    end,
                    point: p.to_vec(),
                    bounds: format!("{:?}", grid.world_bounds()),
                });
            }
            if !checker.is_state_valid(&Point::<D>::from(p)) {
                return Err(EngineError::Blocked {
                    end,
                    point: p.to_vec(),
                    blocker: if inflated {
                        Blocker::Inflated
                    } else {
                        Blocker::Obstacle
                    },
                });
            }
        }
        Ok(Self {
            grid,
            start,
            goal,
            kind,
            params,
        })
    }

    /// A job from the request's own fields on an already built grid:
    /// coordinates as sent, the planner `kind` already chosen, the
    /// parameters resolved against the map and the context's caps.
    ///
    /// # Errors
    /// `INVALID_REQUEST` for a wrong number of coordinates,
    /// `INVALID_PARAMETER` for non-finite ones or a bad parameter, and the
    /// errors of [`PlanJob::new`].
    pub fn from_request_parts(
        grid: &'g Grid<D>,
        start: &[f64],
        goal: &[f64],
        kind: PlannerKind,
        params: &PlanParams,
        ctx: &PlanContext,
    ) -> Result<Self, EngineError> {
        let start = point_of::<D>("start", start)?;
        let goal = point_of::<D>("goal", goal)?;
        let resolved = params.resolve(grid.resolution(), ctx.max_time_ms_cap)?;
        let inflated = params.robot_radius.unwrap_or(0.0) > 0.0;
        Self::new(grid, start, goal, kind, resolved, inflated)
    }

    /// The grid it plans on.
    pub fn grid(&self) -> &'g Grid<D> {
        self.grid
    }

    /// The start, world coordinates.
    pub fn start(&self) -> [f64; D] {
        self.start
    }

    /// The goal, world coordinates.
    pub fn goal(&self) -> [f64; D] {
        self.goal
    }

    /// The planner.
    pub fn kind(&self) -> PlannerKind {
        self.kind
    }

    /// The resolved parameters.
    pub fn params(&self) -> &ResolvedParams {
        &self.params
    }
}

/// The planner a request gets on a `dim`-dimensional map (see
/// [`PlannerKind::resolve`]), with its parameters checked against it.
///
/// # Errors
/// `UNKNOWN_PLANNER`; `INVALID_PARAMETER` for `uniform_ratio` or
/// `engage_after` on a planner without a learned sampler.
pub fn planner_for(
    name: Option<&str>,
    params: &PlanParams,
    dim: usize,
    ctx: &PlanContext,
) -> Result<PlannerKind, ApiError> {
    let kind = PlannerKind::resolve(name, ctx.learned_available(dim))?;
    let learned_only = [
        ("uniform_ratio", params.uniform_ratio.is_some()),
        ("engage_after", params.engage_after.is_some()),
        ("inference_lag", params.inference_lag.is_some()),
        ("guided_draws", params.guided_draws.is_some()),
        ("engage_on_stall", params.engage_on_stall.is_some()),
    ];
    if let Some((name, _)) = learned_only.iter().find(|(_, set)| *set && !kind.learned()) {
        return Err(ApiError::new(
            ErrorCode::InvalidParameter,
            format!(
                "{name} applies only to rrt_star_former, not {}",
                kind.name()
            ),
        ));
    }
    Ok(kind)
}

fn point_of<const D: usize>(name: &str, v: &[f64]) -> Result<[f64; D], ApiError> {
    if v.len() != D {
        return Err(ApiError::new(
            ErrorCode::InvalidRequest,
            format!("{name} has {} coordinates but the map is {D}D", v.len()),
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(ApiError::new(
            ErrorCode::InvalidParameter,
            format!("{name} coordinates must be finite"),
        ));
    }
    let mut p = [0.0; D];
    p.copy_from_slice(v);
    Ok(p)
}

/// Strictly inside the map (the border touches the outside, never free).
fn strictly_inside<const D: usize>(grid: &Grid<D>, p: [f64; D]) -> bool {
    let c = grid.world_to_cell(p);
    let size = grid.size();
    (0..D).all(|a| c[a] > 0.0 && c[a] < size[a] as f64)
}
