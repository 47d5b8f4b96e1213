//! The HTTP router, in process (`tower::ServiceExt::oneshot`): every route,
//! every error code with its status, `application/problem+json` and stable
//! `code`, and the cross-cutting behaviour (gzip, request ids, auth, the
//! `max_time_ms` cap, overload, panics).

mod common;

use std::time::Duration;

use axum::body::Body;
use axum::http::{header, Method, Request, Response, StatusCode};
use axum::Router;
use http_body_util::BodyExt;
use rrtformer::api::problem::ErrorCode;
use rrtformer::http::config::Config;
use rrtformer::http::{app, AppState};
use serde_json::{json, Value};
use tower::ServiceExt;

use common::{
    assert_valid_solution, gzip, panicky_executor, plan_body, wait_until, walled_map, Gate,
    PANIC_MARKER, PANIC_SEED,
};

const KEY: &str = "test-key-0123456789abcdef";

fn config() -> Config {
    Config {
        workers: 2,
        queue_capacity: 8,
        ..Config::default()
    }
}

fn router() -> Router {
    app(AppState::new(config()))
}

async fn send(app: &Router, req: Request<Body>) -> Response<Body> {
    app.clone()
        .oneshot(req)
        .await
        .expect("router is infallible")
}

async fn body_bytes(resp: Response<Body>) -> Vec<u8> {
    resp.into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec()
}

async fn body_json(resp: Response<Body>) -> Value {
    let bytes = body_bytes(resp).await;
    serde_json::from_slice(&bytes)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&bytes)))
}

fn post_json(uri: &str, body: impl Into<Body>) -> Request<Body> {
    Request::builder()
        .method(Method::POST)
        .uri(uri)
        .header(header::CONTENT_TYPE, "application/json")
        .body(body.into())
        .unwrap()
}

fn plan_req(v: &Value) -> Request<Body> {
    post_json("/v1/plan", serde_json::to_vec(v).unwrap())
}

fn get(uri: &str) -> Request<Body> {
    Request::builder().uri(uri).body(Body::empty()).unwrap()
}

fn header_str<'a>(resp: &'a Response<Body>, name: &str) -> Option<&'a str> {
    resp.headers().get(name).map(|v| v.to_str().unwrap())
}

/// Asserts a problem response (status, media type, body fields) and returns
/// the body.
async fn expect_problem(resp: Response<Body>, code: ErrorCode) -> Value {
    let status = resp.status();
    let ctype = header_str(&resp, "content-type").map(str::to_string);
    let body = body_json(resp).await;
    assert_eq!(status.as_u16(), code.http_status(), "{body}");
    assert_eq!(ctype.as_deref(), Some("application/problem+json"), "{body}");
    assert_eq!(body["code"], code.as_str(), "{body}");
    assert_eq!(body["status"], code.http_status(), "{body}");
    assert_eq!(
        body["type"],
        format!("urn:rrtformer:problem:{}", code.as_str())
    );
    assert!(body["title"].as_str().is_some_and(|t| !t.is_empty()));
    assert!(body["detail"].as_str().is_some_and(|t| !t.is_empty()));
    body
}

async fn plan_problem(app: &Router, v: Value, code: ErrorCode) -> Value {
    expect_problem(send(app, plan_req(&v)).await, code).await
}

fn with(mut v: Value, key: &str, value: Value) -> Value {
    v[key] = value;
    v
}

fn with_param(mut v: Value, key: &str, value: Value) -> Value {
    v["params"][key] = value;
    v
}

fn example(name: &str) -> Vec<u8> {
    std::fs::read(format!("examples/{name}")).unwrap()
}

// ---------------------------------------------------------------- routes --

#[tokio::test]
async fn plan_solves_and_returns_a_valid_path() {
    let app = router();
    let resp = send(&app, plan_req(&plan_body(7))).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(header_str(&resp, "content-type"), Some("application/json"));
    let v = body_json(resp).await;
    assert_valid_solution(&v, [2.5, 2.5], [17.5, 2.5]);
    assert_eq!(v["planner"], "rrt_star");
    assert_eq!(v["seed"], 7);
    assert_eq!(v["stats"]["stop_reason"], "first_solution");

    // The shipped example, as the CI smoke test sends it.
    let resp = send(&app, post_json("/v1/plan", example("grid_2d.json"))).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(body_json(resp).await["status"], "solved");
}

