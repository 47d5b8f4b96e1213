//! `rrtformer sim`: the RRT*former paper's dynamic demo as a repeatable
//! test and benchmark of the planning-session stream.
//!
//! A client drives a session over the real WebSocket
//! (`GET /v1/sessions/{id}/stream`): a point robot moves along its current
//! plan at a fixed speed while obstacles move across the map. Each tick `t`
//! follows one discipline, which is what makes "zero collisions" mean
//! something:
//!
//! 1. move the obstacles ([`world::World::step`]; one that would come near
//!    the robot waits this tick);
//! 2. send ONE message `{"seq": t, "updates": [map_patch…, robot]}` with the
//!    changed cells and the robot's position;
//! 3. wait for the ack of `t` and, when it says `replanned`, for a plan
//!    message with `map_version` ≥ the acked one that starts at the robot's
//!    reported position (plans that start elsewhere — e.g. a late better
//!    plan for an earlier position — are counted as stale and not followed;
//!    of the others the newest wins);
//! 4. move the robot `speed · dt` along the latest plan (wait on `no_path`);
//! 5. check the swept polyline against the TRUE map of tick `t` (the sim's
//!    own grid: static map + obstacles, inflated by the robot radius) with
//!    the independent validator's segment test
//!    ([`crate::validate::segment_is_free`]); any hit is a collision.
//!
//! The episode ends at the goal (the robot at the plan's last point) or
//! fails after the scenario's tick limit. Simulated time advances by `dt`
//! per tick however long the server takes, so runs are repeatable up to the
//! planner's time-limited search; ticks are sent at most `--tick-rate` per
//! second of real time (default 40, under the service's per-session limit
//! of 50 update messages per second), and a message answered `OVERLOADED`
//! or `RATE_LIMITED` (the session unchanged) is sent again after a pause.
//!
//! Layout: [`world`] (moving obstacles, true map, patch diff),
//! [`scenarios`] (turtlebot, paper2d, nav2), [`client`] (HTTP session
//! create/delete, the stream, lenient message parsing), [`episode`] (the
//! tick loop), [`report`] (aggregation, markdown), [`load`] (many paced
//! sessions).

pub mod client;
pub mod episode;
pub mod load;
pub mod report;
pub mod scenarios;
pub mod world;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use futures_util::StreamExt;

use crate::http::config::{CliOverrides, Config};
use crate::http::{load_models, server, AppState};
use client::Endpoint;
use episode::{Driver, SessionOptions};
use report::{EpisodeReport, Header, Summary};
use scenarios::{Scenario, ScenarioKind};

/// What can stop a sim run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario could not be built.
    #[error("scenario: {0}")]
    Scenario(String),
    /// Transport or client-side failure.
    #[error("client: {0}")]
    Client(String),
    /// The server answered an HTTP request with an error status.
    #[error("server answered {status}: {body}")]
    Server {
        /// HTTP status.
        status: u16,
        /// Body.
        body: String,
    },
    /// The stream did not follow the protocol (or an update was rejected).
    #[error("protocol: {0}")]
    Protocol(String),
    /// The in-process server could not start.
    #[error("server start: {0}")]
    Start(String),
    /// Writing the report failed.
    #[error("output: {0}")]
    Output(String),
}

/// `rrtformer sim` arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// Scenario: turtlebot, paper2d, nav2, or all.
    #[arg(long, default_value = "turtlebot")]
    pub scenario: String,
    /// Seeds per scenario (first-seed..first-seed+N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// First seed.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Planner of the sessions.
    #[arg(long, default_value = "rrt_star_former")]
    pub planner: String,
    /// `params.replan_time_ms` of the sessions.
    #[arg(long, default_value_t = 50.0)]
    pub replan_time_ms: f64,
    /// `params.max_time_ms` of each session's first plan.
    #[arg(long, default_value_t = 500.0)]
    pub initial_time_ms: f64,
    /// Planning workers of the in-process server (0 = one per core).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Use a running server (ws://host:port or http://host:port) instead
    /// of starting one in-process.
    #[arg(long)]
    pub url: Option<String>,
    /// API key for --url (sent as a bearer token).
    #[arg(long)]
    pub api_key: Option<String>,
    /// Learned models' manifest.json of the in-process server.
    #[arg(long, default_value = "models/manifest.json")]
    pub models: String,
    /// Folder holding the nav2 maps (tb3_sandbox is used).
    #[arg(long, default_value = "assets/maps/nav2")]
    pub maps_dir: PathBuf,
    /// At most this many ticks per second of real time per session (the
    /// service's `max_update_rate` is 50 by default; 0 = unpaced).
    #[arg(long, default_value_t = 40.0)]
    pub tick_rate: f64,
    /// Episodes run at once (latencies are only comparable at 1).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Also write report.md and results.json to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Load mode: many concurrent turtlebot sessions paced in real time.
    #[arg(long)]
    pub load: bool,
    /// Load mode: concurrent sessions.
    #[arg(long, default_value_t = 100)]
    pub sessions: usize,
    /// Load mode: ticks per second of real time, per session.
    #[arg(long, default_value_t = 10.0)]
    pub rate: f64,
    /// Load mode: seconds.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
}

