//! The command line's clap definitions, and their conversion to the
//! library's plain option structs (the library has no clap types).

use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use rrtformer::bench::runner::BenchConfig;
use rrtformer::datagen::{DatagenConfig, MIN_TRAINING_SEED};
use rrtformer::http::config::CliOverrides;
use rrtformer::learned::ModelRegistry;
use rrtformer::scenes::Family;
use rrtformer::sim::load::LoadOptions;
use rrtformer::sim::scenarios::ScenarioKind;
use rrtformer::sim::{SimOptions, Target};

/// Where the bundled models' manifest is, relative to the repository root.
pub const DEFAULT_MODELS: &str = "models/manifest.json";

#[derive(Parser)]
#[command(
    name = "rrtformer",
    version,
    about = "Transformer-guided RRT* planning"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run the HTTP/JSON planning service.
    Serve(ServeArgs),
    /// Plan one request (JSON file, or `-` for stdin) and print the response.
    Plan(PlanArgs),
    /// Run scenes × planners (BENCHMARK.md) and write results.json,
    /// report.md and cost_vs_time.png to the output folder.
    Bench(BenchArgs),
    /// Write a training set for the learned sampler (.npy files + meta.json);
    /// seeds start at 1,000,000, never an evaluation seed.
    Datagen(DatagenArgs),
    /// Drive planning sessions over their stream with a moving robot and
    /// moving obstacles (the paper's dynamic demo): collisions, re-plans,
    /// latencies; `--load` for many sessions paced in real time.
    Sim(SimArgs),
    /// Print the HTTP service's OpenAPI 3.1 document (pretty JSON), as
    /// committed in openapi/openapi.json and served at /openapi.json.
    Openapi,
    /// Print the AsyncAPI 3.0 document of the session stream (YAML), as
    /// committed in openapi/asyncapi.yaml.
    Asyncapi {
        /// Print JSON instead of YAML (for JSON Schema validators).
        #[arg(long)]
        json: bool,
    },
}

// The argument structs carry no doc comment: clap would take it as the
// subcommand's about text in place of the variant's above.

#[derive(Args)]
pub struct ServeArgs {
    /// Listen address (default 127.0.0.1:8080).
    #[arg(long)]
    pub addr: Option<SocketAddr>,
    /// TOML configuration file.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Planning worker threads (0 = one per core).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Requests that may wait for a worker before 503.
    #[arg(long)]
    pub queue_capacity: Option<usize>,
    /// Cap on any request's max_time_ms.
    #[arg(long)]
    pub max_time_ms: Option<f64>,
    /// Log one JSON object per line.
    #[arg(long)]
    pub log_json: bool,
    /// Learned models' manifest.json ("" = run without them).
    #[arg(long)]
    pub models: Option<String>,
}

impl ServeArgs {
    /// The flags that override the file and the environment.
    pub fn overrides(&self) -> CliOverrides {
        CliOverrides {
            addr: self.addr,
            workers: self.workers,
            queue_capacity: self.queue_capacity,
            max_time_ms: self.max_time_ms,
            log_json: self.log_json,
            models: self.models.clone(),
        }
    }
}

#[derive(Args)]
pub struct PlanArgs {
    /// The request file.
    pub request: PathBuf,
    /// Also draw the map, tree and path to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Pretty-print the response.
    #[arg(long)]
    pub pretty: bool,
    /// Learned models' manifest.json, loaded unless the request names a
    /// planner that needs none ("" = none).
    #[arg(long, default_value = DEFAULT_MODELS)]
    pub models: String,
}

