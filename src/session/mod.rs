//! Planning sessions: a map, a robot and a goal that change over time, and
//! the plan kept valid for them (dynamic re-planning).
//!
//! A [`Session`] holds the map as it was before inflation (so a patch can be
//! applied cell by cell under the same value rules and re-inflated by the
//! same robot radius), the inflated grid the planner uses, the robot's
//! position, the goal and the latest plan. [`Session::apply`] takes a batch
//! of [`Update`]s atomically — all are validated and applied on a copy, so
//! a rejected batch changes nothing — and then decides whether to re-plan:
//!
//! - the goal changed → re-plan (`goal_changed`);
//! - the robot moved → re-plan from its position (`robot_moved`);
//! - the map changed and the current path is no longer free on it (checked
//!   by the independent validator) → re-plan (`blocked`);
//! - otherwise the plan is kept (`replanned: false`).
//!
//! Re-plans run from scratch with the session's planner within
//! `replan_time_ms`; reusing the previous tree is not implemented yet. When
//! no path exists (or the robot or goal is inside an obstacle) the plan is
//! `no_path` and later updates try again. Nothing here knows about HTTP.

use serde::{Deserialize, Serialize};

use crate::api::plan::{plan_on_grid, planner_for, ExecutionLimits};
use crate::api::planners::PlannerKind;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::{PlanParams, PlanRequest};
use crate::api::response::{PlanResponse, PlanStatus, ResponseStats};
use crate::map::inflate::inflate;
use crate::map::values::value_is_blocked;
use crate::map::{AnyGrid, Grid, MapOptions};
use crate::validate::validate_path;

/// Default budget of one re-plan, ms.
pub const DEFAULT_REPLAN_TIME_MS: f64 = 50.0;

/// One incremental change, as sent to `POST /v1/sessions/{id}/updates` or
/// over the stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Update {
    /// Cells replaced in a rectangle (box in 3D), with ROS
    /// `map_msgs/OccupancyGridUpdate` semantics: `x`, `y` (`z`) is the
    /// lower corner in cells, `data` the new ROS values (−1, 0–100),
    /// row-major with x fastest; the map's value rules and robot-radius
    /// inflation apply as for the initial map.
    MapPatch {
        /// First cell column.
        x: usize,
        /// First cell row.
        y: usize,
        /// First cell layer (3D maps only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<usize>,
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// Layers (3D maps only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        depth: Option<usize>,
        /// `width × height (× depth)` ROS values.
        data: Vec<i8>,
    },
    /// The robot's current position (world coordinates): plan from there.
    Robot {
        /// Position, 2 or 3 numbers.
        position: Vec<f64>,
    },
    /// A new goal (world coordinates).
    Goal {
        /// Position, 2 or 3 numbers.
        position: Vec<f64>,
    },
}

/// Why a plan changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// The map changed under the current path.
    Blocked,
    /// The robot reported a new position.
    RobotMoved,
    /// The goal changed.
    GoalChanged,
}

/// What [`Session::apply`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Applied {
    /// The map version after the batch.
    pub map_version: u64,
    /// `Some` when the plan was recomputed.
    pub reason: Option<ReplanReason>,
}

/// Limits on updates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateLimits {
    /// Largest number of cells one `map_patch` may carry.
    pub max_patch_cells: usize,
    /// Largest number of updates in one batch.
    pub max_batch: usize,
}

impl Default for UpdateLimits {
    fn default() -> Self {
        Self {
            max_patch_cells: 1 << 20,
            max_batch: 256,
        }
    }
}

#[derive(Debug, Clone)]
struct State<const D: usize> {
    base: Grid<D>,
    grid: Grid<D>,
    robot: Vec<f64>,
    goal: Vec<f64>,
}

#[derive(Debug, Clone)]
enum AnyState {
    D2(State<2>),
    D3(State<3>),
}

/// A planning session (see the module docs).
#[derive(Debug, Clone)]
pub struct Session {
    state: AnyState,
    options: MapOptions,
    planner: Option<String>,
    params: PlanParams,
    replan_time_ms: f64,
    map_version: u64,
    plan: PlanResponse,
    updates_applied: u64,
    replans: u64,
}

