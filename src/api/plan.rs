//! Executing a plan request: parse the map, validate start/goal/params,
//! run the planner, smooth, and check the path with the independent
//! validator before anything is returned.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::SeedableRng;

use super::planners::PlannerKind;
use super::problem::{ApiError, ErrorCode};
use super::request::{PlanParams, PlanRequest, ResolvedParams};
use super::response::{ModelRef, PlanResponse, PlanStatus, ResponseStats};
use crate::learned::{
    Features, LearnedSampler, LearnedSamplerConfig, LearnedStats, MapFeatures, ModelRegistry,
};
use crate::map::{AnyGrid, Grid, MapLimits};
use crate::planning::{
    self, smoothing, Bounds, GoalBiased, GridChecker, InformedSampler, MotionValidator, Outcome,
    PlannerRng, Point, Problem, RrtStarConfig, Sampler, Termination, Tree, UniformSampler,
};
use crate::validate::validate_path;

/// Shortcut attempts when `smooth` is set.
const SMOOTHING_ROUNDS: usize = 200;

/// Tree size cap of every request (about 150 MB of tree and index): long
/// budgets on large maps stop with `max_nodes` instead of exhausting memory.
pub const MAX_TREE_NODES: usize = 1_000_000;

/// What the caller (CLI or service) imposes on every request.
#[derive(Debug, Clone, Default)]
pub struct ExecutionLimits {
    /// Map size limits.
    pub map: MapLimits,
    /// Upper bound on `max_time_ms`.
    pub max_time_ms_cap: Option<f64>,
    /// Raised to cancel the run early.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Keep the tree's edges in [`PlanRun::tree_edges`] (for drawing).
    pub keep_tree: bool,
    /// The learned models (`rrt_star_former`); `None` → that planner
    /// answers `MODEL_UNAVAILABLE` and the default planner is `rrt_star`.
    pub models: Option<Arc<ModelRegistry>>,
    /// Reuse encoder features of maps seen before (the service); benchmarks
    /// leave it off so every run pays for its encoder.
    pub cache_features: bool,
}

impl ExecutionLimits {
    /// Whether a learned model for `dim`-dimensional maps is loaded.
    pub fn learned_available(&self, dim: usize) -> bool {
        self.models
            .as_ref()
            .is_some_and(|m| m.for_dim(dim).is_some())
    }
}

/// What the learned sampler did in one run.
#[derive(Debug, Clone)]
pub struct LearnedReport {
    /// The model that ran.
    pub model: ModelRef,
    /// Its counters.
    pub stats: LearnedStats,
    /// Encoder time of this run (zero on a cache hit).
    pub encoder_time: Duration,
    /// Whether the features came from the cache.
    pub cache_hit: bool,
    /// Set-up before the first sample (map resampling, encoder or cache
    /// lookup); added to the outcome's times.
    pub setup_time: Duration,
}

/// A planner's outcome plus, for `rrt_star_former`, the learned report.
#[derive(Debug, Clone)]
pub struct Solution<const D: usize> {
    /// The planner's outcome (times include the learned set-up).
    pub outcome: Outcome<D>,
    /// `Some` for the learned planner.
    pub learned: Option<LearnedReport>,
}

/// A finished plan: the response plus what a drawing needs.
#[derive(Debug, Clone)]
pub struct PlanRun {
    /// The response body.
    pub response: PlanResponse,
    /// The parsed (inflated) map.
    pub grid: AnyGrid,
    /// Tree edges, world coordinates (only with `keep_tree`).
    pub tree_edges: Vec<(Vec<f64>, Vec<f64>)>,
}

/// Runs one plan request end to end.
///
/// # Errors
/// An [`ApiError`] with the stable code of the first problem found; a path
/// that fails independent validation becomes `INTERNAL` (never returned).
pub fn execute(req: &PlanRequest, limits: &ExecutionLimits) -> Result<PlanRun, ApiError> {
    // Reject an unknown name before the (possibly large) map is parsed.
    if let Some(name) = req.planner.as_deref() {
        PlannerKind::from_name(name)?;
    }
    let options = req.params.map_options()?;
    let grid = req.map.to_grid(&options, &limits.map)?;
    let kind = planner_for(
        req.planner.as_deref(),
        &req.params,
        grid.dimension(),
        limits,
    )?;
    match grid {
        AnyGrid::D2(g) => run_dim::<2>(req, kind, g, limits, AnyGrid::D2),
        AnyGrid::D3(g) => run_dim::<3>(req, kind, g, limits, AnyGrid::D3),
    }
}

