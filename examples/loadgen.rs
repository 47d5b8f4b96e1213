//! Load generator for `rrtformer serve` (loopback only).
//!
//! ```text
//! cargo run --release --example loadgen -- --addr 127.0.0.1:8080 \
//!     --rate 20 --duration-s 10 --scenes 50 --concurrency 64
//! ```
//!
//! Sends `paper2d` scenes (100 × 100 grids as `cells_base64`,
//! `stop_on_first_solution`, seed = scene seed) to `POST /v1/plan`, with the
//! planner of `--planner` (`default` = no `planner` field: the service's
//! default; `rrt_star` unless told). `--workload` picks other requests:
//! `warehouse-inline` sends `nav2-real` queries on the 1006 × 1674 nav2
//! warehouse map with the map inline as a JSON `cells` array (≈ 3.4 MB);
//! `warehouse-id` uploads that map once (`PUT /v1/maps/warehouse`) and sends
//! the same queries with `"map": {"id": "warehouse"}`. `--batch N` sends
//! the queries N at a time to `POST /v1/plan/batch` instead.
//!
//! Besides latency it reports, per planned query, the time outside
//! planning: the client's latency minus the response's
//! `stats.planning_time_ms` (JSON, HTTP, map decoding, queueing), and the
//! mean planning time, from which the CPU limit (workers ÷ mean planning
//! time) of a closed loop is worked out.
//!
//! - `--rate R > 0`: open loop. Request `i` is due at `t0 + i / R`; it is
//!   sent then unless `--concurrency` requests are already in flight (it then
//!   waits for one and counts as "late"). Latency is measured from the *due*
//!   time, so client-side waiting is not hidden (no coordinated omission).
//!   Tokio timers have 1 ms resolution, so above ~1000 req/s requests leave
//!   in per-millisecond bursts.
//! - `--rate 0`: closed loop, `--concurrency` clients each sending the next
//!   request as soon as the previous answer arrives.
//!
//! Both stop after `--duration-s` (open loop: after `R × D` requests, then
//! waiting at most 60 s for answers). Reports sent / 200 / 503 / other,
//! throughput and latency percentiles for 200s and 503s separately.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use base64::Engine;
use clap::Parser;
use rrtformer::scenes::generate::paper2d;
use serde_json::json;
use tokio::sync::Semaphore;

#[derive(Parser, Debug, Clone)]
#[command(about = "Open/closed-loop load generator for rrtformer serve")]
struct Args {
    /// Service address; must be a loopback address.
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// Requests per second (open loop); 0 = closed loop.
    #[arg(long, default_value_t = 0.0)]
    rate: f64,
    /// How long to send, seconds.
    #[arg(long, default_value_t = 10.0)]
    duration_s: f64,
    /// Distinct paper2d scenes (seeds first-seed..first-seed+N), cycled.
    #[arg(long, default_value_t = 50)]
    scenes: u64,
    /// First scene seed.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Closed loop: clients. Open loop: most requests in flight.
    #[arg(long, default_value_t = 1)]
    concurrency: usize,
    /// Planning time budget per request, ms (a first solution usually ends
    /// it much sooner).
    #[arg(long, default_value_t = 2000.0)]
    max_time_ms: f64,
    /// Hard cap on requests sent.
    #[arg(long, default_value_t = 100_000)]
    max_requests: u64,
    /// Planner to request; `default` sends none (the service's default).
    #[arg(long, default_value = "rrt_star")]
    planner: String,
    /// `paper2d`, `warehouse-inline` or `warehouse-id` (see the module doc).
    #[arg(long, default_value = "paper2d")]
    workload: String,
    /// Send the queries this many at a time to `POST /v1/plan/batch`
    /// (0 = one per `POST /v1/plan`).
    #[arg(long, default_value_t = 0)]
    batch: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Ok,
    Overloaded,
    Other,
}

#[derive(Debug, Clone)]
struct Sample {
    kind: Kind,
    /// From the due time (open loop) or the send (closed loop).
    latency: Duration,
    late: bool,
    /// `stats.planning_time_ms` of each planned query in the answer.
    planning_ms: Vec<f64>,
}

/// The warehouse map (the nav2 map of `assets/maps/nav2/`).
fn warehouse() -> rrtformer::map::Grid<2> {
    rrtformer::map::image::load_map_server_yaml(
        std::path::Path::new("assets/maps/nav2/warehouse.yaml"),
        &rrtformer::map::MapOptions::default(),
        &rrtformer::map::MapLimits::default(),
    )
    .expect("assets/maps/nav2/warehouse.yaml (run from the repository root)")
}