fn invalid_update(index: usize, detail: impl std::fmt::Display) -> ApiError {
    ApiError::new(
        ErrorCode::InvalidUpdate,
        format!("updates[{index}]: {detail}"),
    )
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
        },
    }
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
        limits: &ExecutionLimits,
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
        let base = req.map.to_grid(&flat, &limits.map)?;
        let state = match base {
            AnyGrid::D2(g) => AnyState::D2(State {
                grid: inflate(&g, options.robot_radius),
                base: g,
                robot: req.start.clone(),
                goal: req.goal.clone(),
            }),
            AnyGrid::D3(g) => AnyState::D3(State {
                grid: inflate(&g, options.robot_radius),
                base: g,
                robot: req.start.clone(),
                goal: req.goal.clone(),
            }),
        };
        let mut session = Self {
            state,
            options,
            planner: req.planner.clone(),
            params: req.params.clone(),
            replan_time_ms,
            map_version: 0,
            plan: no_path(PlannerKind::RrtStar, 0),
            updates_applied: 0,
            replans: 0,
        };
        // The first plan: errors (start occupied, ...) reject the session.
        session.plan = session.plan_now(req.params.max_time_ms, limits)?;
        Ok(session)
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
        match &self.state {
            AnyState::D2(s) => &s.robot,
            AnyState::D3(s) => &s.robot,
        }
    }

    /// The current goal.
    pub fn goal(&self) -> &[f64] {
        match &self.state {
            AnyState::D2(s) => &s.goal,
            AnyState::D3(s) => &s.goal,
        }
    }

    /// Updates applied so far.
    pub fn updates_applied(&self) -> u64 {
        self.updates_applied
    }

    /// Re-plans so far (the initial plan not counted).
    pub fn replans(&self) -> u64 {
        self.replans
    }

    /// The current (inflated) map, for checking a plan independently.
    pub fn grid(&self) -> AnyGrid {
        match &self.state {
            AnyState::D2(s) => AnyGrid::D2(s.grid.clone()),
            AnyState::D3(s) => AnyGrid::D3(s.grid.clone()),
        }
    }

    fn plan_now(
        &self,
        max_time_ms: Option<f64>,
        limits: &ExecutionLimits,
    ) -> Result<PlanResponse, ApiError> {
        let params = PlanParams {
            max_time_ms,
            ..self.params.clone()
        };
        match &self.state {
            AnyState::D2(s) => plan_state(s, self.planner.as_deref(), &params, limits),
            AnyState::D3(s) => plan_state(s, self.planner.as_deref(), &params, limits),
        }
    }

    /// Applies `updates` in order, atomically, then re-plans if needed (see
    /// the module docs).
    ///
    /// # Errors
    /// `INVALID_UPDATE` naming the index of the first bad update (nothing is
    /// applied); planner errors other than a blocked robot or goal (those
    /// become a `no_path` plan).
    pub fn apply(
        &mut self,
        updates: &[Update],
        update_limits: &UpdateLimits,
        limits: &ExecutionLimits,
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
        let mut next = self.state.clone();
        let mut changes = Changes::default();
        for (i, u) in updates.iter().enumerate() {
            match &mut next {
                AnyState::D2(s) => apply_one(s, i, u, &self.options, update_limits, &mut changes)?,
                AnyState::D3(s) => apply_one(s, i, u, &self.options, update_limits, &mut changes)?,
            }
        }
        if changes.map {
            match &mut next {
                AnyState::D2(s) => s.grid = inflate(&s.base, self.options.robot_radius),
                AnyState::D3(s) => s.grid = inflate(&s.base, self.options.robot_radius),
            }
        }
        let reason = if changes.goal {
            Some(ReplanReason::GoalChanged)
        } else if changes.robot {
            Some(ReplanReason::RobotMoved)
        } else if changes.map && !plan_still_free(&next, &self.plan) {
            Some(ReplanReason::Blocked)
        } else {
            None
        };
        let previous = std::mem::replace(&mut self.state, next);
        if let Some(_r) = reason {
            match self.plan_now(Some(self.replan_time_ms), limits) {
                Ok(plan) => self.plan = plan,
                Err(e) => {
                    self.state = previous;
                    return Err(e);
                }
            }
            self.replans += 1;
        }
        if changes.map {
            self.map_version += 1;
        }
        self.updates_applied += updates.len() as u64;
        Ok(Applied {
            map_version: self.map_version,
            reason,
        })
    }
}

#[derive(Debug, Default)]
struct Changes {
    map: bool,
    robot: bool,
    goal: bool,
}

fn plan_state<const D: usize>(
    s: &State<D>,
    planner: Option<&str>,
    params: &PlanParams,
    limits: &ExecutionLimits,
) -> Result<PlanResponse, ApiError> {
    let kind = planner_for(planner, params, D, limits)?;
    match plan_on_grid(&s.grid, &s.robot, &s.goal, kind, params, limits) {
        Ok((plan, _)) => Ok(plan),
        // The world moved onto the robot or the goal: no path for now.
        Err(e) if matches!(e.code, ErrorCode::StartOccupied | ErrorCode::GoalOccupied) => {
            Ok(no_path(kind, params.seed.unwrap_or(0)))
        }
        Err(e) => Err(e),
    }
}

