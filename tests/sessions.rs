//! Planning sessions over HTTP (`/v1/sessions`), in process: create, read,
//! update (a blocking patch re-plans around it, checked by the independent
//! validator on the updated map; a bad batch changes nothing), delete, idle
//! expiry, the session limit and per-key isolation.

use axum::body::Body;
use axum::http::{header, Method, Request, Response, StatusCode};
use axum::Router;
use http_body_util::BodyExt;
use rrtformer::http::config::Config;
use rrtformer::http::{app, AppState};
use rrtformer::map::Grid;
use rrtformer::validate::validate_path;
use serde_json::{json, Value};
use tower::ServiceExt;

const KEY_A: &str = "key-a-0123456789abcdef";
const KEY_B: &str = "key-b-0123456789abcdef";

fn config() -> Config {
    Config {
        workers: 2,
        ..Config::default()
    }
}

fn router(config: Config) -> Router {
    app(AppState::new(config))
}

fn request(method: Method, uri: &str, body: Option<&Value>, key: Option<&str>) -> Request<Body> {
    let mut b = Request::builder().method(method).uri(uri);
    if let Some(k) = key {
        b = b.header(header::AUTHORIZATION, format!("Bearer {k}"));
    }
    match body {
        Some(v) => b
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(serde_json::to_vec(v).unwrap()))
            .unwrap(),
        None => b.body(Body::empty()).unwrap(),
    }
}

async fn send(app: &Router, req: Request<Body>) -> (StatusCode, Value) {
    let (status, _, v) = send_and_retry_after(app, req).await;
    (status, v)
}

/// As [`send`], with the response's `Retry-After` header.
async fn send_and_retry_after(
    app: &Router,
    req: Request<Body>,
) -> (StatusCode, Option<String>, Value) {
    let resp: Response<Body> = app.clone().oneshot(req).await.unwrap();
    let status = resp.status();
    let retry_after = resp
        .headers()
        .get(header::RETRY_AFTER)
        .map(|v| v.to_str().unwrap().to_string());
    let bytes = resp.into_body().collect().await.unwrap().to_bytes();
    let v = if bytes.is_empty() {
        Value::Null
    } else {
        serde_json::from_slice(&bytes).unwrap()
    };
    (status, retry_after, v)
}

const W: usize = 30;
const H: usize = 20;

/// A free 30 × 20 map at 1 m, start left, goal right.
fn body() -> Value {
    json!({
        "map": {"format": "grid", "size": [W, H], "resolution": 1.0, "cells": vec![0; W * H]},
        "start": [2.5, 10.5],
        "goal": [27.5, 10.5],
        "planner": "rrt_star",
        "params": {"seed": 5, "max_time_ms": 50, "replan_time_ms": 50}
    })
}

/// A wall across column 15 leaving only rows 18–19 open.
fn wall() -> Value {
    json!({"type": "map_patch", "x": 15, "y": 0, "width": 1, "height": 18, "data": vec![100; 18]})
}

async fn create(app: &Router, key: Option<&str>) -> (String, Value) {
    let (status, v) = send(
        app,
        request(Method::POST, "/v1/sessions", Some(&body()), key),
    )
    .await;
    assert_eq!(status, StatusCode::CREATED, "{v}");
    (v["id"].as_str().unwrap().to_string(), v)
}

fn path_of(v: &Value) -> Vec<[f64; 2]> {
    serde_json::from_value(v["path"].clone()).unwrap()
}

