//! The edge between sessions and the wire: a session's domain plan and
//! state to the DTOs of [`crate::api::session`] (the plan of a run through
//! [`engine::plan_response`], like `POST /v1/plan`), its map as a `grid`
//! map ([`map_of`]), the reason of a change, and [`SessionError`] to a
//! problem code. Nothing else in the service builds these bodies.

use std::sync::LazyLock;

use base64::Engine;

use crate::api::map_spec::{GridSpec, MapSpec};
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::response::{PlanResponse, PlanStatus, ResponseStats};
use crate::api::session::{ReplanReason as WireReason, SessionInfo};
use crate::engine;
use crate::map::values::occupancy_to_cost;
use crate::map::{Grid, MAX_CELL_COST};
use crate::on_dim;
use crate::session::{AnySession, PlanStop, ReplanReason, Session, SessionError, SessionPlan};

/// The response body of a session's current plan.
pub fn plan_dto<const D: usize>(plan: &SessionPlan<D>) -> PlanResponse {
    match plan.run() {
        Some(run) => engine::plan_response(run),
        None => no_run(plan),
    }
}

/// The body of a plan that no planner run is behind (the robot or goal is
/// blocked): no path, zero counters, and the planner and seed it would
/// have run with.
fn no_run<const D: usize>(plan: &SessionPlan<D>) -> PlanResponse {
    // A blocked end: no path can exist until the map or the ends change.
    let status = PlanStatus::NoValidPath;
    PlanResponse {
        status,
        nav2_error_code: status.nav2_error_code(),
        path: Vec::new(),
        cost: None,
        length: None,
        max_cell_cost: None,
        mean_cell_cost: None,
        planner: plan.planner().name().to_string(),
        seed: plan.seed(),
        model: None,
        stats: ResponseStats {
            time_to_first_solution_ms: None,
            iterations_to_first_solution: None,
            nodes_at_first_solution: None,
            initial_cost: None,
            final_cost: None,
            smoothed_cost: None,
            planning_time_ms: 0.0,
            iterations: 0,
            nodes: 0,
            collision_checks: 0,
            cost_history: Vec::new(),
            stop_reason: stop_reason(plan.stop()).to_string(),
            learned_samples: None,
            uniform_samples: None,
            guided_samples: None,
            inference_calls: None,
            inference_time_ms: None,
            inference_wait_ms: None,
            model_stalls: None,
            encoder_time_ms: None,
            encoder_cache_hit: None,
            engaged_at_iteration: None,
            reused_nodes: None,
        },
        ros_path: None,
        tree: None,
    }
}

/// `stats.stop_reason` on the wire.
pub fn stop_reason(stop: PlanStop) -> &'static str {
    match stop {
        PlanStop::Planner(reason) => reason.name(),
        PlanStop::StartOrGoalBlocked => "start_or_goal_blocked",
    }
}

/// The response body of the current plan of `s`.
pub fn plan_of(s: &AnySession) -> PlanResponse {
    on_dim!(s, s => plan_dto(s.plan()))
}

/// `GET /v1/sessions/{id}` of `s`, with `plan` its [`plan_of`].
pub fn info_of(id: String, s: &AnySession, plan: PlanResponse) -> SessionInfo {
    fn of<const D: usize>(id: String, s: &Session<D>, plan: PlanResponse) -> SessionInfo {
        SessionInfo {
            id,
            map_version: s.map_version(),
            robot: s.robot().to_vec(),
            goal: s.goal().to_vec(),
            plan,
            updates_applied: s.updates_applied(),
            replans: s.replans(),
            improvements: s.improvements(),
            map: None,
        }
    }
    on_dim!(s, s => of(id, s, plan))
}

/// The ROS value of a blocked cell in [`map_of`].
pub const MAP_BLOCKED: i8 = 100;

/// Per cell cost 0–[`MAX_CELL_COST`], the least ROS value (0–98) whose cost
/// ([`occupancy_to_cost`]) is at least it: read back, a cell never costs
/// less than it does in the session (values 1–98 are how ROS grids carry
/// costs; the exact cost is lost only where two costs share a value).
static ROS_VALUE_OF_COST: LazyLock<[i8; MAX_CELL_COST as usize + 1]> = LazyLock::new(|| {
    let mut table = [98; MAX_CELL_COST as usize + 1];
    for v in (0..=98i8).rev() {
        let c = usize::from(occupancy_to_cost(v));
        for slot in &mut table[..=c] {
            *slot = v;
        }
    }
    table
});

/// The map `s` plans on now, as a `grid` map (`cells_base64`): the map
/// after its updates, with its obstacles inflated by the session's
/// `robot_radius` — what the planner and the validator check against —
/// blocked cells [`MAP_BLOCKED`], free cells their cost as a ROS value
/// ([`ROS_VALUE_OF_COST`], the inflation layer's costs included). Unknown
/// cells were resolved when the session was created (blocked, or free with
/// `allow_unknown`), so none is −1.
pub fn map_of(s: &AnySession) -> MapSpec {
    fn grid<const D: usize>(g: &Grid<D>) -> GridSpec {
        let table = &*ROS_VALUE_OF_COST;
        let bytes: Vec<u8> = g
            .blocked_cells()
            .iter()
            .enumerate()
            .map(|(i, &blocked)| {
                let v = if blocked {
                    MAP_BLOCKED
                } else {
                    table[usize::from(g.cost_at(i).min(MAX_CELL_COST))]
                };
                v as u8
            })
            .collect();
        GridSpec {
            size: g.size().iter().map(|&n| n as u64).collect(),
            resolution: g.resolution(),
            origin: Some(g.origin().to_vec()),
            cells: None,
            cells_base64: Some(base64::engine::general_purpose::STANDARD.encode(bytes)),
        }
    }
    MapSpec::Grid(on_dim!(s, s => grid(s.grid())))
}

