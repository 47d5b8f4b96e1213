//! The plan response DTO.

use serde::{Deserialize, Serialize};

use super::nav_path::NavPath;

/// Whether a path was found, and if not, why (the distinctions Nav2's
/// `ComputePathToPose` makes; see `nav2_error_code`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// A validated path from start to goal is in `path`.
    Solved,
    /// No path exists: the start and goal are not joined by free cells of
    /// the (inflated) map. Found before planning, in milliseconds; no
    /// budget, planner or seed would find one.
    NoValidPath,
    /// The time budget (`max_time_ms`) ran out before a path was found
    /// (one may exist: retry with a longer budget).
    Timeout,
    /// Another limit stopped the search first (`max_iterations`, the tree's
    /// node cap, or cancellation; see `stats.stop_reason`).
    NoPath,
}

impl PlanStatus {
    /// The matching `nav2_msgs/action/ComputePathToPose` result code: `NONE`
    /// (0), `TIMEOUT` (207) or `NO_VALID_PATH` (208; also for a search
    /// stopped by its iteration or node cap, as Nav2's planners report it).
    pub fn nav2_error_code(self) -> u16 {
        match self {
            PlanStatus::Solved => 0,
            PlanStatus::Timeout => 207,
            PlanStatus::NoValidPath | PlanStatus::NoPath => 208,
        }
    }
}

/// `POST /v1/plan` response and `rrtformer plan` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PlanResponse {
    /// Solved or not, and why not.
    pub status: PlanStatus,
    /// `status` as a `nav2_msgs/action/ComputePathToPose` result code: 0
    /// `NONE`, 207 `TIMEOUT`, 208 `NO_VALID_PATH`.
    #[schema(example = 0)]
    pub nav2_error_code: u16,
    /// Waypoints in world coordinates, start first, goal last.
    pub path: Vec<Vec<f64>>,
    /// The path's cost under the request's objective: its length (world
    /// units), plus `cost_weight` × ∫ c ds on maps with cell costs;
    /// recomputed by the independent validator. `null` when there is no
    /// path.
    #[schema(required = true)]
    pub cost: Option<f64>,
    /// Geometric length of `path`, world units (`cost` without the cell
    /// costs). Absent when there is no path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Highest cell cost the path runs through, as a fraction of the worst
    /// free cell (0 free … 1 = Nav2 cost 252 / ROS value 98–99). Absent
    /// when there is no path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_cell_cost: Option<f64>,
    /// Length-weighted mean cell cost along the path, same scale. Absent
    /// when there is no path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_cell_cost: Option<f64>,
    /// The planner that ran.
    pub planner: String,
    /// The seed used (echoed when it was chosen at random).
    pub seed: u64,
    /// The learned model that guided sampling (`rrt_star_former` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelRef>,
    /// Run statistics.
    pub stats: ResponseStats,
    /// `path` as a ROS `nav_msgs/Path`, when the request asked for
    /// `"output": "nav_msgs/Path"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ros_path: Option<NavPath>,
    /// The planner's final tree, when the request asked for it with
    /// `include_tree`: one `[parent, child]` pair of world points per edge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tree: Option<Vec<Vec<Vec<f64>>>>,
}

/// Which learned model ran: compare the digests with `models/manifest.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ModelRef {
    /// Model name (`rrtformer2d`, `rrtformer3d`).
    #[schema(example = "rrtformer2d")]
    pub name: String,
    /// First 12 hex digits of the sampler graph's sha256.
    #[schema(example = "70571c54cafe")]
    pub sha256: String,
    /// First 12 hex digits of the encoder graph's sha256.
    #[schema(example = "b34879be2bfd")]
    pub encoder_sha256: String,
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
    /// `rrt_star_former`: samples drawn from a predicted mixture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learned_samples: Option<u64>,
    /// `rrt_star_former`: uniform samples (the α coin). Goal-biased samples
    /// are neither learned nor uniform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform_samples: Option<u64>,
    /// `rrt_star_former`: draws down the cost-to-go guide while a model
    /// prediction was on its way (see `params.guided_draws`); neither
    /// learned nor uniform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guided_samples: Option<u64>,
    /// `rrt_star_former`: sampler-graph runs (one prediction serves many
    /// draws until the branch it conditions on changes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inference_calls: Option<u64>,
    /// `rrt_star_former`: time in the sampler graph. The graph runs on an
    /// inference thread beside the planner (see `inference_wait_ms`), so
    /// this is CPU time off the planner's path, not part of
    /// `planning_time_ms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inference_time_ms: Option<f64>,
    /// `rrt_star_former`: time the planner waited for the inference thread
    /// (part of `planning_time_ms`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inference_wait_ms: Option<f64>,
    /// `rrt_star_former`: times the model was paused for making no progress
    /// toward the goal (its draws then go uniform for a while).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_stalls: Option<u64>,
    /// `rrt_star_former`: time in the encoder (0 when the map's features
    /// were cached). With concurrent inference (`inference_lag` > 0) the
    /// encoder runs on the inference thread while the planner samples
    /// uniformly, like `inference_time_ms`, and is counted once its first
    /// prediction is used (0 when the plan ended before); with
    /// `inference_lag: 0` it runs on the planner's thread, inside
    /// `planning_time_ms` and `time_to_first_solution_ms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_time_ms: Option<f64>,
    /// `rrt_star_former`: the map's encoder features came from the cache.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_cache_hit: Option<bool>,
    /// `rrt_star_former`: the iteration at which the model engaged (see
    /// `params.engage_after`); absent when the query was solved (or the
    /// budget ran out) before it did, so no model work was done.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engaged_at_iteration: Option<u64>,
    /// Session re-plans: nodes of the previous tree kept by the repair and
    /// grown further (absent for a plan from scratch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reused_nodes: Option<usize>,
}