#[tokio::test]
async fn a_blocking_patch_gets_a_new_plan_that_avoids_it() {
    let app = router(config());
    let (id, created) = create(&app, None).await;
    assert_eq!(uuid::Uuid::parse_str(&id).unwrap().get_version_num(), 4);
    assert_eq!(created["map_version"], 0);
    assert_eq!(created["plan"]["status"], "solved");
    let uri = format!("/v1/sessions/{id}/updates");
    let (status, v) = send(&app, request(Method::POST, &uri, Some(&wall()), None)).await;
    assert_eq!(status, StatusCode::OK, "{v}");
    assert_eq!(v["map_version"], 1);
    assert_eq!(v["replanned"], true);
    assert_eq!(v["reason"], "blocked");
    // Independent check on the updated map.
    let mut grid = Grid::<2>::empty([W, H], 1.0, [0.0, 0.0]).unwrap();
    for y in 0..18 {
        grid.set_blocked([15, y], true);
    }
    let path = path_of(&v["plan"]);
    validate_path(
        &grid,
        [2.5, 10.5],
        [27.5, 10.5],
        &path,
        v["plan"]["cost"].as_f64().unwrap(),
    )
    .unwrap();
    assert!(
        path.iter().any(|p| p[1] > 18.0),
        "the path must pass the gap: {path:?}"
    );
    // GET shows the same state.
    let (status, info) = send(
        &app,
        request(Method::GET, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(info["map_version"], 1);
    assert_eq!(info["plan"], v["plan"]);
    assert_eq!(info["replans"], 1);
    // A patch away from the path keeps it.
    let corner =
        json!({"type": "map_patch", "x": 0, "y": 0, "width": 2, "height": 1, "data": [100, 100]});
    let (_, kept) = send(&app, request(Method::POST, &uri, Some(&corner), None)).await;
    assert_eq!(
        (kept["map_version"].clone(), kept["replanned"].clone()),
        (json!(2), json!(false))
    );
    assert_eq!(kept["reason"], Value::Null);
    assert_eq!(kept["plan"], v["plan"]);
}

#[tokio::test]
async fn an_invalid_update_changes_nothing() {
    let app = router(config());
    let (id, created) = create(&app, None).await;
    let uri = format!("/v1/sessions/{id}/updates");
    let batch = json!([wall(), {"type": "map_patch", "x": 29, "y": 0, "width": 2, "height": 1, "data": [0, 0]}]);
    let (status, v) = send(&app, request(Method::POST, &uri, Some(&batch), None)).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{v}");
    assert_eq!(v["code"], "INVALID_UPDATE");
    assert!(
        v["detail"].as_str().unwrap().starts_with("updates[1]"),
        "{v}"
    );
    let (_, info) = send(
        &app,
        request(Method::GET, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(info["map_version"], 0);
    assert_eq!(info["plan"], created["plan"]);
    // Unknown update types are malformed requests.
    let (status, v) = send(
        &app,
        request(Method::POST, &uri, Some(&json!({"type": "teleport"})), None),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{v}");
}

#[tokio::test]
async fn robot_and_goal_updates_replan() {
    let app = router(config());
    let (id, _) = create(&app, None).await;
    let uri = format!("/v1/sessions/{id}/updates");
    let (_, v) = send(
        &app,
        request(
            Method::POST,
            &uri,
            Some(&json!({"type": "robot", "position": [8.5, 4.5]})),
            None,
        ),
    )
    .await;
    assert_eq!(v["reason"], "robot_moved");
    assert_eq!(path_of(&v["plan"])[0], [8.5, 4.5]);
    let (_, v) = send(
        &app,
        request(
            Method::POST,
            &uri,
            Some(&json!({"type": "goal", "position": [20.5, 15.5]})),
            None,
        ),
    )
    .await;
    assert_eq!(v["reason"], "goal_changed");
    assert_eq!(*path_of(&v["plan"]).last().unwrap(), [20.5, 15.5]);
}

/// A session's memory is admitted before it plans: a create that the
/// sessions' memory budget cannot hold is refused at once, and with auth on
/// one key cannot take every place.
#[tokio::test]
async fn the_memory_budget_and_the_key_quota_refuse_a_create_before_it_plans() {
    let one = rrtformer::session::footprint_bytes((W * H) as u64);
    let app = router(Config {
        max_session_bytes: one * 3 / 2,
        ..config()
    });
    create(&app, None).await;
    let (status, v) = send(
        &app,
        request(Method::POST, "/v1/sessions", Some(&body()), None),
    )
    .await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(v["code"], "TOO_MANY_SESSIONS");
    assert!(
        v["detail"].as_str().unwrap().contains("max_session_bytes"),
        "{v}"
    );

    let (a, b) = ("key-a-0123456789abcdef", "key-b-0123456789abcdef");
    let app = router(Config {
        api_keys: vec![a.into(), b.into()],
        max_sessions_per_key: 2,
        ..config()
    });
    create(&app, Some(a)).await;
    create(&app, Some(a)).await;
    let (status, v) = send(
        &app,
        request(Method::POST, "/v1/sessions", Some(&body()), Some(a)),
    )
    .await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    assert!(
        v["detail"]
            .as_str()
            .unwrap()
            .contains("max_sessions_per_key"),
        "{v}"
    );
    create(&app, Some(b)).await;
}

#[tokio::test]
async fn delete_expiry_limit_and_unknown_ids() {
    let app = router(Config {
        max_sessions: 1,
        session_ttl_s: 0.3,
        retry_after_s: 7,
        ..config()
    });
    let (id, _) = create(&app, None).await;
    let (status, retry_after, v) = send_and_retry_after(
        &app,
        request(Method::POST, "/v1/sessions", Some(&body()), None),
    )
    .await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(v["code"], "TOO_MANY_SESSIONS");
    // It says when to come back, with the configured retry_after_s.
    assert_eq!(retry_after.as_deref(), Some("7"));
    let (status, _) = send(
        &app,
        request(Method::DELETE, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(status, StatusCode::NO_CONTENT);
    let (status, v) = send(
        &app,
        request(Method::GET, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(
        (status, v["code"].clone()),
        (StatusCode::NOT_FOUND, json!("NOT_FOUND"))
    );
    // Idle TTL: gone after 0.3 s without a request.
    let (id, _) = create(&app, None).await;
    tokio::time::sleep(std::time::Duration::from_millis(450)).await;
    let (status, _) = send(
        &app,
        request(Method::GET, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    let (status, _) = send(
        &app,
        request(Method::GET, "/v1/sessions/not-a-uuid", None, None),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn a_session_is_visible_only_to_the_key_that_created_it() {
    let app = router(Config {
        api_keys: vec![KEY_A.into(), KEY_B.into()],
        ..config()
    });
    let (id, _) = create(&app, Some(KEY_A)).await;
    let uri = format!("/v1/sessions/{id}");
    assert_eq!(
        send(&app, request(Method::GET, &uri, None, Some(KEY_A)))
            .await
            .0,
        StatusCode::OK
    );
    assert_eq!(
        send(&app, request(Method::GET, &uri, None, Some(KEY_B)))
            .await
            .0,
        StatusCode::NOT_FOUND
    );
    assert_eq!(
        send(&app, request(Method::DELETE, &uri, None, Some(KEY_B)))
            .await
            .0,
        StatusCode::NOT_FOUND
    );
    assert_eq!(
        send(&app, request(Method::GET, &uri, None, None)).await.0,
        StatusCode::UNAUTHORIZED
    );
    assert_eq!(
        send(&app, request(Method::DELETE, &uri, None, Some(KEY_A)))
            .await
            .0,
        StatusCode::NO_CONTENT
    );
}

#[tokio::test]
async fn updates_beyond_the_rate_limit_are_refused_and_change_nothing() {
    let app = router(Config {
        max_update_rate: 3.0,
        retry_after_s: 7,
        ..config()
    });
    let (id, _) = create(&app, None).await;
    let far = json!({"type": "map_patch", "x": 0, "y": 0, "width": 1, "height": 1, "data": [100]});
    let uri = format!("/v1/sessions/{id}/updates");
    // A burst of one second's worth is admitted...
    for _ in 0..3 {
        let (status, _) = send(&app, request(Method::POST, &uri, Some(&far), None)).await;
        assert_eq!(status, StatusCode::OK);
    }
    // ...the next one is not, and is not applied.
    let wall = wall();
    let (status, retry_after, v) =
        send_and_retry_after(&app, request(Method::POST, &uri, Some(&wall), None)).await;
    assert_eq!(
        (status, v["code"].clone()),
        (StatusCode::TOO_MANY_REQUESTS, json!("RATE_LIMITED"))
    );
    assert_eq!(retry_after.as_deref(), Some("7"));
    let (_, info) = send(
        &app,
        request(Method::GET, &format!("/v1/sessions/{id}"), None, None),
    )
    .await;
    assert_eq!(info["map_version"], 1, "only the first patch changed cells");
    assert_eq!(info["updates_applied"], 3);
    // Tokens come back at the configured rate.
    tokio::time::sleep(std::time::Duration::from_millis(400)).await;
    let (status, _) = send(&app, request(Method::POST, &uri, Some(&wall), None)).await;
    assert_eq!(status, StatusCode::OK);
}

/// The cells of a `grid` map with `cells_base64`, as ROS values.
fn cells_of(map: &Value) -> Vec<i8> {
    use base64::Engine;
    let b64 = map["cells_base64"].as_str().expect("cells_base64");
    base64::engine::general_purpose::STANDARD
        .decode(b64)
        .unwrap()
        .into_iter()
        .map(|b| b as i8)
        .collect()
}

#[tokio::test]
async fn get_with_include_map_returns_the_current_map_with_its_version() {
    let app = router(config());
    let (id, _) = create(&app, None).await;
    let uri = format!("/v1/sessions/{id}");
    // Without ?include=map there is no map.
    let (status, plain) = send(&app, request(Method::GET, &uri, None, None)).await;
    assert_eq!(status, StatusCode::OK);
    assert!(plain.get("map").is_none(), "{plain}");
    // The wall, and a costly cell (ROS 50) away from it, from another client.
    let costly =
        json!({"type": "map_patch", "x": 3, "y": 2, "width": 1, "height": 1, "data": [50]});
    let updates = format!("{uri}/updates");
    let (status, v) = send(
        &app,
        request(Method::POST, &updates, Some(&json!([wall(), costly])), None),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{v}");
    let (status, info) = send(
        &app,
        request(Method::GET, &format!("{uri}?include=map"), None, None),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{info}");
    assert_eq!(info["map_version"], 1);
    assert_eq!(info["plan"], v["plan"], "map and plan are one state");
    let map = &info["map"];
    assert_eq!(map["format"], "grid");
    assert_eq!(map["size"], json!([W, H]));
    assert_eq!(map["resolution"], 1.0);
    assert_eq!(map["origin"], json!([0.0, 0.0]));
    let cells = cells_of(map);
    assert_eq!(cells.len(), W * H);
    for y in 0..H {
        for x in 0..W {
            let want = if x == 15 && y < 18 {
                100
            } else if (x, y) == (3, 2) {
                50 // a cost comes back as the least value that costs as much
            } else {
                0
            };
            assert_eq!(cells[y * W + x], want, "cell ({x}, {y})");
        }
    }
    // The map as returned is a map the service plans on: the same wall.
    let plan = json!({
        "map": map, "start": [2.5, 10.5], "goal": [27.5, 10.5], "planner": "rrt_star",
        "params": {"seed": 5, "max_time_ms": 200, "occupied_threshold": 99}
    });
    let (status, planned) = send(&app, request(Method::POST, "/v1/plan", Some(&plan), None)).await;
    assert_eq!(status, StatusCode::OK, "{planned}");
    assert_eq!(planned["status"], "solved");
    assert!(
        path_of(&planned).iter().any(|p| p[1] > 18.0),
        "around the wall"
    );
    // Another value is refused with its code.
    let (status, bad) = send(
        &app,
        request(Method::GET, &format!("{uri}?include=tree"), None, None),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(bad["code"], "INVALID_REQUEST");
    // A malformed query string is a problem too, not axum's plain text
    // (`send` parses the body as JSON; schemathesis found this one).
    let (status, dup) = send(
        &app,
        request(
            Method::GET,
            &format!("{uri}?include=map&include=map"),
            None,
            None,
        ),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(dup["code"], "INVALID_REQUEST");
    assert!(dup["detail"].as_str().unwrap().contains("include"), "{dup}");
}

#[tokio::test]
async fn the_returned_map_is_the_inflated_one_the_planner_checks() {
    let app = router(config());
    let mut b = body();
    b["map"]["cells"][15 + 10 * W] = json!(100); // one obstacle cell at (15, 10)
    b["start"] = json!([2.5, 2.5]);
    b["params"]["robot_radius"] = json!(1.0);
    let (status, created) = send(&app, request(Method::POST, "/v1/sessions", Some(&b), None)).await;
    assert_eq!(status, StatusCode::CREATED, "{created}");
    let id = created["id"].as_str().unwrap();
    let (status, info) = send(
        &app,
        request(
            Method::GET,
            &format!("/v1/sessions/{id}?include=map"),
            None,
            None,
        ),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{info}");
    let cells = cells_of(&info["map"]);
    // The cell and its four neighbours (centres 1 m away) are blocked.
    for (x, y) in [(15, 10), (14, 10), (16, 10), (15, 9), (15, 11)] {
        assert_eq!(cells[y * W + x], 100, "({x}, {y})");
    }
    assert_ne!(
        cells[11 * W + 16],
        100,
        "a diagonal neighbour is √2 m away: free"
    );
    assert_eq!(cells[10 * W + 12], 0, "far cells stay free");
}
