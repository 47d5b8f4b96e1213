//! Stored maps and batch planning over real HTTP: upload, plan by id (also
//! in a batch and a session), ETag and conditional requests, the digest
//! check, isolation per API key, eviction under the byte budget; batch
//! order, per-item problems, and admission when the queue cannot take it.

mod common;

use common::{assert_valid_solution, walled_map, TestServer};
use reqwest::{Client, StatusCode};
use rrtformer::http::config::Config;
use serde_json::{json, Value};

async fn start(config: Config) -> TestServer {
    TestServer::start(config, None).await
}

async fn put(s: &TestServer, id: &str, map: &Value, headers: &[(&str, &str)]) -> reqwest::Response {
    let mut req = Client::new()
        .put(s.url(&format!("/v1/maps/{id}")))
        .json(map);
    for (k, v) in headers {
        req = req.header(*k, *v);
    }
    req.send().await.unwrap()
}

async fn plan(s: &TestServer, body: &Value) -> (StatusCode, Value) {
    let r = Client::new()
        .post(s.url("/v1/plan"))
        .json(body)
        .send()
        .await
        .unwrap();
    (r.status(), r.json().await.unwrap())
}

fn by_id(id: &str) -> Value {
    json!({"id": id})
}

fn query(seed: u64) -> Value {
    json!({"start": [2.5, 2.5], "goal": [17.5, 2.5],
           "params": {"seed": seed, "stop_on_first_solution": true, "max_time_ms": 5000}})
}

#[tokio::test]
async fn a_stored_map_plans_by_id_exactly_as_inline() {
    let s = start(Config::default()).await;
    let r = put(&s, "walled", &walled_map(), &[]).await;
    assert_eq!(r.status(), StatusCode::CREATED);
    let etag = r.headers()["etag"].to_str().unwrap().to_string();
    let info: Value = r.json().await.unwrap();
    assert_eq!(etag, format!("\"{}\"", info["digest"].as_str().unwrap()));
    assert_eq!(
        (info["dimension"].clone(), info["size"].clone()),
        (json!(2), json!([20, 10]))
    );
    assert_eq!(info["format"], "grid");

    let mut inline = query(4);
    inline["map"] = walled_map();
    let mut stored = query(4);
    stored["map"] = by_id("walled");
    let (a, va) = plan(&s, &inline).await;
    let (b, vb) = plan(&s, &stored).await;
    assert_eq!((a, b), (StatusCode::OK, StatusCode::OK));
    assert_valid_solution(&vb, [2.5, 2.5], [17.5, 2.5]);
    assert_eq!(va["path"], vb["path"], "same seed, same map: same path");
    // With the digest: the same; with another: 409 MAP_CHANGED.
    stored["map"]["digest"] = info["digest"].clone();
    assert_eq!(plan(&s, &stored).await.0, StatusCode::OK);
    stored["map"]["digest"] = json!("0".repeat(64));
    let (status, problem) = plan(&s, &stored).await;
    assert_eq!(
        (status, problem["code"].clone()),
        (StatusCode::CONFLICT, json!("MAP_CHANGED"))
    );
    // Unknown id: 404 MAP_NOT_FOUND.
    stored["map"] = by_id("nope");
    let (status, problem) = plan(&s, &stored).await;
    assert_eq!(
        (status, problem["code"].clone()),
        (StatusCode::NOT_FOUND, json!("MAP_NOT_FOUND"))
    );
    // A session opens on it too.
    let mut session = query(4);
    session["map"] = by_id("walled");
    let r = Client::new()
        .post(s.url("/v1/sessions"))
        .json(&session)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let v: Value = r.json().await.unwrap();
    assert_valid_solution(&v["plan"], [2.5, 2.5], [17.5, 2.5]);
}

