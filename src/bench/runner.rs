//! Runs scenes × planners and collects [`ResultRow`]s.

use crate::bundle::Bundled;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde::Deserialize;

use std::sync::Arc;

use super::order::planner_order;
use super::{cost_at, LearnedRow, ResultRow};
use crate::api::planners::PlannerKind;
use crate::api::request::{
    ResolvedParams, DEFAULT_ENGAGE_AFTER, DEFAULT_INFERENCE_LAG, DEFAULT_UNIFORM_RATIO,
};
use crate::engine::{solve, PlanContext, PlanJob};
use crate::learned::ModelRegistry;
use crate::map::{ByDim, Grid, MapLimits, MapOptions};
use crate::on_dim;
use crate::scenes::{cost_reference, generate, reference, Family, Scene};
use crate::validate::validate_plan;

/// BENCHMARK.md settings shared by every planner.
pub const STEP_CELLS: f64 = 4.0;
/// Goal bias of every planner.
pub const GOAL_BIAS: f64 = 0.05;
/// The nav2 maps, in the order `nav2-real` indexes them (seed mod 3).
pub const NAV2_MAPS: [&str; 3] = ["depot", "tb3_sandbox", "warehouse"];

/// Planner names handled outside the RRT* family.
pub const GRID_PLANNERS: [&str; 2] = ["astar", "theta_star"];
/// OMPL peer planners (run by `bench/peers/run.sh`).
pub const OMPL_PLANNERS: [&str; 2] = ["ompl_rrt_star", "ompl_informed_rrt_star"];

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Scene family.
    pub family: Family,
    /// Number of scenes (seeds `first_seed ..`).
    pub scenes: u64,
    /// First seed (evaluation seeds are 0–499).
    pub first_seed: u64,
    /// Planner names: ours, `astar`, `theta_star`, `ompl_*`.
    pub planners: Vec<String>,
    /// Time budget per scene and planner.
    pub budget_ms: f64,
    /// Folder with the nav2 `*.yaml` maps.
    pub maps_dir: PathBuf,
    /// The OMPL peer runner script.
    pub peer_script: PathBuf,
    /// Output folder (scenes for the peer are written there).
    pub out_dir: PathBuf,
    /// Print progress to stderr.
    pub progress: bool,
    /// Learned models, needed by `rrt_star_former` planners.
    pub models: Option<Arc<ModelRegistry>>,
    /// Scenes planned in parallel (each scene's planners run one after the
    /// other on one thread, so per-scene ratios compare like with like).
    pub jobs: usize,
    /// Stop each run at its first solution (first-solution metrics only;
    /// final costs are then initial costs).
    pub stop_on_first_solution: bool,
    /// Weight of the cell costs in the objective of every run and of the
    /// cost-aware references (maps without costs ignore it).
    pub cost_weight: f64,
}

/// One of our planners as a benchmark column: `rrt_star`,
/// `rrt_star_former`, `rrt_star_former@A` for α = A, and for learned
/// planners an optional `#N` for `engage_after` = N and `~L` for
/// `inference_lag` = L (`rrt_star_former#0`, `rrt_star_former@0.3#1000`,
/// `rrt_star_former#0~0` for synchronous inference), a trailing `!`
/// for no draws down the cost-to-go guide (`rrt_star_former!`: the model
/// alone), `^` for no model calls (`rrt_star_former^`: the guide alone)
/// and `-` for no engaging on a stall.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSpec {
    /// The column name (the name as given).
    pub label: String,
    /// The planner.
    pub kind: PlannerKind,
    /// α (learned planners).
    pub uniform_ratio: f64,
    /// Iterations without a solution before the model engages (learned
    /// planners).
    pub engage_after: u64,
    /// Iterations between a prediction's request and its use (learned
    /// planners; 0 = synchronous).
    pub inference_lag: u64,
    /// Draws down the cost-to-go guide while a prediction is on its way
    /// (learned planners; a trailing `!` turns them off).
    pub guided_draws: bool,
    /// Engages early when the tree stalls near the goal (learned planners;
    /// a trailing `-` turns it off).
    pub engage_on_stall: bool,
    /// Runs the model (learned planners; a trailing `^` leaves the guide
    /// alone: no encoder, no sampler call, every learned draw down the
    /// cost-to-go guide).
    pub model_calls: bool,
}

