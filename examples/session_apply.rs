//! Engine-side cost of session updates (no HTTP, no socket): the paper's
//! TurtleBot world (5 m × 5 m at 100 × 100, four static 1 m boxes), one
//! session per seed, and per seed the time of `Session::apply` for
//!
//! - a patch far from the path (kept),
//! - a robot position on the path (trimmed),
//! - a 0.4 m box dropped on the path (repair + re-plan to the first
//!   solution), and the same re-plan from scratch (no tree, same map and
//!   budget) for the ratio.
//!
//! Every re-planned path is checked by the independent validator.
//! Usage: `cargo run --release --example session_apply -- [planner] [seeds]`

// The binary's ONNX Runtime fetch (the library never runs it).
#[path = "../src/main/onnxruntime.rs"]
mod onnxruntime;

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use rrtformer::api::planners::PlannerKind;
use rrtformer::api::request::{PlanParams, PlanRequest};
use rrtformer::api::session::Update;
use rrtformer::engine::{plan, PlanContext, PlanJob};
use rrtformer::learned::ModelRegistry;
use rrtformer::session::{AnySession, UpdateLimits};
use rrtformer::validate::validate_path;
use serde_json::json;

const N: usize = 100;
const RES: f64 = 0.05;

fn request(planner: &str, seed: u64) -> PlanRequest {
    let mut cells = vec![0i8; N * N];
    // Four static 1 m (20-cell) boxes.
    for (bx, by) in [(20, 20), (60, 20), (20, 60), (60, 60)] {
        for y in by..by + 20 {
            for x in bx..bx + 20 {
                cells[y * N + x] = 100;
            }
        }
    }
    serde_json::from_value(json!({
        "map": {"format": "grid", "size": [N, N], "resolution": RES, "cells": cells},
        "start": [0.3, 0.3], "goal": [4.7, 4.7], "planner": planner,
        "params": {"seed": seed, "max_time_ms": 200, "replan_time_ms": 50}
    }))
    .unwrap()
}

fn patch(cx: usize, cy: usize, side: usize, value: i8) -> Update {
    let x = cx.saturating_sub(side / 2).min(N - side);
    let y = cy.saturating_sub(side / 2).min(N - side);
    Update::MapPatch {
        x,
        y,
        z: None,
        width: side,
        height: side,
        depth: None,
        data: vec![value; side * side],
    }
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let planner = args.get(1).map(String::as_str).unwrap_or("rrt_star_former");
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    onnxruntime::load_or_fetch().expect("ONNX Runtime (bash scripts/fetch_onnxruntime.sh)");
    let registry = ModelRegistry::load(Path::new("models/manifest.json"), 1, 64).unwrap();
    let limits = PlanContext {
        models: Some(Arc::new(registry)),
        cache_features: true,
        ..PlanContext::default()
    };
    let ul = UpdateLimits::default();
    let (mut far, mut trim, mut warm, mut cold) = (vec![], vec![], vec![], vec![]);
    let (mut reused, mut blocked) = (0usize, 0usize);
    for seed in 0..seeds {
        let AnySession::D2(s0) =
            AnySession::open(&request(planner, seed), Some(50.0), &limits).unwrap()
        else {
            unreachable!("a 2D map")
        };
        let path = s0.plan().path().to_vec();
        // A far patch: a cell in the corner opposite to the path's middle.
        let mut s = s0.clone();
        let t = Instant::now();
        s.apply(&[patch(99, 0, 1, 100)], &ul, &limits).unwrap();
        far.push(t.elapsed().as_secs_f64() * 1e3);
        // The robot a third of the way along the first segment.
        let (a, b) = (path[0], path[1]);
        let r = vec![a[0] + (b[0] - a[0]) / 3.0, a[1] + (b[1] - a[1]) / 3.0];
        let mut s = s0.clone();
        let t = Instant::now();
        s.apply(&[Update::Robot { position: r }], &ul, &limits)
            .unwrap();
        trim.push(t.elapsed().as_secs_f64() * 1e3);
        // A 0.4 m box on the path's middle waypoint (not on the start or
        // goal).
        let mid = path[path.len() / 2];
        let (cx, cy) = ((mid[0] / RES) as usize, (mid[1] / RES) as usize);
        let blocker = patch(cx, cy, 8, 100);
        let mut s = s0.clone();
        let t = Instant::now();
        let a = s
            .apply(std::slice::from_ref(&blocker), &ul, &limits)
            .unwrap();
        let dt = t.elapsed().as_secs_f64() * 1e3;
        if a.reason.is_none() {
            continue; // the box missed the path (it ran along a box edge)
        }
        blocked += 1;
        warm.push(dt);
        reused += s.plan().run().and_then(|r| r.reused_nodes).unwrap_or(0);
        let g = s.grid();
        if let Some(cost) = s.plan().cost() {
            validate_path(g, [0.3, 0.3], [4.7, 4.7], s.plan().path(), cost).expect("valid re-plan");
        }
        // The same re-plan from scratch: no tree, same map and budget.
        let params = PlanParams {
            max_time_ms: Some(50.0),
            stop_on_first_solution: Some(true),
            seed: Some(seed),
            ..PlanParams::default()
        };
        let kind = PlannerKind::from_name(planner).unwrap();
        let t = Instant::now();
        let fresh =
            PlanJob::from_request_parts(g, &[0.3, 0.3], &[4.7, 4.7], kind, &params, &limits)
                .and_then(|job| plan(&job, &limits, None));
        if fresh.is_ok_and(|r| r.solved()) {
            cold.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    println!(
        "planner {planner}, {seeds} seeds, {blocked} blocked by the box; times in ms (p50 / p99):"
    );
    println!("| update | n | p50 | p99 |");
    println!("|---|---|---|---|");
    for (name, v) in [
        ("far patch (kept)", &mut far),
        ("robot on path (trimmed)", &mut trim),
        (
            "blocking box: repair + re-plan to first solution",
            &mut warm,
        ),
        ("same re-plan from scratch (no tree)", &mut cold),
    ] {
        if v.is_empty() {
            continue;
        }
        let n = v.len();
        println!(
            "| {name} | {n} | {:.3} | {:.3} |",
            pct(v, 0.5),
            pct(v, 0.99)
        );
    }
    if blocked > 0 {
        println!(
            "mean reused nodes per re-plan: {:.0}",
            reused as f64 / blocked as f64
        );
    }
}
