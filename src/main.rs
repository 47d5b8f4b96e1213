//! The `rrtformer` command line: `serve` (the HTTP service), `plan` (one
//! request), `bench` (benchmarks), `datagen` (training
//! data for the learned sampler), `openapi` (the service's OpenAPI document),
//! `asyncapi` (the AsyncAPI document of its session stream).
//! It only parses arguments and calls the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use rrtformer::api::planners::PlannerKind;
use rrtformer::api::problem::{ApiError, ErrorCode};
use rrtformer::api::request::PlanRequest;
use rrtformer::bench::{self, report::Provenance, runner::BenchConfig};
use rrtformer::bundle::Bundled;
use rrtformer::engine::{execute, PlanContext};
use rrtformer::http::config::{CliOverrides, Config, LogFormat};
use rrtformer::http::{asyncapi, load_models, openapi, server, AppState};
use rrtformer::learned::ModelRegistry;
use rrtformer::render;
use rrtformer::scenes::Family;

/// Where the bundled models' manifest is, relative to the repository root.
const DEFAULT_MODELS: &str = "models/manifest.json";

#[derive(Parser)]
#[command(
    name = "rrtformer",
    version,
    about = "Transformer-guided RRT* planning"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the HTTP/JSON planning service.
    Serve {
        /// Listen address (default 127.0.0.1:8080).
        #[arg(long)]
        addr: Option<std::net::SocketAddr>,
        /// TOML configuration file.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Planning worker threads (0 = one per core).
        #[arg(long)]
        workers: Option<usize>,
        /// Requests that may wait for a worker before 503.
        #[arg(long)]
        queue_capacity: Option<usize>,
        /// Cap on any request's max_time_ms.
        #[arg(long)]
        max_time_ms: Option<f64>,
        /// Log one JSON object per line.
        #[arg(long)]
        log_json: bool,
        /// Learned models' manifest.json ("" = run without them).
        #[arg(long)]
        models: Option<String>,
    },
    /// Plan one request (JSON file, or `-` for stdin) and print the response.
    Plan {
        /// The request file.
        request: PathBuf,
        /// Also draw the map, tree and path to this SVG file.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Pretty-print the response.
        #[arg(long)]
        pretty: bool,
        /// Learned models' manifest.json, loaded unless the request names a
        /// planner that needs none ("" = none).
        #[arg(long, default_value = DEFAULT_MODELS)]
        models: String,
    },
    /// Run scenes × planners (BENCHMARK.md) and write results.json,
    /// report.md and cost_vs_time.png to the output folder.
    Bench {
        /// Scene family: paper2d, paper2d-fixed, paper3d, nav2-real.
        #[arg(long, default_value = "paper2d")]
        family: Family,
        /// Number of scenes (evaluation seeds first-seed..first-seed+N).
        #[arg(long, default_value_t = 500)]
        scenes: u64,
        /// First seed.
        #[arg(long, default_value_t = 0)]
        first_seed: u64,
        /// Comma-separated planners: rrt_star, informed_rrt_star,
        /// rrt_star_former (α = 0.5) or rrt_star_former@A (α = A), astar,
        /// theta_star, ompl_rrt_star, ompl_informed_rrt_star.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "rrt_star,informed_rrt_star"
        )]
        planners: Vec<String>,
        /// Time budget per scene and planner, ms.
        #[arg(long, default_value_t = 1000.0)]
        budget_ms: f64,
        /// Output folder.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
        /// Folder holding the nav2 maps (depot, tb3_sandbox, warehouse).
        #[arg(long, default_value = "assets/maps/nav2")]
        maps_dir: PathBuf,
        /// The OMPL peer runner (used for ompl_* planners).
        #[arg(long, default_value = "bench/peers/run.sh")]
        peer_script: PathBuf,
        /// Learned models' manifest.json (for rrt_star_former planners).
        #[arg(long, default_value = DEFAULT_MODELS)]
        models: PathBuf,
        /// Scenes planned in parallel (each scene's planners share a thread).
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Stop every run at its first solution (first-solution metrics only).
        #[arg(long)]
        stop_on_first_solution: bool,
        /// Run every family with rrt_star, informed_rrt_star and
        /// rrt_star_former (anytime, the whole budget) and write one table
        /// per family plus the learned ÷ uniform ratios to report.md
        /// (--family and --planners are ignored).
        #[arg(long)]
        suite: bool,
    },
    /// Write a training set for the learned sampler (.npy files + meta.json);
    /// seeds start at 1,000,000, never an evaluation seed.
    Datagen {
        /// 2 (model grid 100×100) or 3 (50×50×50).
        #[arg(long, default_value_t = 2)]
        dim: usize,
        /// Number of seeds (scenes) to generate.
        #[arg(long)]
        scenes: u64,
        /// First seed (must be ≥ 1000000).
        #[arg(long, default_value_t = rrtformer::datagen::MIN_TRAINING_SEED)]
        first_seed: u64,
        /// Fraction of variety scenes (default 0.4 in 2D, 0.3 in 3D).
        #[arg(long)]
        variety_fraction: Option<f64>,
        /// Worker threads (0 = one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Drive planning sessions over their stream with a moving robot and
    /// moving obstacles (the paper's dynamic demo): collisions, re-plans,
    /// latencies; `--load` for many sessions paced in real time.
    Sim(rrtformer::sim::SimArgs),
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Serve {
            addr,
            config,
            workers,
            queue_capacity,
            max_time_ms,
            log_json,
            models,
        } => serve(
            config,
            CliOverrides {
                addr,
                workers,
                queue_capacity,
                max_time_ms,
                log_json,
                models,
            },
        ),
        Command::Plan {
            request,
            svg,
            pretty,
            models,
        } => plan(request, svg, pretty, &models),
        Command::Bench {
            family,
            scenes,
            first_seed,
            planners,
            budget_ms,
            out,
            maps_dir,
            peer_script,
            models,
            jobs,
            stop_on_first_solution,
            suite,
        } => {
            let learned = suite
                || planners.iter().any(|p| {
                    rrtformer::bench::runner::PlannerSpec::parse(p).is_ok_and(|s| s.kind.learned())
                });
            let models = if learned {
                match load_registry(&models.to_string_lossy(), jobs.max(1)) {
                    Ok(m) => m,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                }
            } else {
                None
            };
            let config = BenchConfig {
                family,
                scenes,
                first_seed,
                planners,
                budget_ms,
                maps_dir,
                peer_script,
                out_dir: out,
                progress: true,
                models,
                jobs,
                stop_on_first_solution,
            };
            if suite {
                run_suite(config)
            } else {
                run_bench(config)
            }
        }
        Command::Datagen {
            dim,
            scenes,
            first_seed,
            variety_fraction,
            threads,
            out,
        } => run_datagen(rrtformer::datagen::DatagenConfig {
            dim,
            scenes,
            first_seed,
            variety_fraction,
            out,
            threads,
            progress: true,
        }),
        Command::Sim(args) => rrtformer::sim::main(args),
        Command::Openapi => print_openapi(),
        Command::Asyncapi { json } => print_asyncapi(json),
    }
}