impl PlannerSpec {
    /// Parses `name[@alpha][#engage_after][~inference_lag][!|^][-]`.
    ///
    /// # Errors
    /// [`BenchError::UnknownPlanner`] for an unknown name, or an `@α`,
    /// `#N`, `~L`, `!`, `^` or `-` on a planner that is not learned, both
    /// `!` and `^` (neither model nor guide), or α outside [0, 1].
    pub fn parse(label: &str) -> Result<Self, BenchError> {
        let bad = || BenchError::UnknownPlanner(label.to_string());
        let (rest, no_stall) = match label.strip_suffix('-') {
            Some(r) => (r, true),
            None => (label, false),
        };
        let (rest, guide_alone) = match rest.strip_suffix('^') {
            Some(r) => (r, true),
            None => (rest, false),
        };
        let (rest, unguided) = match rest.strip_suffix('!') {
            Some(r) => (r, true),
            None => (rest, false),
        };
        let (rest, lag) = match rest.split_once('~') {
            Some((r, n)) => (r, Some(n.parse::<u64>().map_err(|_| bad())?)),
            None => (rest, None),
        };
        let (rest, engage) = match rest.split_once('#') {
            Some((r, n)) => (r, Some(n.parse::<u64>().map_err(|_| bad())?)),
            None => (rest, None),
        };
        let (name, alpha) = match rest.split_once('@') {
            Some((n, a)) => (n, Some(a.parse::<f64>().map_err(|_| bad())?)),
            None => (rest, None),
        };
        let kind = PlannerKind::from_name(name).map_err(|_| bad())?;
        if alpha.is_some_and(|a| !kind.learned() || !(0.0..=1.0).contains(&a))
            || ((engage.is_some() || lag.is_some() || unguided || guide_alone || no_stall)
                && !kind.learned())
            || (unguided && guide_alone)
        {
            return Err(bad());
        }
        Ok(Self {
            label: label.to_string(),
            kind,
            uniform_ratio: alpha.unwrap_or(DEFAULT_UNIFORM_RATIO),
            engage_after: engage.unwrap_or(DEFAULT_ENGAGE_AFTER),
            inference_lag: lag.unwrap_or(DEFAULT_INFERENCE_LAG),
            guided_draws: !unguided,
            engage_on_stall: !no_stall,
            model_calls: !guide_alone,
        })
    }
}

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// An unknown planner name.
    #[error("unknown planner {0:?}")]
    UnknownPlanner(String),
    /// A scene could not be generated or loaded.
    #[error("scene: {0}")]
    Scene(String),
    /// Reading or writing files.
    #[error("io: {0}")]
    Io(#[from] std::io::Error),
    /// The OMPL peer failed.
    #[error("OMPL peer: {0}")]
    Peer(String),
    /// A learned planner could not run (no model, inference failure).
    #[error("learned planner: {0}")]
    Model(String),
    /// The output folder or a file in it could not be written.
    #[error("cannot write to {}: {source}", dir.display())]
    Write {
        /// The output folder.
        dir: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Whether any of `planners` is a learned one (the run then needs the
/// models; unknown names are left for [`run`] to report).
pub fn needs_models(planners: &[String]) -> bool {
    planners
        .iter()
        .any(|p| PlannerSpec::parse(p).is_ok_and(|s| s.kind.learned()))
}

type AnyScene = ByDim<Scene<2>, Scene<3>>;

/// Loads the nav2 maps as `map_server` reads them; the default folder
/// (`assets/maps/nav2`) is found from any working directory.
///
/// # Errors
/// [`BenchError::Scene`] when a map cannot be read.
pub fn load_nav2_maps(dir: &Path) -> Result<Vec<Grid<2>>, BenchError> {
    load_nav2_maps_with(dir, &MapOptions::default())
}

/// The options of the `nav2-costs` family's maps (see
/// [`Family::Nav2Costs`]).
pub fn nav2_cost_options() -> MapOptions {
    MapOptions {
        robot_radius: 0.1,
        inflation: Some(crate::map::InflationLayer {
            radius: 0.55,
            cost_scaling_factor: 3.0,
        }),
        ..MapOptions::default()
    }
}

fn load_nav2_maps_with(dir: &Path, opts: &MapOptions) -> Result<Vec<Grid<2>>, BenchError> {
    let dir = Bundled::Nav2Maps
        .resolve(dir)
        .map_err(|e| BenchError::Scene(e.to_string()))?;
    NAV2_MAPS
        .iter()
        .map(|name| {
            let path = dir.join(format!("{name}.yaml"));
            crate::map::image::load_map_server_yaml(&path, opts, &MapLimits::default())
                .map_err(|e| BenchError::Scene(format!("{}: {e}", path.display())))
        })
        .collect()
}

fn make_scenes(config: &BenchConfig) -> Result<Vec<AnyScene>, BenchError> {
    use crate::scenes::{
        gaps2d, gaps3d, large2d, maze2d, rooms2d, trap_goal2d, trap_start2d, warehouse2d,
    };
    let seeds = config.first_seed..config.first_seed + config.scenes;
    let d2 =
        |generate: fn(u64) -> Scene<2>| seeds.clone().map(|s| AnyScene::D2(generate(s))).collect();
    let d3 =
        |generate: fn(u64) -> Scene<3>| seeds.clone().map(|s| AnyScene::D3(generate(s))).collect();
    Ok(match config.family {
        Family::Paper2d => d2(generate::paper2d),
        Family::Paper2dFixed => d2(generate::paper2d_fixed),
        Family::Paper3d => d3(generate::paper3d),
        Family::Gaps2d => d2(gaps2d),
        Family::TrapStart2d => d2(trap_start2d),
        Family::TrapGoal2d => d2(trap_goal2d),
        Family::Rooms2d => d2(rooms2d),
        Family::Warehouse2d => d2(warehouse2d),
        Family::Maze2d => d2(maze2d),
        Family::Large2d => d2(large2d),
        Family::Gaps3d => d3(gaps3d),
        Family::Nav2Real | Family::Nav2Costs => {
            let opts = match config.family {
                Family::Nav2Costs => nav2_cost_options(),
                _ => MapOptions::default(),
            };
            let maps = load_nav2_maps_with(&config.maps_dir, &opts)?;
            let mut out = Vec::new();
            for s in seeds {
                let mut scene = generate::nav2_real(&maps, s).ok_or_else(|| {
                    BenchError::Scene(format!("{} seed {s}: no start/goal pair", config.family))
                })?;
                scene.family = config.family;
                out.push(AnyScene::D2(scene));
            }
            out
        }
    })
}

/// Runs the benchmark and returns one row per scene × planner.
///
/// # Errors
/// [`BenchError`] for unknown planners, scene, model or peer failures.
pub fn run(config: &BenchConfig) -> Result<Vec<ResultRow>, BenchError> {
    let mut ours = Vec::new();
    let mut grid_planners = Vec::new();
    let mut ompl = Vec::new();
    for name in &config.planners {
        if OMPL_PLANNERS.contains(&name.as_str()) {
            ompl.push(name.clone());
        } else if GRID_PLANNERS.contains(&name.as_str()) {
            grid_planners.push(name.clone());
        } else {
            ours.push(PlannerSpec::parse(name)?);
        }
    }
    let scenes = make_scenes(config)?;
    if let Some(learned) = ours.iter().find(|p| p.kind.learned()) {
        let dim = scenes.first().map_or(2, AnyScene::dimension);
        if config
            .models
            .as_ref()
            .is_none_or(|m| m.for_dim(dim).is_none())
        {
            return Err(BenchError::Model(format!(
                "{} needs a {dim}D model; none is loaded (see --models)",
                learned.label
            )));
        }
    }
    let limits = PlanContext {
        models: config.models.clone(),
        ..PlanContext::default()
    };
    let started = Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let jobs = config.jobs.clamp(1, scenes.len().max(1));
    let worker = |w: usize| -> Result<Vec<(usize, Vec<ResultRow>)>, BenchError> {
        let mut out = Vec::new();
        for (i, scene) in scenes.iter().enumerate().skip(w).step_by(jobs) {
            let rows = on_dim!(scene, s => scene_rows(s, &ours, &grid_planners, config, &limits)?);
            out.push((i, rows));
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if config.progress && (n.is_multiple_of(10) || n == scenes.len()) {
                eprintln!(
                    "[bench] {n}/{} scenes, {:.0} s elapsed",
                    scenes.len(),
                    started.elapsed().as_secs_f64()
                );
            }
        }
        Ok(out)
    };
    let mut per_scene: Vec<(usize, Vec<ResultRow>)> = if jobs == 1 {
        worker(0)?
    } else {
        let results: Vec<_> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..jobs).map(|w| scope.spawn(move || worker(w))).collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(BenchError::Model("a worker panicked".into())))
                })
                .collect()
        });
        let mut all = Vec::new();
        for r in results {
            all.extend(r?);
        }
        all
    };
    per_scene.sort_by_key(|(i, _)| *i);
    let mut rows: Vec<ResultRow> = per_scene.into_iter().flat_map(|(_, r)| r).collect();
    if !ompl.is_empty() {
        rows.extend(run_ompl(config, &scenes, &ompl)?);
    }
    Ok(rows)
}

