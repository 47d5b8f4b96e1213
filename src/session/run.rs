//! Planner runs of a session: the first plan, a re-plan from the robot on a
//! repaired tree, and the tree kept of every run. A blocked robot or goal
//! is a [`Run::Blocked`] here, not an error: the session lives on without a
//! path.

use super::plan::Blocked;
use super::update::World;
use super::Settings;
use crate::api::request::PlanParams;
use crate::engine::{plan, planner_for, EngineError, Plan, PlanContext, PlanJob};
use crate::planning::{repair, thin, Bounds, Changed, GridChecker, MotionValidator, Point, Tree};

/// Changed regions remembered for the next tree repair; beyond this many
/// the repair re-checks the whole tree.
const MAX_STALE_REGIONS: usize = 64;

/// What one run of the session's planner gave.
#[derive(Debug)]
pub(super) enum Run<const D: usize> {
    /// A plan (solved or not), its tree thinned.
    Planned(Box<Plan<D>>),
    /// The robot or the goal is inside an obstacle: nothing ran.
    Blocked(Blocked),
}

/// Plans `job` growing `warm` and keeps the informed core of the resulting
/// tree ([`super::MAX_SESSION_TREE_NODES`]).
pub(super) fn plan_kept<const D: usize>(
    job: &PlanJob<'_, D>,
    ctx: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<Plan<D>, EngineError> {
    let mut run = plan(job, ctx, warm)?;
    run.tree = thin(
        run.tree,
        Point::<D>::from(job.goal()),
        super::MAX_SESSION_TREE_NODES,
    );
    Ok(run)
}

/// Runs the session's planner from `start` to the goal on `world` with
/// `params`, growing `warm`.
pub(super) fn run_planner<const D: usize>(
    world: &World<D>,
    start: [f64; D],
    settings: &Settings,
    params: &PlanParams,
    ctx: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<Run<D>, EngineError> {
    let kind = planner_for(settings.planner.as_deref(), params, D, ctx)?;
    let resolved = params.resolve(world.grid.resolution(), ctx.max_time_ms_cap)?;
    // As `PlanJob::from_request_parts` says it, for the messages.
    let inflated = params.robot_radius.unwrap_or(0.0) > 0.0;
    let job = PlanJob::new(&world.grid, start, world.goal, kind, resolved, inflated);
    match job.and_then(|job| plan_kept(&job, ctx, warm)) {
        Ok(run) => Ok(Run::Planned(Box::new(run))),
        // The world moved onto the robot or the goal: no path for now.
        Err(EngineError::Blocked { .. }) => Ok(Run::Blocked(Blocked {
            kind,
            seed: params.seed.unwrap_or(0),
        })),
        Err(e) => Err(e),
    }
}

/// A re-plan on `world` from the robot: repair `tree` (stale inside
/// `stale`) when the robot is free, then grow it until the first solution
/// within `replan_time_ms`.
pub(super) fn replan<const D: usize>(
    world: &World<D>,
    tree: &Tree<D>,
    stale: &Changed<D>,
    settings: &Settings,
    ctx: &PlanContext,
) -> Result<Run<D>, EngineError> {
    let params = PlanParams {
        max_time_ms: Some(settings.replan_time_ms),
        stop_on_first_solution: Some(true),
        ..settings.params.clone()
    };
    let robot = Point::<D>::from(world.robot);
    let checker = GridChecker::new(&world.grid);
    let warm = checker.is_state_valid(&robot).then(|| {
        let radius = 3.0 * settings.step_size;
        repair(tree, robot, &checker, stale, radius).0
    });
    run_planner(world, world.robot, settings, &params, ctx, warm)
}

/// Grows each changed box by `margin` (the robot radius and a cell: cells
/// are marked by their centres) and adds it to `stale`.
pub(super) fn mark_stale<const D: usize>(
    stale: &mut Changed<D>,
    regions: &[Bounds<D>],
    margin: f64,
) {
    let grown = regions.iter().map(|b| {
        let mut g = *b;
        for a in 0..D {
            g.lo[a] -= margin;
            g.hi[a] += margin;
        }
        g
    });
    match stale {
        Changed::Everywhere => {}
        Changed::Nothing => *stale = Changed::Regions(grown.collect()),
        Changed::Regions(r) => r.extend(grown),
    }
    if matches!(stale, Changed::Regions(r) if r.len() > MAX_STALE_REGIONS) {
        *stale = Changed::Everywhere;
    }
}