#[tokio::test]
async fn planners_lists_every_planner_with_one_default() {
    let resp = send(&router(), get("/v1/planners")).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(header_str(&resp, "content-type"), Some("application/json"));
    let v = body_json(resp).await;
    let planners = v["planners"].as_array().unwrap();
    let names: Vec<&str> = planners
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"rrt_star"), "{names:?}");
    assert!(names.contains(&"informed_rrt_star"), "{names:?}");
    assert!(names.contains(&"rrt_star_former"), "{names:?}");
    // Without models, rrt_star is the default for both dimensions and the
    // learned planner runs on none.
    let by_name = |n: &str| planners.iter().find(|p| p["name"] == n).unwrap().clone();
    assert_eq!(by_name("rrt_star")["default_for"], json!([2, 3]));
    assert_eq!(by_name("rrt_star_former")["default_for"], json!([]));
    assert_eq!(by_name("rrt_star_former")["dimensions"], json!([]));
    assert!(planners
        .iter()
        .all(|p| !p["parameters"].as_array().unwrap().is_empty()));
    assert_eq!(v["models"], json!([]));
}

#[tokio::test]
async fn with_models_the_learned_planner_is_listed_and_observed() {
    let state = AppState::new(config()).with_models(Some(common::committed_models()));
    let app = app(state);
    let v = body_json(send(&app, get("/v1/planners")).await).await;
    let planners = v["planners"].as_array().unwrap();
    let former = planners
        .iter()
        .find(|p| p["name"] == "rrt_star_former")
        .unwrap();
    // Listed for both dimensions, and with the models loaded the default
    // for both (PlannerKind::DEFAULT, by measurement).
    assert_eq!(former["dimensions"], json!([2, 3]));
    assert_eq!(former["default_for"], json!([2, 3]));
    let uniform = planners.iter().find(|p| p["name"] == "rrt_star").unwrap();
    assert_eq!(uniform["default_for"], json!([]));
    for name in [
        "uniform_ratio",
        "engage_after",
        "guided_draws",
        "engage_on_stall",
    ] {
        assert!(former["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == name));
    }
    let models: Vec<&str> = v["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(models, ["rrtformer2d", "rrtformer3d"]);
    assert_eq!(v["models"][0]["sha256"].as_str().unwrap().len(), 12);
    let ready = body_json(send(&app, get("/readyz")).await).await;
    assert_eq!(ready["models"], json!(["rrtformer2d", "rrtformer3d"]));

    // A request naming no planner runs the measured default
    // (rrt_star_former, see PlannerKind::DEFAULT); naming another runs it.
    let mut body = plan_body(3);
    body["planner"] = json!("rrt_star");
    let resp = send(&app, plan_req(&body)).await;
    assert_eq!(resp.status(), StatusCode::OK);
    let v = body_json(resp).await;
    assert_eq!(v["planner"], "rrt_star");
    assert!(v.get("model").is_none(), "{v}");
    let resp = send(&app, plan_req(&plan_body(3))).await;
    assert_eq!(resp.status(), StatusCode::OK);
    let v = body_json(resp).await;
    assert_valid_solution(&v, [2.5, 2.5], [17.5, 2.5]);
    assert_eq!(v["planner"], "rrt_star_former");
    assert_eq!(v["model"]["name"], "rrtformer2d");
    assert!(v["stats"]["inference_calls"].as_u64().is_some(), "{v}");
    let text = String::from_utf8(body_bytes(send(&app, get("/metrics")).await).await).unwrap();
    assert_eq!(
        metric(&text, "rrtformer_inference_duration_seconds_count"),
        Some(1.0),
        "{text}"
    );
}

#[tokio::test]
async fn the_learned_planner_without_models_is_model_unavailable() {
    let mut body = plan_body(1);
    body["planner"] = json!("rrt_star_former");
    let resp = send(&router(), plan_req(&body)).await;
    assert_eq!(resp.status(), StatusCode::SERVICE_UNAVAILABLE);
    expect_problem(resp, ErrorCode::ModelUnavailable).await;
}

#[tokio::test]
async fn healthz_and_readyz_then_not_ready_once_shutting_down() {
    let state = AppState::new(config());
    let app = app(state.clone());
    let resp = send(&app, get("/healthz")).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(body_json(resp).await, json!({"status": "ok"}));

    let resp = send(&app, get("/readyz")).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(
        body_json(resp).await,
        json!({"status": "ready", "workers": 2, "models": []})
    );

    state.shutdown.begin();
    let resp = send(&app, get("/readyz")).await;
    assert_eq!(resp.status(), StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(body_json(resp).await["status"], "not_ready");
    // Liveness is unaffected.
    assert_eq!(send(&app, get("/healthz")).await.status(), StatusCode::OK);

    // A drained pool is not ready either.
    let state = AppState::new(config());
    let app2 = rrtformer::http::app(state.clone());
    state.pool.shutdown();
    assert_eq!(
        send(&app2, get("/readyz")).await.status(),
        StatusCode::SERVICE_UNAVAILABLE
    );
}

fn metric(text: &str, series: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.strip_prefix(series)?.strip_prefix(' ')?.parse().ok())
}

async fn metrics_text(app: &Router) -> String {
    let resp = send(app, get("/metrics")).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(
        header_str(&resp, "content-type"),
        Some("text/plain; version=0.0.4; charset=utf-8")
    );
    String::from_utf8(body_bytes(resp).await).unwrap()
}

#[tokio::test]
async fn metrics_counters_move() {
    let app = router();
    let before = metrics_text(&app).await;
    let ok = "rrtformer_http_requests_total{route=\"/v1/plan\",status=\"200\"}";
    let bad = "rrtformer_http_requests_total{route=\"/v1/plan\",status=\"422\"}";
    let count = "rrtformer_http_request_duration_seconds_count{route=\"/v1/plan\"}";
    assert_eq!(metric(&before, ok), None);
    assert_eq!(
        metric(&before, "rrtformer_planning_duration_seconds_count"),
        Some(0.0)
    );
    assert_eq!(metric(&before, "rrtformer_plan_queue_depth"), Some(0.0));
    assert_eq!(metric(&before, "rrtformer_plans_in_flight"), Some(0.0));

    for seed in [1, 2] {
        assert_eq!(
            send(&app, plan_req(&plan_body(seed))).await.status(),
            StatusCode::OK
        );
    }
    let bad_planner = with(plan_body(1), "planner", json!("nope"));
    assert_eq!(
        send(&app, plan_req(&bad_planner)).await.status(),
        StatusCode::UNPROCESSABLE_ENTITY
    );

    let after = metrics_text(&app).await;
    assert_eq!(metric(&after, ok), Some(2.0), "{after}");
    assert_eq!(metric(&after, bad), Some(1.0), "{after}");
    assert_eq!(metric(&after, count), Some(3.0), "{after}");
    assert_eq!(
        metric(&after, "rrtformer_planning_duration_seconds_count"),
        Some(2.0)
    );
    // The first /metrics scrape itself was counted too.
    assert_eq!(
        metric(
            &after,
            "rrtformer_http_requests_total{route=\"/metrics\",status=\"200\"}"
        ),
        Some(1.0)
    );
}

// ----------------------------------------------------------- error codes --

#[tokio::test]
async fn invalid_request_malformed_json_missing_field_wrong_dimension() {
    let app = router();
    let resp = send(&app, post_json("/v1/plan", r#"{"map": {"format": "grid""#)).await;
    expect_problem(resp, ErrorCode::InvalidRequest).await;

    let mut missing = plan_body(1);
    missing.as_object_mut().unwrap().remove("goal");
    let body = plan_problem(&app, missing, ErrorCode::InvalidRequest).await;
    assert!(body["detail"].as_str().unwrap().contains("goal"), "{body}");

    let unknown_field = with(plan_body(1), "colour", json!("red"));
    plan_problem(&app, unknown_field, ErrorCode::InvalidRequest).await;

    let three_d = with(plan_body(1), "start", json!([2.5, 2.5, 1.0]));
    let body = plan_problem(&app, three_d, ErrorCode::InvalidRequest).await;
    assert!(body["detail"].as_str().unwrap().contains("2D"), "{body}");
}

#[tokio::test]
async fn map_errors() {
    let app = router();
    let mut short = plan_body(1);
    short["map"]["cells"] = json!([0, 0, 0]);
    plan_problem(&app, short, ErrorCode::InvalidMap).await;

    let mut bad_b64 = plan_body(1);
    bad_b64["map"].as_object_mut().unwrap().remove("cells");
    bad_b64["map"]["cells_base64"] = json!("not base64!!");
    plan_problem(&app, bad_b64, ErrorCode::InvalidMap).await;

    // 200 cells against a limit of 100.
    let small = app_with(Config {
        max_cells_2d: 100,
        ..config()
    });
    let body = plan_problem(&small, plan_body(1), ErrorCode::MapTooLarge).await;
    assert_eq!(body["status"], 413);
    // The same request is fine under the default limit.
    assert_eq!(
        send(&app, plan_req(&plan_body(1))).await.status(),
        StatusCode::OK
    );
}

/// A `PoseStamped` end in another frame than the map's is refused with the
/// frames named; one in the map's frame plans, and an unreachable goal is
/// a 200 `no_valid_path` with Nav2's code.
#[tokio::test]
async fn ros_poses_in_the_wrong_frame_are_refused_and_walled_goals_are_no_valid_path() {
    let app = router();
    let pose = |frame: &str, x: f64, y: f64| json!({"header": {"frame_id": frame}, "pose": {"position": {"x": x, "y": y}}});
    let map = json!({"format": "grid", "size": [20, 15], "resolution": 1.0,
                     "cells": vec![0i8; 20 * 15]});
    let odom = json!({"map": map, "start": pose("odom", 2.5, 2.5), "goal": [17.5, 2.5]});
    let body = plan_problem(&app, odom, ErrorCode::FrameMismatch).await;
    assert!(
        body["detail"].as_str().unwrap().contains("\"odom\""),
        "{body}"
    );
    let ok = json!({"map": map, "start": pose("map", 2.5, 2.5), "goal": pose("", 17.5, 2.5),
                    "planner_id": "GridBased"});
    let resp = send(&app, plan_req(&ok)).await;
    assert_eq!(resp.status(), StatusCode::OK);
    let body = body_json(resp).await;
    assert_eq!(body["status"], "solved", "{body}");
    assert_eq!(body["path"][0], json!([2.5, 2.5]));
    assert_eq!(body["nav2_error_code"], 0);
    // A wall across the map at x = 10.
    let cells: Vec<i8> = (0..20 * 15)
        .map(|i| if i % 20 == 10 { 100 } else { 0 })
        .collect();
    let walled = json!({"map": {"format": "grid", "size": [20, 15], "resolution": 1.0, "cells": cells},
                        "start": [2.5, 2.5], "goal": [17.5, 2.5]});
    let resp = send(&app, plan_req(&walled)).await;
    assert_eq!(resp.status(), StatusCode::OK);
    let body = body_json(resp).await;
    assert_eq!(body["status"], "no_valid_path", "{body}");
    assert_eq!(body["nav2_error_code"], 208);
    assert_eq!(body["stats"]["stop_reason"], "no_valid_path");
}

/// A start on a cell sent as unknown (−1) is refused as occupied, and the
/// message says unknown (and how to plan through it).
#[tokio::test]
async fn a_start_on_an_unknown_cell_says_unknown() {
    let app = router();
    let mut cells = vec![0i8; 20 * 15];
    cells[2 + 2 * 20] = -1; // the cell holding the start (2.5, 2.5)
    cells[17 + 2 * 20] = 100; // the goal's (17.5, 2.5)
    let base = |cells: &[i8], extra: Value| {
        json!({"map": {"format": "grid", "size": [20, 15], "resolution": 1.0, "cells": cells},
               "start": [2.5, 2.5], "goal": [17.5, 2.5], "params": extra})
    };
    let body = plan_problem(&app, base(&cells, json!({})), ErrorCode::StartOccupied).await;
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("unknown cell") && detail.contains("allow_unknown"),
        "{detail}"
    );
    // The goal's cell is an obstacle: said as before.
    let mut free_start = cells.clone();
    free_start[2 + 2 * 20] = 0;
    let body = plan_problem(&app, base(&free_start, json!({})), ErrorCode::GoalOccupied).await;
    assert!(
        body["detail"].as_str().unwrap().contains("obstacle cell"),
        "{body}"
    );
    // With allow_unknown the start is free.
    let mut free_goal = cells.clone();
    free_goal[17 + 2 * 20] = 0;
    let resp = send(
        &app,
        plan_req(&base(&free_goal, json!({"allow_unknown": true}))),
    )
    .await;
    assert_eq!(resp.status(), StatusCode::OK);
}

fn app_with(config: Config) -> Router {
    app(AppState::new(config))
}

#[tokio::test]
async fn start_and_goal_errors() {
    let app = router();
    let cases = [
        ("start", json!([-1.0, 2.5]), ErrorCode::StartOutsideMap),
        ("start", json!([0.0, 2.5]), ErrorCode::StartOutsideMap),
        ("goal", json!([17.5, 10.0]), ErrorCode::GoalOutsideMap),
        ("goal", json!([25.0, 2.5]), ErrorCode::GoalOutsideMap),
        ("start", json!([10.5, 2.5]), ErrorCode::StartOccupied),
        ("goal", json!([10.5, 7.5]), ErrorCode::GoalOccupied),
    ];
    for (field, value, code) in cases {
        plan_problem(&app, with(plan_body(1), field, value), code).await;
    }
    // Inflation by the robot radius makes a nearby start occupied.
    let inflated = with_param(
        with(plan_body(1), "start", json!([8.5, 2.5])),
        "robot_radius",
        json!(2.0),
    );
    plan_problem(&app, inflated, ErrorCode::StartOccupied).await;
}

#[tokio::test]
async fn invalid_parameter_and_unknown_planner() {
    let app = router();
    for (key, value) in [
        ("goal_bias", json!(1.5)),
        ("step_size", json!(0)),
        ("max_time_ms", json!(-5)),
        ("occupied_threshold", json!(101)),
        ("max_iterations", json!(0)),
    ] {
        let body = plan_problem(
            &app,
            with_param(plan_body(1), key, value),
            ErrorCode::InvalidParameter,
        )
        .await;
        assert!(body["detail"].as_str().unwrap().contains(key), "{body}");
    }
    let body = plan_problem(
        &app,
        with(plan_body(1), "planner", json!("rrt_sharp")),
        ErrorCode::UnknownPlanner,
    )
    .await;
    assert!(
        body["detail"].as_str().unwrap().contains("rrt_sharp"),
        "{body}"
    );
}

#[tokio::test]
async fn unsupported_media_type_and_encoding() {
    let app = router();
    let body = serde_json::to_vec(&plan_body(1)).unwrap();
    let text = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "text/plain")
        .body(Body::from(body.clone()))
        .unwrap();
    expect_problem(send(&app, text).await, ErrorCode::UnsupportedMediaType).await;

    let none = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .body(Body::from(body.clone()))
        .unwrap();
    expect_problem(send(&app, none).await, ErrorCode::UnsupportedMediaType).await;

    let br = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_ENCODING, "br")
        .body(Body::from(body.clone()))
        .unwrap();
    let problem = expect_problem(send(&app, br).await, ErrorCode::UnsupportedMediaType).await;
    assert!(
        problem["detail"].as_str().unwrap().contains("br"),
        "{problem}"
    );

    // Parameters and case in the media type are fine.
    let charset = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "Application/JSON; charset=utf-8")
        .body(Body::from(body))
        .unwrap();
    assert_eq!(send(&app, charset).await.status(), StatusCode::OK);
}

#[tokio::test]
async fn gzip_bodies_are_accepted() {
    let app = router();
    let raw = serde_json::to_vec(&plan_body(3)).unwrap();
    let req = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_ENCODING, "gzip")
        .body(Body::from(gzip(&raw)))
        .unwrap();
    let resp = send(&app, req).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_valid_solution(&body_json(resp).await, [2.5, 2.5], [17.5, 2.5]);

    // Bytes that are not gzip at all.
    let req = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_ENCODING, "gzip")
        .body(Body::from(raw))
        .unwrap();
    expect_problem(send(&app, req).await, ErrorCode::InvalidRequest).await;
}