/// A server to talk to, and its shutdown when it runs in-process.
pub struct Server {
    /// Where it is.
    pub endpoint: Endpoint,
    /// What the report says about it.
    pub description: String,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
}

impl Server {
    /// Starts the service in-process on 127.0.0.1:0 with `config`, its
    /// models loaded as `rrtformer serve` loads them.
    ///
    /// # Errors
    /// [`SimError::Start`] when the models or the socket fail.
    pub async fn start(config: Config) -> Result<Self, SimError> {
        let models = load_models(&config).map_err(|e| {
            SimError::Start(format!(
                "cannot load the learned models ({}): {e} (run `bash scripts/fetch_onnxruntime.sh`)",
                config.models
            ))
        })?;
        let listener = tokio::net::TcpListener::bind(SocketAddr::from(([127, 0, 0, 1], 0)))
            .await
            .map_err(|e| SimError::Start(e.to_string()))?;
        let addr = listener
            .local_addr()
            .map_err(|e| SimError::Start(e.to_string()))?;
        let state = AppState::new(config).with_models(models);
        let description = format!(
            "in-process on {addr}, {} planning workers, queue {}",
            state.pool.size(),
            state.config.queue_capacity
        );
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        tokio::spawn(server::run(listener, state, async move {
            let _ = rx.await;
        }));
        Ok(Self {
            endpoint: Endpoint {
                authority: addr.to_string(),
                api_key: None,
            },
            description,
            shutdown: Some(tx),
        })
    }

    /// A server that is already running at `url`.
    ///
    /// # Errors
    /// As [`Endpoint::parse`].
    pub fn remote(url: &str, api_key: Option<String>) -> Result<Self, SimError> {
        Ok(Self {
            endpoint: Endpoint::parse(url, api_key)?,
            description: format!("remote {url}"),
            shutdown: None,
        })
    }

    /// Stops an in-process server.
    pub fn stop(mut self) {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
    }
}

/// Runs one episode of `kind` with `seed` against `endpoint`.
pub async fn run_episode(
    endpoint: &Endpoint,
    kind: ScenarioKind,
    seed: u64,
    maps_dir: &Path,
    opts: &SessionOptions,
) -> EpisodeReport {
    let started = Instant::now();
    let dir = maps_dir.to_path_buf();
    let built = tokio::task::spawn_blocking(move || {
        let s = Scenario::build(kind, seed, &dir)?;
        let stat = crate::map::inflate::inflate(s.world.static_map(), s.world.robot_radius());
        let optimal = crate::scenes::theta_star(&stat, s.start, s.goal).map(|(_, c)| c);
        Ok::<_, SimError>((s, optimal))
    })
    .await
    .map_err(|e| SimError::Scenario(e.to_string()))
    .and_then(|r| r);
    let mut report = EpisodeReport {
        scenario: kind,
        seed,
        reached: false,
        failure: None,
        counters: Default::default(),
        replan_latency: Summary::default(),
        ack_latency: Summary::default(),
        optimal: None,
        ratio: None,
        wall_s: 0.0,
    };
    let (scenario, optimal) = match built {
        Ok(b) => b,
        Err(e) => {
            report.failure = Some(e.to_string());
            return report;
        }
    };
    report.optimal = optimal;
    match Driver::open(endpoint, &scenario, opts).await {
        Err(e) => report.failure = Some(e.to_string()),
        Ok((mut driver, id)) => {
            while driver.counters.ticks < scenario.max_ticks {
                match driver.tick().await {
                    Ok(t) if t.reached => {
                        report.reached = true;
                        break;
                    }
                    Ok(_) => {}
                    Err(e) => {
                        report.failure = Some(e.to_string());
                        break;
                    }
                }
            }
            report.counters = driver.counters.clone();
            driver.close().await;
            endpoint.delete_session(&id).await;
        }
    }
    report.replan_latency = Summary::of(&report.counters.replan_latency_ms);
    report.ack_latency = Summary::of(&report.counters.ack_latency_ms);
    if report.reached {
        report.ratio = optimal
            .filter(|o| *o > 0.0)
            .map(|o| report.counters.travelled / o);
    }
    report.wall_s = started.elapsed().as_secs_f64();
    report
}

