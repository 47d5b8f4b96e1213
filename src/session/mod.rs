//! Planning sessions: a map, a robot and a goal that change over time, and
//! the plan kept valid for them (dynamic re-planning).
//!
//! A [`Session`] holds the map as it was before inflation (so a patch can be
//! applied cell by cell under the same value rules and re-inflated by the
//! same robot radius), the inflated grid the planner uses, the robot's
//! position, the goal, the latest plan and the tree that produced it.
//! [`Session::apply`] takes a batch of [`Update`]s atomically — all are
//! validated and applied on a copy, so a rejected batch changes nothing —
//! and then:
//!
//! - the goal changed → re-plan (`goal_changed`);
//! - the map changed and the current path is no longer free on it (checked
//!   by the independent validator) → re-plan (`blocked`);
//! - the robot moved and is still on its path → the path is trimmed to
//!   start at the robot (checked again); this is not a re-plan;
//! - the robot left its path → re-plan from its position (`robot_moved`);
//! - otherwise the plan is kept.
//!
//! A re-plan repairs the previous tree rather than starting over: nodes and
//! edges inside the changed regions are re-checked and dropped when
//! blocked, the rest is kept, and the tree is re-rooted at the robot
//! ([`crate::planning::repair`]). It then grows with the session's planner
//! (the learned sampler re-encodes the changed map) until the first
//! solution, within `replan_time_ms`, so a blocked robot gets a new path
//! quickly. [`Session::improvement`] then continues from that tree for
//! another `replan_time_ms`, off the session lock, and
//! [`Session::finish_improvement`] installs a better path (`improved`) if
//! nothing changed meanwhile. When no path exists (or the robot or goal is
//! inside an obstacle) the plan is `no_path` and later updates try again.
//! Nothing here knows about HTTP.

mod obstacles;
mod update;

pub use obstacles::{NamedObstacle, ObstacleSet};
pub use update::{Update, UpdateLimits};

use serde::{Deserialize, Serialize};
use update::{apply_one, Changes, World};

use crate::api::map_spec::MapSpec;
use crate::api::planners::PlannerKind;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::{PlanParams, PlanRequest};
use crate::api::response::{PlanResponse, PlanStatus, ResponseStats};
use crate::engine::{plan, plan_response, planner_for, EngineError, PlanContext, PlanJob};
use crate::map::inflate::inflate;
use crate::map::{AnyGrid, Grid, MapOptions};
use crate::planning::{repair, thin, Bounds, Changed, GridChecker, MotionValidator, Point, Tree};
use crate::validate::validate_path;

/// Default budget of one re-plan (and of one improvement), ms.
pub const DEFAULT_REPLAN_TIME_MS: f64 = 50.0;

/// Changed regions remembered for the next tree repair; beyond this many
/// the repair re-checks the whole tree.
const MAX_STALE_REGIONS: usize = 64;

/// Nodes a session keeps of a run's tree ([`thin`]: the informed core
/// around the best paths). An anytime run grows trees of tens of thousands
/// of nodes on a 100 × 100 map, and repairing all of them would cost more
/// than planning again; a few thousand keep the alternatives around the
/// path at a repair cost well under a millisecond.
pub const MAX_SESSION_TREE_NODES: usize = 1024;

/// Why a plan changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// The map changed under the current path.
    Blocked,
    /// The robot reported a position off its path.
    RobotMoved,
    /// The goal changed.
    GoalChanged,
    /// A cheaper path on the same map, found after a re-plan (pushed when
    /// found, and again, trimmed to the robot, with the next robot update).
    Improved,
}

/// What [`Session::apply`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Applied {
    /// The map version after the batch.
    pub map_version: u64,
    /// `Some` when the plan was recomputed (or, `improved`, an improvement
    /// found since the last update now starts at the robot): the new plan
    /// must be pushed to clients.
    pub reason: Option<ReplanReason>,
    /// Whether the plan changed at all (a re-plan, or the path trimmed to
    /// the robot's new position).
    pub plan_changed: bool,
}

/// The per-dimension part of a session.
#[derive(Debug, Clone)]
struct Dim<const D: usize> {
    world: World<D>,
    /// The last run's tree (rooted where the robot was then). Valid on the
    /// current map except inside `stale`.
    tree: Option<Tree<D>>,
    /// Where the map changed since `tree` was built.
    stale: Changed<D>,
}