#[tokio::test]
async fn responses_are_gzipped_for_clients_that_accept_it() {
    let app = router();
    let raw = serde_json::to_vec(&plan_body(3)).unwrap();
    let plain = body_json(send(&app, post_json("/v1/plan", raw.clone())).await).await;

    let mut req = post_json("/v1/plan", raw);
    req.headers_mut()
        .insert(header::ACCEPT_ENCODING, "gzip".parse().unwrap());
    let resp = send(&app, req).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(header_str(&resp, "content-encoding"), Some("gzip"));
    assert!(header_str(&resp, "x-request-id").is_some());
    let zipped = body_bytes(resp).await;
    let mut unzipped = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::GzDecoder::new(zipped.as_slice()),
        &mut unzipped,
    )
    .unwrap();
    let value: Value = serde_json::from_slice(&unzipped).unwrap();
    assert_eq!(value["path"], plain["path"]);
    assert_valid_solution(&value, [2.5, 2.5], [17.5, 2.5]);

    // Without `Accept-Encoding` the body is plain JSON (above), and so is
    // a problem.
    let resp = send(&app, get("/v1/nope")).await;
    assert!(header_str(&resp, "content-encoding").is_none());
}

#[tokio::test]
async fn payload_too_large_raw_and_after_decompression() {
    let limit = 2048;
    let app = app_with(Config {
        max_body_bytes: limit,
        ..config()
    });
    // A raw body just over the limit.
    let mut v = plan_body(1);
    v["pad"] = json!("x".repeat(limit));
    let raw = serde_json::to_vec(&v).unwrap();
    assert!(raw.len() > limit);
    expect_problem(
        send(&app, post_json("/v1/plan", raw.clone())).await,
        ErrorCode::PayloadTooLarge,
    )
    .await;

    // A gzip body well under the limit that inflates past it (a "zip bomb").
    let bomb_plain = format!(r#"{{"pad": "{}"}}"#, " ".repeat(1_000_000));
    let bomb = gzip(bomb_plain.as_bytes());
    assert!(bomb.len() < limit / 2, "{} bytes", bomb.len());
    let req = Request::builder()
        .method(Method::POST)
        .uri("/v1/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_ENCODING, "gzip")
        .body(Body::from(bomb))
        .unwrap();
    let body = expect_problem(send(&app, req).await, ErrorCode::PayloadTooLarge).await;
    assert!(body["detail"].as_str().unwrap().contains("2048"), "{body}");

    // Under the limit it plans (the walled map's body is ~1 KB).
    let ok = serde_json::to_vec(&plan_body(1)).unwrap();
    assert!(ok.len() < limit);
    assert_eq!(
        send(&app, post_json("/v1/plan", ok)).await.status(),
        StatusCode::OK
    );
}

#[tokio::test]
async fn not_found_and_method_not_allowed() {
    let app = router();
    expect_problem(send(&app, get("/nope")).await, ErrorCode::NotFound).await;
    expect_problem(send(&app, get("/v1/plans")).await, ErrorCode::NotFound).await;
    expect_problem(
        send(&app, get("/v1/plan")).await,
        ErrorCode::MethodNotAllowed,
    )
    .await;
    let post_health = Request::builder()
        .method(Method::POST)
        .uri("/healthz")
        .body(Body::empty())
        .unwrap();
    expect_problem(send(&app, post_health).await, ErrorCode::MethodNotAllowed).await;
    let delete = Request::builder()
        .method(Method::DELETE)
        .uri("/v1/planners")
        .body(Body::empty())
        .unwrap();
    expect_problem(send(&app, delete).await, ErrorCode::MethodNotAllowed).await;
}

#[tokio::test]
async fn overloaded_when_the_only_worker_is_busy_and_there_is_no_queue() {
    let (gate, exec) = Gate::new();
    let state = AppState::with_executor(
        Config {
            workers: 1,
            queue_capacity: 0,
            retry_after_s: 7,
            ..Config::default()
        },
        exec,
    );
    let app = app(state.clone());
    let first = tokio::spawn({
        let app = app.clone();
        async move { send(&app, plan_req(&plan_body(1))).await }
    });
    wait_until("the first request to reach a worker", || {
        gate.entered() == 1
    })
    .await;

    let resp = send(&app, plan_req(&plan_body(2))).await;
    assert_eq!(
        header_str(&resp, "retry-after"),
        Some("7"),
        "the configured Retry-After"
    );
    expect_problem(resp, ErrorCode::Overloaded).await;
    assert_eq!(gate.entered(), 1, "the rejected request must not run");
    let text = metrics_text(&app).await;
    assert_eq!(
        metric(&text, "rrtformer_rejected_overload_total"),
        Some(1.0)
    );
    assert_eq!(metric(&text, "rrtformer_plans_in_flight"), Some(1.0));

    gate.open();
    let resp = first.await.unwrap();
    assert_eq!(resp.status(), StatusCode::OK);
    assert_valid_solution(&body_json(resp).await, [2.5, 2.5], [17.5, 2.5]);
    // The worker is free again.
    assert_eq!(
        send(&app, plan_req(&plan_body(3))).await.status(),
        StatusCode::OK
    );
}

/// A body that the body budget cannot hold next to one in flight is
/// refused before it is read, with `Retry-After`; the budget comes back
/// when the first request is answered.
#[tokio::test]
async fn overloaded_when_the_bodies_in_flight_would_exceed_their_budget() {
    let (gate, exec) = Gate::new();
    let body = serde_json::to_vec(&plan_body(1)).unwrap();
    let state = AppState::with_executor(
        Config {
            workers: 2,
            max_body_bytes: 4096,
            // Room for one body of this size, not two.
            max_body_bytes_in_flight: (body.len() * 3 / 2).max(4096),
            retry_after_s: 3,
            ..Config::default()
        },
        exec,
    );
    let app = app(state.clone());
    let first = tokio::spawn({
        let (app, body) = (app.clone(), body.clone());
        async move { send(&app, post_json("/v1/plan", body)).await }
    });
    wait_until("the first request to reach a worker", || {
        gate.entered() == 1
    })
    .await;
    let resp = send(&app, post_json("/v1/plan", body.clone())).await;
    assert_eq!(header_str(&resp, "retry-after"), Some("3"));
    let problem = expect_problem(resp, ErrorCode::Overloaded).await;
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("max_body_bytes_in_flight"),
        "{problem}"
    );
    assert_eq!(gate.entered(), 1, "the refused request must not run");
    gate.open();
    assert_eq!(first.await.unwrap().status(), StatusCode::OK);
    assert_eq!(
        send(&app, post_json("/v1/plan", body)).await.status(),
        StatusCode::OK,
        "the budget is given back"
    );
    assert_eq!(
        state.body_budget.available_bytes(),
        state.config.max_body_bytes_in_flight.div_ceil(1024) * 1024
    );
}

fn circles_map(side: f64, circles: &[[f64; 3]], max_time_ms: f64) -> Value {
    json!({
        "map": {"format": "obstacles", "bounds": [[0, 0], [side, side]], "resolution": 1.0,
                "circles": circles},
        "start": [1.5, 1.5], "goal": [side - 1.5, side - 1.5], "planner": "rrt_star",
        "params": {"max_time_ms": max_time_ms, "robot_radius": 0.5, "seed": 1}
    })
}

/// The 10 KB request that froze both workers for 37 s (200 circles of
/// radius 3000 on a 4096² grid) is refused before any work; a map that is
/// merely slow to build for its budget answers `BUDGET_EXCEEDED`, and
/// plans with a budget that covers it.
#[tokio::test]
async fn expensive_maps_are_refused_up_front_or_bounded_by_the_budget() {
    let app = router();
    let huge: Vec<[f64; 3]> = (0..200)
        .map(|i| [2048.0 + i as f64, 2048.0, 3000.0])
        .collect();
    let body = plan_problem(
        &app,
        circles_map(4096.0, &huge, 10.0),
        ErrorCode::MapTooLarge,
    )
    .await;
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("max_raster_cells"),
        "{body}"
    );

    // 40 small circles away from the corners, on a 2048² grid: building
    // (rasterising, inflating 4 M cells) takes longer than 0.01 ms.
    let small: Vec<[f64; 3]> = (0..40)
        .map(|i| [300.0 + 35.0 * i as f64, 1024.0, 20.0])
        .collect();
    let body = plan_problem(
        &app,
        circles_map(2048.0, &small, 0.01),
        ErrorCode::BudgetExceeded,
    )
    .await;
    assert!(
        body["detail"].as_str().unwrap().contains("max_time_ms"),
        "{body}"
    );
    let resp = send(&app, plan_req(&circles_map(2048.0, &small, 5000.0))).await;
    assert_eq!(resp.status(), StatusCode::OK);
    assert!(body_json(resp).await["status"].is_string());
}

