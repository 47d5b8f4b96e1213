//! Improvements: after a re-plan stops at the first solution, anytime RRT*
//! continues from the session's tree for another `replan_time_ms`, off the
//! session lock ([`Improvement::run`]), and
//! [`Session::finish_improvement`] installs a cheaper path if nothing
//! changed meanwhile.

use super::plan::{trim, SessionPlan};
use super::run::{run_planner, Run};
use super::update::World;
use super::{AnySession, Session, Settings};
use crate::api::request::PlanParams;
use crate::engine::{Plan, PlanContext};
use crate::map::ByDim;
use crate::map_dim;
use crate::planning::{Changed, Tree};

/// A pending improvement (see [`Session::improvement`]): a copy of the
/// map, the goal and the tree (rooted where the robot was at the last
/// re-plan).
#[derive(Debug, Clone)]
pub struct Improvement<const D: usize> {
    epoch: u64,
    settings: Settings,
    world: World<D>,
    tree: Tree<D>,
}

/// A finished improvement, for [`Session::finish_improvement`].
#[derive(Debug)]
pub struct Improved<const D: usize> {
    epoch: u64,
    plan: Plan<D>,
}

impl<const D: usize> Improvement<D> {
    /// Grows the tree for `replan_time_ms` (anytime RRT*); `None` when the
    /// run failed or the robot or goal is blocked.
    pub fn run(self, ctx: &PlanContext) -> Option<Improved<D>> {
        let params = PlanParams {
            max_time_ms: Some(self.settings.replan_time_ms),
            stop_on_first_solution: Some(false),
            ..self.settings.params.clone()
        };
        let start = self.world.robot;
        let run = run_planner(
            &self.world,
            start,
            &self.settings,
            &params,
            ctx,
            Some(self.tree),
        );
        match run.ok()? {
            Run::Planned(plan) => Some(Improved {
                epoch: self.epoch,
                plan: *plan,
            }),
            Run::Blocked(_) => None,
        }
    }
}

impl<const D: usize> Session<D> {
    /// A job that tries to improve the current plan from its tree, or
    /// `None` when there is nothing to improve (no path, or a tree that a
    /// map change has made stale).
    pub fn improvement(&self) -> Option<Improvement<D>> {
        if !self.plan.solved() || self.stale != Changed::Nothing {
            return None;
        }
        let tree = self.plan.tree().clone();
        let mut world = self.world.clone();
        world.robot = tree.pos(0).into();
        Some(Improvement {
            epoch: self.epoch,
            settings: self.settings.clone(),
            world,
            tree,
        })
    }

    /// Installs an improvement's result if the session has not changed
    /// since [`Session::improvement`] (robot moves along the path aside)
    /// and the path, trimmed to the robot, is cheaper. Returns whether it
    /// did (the next robot update then pushes it with `improved`).
    pub fn finish_improvement(&mut self, done: Improved<D>) -> bool {
        if done.epoch != self.epoch {
            return false;
        }
        let current = self.plan.cost().unwrap_or(f64::INFINITY);
        let w = &self.world;
        let step = self.settings.step_size;
        let Some((path, cost)) = trim(
            &w.grid,
            w.robot,
            w.goal,
            &done.plan.path,
            step,
            self.settings.cost_weight,
        ) else {
            return false;
        };
        if cost >= current - 1e-9 * current.max(1.0) {
            return false;
        }
        let mut plan = SessionPlan::new(done.plan);
        plan.trim_to(path, cost);
        self.plan = plan;
        self.improvements += 1;
        self.rebase_pending = true;
        true
    }
}

/// An [`Improvement`] of either dimension.
pub type AnyImprovement = ByDim<Improvement<2>, Improvement<3>>;

/// An [`Improved`] of either dimension.
pub type AnyImproved = ByDim<Improved<2>, Improved<3>>;

impl AnyImprovement {
    /// [`Improvement::run`].
    pub fn run(self, ctx: &PlanContext) -> Option<AnyImproved> {
        Some(map_dim!(self, j => j.run(ctx)?))
    }
}

impl AnySession {
    /// [`Session::improvement`].
    pub fn improvement(&self) -> Option<AnyImprovement> {
        Some(map_dim!(self, s => s.improvement()?))
    }

    /// [`Session::finish_improvement`]; `false` for an improvement of the
    /// other dimension.
    pub fn finish_improvement(&mut self, done: AnyImproved) -> bool {
        match (self, done) {
            (ByDim::D2(s), ByDim::D2(d)) => s.finish_improvement(d),
            (ByDim::D3(s), ByDim::D3(d)) => s.finish_improvement(d),
            _ => false,
        }
    }
}