impl From<ReplanReason> for WireReason {
    fn from(r: ReplanReason) -> Self {
        match r {
            ReplanReason::Blocked => WireReason::Blocked,
            ReplanReason::RobotMoved => WireReason::RobotMoved,
            ReplanReason::GoalChanged => WireReason::GoalChanged,
            ReplanReason::Improved => WireReason::Improved,
            ReplanReason::CostIncreased => WireReason::CostIncreased,
        }
    }
}

impl From<SessionError> for ApiError {
    fn from(e: SessionError) -> Self {
        // No wildcard: a new session error needs a code decided here.
        let code = match e {
            SessionError::Engine(engine) => return engine.into(),
            SessionError::MapWork(map) => return map.into(),
            SessionError::InvalidReplanTime(_) => ErrorCode::InvalidParameter,
            SessionError::BatchTooLarge { .. }
            | SessionError::InvalidUpdate { .. }
            | SessionError::Obstacles(_) => ErrorCode::InvalidUpdate,
        };
        ApiError::new(code, e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::request::PlanRequest;
    use crate::api::session::Update;
    use crate::engine::{EngineError, PlanContext};
    use crate::map::MapError;
    use crate::session::UpdateLimits;
    use serde_json::json;

    #[test]
    fn a_blocked_plan_keeps_its_wire_form() {
        let req: PlanRequest = serde_json::from_value(json!({
            "map": {"format": "grid", "size": [20, 10], "resolution": 1.0, "cells": vec![0; 200]},
            "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
            "params": {"seed": 3, "max_time_ms": 20}
        }))
        .unwrap();
        let ctx = PlanContext::default();
        let mut s = AnySession::open(&req, None, &ctx).unwrap();
        let solved = plan_of(&s);
        assert_eq!(solved.status, PlanStatus::Solved);
        assert_eq!(solved.path[0], vec![1.5, 5.5]);
        // Cover the goal: no run, and the body says why.
        let cover = Update::MapPatch {
            x: 17,
            y: 4,
            z: None,
            width: 3,
            height: 3,
            depth: None,
            data: vec![100; 9],
        };
        s.apply(&[cover], &UpdateLimits::default(), &ctx).unwrap();
        let blocked = serde_json::to_value(plan_of(&s)).unwrap();
        assert_eq!(
            blocked,
            json!({
                "status": "no_valid_path", "nav2_error_code": 208, "path": [], "cost": null,
                "planner": "rrt_star", "seed": 3,
                "stats": {
                    "time_to_first_solution_ms": null, "iterations_to_first_solution": null,
                    "nodes_at_first_solution": null, "initial_cost": null, "final_cost": null,
                    "planning_time_ms": 0.0, "iterations": 0, "nodes": 0, "collision_checks": 0,
                    "cost_history": [], "stop_reason": "start_or_goal_blocked"
                }
            })
        );
        let info = info_of("x".into(), &s, plan_of(&s));
        assert_eq!((info.robot, info.goal), (vec![1.5, 5.5], vec![18.5, 5.5]));
    }

    #[test]
    fn a_cost_becomes_the_least_ros_value_that_costs_at_least_as_much() {
        let table = &*ROS_VALUE_OF_COST;
        assert_eq!(table[0], 0);
        for v in 0..=98i8 {
            // Every ROS value's own cost comes back as that value or one as dear.
            let c = occupancy_to_cost(v);
            assert_eq!(occupancy_to_cost(table[usize::from(c)]), c, "value {v}");
        }
        for c in 0..=MAX_CELL_COST {
            let v = table[usize::from(c)];
            assert!(occupancy_to_cost(v) >= c, "cost {c} → {v}");
            assert!(
                v == 0 || occupancy_to_cost(v - 1) < c,
                "cost {c} → {v} is the least"
            );
            assert!((0..=98).contains(&v), "a cost, never {MAP_BLOCKED}");
        }
    }

    #[test]
    fn session_errors_keep_their_codes_and_details() {
        let cases = [
            (
                SessionError::InvalidReplanTime(-1.0),
                ErrorCode::InvalidParameter,
                "replan_time_ms must be a positive finite number, got -1",
            ),
            (
                SessionError::BatchTooLarge { max: 2, got: 3 },
                ErrorCode::InvalidUpdate,
                "a batch may hold at most 2 updates, got 3",
            ),
            (
                SessionError::InvalidUpdate {
                    index: 1,
                    detail: "robot position must be finite".into(),
                },
                ErrorCode::InvalidUpdate,
                "updates[1]: robot position must be finite",
            ),
            (
                SessionError::Obstacles(MapError::Invalid("x".into())),
                ErrorCode::InvalidUpdate,
                "obstacles: invalid map: x",
            ),
            (
                SessionError::Engine(EngineError::ModelUnavailable("no model".into())),
                ErrorCode::ModelUnavailable,
                "no model",
            ),
            (
                SessionError::Engine(EngineError::Rejected(ApiError::new(
                    ErrorCode::UnknownPlanner,
                    "unknown planner",
                ))),
                ErrorCode::UnknownPlanner,
                "unknown planner",
            ),
        ];
        for (e, code, detail) in cases {
            let api = ApiError::from(e);
            assert_eq!((api.code, api.detail.as_str()), (code, detail));
        }
    }
}