#[derive(Args)]
pub struct BenchArgs {
    /// Scene family: paper2d, paper2d-fixed, paper3d, nav2-real, gaps2d,
    /// trap-start2d, trap-goal2d, rooms2d, warehouse2d, maze2d, large2d,
    /// gaps3d.
    #[arg(long, default_value = "paper2d")]
    pub family: Family,
    /// Number of scenes (evaluation seeds first-seed..first-seed+N).
    #[arg(long, default_value_t = 500)]
    pub scenes: u64,
    /// First seed.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Comma-separated planners: rrt_star, informed_rrt_star,
    /// rrt_star_former (α = 0.5, engaged after 500 iterations),
    /// rrt_star_former@A (α = A), rrt_star_former#N (engaged after N;
    /// both: rrt_star_former@A#N; then ~L: inference lag L, a trailing !:
    /// no guided draws (the model alone), ^: no model calls (the guide
    /// alone), a trailing -: no engaging on a stall), astar,
    /// theta_star, ompl_rrt_star, ompl_informed_rrt_star.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "rrt_star,informed_rrt_star"
    )]
    pub planners: Vec<String>,
    /// Time budget per scene and planner, ms.
    #[arg(long, default_value_t = 1000.0)]
    pub budget_ms: f64,
    /// Output folder.
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// Folder holding the nav2 maps (depot, tb3_sandbox, warehouse).
    #[arg(long, default_value = "assets/maps/nav2")]
    pub maps_dir: PathBuf,
    /// The OMPL peer runner (used for ompl_* planners).
    #[arg(long, default_value = "bench/peers/run.sh")]
    pub peer_script: PathBuf,
    /// Learned models' manifest.json (for rrt_star_former planners).
    #[arg(long, default_value = DEFAULT_MODELS)]
    pub models: PathBuf,
    /// Scenes planned in parallel (each scene's planners share a thread).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Stop every run at its first solution (first-solution metrics only).
    #[arg(long)]
    pub stop_on_first_solution: bool,
    /// Weight of the cell costs in the objective of every run and of the
    /// grid references (only maps with costs, e.g. nav2-costs, feel it).
    #[arg(long, default_value_t = rrtformer::api::request::DEFAULT_COST_WEIGHT)]
    pub cost_weight: f64,
    /// Run every family with rrt_star, informed_rrt_star and
    /// rrt_star_former (anytime, the whole budget) and write one table per
    /// family plus the learned ÷ uniform ratios to report.md (--family,
    /// --planners and --stop-on-first-solution are ignored).
    #[arg(long)]
    pub suite: bool,
}

impl BenchArgs {
    /// The run, with the models loaded for its learned planners (if any).
    pub fn into_config(self, models: Option<std::sync::Arc<ModelRegistry>>) -> BenchConfig {
        BenchConfig {
            family: self.family,
            scenes: self.scenes,
            first_seed: self.first_seed,
            planners: self.planners,
            budget_ms: self.budget_ms,
            maps_dir: self.maps_dir,
            peer_script: self.peer_script,
            out_dir: self.out,
            progress: true,
            models,
            jobs: self.jobs,
            stop_on_first_solution: self.stop_on_first_solution,
            cost_weight: self.cost_weight,
        }
    }
}

#[derive(Args)]
pub struct DatagenArgs {
    /// 2 (model grid 100×100) or 3 (50×50×50).
    #[arg(long, default_value_t = 2)]
    pub dim: usize,
    /// Number of seeds (scenes) to generate.
    #[arg(long)]
    pub scenes: u64,
    /// First seed (must be ≥ 1000000).
    #[arg(long, default_value_t = MIN_TRAINING_SEED)]
    pub first_seed: u64,
    /// Fraction of variety scenes (default 0.25 in 2D, 0.3 in 3D).
    #[arg(long)]
    pub variety_fraction: Option<f64>,
    /// Fraction of hard-family scenes: gaps, traps, rooms, aisles, mazes,
    /// large maps in 2D; slabs with holes in 3D (default 0.45 in 2D, 0.3 in
    /// 3D). The rest are paper scenes.
    #[arg(long)]
    pub hard_fraction: Option<f64>,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write guides.npy (each scene's cost-to-go channel, for a guided
    /// model).
    #[arg(long)]
    pub guide: bool,
}

impl From<DatagenArgs> for DatagenConfig {
    fn from(a: DatagenArgs) -> Self {
        Self {
            dim: a.dim,
            scenes: a.scenes,
            first_seed: a.first_seed,
            variety_fraction: a.variety_fraction,
            hard_fraction: a.hard_fraction,
            out: a.out,
            threads: a.threads,
            progress: true,
            guide: a.guide,
        }
    }
}

#[derive(Debug, Clone, Args)]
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
    #[arg(long, default_value = DEFAULT_MODELS)]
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

impl SimArgs {
    /// The in-process server's flags (over the environment's settings).
    pub fn overrides(&self) -> CliOverrides {
        CliOverrides {
            workers: self.workers,
            models: Some(self.models.clone()),
            ..CliOverrides::default()
        }
    }

    /// The run against `target` for `scenarios`; `command` is the command
    /// line the report quotes.
    pub fn into_options(
        self,
        scenarios: Vec<ScenarioKind>,
        target: Target,
        command: String,
    ) -> SimOptions {
        SimOptions {
            target,
            scenarios,
            seeds: self.first_seed..self.first_seed + self.seeds,
            planner: self.planner,
            replan_time_ms: self.replan_time_ms,
            initial_time_ms: self.initial_time_ms,
            maps_dir: self.maps_dir,
            tick_rate: self.tick_rate,
            jobs: self.jobs,
            load: self.load.then_some(LoadOptions {
                sessions: self.sessions,
                rate: self.rate,
                duration_s: self.duration,
                first_seed: self.first_seed,
            }),
            command,
        }
    }
}
