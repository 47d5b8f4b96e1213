//! RRT* and Informed RRT*, generic over the dimension.
//!
//! Correct where the paper's code is not: every new edge and every rewired
//! edge is motion-checked, edge cost is the problem's [`Objective`] (the
//! Euclidean length unless the map's cell costs count), a rewire
//! propagates the cost change to all descendants, and a solution needs a
//! checked final edge into the goal, so every path ends exactly at the goal.
//!
//! Neighbour radius (Karaman & Frazzoli, as in OMPL):
//! `r(n) = min(γ · (ln n / n)^(1/d), cap)` with
//! `γ = f · (2 (1 + 1/d))^(1/d) · (μ(X_free) / ζ_d)^(1/d)`, `f = 1.1`, and
//! `cap = 5 · step` (BENCHMARK.md); the nearest node is always a parent
//! candidate. With `prune` (Informed RRT*), samples are expected from the
//! informed set, new states outside it are discarded and the tree is pruned
//! of nodes that cannot lie on a better solution after each improvement.

use std::time::Instant;

use super::checker::MotionValidator;
use super::nn::GridIndex;
use super::objective::{Objective, PathLength};
use super::sampler::{unit_ball_volume, SampleContext, Sampler};
use super::termination::{StopReason, Termination};
use super::tree::Tree;
use super::{Bounds, PlannerRng, Point};

/// Start, goal, the space to plan in and what a path costs (as OMPL's
/// `ProblemDefinition` with its optimisation objective).
#[derive(Debug, Clone)]
pub struct Problem<const D: usize, O = PathLength> {
    /// Root of the tree (assumed valid: checked when the problem is built).
    pub start: Point<D>,
    /// Goal point (assumed valid).
    pub goal: Point<D>,
    /// Sampling bounds.
    pub bounds: Bounds<D>,
    /// Measure of the free space, for the neighbour radius.
    pub free_volume: f64,
    /// What motions cost ([`PathLength`] for the classic RRT*).
    pub objective: O,
}

/// Tuning of the RRT* family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtStarConfig {
    /// Maximum length of a steering step (world units).
    pub step_size: f64,
    /// A node within this distance of the goal with a free final edge
    /// solves the problem.
    pub goal_tolerance: f64,
    /// Informed pruning (Informed RRT*).
    pub prune: bool,
    /// Upper bound of the neighbour radius, in steps.
    pub radius_cap_steps: f64,
    /// Multiplier on the theoretical lower bound of γ.
    pub rewire_factor: f64,
}

impl RrtStarConfig {
    /// Defaults for a given step: tolerance = step, no pruning.
    pub fn new(step_size: f64) -> Self {
        Self {
            step_size,
            goal_tolerance: step_size,
            prune: false,
            radius_cap_steps: 5.0,
            rewire_factor: 1.1,
        }
    }
}

/// Counters and timings of one run.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct PlanStats {
    /// Wall time to the first solution.
    pub time_to_first_solution_ms: Option<f64>,
    /// Sampler calls until the first solution.
    pub iterations_to_first_solution: Option<u64>,
    /// Tree size (root included) at the first solution.
    pub nodes_at_first_solution: Option<usize>,
    /// Cost of the first solution.
    pub initial_cost: Option<f64>,
    /// Best cost at the end.
    pub final_cost: Option<f64>,
    /// Total wall time of the run.
    pub planning_time_ms: f64,
    /// Sampler calls.
    pub iterations: u64,
    /// Alive tree nodes at the end (root included).
    pub nodes: usize,
    /// State and motion checks made.
    pub collision_checks: u64,
    /// `[t_ms, cost]` at each improvement of the best cost.
    pub cost_history: Vec<[f64; 2]>,
    /// Nodes removed by informed pruning.
    pub pruned_nodes: u64,
}

/// Result of a planning run.
#[derive(Debug, Clone)]
pub struct Outcome<const D: usize> {
    /// Start-to-goal path (empty when unsolved).
    pub path: Vec<Point<D>>,
    /// The objective's cost of `path` (its length under [`PathLength`]).
    pub cost: Option<f64>,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Statistics.
    pub stats: PlanStats,
    /// The final tree (for drawing and for re-planning).
    pub tree: Tree<D>,
}

impl<const D: usize> Outcome<D> {
    /// Whether a path was found.
    pub fn solved(&self) -> bool {
        !self.path.is_empty()
    }
}

