//! The request/response contract end to end, through the library (`execute`)
//! and through the `rrtformer plan` binary: every example solves with a
//! validated path, defaults and seeds behave as documented, and each kind of
//! bad input gets its stable error code.

use std::process::Command;

use rrtformer::api::problem::ErrorCode;
use rrtformer::api::request::{PlanRequest, MAX_RANDOM_SEED};
use rrtformer::api::response::PlanStatus;
use rrtformer::engine::{execute, PlanContext};
use serde_json::{json, Value};

fn request(v: Value) -> PlanRequest {
    serde_json::from_value(v).expect("request parses")
}

/// A 20 × 10 map, resolution 0.5, origin (−2, 1), with a wall at x = 10
/// (cells 10, y < 8) so paths must go around its top.
fn walled_map() -> Value {
    let (w, h) = (20, 10);
    let cells: Vec<i64> = (0..w * h)
        .map(|i| if i % w == 10 && i / w < 8 { 100 } else { 0 })
        .collect();
    json!({"format": "grid", "size": [w, h], "resolution": 0.5, "origin": [-2.0, 1.0], "cells": cells})
}

fn plan_value(start: Value, goal: Value, params: Value) -> Value {
    json!({"map": walled_map(), "start": start, "goal": goal, "params": params})
}

fn code_of(v: Value) -> ErrorCode {
    match execute(&request(v), &PlanContext::default()) {
        Ok(run) => panic!("expected an error, got {:?}", run.response.status),
        Err(e) => e.code,
    }
}

