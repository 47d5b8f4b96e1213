//! The session stream over a real socket with a real WebSocket client: the
//! first message is the current plan; a blocking patch is acknowledged and
//! followed by a plan that avoids it (checked by the independent validator
//! on the updated map); an invalid update gets an `error` and changes
//! nothing; a dropped connection leaves the session alive and a new
//! connection starts from the latest plan; the HTTP `updates` route pushes
//! to the stream too; several clients watch one session; an `obstacles`
//! session moves a box over the stream.

mod common;

use std::net::SocketAddr;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use rrtformer::http::config::Config;
use rrtformer::map::Grid;
use rrtformer::validate::validate_path;
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::Message;

const W: usize = 30;
const H: usize = 20;

async fn start() -> SocketAddr {
    start_with(Config {
        workers: 2,
        ..Config::default()
    })
    .await
}

async fn start_with(config: Config) -> SocketAddr {
    // Dropping the handle leaves the service running for the test.
    common::TestServer::start(config, None).await.addr
}

/// A free W × H grid session from (2.5, 10.5) to (27.5, 10.5).
fn grid_body() -> Value {
    json!({
        "map": {"format": "grid", "size": [W, H], "resolution": 1.0, "cells": vec![0; W * H]},
        "start": [2.5, 10.5], "goal": [27.5, 10.5], "planner": "rrt_star",
        "params": {"seed": 5, "max_time_ms": 50, "replan_time_ms": 50}
    })
}

/// Creates a session from `body` (with the bearer `key`) and returns its id.
async fn create_with(addr: SocketAddr, body: &Value, key: Option<&str>) -> String {
    let mut req = reqwest::Client::new()
        .post(format!("http://{addr}/v1/sessions"))
        .json(body);
    if let Some(k) = key {
        req = req.bearer_auth(k);
    }
    let v: Value = req.send().await.unwrap().json().await.unwrap();
    v["id"].as_str().unwrap().to_string()
}

async fn create(addr: SocketAddr) -> String {
    create_with(addr, &grid_body(), None).await
}

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn connect(addr: SocketAddr, id: &str) -> Ws {
    let (ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/v1/sessions/{id}/stream"))
        .await
        .unwrap();
    ws
}

/// The next JSON text message (pings skipped), within 10 s.
async fn next(ws: &mut Ws) -> Value {
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(10), ws.next())
            .await
            .expect("a message within 10 s")
            .expect("stream open")
            .expect("no error");
        if let Message::Text(t) = msg {
            return serde_json::from_str(t.as_str()).unwrap();
        }
    }
}

/// Reads until the stream is quiet for 400 ms (an `improved` plan may
/// follow a re-plan) and returns the newest plan message seen, or `latest`.
async fn settle(ws: &mut Ws, mut latest: Value) -> Value {
    while let Ok(Some(Ok(msg))) = tokio::time::timeout(Duration::from_millis(400), ws.next()).await
    {
        if let Message::Text(t) = msg {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == "plan" {
                assert_eq!(v["reason"], "improved", "only improvements arrive unasked");
                latest = v;
            }
        }
    }
    latest
}

async fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

fn wall() -> Value {
    json!({"type": "map_patch", "x": 15, "y": 0, "width": 1, "height": 18, "data": vec![100; 18]})
}

