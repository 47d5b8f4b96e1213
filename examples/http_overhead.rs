//! The service's per-request (de)serialisation overhead, outside HTTP:
//! `cargo run --release --example http_overhead`.
//!
//! - parse a 100 × 100 `paper2d` grid `PlanRequest` from JSON bytes (`cells`
//!   as a JSON array, and as `cells_base64`);
//! - serialise a typical `PlanResponse` (from planning that request);
//! - parse a 1000 × 1000 `cells_base64` request and turn its map into a grid
//!   with `MapSpec::to_grid`.
//!
//! Prints the median (and min / p90) over repeated runs.

use std::hint::black_box;
use std::time::{Duration, Instant};

use base64::Engine;
use rrtformer::api::request::PlanRequest;
use rrtformer::engine::{execute, PlanContext};
use rrtformer::map::{MapLimits, MapOptions};
use rrtformer::scenes::generate::paper2d;
use serde_json::json;

fn time<R>(runs: usize, mut f: impl FnMut() -> R) -> (Duration, Duration, Duration) {
    for _ in 0..runs.div_ceil(10) {
        black_box(f()); // warm-up
    }
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            black_box(f());
            s.elapsed()
        })
        .collect();
    t.sort();
    (t[0], t[runs / 2], t[(runs * 9) / 10])
}

fn row(name: &str, bytes: usize, (min, med, p90): (Duration, Duration, Duration), target: &str) {
    println!(
        "| {name} | {bytes} | {:.3} | {:.3} | {:.3} | {target} |",
        min.as_secs_f64() * 1e3,
        med.as_secs_f64() * 1e3,
        p90.as_secs_f64() * 1e3
    );
}

fn main() {
    let scene = paper2d(0);
    let values: Vec<i8> = scene
        .grid
        .blocked_cells()
        .iter()
        .map(|&b| if b { 100 } else { 0 })
        .collect();
    let request = |map: serde_json::Value| {
        serde_json::to_vec(&json!({
            "map": map,
            "start": scene.start,
            "goal": scene.goal,
            "planner": "rrt_star",
            "params": {"stop_on_first_solution": true, "seed": 1, "max_time_ms": 2000},
        }))
        .unwrap()
    };
    let array_body = request(json!({"format": "grid", "size": [100, 100], "cells": values}));
    let bytes: Vec<u8> = values.iter().map(|&v| v as u8).collect();
    let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
    let b64_body =
        request(json!({"format": "grid", "size": [100, 100], "cells_base64": b64(&bytes)}));

    let req: PlanRequest = serde_json::from_slice(&array_body).unwrap();
    let response = execute(&req, &PlanContext::default())
        .expect("paper2d(0) plans")
        .response;
    let response_len = serde_json::to_vec(&response).unwrap().len();

    // 1000 × 1000 with a few walls, as base64.
    let n = 1000usize;
    let big: Vec<u8> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            if (x % 100 == 50 && y % 200 < 150) || x == 0 || y == 0 {
                100
            } else {
                0
            }
        })
        .collect();
    let big_body = request(json!({"format": "grid", "size": [n, n], "resolution": 0.05,
                                  "cells_base64": b64(&big)}));

    let runs = 400;
    println!("| step | bytes | min ms | median ms | p90 ms | target |");
    println!("|---|---:|---:|---:|---:|---|");
    let parse_array = time(runs, || {
        serde_json::from_slice::<PlanRequest>(&array_body).unwrap()
    });
    row(
        "parse 100×100 request (`cells` array)",
        array_body.len(),
        parse_array,
        "",
    );
    let parse_b64 = time(runs, || {
        serde_json::from_slice::<PlanRequest>(&b64_body).unwrap()
    });
    row(
        "parse 100×100 request (`cells_base64`)",
        b64_body.len(),
        parse_b64,
        "",
    );
    let ser = time(runs, || serde_json::to_vec(&response).unwrap());
    row("serialise its response", response_len, ser, "");
    let total = (
        parse_array.0 + ser.0,
        parse_array.1 + ser.1,
        parse_array.2 + ser.2,
    );
    row(
        "parse (array) + serialise, sum",
        array_body.len() + response_len,
        total,
        "≤ 0.5 ms",
    );
    let grid_100 = time(runs, || {
        req.map
            .to_grid(&MapOptions::default(), &MapLimits::default())
            .unwrap()
    });
    row("100×100 `to_grid` (array)", 0, grid_100, "");

    let big_runs = 30;
    let parse_big = time(big_runs, || {
        serde_json::from_slice::<PlanRequest>(&big_body).unwrap()
    });
    row(
        "parse 1000×1000 request (`cells_base64`)",
        big_body.len(),
        parse_big,
        "",
    );
    let big_req: PlanRequest = serde_json::from_slice(&big_body).unwrap();
    let grid_big = time(big_runs, || {
        big_req
            .map
            .to_grid(&MapOptions::default(), &MapLimits::default())
            .unwrap()
    });
    row(
        "1000×1000 `to_grid` (base64 decode + grid)",
        0,
        grid_big,
        "",
    );
    let both = time(big_runs, || {
        let r: PlanRequest = serde_json::from_slice(&big_body).unwrap();
        r.map
            .to_grid(&MapOptions::default(), &MapLimits::default())
            .unwrap()
    });
    row(
        "1000×1000 parse + `to_grid`",
        big_body.len(),
        both,
        "≤ 10 ms",
    );
}