/// The planner a request gets on a `dim`-dimensional map (see
/// [`PlannerKind::resolve`]), with its parameters checked against it.
///
/// # Errors
/// `UNKNOWN_PLANNER`; `INVALID_PARAMETER` for `uniform_ratio` on a planner
/// without a learned sampler.
pub fn planner_for(
    name: Option<&str>,
    params: &PlanParams,
    dim: usize,
    limits: &ExecutionLimits,
) -> Result<PlannerKind, ApiError> {
    let kind = PlannerKind::resolve(name, limits.learned_available(dim))?;
    if params.uniform_ratio.is_some() && !kind.learned() {
        return Err(ApiError::new(
            ErrorCode::InvalidParameter,
            format!(
                "uniform_ratio applies only to rrt_star_former, not {}",
                kind.name()
            ),
        ));
    }
    Ok(kind)
}

fn point_of<const D: usize>(name: &str, v: &[f64]) -> Result<[f64; D], ApiError> {
    if v.len() != D {
        return Err(ApiError::new(
            ErrorCode::InvalidRequest,
            format!("{name} has {} coordinates but the map is {D}D", v.len()),
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(ApiError::new(
            ErrorCode::InvalidParameter,
            format!("{name} coordinates must be finite"),
        ));
    }
    let mut p = [0.0; D];
    p.copy_from_slice(v);
    Ok(p)
}

/// Strictly inside the map (the border touches the outside, never free).
fn strictly_inside<const D: usize>(grid: &Grid<D>, p: [f64; D]) -> bool {
    let c = grid.world_to_cell(p);
    let size = grid.size();
    (0..D).all(|a| c[a] > 0.0 && c[a] < size[a] as f64)
}

fn run_dim<const D: usize>(
    req: &PlanRequest,
    kind: PlannerKind,
    grid: Grid<D>,
    limits: &ExecutionLimits,
    wrap: fn(Grid<D>) -> AnyGrid,
) -> Result<PlanRun, ApiError> {
    let GridPlan {
        response,
        tree_edges,
        ..
    } = plan_on_grid(
        &grid,
        &req.start,
        &req.goal,
        kind,
        &req.params,
        limits,
        None,
    )?;
    Ok(PlanRun {
        response,
        grid: wrap(grid),
        tree_edges,
    })
}

/// Tree edges, world coordinates, for drawing.
pub type TreeEdges = Vec<(Vec<f64>, Vec<f64>)>;

/// What [`plan_on_grid`] returns.
#[derive(Debug, Clone)]
pub struct GridPlan<const D: usize> {
    /// The response body.
    pub response: PlanResponse,
    /// Tree edges for drawing (only with `keep_tree`).
    pub tree_edges: TreeEdges,
    /// The final tree (sessions keep it for the next re-plan).
    pub tree: Tree<D>,
}

/// Plans from `start` to `goal` on an already built (inflated) grid with
/// planner `kind` and the request parameters `params`: the part of
/// [`execute`] after the map is parsed (planning sessions call it for every
/// re-plan, growing `warm`, the repaired tree of the previous run, when
/// given). The path is checked by the independent validator.
///
/// # Errors
/// As [`execute`], except map errors.
pub fn plan_on_grid<const D: usize>(
    grid: &Grid<D>,
    start: &[f64],
    goal: &[f64],
    kind: PlannerKind,
    plan_params: &PlanParams,
    limits: &ExecutionLimits,
    warm: Option<Tree<D>>,
) -> Result<GridPlan<D>, ApiError> {
    let start = point_of::<D>("start", start)?;
    let goal = point_of::<D>("goal", goal)?;
    let params = plan_params.resolve(grid.resolution(), limits.max_time_ms_cap)?;
    let checker = GridChecker::new(grid);
    if !strictly_inside(grid, start) {
        return Err(ApiError::new(
            ErrorCode::StartOutsideMap,
            format!(
                "start {start:?} is not inside the map bounds {:?}",
                grid.world_bounds()
            ),
        ));
    }
    if !strictly_inside(grid, goal) {
        return Err(ApiError::new(
            ErrorCode::GoalOutsideMap,
            format!(
                "goal {goal:?} is not inside the map bounds {:?}",
                grid.world_bounds()
            ),
        ));
    }
    let radius_note = if plan_params.robot_radius.unwrap_or(0.0) > 0.0 {
        " (after inflating obstacles by robot_radius)"
    } else {
        ""
    };
    if !checker.is_state_valid(&Point::<D>::from(start)) {
        return Err(ApiError::new(
            ErrorCode::StartOccupied,
            format!("start {start:?} touches an obstacle cell{radius_note}"),
        ));
    }
    if !checker.is_state_valid(&Point::<D>::from(goal)) {
        return Err(ApiError::new(
            ErrorCode::GoalOccupied,
            format!("goal {goal:?} touches an obstacle cell{radius_note}"),
        ));
    }

    let reused_nodes = warm.as_ref().map(|t| t.len() - 1);
    let Solution { outcome, learned } =
        solve(grid, &checker, kind, start, goal, &params, limits, warm)?;
    let mut rng = PlannerRng::seed_from_u64(params.seed ^ 0x5300_7700);
    let raw_cost = outcome.cost;
    let (path, smoothed_cost) = if params.smooth && outcome.solved() {
        let p = smoothing::shortcut(&outcome.path, &checker, &mut rng, SMOOTHING_ROUNDS);
        let c = planning::path_length(&p);
        (p, Some(c))
    } else {
        (outcome.path.clone(), None)
    };
    let path_arrays: Vec<[f64; D]> = path.iter().map(|p| (*p).into()).collect();
    let cost = if path.is_empty() {
        None
    } else {
        Some(planning::path_length(&path))
    };
    if let Some(c) = cost {
        validate_path(grid, start, goal, &path_arrays, c).map_err(|defect| {
            // A planner bug: never hand out an unchecked path.
            ApiError::new(
                ErrorCode::Internal,
                format!("planner produced an invalid path: {defect}"),
            )
        })?;
    }
    let stats = &outcome.stats;
    let response = PlanResponse {
        status: if cost.is_some() {
            PlanStatus::Solved
        } else {
            PlanStatus::NoPath
        },
        path: path_arrays.iter().map(|p| p.to_vec()).collect(),
        cost,
        planner: kind.name().to_string(),
        seed: params.seed,
        model: learned.as_ref().map(|l| l.model.clone()),
        stats: ResponseStats {
            time_to_first_solution_ms: stats.time_to_first_solution_ms,
            iterations_to_first_solution: stats.iterations_to_first_solution,
            nodes_at_first_solution: stats.nodes_at_first_solution,
            initial_cost: stats.initial_cost,
            final_cost: raw_cost,
            smoothed_cost,
            planning_time_ms: stats.planning_time_ms,
            iterations: stats.iterations,
            nodes: stats.nodes,
            collision_checks: stats.collision_checks,
            cost_history: stats.cost_history.clone(),
            stop_reason: serde_json::to_value(outcome.stop_reason)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            learned_samples: learned.as_ref().map(|l| l.stats.learned_samples),
            uniform_samples: learned.as_ref().map(|l| l.stats.uniform_samples),
            inference_calls: learned.as_ref().map(|l| l.stats.inference_calls),
            inference_time_ms: learned.as_ref().map(|l| ms(l.stats.inference_time)),
            encoder_time_ms: learned.as_ref().map(|l| ms(l.encoder_time)),
            encoder_cache_hit: learned.as_ref().map(|l| l.cache_hit),
            reused_nodes,
        },
    };
    let tree_edges = if limits.keep_tree {
        outcome
            .tree
            .edges()
            .map(|(a, b)| (a.iter().copied().collect(), b.iter().copied().collect()))
            .collect()
    } else {
        Vec::new()
    };
    Ok(GridPlan {
        response,
        tree_edges,
        tree: outcome.tree,
    })
}

/// Free-space measure of a grid, world units^D.
pub fn free_volume<const D: usize>(grid: &Grid<D>) -> f64 {
    (grid.cell_count() - grid.blocked_count()) as f64 * grid.resolution().powi(D as i32)
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Assembles and runs the planner `kind` (shared by the CLI, the service
/// and the benchmark runner).
///
/// For `rrt_star_former` the set-up (resampling the map to the model's
/// size, the encoder or a cache lookup) happens before the planner's clock
/// starts, so it is added to `planning_time_ms`, `time_to_first_solution_ms`
/// and the `cost_history` times: every reported time includes all inference.
///
/// # Errors
/// `MODEL_UNAVAILABLE` when `kind` is learned and no model for `D` is
/// loaded, or when the model fails to run (never a silent fall-back to
/// uniform sampling).
#[allow(clippy::too_many_arguments)] // one call site per caller, all named
pub fn solve<const D: usize>(
    grid: &Grid<D>,
    checker: &GridChecker<'_, D>,
    kind: PlannerKind,
    start: [f64; D],
    goal: [f64; D],
    params: &ResolvedParams,
    limits: &ExecutionLimits,
    warm: Option<Tree<D>>,
) -> Result<Solution<D>, ApiError> {
    let (lo, hi) = grid
        .free_world_bounds()
        .unwrap_or_else(|| grid.world_bounds());
    let problem = Problem {
        start: Point::<D>::from(start),
        goal: Point::<D>::from(goal),
        bounds: Bounds::new(lo, hi),
        free_volume: free_volume(grid),
    };
    let mut config = RrtStarConfig::new(params.step_size);
    config.goal_tolerance = params.goal_tolerance;
    config.prune = kind.informed();
    let mut termination = Termination::after(Duration::from_secs_f64(params.max_time_ms / 1e3))
        .with_max_iterations(params.max_iterations)
        .with_max_nodes(Some(MAX_TREE_NODES))
        .stop_on_first_solution(params.stop_on_first_solution);
    if let Some(flag) = &limits.cancel {
        termination = termination.with_cancel(flag.clone());
    }
    let mut rng = PlannerRng::seed_from_u64(params.seed);
    let tree = warm.unwrap_or_else(|| Tree::new(problem.start));
    let run = move |sampler: &mut dyn Sampler<D>, rng: &mut PlannerRng| {
        planning::plan_from(&problem, checker, sampler, &config, &termination, rng, tree)
    };
    if kind.learned() {
        return solve_learned(grid, params, limits, |s| run(s, &mut rng));
    }
    let goal_biased = GoalBiased {
        inner: UniformSampler,
        bias: params.goal_bias,
    };
    let mut sampler: Box<dyn Sampler<D>> = if kind.informed() {
        Box::new(InformedSampler::new(goal_biased))
    } else {
        Box::new(goal_biased)
    };
    Ok(Solution {
        outcome: run(sampler.as_mut(), &mut rng),
        learned: None,
    })
}

fn model_unavailable(detail: String) -> ApiError {
    ApiError::new(ErrorCode::ModelUnavailable, detail)
}

/// The learned branch of [`solve`]: features, sampler, run, accounting.
fn solve_learned<const D: usize>(
    grid: &Grid<D>,
    params: &ResolvedParams,
    limits: &ExecutionLimits,
    run: impl FnOnce(&mut dyn Sampler<D>) -> Outcome<D>,
) -> Result<Solution<D>, ApiError> {
    let t0 = Instant::now();
    let registry = limits.models.as_ref().ok_or_else(|| {
        model_unavailable(
            "rrt_star_former needs the learned models, and this process runs without them \
             (start the service with the bundled models/manifest.json, or name another planner)"
                .into(),
        )
    })?;
    let model = registry.for_dim(D).ok_or_else(|| {
        model_unavailable(format!(
            "no learned model for {D}D maps is loaded (from {}); name another planner",
            registry.manifest().display()
        ))
    })?;
    // α = 1 never draws a learned sample: skip the encoder too, so it
    // makes no inference calls at all.
    let features = if params.uniform_ratio >= 1.0 {
        MapFeatures {
            features: Arc::new(Features {
                shape: Vec::new(),
                data: Vec::new(),
            }),
            encoder_time: Duration::ZERO,
            cache_hit: false,
        }
    } else {
        registry
            .features(model, grid, limits.cache_features)
            .map_err(|e| model_unavailable(format!("encoder failed: {e}")))?
    };
    let learned = LearnedSampler::with_features(
        model.clone(),
        features.features.clone(),
        grid,
        LearnedSamplerConfig {
            uniform_ratio: params.uniform_ratio,
            ..LearnedSamplerConfig::default()
        },
    )
    .map_err(|e| model_unavailable(e.to_string()))?;
    let mut sampler = GoalBiased {
        inner: learned,
        bias: params.goal_bias,
    };
    let setup_time = t0.elapsed();
    let mut outcome = run(&mut sampler);
    let stats = sampler.inner.stats().clone();
    if let Some(e) = &stats.last_error {
        return Err(model_unavailable(format!("sampler inference failed: {e}")));
    }
    let setup_ms = ms(setup_time);
    let s = &mut outcome.stats;
    s.planning_time_ms += setup_ms;
    if let Some(t) = s.time_to_first_solution_ms.as_mut() {
        *t += setup_ms;
    }
    for h in &mut s.cost_history {
        h[0] += setup_ms;
    }
    let info = model.info();
    Ok(Solution {
        outcome,
        learned: Some(LearnedReport {
            model: ModelRef {
                name: info.name.clone(),
                sha256: info.sampler_sha256.chars().take(12).collect(),
                encoder_sha256: info.encoder_sha256.chars().take(12).collect(),
            },
            stats,
            encoder_time: features.encoder_time,
            cache_hit: features.cache_hit,
            setup_time,
        }),
    })
}