#[tokio::test]
async fn a_blocking_patch_is_acked_and_a_new_plan_is_pushed() {
    let addr = start().await;
    let id = create(addr).await;
    let mut ws = connect(addr, &id).await;
    let first = next(&mut ws).await;
    assert_eq!(
        (first["type"].clone(), first["map_version"].clone()),
        (json!("plan"), json!(0))
    );
    send(&mut ws, json!({"seq": 1, "update": wall()})).await;
    // The plan push and the ack may come in either order.
    let (a, b) = (next(&mut ws).await, next(&mut ws).await);
    let (ack, plan) = if a["type"] == "ack" { (a, b) } else { (b, a) };
    assert_eq!(
        ack,
        json!({"type": "ack", "seq": 1, "map_version": 1, "replanned": true})
    );
    assert_eq!(
        (
            plan["type"].clone(),
            plan["map_version"].clone(),
            plan["reason"].clone()
        ),
        (json!("plan"), json!(1), json!("blocked"))
    );
    let mut grid = Grid::<2>::empty([W, H], 1.0, [0.0, 0.0]).unwrap();
    for y in 0..18 {
        grid.set_blocked([15, y], true);
    }
    let path: Vec<[f64; 2]> = serde_json::from_value(plan["plan"]["path"].clone()).unwrap();
    validate_path(
        &grid,
        [2.5, 10.5],
        [27.5, 10.5],
        &path,
        plan["plan"]["cost"].as_f64().unwrap(),
    )
    .unwrap();

    // An improvement may follow; it is valid on the same map, and cheaper.
    let latest = settle(&mut ws, plan.clone()).await;
    assert_eq!(latest["map_version"], 1);
    let latest_path: Vec<[f64; 2]> =
        serde_json::from_value(latest["plan"]["path"].clone()).unwrap();
    let latest_cost = latest["plan"]["cost"].as_f64().unwrap();
    validate_path(&grid, [2.5, 10.5], [27.5, 10.5], &latest_path, latest_cost).unwrap();
    assert!(latest_cost <= plan["plan"]["cost"].as_f64().unwrap());

    // An invalid update: an error with the seq, and nothing changes.
    send(&mut ws, json!({"seq": 2, "update": {"type": "map_patch", "x": 29, "y": 0, "width": 5, "height": 1, "data": [0, 0, 0, 0, 0]}})).await;
    let err = next(&mut ws).await;
    assert_eq!(
        (err["type"].clone(), err["seq"].clone(), err["code"].clone()),
        (json!("error"), json!(2), json!("INVALID_UPDATE"))
    );
    let info: Value = reqwest::get(format!("http://{addr}/v1/sessions/{id}"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(info["map_version"], 1);
    assert_eq!(info["plan"], latest["plan"]);

    // Drop the connection; the session lives on, and a new stream starts
    // from the latest plan.
    drop(ws);
    tokio::time::sleep(Duration::from_millis(100)).await;
    let mut ws = connect(addr, &id).await;
    let again = next(&mut ws).await;
    assert_eq!(again["map_version"], 1);
    assert_eq!(again["plan"], latest["plan"]);
    // The plan on connect has no reason: its change came before this
    // client (the AsyncAPI document says `reason: null`).
    assert_eq!(again["reason"], Value::Null);

    // The HTTP route pushes to the stream as well: a robot far off its
    // path gets a re-plan from where it is.
    let robot = json!({"type": "robot", "position": [5.5, 2.5]});
    let r: Value = reqwest::Client::new()
        .post(format!("http://{addr}/v1/sessions/{id}/updates"))
        .json(&robot)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(r["reason"], "robot_moved");
    let pushed = next(&mut ws).await;
    assert_eq!(
        (pushed["type"].clone(), pushed["reason"].clone()),
        (json!("plan"), json!("robot_moved"))
    );
    assert_eq!(pushed["plan"], r["plan"]);
    assert_eq!(pushed["plan"]["path"][0], json!([5.5, 2.5]));

    // Deleting the session ends the stream.
    let status = reqwest::Client::new()
        .delete(format!("http://{addr}/v1/sessions/{id}"))
        .send()
        .await
        .unwrap()
        .status();
    assert_eq!(status, 204);
    let end = tokio::time::timeout(Duration::from_secs(10), async {
        loop {
            match ws.next().await {
                None | Some(Err(_)) | Some(Ok(Message::Close(_))) => return,
                Some(Ok(_)) => continue,
            }
        }
    })
    .await;
    assert!(end.is_ok(), "the stream did not end after DELETE");
}

#[tokio::test]
async fn unknown_sessions_do_not_upgrade_and_bad_messages_are_errors() {
    let addr = start().await;
    let err = tokio_tungstenite::connect_async(format!(
        "ws://{addr}/v1/sessions/00000000-0000-4000-8000-000000000000/stream"
    ))
    .await;
    match err {
        Err(tokio_tungstenite::tungstenite::Error::Http(resp)) => assert_eq!(resp.status(), 404),
        other => panic!("expected a 404, got {other:?}"),
    }
    let id = create(addr).await;
    let mut ws = connect(addr, &id).await;
    next(&mut ws).await;
    ws.send(Message::Text("not json".into())).await.unwrap();
    assert_eq!(next(&mut ws).await["code"], "INVALID_REQUEST");
    send(&mut ws, json!({"seq": 9})).await;
    let e = next(&mut ws).await;
    assert_eq!(
        (e["seq"].clone(), e["code"].clone()),
        (json!(9), json!("INVALID_REQUEST"))
    );
}

#[tokio::test]
async fn several_clients_watch_one_session() {
    let addr = start().await;
    let id = create(addr).await;
    let mut a = connect(addr, &id).await;
    let mut b = connect(addr, &id).await;
    assert_eq!(next(&mut a).await["type"], "plan");
    assert_eq!(next(&mut b).await["type"], "plan");
    // A sends; both see the re-plan, only A gets the ack.
    send(&mut a, json!({"seq": 7, "updates": [wall()]})).await;
    let (x, y) = (next(&mut a).await, next(&mut a).await);
    let ack = if x["type"] == "ack" { x } else { y };
    assert_eq!(ack["seq"], 7);
    let seen_by_b = next(&mut b).await;
    assert_eq!(
        (seen_by_b["type"].clone(), seen_by_b["reason"].clone()),
        (json!("plan"), json!("blocked"))
    );
    // B's stream carries no acks for A's messages; an improvement is the
    // only other thing that may arrive.
    let latest_b = settle(&mut b, seen_by_b).await;
    let latest_a = settle(&mut a, Value::Null).await;
    if !latest_a.is_null() {
        assert_eq!(latest_a["plan"], latest_b["plan"]);
    }
}

#[tokio::test]
async fn an_obstacle_session_moves_a_box_over_the_stream() {
    let addr = start().await;
    let body = json!({
        "map": {"format": "obstacles", "bounds": [[0, 0], [30, 20]], "resolution": 0.5,
                "rectangles": [[14, 0, 2, 8]]},
        "start": [2.5, 10.5], "goal": [27.5, 10.5], "planner": "rrt_star",
        "params": {"seed": 5, "max_time_ms": 50}
    });
    let id = create_with(addr, &body, None).await;
    let mut ws = connect(addr, &id).await;
    next(&mut ws).await;
    // A box right on the straight line; then moved away (remove + add).
    let put = |x: f64| {
        json!({"type": "obstacles", "remove": if x > 10.0 { json!(["mover"]) } else { json!([]) },
               "add": [{"id": "mover", "rectangle": [x, 8.0, 2.0, 12.0]}]})
    };
    for (seq, x) in [(1, 10.0), (2, 20.0)] {
        send(&mut ws, json!({"seq": seq, "update": put(x)})).await;
        let mut acked = false;
        let mut plan = None;
        while !(acked && plan.is_some()) {
            let m = next(&mut ws).await;
            match m["type"].as_str() {
                Some("ack") => {
                    assert_eq!(m["seq"], seq);
                    acked = true;
                    if m["replanned"] == false {
                        break;
                    }
                }
                Some("plan") if m["map_version"] == seq => plan = Some(m),
                Some("plan") => {}
                other => panic!("unexpected {other:?}: {m}"),
            }
        }
        let info: Value = reqwest::get(format!("http://{addr}/v1/sessions/{id}"))
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_eq!(info["map_version"], seq);
        // Independent check on the map as the client knows it.
        let mut grid = Grid::<2>::empty([60, 40], 0.5, [0.0, 0.0]).unwrap();
        for cx in 0..60 {
            for cy in 0..40 {
                let (wx, wy) = (0.5 * cx as f64 + 0.25, 0.5 * cy as f64 + 0.25);
                let in_wall = (14.0..=16.0).contains(&wx) && wy <= 8.0;
                let in_box = (x..=x + 2.0).contains(&wx) && (8.0..=20.0).contains(&wy);
                grid.set_blocked([cx, cy], in_wall || in_box);
            }
        }
        let path: Vec<[f64; 2]> = serde_json::from_value(info["plan"]["path"].clone()).unwrap();
        validate_path(
            &grid,
            [2.5, 10.5],
            [27.5, 10.5],
            &path,
            info["plan"]["cost"].as_f64().unwrap(),
        )
        .unwrap();
    }
}

#[tokio::test]
async fn a_stream_opens_only_for_the_key_that_created_the_session() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    const KEY_A: &str = "key-a-0123456789abcdef";
    const KEY_B: &str = "key-b-0123456789abcdef";
    let addr = start_with(Config {
        workers: 2,
        api_keys: vec![KEY_A.into(), KEY_B.into()],
        ..Config::default()
    })
    .await;
    let id = create_with(addr, &grid_body(), Some(KEY_A)).await;
    let open = |key: Option<&'static str>| {
        let url = format!("ws://{addr}/v1/sessions/{id}/stream");
        async move {
            let mut req = url.into_client_request().unwrap();
            if let Some(k) = key {
                req.headers_mut()
                    .insert("authorization", format!("Bearer {k}").parse().unwrap());
            }
            tokio_tungstenite::connect_async(req).await
        }
    };
    for (key, status) in [(Some(KEY_B), 404), (None, 401)] {
        match open(key).await {
            Err(tokio_tungstenite::tungstenite::Error::Http(resp)) => {
                assert_eq!(resp.status(), status, "{key:?}")
            }
            other => panic!("expected {status} for {key:?}, got {other:?}"),
        }
    }
    let (mut ws, _) = open(Some(KEY_A)).await.expect("the owner's key opens it");
    assert_eq!(next(&mut ws).await["type"], "plan");
}