fn run_datagen(config: rrtformer::datagen::DatagenConfig) -> ExitCode {
    let started = std::time::Instant::now();
    match rrtformer::datagen::run(&config) {
        Ok(s) => {
            eprintln!(
                "[datagen] wrote {} scenes, {} nodes ({} examples) to {} in {:.1} s; skipped {}",
                s.count,
                s.nodes,
                s.nodes - s.count,
                config.out.display(),
                started.elapsed().as_secs_f64(),
                s.meta["skipped"]
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_openapi() -> ExitCode {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out
        .write_all(openapi::document_json().as_bytes())
        .and_then(|_| out.flush())
    {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write the document: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_asyncapi(json: bool) -> ExitCode {
    use std::io::Write;
    let text = if json {
        asyncapi::document_json()
    } else {
        asyncapi::document_yaml()
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write the document: {e}");
            ExitCode::from(2)
        }
    }
}

/// `bench --suite`: every family, one report.
fn run_suite(config: BenchConfig) -> ExitCode {
    use rrtformer::bench::suite;
    if !(config.budget_ms.is_finite() && config.budget_ms > 0.0) {
        eprintln!("error: --budget-ms must be positive");
        return ExitCode::from(2);
    }
    let (summaries, rows) = match suite::run_suite(&Family::ALL, &config) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let header = format!(
        "# Benchmark suite: every family, {} scenes each, {} ms budget\n\n\
         - command: `{}`\n- commit: `{}`\n- machine: {}\n- date: {}\n- models: {}\n\n\
         Times are wall-clock on a shared machine, all model work included; compare \
         planners only within this report.",
        config.scenes,
        config.budget_ms,
        std::env::args().collect::<Vec<_>>().join(" "),
        env!("RRTFORMER_GIT_COMMIT"),
        machine_description(),
        command_output("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        config
            .models
            .iter()
            .flat_map(|m| m.models())
            .map(|m| format!("{} {}", m.info().name, &m.info().sampler_sha256[..12]))
            .collect::<Vec<_>>()
            .join(", "),
    );
    let md = suite::markdown(&summaries, config.budget_ms, &header);
    let out = &config.out_dir;
    let json = serde_json::json!({"families": summaries, "rows": rows});
    let written = std::fs::create_dir_all(out)
        .and_then(|_| std::fs::write(out.join("suite.json"), json.to_string()))
        .and_then(|_| std::fs::write(out.join("report.md"), &md));
    if let Err(e) = written {
        eprintln!("error: cannot write to {}: {e}", out.display());
        return ExitCode::from(2);
    }
    println!("{md}");
    if summaries.iter().any(|f| f.invalid > 0) {
        eprintln!("error: the independent validator rejected a path");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

fn run_bench(config: BenchConfig) -> ExitCode {
    if !(config.budget_ms.is_finite() && config.budget_ms > 0.0) {
        eprintln!("error: --budget-ms must be positive");
        return ExitCode::from(2);
    }
    let rows = match bench::runner::run(&config) {
        Ok(rows) => rows,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let prov = Provenance {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        commit: env!("RRTFORMER_GIT_COMMIT").to_string(),
        machine: machine_description(),
        date: command_output("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        family: config.family.to_string(),
        scenes: config.scenes,
        budget_ms: config.budget_ms,
        models: config
            .models
            .iter()
            .flat_map(|m| m.models())
            .map(|m| format!("{} {}", m.info().name, &m.info().sampler_sha256[..12]))
            .collect(),
    };
    let out = &config.out_dir;
    let results = serde_json::json!({
        "command": prov.command,
        "commit": prov.commit,
        "machine": prov.machine,
        "date": prov.date,
        "family": prov.family,
        "budget_ms": prov.budget_ms,
        "rows": rows,
    });
    let written = std::fs::create_dir_all(out)
        .and_then(|_| std::fs::write(out.join("results.json"), results.to_string()))
        .and_then(|_| std::fs::write(out.join("report.md"), bench::report::markdown(&rows, &prov)));
    if let Err(e) = written {
        eprintln!("error: cannot write to {}: {e}", out.display());
        return ExitCode::from(2);
    }
    if let Err(e) =
        bench::plot::cost_vs_time_png(&rows, config.budget_ms, &out.join("cost_vs_time.png"))
    {
        eprintln!("warning: plot not written: {e}");
    }
    eprintln!(
        "[bench] wrote {}/results.json, report.md, cost_vs_time.png",
        out.display()
    );
    let invalid = rows.iter().filter(|r| r.defect.is_some()).count();
    if invalid > 0 {
        eprintln!("error: {invalid} paths failed the independent validator");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

fn command_output(cmd: &str, args: &[&str]) -> String {
    std::process::Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn machine_description() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!("{cpu}, {cores} cores, {}", std::env::consts::OS)
}

fn serve(config_file: Option<PathBuf>, cli: CliOverrides) -> ExitCode {
    let config = match Config::load(config_file.as_deref(), std::env::vars(), &cli) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(ansi);
    match config.log_format {
        LogFormat::Json => builder.json().init(),
        LogFormat::Text => builder.init(),
    }
    let runtime = match server::runtime() {
        Ok(r) => r,
        Err(code) => return code,
    };
    runtime.block_on(async move {
        let listener = match tokio::net::TcpListener::bind(config.addr).await {
            Ok(l) => l,
            Err(e) => {
                eprintln!("error: cannot listen on {}: {e}", config.addr);
                return ExitCode::from(2);
            }
        };
        let local = listener
            .local_addr()
            .map(|a| a.to_string())
            .unwrap_or_default();
        let models = match load_models(&config) {
            Ok(m) => m,
            Err(e) => {
                eprintln!(
                    "error: cannot load the learned models ({}): {e}\n\
                     (run `bash scripts/fetch_onnxruntime.sh` for the library; set \
                     RRTFORMER_MODELS=\"\" or --models \"\" to serve without learned models)",
                    config.models
                );
                return ExitCode::from(2);
            }
        };
        for m in models.iter().flat_map(|r| r.models()) {
            let info = m.info();
            tracing::info!(
                model = %info.name,
                dim = info.dim,
                sha256 = %&info.sampler_sha256[..12],
                "learned model loaded"
            );
        }
        let state = AppState::new(config).with_models(models);
        tracing::info!(
            addr = %local,
            workers = state.pool.size(),
            queue = state.config.queue_capacity,
            auth = !state.config.api_keys.is_empty(),
            "rrtformer listening"
        );
        println!("rrtformer listening on http://{local}");
        match server::run(listener, state, server::shutdown_signal()).await {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        }
    })
}

/// Loads the learned models of `manifest` ("" = none) with `sessions`
/// ONNX Runtime sessions per graph, no feature cache.
fn load_registry(
    manifest: &str,
    sessions: usize,
) -> Result<Option<std::sync::Arc<ModelRegistry>>, rrtformer::learned::LearnedError> {
    if manifest.trim().is_empty() {
        return Ok(None);
    }
    let manifest = Bundled::Models.resolve(std::path::Path::new(manifest.trim()))?;
    rrtformer::learned::init_runtime_or_fetch()?;
    let registry = ModelRegistry::load(&manifest, sessions, 0)?;
    Ok(Some(std::sync::Arc::new(registry)))
}

fn print_problem(err: &ApiError) {
    let body = serde_json::to_string_pretty(&err.to_problem()).unwrap_or_else(|_| err.to_string());
    eprintln!("{body}");
}

fn plan(request: PathBuf, svg: Option<PathBuf>, pretty: bool, models: &str) -> ExitCode {
    let text = if request.as_os_str() == "-" {
        let mut s = String::new();
        match std::io::Read::read_to_string(&mut std::io::stdin(), &mut s) {
            Ok(_) => Ok(s),
            Err(e) => Err(e),
        }
    } else {
        std::fs::read_to_string(&request)
    };
    let text = match text {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", request.display());
            return ExitCode::from(2);
        }
    };
    let req: PlanRequest = match serde_json::from_str(&text) {
        Ok(r) => r,
        Err(e) => {
            print_problem(&ApiError::new(ErrorCode::InvalidRequest, e.to_string()));
            return ExitCode::from(1);
        }
    };
    let needs_models = match req.planner.as_deref() {
        None => true,
        Some(name) => PlannerKind::from_name(name).is_ok_and(|k| k.learned()),
    };
    let models = if needs_models {
        match load_registry(models, 1) {
            Ok(m) => m,
            Err(e) => {
                print_problem(&ApiError::new(
                    ErrorCode::ModelUnavailable,
                    format!("{e} (or pass --models \"\" and name another planner)"),
                ));
                return ExitCode::from(1);
            }
        }
    } else {
        None
    };
    let limits = PlanContext {
        keep_tree: svg.is_some(),
        models,
        ..PlanContext::default()
    };
    let run = match execute(&req, &limits) {
        Ok(r) => r,
        Err(e) => {
            print_problem(&e);
            return ExitCode::from(1);
        }
    };
    let out = if pretty {
        serde_json::to_string_pretty(&run.response)
    } else {
        serde_json::to_string(&run.response)
    };
    match out {
        Ok(s) => println!("{s}"),
        Err(e) => {
            eprintln!("error: cannot serialise the response: {e}");
            return ExitCode::from(2);
        }
    }
    if let Some(path) = svg {
        let doc = render::svg(&render::Drawing {
            grid: &run.grid,
            tree_edges: &run.tree_edges,
            path: &run.response.path,
            start: &req.start,
            goal: &req.goal,
        });
        if let Err(e) = std::fs::write(&path, doc) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