#[derive(Debug, Clone)]
enum AnyDim {
    D2(Dim<2>),
    D3(Dim<3>),
}

/// Planner settings every run of a session shares.
#[derive(Debug, Clone)]
struct Settings {
    options: MapOptions,
    planner: Option<String>,
    params: PlanParams,
    replan_time_ms: f64,
    /// The resolved steering step (the map's resolution never changes):
    /// how far off its path a robot may be for a trim, and the radius of
    /// the new root's edges in a repair (3 steps).
    step_size: f64,
}

/// A planning session (see the module docs).
#[derive(Debug, Clone)]
pub struct Session {
    dim: AnyDim,
    settings: Settings,
    map_version: u64,
    /// Bumped by every change an improvement started earlier must not
    /// overwrite: a map or goal change, a re-plan.
    epoch: u64,
    plan: PlanResponse,
    updates_applied: u64,
    replans: u64,
    improvements: u64,
    /// An improvement was installed and pushed while a client may already
    /// have sent a newer robot position: the next trim is pushed too, so
    /// that the plan clients follow is the one this session checks.
    rebase_pending: bool,
}

/// A `no_path` response for a session whose robot or goal is blocked.
fn no_path(planner: PlannerKind, seed: u64) -> PlanResponse {
    PlanResponse {
        status: PlanStatus::NoPath,
        path: Vec::new(),
        cost: None,
        planner: planner.name().to_string(),
        seed,
        model: None,
        stats: ResponseStats {
            time_to_first_solution_ms: None,
            iterations_to_first_solution: None,
            nodes_at_first_solution: None,
            initial_cost: None,
            final_cost: None,
            smoothed_cost: None,
            planning_time_ms: 0.0,
            iterations: 0,
            nodes: 0,
            collision_checks: 0,
            cost_history: Vec::new(),
            stop_reason: "start_or_goal_blocked".into(),
            learned_samples: None,
            uniform_samples: None,
            inference_calls: None,
            inference_time_ms: None,
            encoder_time_ms: None,
            encoder_cache_hit: None,
            engaged_at_iteration: None,
            reused_nodes: None,
        },
    }
}

fn point<const D: usize>(v: &[f64]) -> Point<D> {
    let mut p = Point::<D>::zeros();
    for (a, x) in v.iter().take(D).enumerate() {
        p[a] = *x;
    }
    p
}

fn array<const D: usize>(v: &[f64]) -> [f64; D] {
    point::<D>(v).into()
}

