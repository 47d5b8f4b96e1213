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
//! default; `rrt_star` unless told).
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
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Ok,
    Overloaded,
    Other,
}

#[derive(Debug, Clone, Copy)]
struct Sample {
    kind: Kind,
    /// From the due time (open loop) or the send (closed loop).
    latency: Duration,
    late: bool,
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

async fn one(client: &reqwest::Client, url: &str, body: &[u8]) -> Kind {
    let resp = client
        .post(url)
        .header("content-type", "application/json")
        .body(body.to_vec())
        .send()
        .await;
    match resp {
        Ok(r) => {
            let status = r.status().as_u16();
            let bytes = r.bytes().await;
            match (status, bytes) {
                (200, Ok(b)) if contains(&b, br#""status":"solved""#) => Kind::Ok,
                (503, Ok(_)) => Kind::Overloaded,
                _ => Kind::Other,
            }
        }
        Err(_) => Kind::Other,
    }
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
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
                    let kind = one(&client, &url, body).await;
                    out.push(Sample {
                        kind,
                        latency: started.elapsed(),
                        late: false,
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
            let kind = one(&client, &url, body).await;
            drop(permit);
            Sample {
                kind,
                latency: due.elapsed(),
                late,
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
    let bodies = Arc::new(bodies(
        args.first_seed,
        args.scenes,
        args.max_time_ms,
        &args.planner,
    ));
    let url: Arc<str> = format!("http://{}/v1/plan", args.addr).into();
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
    eprintln!(
        "[loadgen] {} scenes, body ~{} bytes, target {}",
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
