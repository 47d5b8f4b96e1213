//! The `rrtformer` command line: `plan` (one request), `bench` (benchmarks).
//! It only parses arguments and calls the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use rrtformer::api::plan::{execute, ExecutionLimits};
use rrtformer::api::problem::{ApiError, ErrorCode};
use rrtformer::api::request::PlanRequest;
use rrtformer::render;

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
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Plan {
            request,
            svg,
            pretty,
        } => plan(request, svg, pretty),
    }
}

fn print_problem(err: &ApiError) {
    let body = serde_json::to_string_pretty(&err.to_problem()).unwrap_or_else(|_| err.to_string());
    eprintln!("{body}");
}

fn plan(request: PathBuf, svg: Option<PathBuf>, pretty: bool) -> ExitCode {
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
    let run = match execute(&req, &ExecutionLimits::default()) {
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