/// Summed Euclidean length of a polyline.
pub fn path_length<const D: usize>(path: &[Point<D>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Whether a node at `p` solves the problem: within the goal tolerance and
/// with a free final edge into the goal (counted as a check).
fn connects_to_goal<const D: usize, V: MotionValidator<D>, O>(
    p: &Point<D>,
    problem: &Problem<D, O>,
    validator: &V,
    config: &RrtStarConfig,
    stats: &mut PlanStats,
) -> bool {
    let to_goal = (problem.goal - p).norm();
    if to_goal > config.goal_tolerance {
        return false;
    }
    stats.collision_checks += 1;
    to_goal < 1e-12 || validator.is_motion_valid(p, &problem.goal)
}

/// Runs RRT* (or Informed RRT* with `config.prune` and an informed sampler)
/// until `termination` says stop.
pub fn plan<const D: usize, V, S, O>(
    problem: &Problem<D, O>,
    validator: &V,
    sampler: &mut S,
    config: &RrtStarConfig,
    termination: &Termination,
    rng: &mut PlannerRng,
) -> Outcome<D>
where
    V: MotionValidator<D>,
    S: Sampler<D> + ?Sized,
    O: Objective<D>,
{
    plan_from(
        problem,
        validator,
        sampler,
        config,
        termination,
        rng,
        Tree::new(problem.start),
    )
}

/// [`plan`] continuing from `tree` (dynamic re-planning reuses the previous
/// tree after [`super::repair::repair`]). The tree must be rooted at
/// `problem.start` and every edge of it valid for `validator`; a tree with
/// another root is ignored and the run starts from scratch. Nodes already
/// within the goal tolerance are connected to the goal first (with checked
/// final edges), so a run with `stop_on_first_solution` may stop at once.
/// Under an objective other than the length, the reused tree's costs are
/// recomputed with it first.
pub fn plan_from<const D: usize, V, S, O>(
    problem: &Problem<D, O>,
    validator: &V,
    sampler: &mut S,
    config: &RrtStarConfig,
    termination: &Termination,
    rng: &mut PlannerRng,
    tree: Tree<D>,
) -> Outcome<D>
where
    V: MotionValidator<D>,
    S: Sampler<D> + ?Sized,
    O: Objective<D>,
{
    let started = Instant::now();
    let objective = &problem.objective;
    let d = D as f64;
    let step = config.step_size;
    let gamma = config.rewire_factor
        * (2.0 * (1.0 + 1.0 / d)).powf(1.0 / d)
        * (problem.free_volume.max(1e-12) / unit_ball_volume(D)).powf(1.0 / d);
    let radius_cap = config.radius_cap_steps * step;
    let c_min = (problem.goal - problem.start).norm();

    let mut tree = if (tree.pos(0) - problem.start).norm() < 1e-12 {
        tree
    } else {
        Tree::new(problem.start)
    };
    if tree.len() > 1 && !objective.is_length() {
        tree.recompute_costs(|a, b| objective.motion_cost(a, b));
    }
    // Buckets of two steps: near queries (radius ≤ 5 steps, usually 1–3)
    // then touch a handful of buckets.
    let mut index = GridIndex::new(
        problem.bounds.lo.into(),
        problem.bounds.hi.into(),
        2.0 * step,
    );
    let mut stats = PlanStats::default();
    // Goal nodes with the cost of their final edge into the goal.
    let mut goal_nodes: Vec<(u32, f64)> = Vec::new();
    let mut best: Option<(f64, u32)> = None;
    for id in 0..tree.id_count() as u32 {
        if !tree.node(id).alive {
            continue;
        }
        let pos = tree.pos(id);
        index.insert(id, &pos);
        if connects_to_goal(&pos, problem, validator, config, &mut stats) {
            let to_goal = objective.motion_cost(&pos, &problem.goal);
            goal_nodes.push((id, to_goal));
            let cost = tree.cost(id) + to_goal;
            if best.is_none_or(|(b, _)| cost < b) {
                best = Some((cost, id));
            }
        }
    }
    if let Some((cost, _)) = best {
        // Solved by the reused tree before any new sample.
        stats.time_to_first_solution_ms = Some(started.elapsed().as_secs_f64() * 1e3);
        stats.iterations_to_first_solution = Some(0);
        stats.nodes_at_first_solution = Some(tree.len());
        stats.initial_cost = Some(cost);
        stats
            .cost_history
            .push([stats.time_to_first_solution_ms.unwrap_or(0.0), cost]);
    }
    let mut last_prune_cost = f64::INFINITY;
    let mut near: Vec<u32> = Vec::new();
    let mut candidates: Vec<(f64, u32, bool, f64)> = Vec::new();
    let mut stack: Vec<u32> = Vec::new();

    let stop_reason = loop {
        if let Some(reason) =
            termination.check(started, stats.iterations, tree.len(), best.map(|b| b.0))
        {
            break reason;
        }
        let ctx = SampleContext {
            bounds: &problem.bounds,
            start: problem.start,
            goal: problem.goal,
            best_cost: best.map(|b| b.0),
            tree: &tree,
            iteration: stats.iterations,
        };
        let x_rand = sampler.sample(&ctx, rng);
        stats.iterations += 1;
        if !x_rand.iter().all(|v| v.is_finite()) {
            continue;
        }
        let Some(nearest) = index.nearest(&x_rand) else {
            continue;
        };
        let x_nearest = tree.pos(nearest);
        let offset = x_rand - x_nearest;
        let dist = offset.norm();
        if dist < 1e-9 {
            continue;
        }
        let x_new = if dist > step {
            x_nearest + offset * (step / dist)
        } else {
            x_rand
        };
        if let Some((c_best, _)) = best {
            if config.prune
                && (x_new - problem.start).norm() + (x_new - problem.goal).norm() > c_best
            {
                continue;
            }
        }
        stats.collision_checks += 1;
        if !validator.is_state_valid(&x_new) {
            continue;
        }
        stats.collision_checks += 1;
        if !validator.is_motion_valid(&x_nearest, &x_new) {
            continue;
        }

        // Choose the cheapest valid parent among the near set and `nearest`.
        let n = tree.len() as f64 + 1.0;
        let radius = (gamma * (n.ln() / n).powf(1.0 / d)).min(radius_cap);
        near.clear();
        index.within(&x_new, radius, &mut near);
        candidates.clear();
        // (cost through the candidate, candidate, motion known valid,
        // motion cost); the objective is symmetric, so the motion cost also
        // serves the rewiring below.
        let edge = objective.motion_cost(&x_nearest, &x_new);
        candidates.push((tree.cost(nearest) + edge, nearest, true, edge));
        for &c in &near {
            if c != nearest {
                let edge = objective.motion_cost(&tree.pos(c), &x_new);
                candidates.push((tree.cost(c) + edge, c, false, edge));
            }
        }
        candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut parent = (nearest, edge);
        for cand in candidates.iter_mut() {
            if !cand.2 {
                stats.collision_checks += 1;
                cand.2 = validator.is_motion_valid(&tree.pos(cand.1), &x_new);
                if !cand.2 {
                    continue;
                }
            }
            parent = (cand.1, cand.3);
            break;
        }
        let new_id = tree.add_with_cost(x_new, parent.0, parent.1);
        index.insert(new_id, &x_new);
        let new_cost = tree.cost(new_id);

        // Rewire neighbours through the new node when that is cheaper.
        let mut rewired = false;
        for &(_, c, known_valid, edge) in &candidates {
            if c == parent.0 {
                continue;
            }
            let via = new_cost + edge;
            if via + 1e-12 < tree.cost(c) {
                let valid = known_valid || {
                    stats.collision_checks += 1;
                    validator.is_motion_valid(&x_new, &tree.pos(c))
                };
                if valid {
                    tree.reparent_with_cost(c, new_id, edge, &mut stack);
                    rewired = true;
                }
            }
        }

        // Goal connection: within tolerance and a free final edge.
        let new_goal_node = connects_to_goal(&x_new, problem, validator, config, &mut stats);
        if new_goal_node {
            goal_nodes.push((new_id, objective.motion_cost(&x_new, &problem.goal)));
        }
        if !(new_goal_node || (rewired && !goal_nodes.is_empty())) {
            continue;
        }
        let candidate_best = goal_nodes
            .iter()
            .map(|&(g, to_goal)| (tree.cost(g) + to_goal, g))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((cost, node)) = candidate_best else {
            continue;
        };
        if best.is_none_or(|(b, _)| cost + 1e-12 < b) {
            let t_ms = started.elapsed().as_secs_f64() * 1e3;
            if best.is_none() {
                stats.time_to_first_solution_ms = Some(t_ms);
                stats.iterations_to_first_solution = Some(stats.iterations);
                stats.nodes_at_first_solution = Some(tree.len());
                stats.initial_cost = Some(cost);
            }
            best = Some((cost, node));
            stats.cost_history.push([t_ms, cost]);
            if config.prune && cost < last_prune_cost * 0.99 && cost > c_min {
                last_prune_cost = cost;
                let (start, goal) = (problem.start, problem.goal);
                let removed = tree.prune(|n| (n.pos - start).norm() + (n.pos - goal).norm() > cost);
                for &r in &removed {
                    index.remove(r, &tree.pos(r));
                }
                stats.pruned_nodes += removed.len() as u64;
                goal_nodes.retain(|&(g, _)| tree.node(g).alive);
            }
        }
    };

    let (path, cost) = match best {
        Some((_, node)) => {
            let mut path = tree.branch(node);
            if (tree.pos(node) - problem.goal).norm() >= 1e-12 {
                path.push(problem.goal);
            }
            let cost = objective.path_cost(&path);
            (path, Some(cost))
        }
        None => (Vec::new(), None),
    };
    stats.final_cost = cost;
    stats.nodes = tree.len();
    stats.planning_time_ms = started.elapsed().as_secs_f64() * 1e3;
    Outcome {
        path,
        cost,
        stop_reason,
        stats,
        tree,
    }
}