/// The next close frame's code (text messages and pings skipped), within 10 s.
async fn close_code(ws: &mut Ws) -> u16 {
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(10), ws.next())
            .await
            .expect("a frame within 10 s");
        match msg {
            Some(Ok(Message::Close(Some(frame)))) => return frame.code.into(),
            Some(Ok(Message::Close(None))) => panic!("a close frame without a code"),
            Some(Ok(_)) => continue,
            other => panic!("expected a close frame, got {other:?}"),
        }
    }
}

#[tokio::test]
async fn a_binary_frame_is_answered_and_an_oversized_one_closes_with_1009() {
    let addr = start_with(Config {
        workers: 2,
        max_body_bytes: 4096,
        ..Config::default()
    })
    .await;
    let id = create(addr).await;
    let mut ws = connect(addr, &id).await;
    next(&mut ws).await;
    ws.send(Message::Binary(b"{\"seq\": 1}".to_vec().into()))
        .await
        .unwrap();
    let e = next(&mut ws).await;
    assert_eq!(
        (e["type"].as_str(), e["code"].as_str()),
        (Some("error"), Some("INVALID_REQUEST"))
    );
    assert!(e["detail"].as_str().unwrap().contains("text frame"), "{e}");
    // The stream still works after it.
    send(&mut ws, json!({"seq": 2, "update": {"type": "map_patch", "x": 0, "y": 0, "width": 1, "height": 1, "data": [0]}})).await;
    assert_eq!(next(&mut ws).await["type"], "ack");
    // A message over max_body_bytes: a 1009 close, not a dropped socket.
    let big = format!("{{\"seq\": 3, \"pad\": \"{}\"}}", "x".repeat(8192));
    let _ = ws.send(Message::Text(big.into())).await;
    assert_eq!(close_code(&mut ws).await, 1009);
}