/// Runs `seeds` of every scenario in `kinds`, `jobs` episodes at a time;
/// results in scenario then seed order.
pub async fn run_episodes(
    endpoint: &Endpoint,
    kinds: &[ScenarioKind],
    seeds: std::ops::Range<u64>,
    maps_dir: &Path,
    opts: &SessionOptions,
    jobs: usize,
) -> Vec<EpisodeReport> {
    let work: Vec<(ScenarioKind, u64)> = kinds
        .iter()
        .flat_map(|&k| seeds.clone().map(move |s| (k, s)))
        .collect();
    let mut out: Vec<EpisodeReport> = futures_util::stream::iter(work)
        .map(|(k, s)| run_episode(endpoint, k, s, maps_dir, opts))
        .buffer_unordered(jobs.max(1))
        .collect()
        .await;
    out.sort_by_key(|e| (kinds.iter().position(|k| *k == e.scenario), e.seed));
    out
}

fn write_out(dir: &Path, markdown: &str, json: &serde_json::Value) -> Result<(), SimError> {
    std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(dir.join("report.md"), markdown))
        .and_then(|_| std::fs::write(dir.join("results.json"), json.to_string()))
        .map_err(|e| SimError::Output(format!("{}: {e}", dir.display())))
}

/// `rrtformer sim`: runs the episodes (or load mode), prints the markdown
/// report and writes `--out`. Exit status 1 when any episode collided,
/// failed to reach its goal or stopped on an error; 2 on set-up errors.
pub fn main(args: SimArgs) -> ExitCode {
    let kinds: Vec<ScenarioKind> = if args.scenario == "all" {
        ScenarioKind::ALL.to_vec()
    } else {
        match args.scenario.parse() {
            Ok(k) => vec![k],
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    };
    let runtime = match server::runtime() {
        Ok(r) => r,
        Err(code) => return code,
    };
    runtime.block_on(async move {
        let server = match &args.url {
            Some(url) => Server::remote(url, args.api_key.clone()),
            None => {
                let cli = CliOverrides {
                    workers: args.workers,
                    models: Some(args.models.clone()),
                    ..CliOverrides::default()
                };
                match Config::load(None, std::env::vars(), &cli) {
                    Ok(c) => Server::start(c).await,
                    Err(e) => Err(SimError::Start(e.to_string())),
                }
            }
        };
        let server = match server {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let opts = SessionOptions {
            planner: args.planner.clone(),
            replan_time_ms: args.replan_time_ms,
            initial_time_ms: args.initial_time_ms,
            // Load mode paces its sessions itself.
            max_tick_rate: (!args.load && args.tick_rate > 0.0).then_some(args.tick_rate),
            ..SessionOptions::default()
        };
        let header = Header {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            server: server.description.clone(),
            planner: args.planner.clone(),
            replan_time_ms: args.replan_time_ms,
        };
        let code = if args.load {
            let lopts = load::LoadOptions {
                sessions: args.sessions,
                rate: args.rate,
                duration_s: args.duration,
                first_seed: args.first_seed,
            };
            let r = load::run(&server.endpoint, &lopts, &opts).await;
            let md = load::markdown(&header, &lopts, &r);
            println!("{md}");
            if let Some(dir) = &args.out {
                let json = serde_json::json!({"header": header, "load": r});
                if let Err(e) = write_out(dir, &md, &json) {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            }
            if r.collisions > 0 {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        } else {
            let seeds = args.first_seed..args.first_seed + args.seeds;
            let episodes = run_episodes(
                &server.endpoint,
                &kinds,
                seeds,
                &args.maps_dir,
                &opts,
                args.jobs,
            )
            .await;
            let aggregates: Vec<_> = kinds
                .iter()
                .map(|&k| {
                    let mine: Vec<EpisodeReport> = episodes
                        .iter()
                        .filter(|e| e.scenario == k)
                        .cloned()
                        .collect();
                    report::aggregate(k, &mine)
                })
                .collect();
            let md = report::markdown(&header, &episodes, &aggregates);
            println!("{md}");
            if let Some(dir) = &args.out {
                let json = serde_json::json!({
                    "header": header, "aggregates": aggregates, "episodes": episodes,
                });
                if let Err(e) = write_out(dir, &md, &json) {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            }
            let bad = episodes
                .iter()
                .any(|e| !e.reached || e.counters.collisions > 0 || e.failure.is_some());
            if bad {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        };
        server.stop();
        code
    })
}
