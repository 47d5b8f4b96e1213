//! Domain plans to the wire: [`plan_response`] builds the response body of
//! a [`Plan`], [`tree_edges`] the drawing of its tree. The only place that
//! fills `ResponseStats`.

use super::plan::Plan;
use super::solve::ms;
use crate::api::response::{PlanResponse, PlanStatus, ResponseStats};
use crate::planning::{StopReason, Tree};

/// Tree edges, world coordinates, for drawing.
pub type TreeEdges = Vec<(Vec<f64>, Vec<f64>)>;

/// The response body of `plan`.
pub fn plan_response<const D: usize>(plan: &Plan<D>) -> PlanResponse {
    let stats = &plan.stats;
    let learned = plan.learned.as_ref();
    let status = match plan.stop_reason {
        _ if plan.solved() => PlanStatus::Solved,
        StopReason::NoValidPath => PlanStatus::NoValidPath,
        StopReason::TimeBudget => PlanStatus::Timeout,
        _ => PlanStatus::NoPath,
    };
    PlanResponse {
        status,
        nav2_error_code: status.nav2_error_code(),
        path: plan.path.iter().map(|p| p.to_vec()).collect(),
        cost: plan.cost,
        length: plan.measures.map(|m| m.length),
        max_cell_cost: plan.measures.map(|m| m.max_cell_cost),
        mean_cell_cost: plan.measures.map(|m| m.mean_cell_cost()),
        planner: plan.kind.name().to_string(),
        seed: plan.seed,
        model: learned.map(|l| l.model.clone()),
        stats: ResponseStats {
            time_to_first_solution_ms: stats.time_to_first_solution_ms,
            iterations_to_first_solution: stats.iterations_to_first_solution,
            nodes_at_first_solution: stats.nodes_at_first_solution,
            initial_cost: stats.initial_cost,
            final_cost: plan.raw_cost,
            smoothed_cost: plan.smoothed_cost,
            planning_time_ms: stats.planning_time_ms,
            iterations: stats.iterations,
            nodes: stats.nodes,
            collision_checks: stats.collision_checks,
            cost_history: stats.cost_history.clone(),
            stop_reason: plan.stop_reason.name().to_string(),
            learned_samples: learned.map(|l| l.stats.learned_samples),
            uniform_samples: learned.map(|l| l.stats.uniform_samples),
            guided_samples: learned.map(|l| l.stats.guided_samples),
            inference_calls: learned.map(|l| l.stats.inference_calls),
            inference_time_ms: learned.map(|l| ms(l.stats.inference_time)),
            inference_wait_ms: learned.map(|l| ms(l.stats.inference_wait)),
            model_stalls: learned.map(|l| l.stats.stalls),
            encoder_time_ms: learned.map(|l| ms(l.encoder_time)),
            encoder_cache_hit: learned.map(|l| l.cache_hit),
            engaged_at_iteration: learned.and_then(|l| l.engaged_at),
            reused_nodes: plan.reused_nodes,
        },
        ros_path: None,
        tree: None,
    }
}

/// Every edge of `tree`, world coordinates.
pub fn tree_edges<const D: usize>(tree: &Tree<D>) -> TreeEdges {
    tree.edges()
        .map(|(a, b)| (a.iter().copied().collect(), b.iter().copied().collect()))
        .collect()
}