#[tokio::test]
async fn a_plain_get_on_the_stream_route_is_a_problem_object() {
    let addr = start().await;
    let id = create(addr).await;
    let resp = reqwest::get(format!("http://{addr}/v1/sessions/{id}/stream"))
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    assert_eq!(resp.headers()["content-type"], "application/problem+json");
    let p: Value = resp.json().await.unwrap();
    assert_eq!(p["code"], "INVALID_REQUEST");
    assert!(p["detail"].as_str().unwrap().contains("WebSocket"), "{p}");
    // An unknown session is still a 404 first.
    let resp = reqwest::get(format!(
        "http://{addr}/v1/sessions/00000000-0000-4000-8000-000000000000/stream"
    ))
    .await
    .unwrap();
    assert_eq!(resp.status(), 404);
}

#[tokio::test]
async fn shutdown_closes_streams_with_1001_and_deletion_with_1000() {
    let server = common::TestServer::start(
        Config {
            workers: 2,
            ..Config::default()
        },
        None,
    )
    .await;
    let addr = server.addr;
    let id = create(addr).await;
    let mut deleted = connect(addr, &id).await;
    next(&mut deleted).await;
    reqwest::Client::new()
        .delete(format!("http://{addr}/v1/sessions/{id}"))
        .send()
        .await
        .unwrap();
    assert_eq!(close_code(&mut deleted).await, 1000);
    let id = create(addr).await;
    let mut ws = connect(addr, &id).await;
    next(&mut ws).await;
    let stopping = tokio::spawn(server.stop());
    assert_eq!(close_code(&mut ws).await, 1001);
    stopping.await.unwrap().unwrap();
}

#[tokio::test]
async fn with_auth_the_stream_takes_the_key_as_a_header_or_as_access_token() {
    const KEY: &str = "stream-key-0123456789";
    let addr = start_with(Config {
        workers: 2,
        api_keys: vec![KEY.to_string()],
        ..Config::default()
    })
    .await;
    let id = create_with(addr, &grid_body(), Some(KEY)).await;
    // No key: refused at the handshake.
    let bare = format!("ws://{addr}/v1/sessions/{id}/stream");
    assert!(tokio_tungstenite::connect_async(bare.as_str())
        .await
        .is_err());
    // A wrong key in the query: refused too.
    let wrong = format!("{bare}?access_token=not-the-key-00000");
    assert!(tokio_tungstenite::connect_async(wrong.as_str())
        .await
        .is_err());
    // The key in the query (what a browser can do): the session's plan.
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("{bare}?access_token={KEY}"))
        .await
        .unwrap();
    let first = next(&mut ws).await;
    assert_eq!(first["type"], "plan");
    // The query is the stream's alone: an HTTP route still needs the header.
    let status = reqwest::Client::new()
        .get(format!("http://{addr}/v1/sessions/{id}?access_token={KEY}"))
        .send()
        .await
        .unwrap()
        .status();
    assert_eq!(status, 401);
}