#[tokio::test]
async fn unauthorized_without_the_right_key() {
    let app = app_with(Config {
        api_keys: vec!["another-key-fedcba9876543210".into(), KEY.into()],
        ..config()
    });
    let planners = |auth: Option<&str>| {
        let mut b = Request::builder().uri("/v1/planners");
        if let Some(a) = auth {
            b = b.header(header::AUTHORIZATION, a);
        }
        b.body(Body::empty()).unwrap()
    };
    for auth in [
        None,
        Some("Bearer wrong-key-0123456789abcdef"),
        Some(KEY),
        Some("Basic dGVzdDp0ZXN0"),
        Some("Bearer test-key-0123456789abcde"),
    ] {
        let resp = send(&app, planners(auth)).await;
        assert_eq!(header_str(&resp, "www-authenticate"), Some("Bearer"));
        let body = expect_problem(resp, ErrorCode::Unauthorized).await;
        assert!(!body.to_string().contains(KEY), "{body}");
    }
    // The scheme name is case-insensitive.
    let lower = send(&app, planners(Some(&format!("bearer {KEY}")))).await;
    assert_eq!(lower.status(), StatusCode::OK);
    let resp = send(&app, planners(Some(&format!("Bearer {KEY}")))).await;
    assert_eq!(resp.status(), StatusCode::OK);

    // POST /v1/plan needs the key too.
    expect_problem(
        send(&app, plan_req(&plan_body(1))).await,
        ErrorCode::Unauthorized,
    )
    .await;
    let mut req = plan_req(&plan_body(1));
    req.headers_mut().insert(
        header::AUTHORIZATION,
        format!("Bearer {KEY}").parse().unwrap(),
    );
    assert_eq!(send(&app, req).await.status(), StatusCode::OK);

    // Probes and metrics stay open.
    for open in ["/healthz", "/readyz", "/metrics"] {
        assert_eq!(
            send(&app, get(open)).await.status(),
            StatusCode::OK,
            "{open}"
        );
    }
}

