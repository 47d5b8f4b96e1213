//! [`plan`]: one job from planner to a checked path — solve, smooth, and
//! the independent validation, in this one place.

use std::time::Instant;

use rand::SeedableRng;

use super::context::PlanContext;
use super::error::EngineError;
use super::job::PlanJob;
use super::solve::{solve, LearnedReport, Solution};
use crate::api::planners::PlannerKind;
use crate::map::connectivity;
use crate::planning::{
    smoothing, CostWeightedLength, GridChecker, Objective, PlanStats, PlannerRng, StopReason, Tree,
};
use crate::validate::{validate_plan, PathMeasures};

/// Shortcut attempts when `smooth` is set.
const SMOOTHING_ROUNDS: usize = 200;

/// A finished plan, in domain types: the path has passed the independent
/// validator (or is empty).
#[derive(Debug, Clone)]
pub struct Plan<const D: usize> {
    /// The planner that ran.
    pub kind: PlannerKind,
    /// The seed it ran with.
    pub seed: u64,
    /// Start to goal, world coordinates (smoothed when asked); empty when
    /// no path was found.
    pub path: Vec<[f64; D]>,
    /// The objective's cost of `path` (its length, plus `cost_weight` ×
    /// ∫ c ds on maps with cell costs); `None` when unsolved.
    pub cost: Option<f64>,
    /// The planner's own path cost before smoothing.
    pub raw_cost: Option<f64>,
    /// Cost after smoothing, when `smooth` was set and a path was found.
    pub smoothed_cost: Option<f64>,
    /// Length and cell costs of `path`, as the independent validator
    /// measured them; `None` when unsolved.
    pub measures: Option<PathMeasures>,
    /// Why the planner stopped.
    pub stop_reason: StopReason,
    /// The planner's statistics (times include every learned set-up).
    pub stats: PlanStats,
    /// What the learned sampler did (`rrt_star_former` only).
    pub learned: Option<LearnedReport>,
    /// Nodes of a warm-started tree that the run reused.
    pub reused_nodes: Option<usize>,
    /// The final tree (sessions keep it for the next re-plan).
    pub tree: Tree<D>,
}

impl<const D: usize> Plan<D> {
    /// Whether a path was found.
    pub fn solved(&self) -> bool {
        self.cost.is_some()
    }
}

/// Plans `job`, growing `warm` (the repaired tree of a previous run) when
/// given, smooths when asked, and checks the path with the independent
/// validator before it is returned.
///
/// First, a flood over the grid's free cells checks that the start and
/// goal are joined at all ([`connectivity::connected`]); when they are not,
/// no planner runs and the plan stops with [`StopReason::NoValidPath`]
/// (`warm` is kept for the next run). On an open map the flood ends as soon
/// as it reaches the goal; a flood that outlasts the request's budget
/// leaves the question to the planner.
///
/// # Errors
/// [`EngineError::ModelUnavailable`] from [`solve`];
/// [`EngineError::InvalidPath`] when the validator rejects the path (a
/// planner bug: the path is never handed out).
pub fn plan<const D: usize>(
    job: &PlanJob<'_, D>,
    ctx: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<Plan<D>, EngineError> {
    let checked = Instant::now();
    if !reachable(job, ctx) {
        return Ok(Plan {
            kind: job.kind(),
            seed: job.params().seed,
            path: Vec::new(),
            cost: None,
            raw_cost: None,
            smoothed_cost: None,
            measures: None,
            stop_reason: StopReason::NoValidPath,
            stats: PlanStats {
                planning_time_ms: checked.elapsed().as_secs_f64() * 1e3,
                ..PlanStats::default()
            },
            learned: None,
            reused_nodes: None,
            tree: warm.unwrap_or_else(|| Tree::new(job.start().into())),
        });
    }
    let reused_nodes = warm.as_ref().map(|t| t.len() - 1);
    let Solution { outcome, learned } = solve(job, ctx, warm)?;
    let params = job.params();
    let raw_cost = outcome.cost;
    let objective = CostWeightedLength::new(job.grid(), params.cost_weight);
    let (path, smoothed_cost) = if params.smooth && outcome.solved() {
        let checker = GridChecker::new(job.grid());
        let mut rng = PlannerRng::seed_from_u64(params.seed ^ 0x5300_7700);
        let p = smoothing::shortcut(
            &outcome.path,
            &checker,
            &objective,
            &mut rng,
            SMOOTHING_ROUNDS,
        );
        let c = objective.path_cost(&p);
        (p, Some(c))
    } else {
        (outcome.path, None)
    };
    let cost = (!path.is_empty()).then(|| objective.path_cost(&path));
    let path: Vec<[f64; D]> = path.iter().map(|p| (*p).into()).collect();
    let measures = match cost {
        Some(c) => Some(
            validate_plan(
                job.grid(),
                job.start(),
                job.goal(),
                &path,
                params.cost_weight,
                c,
            )
            .map_err(EngineError::InvalidPath)?,
        ),
        None => None,
    };
    Ok(Plan {
        kind: job.kind(),
        seed: params.seed,
        path,
        cost,
        raw_cost,
        smoothed_cost,
        measures,
        stop_reason: outcome.stop_reason,
        stats: outcome.stats,
        learned,
        reused_nodes,
        tree: outcome.tree,
    })
}

/// Whether the job's start and goal cells are joined by free cells; `true`
/// (let the planner try) when the flood ran out of budget. A job's ends are
/// strictly inside the map, so both cells exist.
fn reachable<const D: usize>(job: &PlanJob<'_, D>, ctx: &PlanContext) -> bool {
    let grid = job.grid();
    let cell = |p: [f64; D]| grid.containing_cell(grid.world_to_cell(p));
    let (Some(start), Some(goal)) = (cell(job.start()), cell(job.goal())) else {
        return true;
    };
    // A shared grid (a stored map) has its components labelled: a lookup.
    if let Some(labels) = grid.known_components() {
        let label = |c: [usize; D]| {
            grid.index(c.map(|v| v as i64))
                .map_or(connectivity::BLOCKED, |i| labels[i])
        };
        let (a, b) = (label(start), label(goal));
        return a != connectivity::BLOCKED && a == b;
    }
    connectivity::connected(grid, start, goal, &ctx.work_budget()).unwrap_or(true)
}