#[tokio::test]
async fn get_list_delete_and_conditional_requests() {
    let s = start(Config::default()).await;
    let c = Client::new();
    // If-None-Match: * creates only.
    assert_eq!(
        put(&s, "m", &walled_map(), &[("if-none-match", "*")])
            .await
            .status(),
        StatusCode::CREATED
    );
    let r = put(&s, "m", &walled_map(), &[("if-none-match", "*")]).await;
    assert_eq!(r.status(), StatusCode::PRECONDITION_FAILED);
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["code"], "PRECONDITION_FAILED");
    let info: Value = c
        .get(s.url("/v1/maps/m"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let tag = format!("\"{}\"", info["digest"].as_str().unwrap());
    // GET with the current tag: 304; with the map on request.
    let r = c
        .get(s.url("/v1/maps/m"))
        .header("if-none-match", &tag)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_MODIFIED);
    let full: Value = c
        .get(s.url("/v1/maps/m?include=map"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(full["map"], walled_map());
    assert!(info.get("map").is_none(), "the map only on request");
    // If-None-Match: * matches any current map.
    let r = c
        .get(s.url("/v1/maps/m"))
        .header("if-none-match", "*")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_MODIFIED);
    assert_eq!(full["digest"], info["digest"]);
    // If-Match with a stale tag: 412; with the current one: replaced (200).
    let mut other = walled_map();
    other["cells"][0] = json!(100);
    let stale = "\"0000\"";
    assert_eq!(
        put(&s, "m", &other, &[("if-match", stale)]).await.status(),
        StatusCode::PRECONDITION_FAILED
    );
    let r = put(&s, "m", &other, &[("if-match", &tag)]).await;
    assert_eq!(r.status(), StatusCode::OK);
    let replaced: Value = r.json().await.unwrap();
    assert_ne!(replaced["digest"], info["digest"]);
    // The old tag no longer gets a 304.
    let r = c
        .get(s.url("/v1/maps/m"))
        .header("if-none-match", &tag)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let list: Value = c
        .get(s.url("/v1/maps"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(list["maps"].as_array().unwrap().len(), 1);
    // A bad id, a bad map.
    assert_eq!(
        put(&s, "a%20b", &walled_map(), &[]).await.status(),
        StatusCode::BAD_REQUEST
    );
    let bad = json!({"format": "grid", "size": [2, 2], "cells": [0]});
    let r = put(&s, "bad", &bad, &[]).await;
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
    // Delete with a stale If-Match: 412; then 204, then 404.
    let r = c
        .delete(s.url("/v1/maps/m"))
        .header("if-match", &tag)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::PRECONDITION_FAILED);
    assert_eq!(
        c.delete(s.url("/v1/maps/m")).send().await.unwrap().status(),
        StatusCode::NO_CONTENT
    );
    let r = c.get(s.url("/v1/maps/m")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["code"], "MAP_NOT_FOUND");
}

#[tokio::test]
async fn maps_are_per_api_key_and_evicted_least_recently_used_first() {
    let keys = ["k-aaaaaaaaaaaaaaaa", "k-bbbbbbbbbbbbbbbb"];
    // Room for two walled maps and a half.
    let one = {
        use rrtformer::engine::{MapStore, Precondition};
        let store = MapStore::new(1 << 20);
        let spec = serde_json::from_value(walled_map()).unwrap();
        let (limits, budget) = (Default::default(), rrtformer::map::WorkBudget::unlimited());
        store
            .put(None, "x", spec, &Precondition::Always, &limits, &budget)
            .unwrap()
            .0
            .bytes
    };
    let s = start(Config {
        api_keys: keys.iter().map(|k| k.to_string()).collect(),
        max_map_store_bytes: 2 * one + one / 2,
        ..Config::default()
    })
    .await;
    let c = Client::new();
    let put_as = |key: &'static str, id: &'static str| {
        let url = s.url(&format!("/v1/maps/{id}"));
        let c = c.clone();
        async move {
            c.put(url)
                .bearer_auth(key)
                .json(&walled_map())
                .send()
                .await
                .unwrap()
                .status()
        }
    };
    assert_eq!(put_as(keys[0], "a").await, StatusCode::CREATED);
    // The other key does not see it, and may use the same id.
    let r = c
        .get(s.url("/v1/maps/a"))
        .bearer_auth(keys[1])
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
    assert_eq!(put_as(keys[1], "a").await, StatusCode::CREATED);
    // A third map evicts the least recently used (key 0's `a`).
    assert_eq!(put_as(keys[1], "b").await, StatusCode::CREATED);
    let r = c
        .get(s.url("/v1/maps/a"))
        .bearer_auth(keys[0])
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
    let r = c
        .get(s.url("/v1/maps/b"))
        .bearer_auth(keys[1])
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
}

#[tokio::test]
async fn a_batch_answers_in_order_with_per_item_problems() {
    let s = start(Config::default()).await;
    put(&s, "walled", &walled_map(), &[]).await;
    let mut blocked = query(1);
    blocked["goal"] = json!([10.5, 2.5]); // inside the wall
    let mut bad_param = query(2);
    bad_param["params"]["goal_bias"] = json!(2.0);
    let body = json!({"map": by_id("walled"), "queries": [query(1), blocked, query(3), bad_param, query(5)]});
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let v: Value = r.json().await.unwrap();
    let items = v["results"].as_array().unwrap();
    assert_eq!(items.len(), 5);
    for i in [0, 2, 4] {
        assert_valid_solution(&items[i], [2.5, 2.5], [17.5, 2.5]);
        assert_eq!(items[i]["seed"], json!(i + 1), "in order");
    }
    assert_eq!(items[1]["code"], "GOAL_OCCUPIED");
    assert_eq!(items[3]["code"], "INVALID_PARAMETER");
    // The same batch with the map inline gives the same plans.
    let mut inline = body.clone();
    inline["map"] = walled_map();
    let w: Value = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&inline)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(w["results"][0]["path"], items[0]["path"]);
    // No queries, or an unknown stored map: the whole batch is refused.
    let empty = json!({"map": walled_map(), "queries": []});
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&empty)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::BAD_REQUEST);
    let unknown = json!({"map": by_id("nope"), "queries": [query(1)]});
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&unknown)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn a_batch_larger_than_the_free_queue_is_refused_whole() {
    // 1 worker + 2 queue places: a batch of 4 cannot be admitted.
    let s = start(Config {
        workers: 1,
        queue_capacity: 2,
        ..Config::default()
    })
    .await;
    let body = json!({"map": walled_map(), "queries": [query(1), query(2), query(3), query(4)]});
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::SERVICE_UNAVAILABLE);
    assert!(r.headers().contains_key("retry-after"));
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["code"], "OVERLOADED");
    // Three fit.
    let body = json!({"map": walled_map(), "queries": [query(1), query(2), query(3)]});
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    // More than max_batch_queries: 400.
    let s = start(Config {
        max_batch_queries: 2,
        ..Config::default()
    })
    .await;
    let r = Client::new()
        .post(s.url("/v1/plan/batch"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::BAD_REQUEST);
}