#[tokio::test]
async fn a_panicking_planner_is_internal_and_leaks_nothing() {
    let app = app(AppState::with_executor(config(), panicky_executor()));
    let resp = send(&app, plan_req(&plan_body(PANIC_SEED))).await;
    let body = expect_problem(resp, ErrorCode::Internal).await;
    assert!(!body.to_string().contains(PANIC_MARKER), "{body}");
    assert!(!body.to_string().contains("panicked"), "{body}");
    // Both workers keep serving.
    for seed in [1, 2, 3] {
        let resp = send(&app, plan_req(&plan_body(seed))).await;
        assert_eq!(resp.status(), StatusCode::OK);
        assert_valid_solution(&body_json(resp).await, [2.5, 2.5], [17.5, 2.5]);
    }
}

#[tokio::test]
async fn every_error_code_has_a_test_here() {
    // Keeps this file honest when a code is added: list the ones covered.
    let covered = [
        ErrorCode::InvalidRequest,
        ErrorCode::InvalidMap,
        ErrorCode::MapTooLarge,
        ErrorCode::BudgetExceeded,
        ErrorCode::StartOutsideMap,
        ErrorCode::GoalOutsideMap,
        ErrorCode::StartOccupied,
        ErrorCode::GoalOccupied,
        ErrorCode::FrameMismatch,
        ErrorCode::InvalidParameter,
        ErrorCode::UnknownPlanner,
        ErrorCode::UnsupportedMediaType,
        ErrorCode::PayloadTooLarge,
        ErrorCode::NotFound,
        ErrorCode::MethodNotAllowed,
        ErrorCode::Overloaded,
        ErrorCode::Unauthorized,
        ErrorCode::ModelUnavailable,
        // Tested with the sessions they belong to, in tests/sessions.rs.
        ErrorCode::InvalidUpdate,
        ErrorCode::TooManySessions,
        ErrorCode::RateLimited,
        // Tested with the stored maps, in tests/maps_batch.rs.
        ErrorCode::MapNotFound,
        ErrorCode::MapChanged,
        ErrorCode::PreconditionFailed,
        ErrorCode::Internal,
    ];
    assert_eq!(covered.len(), ErrorCode::ALL.len());
    for c in ErrorCode::ALL {
        assert!(covered.contains(&c), "{c:?} has no HTTP test");
    }
}