/// Plans from `start` to the goal on `world` with planner `kind`, growing
/// `warm`, and keeps the informed core of the resulting tree.
fn plan_and_keep<const D: usize>(
    world: &World<D>,
    start: &[f64],
    kind: PlannerKind,
    params: &PlanParams,
    limits: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<(PlanResponse, Tree<D>), EngineError> {
    let job = PlanJob::from_request_parts(&world.grid, start, &world.goal, kind, params, limits)?;
    let run = plan(&job, limits, warm)?;
    let response = plan_response(&run);
    let tree = thin(run.tree, point::<D>(&world.goal), MAX_SESSION_TREE_NODES);
    Ok((response, tree))
}

/// Runs the session's planner from `start` on `world`, growing `warm`.
/// A blocked start or goal is a `no_path` plan (and no tree), not an error.
fn run_planner<const D: usize>(
    world: &World<D>,
    start: &[f64],
    settings: &Settings,
    params: &PlanParams,
    limits: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<(PlanResponse, Option<Tree<D>>), ApiError> {
    let kind = planner_for(settings.planner.as_deref(), params, D, limits)?;
    match plan_and_keep(world, start, kind, params, limits, warm) {
        Ok((plan, tree)) => Ok((plan, Some(tree))),
        // The world moved onto the robot or the goal: no path for now.
        Err(EngineError::Blocked { .. }) => Ok((no_path(kind, params.seed.unwrap_or(0)), None)),
        Err(e) => Err(e.into()),
    }
}

/// A re-plan on `world` from the robot: repair `tree` (stale inside
/// `stale`), then grow it until the first solution within
/// `replan_time_ms`. Returns the plan and the new tree (`None` when the
/// robot or goal is blocked).
fn replan<const D: usize>(
    world: &World<D>,
    tree: Option<&Tree<D>>,
    stale: &Changed<D>,
    settings: &Settings,
    limits: &PlanContext,
) -> Result<(PlanResponse, Option<Tree<D>>), ApiError> {
    let params = PlanParams {
        max_time_ms: Some(settings.replan_time_ms),
        stop_on_first_solution: Some(true),
        ..settings.params.clone()
    };
    let robot = point::<D>(&world.robot);
    let checker = GridChecker::new(&world.grid);
    let warm = match tree {
        Some(old) if checker.is_state_valid(&robot) => {
            let radius = 3.0 * settings.step_size;
            Some(repair(old, robot, &checker, stale, radius).0)
        }
        _ => None,
    };
    run_planner(world, &world.robot, settings, &params, limits, warm)
}

/// The current plan cut to start at the robot, if the robot is within one
/// step of the path and the cut path passes the independent validator.
fn trim<const D: usize>(
    world: &World<D>,
    plan: &PlanResponse,
    settings: &Settings,
) -> Option<PlanResponse> {
    if plan.status != PlanStatus::Solved || plan.path.is_empty() {
        return None;
    }
    let path: Vec<Point<D>> = plan.path.iter().map(|p| point::<D>(p)).collect();
    let r = point::<D>(&world.robot);
    let (mut best, mut best_d) = (0usize, (path[0] - r).norm());
    for (i, w) in path.windows(2).enumerate() {
        let seg = w[1] - w[0];
        let len2 = seg.norm_squared();
        let t = if len2 > 0.0 {
            ((r - w[0]).dot(&seg) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (w[0] + seg * t - r).norm();
        if d < best_d - 1e-12 {
            (best, best_d) = (i, d);
        }
    }
    if best_d > settings.step_size {
        return None;
    }
    let mut out = vec![r];
    for p in &path[(best + 1).min(path.len())..] {
        if (p - out[out.len() - 1]).norm() > 1e-9 {
            out.push(*p);
        }
    }
    let arrays: Vec<[f64; D]> = out.iter().map(|p| (*p).into()).collect();
    let cost = crate::planning::path_length(&out);
    validate_path(
        &world.grid,
        r.into(),
        array::<D>(&world.goal),
        &arrays,
        cost,
    )
    .ok()?;
    Some(PlanResponse {
        path: arrays.iter().map(|p| p.to_vec()).collect(),
        cost: Some(cost),
        ..plan.clone()
    })
}

fn path_free<const D: usize>(grid: &Grid<D>, plan: &PlanResponse) -> bool {
    let Some(cost) = plan.cost else {
        return false;
    };
    let pts: Vec<[f64; D]> = plan.path.iter().map(|p| array::<D>(p)).collect();
    if plan.path.iter().any(|p| p.len() != D) {
        return false;
    }
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        return false;
    };
    validate_path(grid, *first, *last, &pts, cost).is_ok()
}

/// Grows each changed box by the robot radius and a cell (cells are marked
/// by their centres) and adds it to `stale`.
fn mark_stale<const D: usize>(stale: &mut Changed<D>, regions: &[Bounds<D>], margin: f64) {
    let grown = regions.iter().map(|b| {
        let mut g = *b;
        for a in 0..D {
            g.lo[a] -= margin;
            g.hi[a] += margin;
        }
        g
    });
    match stale {
        Changed::Everywhere => {}
        Changed::Nothing => *stale = Changed::Regions(grown.collect()),
        Changed::Regions(r) => r.extend(grown),
    }
    if matches!(stale, Changed::Regions(r) if r.len() > MAX_STALE_REGIONS) {
        *stale = Changed::Everywhere;
    }
}

/// What a batch does to the plan.
enum Decision {
    Keep,
    Trimmed(Box<PlanResponse>),
    Replan(ReplanReason),
}

/// The base grid of dimension `D` out of `grid` (the obstacle set keeps the
/// map's dimension, so the conversion always succeeds).
fn into_dim<const D: usize>(grid: AnyGrid) -> Option<Grid<D>> {
    let any: Box<dyn std::any::Any> = match grid {
        AnyGrid::D2(g) => Box::new(g),
        AnyGrid::D3(g) => Box::new(g),
    };
    any.downcast::<Grid<D>>().ok().map(|g| *g)
}

/// [`Session::apply`] for one dimension: stage the batch on a copy of the
/// world, decide, re-plan if needed, and commit only when all succeeded.
/// Returns whether the map changed, the re-plan reason and the new plan.
fn apply_dim<const D: usize>(
    dim: &mut Dim<D>,
    plan: &PlanResponse,
    settings: &Settings,
    updates: &[Update],
    update_limits: &UpdateLimits,
    limits: &PlanContext,
) -> Result<(bool, Option<ReplanReason>, Option<PlanResponse>), ApiError> {
    let mut world = dim.world.clone();
    let mut stale = dim.stale.clone();
    let mut changes = Changes::<D>::default();
    for (i, u) in updates.iter().enumerate() {
        apply_one(
            &mut world,
            i,
            u,
            &settings.options,
            update_limits,
            &mut changes,
        )?;
    }
    if changes.obstacles {
        if let Some(set) = &world.obstacles {
            let flat = MapOptions {
                robot_radius: 0.0,
                ..settings.options
            };
            let grid = set
                .rasterize(&flat, &limits.map)
                .map_err(|e| ApiError::new(ErrorCode::InvalidUpdate, format!("obstacles: {e}")))?;
            world.base = into_dim::<D>(grid).ok_or_else(|| {
                ApiError::new(ErrorCode::Internal, "the obstacle map changed dimension")
            })?;
        }
    }
    if changes.map() {
        world.grid = inflate(&world.base, settings.options.robot_radius);
        let margin = settings.options.robot_radius + world.base.resolution();
        mark_stale(&mut stale, &changes.regions, margin);
    }
    let decision = if changes.goal {
        Decision::Replan(ReplanReason::GoalChanged)
    } else if changes.map() && !path_free(&world.grid, plan) {
        Decision::Replan(ReplanReason::Blocked)
    } else if changes.robot {
        match trim(&world, plan, settings) {
            Some(p) => Decision::Trimmed(Box::new(p)),
            None => Decision::Replan(ReplanReason::RobotMoved),
        }
    } else {
        Decision::Keep
    };
    let (reason, new_plan, tree) = match decision {
        Decision::Keep => (None, None, None),
        Decision::Trimmed(p) => (None, Some(*p), None),
        Decision::Replan(r) => {
            let (p, t) = replan(&world, dim.tree.as_ref(), &stale, settings, limits)?;
            (Some(r), Some(p), t)
        }
    };
    // Everything succeeded: commit.
    dim.world = world;
    dim.stale = stale;
    if let Some(t) = tree {
        dim.tree = Some(t);
        dim.stale = Changed::Nothing;
    }
    Ok((changes.map(), reason, new_plan))
}

impl Session {
    /// Opens a session for `req` and plans once (with `req.params`'
    /// `max_time_ms`). `replan_time_ms` is the budget of every later
    /// re-plan.
    ///
    /// # Errors
    /// Every error `POST /v1/plan` gives for the same body.
    pub fn open(
        req: &PlanRequest,
        replan_time_ms: Option<f64>,
        limits: &PlanContext,
    ) -> Result<Self, ApiError> {
        let replan_time_ms = replan_time_ms.unwrap_or(DEFAULT_REPLAN_TIME_MS);
        if !(replan_time_ms.is_finite() && replan_time_ms > 0.0) {
            return Err(ApiError::new(
                ErrorCode::InvalidParameter,
                format!("replan_time_ms must be a positive finite number, got {replan_time_ms}"),
            ));
        }
        if let Some(name) = req.planner.as_deref() {
            PlannerKind::from_name(name)?;
        }
        let options = req.params.map_options()?;
        let flat = MapOptions {
            robot_radius: 0.0,
            ..options
        };
        let obstacles = match &req.map {
            MapSpec::Obstacles(o) => Some(ObstacleSet::from_spec(o)),
            _ => None,
        };
        let base = req.map.to_grid(&flat, &limits.map)?;
        let resolution = match &base {
            AnyGrid::D2(g) => g.resolution(),
            AnyGrid::D3(g) => g.resolution(),
        };
        let settings = Settings {
            options,
            planner: req.planner.clone(),
            params: req.params.clone(),
            replan_time_ms,
            // A bad step is refused by the first plan below.
            step_size: req
                .params
                .resolve(resolution, None)
                .map_or(4.0 * resolution, |r| r.step_size),
        };
        fn first<const D: usize>(
            base: Grid<D>,
            obstacles: Option<ObstacleSet>,
            req: &PlanRequest,
            settings: &Settings,
            limits: &PlanContext,
        ) -> Result<(Dim<D>, PlanResponse), ApiError> {
            let world = World {
                grid: inflate(&base, settings.options.robot_radius),
                base,
                obstacles,
                robot: req.start.clone(),
                goal: req.goal.clone(),
            };
            let kind = planner_for(settings.planner.as_deref(), &req.params, D, limits)?;
            let (plan, tree) = plan_and_keep(&world, &req.start, kind, &req.params, limits, None)
                .map_err(ApiError::from)?;
            let tree = Some(tree);
            Ok((
                Dim {
                    world,
                    tree,
                    stale: Changed::Nothing,
                },
                plan,
            ))
        }
        // The first plan: errors (start occupied, ...) reject the session,
        // as `POST /v1/plan` answers them.
        let (dim, plan) = match base {
            AnyGrid::D2(g) => {
                let (d, p) = first(g, obstacles, req, &settings, limits)?;
                (AnyDim::D2(d), p)
            }
            AnyGrid::D3(g) => {
                let (d, p) = first(g, obstacles, req, &settings, limits)?;
                (AnyDim::D3(d), p)
            }
        };
        Ok(Self {
            dim,
            settings,
            map_version: 0,
            epoch: 0,
            plan,
            updates_applied: 0,
            replans: 0,
            improvements: 0,
            rebase_pending: false,
        })
    }

    /// The latest plan.
    pub fn plan(&self) -> &PlanResponse {
        &self.plan
    }

    /// The current map version (0 at creation, +1 per applied batch that
    /// changed the map).
    pub fn map_version(&self) -> u64 {
        self.map_version
    }

    /// The robot's last known position.
    pub fn robot(&self) -> &[f64] {
        match &self.dim {
            AnyDim::D2(d) => &d.world.robot,
            AnyDim::D3(d) => &d.world.robot,
        }
    }

    /// The current goal.
    pub fn goal(&self) -> &[f64] {
        match &self.dim {
            AnyDim::D2(d) => &d.world.goal,
            AnyDim::D3(d) => &d.world.goal,
        }
    }

    /// Updates applied so far.
    pub fn updates_applied(&self) -> u64 {
        self.updates_applied
    }

    /// Re-plans so far (the initial plan and improvements not counted).
    pub fn replans(&self) -> u64 {
        self.replans
    }

    /// Improvements installed so far.
    pub fn improvements(&self) -> u64 {
        self.improvements
    }

    /// The current (inflated) map, for checking a plan independently.
    pub fn grid(&self) -> AnyGrid {
        match &self.dim {
            AnyDim::D2(d) => AnyGrid::D2(d.world.grid.clone()),
            AnyDim::D3(d) => AnyGrid::D3(d.world.grid.clone()),
        }
    }

    /// Applies `updates` in order, atomically, then keeps, trims or
    /// re-plans (see the module docs).
    ///
    /// # Errors
    /// `INVALID_UPDATE` naming the index of the first bad update (nothing is
    /// applied); planner errors other than a blocked robot or goal (those
    /// become a `no_path` plan; nothing is applied either).
    pub fn apply(
        &mut self,
        updates: &[Update],
        update_limits: &UpdateLimits,
        limits: &PlanContext,
    ) -> Result<Applied, ApiError> {
        if updates.len() > update_limits.max_batch {
            return Err(ApiError::new(
                ErrorCode::InvalidUpdate,
                format!(
                    "a batch may hold at most {} updates, got {}",
                    update_limits.max_batch,
                    updates.len()
                ),
            ));
        }
        let (map_changed, reason, plan) = match &mut self.dim {
            AnyDim::D2(d) => apply_dim(
                d,
                &self.plan,
                &self.settings,
                updates,
                update_limits,
                limits,
            )?,
            AnyDim::D3(d) => apply_dim(
                d,
                &self.plan,
                &self.settings,
                updates,
                update_limits,
                limits,
            )?,
        };
        let plan_changed = plan.is_some();
        if let Some(p) = plan {
            self.plan = p;
        }
        if map_changed {
            self.map_version += 1;
        }
        if map_changed || reason.is_some() {
            self.epoch += 1;
        }
        let reason = match reason {
            Some(r) => {
                self.replans += 1;
                self.rebase_pending = false;
                Some(r)
            }
            // The improved plan, now starting where the robot reported
            // itself: pushed like a re-plan (see `rebase_pending`).
            None if plan_changed && self.rebase_pending => {
                self.rebase_pending = false;
                Some(ReplanReason::Improved)
            }
            None => None,
        };
        self.updates_applied += updates.len() as u64;
        Ok(Applied {
            map_version: self.map_version,
            reason,
            plan_changed,
        })
    }

    /// A job that tries to improve the current plan from its tree, or
    /// `None` when there is nothing to improve (no path, no tree, or a tree
    /// that a map change has made stale).
    pub fn improvement(&self) -> Option<Improvement> {
        if self.plan.status != PlanStatus::Solved {
            return None;
        }
        let job = match &self.dim {
            AnyDim::D2(d) => AnyJob::D2(Job::of(d)?),
            AnyDim::D3(d) => AnyJob::D3(Job::of(d)?),
        };
        Some(Improvement {
            epoch: self.epoch,
            settings: self.settings.clone(),
            job,
        })
    }

    /// Installs an improvement's result if the session has not changed
    /// since [`Session::improvement`] (robot moves along the path aside)
    /// and the path, trimmed to the robot, is cheaper. Returns whether it
    /// did (the plan's `reason` is then `improved`).
    pub fn finish_improvement(&mut self, done: Improved) -> bool {
        if done.epoch != self.epoch {
            return false;
        }
        let current = self.plan.cost.unwrap_or(f64::INFINITY);
        let installed = match (&mut self.dim, done.result) {
            (AnyDim::D2(d), AnyResult::D2(plan, tree)) => {
                install(d, &plan, tree, current, &self.settings)
            }
            (AnyDim::D3(d), AnyResult::D3(plan, tree)) => {
                install(d, &plan, tree, current, &self.settings)
            }
            _ => None,
        };
        match installed {
            Some(plan) => {
                self.plan = plan;
                self.improvements += 1;
                self.rebase_pending = true;
                true
            }
            None => false,
        }
    }
}

fn install<const D: usize>(
    d: &mut Dim<D>,
    plan: &PlanResponse,
    tree: Tree<D>,
    current: f64,
    settings: &Settings,
) -> Option<PlanResponse> {
    let trimmed = trim(&d.world, plan, settings)?;
    let cost = trimmed.cost?;
    if cost < current - 1e-9 * current.max(1.0) {
        d.tree = Some(tree);
        Some(trimmed)
    } else {
        None
    }
}

/// What an improvement works on: a copy of the map, the goal and the tree
/// (rooted where the robot was at the last re-plan).
#[derive(Debug, Clone)]
struct Job<const D: usize> {
    world: World<D>,
    tree: Tree<D>,
}

impl<const D: usize> Job<D> {
    fn of(d: &Dim<D>) -> Option<Self> {
        if d.stale != Changed::Nothing {
            return None;
        }
        let tree = d.tree.clone()?;
        let mut world = d.world.clone();
        world.robot = tree.pos(0).iter().copied().collect();
        Some(Self { world, tree })
    }

    fn run(self, settings: &Settings, limits: &PlanContext) -> Option<(PlanResponse, Tree<D>)> {
        let params = PlanParams {
            max_time_ms: Some(settings.replan_time_ms),
            stop_on_first_solution: Some(false),
            ..settings.params.clone()
        };
        let start = self.world.robot.clone();
        let (plan, tree) = run_planner(
            &self.world,
            &start,
            settings,
            &params,
            limits,
            Some(self.tree),
        )
        .ok()?;
        Some((plan, tree?))
    }
}

#[derive(Debug, Clone)]
enum AnyJob {
    D2(Job<2>),
    D3(Job<3>),
}

/// A pending improvement (see [`Session::improvement`]).
#[derive(Debug, Clone)]
pub struct Improvement {
    epoch: u64,
    settings: Settings,
    job: AnyJob,
}

enum AnyResult {
    D2(PlanResponse, Tree<2>),
    D3(PlanResponse, Tree<3>),
}

/// A finished improvement, for [`Session::finish_improvement`].
pub struct Improved {
    epoch: u64,
    result: AnyResult,
}

impl Improvement {
    /// Grows the tree for `replan_time_ms` (anytime RRT*); `None` when the
    /// run failed or found nothing.
    pub fn run(self, limits: &PlanContext) -> Option<Improved> {
        let result = match self.job {
            AnyJob::D2(j) => j
                .run(&self.settings, limits)
                .map(|(p, t)| AnyResult::D2(p, t))?,
            AnyJob::D3(j) => j
                .run(&self.settings, limits)
                .map(|(p, t)| AnyResult::D3(p, t))?,
        };
        Some(Improved {
            epoch: self.epoch,
            result,
        })
    }
}

#[cfg(test)]
mod tests;