fn scene_rows<const D: usize>(
    scene: &Scene<D>,
    ours: &[PlannerSpec],
    grid_planners: &[String],
    config: &BenchConfig,
    limits: &PlanContext,
) -> Result<Vec<ResultRow>, BenchError> {
    let budget_ms = config.budget_ms;
    let grid = &scene.grid;
    let family = scene.family.to_string();
    let t0 = Instant::now();
    // On cost maps, `theta_star` is the cost-aware reference: A* on the
    // objective, then cost-aware shortcutting (`scenes::cost_reference`).
    let theta = if grid.has_costs() {
        cost_reference::astar_objective(grid, scene.start, scene.goal, config.cost_weight)
            .map(|(p, _)| cost_reference::smoothed(grid, &p, config.cost_weight))
    } else {
        reference::theta_star(grid, scene.start, scene.goal)
    };
    let theta_ms = t0.elapsed().as_secs_f64() * 1e3;
    let reference_cost = theta.as_ref().map(|t| t.1);
    let mut rows = Vec::new();
    let base = |planner: &str| ResultRow {
        family: family.clone(),
        seed: scene.seed,
        planner: planner.to_string(),
        success: false,
        time_to_first_solution_ms: None,
        iterations_to_first_solution: None,
        nodes_at_first_solution: None,
        initial_cost: None,
        cost_at_100ms: None,
        cost_at_500ms: None,
        final_cost: None,
        reference_cost,
        planning_time_ms: 0.0,
        iterations: None,
        nodes: None,
        collision_checks: None,
        valid: false,
        defect: None,
        cost_history: Vec::new(),
        learned: None,
    };
    let step = STEP_CELLS * grid.resolution();
    // Cold caches and the warm state a run leaves: spread over the
    // planners by an order that changes with the seed (`order`).
    let order = planner_order(ours.len(), scene.seed);
    let mut ours_rows: Vec<Option<ResultRow>> = vec![None; ours.len()];
    for slot in order {
        let spec = &ours[slot];
        let params = ResolvedParams {
            step_size: step,
            goal_tolerance: step,
            goal_bias: GOAL_BIAS,
            max_time_ms: budget_ms,
            max_iterations: None,
            stop_on_first_solution: config.stop_on_first_solution,
            smooth: false,
            cost_weight: config.cost_weight,
            seed: scene.seed,
            uniform_ratio: spec.uniform_ratio,
            engage_after: spec.engage_after,
            inference_lag: spec.inference_lag,
            guided_draws: spec.guided_draws,
            engage_on_stall: spec.engage_on_stall,
            model_calls: spec.model_calls,
        };
        let job = PlanJob::new(grid, scene.start, scene.goal, spec.kind, params, false)
            .map_err(|e| BenchError::Scene(format!("seed {}: {e}", scene.seed)))?;
        let solution = solve(&job, limits, None)
            .map_err(|e| BenchError::Model(format!("seed {}: {e}", scene.seed)))?;
        let out = solution.outcome;
        let mut row = base(&spec.label);
        row.learned = solution.learned.map(|l| LearnedRow {
            uniform_ratio: spec.uniform_ratio,
            learned_samples: l.stats.learned_samples,
            uniform_samples: l.stats.uniform_samples,
            guided_samples: l.stats.guided_samples,
            inference_calls: l.stats.inference_calls,
            inference_time_ms: l.stats.inference_time.as_secs_f64() * 1e3,
            inference_wait_ms: l.stats.inference_wait.as_secs_f64() * 1e3,
            stalls: l.stats.stalls,
            encoder_time_ms: l.encoder_time.as_secs_f64() * 1e3,
            setup_time_ms: l.setup_time.as_secs_f64() * 1e3,
            engage_after: spec.engage_after,
            engaged_at: l.engaged_at,
        });
        let s = &out.stats;
        row.time_to_first_solution_ms = s.time_to_first_solution_ms;
        row.iterations_to_first_solution = s.iterations_to_first_solution;
        row.nodes_at_first_solution = s.nodes_at_first_solution.map(|n| n as u64);
        row.initial_cost = s.initial_cost;
        row.cost_at_100ms = cost_at(&s.cost_history, 100.0);
        row.cost_at_500ms = cost_at(&s.cost_history, 500.0);
        row.planning_time_ms = s.planning_time_ms;
        row.iterations = Some(s.iterations);
        row.nodes = Some(s.nodes as u64);
        row.collision_checks = Some(s.collision_checks);
        row.cost_history = s.cost_history.clone();
        let path: Vec<[f64; D]> = out.path.iter().map(|p| (*p).into()).collect();
        finish_row(&mut row, grid, scene, &path, out.cost, config.cost_weight);
        ours_rows[slot] = Some(row);
    }
    rows.extend(ours_rows.into_iter().flatten());
    for name in grid_planners {
        let mut row = base(name);
        let (path, cost, ms) = if name == "theta_star" {
            match &theta {
                Some((p, c)) => (p.clone(), Some(*c), theta_ms),
                None => (Vec::new(), None, theta_ms),
            }
        } else {
            let t = Instant::now();
            let (path, cost) = if grid.has_costs() {
                cost_reference::astar_objective(grid, scene.start, scene.goal, config.cost_weight)
                    .map_or((Vec::new(), None), |(p, c)| (p, Some(c)))
            } else {
                astar_world(grid, scene.start, scene.goal)
            };
            (path, cost, t.elapsed().as_secs_f64() * 1e3)
        };
        row.planning_time_ms = ms;
        if cost.is_some() {
            row.time_to_first_solution_ms = Some(ms);
            row.initial_cost = cost;
            row.cost_at_100ms = cost.filter(|_| ms <= 100.0);
            row.cost_at_500ms = cost.filter(|_| ms <= 500.0);
            row.cost_history = vec![[ms, cost.unwrap_or_default()]];
        }
        finish_row(&mut row, grid, scene, &path, cost, config.cost_weight);
        rows.push(row);
    }
    Ok(rows)
}