// ------------------------------------------------------ cross-cutting ----

#[tokio::test]
async fn request_id_is_echoed_or_generated() {
    let app = router();
    let req = Request::builder()
        .uri("/healthz")
        .header("x-request-id", "abc-123.xyz")
        .body(Body::empty())
        .unwrap();
    let resp = send(&app, req).await;
    assert_eq!(header_str(&resp, "x-request-id"), Some("abc-123.xyz"));

    let resp = send(&app, get("/healthz")).await;
    let id = header_str(&resp, "x-request-id").expect("generated id");
    let uuid = uuid::Uuid::parse_str(id).expect("a UUID");
    assert_eq!(uuid.get_version_num(), 4);
    let other = send(&app, get("/healthz")).await;
    assert_ne!(header_str(&other, "x-request-id"), Some(id));

    // Error responses carry it too; an unusable id is replaced.
    let req = Request::builder()
        .uri("/nope")
        .header("x-request-id", "has space")
        .body(Body::empty())
        .unwrap();
    let resp = send(&app, req).await;
    assert_eq!(resp.status(), StatusCode::NOT_FOUND);
    let id = header_str(&resp, "x-request-id").unwrap();
    assert!(uuid::Uuid::parse_str(id).is_ok(), "{id}");
}

#[tokio::test]
async fn max_time_ms_is_capped_by_the_configuration() {
    let app = app_with(Config {
        max_time_ms: 100.0,
        ..config()
    });
    // No iteration cap and no early stop: only the time budget ends it.
    let v = json!({"map": walled_map(), "start": [2.5, 2.5], "goal": [17.5, 2.5],
                   "params": {"max_time_ms": 60000, "seed": 5}});
    let started = std::time::Instant::now();
    let resp = send(&app, plan_req(&v)).await;
    let wall = started.elapsed();
    assert_eq!(resp.status(), StatusCode::OK);
    let v = body_json(resp).await;
    assert_eq!(v["stats"]["stop_reason"], "time_budget", "{v}");
    let t = v["stats"]["planning_time_ms"].as_f64().unwrap();
    // The budget covers the whole request: building the map took a little.
    assert!((50.0..5000.0).contains(&t), "planning_time_ms {t}");
    assert!(wall < Duration::from_secs(30), "{wall:?}");
}
