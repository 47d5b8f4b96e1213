//! The `rrtformer` command line: `serve`, `plan`, `bench`, `datagen`,
//! `sim`, `openapi` and `asyncapi` (what each does: [`cli`]).
//!
//! It parses arguments ([`cli`]), calls the library (`plan`'s file and
//! stdin handling is in [`plan`]), prints, and picks the exit status: 0
//! success, 1 the command ran and failed (a plan problem, an invalid
//! benchmark path, a failed sim episode, a server that did not shut down
//! cleanly), 2 it could not run. It also fetches a missing ONNX Runtime
//! ([`onnxruntime`]), which the library never does.

#[path = "main/cli.rs"]
mod cli;
#[path = "main/onnxruntime.rs"]
mod onnxruntime;
#[path = "main/plan.rs"]
mod plan;

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::anyhow;
use clap::Parser;

use rrtformer::bundle::Bundled;
use rrtformer::http::config::{Config, LogFormat};
use rrtformer::http::{self, asyncapi, load_models, openapi, server, AppState, ServeError};
use rrtformer::learned::{LearnedError, ModelRegistry};
use rrtformer::sim::{self, scenarios::ScenarioKind, SimError, Target};
use rrtformer::{bench, datagen};

use cli::{BenchArgs, Cli, Command, ServeArgs, SimArgs};

fn main() -> ExitCode {
    match run(Cli::parse().command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Serve(args) => serve(args),
        Command::Plan(args) => plan::run(args),
        Command::Bench(args) => run_bench(args),
        Command::Datagen(args) => {
            let summary = datagen::run(&args.into())?;
            eprintln!("[datagen] {summary}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Sim(args) => run_sim(args),
        Command::Openapi => print_document(openapi::document_json()),
        Command::Asyncapi { json } => print_document(&if json {
            asyncapi::document_json()
        } else {
            asyncapi::document_yaml()
        }),
    }
}

fn serve(args: ServeArgs) -> anyhow::Result<ExitCode> {
    let config = Config::load(args.config.as_deref(), std::env::vars(), &args.overrides())?;
    let format = config.log_format;
    init_tracing(format);
    match serve_with(config) {
        // With JSON logs, every line the service writes is JSON: a fatal
        // error too (text logs keep the plain `error: …` line of `main`).
        Err(e) if format == LogFormat::Json => {
            tracing::error!(error = %format!("{e:#}"), "rrtformer serve failed");
            Ok(ExitCode::from(2))
        }
        other => other,
    }
}

fn serve_with(config: Config) -> anyhow::Result<ExitCode> {
    let format = config.log_format;
    let runtime = runtime()?;
    fetch_runtime_if_needed(&config);
    let models = load_models(&config).map_err(|e| {
        anyhow!(
            "cannot load the learned models ({}): {e}\n\
             (run `bash scripts/fetch_onnxruntime.sh` for the library; set \
             RRTFORMER_MODELS=\"\" or --models \"\" to serve without learned models)",
            config.models
        )
    })?;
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
    let served = runtime.block_on(http::serve(state, server::shutdown_signal(), |addr| {
        // The one stdout line, for scripts that wait for the port: plain
        // text, or a JSON object with the JSON log format.
        match format {
            LogFormat::Text => println!("rrtformer listening on http://{addr}"),
            LogFormat::Json => println!(
                "{}",
                serde_json::json!({"event": "listening", "url": format!("http://{addr}")})
            ),
        }
    }));
    match served {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e @ ServeError::Bind { .. }) => Err(e.into()),
        Err(e) if format == LogFormat::Json => {
            tracing::error!(error = %e, "rrtformer serve stopped");
            Ok(ExitCode::from(1))
        }
        Err(e) => {
            eprintln!("error: {e}");
            Ok(ExitCode::from(1))
        }
    }
}

fn run_bench(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let suite = args.suite;
    let models = if suite || bench::runner::needs_models(&args.planners) {
        load_registry(&args.models.to_string_lossy(), args.jobs.max(1))?
    } else {
        None
    };
    anyhow::ensure!(
        args.budget_ms.is_finite() && args.budget_ms > 0.0,
        "--budget-ms must be positive"
    );
    let config = args.into_config(models);
    if suite {
        let (report, invalid) = bench::suite::run_and_write(&config, command_line())?;
        println!("{report}");
        eprintln!(
            "[bench] wrote {}/report.md, suite.json",
            config.out_dir.display()
        );
        if invalid > 0 {
            eprintln!("error: {invalid} paths failed the independent validator");
            return Ok(ExitCode::from(1));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let run = bench::run_and_write(&config, command_line())?;
    if let Some(e) = &run.plot_error {
        eprintln!("warning: plot not written: {e}");
    }
    let out = config.out_dir.display();
    eprintln!("[bench] wrote {out}/results.json, report.md, cost_vs_time.png");
    match run.invalid() {
        0 => Ok(ExitCode::SUCCESS),
        invalid => {
            eprintln!("error: {invalid} paths failed the independent validator");
            Ok(ExitCode::from(1))
        }
    }
}

fn run_sim(args: SimArgs) -> anyhow::Result<ExitCode> {
    let scenarios = ScenarioKind::parse_selection(&args.scenario).map_err(anyhow::Error::msg)?;
    let target = match &args.url {
        Some(url) => Target::Remote {
            url: url.clone(),
            api_key: args.api_key.clone(),
        },
        None => {
            let config = Config::load(None, std::env::vars(), &args.overrides())
                .map_err(|e| SimError::Start(e.to_string()))?;
            fetch_runtime_if_needed(&config);
            Target::InProcess(Box::new(config))
        }
    };
    let out = args.out.clone();
    let options = args.into_options(scenarios, target, command_line());
    let run = runtime()?.block_on(sim::run(options))?;
    println!("{}", run.markdown);
    if let Some(dir) = &out {
        run.write(dir)?;
    }
    Ok(if run.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print_document(text: &str) -> anyhow::Result<ExitCode> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| anyhow!("cannot write the document: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

/// The command line as typed (benchmark and sim reports quote it).
fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    server::runtime().map_err(|e| anyhow!("cannot start the async runtime: {e}"))
}

/// Logs to stderr, as text or one JSON object per line; `RUST_LOG` filters
/// (default `info`).
fn init_tracing(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(ansi);
    match format {
        LogFormat::Json => builder.json().init(),
        LogFormat::Text => builder.init(),
    }
}

/// Fetches ONNX Runtime when `config` loads models with the default library
/// search and none is found; whatever still fails is then reported by
/// [`load_models`], with the models' own errors first.
fn fetch_runtime_if_needed(config: &Config) {
    if !config.models.trim().is_empty() && config.onnxruntime.trim().is_empty() {
        let _ = onnxruntime::load_or_fetch();
    }
}

/// Loads the learned models of `manifest` ("" = none) with `sessions`
/// ONNX Runtime sessions per graph and no feature cache (`plan`, `bench`).
fn load_registry(
    manifest: &str,
    sessions: usize,
) -> Result<Option<Arc<ModelRegistry>>, LearnedError> {
    if manifest.trim().is_empty() {
        return Ok(None);
    }
    let manifest = Bundled::Models.resolve(Path::new(manifest.trim()))?;
    onnxruntime::load_or_fetch()?;
    Ok(Some(Arc::new(ModelRegistry::load(&manifest, sessions, 0)?)))
}
