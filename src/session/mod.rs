//! Planning sessions: a map, a robot and a goal that change over time, and
//! the plan kept valid for them (dynamic re-planning).
//!
//! A [`Session`] holds the map as it was before inflation (so a patch can be
//! applied cell by cell under the same value rules and re-inflated by the
//! same robot radius), the inflated grid the planner uses, the robot's
//! position, the goal, and the latest plan with the tree that produced it
//! ([`SessionPlan`]), all in domain types over the map's dimension `D`
//! ([`AnySession`] holds either). [`Session::apply`] takes a batch of
//! [`Update`]s atomically — all are validated and applied on a copy, so a
//! rejected batch changes nothing — and then:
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
//! ([`crate::planning::repair()`]). It then grows with the session's planner
//! (the learned sampler re-encodes the changed map) until the first
//! solution, within `replan_time_ms`, so a blocked robot gets a new path
//! quickly. [`Session::improvement`] then continues from that tree for
//! another `replan_time_ms`, off the session lock, and
//! [`Session::finish_improvement`] installs a better path (`improved`) if
//! nothing changed meanwhile. When no path exists (or the robot or goal is
//! inside an obstacle: [`PlanStop::StartOrGoalBlocked`]) the plan has no
//! path and later updates try again.
//!
//! Nothing here knows about HTTP or the response DTOs: the service converts
//! at its edge (`http::sessions`). Layout:
//! - `plan`: [`SessionPlan`], and the free-path and trim checks;
//! - `update`: one update applied to the world;
//! - `obstacles`: the named shapes of an `obstacles` session;
//! - `run`: planner runs (first plan, re-plan on a repaired tree);
//! - `improve`: the improvements after a re-plan;
//! - `error`: the typed [`SessionError`].

mod error;
mod improve;
mod obstacles;
mod plan;
mod run;
mod update;

pub use error::SessionError;
pub use improve::{AnyImproved, AnyImprovement, Improved, Improvement};
pub use obstacles::ObstacleSet;
pub use plan::{Blocked, PlanStop, SessionPlan};
pub use update::UpdateLimits;

use std::sync::Arc;

use plan::{path_cost_now, trim};
use run::{mark_stale, plan_kept, replan, Run};
use update::{apply_one, Changes, World};

use crate::api::map_spec::MapSpec;
use crate::api::planners::PlannerKind;
use crate::api::problem::ApiError;
use crate::api::request::{PlanParams, PlanRequest, DEFAULT_COST_WEIGHT};
use crate::api::session::Update;
use crate::engine::{
    planner_for, resolve_map, with_request_deadline, EngineError, PlanContext, PlanJob,
};
use crate::map::inflate::{prepare_within, reprepare_within};
use crate::map::{ByDim, Grid, MapError, MapOptions};
use crate::planning::Changed;
use crate::{map_dim, on_dim};

/// Default budget of one re-plan (and of one improvement), ms.
pub const DEFAULT_REPLAN_TIME_MS: f64 = 50.0;

/// Nodes a session keeps of a run's tree ([`crate::planning::thin`]: the
/// informed core around the best paths). An anytime run grows trees of tens
/// of thousands of nodes on a 100 × 100 map, and repairing all of them
/// would cost more than planning again; a few thousand keep the
/// alternatives around the path at a repair cost well under a millisecond.
pub const MAX_SESSION_TREE_NODES: usize = 1024;

/// Why a plan changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    /// The map's cell costs under the current path rose by more than
    /// [`COST_INCREASE_REPLAN`].
    CostIncreased,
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
    /// The resolved weight of the cell costs in the objective.
    cost_weight: f64,
}

/// A patch that raises the current path's cost by more than this fraction
/// re-plans it (reason [`ReplanReason::CostIncreased`]); a smaller rise
/// keeps the path at its new cost.
pub const COST_INCREASE_REPLAN: f64 = 0.1;

/// A planning session on a `D`-dimensional map (see the module docs).
#[derive(Debug, Clone)]
pub struct Session<const D: usize> {
    world: World<D>,
    plan: SessionPlan<D>,
    /// Where the map changed since the plan's tree was built.
    stale: Changed<D>,
    settings: Settings,
    map_version: u64,
    /// Bumped by every change an improvement started earlier must not
    /// overwrite: a map or goal change, a re-plan.
    epoch: u64,
    updates_applied: u64,
    replans: u64,
    improvements: u64,
    /// An improvement was installed and pushed while a client may already
    /// have sent a newer robot position: the next trim is pushed too, so
    /// that the plan clients follow is the one this session checks.
    rebase_pending: bool,
}

/// A session of either dimension: the dimension is the map's, known only
/// once the create request's map is decoded.
pub type AnySession = ByDim<Session<2>, Session<3>>;

/// What a batch does to the plan.
enum Change<const D: usize> {
    /// Still free, the robot where it was: kept.
    Keep,
    /// The robot moved along the path: cut to start there (path, cost).
    Trimmed(Vec<[f64; D]>, f64),
    /// Planned again, for this reason.
    Replanned(ReplanReason, Run<D>),
}

