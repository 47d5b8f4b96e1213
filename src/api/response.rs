//! The plan response DTO.

use serde::{Deserialize, Serialize};

/// Whether a path was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// A validated path from start to goal is in `path`.
    Solved,
    /// No path within the budget; `path` is empty, stats are kept.
    NoPath,
}

/// `POST /v1/plan` response and `rrtformer plan` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PlanResponse {
    /// Solved or not.
    pub status: PlanStatus,
    /// Waypoints in world coordinates, start first, goal last.
    pub path: Vec<Vec<f64>>,
    /// Length of `path` (world units); `null` when there is no path.
    #[schema(required = true)]
    pub cost: Option<f64>,
    /// The planner that ran.
    pub planner: String,
    /// The seed used (echoed when it was chosen at random).
    pub seed: u64,
    /// Run statistics.
    pub stats: ResponseStats,
}

/// Statistics of a run (times in milliseconds, costs in world units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ResponseStats {
    /// Wall time from the start of planning to the first solution.
    #[schema(required = true)]
    pub time_to_first_solution_ms: Option<f64>,
    /// Sampler calls until the first solution.
    #[schema(required = true)]
    pub iterations_to_first_solution: Option<u64>,
    /// Tree size (root included) at the first solution.
    #[schema(required = true)]
    pub nodes_at_first_solution: Option<usize>,
    /// Cost of the first solution.
    #[schema(required = true)]
    pub initial_cost: Option<f64>,
    /// Best cost at the end, before smoothing.
    #[schema(required = true)]
    pub final_cost: Option<f64>,
    /// Cost after smoothing (only with `smooth: true`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothed_cost: Option<f64>,
    /// Planning wall time (map parsing excluded).
    pub planning_time_ms: f64,
    /// Sampler calls.
    pub iterations: u64,
    /// Tree nodes at the end (root included).
    pub nodes: usize,
    /// State and motion checks.
    pub collision_checks: u64,
    /// `[t_ms, cost]` at every improvement; costs never increase.
    pub cost_history: Vec<[f64; 2]>,
    /// Why planning stopped (`time_budget`, `max_iterations`, `max_nodes`,
    /// `first_solution`, `cost_threshold`, `cancelled`).
    pub stop_reason: String,
}
