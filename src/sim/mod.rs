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
//! sessions). [`run`] is the whole command for [`SimOptions`]; the binary
//! only parses its flags into them and prints the [`SimRun`].

pub mod client;
pub mod episode;
pub mod load;
pub mod report;
pub mod scenarios;
pub mod world;

use std::path::{Path, PathBuf};
use std::time::Instant;

use futures_util::StreamExt;

use crate::http::config::Config;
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

/// Where the sessions run.
#[derive(Debug, Clone)]
pub enum Target {
    /// A service started in-process on 127.0.0.1:0 with this configuration
    /// (its models loaded as `rrtformer serve` loads them; a missing ONNX
    /// Runtime must have been fetched by the caller).
    InProcess(Box<Config>),
    /// A running service (`ws://host:port` or `http://host:port`).
    Remote {
        /// Its URL.
        url: String,
        /// API key, sent as a bearer token.
        api_key: Option<String>,
    },
}

/// What `rrtformer sim` runs.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// The service.
    pub target: Target,
    /// The scenarios, each over `seeds` (episode mode).
    pub scenarios: Vec<ScenarioKind>,
    /// The seeds of each scenario (episode mode).
    pub seeds: std::ops::Range<u64>,
    /// Planner of the sessions.
    pub planner: String,
    /// `params.replan_time_ms` of the sessions.
    pub replan_time_ms: f64,
    /// `params.max_time_ms` of each session's first plan.
    pub initial_time_ms: f64,
    /// Folder holding the nav2 maps (tb3_sandbox is used).
    pub maps_dir: PathBuf,
    /// At most this many ticks per second of real time per session
    /// (0 = unpaced; load mode paces its sessions itself).
    pub tick_rate: f64,
    /// Episodes run at once (latencies are only comparable at 1).
    pub jobs: usize,
    /// Load mode (many concurrent turtlebot sessions paced in real time)
    /// instead of episodes.
    pub load: Option<load::LoadOptions>,
    /// The command line, quoted in the report.
    pub command: String,
}

/// A finished `rrtformer sim`: the report and whether the run passed.
#[derive(Debug, Clone)]
pub struct SimRun {
    /// The markdown report.
    pub markdown: String,
    /// The same as JSON (`results.json`).
    pub json: serde_json::Value,
    /// No episode collided, failed to reach its goal or stopped on an
    /// error (load mode: no collision).
    pub passed: bool,
}

impl SimRun {
    /// Writes `report.md` and `results.json` to `dir` (created).
    ///
    /// # Errors
    /// [`SimError::Output`] naming the folder.
    pub fn write(&self, dir: &Path) -> Result<(), SimError> {
        std::fs::create_dir_all(dir)
            .and_then(|_| std::fs::write(dir.join("report.md"), &self.markdown))
            .and_then(|_| std::fs::write(dir.join("results.json"), self.json.to_string()))
            .map_err(|e| SimError::Output(format!("{}: {e}", dir.display())))
    }
}

/// A server to talk to, and its shutdown when it runs in-process.
pub struct Server {
    /// Where it is.
    pub endpoint: Endpoint,
    /// What the report says about it.
    pub description: String,
    running: Option<server::Running>,
}

impl Server {
    /// Starts the service in-process on 127.0.0.1:0 with `config` (its
    /// `addr` is ignored), its models loaded as `rrtformer serve` loads them.
    ///
    /// # Errors
    /// [`SimError::Start`] when the models or the socket fail.
    pub async fn start(mut config: Config) -> Result<Self, SimError> {
        let models = load_models(&config).map_err(|e| {
            SimError::Start(format!(
                "cannot load the learned models ({}): {e} (run `bash scripts/fetch_onnxruntime.sh`)",
                config.models
            ))
        })?;
        config.addr = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
        let state = AppState::new(config).with_models(models);
        let (workers, queue) = (state.pool.size(), state.config.queue_capacity);
        let running = server::start(state)
            .await
            .map_err(|e| SimError::Start(e.to_string()))?;
        let addr = running.addr();
        Ok(Self {
            endpoint: Endpoint {
                authority: addr.to_string(),
                api_key: None,
            },
            description: format!("in-process on {addr}, {workers} planning workers, queue {queue}"),
            running: Some(running),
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
            running: None,
        })
    }

    /// Stops an in-process server and waits for it to drain.
    ///
    /// # Errors
    /// [`SimError::Start`] with the server's [`server::ServeError`] (e.g.
    /// requests still open when its grace period ended).
    pub async fn stop(mut self) -> Result<(), SimError> {
        match self.running.take() {
            Some(running) => running
                .stop()
                .await
                .map_err(|e| SimError::Start(format!("in-process server: {e}"))),
            None => Ok(()),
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

/// `rrtformer sim`: runs the episodes (or load mode) against
/// `options.target` and returns the report; the server started in-process
/// is stopped (and drained) before it returns.
///
/// # Errors
/// Set-up errors: the in-process server does not start or stop cleanly, or
/// the remote URL is malformed. Episode failures are in the report.
pub async fn run(options: SimOptions) -> Result<SimRun, SimError> {
    let server = match &options.target {
        Target::Remote { url, api_key } => Server::remote(url, api_key.clone())?,
        Target::InProcess(config) => Server::start(config.as_ref().clone()).await?,
    };
    let opts = SessionOptions {
        planner: options.planner.clone(),
        replan_time_ms: options.replan_time_ms,
        initial_time_ms: options.initial_time_ms,
        // Load mode paces its sessions itself.
        max_tick_rate: (options.load.is_none() && options.tick_rate > 0.0)
            .then_some(options.tick_rate),
        ..SessionOptions::default()
    };
    let header = Header {
        command: options.command.clone(),
        server: server.description.clone(),
        planner: options.planner.clone(),
        replan_time_ms: options.replan_time_ms,
    };
    let run = if let Some(lopts) = &options.load {
        let r = load::run(&server.endpoint, lopts, &opts).await;
        SimRun {
            markdown: load::markdown(&header, lopts, &r),
            passed: r.collisions == 0,
            json: serde_json::json!({"header": header, "load": r}),
        }
    } else {
        let kinds = &options.scenarios;
        let episodes = run_episodes(
            &server.endpoint,
            kinds,
            options.seeds.clone(),
            &options.maps_dir,
            &opts,
            options.jobs,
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
        SimRun {
            markdown: report::markdown(&header, &episodes, &aggregates),
            passed: !episodes
                .iter()
                .any(|e| !e.reached || e.counters.collisions > 0 || e.failure.is_some()),
            json: serde_json::json!({
                "header": header, "aggregates": aggregates, "episodes": episodes,
            }),
        }
    };
    server.stop().await?;
    Ok(run)
}