/// A request-side rejection (`INVALID_MAP`, `INVALID_PARAMETER`, ...).
fn rejected(e: impl Into<ApiError>) -> SessionError {
    SessionError::Engine(EngineError::Rejected(e.into()))
}

/// Fixed part of a session's memory beyond its maps: the tree (at most
/// [`MAX_SESSION_TREE_NODES`] nodes), the plan, the settings.
pub const SESSION_OVERHEAD_BYTES: u64 = 256 * 1024;

/// The memory a session on a map of `cells` cells holds: the map before
/// and after inflation (one byte per cell each) and
/// [`SESSION_OVERHEAD_BYTES`]. An update stages a copy of the world while
/// it runs, so a session being updated briefly holds twice its maps.
pub fn footprint_bytes(cells: u64) -> u64 {
    cells
        .saturating_mul(2)
        .saturating_add(SESSION_OVERHEAD_BYTES)
}

impl AnySession {
    /// [`footprint_bytes`] of this session's map.
    pub fn footprint_bytes(&self) -> u64 {
        let cells = on_dim!(self, s => s.world.grid.cell_count());
        footprint_bytes(cells as u64)
    }

    /// Opens a session for `req` and plans once (with `req.params`'
    /// `max_time_ms`). `replan_time_ms` is the budget of every later
    /// re-plan.
    ///
    /// # Errors
    /// [`SessionError::InvalidReplanTime`], and as
    /// [`SessionError::Engine`] every error `POST /v1/plan` gives for the
    /// same body.
    pub fn open(
        req: &PlanRequest,
        replan_time_ms: Option<f64>,
        ctx: &PlanContext,
    ) -> Result<Self, SessionError> {
        let replan_time_ms = replan_time_ms.unwrap_or(DEFAULT_REPLAN_TIME_MS);
        if !(replan_time_ms.is_finite() && replan_time_ms > 0.0) {
            return Err(SessionError::InvalidReplanTime(replan_time_ms));
        }
        if let Some(name) = req.planner_name() {
            PlannerKind::from_name(name).map_err(rejected)?;
        }
        let options = req.params.map_options().map_err(rejected)?;
        // The kept base map: un-inflated, without inflation-layer costs.
        let flat = MapOptions {
            robot_radius: 0.0,
            inflation: None,
            ..options
        };
        // The first plan's `max_time_ms` bounds building the map too.
        let ctx = &with_request_deadline(ctx, &req.params);
        // A stored map's grid is shared: the session edits its own copy.
        let (spec, base) = resolve_map(&req.map, &flat, ctx).map_err(rejected)?;
        let base = Arc::unwrap_or_clone(base);
        let settings = |resolution: f64| {
            // Bad parameters are refused by the first plan.
            let resolved = req.params.resolve(resolution, None).ok();
            Settings {
                options,
                planner: req.planner_name().map(str::to_string),
                params: req.params.clone(),
                replan_time_ms,
                step_size: resolved.map_or(4.0 * resolution, |r| r.step_size),
                cost_weight: resolved.map_or(DEFAULT_COST_WEIGHT, |r| r.cost_weight),
            }
        };
        // The first plan: errors (start occupied, ...) reject the session,
        // as `POST /v1/plan` answers them.
        Ok(map_dim!(base, g => {
            let settings = settings(g.resolution());
            Session::open_on(g, &spec, req, settings, ctx)?
        }))
    }

    /// [`Session::apply`].
    ///
    /// # Errors
    /// As [`Session::apply`].
    pub fn apply(
        &mut self,
        updates: &[Update],
        update_limits: &UpdateLimits,
        ctx: &PlanContext,
    ) -> Result<Applied, SessionError> {
        on_dim!(self, s => s.apply(updates, update_limits, ctx))
    }

    /// [`Session::map_version`].
    pub fn map_version(&self) -> u64 {
        on_dim!(self, s => s.map_version())
    }
}

impl<const D: usize> Session<D> {
    /// The session on the un-inflated map `base` (see
    /// [`AnySession::open`]).
    fn open_on(
        base: Grid<D>,
        spec: &MapSpec,
        req: &PlanRequest,
        settings: Settings,
        ctx: &PlanContext,
    ) -> Result<Self, SessionError> {
        let obstacles = match spec {
            MapSpec::Obstacles(o) => Some(ObstacleSet::from_spec(o).map_err(rejected)?),
            _ => None,
        };
        let grid =
            prepare_within(&base, &settings.options, &ctx.work_budget()).map_err(rejected)?;
        let kind =
            planner_for(settings.planner.as_deref(), &req.params, D, ctx).map_err(rejected)?;
        let (start, goal) = req.query().ends_in(D, spec.frame_id()).map_err(rejected)?;
        let job = PlanJob::from_request_parts(&grid, &start, &goal, kind, &req.params, ctx)?;
        let (robot, goal) = (job.start(), job.goal());
        let first = plan_kept(&job, ctx, None)?;
        Ok(Self {
            world: World {
                base,
                grid,
                obstacles,
                robot,
                goal,
            },
            plan: SessionPlan::new(first),
            stale: Changed::Nothing,
            settings,
            map_version: 0,
            epoch: 0,
            updates_applied: 0,
            replans: 0,
            improvements: 0,
            rebase_pending: false,
        })
    }

