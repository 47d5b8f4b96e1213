//! [`SessionPlan`]: a session's current plan in domain types, and the two
//! checks made on it — is it still free on a changed map
//! ([`path_free`]), and can it be cut to start at the robot ([`trim`]).

use crate::api::planners::PlannerKind;
use crate::engine::Plan;
use crate::map::Grid;
use crate::planning::{CostWeightedLength, Objective, Point, StopReason, Tree};
use crate::validate::validate_plan;

/// Why a session's plan ended: the planner's own reason, or no run at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStop {
    /// The planner ran and stopped for this reason.
    Planner(StopReason),
    /// The robot or the goal is inside an (inflated) obstacle, so nothing
    /// ran; later updates try again.
    StartOrGoalBlocked,
}

/// The planner and seed a blocked re-plan would have run with (what a
/// plan without a run still reports).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Blocked {
    /// The session's planner.
    pub kind: PlannerKind,
    /// The requested seed (0 when none was given).
    pub seed: u64,
}

/// A session's current plan: the latest planner run (its path trimmed to
/// the robot as it moves along it), or no path because the robot or goal
/// became blocked after that run.
///
/// The latest run is kept while blocked for its tree: the next re-plan
/// repairs it once the way clears.
#[derive(Debug, Clone)]
pub struct SessionPlan<const D: usize> {
    /// The latest run. Its `path` and `cost` are the session's (trimmed);
    /// its `tree` is the run's informed core (see
    /// [`super::MAX_SESSION_TREE_NODES`]), rooted where the robot was then.
    latest: Plan<D>,
    /// `Some` when the robot or goal became blocked after `latest`.
    blocked: Option<Blocked>,
}

impl<const D: usize> SessionPlan<D> {
    /// The plan of a finished run.
    pub(super) fn new(run: Plan<D>) -> Self {
        Self {
            latest: run,
            blocked: None,
        }
    }

    /// The run this plan is, or `None` when the robot or goal is blocked
    /// (there is no path and nothing ran).
    pub fn run(&self) -> Option<&Plan<D>> {
        match self.blocked {
            None => Some(&self.latest),
            Some(_) => None,
        }
    }

    /// The planner behind the plan.
    pub fn planner(&self) -> PlannerKind {
        self.blocked.map_or(self.latest.kind, |b| b.kind)
    }

    /// The seed the plan reports.
    pub fn seed(&self) -> u64 {
        self.blocked.map_or(self.latest.seed, |b| b.seed)
    }

    /// Robot to goal, world coordinates; empty without a path.
    pub fn path(&self) -> &[[f64; D]] {
        match self.run() {
            Some(run) => &run.path,
            None => &[],
        }
    }

    /// Length of [`Self::path`]; `None` without a path.
    pub fn cost(&self) -> Option<f64> {
        self.run().and_then(|run| run.cost)
    }

    /// Whether there is a path.
    pub fn solved(&self) -> bool {
        self.cost().is_some()
    }

    /// Why the plan ended.
    pub fn stop(&self) -> PlanStop {
        match self.run() {
            Some(run) => PlanStop::Planner(run.stop_reason),
            None => PlanStop::StartOrGoalBlocked,
        }
    }

    /// The tree the next re-plan repairs (the latest run's, blocked or not).
    pub fn tree(&self) -> &Tree<D> {
        &self.latest.tree
    }

    /// The same run, now starting at the robot (see [`trim`]).
    pub(super) fn trim_to(&mut self, path: Vec<[f64; D]>, cost: f64) {
        self.latest.path = path;
        self.latest.cost = Some(cost);
    }

    /// No path for now; the latest run is kept for its tree.
    pub(super) fn block(&mut self, blocked: Blocked) {
        self.blocked = Some(blocked);
    }
}

/// The cost on `grid` of `plan`'s path under the objective with
/// `cost_weight`, if it has one that is still free there (checked, and the
/// cost recomputed, by the independent validator).
pub(super) fn path_cost_now<const D: usize>(
    grid: &Grid<D>,
    plan: &SessionPlan<D>,
    cost_weight: f64,
) -> Option<f64> {
    plan.cost()?;
    let path = plan.path();
    let (first, last) = (path.first()?, path.last()?);
    let points: Vec<Point<D>> = path.iter().map(|p| Point::<D>::from(*p)).collect();
    let cost = CostWeightedLength::new(grid, cost_weight).path_cost(&points);
    validate_plan(grid, *first, *last, path, cost_weight, cost).ok()?;
    Some(cost)
}

/// `path` cut to start at `robot`, with its cost, if the robot is within
/// `step_size` of the path and the cut path from the robot to `goal` passes
/// the independent validator on `grid`. `None` for an empty path.
pub(super) fn trim<const D: usize>(
    grid: &Grid<D>,
    robot: [f64; D],
    goal: [f64; D],
    path: &[[f64; D]],
    step_size: f64,
    cost_weight: f64,
) -> Option<(Vec<[f64; D]>, f64)> {
    let path: Vec<Point<D>> = path.iter().map(|p| Point::<D>::from(*p)).collect();
    let first = path.first()?;
    let r = Point::<D>::from(robot);
    let (mut best, mut best_d) = (0usize, (first - r).norm());
    for (i, w) in path.windows(2).enumerate() {
        let seg = w[1] - w[0];
        let len2 = seg.norm_squared();
        let t = if len2 > 0.0 {
            ((r - w[0]).dot(&seg) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (w[0] + seg * t - r).norm();
        if d < best_d - 1e-12 {
            (best, best_d) = (i, d);
        }
    }
    if best_d > step_size {
        return None;
    }
    let mut out = vec![r];
    for p in &path[(best + 1).min(path.len())..] {
        if (p - out[out.len() - 1]).norm() > 1e-9 {
            out.push(*p);
        }
    }
    let cost = CostWeightedLength::new(grid, cost_weight).path_cost(&out);
    let arrays: Vec<[f64; D]> = out.iter().map(|p| (*p).into()).collect();
    validate_plan(grid, robot, goal, &arrays, cost_weight, cost).ok()?;
    Some((arrays, cost))
}