/// The map of a grid as a `grid` spec with a JSON `cells` array.
fn inline_map(grid: &rrtformer::map::Grid<2>) -> serde_json::Value {
    let cells: Vec<u8> = grid
        .blocked_cells()
        .iter()
        .map(|&b| if b { 100u8 } else { 0 })
        .collect();
    json!({"format": "grid", "size": grid.size(), "resolution": grid.resolution(),
           "origin": grid.origin(), "cells": cells})
}

/// The queries (`start`, `goal`, `planner`, `params`) of the warehouse
/// workloads, and the map they share.
fn warehouse_queries(args: &Args) -> (serde_json::Value, Vec<serde_json::Value>) {
    let grid = warehouse();
    let maps = [grid];
    let queries = (args.first_seed..args.first_seed + args.scenes.max(1))
        .filter_map(|seed| rrtformer::scenes::generate::nav2_real(&maps, seed))
        .map(|scene| {
            let mut q = json!({"start": scene.start, "goal": scene.goal,
                "params": {"stop_on_first_solution": true, "seed": scene.seed,
                           "max_time_ms": args.max_time_ms}});
            if args.planner != "default" {
                q["planner"] = args.planner.clone().into();
            }
            q
        })
        .collect();
    (inline_map(&maps[0]), queries)
}

/// The request bodies of `args.workload`, one per scene (one per batch with
/// `--batch`), and the map to upload first, if any.
fn workload(args: &Args) -> (Vec<Vec<u8>>, Option<serde_json::Value>) {
    let (map, queries, upload) = match args.workload.as_str() {
        "paper2d" if args.batch == 0 => {
            let b = bodies(
                args.first_seed,
                args.scenes,
                args.max_time_ms,
                &args.planner,
            );
            return (b, None);
        }
        "paper2d" => {
            // One paper2d map, its scenes' ends as the queries.
            let scene = paper2d(args.first_seed);
            let queries = (0..args.scenes.max(1))
                .map(|i| {
                    let mut q = json!({"start": scene.start, "goal": scene.goal,
                        "params": {"stop_on_first_solution": true, "seed": i,
                                   "max_time_ms": args.max_time_ms}});
                    if args.planner != "default" {
                        q["planner"] = args.planner.clone().into();
                    }
                    q
                })
                .collect();
            let grid = scene.grid;
            let map = inline_map(&grid);
            (map, queries, None)
        }
        "warehouse-inline" => {
            let (map, q) = warehouse_queries(args);
            (map, q, None)
        }
        "warehouse-id" => {
            let (map, q) = warehouse_queries(args);
            (json!({"id": "warehouse"}), q, Some(map))
        }
        other => {
            eprintln!("error: unknown --workload {other:?}");
            std::process::exit(2);
        }
    };
    let bodies = if args.batch == 0 {
        queries
            .iter()
            .map(|q| {
                let mut body = q.clone();
                body["map"] = map.clone();
                serde_json::to_vec(&body).expect("serialisable")
            })
            .collect()
    } else {
        queries
            .chunks(args.batch)
            .filter(|c| c.len() == args.batch)
            .map(|c| serde_json::to_vec(&json!({"map": map, "queries": c})).expect("serialisable"))
            .collect()
    };
    (bodies, upload)
}

/// The request bodies, one per scene.
fn bodies(first_seed: u64, n: u64, max_time_ms: f64, planner: &str) -> Vec<Vec<u8>> {
    (first_seed..first_seed + n.max(1))
        .map(|seed| {
            let scene = paper2d(seed);
            let size = scene.grid.size();
            let cells: Vec<u8> = scene
                .grid
                .blocked_cells()
                .iter()
                .map(|&b| if b { 100u8 } else { 0 })
                .collect();
            let mut body = json!({
                "map": {
                    "format": "grid",
                    "size": [size[0], size[1]],
                    "resolution": scene.grid.resolution(),
                    "origin": scene.grid.origin(),
                    "cells_base64": base64::engine::general_purpose::STANDARD.encode(&cells),
                },
                "start": scene.start,
                "goal": scene.goal,
                "params": {"stop_on_first_solution": true, "seed": seed, "max_time_ms": max_time_ms},
            });
            if planner != "default" {
                body["planner"] = planner.into();
            }
            serde_json::to_vec(&body).expect("serialisable")
        })
        .collect()
}