fn plan_still_free(state: &AnyState, plan: &PlanResponse) -> bool {
    let Some(cost) = plan.cost else {
        return false;
    };
    match state {
        AnyState::D2(s) => path_free(&s.grid, &plan.path, cost),
        AnyState::D3(s) => path_free(&s.grid, &plan.path, cost),
    }
}

fn path_free<const D: usize>(grid: &Grid<D>, path: &[Vec<f64>], cost: f64) -> bool {
    let pts: Option<Vec<[f64; D]>> = path
        .iter()
        .map(|p| <[f64; D]>::try_from(p.as_slice()).ok())
        .collect();
    let Some(pts) = pts else {
        return false;
    };
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        return false;
    };
    validate_path(grid, *first, *last, &pts, cost).is_ok()
}

fn position<const D: usize>(
    grid: &Grid<D>,
    index: usize,
    what: &str,
    p: &[f64],
) -> Result<Vec<f64>, ApiError> {
    if p.len() != D {
        return Err(invalid_update(
            index,
            format!("{what} has {} coordinates but the map is {D}D", p.len()),
        ));
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(invalid_update(index, format!("{what} must be finite")));
    }
    let mut a = [0.0; D];
    a.copy_from_slice(p);
    let c = grid.world_to_cell(a);
    let size = grid.size();
    if !(0..D).all(|i| c[i] > 0.0 && c[i] < size[i] as f64) {
        return Err(invalid_update(
            index,
            format!("{what} {p:?} is not inside the map"),
        ));
    }
    Ok(p.to_vec())
}