#[test]
fn every_example_solves_with_a_consistent_response() {
    let mut seen = 0;
    for entry in std::fs::read_dir("examples").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        seen += 1;
        let req: PlanRequest =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let run = execute(&req, &PlanContext::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let r = &run.response;
        assert_eq!(r.status, PlanStatus::Solved, "{}", path.display());
        assert_eq!(r.path.first().unwrap(), &req.start.coords(2));
        assert_eq!(r.path.last().unwrap(), &req.goal.coords(2));
        let length: f64 = r
            .path
            .windows(2)
            .map(|w| {
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        assert!((r.cost.unwrap() - length).abs() < 1e-9);
        assert_eq!(r.stats.final_cost, r.cost);
        assert!(r.stats.cost_history.windows(2).all(|w| w[1][1] <= w[0][1]));
        assert!(r.stats.time_to_first_solution_ms.unwrap() <= r.stats.planning_time_ms);
        assert!(
            r.stats.nodes_at_first_solution.unwrap()
                <= r.stats.iterations_to_first_solution.unwrap() as usize + 1
        );
    }
    assert!(seen >= 8, "expected the example requests, found {seen}");
}

#[test]
fn defaults_seed_echo_and_determinism() {
    let base = plan_value(
        json!([-1.0, 2.0]),
        json!([7.0, 2.0]),
        json!({"max_iterations": 3000, "max_time_ms": 10000, "seed": 11}),
    );
    let a = execute(&request(base.clone()), &PlanContext::default())
        .unwrap()
        .response;
    let b = execute(&request(base), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(a.planner, "rrt_star");
    assert_eq!(a.seed, 11);
    assert_eq!(a.path, b.path);
    assert_eq!(a.stats.iterations, 3000);
    assert_eq!(a.stats.stop_reason, "max_iterations");
    // The path must climb over the wall's top (y ≥ 1 + 8·0.5 = 5).
    assert!(a.path.iter().any(|p| p[1] >= 5.0));

    let random = plan_value(
        json!([-1.0, 2.0]),
        json!([7.0, 2.0]),
        json!({"stop_on_first_solution": true}),
    );
    let r = execute(&request(random), &PlanContext::default())
        .unwrap()
        .response;
    assert!(r.seed < MAX_RANDOM_SEED);
    assert_eq!(r.stats.stop_reason, "first_solution");
    assert_eq!(r.stats.cost_history.len(), 1);
}

#[test]
fn smoothing_reports_raw_and_smoothed_costs() {
    let v = plan_value(
        json!([-1.0, 2.0]),
        json!([7.0, 2.0]),
        json!({"smooth": true, "seed": 3, "max_time_ms": 50}),
    );
    let r = execute(&request(v), &PlanContext::default())
        .unwrap()
        .response;
    let smoothed = r.stats.smoothed_cost.unwrap();
    assert!(smoothed <= r.stats.final_cost.unwrap() + 1e-9);
    assert_eq!(r.cost, Some(smoothed));
}

#[test]
fn informed_planner_and_time_cap() {
    let v = json!({"map": walled_map(), "start": [-1.0, 2.0], "goal": [7.0, 2.0], "planner": "informed_rrt_star", "params": {"max_time_ms": 60000, "seed": 1}});
    let limits = PlanContext {
        max_time_ms_cap: Some(30.0),
        ..PlanContext::default()
    };
    let r = execute(&request(v), &limits).unwrap().response;
    assert_eq!(r.planner, "informed_rrt_star");
    assert!(
        r.stats.planning_time_ms < 1000.0,
        "cap not honoured: {}",
        r.stats.planning_time_ms
    );
    assert_eq!(r.stats.stop_reason, "time_budget");
}

#[test]
fn walled_off_goal_is_no_valid_path_before_any_planning() {
    let cells: Vec<i64> = (0..400)
        .map(|i| if i % 20 == 10 { 100 } else { 0 })
        .collect();
    let v = json!({"map": {"format": "grid", "size": [20, 20], "cells": cells}, "start": [2.5, 2.5], "goal": [17.5, 17.5], "params": {"max_iterations": 2000}});
    let r = execute(&request(v), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(r.status, PlanStatus::NoValidPath);
    assert_eq!(r.nav2_error_code, 208);
    assert!(r.path.is_empty() && r.cost.is_none());
    assert_eq!(r.stats.stop_reason, "no_valid_path");
    assert_eq!((r.stats.iterations, r.stats.nodes), (0, 0));
}

#[test]
fn a_budget_too_short_for_a_connected_hard_map_is_a_timeout() {
    // A 400 x 400 serpentine: walls from alternate sides with one gap
    // each, so the goal is reachable but far from any straight line.
    let n = 400usize;
    let cells: Vec<i64> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            let wall = x % 20 == 10;
            let gap = if (x / 20) % 2 == 0 { y >= n - 3 } else { y < 3 };
            if wall && !gap {
                100
            } else {
                0
            }
        })
        .collect();
    let v = json!({"map": {"format": "grid", "size": [n, n], "cells": cells},
                   "start": [2.5, 2.5], "goal": [397.5, 2.5], "params": {"max_time_ms": 20}});
    let r = execute(&request(v.clone()), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(r.status, PlanStatus::Timeout);
    assert_eq!(r.nav2_error_code, 207);
    assert_eq!(r.stats.stop_reason, "time_budget");
    // The same map under an iteration cap is `no_path`, not a timeout.
    let mut capped = v;
    capped["params"] = json!({"max_iterations": 50, "max_time_ms": 60000});
    let r = execute(&request(capped), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(r.status, PlanStatus::NoPath);
    assert_eq!(r.stats.stop_reason, "max_iterations");
}

#[test]
fn each_bad_input_has_its_code() {
    let ok_goal = json!([7.0, 2.0]);
    // Start/goal outside (the map spans x ∈ [−2, 8], y ∈ [1, 6]); the border itself is outside.
    assert_eq!(
        code_of(plan_value(json!([-3.0, 2.0]), ok_goal.clone(), json!({}))),
        ErrorCode::StartOutsideMap
    );
    assert_eq!(
        code_of(plan_value(json!([-2.0, 2.0]), ok_goal.clone(), json!({}))),
        ErrorCode::StartOutsideMap
    );
    assert_eq!(
        code_of(plan_value(json!([-1.0, 2.0]), json!([7.0, 6.5]), json!({}))),
        ErrorCode::GoalOutsideMap
    );
    // Occupied: inside the wall, on its edge, and after inflation.
    assert_eq!(
        code_of(plan_value(json!([3.25, 2.0]), ok_goal.clone(), json!({}))),
        ErrorCode::StartOccupied
    );
    assert_eq!(
        code_of(plan_value(json!([3.0, 2.0]), ok_goal.clone(), json!({}))),
        ErrorCode::StartOccupied
    );
    assert_eq!(
        code_of(plan_value(
            json!([-1.0, 2.0]),
            json!([3.25, 3.0]),
            json!({})
        )),
        ErrorCode::GoalOccupied
    );
    assert_eq!(
        code_of(plan_value(
            json!([2.6, 2.0]),
            ok_goal.clone(),
            json!({"robot_radius": 0.6})
        )),
        ErrorCode::StartOccupied
    );
    // Dimension mismatch is a malformed request.
    assert_eq!(
        code_of(plan_value(
            json!([-1.0, 2.0, 0.0]),
            ok_goal.clone(),
            json!({})
        )),
        ErrorCode::InvalidRequest
    );
    // Parameters.
    for params in [
        json!({"step_size": 0}),
        json!({"goal_bias": 2}),
        json!({"max_time_ms": -1}),
        json!({"occupied_threshold": 200}),
        json!({"robot_radius": -1}),
    ] {
        assert_eq!(
            code_of(plan_value(
                json!([-1.0, 2.0]),
                ok_goal.clone(),
                params.clone()
            )),
            ErrorCode::InvalidParameter,
            "{params}"
        );
    }
    let mut unknown = plan_value(json!([-1.0, 2.0]), ok_goal.clone(), json!({}));
    unknown["planner"] = json!("prm_star");
    assert_eq!(code_of(unknown), ErrorCode::UnknownPlanner);
    // Maps.
    let bad_cells = json!({"map": {"format": "grid", "size": [4, 4], "cells": [0, 0, 0]}, "start": [1.5, 1.5], "goal": [2.5, 2.5]});
    assert_eq!(code_of(bad_cells), ErrorCode::InvalidMap);
    let bad_b64 = json!({"map": {"format": "grid", "size": [4, 4], "cells_base64": "***"}, "start": [1.5, 1.5], "goal": [2.5, 2.5]});
    assert_eq!(code_of(bad_b64), ErrorCode::InvalidMap);
    let huge = json!({"map": {"format": "grid", "size": [5000, 5000], "cells_base64": ""}, "start": [1.5, 1.5], "goal": [2.5, 2.5]});
    assert_eq!(code_of(huge), ErrorCode::MapTooLarge);
    let rotated = json!({"map": {"format": "occupancy_grid", "info": {"resolution": 1.0, "width": 4, "height": 4,
        "origin": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0.6, "w": 0.8}}},
        "data": vec![0; 16]}, "start": [1.5, 1.5], "goal": [2.5, 2.5]});
    assert_eq!(code_of(rotated), ErrorCode::InvalidMap);
    // Malformed JSON and unknown fields never reach the planner.
    assert!(
        serde_json::from_value::<PlanRequest>(json!({"map": walled_map(), "start": [1, 2]}))
            .is_err()
    );
    assert!(serde_json::from_value::<PlanRequest>(
        json!({"map": walled_map(), "start": [1, 2], "goal": [3, 4], "params": {"stepsize": 1}})
    )
    .is_err());
}

#[test]
fn cli_prints_response_problem_and_svg() {
    let bin = env!("CARGO_BIN_EXE_rrtformer");
    let svg = std::env::temp_dir().join(format!("rrtformer-test-{}.svg", std::process::id()));
    let out = Command::new(bin)
        .args(["plan", "examples/grid_2d.json", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let resp: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(resp["status"], "solved");
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg") && drawing.contains("<polyline"));
    let _ = std::fs::remove_file(&svg);

    let bad = std::env::temp_dir().join(format!("rrtformer-bad-{}.json", std::process::id()));
    std::fs::write(&bad, r#"{"map": {"format": "grid", "size": [4, 4], "cells": [0]}, "start": [1.5, 1.5], "goal": [2.5, 2.5]}"#).unwrap();
    let out = Command::new(bin).args(["plan"]).arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let problem: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["code"], "INVALID_MAP");
    assert_eq!(problem["status"], 422);
    std::fs::write(&bad, "{not json").unwrap();
    let out = Command::new(bin).args(["plan"]).arg(&bad).output().unwrap();
    let problem: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["code"], "INVALID_REQUEST");
    assert_eq!(problem["status"], 400);
    // Models that cannot load: a malformed map still gets its own 422, and
    // only a plan that needs the model answers MODEL_UNAVAILABLE.
    let plan_without_models = |body: &str| -> Value {
        std::fs::write(&bad, body).unwrap();
        let out = Command::new(bin)
            .arg("plan")
            .arg(&bad)
            .args(["--models", "/nonexistent/manifest.json"])
            .output()
            .unwrap();
        serde_json::from_slice(&out.stderr).unwrap()
    };
    let problem = plan_without_models(
        r#"{"map": {"format": "grid", "size": [4, 4], "cells": [0]}, "start": [1.5, 1.5], "goal": [2.5, 2.5], "planner": "rrt_star_former"}"#,
    );
    assert_eq!(problem["code"], "INVALID_MAP", "{problem}");
    let problem = plan_without_models(
        r#"{"map": {"format": "grid", "size": [4, 4], "cells": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}, "start": [1.5, 1.5], "goal": [2.5, 2.5], "planner": "rrt_star_former"}"#,
    );
    assert_eq!(problem["code"], "MODEL_UNAVAILABLE", "{problem}");
    assert!(problem["detail"]
        .as_str()
        .unwrap()
        .contains("/nonexistent/manifest.json"));
    let _ = std::fs::remove_file(&bad);
}

/// A `geometry_msgs/PoseStamped` as `ros2 topic echo --json` writes it.
fn pose_stamped(frame: &str, x: f64, y: f64, yaw: f64) -> Value {
    json!({
        "header": {"stamp": {"sec": 1_700_000_000, "nanosec": 5}, "frame_id": frame},
        "pose": {"position": {"x": x, "y": y, "z": 0.0},
                 "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()}}
    })
}

#[test]
fn a_compute_path_to_pose_shaped_request_plans_like_the_array_form() {
    // Nav2's field names: PoseStamped ends, `planner_id: GridBased`.
    let ros = json!({"map": walled_map(), "planner_id": "GridBased",
                     "start": pose_stamped("map", -1.0, 2.0, 0.0),
                     "goal": pose_stamped("", 7.0, 2.0, 1.0),
                     "params": {"seed": 4, "max_iterations": 3000}});
    let plain = plan_value(
        json!([-1.0, 2.0]),
        json!([7.0, 2.0]),
        json!({"seed": 4, "max_iterations": 3000}),
    );
    let a = execute(&request(ros), &PlanContext::default())
        .unwrap()
        .response;
    let b = execute(&request(plain), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(a.status, PlanStatus::Solved);
    assert_eq!(a.planner, b.planner);
    assert_eq!(a.path, b.path);
    assert_eq!(a.nav2_error_code, 0);
    // Another frame than the map's is refused, naming both.
    let odom = json!({"map": walled_map(), "start": pose_stamped("odom", -1.0, 2.0, 0.0), "goal": [7.0, 2.0]});
    match execute(&request(odom), &PlanContext::default()) {
        Err(e) => {
            assert_eq!(e.code, ErrorCode::FrameMismatch);
            assert!(
                e.detail.contains("\"odom\"") && e.detail.contains("\"map\""),
                "{}",
                e.detail
            );
        }
        Ok(r) => panic!("expected FRAME_MISMATCH, got {:?}", r.response.status),
    }
    // An occupancy_grid names its own frame.
    let mut og = json!({"format": "occupancy_grid", "header": {"frame_id": "world"},
        "info": {"resolution": 1.0, "width": 10, "height": 10,
                 "origin": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
        "data": vec![0; 100]});
    let world = json!({"map": og.clone(), "start": pose_stamped("world", 1.5, 1.5, 0.0), "goal": [8.5, 8.5]});
    assert!(execute(&request(world), &PlanContext::default()).is_ok());
    og["header"]["frame_id"] = json!("map");
    let wrong =
        json!({"map": og, "start": pose_stamped("world", 1.5, 1.5, 0.0), "goal": [8.5, 8.5]});
    assert_eq!(code_of(wrong), ErrorCode::FrameMismatch);
}

#[test]
fn nav_msgs_path_output_has_a_pose_per_cell_facing_along_the_path() {
    let v = json!({"map": walled_map(), "start": [-1.0, 2.0], "goal": pose_stamped("map", 7.0, 2.0, 0.7),
                   "output": "nav_msgs/Path", "params": {"seed": 2, "max_iterations": 3000}});
    let r = execute(&request(v), &PlanContext::default())
        .unwrap()
        .response;
    let ros = r.ros_path.expect("asked for nav_msgs/Path");
    assert_eq!(ros.header.frame_id, "map");
    let poses = &ros.poses;
    let first = &poses[0].pose.position;
    let last = &poses.last().unwrap().pose;
    assert_eq!((first.x, first.y), (-1.0, 2.0));
    assert_eq!((last.position.x, last.position.y), (7.0, 2.0));
    assert!((last.orientation.unwrap().yaw().unwrap() - 0.7).abs() < 1e-9);
    // At most one cell (0.5 m) apart, and at least as many poses as cells
    // of travel.
    let cost = r.cost.unwrap();
    assert!(poses.len() as f64 >= cost / 0.5);
    for (i, w) in poses.windows(2).enumerate() {
        let (a, b) = (&w[0].pose.position, &w[1].pose.position);
        let d = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
        assert!(d <= 0.5 + 1e-9 && d > 0.0, "pose {i}: {d}");
        // Every pose but the goal faces its next one.
        if i + 2 < poses.len() {
            let yaw = w[0].pose.orientation.unwrap().yaw().unwrap();
            assert!(
                ((b.y - a.y).atan2(b.x - a.x) - yaw).abs() < 1e-9,
                "pose {i}"
            );
        }
    }
    // The default stays the point array alone.
    let plain = plan_value(json!([-1.0, 2.0]), json!([7.0, 2.0]), json!({"seed": 2}));
    let body = serde_json::to_value(
        execute(&request(plain), &PlanContext::default())
            .unwrap()
            .response,
    )
    .unwrap();
    assert!(body.get("ros_path").is_none());
}

#[test]
fn include_tree_returns_the_planners_tree_edges() {
    let mut v = plan_value(
        json!([-1.0, 2.0]),
        json!([7.0, 2.0]),
        json!({"seed": 3, "max_iterations": 300}),
    );
    let plain = execute(&request(v.clone()), &PlanContext::default())
        .unwrap()
        .response;
    assert_eq!(plain.tree, None, "only on request");
    v["include_tree"] = json!(true);
    let r = execute(&request(v), &PlanContext::default())
        .unwrap()
        .response;
    let tree = r.tree.expect("the tree");
    // One edge per node but the root.
    assert_eq!(tree.len() + 1, r.stats.nodes);
    assert!(tree
        .iter()
        .all(|e| e.len() == 2 && e[0].len() == 2 && e[1].len() == 2));
    // The path's second waypoint hangs off the start in the tree.
    assert!(tree.iter().any(|e| e[0] == r.path[0] && e[1] == r.path[1]));
    assert_eq!(
        r.path, plain.path,
        "asking for the tree changes nothing else"
    );
}
