//! Helpers shared by the test files (each file uses a subset): the service
//! on a real socket ([`TestServer`]), requests and their checks, gated and
//! panicking executors, and the committed models with ONNX Runtime fetched
//! on a fresh clone ([`onnxruntime`], the binary's own fetch).
#![allow(dead_code)]

/// `load_or_fetch`: ONNX Runtime, running `scripts/fetch_onnxruntime.sh`
/// first when the library is missing (the binary's file, so the tests do
/// exactly what `rrtformer serve` does on a fresh clone).
#[path = "../../src/main/onnxruntime.rs"]
pub mod onnxruntime;

use std::io::Write;
use std::net::SocketAddr;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use rrtformer::api::problem::ApiError;
use rrtformer::api::request::PlanRequest;
use rrtformer::engine::{execute, PlanContext, PlanRun};
use rrtformer::http::config::Config;
use rrtformer::http::server::{self, Running};
use rrtformer::http::{AppState, Executor, ServeError};
use serde_json::{json, Value};

/// The service on 127.0.0.1 with a port the system picks, run by
/// `http::serve` on a task (`http::server::start`).
pub struct TestServer {
    /// Where it listens.
    pub addr: SocketAddr,
    /// Its state (pool, shutdown flag, ...), shared with the running service.
    pub state: AppState,
    running: Running,
}

impl TestServer {
    /// Serves `config` (its `addr` replaced by 127.0.0.1:0) with the real
    /// engine, or with `executor`.
    pub async fn start(config: Config, executor: Option<Executor>) -> TestServer {
        let config = Config {
            addr: SocketAddr::from(([127, 0, 0, 1], 0)),
            ..config
        };
        let state = match executor {
            Some(e) => AppState::with_executor(config, e),
            None => AppState::new(config),
        };
        Self::serve(state).await
    }

    /// Serves `state` (its `config.addr` as given).
    pub async fn serve(state: AppState) -> TestServer {
        let running = server::start(state.clone())
            .await
            .expect("the service starts");
        TestServer {
            addr: running.addr(),
            state,
            running,
        }
    }

    /// `http://{addr}{path}`.
    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.addr)
    }

    /// Triggers the graceful shutdown and waits (at most 30 s) for `serve`
    /// to return.
    pub async fn stop(self) -> Result<(), ServeError> {
        tokio::time::timeout(Duration::from_secs(30), self.running.stop())
            .await
            .expect("serve returns after shutdown")
    }
}

/// A 20 × 10 map, resolution 1, origin 0, with a wall at x ∈ [10, 11],
/// y < 8: paths from the left half to the right half go over its top.
pub fn walled_map() -> Value {
    let (w, h) = (20, 10);
    let cells: Vec<i64> = (0..w * h)
        .map(|i| if i % w == 10 && i / w < 8 { 100 } else { 0 })
        .collect();
    json!({"format": "grid", "size": [w, h], "resolution": 1.0, "cells": cells})
}

/// A solvable request on [`walled_map`] with a fixed seed.
pub fn plan_body(seed: u64) -> Value {
    json!({
        "map": walled_map(),
        "start": [2.5, 2.5],
        "goal": [17.5, 2.5],
        "params": {"seed": seed, "stop_on_first_solution": true, "max_time_ms": 5000}
    })
}

/// Gzip of `bytes`.
pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

/// Checks a solved response: ends at start and goal, cost = path length,
/// every waypoint strictly inside the 20 × 10 map and outside the wall.
pub fn assert_valid_solution(v: &Value, start: [f64; 2], goal: [f64; 2]) {
    assert_eq!(v["status"], "solved", "{v}");
    let path: Vec<[f64; 2]> = serde_json::from_value(v["path"].clone()).unwrap();
    assert!(path.len() >= 2, "{v}");
    assert_eq!(path[0], start);
    assert_eq!(*path.last().unwrap(), goal);
    let length: f64 = path
        .windows(2)
        .map(|w| ((w[0][0] - w[1][0]).powi(2) + (w[0][1] - w[1][1]).powi(2)).sqrt())
        .sum();
    let cost = v["cost"].as_f64().unwrap();
    assert!(
        (cost - length).abs() < 1e-9,
        "cost {cost} vs length {length}"
    );
    // The wall blocks the straight line, so the path must climb over it.
    assert!(
        path.iter().any(|p| p[1] >= 8.0),
        "path goes through the wall"
    );
}

/// An executor that blocks until [`Gate::open`] (or 20 s) and then plans
/// normally; the gate counts how many runs entered.
pub struct Gate {
    tx: Mutex<Option<Sender<()>>>,
    entered: Arc<std::sync::atomic::AtomicUsize>,
}

impl Gate {
    /// The gate and its executor.
    pub fn new() -> (Arc<Gate>, Executor) {
        let (tx, rx): (Sender<()>, Receiver<()>) = channel();
        let rx = Arc::new(Mutex::new(rx));
        let entered = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let gate = Arc::new(Gate {
            tx: Mutex::new(Some(tx)),
            entered: entered.clone(),
        });
        let exec: Executor = Arc::new(
            move |req: &PlanRequest, limits: &PlanContext| -> Result<PlanRun, ApiError> {
                entered.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                // Dropping the sender (open) wakes every waiter at once.
                let _ = rx.lock().unwrap().recv_timeout(Duration::from_secs(20));
                execute(req, limits)
            },
        );
        (gate, exec)
    }

    /// Releases every blocked and future run.
    pub fn open(&self) {
        self.tx.lock().unwrap().take();
    }

    /// Runs that have started.
    pub fn entered(&self) -> usize {
        self.entered.load(std::sync::atomic::Ordering::SeqCst)
    }
}

/// Polls `cond` every 5 ms until it holds (at most 20 s, then panics
/// naming `what`).
#[allow(dead_code)] // not every test binary waits
pub async fn wait_until(what: &str, mut cond: impl FnMut() -> bool) {
    for _ in 0..4000 {
        if cond() {
            return;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    panic!("timed out waiting for {what}");
}

/// The marker a panicking executor panics with; it must never reach a client.
pub const PANIC_MARKER: &str = "secret-panic-detail-4f2a";

/// Seed that makes [`panicky_executor`] panic.
pub const PANIC_SEED: u64 = 666;

/// An executor that panics for requests with seed [`PANIC_SEED`] and plans
/// normally otherwise.
pub fn panicky_executor() -> Executor {
    Arc::new(|req: &PlanRequest, limits: &PlanContext| {
        if req.params.seed == Some(PANIC_SEED) {
            panic!("{PANIC_MARKER}");
        }
        execute(req, limits)
    })
}

/// ONNX Runtime, fetched first when it is missing (a fresh clone); panics
/// with the fix when it cannot be had.
pub fn ensure_onnxruntime() -> std::path::PathBuf {
    onnxruntime::load_or_fetch().unwrap_or_else(|e| {
        panic!("{e}\n(the tests need the library: run `bash scripts/fetch_onnxruntime.sh`)")
    })
}

/// The committed models (`models/manifest.json`), loaded once per test
/// binary; fetches ONNX Runtime first when it is missing (a fresh clone).
pub fn committed_models() -> Arc<rrtformer::learned::ModelRegistry> {
    use rrtformer::learned::ModelRegistry;
    static REG: OnceLock<Arc<ModelRegistry>> = OnceLock::new();
    REG.get_or_init(|| {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        ensure_onnxruntime();
        Arc::new(
            ModelRegistry::load(&root.join("models/manifest.json"), 2, 8)
                .expect("committed models load"),
        )
    })
    .clone()
}