/// Validates a row's path and fills `success`, `valid`, `final_cost`.
fn finish_row<const D: usize>(
    row: &mut ResultRow,
    grid: &Grid<D>,
    scene: &Scene<D>,
    path: &[[f64; D]],
    cost: Option<f64>,
    cost_weight: f64,
) {
    let Some(cost) = cost else {
        return;
    };
    match validate_plan(grid, scene.start, scene.goal, path, cost_weight, cost) {
        Ok(_) => {
            row.success = true;
            row.valid = true;
            row.final_cost = Some(cost);
        }
        Err(defect) => {
            row.defect = Some(defect.to_string());
        }
    }
}

/// 8/26-connected A* between the cells holding start and goal, as a world
/// path start → cell centres → goal.
fn astar_world<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
) -> (Vec<[f64; D]>, Option<f64>) {
    let cell = |p: [f64; D]| {
        let c = grid.world_to_cell(p);
        let mut out = [0usize; D];
        for a in 0..D {
            out[a] = c[a].max(0.0) as usize;
        }
        out
    };
    let Some((cells, _)) = reference::astar(grid, cell(start), cell(goal)) else {
        return (Vec::new(), None);
    };
    let mut path = vec![start];
    path.extend(cells.iter().map(|c| grid.cell_center(*c)));
    path.push(goal);
    let cost = path
        .windows(2)
        .map(|w| {
            (0..D)
                .map(|a| (w[1][a] - w[0][a]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    (path, Some(cost))
}

/// One scene line for the OMPL peer (`bench/peers/README.md`).
fn scene_json<const D: usize>(scene: &Scene<D>, budget_ms: f64) -> serde_json::Value {
    let g = &scene.grid;
    let blocked: String = g
        .blocked_cells()
        .iter()
        .map(|&b| if b { '1' } else { '0' })
        .collect();
    let step = STEP_CELLS * g.resolution();
    serde_json::json!({
        "family": scene.family.to_string(),
        "seed": scene.seed,
        "dim": D,
        "size": g.size().to_vec(),
        "resolution": g.resolution(),
        "origin": g.origin().to_vec(),
        "blocked": blocked,
        "start": scene.start.to_vec(),
        "goal": scene.goal.to_vec(),
        "step": step,
        "goal_tolerance": step,
        "goal_bias": GOAL_BIAS,
        "budget_ms": budget_ms,
        "rng_seed": scene.seed,
    })
}

#[derive(Deserialize)]
struct PeerLine {
    seed: u64,
    planner: String,
    time_to_first_solution_ms: Option<f64>,
    iterations_at_first_solution: Option<u64>,
    nodes_at_first_solution: Option<u64>,
    initial_cost: Option<f64>,
    final_cost: Option<f64>,
    planning_time_ms: f64,
    nodes: Option<u64>,
    iterations: Option<u64>,
    #[serde(default)]
    cost_history: Vec<[f64; 2]>,
    #[serde(default)]
    path: Vec<Vec<f64>>,
}

fn run_ompl(
    config: &BenchConfig,
    scenes: &[AnyScene],
    planners: &[String],
) -> Result<Vec<ResultRow>, BenchError> {
    std::fs::create_dir_all(&config.out_dir)?;
    let scenes_path = config.out_dir.join("scenes.jsonl");
    let results_path = config.out_dir.join("ompl_results.jsonl");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&scenes_path)?);
        for s in scenes {
            let line = on_dim!(s, s => scene_json(s, config.budget_ms));
            writeln!(f, "{line}")?;
        }
    }
    if config.progress {
        eprintln!("[bench] running the OMPL peer ({}) …", planners.join(","));
    }
    let status = Command::new("bash")
        .arg(&config.peer_script)
        .arg(&scenes_path)
        .arg(&results_path)
        .arg("--planners")
        .arg(planners.join(","))
        .arg("--budget-ms")
        .arg(format!("{}", config.budget_ms))
        .status()
        .map_err(|e| {
            BenchError::Peer(format!(
                "cannot start {}: {e}",
                config.peer_script.display()
            ))
        })?;
    if !status.success() {
        return Err(BenchError::Peer(format!(
            "{} exited with {status}",
            config.peer_script.display()
        )));
    }
    let text = std::fs::read_to_string(&results_path)?;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let peer: PeerLine = serde_json::from_str(line)
            .map_err(|e| BenchError::Peer(format!("bad result line: {e}")))?;
        let Some(idx) = peer.seed.checked_sub(config.first_seed).map(|i| i as usize) else {
            continue;
        };
        let Some(scene) = scenes.get(idx) else {
            continue;
        };
        rows.push(on_dim!(scene, s => peer_row(s, peer)));
    }
    Ok(rows)
}