fn apply_one<const D: usize>(
    s: &mut State<D>,
    index: usize,
    update: &Update,
    options: &MapOptions,
    limits: &UpdateLimits,
    changes: &mut Changes,
) -> Result<(), ApiError> {
    match update {
        Update::Robot { position: p } => {
            s.robot = position(&s.base, index, "robot position", p)?;
            changes.robot = true;
        }
        Update::Goal { position: p } => {
            s.goal = position(&s.base, index, "goal position", p)?;
            changes.goal = true;
        }
        Update::MapPatch {
            x,
            y,
            z,
            width,
            height,
            depth,
            data,
        } => {
            let (origin, extent): (Vec<usize>, Vec<usize>) = match (D, z, depth) {
                (2, None, None) => (vec![*x, *y], vec![*width, *height]),
                (3, Some(z), Some(d)) => (vec![*x, *y, *z], vec![*width, *height, *d]),
                (2, _, _) => {
                    return Err(invalid_update(index, "z and depth are for 3D maps only"));
                }
                _ => return Err(invalid_update(index, "a 3D map_patch needs z and depth")),
            };
            let size = s.base.size();
            for a in 0..D {
                let end = origin[a].checked_add(extent[a]);
                if extent[a] == 0 || end.is_none_or(|e| e > size[a]) {
                    return Err(invalid_update(
                        index,
                        format!(
                            "patch at {origin:?} of size {extent:?} does not fit inside the map of {size:?} cells"
                        ),
                    ));
                }
            }
            let cells: usize = extent.iter().product();
            if cells > limits.max_patch_cells {
                return Err(invalid_update(
                    index,
                    format!(
                        "patch has {cells} cells; the limit is {}",
                        limits.max_patch_cells
                    ),
                ));
            }
            if data.len() != cells {
                return Err(invalid_update(
                    index,
                    format!(
                        "data has {} values but the patch size {extent:?} needs {cells}",
                        data.len()
                    ),
                ));
            }
            if let Some((i, v)) = data
                .iter()
                .enumerate()
                .find(|(_, v)| !(-1..=100).contains(*v))
            {
                return Err(invalid_update(
                    index,
                    format!("data[{i}] = {v} is outside -1..=100"),
                ));
            }
            for (i, &v) in data.iter().enumerate() {
                let mut cell = [0i64; D];
                let mut rest = i;
                for a in 0..D {
                    cell[a] = (origin[a] + rest % extent[a]) as i64;
                    rest /= extent[a];
                }
                s.base.set_blocked(cell, value_is_blocked(v, options));
            }
            changes.map = true;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn request() -> PlanRequest {
        // 20 × 10 free map, resolution 1.
        serde_json::from_value(json!({
            "map": {"format": "grid", "size": [20, 10], "resolution": 1.0, "cells": vec![0; 200]},
            "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
            "params": {"seed": 3, "max_time_ms": 50}
        }))
        .unwrap()
    }

    fn wall(x: usize) -> Update {
        // A wall at column x over rows 0..9 (row 9 stays open).
        Update::MapPatch {
            x,
            y: 0,
            z: None,
            width: 1,
            height: 9,
            depth: None,
            data: vec![100; 9],
        }
    }

    #[test]
    fn a_blocking_patch_replans_around_it() {
        let limits = ExecutionLimits::default();
        let mut s = Session::open(&request(), Some(50.0), &limits).unwrap();
        assert_eq!(s.plan().status, PlanStatus::Solved);
        let a = s
            .apply(&[wall(10)], &UpdateLimits::default(), &limits)
            .unwrap();
        assert_eq!(a.map_version, 1);
        assert_eq!(a.reason, Some(ReplanReason::Blocked));
        let AnyGrid::D2(g) = s.grid() else { panic!() };
        assert!(g.is_blocked([10, 4]));
        assert!(path_free(&g, &s.plan().path, s.plan().cost.unwrap()));
        // A patch far from the new path keeps it.
        let before = s.plan().clone();
        let far = Update::MapPatch {
            x: 0,
            y: 0,
            z: None,
            width: 1,
            height: 1,
            depth: None,
            data: vec![100],
        };
        let a = s.apply(&[far], &UpdateLimits::default(), &limits).unwrap();
        assert_eq!((a.map_version, a.reason), (2, None));
        assert_eq!(s.plan(), &before);
    }

    #[test]
    fn a_bad_update_in_a_batch_changes_nothing() {
        let limits = ExecutionLimits::default();
        let mut s = Session::open(&request(), None, &limits).unwrap();
        let before = s.plan().clone();
        let bad = Update::MapPatch {
            x: 19,
            y: 0,
            z: None,
            width: 2,
            height: 1,
            depth: None,
            data: vec![100, 100],
        };
        let e = s
            .apply(&[wall(10), bad], &UpdateLimits::default(), &limits)
            .unwrap_err();
        assert_eq!(e.code, ErrorCode::InvalidUpdate);
        assert!(e.detail.starts_with("updates[1]:"), "{}", e.detail);
        assert_eq!(s.map_version(), 0);
        assert_eq!(s.plan(), &before);
        let AnyGrid::D2(g) = s.grid() else { panic!() };
        assert!(
            !g.is_blocked([10, 4]),
            "the valid first update was not applied"
        );
        for bad in [
            Update::MapPatch {
                x: 0,
                y: 0,
                z: None,
                width: 2,
                height: 2,
                depth: None,
                data: vec![0; 3],
            },
            Update::MapPatch {
                x: 0,
                y: 0,
                z: None,
                width: 1,
                height: 1,
                depth: None,
                data: vec![101],
            },
            Update::MapPatch {
                x: 0,
                y: 0,
                z: Some(0),
                width: 1,
                height: 1,
                depth: Some(1),
                data: vec![0],
            },
            Update::Robot {
                position: vec![25.0, 5.0],
            },
            Update::Goal {
                position: vec![1.0],
            },
        ] {
            let e = s
                .apply(
                    std::slice::from_ref(&bad),
                    &UpdateLimits::default(),
                    &limits,
                )
                .unwrap_err();
            assert_eq!(e.code, ErrorCode::InvalidUpdate, "{bad:?}");
        }
    }

    #[test]
    fn robot_and_goal_updates_replan_from_the_new_positions() {
        let limits = ExecutionLimits::default();
        let mut s = Session::open(&request(), None, &limits).unwrap();
        let a = s
            .apply(
                &[Update::Robot {
                    position: vec![5.5, 2.5],
                }],
                &UpdateLimits::default(),
                &limits,
            )
            .unwrap();
        assert_eq!(a.reason, Some(ReplanReason::RobotMoved));
        assert_eq!(a.map_version, 0);
        assert_eq!(s.plan().path[0], vec![5.5, 2.5]);
        let a = s
            .apply(
                &[Update::Goal {
                    position: vec![15.5, 8.5],
                }],
                &UpdateLimits::default(),
                &limits,
            )
            .unwrap();
        assert_eq!(a.reason, Some(ReplanReason::GoalChanged));
        assert_eq!(s.plan().path.last().unwrap(), &vec![15.5, 8.5]);
        assert_eq!(s.replans(), 2);
        // The world closes over the goal: no path, and the session lives on.
        let cover = Update::MapPatch {
            x: 14,
            y: 7,
            z: None,
            width: 3,
            height: 3,
            depth: None,
            data: vec![100; 9],
        };
        let a = s
            .apply(&[cover], &UpdateLimits::default(), &limits)
            .unwrap();
        assert_eq!(a.reason, Some(ReplanReason::Blocked));
        assert_eq!(s.plan().status, PlanStatus::NoPath);
        let clear = Update::MapPatch {
            x: 14,
            y: 7,
            z: None,
            width: 3,
            height: 3,
            depth: None,
            data: vec![0; 9],
        };
        let a = s
            .apply(&[clear], &UpdateLimits::default(), &limits)
            .unwrap();
        // No path is never "still free": the next map change tries again.
        assert_eq!(a.reason, Some(ReplanReason::Blocked));
        assert_eq!(s.plan().status, PlanStatus::Solved);
    }
}
