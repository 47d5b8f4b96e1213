//! `rrtformer plan`: one request from a file or stdin through
//! [`rrtformer::engine::execute`], the response on stdout, a problem+json
//! body on stderr (exit status 1) when the request fails, and optionally
//! an SVG drawing.

use std::process::ExitCode;

use anyhow::anyhow;

use rrtformer::api::planners::PlannerKind;
use rrtformer::api::problem::{ApiError, ErrorCode};
use rrtformer::api::request::PlanRequest;
use rrtformer::engine::{execute, PlanContext};
use rrtformer::map::{AnyGrid, MapLimits, MapOptions};
use rrtformer::render;

use crate::cli::PlanArgs;
use crate::load_registry;

/// Runs the `plan` command.
///
/// # Errors
/// What keeps it from running (an unreadable request file, an unwritable
/// SVG); a failed plan is a problem body and exit status 1 instead.
pub fn run(args: PlanArgs) -> anyhow::Result<ExitCode> {
    let text = if args.request.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin())
    } else {
        std::fs::read_to_string(&args.request)
    }
    .map_err(|e| anyhow!("cannot read {}: {e}", args.request.display()))?;
    let req: PlanRequest = match serde_json::from_str(&text) {
        Ok(r) => r,
        Err(e) => {
            return Ok(problem(&ApiError::new(
                ErrorCode::InvalidRequest,
                e.to_string(),
            )))
        }
    };
    // Loading the models takes a while: skip it for a planner that needs none.
    let needs_models = req
        .planner_name()
        .is_none_or(|name| PlannerKind::from_name(name).is_ok_and(|k| k.learned()));
    // A model that cannot load is reported only when the plan gets to it:
    // a malformed map, start or goal is still a 422 with its own reason.
    let (models, load_error) = match needs_models.then(|| load_registry(&args.models, 1)) {
        None => (None, None),
        Some(Ok(m)) => (m, None),
        Some(Err(e)) => (None, Some(e)),
    };
    let ctx = PlanContext {
        keep_tree: args.svg.is_some(),
        models,
        ..PlanContext::default()
    };
    let run = match execute(&req, &ctx) {
        Ok(r) => r,
        Err(e) => match load_error {
            Some(load) if e.code == ErrorCode::ModelUnavailable => {
                let detail = format!("{load} (or pass --models \"\" and name another planner)");
                return Ok(problem(&ApiError::new(ErrorCode::ModelUnavailable, detail)));
            }
            _ => return Ok(problem(&e)),
        },
    };
    let out = if args.pretty {
        serde_json::to_string_pretty(&run.response)
    } else {
        serde_json::to_string(&run.response)
    }
    .map_err(|e| anyhow!("cannot serialise the response: {e}"))?;
    println!("{out}");
    if let Some(path) = args.svg {
        let dim = run.grid.dimension();
        let unknown = unknown_cells(&req);
        let doc = render::svg(&render::Drawing {
            grid: &run.grid,
            tree_edges: &run.tree_edges,
            path: &run.response.path,
            start: &req.start.coords(dim),
            goal: &req.goal.coords(dim),
            unknown: unknown.as_deref(),
        });
        std::fs::write(&path, doc).map_err(|e| anyhow!("cannot write {}: {e}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The cells of a 2D map that were sent as unknown, for drawing: blocked
/// when unknown cells are obstacles and free when they are not (both
/// before inflation). `None` when unknown cells are free anyway, and for
/// 3D and stored maps.
fn unknown_cells(req: &PlanRequest) -> Option<Vec<bool>> {
    let opts = req.params.map_options().ok()?;
    if opts.allow_unknown {
        return None;
    }
    let strict = MapOptions {
        robot_radius: 0.0,
        inflation: None,
        ..opts
    };
    let lenient = MapOptions {
        allow_unknown: true,
        ..strict
    };
    let limits = MapLimits::default();
    let (strict, lenient) = (
        req.map.to_grid(&strict, &limits).ok()?,
        req.map.to_grid(&lenient, &limits).ok()?,
    );
    match (strict, lenient) {
        (AnyGrid::D2(a), AnyGrid::D2(b)) => Some(
            a.blocked_cells()
                .iter()
                .zip(b.blocked_cells())
                .map(|(&x, &y)| x && !y)
                .collect(),
        ),
        _ => None,
    }
}

/// Prints `err` as its problem+json body; the exit status of a plan problem.
fn problem(err: &ApiError) -> ExitCode {
    let body = serde_json::to_string_pretty(&err.to_problem()).unwrap_or_else(|_| err.to_string());
    eprintln!("{body}");
    ExitCode::from(1)
}