async fn one(client: &reqwest::Client, url: &str, body: &[u8]) -> (Kind, Vec<f64>) {
    let resp = client
        .post(url)
        .header("content-type", "application/json")
        .body(body.to_vec())
        .send()
        .await;
    let Ok(r) = resp else {
        return (Kind::Other, Vec::new());
    };
    let status = r.status().as_u16();
    let Ok(bytes) = r.bytes().await else {
        return (Kind::Other, Vec::new());
    };
    if status == 503 {
        return (Kind::Overloaded, Vec::new());
    }
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
        return (Kind::Other, Vec::new());
    };
    // A plan, or a batch's results: every item must be solved.
    let items = match v.get("results").and_then(|r| r.as_array()) {
        Some(items) => items.clone(),
        None => vec![v],
    };
    let solved = status == 200 && items.iter().all(|i| i["status"] == "solved");
    let planning = items
        .iter()
        .filter_map(|i| i["stats"]["planning_time_ms"].as_f64())
        .collect();
    (if solved { Kind::Ok } else { Kind::Other }, planning)
}

fn percentile(sorted: &[Duration], q: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn report(args: &Args, samples: &[Sample], wall: Duration) {
    let count = |k| samples.iter().filter(|s| s.kind == k).count();
    let (ok, over, other) = (count(Kind::Ok), count(Kind::Overloaded), count(Kind::Other));
    let late = samples.iter().filter(|s| s.late).count();
    let mode = if args.rate > 0.0 {
        format!("open loop, target {:.1} req/s", args.rate)
    } else {
        format!("closed loop, concurrency {}", args.concurrency)
    };
    println!("mode:        {mode}");
    println!(
        "sent:        {}   ok(200 solved): {ok}   503: {over}   other: {other}   late starts: {late}",
        samples.len()
    );
    println!("wall:        {:.2} s", wall.as_secs_f64());
    println!(
        "throughput:  {:.2} req/s sent, {:.2} req/s ok",
        samples.len() as f64 / wall.as_secs_f64(),
        ok as f64 / wall.as_secs_f64()
    );
    for (name, kind) in [("200", Kind::Ok), ("503", Kind::Overloaded)] {
        let mut lat: Vec<Duration> = samples
            .iter()
            .filter(|s| s.kind == kind)
            .map(|s| s.latency)
            .collect();
        lat.sort();
        if lat.is_empty() {
            println!("latency {name}: none");
            continue;
        }
        let mean = lat.iter().sum::<Duration>() / lat.len() as u32;
        println!(
            "latency {name}: n={} mean {:.2} ms  p50 {:.2} ms  p90 {:.2} ms  p99 {:.2} ms  max {:.2} ms",
            lat.len(),
            ms(mean),
            ms(percentile(&lat, 0.5)),
            ms(percentile(&lat, 0.9)),
            ms(percentile(&lat, 0.99)),
            ms(*lat.last().unwrap())
        );
    }
    // Outside planning, single plans only (a batch's queries overlap).
    let ok: Vec<&Sample> = samples.iter().filter(|s| s.kind == Kind::Ok).collect();
    let planning: Vec<f64> = ok
        .iter()
        .flat_map(|s| s.planning_ms.iter().copied())
        .collect();
    if planning.is_empty() {
        return;
    }
    let mean_planning = planning.iter().sum::<f64>() / planning.len() as f64;
    println!(
        "planning:    {} queries planned, mean planning_time_ms {:.3} ms ({:.1} queries/s planned)",
        planning.len(),
        mean_planning,
        planning.len() as f64 / wall.as_secs_f64()
    );
    if args.batch == 0 {
        let mut outside: Vec<Duration> = ok
            .iter()
            .filter_map(|s| {
                let p = s.planning_ms.first()?;
                Some(s.latency.saturating_sub(Duration::from_secs_f64(p / 1e3)))
            })
            .collect();
        outside.sort();
        println!(
            "outside planning (latency − planning_time_ms): p50 {:.2} ms  p90 {:.2} ms  p99 {:.2} ms",
            ms(percentile(&outside, 0.5)),
            ms(percentile(&outside, 0.9)),
            ms(percentile(&outside, 0.99))
        );
    }
}

async fn closed_loop(
    args: &Args,
    client: reqwest::Client,
    url: Arc<str>,
    bodies: Arc<Vec<Vec<u8>>>,
) -> Vec<Sample> {
    let deadline = Instant::now() + Duration::from_secs_f64(args.duration_s);
    let next = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let max = args.max_requests;
    let tasks: Vec<_> = (0..args.concurrency.max(1))
        .map(|_| {
            let (client, url, bodies, next) =
                (client.clone(), url.clone(), bodies.clone(), next.clone());
            tokio::spawn(async move {
                let mut out = Vec::new();
                while Instant::now() < deadline {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= max {
                        break;
                    }
                    let body = &bodies[(i % bodies.len() as u64) as usize];
                    let started = Instant::now();
                    let (kind, planning_ms) = one(&client, &url, body).await;
                    out.push(Sample {
                        kind,
                        latency: started.elapsed(),
                        late: false,
                        planning_ms,
                    });
                }
                out
            })
        })
        .collect();
    let mut all = Vec::new();
    for t in tasks {
        all.extend(t.await.expect("client task"));
    }
    all
}

async fn open_loop(
    args: &Args,
    client: reqwest::Client,
    url: Arc<str>,
    bodies: Arc<Vec<Vec<u8>>>,
) -> Vec<Sample> {
    let total = ((args.rate * args.duration_s).round() as u64).min(args.max_requests);
    let interval = Duration::from_secs_f64(1.0 / args.rate);
    let permits = Arc::new(Semaphore::new(args.concurrency.max(1)));
    let t0 = tokio::time::Instant::now();
    let mut tasks = Vec::with_capacity(total as usize);
    for i in 0..total {
        let due = t0 + interval.mul_f64(i as f64);
        tokio::time::sleep_until(due).await;
        let (client, url, bodies, permits) =
            (client.clone(), url.clone(), bodies.clone(), permits.clone());
        tasks.push(tokio::spawn(async move {
            let waiting = tokio::time::Instant::now();
            let permit = permits.acquire_owned().await.expect("semaphore open");
            // Late: it had to wait for a free slot (the client, not the
            // service, was the bottleneck). Its latency still counts from
            // the due time.
            let late = waiting.elapsed() > Duration::from_millis(1);
            let body = &bodies[(i % bodies.len() as u64) as usize];
            let (kind, planning_ms) = one(&client, &url, body).await;
            drop(permit);
            Sample {
                kind,
                latency: due.elapsed(),
                late,
                planning_ms,
            }
        }));
    }
    let mut all = Vec::new();
    let drain_deadline = tokio::time::Instant::now() + Duration::from_secs(60);
    for t in tasks {
        match tokio::time::timeout_at(drain_deadline, t).await {
            Ok(Ok(s)) => all.push(s),
            _ => all.push(Sample {
                kind: Kind::Other,
                latency: Duration::from_secs(60),
                late: false,
                planning_ms: Vec::new(),
            }),
        }
    }
    all
}

#[tokio::main]
async fn main() {
    let args = Args::parse();
    if !args.addr.ip().is_loopback() {
        eprintln!(
            "error: --addr must be a loopback address (got {})",
            args.addr
        );
        std::process::exit(2);
    }
    if !(args.duration_s.is_finite() && args.duration_s > 0.0 && args.duration_s <= 600.0) {
        eprintln!("error: --duration-s must be in (0, 600]");
        std::process::exit(2);
    }
    if !(args.rate.is_finite() && args.rate >= 0.0 && args.rate <= 10_000.0) {
        eprintln!("error: --rate must be in [0, 10000]");
        std::process::exit(2);
    }
    let (bodies, upload) = workload(&args);
    if bodies.is_empty() {
        eprintln!("error: no requests (fewer scenes than --batch?)");
        std::process::exit(2);
    }
    let bodies = Arc::new(bodies);
    let route = if args.batch > 0 {
        "/v1/plan/batch"
    } else {
        "/v1/plan"
    };
    let url: Arc<str> = format!("http://{}{route}", args.addr).into();
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(4096)
        .timeout(Duration::from_secs(120))
        .build()
        .expect("HTTP client");
    // Readiness first, so start-up is not measured.
    let ready = format!("http://{}/readyz", args.addr);
    let mut up = false;
    for _ in 0..100 {
        if let Ok(r) = client.get(&ready).send().await {
            if r.status().is_success() {
                up = true;
                break;
            }
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    if !up {
        eprintln!("error: {ready} is not ready");
        std::process::exit(1);
    }
    if let Some(map) = upload {
        let r = client
            .put(format!("http://{}/v1/maps/warehouse", args.addr))
            .json(&map)
            .send()
            .await
            .expect("PUT /v1/maps/warehouse");
        assert!(
            r.status().is_success(),
            "PUT /v1/maps/warehouse: {}",
            r.status()
        );
    }
    eprintln!(
        "[loadgen] {} requests, body ~{} bytes, target {}",
        bodies.len(),
        bodies[0].len(),
        args.addr
    );
    let started = Instant::now();
    let samples = if args.rate > 0.0 {
        open_loop(&args, client, url, bodies).await
    } else {
        closed_loop(&args, client, url, bodies).await
    };
    report(&args, &samples, started.elapsed());
}