fn peer_row<const D: usize>(scene: &Scene<D>, peer: PeerLine) -> ResultRow {
    let reference_cost = reference::theta_star(&scene.grid, scene.start, scene.goal).map(|t| t.1);
    let mut row = ResultRow {
        family: scene.family.to_string(),
        seed: scene.seed,
        planner: peer.planner,
        success: false,
        time_to_first_solution_ms: peer.time_to_first_solution_ms,
        iterations_to_first_solution: peer.iterations_at_first_solution,
        nodes_at_first_solution: peer.nodes_at_first_solution,
        initial_cost: peer.initial_cost,
        cost_at_100ms: cost_at(&peer.cost_history, 100.0),
        cost_at_500ms: cost_at(&peer.cost_history, 500.0),
        final_cost: None,
        reference_cost,
        planning_time_ms: peer.planning_time_ms,
        iterations: peer.iterations,
        nodes: peer.nodes,
        collision_checks: None,
        valid: false,
        defect: None,
        cost_history: peer.cost_history,
        learned: None,
    };
    let path: Vec<[f64; D]> = peer
        .path
        .iter()
        .filter(|p| p.len() == D)
        .map(|p| {
            let mut a = [0.0; D];
            a.copy_from_slice(p);
            a
        })
        .collect();
    if path.len() == peer.path.len() {
        // The OMPL peers plan for length on the blocked cells alone.
        finish_row(&mut row, &scene.grid, scene, &path, peer.final_cost, 0.0);
    } else {
        row.defect = Some("path has points of the wrong dimension".into());
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_specs_parse_each_suffix_alone_and_together() {
        let lag = PlannerSpec::parse("rrt_star_former~480").unwrap();
        assert_eq!(lag.kind, PlannerKind::RrtStarFormer);
        assert_eq!(lag.inference_lag, 480);
        assert_eq!(lag.engage_after, DEFAULT_ENGAGE_AFTER);
        let engage = PlannerSpec::parse("rrt_star_former#0").unwrap();
        assert_eq!(
            (engage.engage_after, engage.inference_lag),
            (0, DEFAULT_INFERENCE_LAG)
        );
        let all = PlannerSpec::parse("rrt_star_former@0.3#1000~0").unwrap();
        assert_eq!(all.uniform_ratio, 0.3);
        assert_eq!((all.engage_after, all.inference_lag), (1000, 0));
        assert_eq!(all.label, "rrt_star_former@0.3#1000~0");
        assert!(all.guided_draws);
        let unguided = PlannerSpec::parse("rrt_star_former#200!").unwrap();
        assert_eq!((unguided.engage_after, unguided.guided_draws), (200, false));
        assert!(unguided.engage_on_stall);
        let quiet = PlannerSpec::parse("rrt_star_former!-").unwrap();
        assert!(!quiet.guided_draws && !quiet.engage_on_stall);
        assert!(PlannerSpec::parse("rrt_star_former-").unwrap().guided_draws);
        let alone = PlannerSpec::parse("rrt_star_former#200^-").unwrap();
        assert!(!alone.model_calls && alone.guided_draws && !alone.engage_on_stall);
        assert_eq!(alone.engage_after, 200);
        assert!(PlannerSpec::parse("rrt_star_former").unwrap().model_calls);
        for bad in [
            "rrt_star-",
            "rrt_star!",
            "rrt_star^",
            "rrt_star_former!^",
            "rrt_star~5",
            "rrt_star#5",
            "rrt_star@0.5",
            "rrt_star_former@2",
            "rrt_star_former~x",
            "nope",
        ] {
            assert!(PlannerSpec::parse(bad).is_err(), "{bad}");
        }
    }
}