    /// The latest plan.
    pub fn plan(&self) -> &SessionPlan<D> {
        &self.plan
    }

    /// The current map version (0 at creation, +1 per applied batch that
    /// changed the map).
    pub fn map_version(&self) -> u64 {
        self.map_version
    }

    /// The robot's last known position.
    pub fn robot(&self) -> [f64; D] {
        self.world.robot
    }

    /// The current goal.
    pub fn goal(&self) -> [f64; D] {
        self.world.goal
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
    pub fn grid(&self) -> &Grid<D> {
        &self.world.grid
    }

    /// Applies `updates` in order, atomically, then keeps, trims or
    /// re-plans (see the module docs).
    ///
    /// # Errors
    /// [`SessionError::BatchTooLarge`]; [`SessionError::InvalidUpdate`]
    /// naming the index of the first bad update; planner errors other than
    /// a blocked robot or goal (that is a plan without a path). Nothing is
    /// applied on an error.
    pub fn apply(
        &mut self,
        updates: &[Update],
        update_limits: &UpdateLimits,
        ctx: &PlanContext,
    ) -> Result<Applied, SessionError> {
        if updates.len() > update_limits.max_batch {
            return Err(SessionError::BatchTooLarge {
                max: update_limits.max_batch,
                got: updates.len(),
            });
        }
        // Stage the batch on a copy of the world; commit only when all
        // succeeded.
        let settings = &self.settings;
        let mut world = self.world.clone();
        let mut stale = self.stale.clone();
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
                world.base = set
                    .rasterize(&ctx.map, &ctx.work_budget())
                    .map_err(|e| match e {
                        MapError::OutOfTime { .. } | MapError::Cancelled => {
                            SessionError::MapWork(e)
                        }
                        e => SessionError::Obstacles(e),
                    })?;
            }
        }
        if changes.map() {
            // Only around the edits: the cost of an update grows with what
            // it changed, not with the map (and stays within `ctx`'s
            // deadline and cancellation).
            reprepare_within(
                &world.base,
                &mut world.grid,
                &settings.options,
                &changes.boxes,
                &ctx.work_budget(),
            )
            .map_err(SessionError::MapWork)?;
            let margin = settings.options.robot_radius + world.base.resolution();
            mark_stale(&mut stale, &changes.regions, margin);
        }
        let replanned = |reason| -> Result<Change<D>, SessionError> {
            let run = replan(&world, self.plan.tree(), &stale, settings, ctx)?;
            Ok(Change::Replanned(reason, run))
        };
        let weight = settings.cost_weight;
        // The current path's cost on the new map: `None` when blocked.
        let now = match (changes.map(), self.plan.cost()) {
            (true, Some(_)) => Some(path_cost_now(&world.grid, &self.plan, weight)),
            _ => None,
        };
        let change = if changes.goal {
            replanned(ReplanReason::GoalChanged)?
        } else if changes.map() && now.flatten().is_none() {
            replanned(ReplanReason::Blocked)?
        } else if now
            .flatten()
            .zip(self.plan.cost())
            .is_some_and(|(now, before)| now > before * (1.0 + COST_INCREASE_REPLAN))
        {
            replanned(ReplanReason::CostIncreased)?
        } else if changes.robot {
            let step = settings.step_size;
            match trim(
                &world.grid,
                world.robot,
                world.goal,
                self.plan.path(),
                step,
                weight,
            ) {
                Some((path, cost)) => Change::Trimmed(path, cost),
                None => replanned(ReplanReason::RobotMoved)?,
            }
        } else if let Some(cost) = now.flatten().filter(|&c| Some(c) != self.plan.cost()) {
            // The same path, at its cost on the new map.
            Change::Trimmed(self.plan.path().to_vec(), cost)
        } else {
            Change::Keep
        };
        // Everything succeeded: commit.
        self.world = world;
        self.stale = stale;
        let (reason, plan_changed) = match change {
            Change::Keep => (None, false),
            Change::Trimmed(path, cost) => {
                self.plan.trim_to(path, cost);
                (None, true)
            }
            Change::Replanned(reason, Run::Planned(p)) => {
                self.plan = SessionPlan::new(*p);
                self.stale = Changed::Nothing;
                (Some(reason), true)
            }
            // The tree stays stale: the next re-plan repairs it.
            Change::Replanned(reason, Run::Blocked(b)) => {
                self.plan.block(b);
                (Some(reason), true)
            }
        };
        let map_changed = changes.map();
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
}

#[cfg(test)]
mod tests;
