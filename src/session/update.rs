//! Session updates: how one [`Update`] (the wire type, parsed here) changes
//! a session's world (its un-inflated map, obstacle set, robot and goal).
//! Every check happens here, on a copy of the world, so that a rejected
//! batch leaves the session as it was.

use super::error::{invalid_update, SessionError};
use super::obstacles::ObstacleSet;
use crate::api::session::Update;
use crate::map::values::{occupancy_to_cost, value_is_blocked};
use crate::map::{CellBox, Grid, MapOptions};
use crate::planning::Bounds;

/// Limits on updates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateLimits {
    /// Largest number of cells one `map_patch` may carry.
    pub max_patch_cells: usize,
    /// Largest number of updates in one batch.
    pub max_batch: usize,
    /// Largest number of shapes added or removed by one `obstacles` update.
    pub max_obstacle_edits: usize,
}

impl Default for UpdateLimits {
    fn default() -> Self {
        Self {
            max_patch_cells: 1 << 20,
            max_batch: 256,
            max_obstacle_edits: 1024,
        }
    }
}

/// A session's world: what updates change.
#[derive(Debug, Clone)]
pub(super) struct World<const D: usize> {
    /// The map before inflation.
    pub base: Grid<D>,
    /// The inflated map the planner and the validator use.
    pub grid: Grid<D>,
    /// For sessions from an `obstacles` map: the shapes `base` is built
    /// from.
    pub obstacles: Option<ObstacleSet<D>>,
    /// The robot's last known position, world coordinates.
    pub robot: [f64; D],
    /// The goal, world coordinates.
    pub goal: [f64; D],
}

/// What a batch changed.
#[derive(Debug, Default)]
pub(super) struct Changes<const D: usize> {
    /// Cells of `base` changed by a patch.
    pub cells: bool,
    /// The obstacle set changed (`base` must be rebuilt).
    pub obstacles: bool,
    /// World boxes around every change, before growing by the robot radius.
    pub regions: Vec<Bounds<D>>,
    /// Cell boxes of `base` that changed (each patch, each added or removed
    /// shape's bounding box): the planning grid is re-prepared around them
    /// only.
    pub boxes: Vec<CellBox<D>>,
    pub robot: bool,
    pub goal: bool,
}

impl<const D: usize> Changes<D> {
    pub fn map(&self) -> bool {
        self.cells || self.obstacles
    }
}

/// A position update's coordinates, typed: `D` finite numbers strictly
/// inside the map.
fn position<const D: usize>(
    grid: &Grid<D>,
    index: usize,
    what: &str,
    p: &[f64],
) -> Result<[f64; D], SessionError> {
    let Ok(a) = <[f64; D]>::try_from(p) else {
        return Err(invalid_update(
            index,
            format!("{what} has {} coordinates but the map is {D}D", p.len()),
        ));
    };
    if a.iter().any(|v| !v.is_finite()) {
        return Err(invalid_update(index, format!("{what} must be finite")));
    }
    let c = grid.world_to_cell(a);
    let size = grid.size();
    if !(0..D).all(|i| c[i] > 0.0 && c[i] < size[i] as f64) {
        return Err(invalid_update(
            index,
            format!("{what} {p:?} is not inside the map"),
        ));
    }
    Ok(a)
}

/// Applies update `index` of a batch to `w` (see [`Update`]).
pub(super) fn apply_one<const D: usize>(
    w: &mut World<D>,
    index: usize,
    update: &Update,
    options: &MapOptions,
    limits: &UpdateLimits,
    changes: &mut Changes<D>,
) -> Result<(), SessionError> {
    match update {
        // A position that did not change is no change (a waiting robot
        // reports the same position every tick).
        Update::Robot { position: p } => {
            let p = position(&w.base, index, "robot position", p)?;
            changes.robot |= p != w.robot;
            w.robot = p;
        }
        Update::Goal { position: p } => {
            let p = position(&w.base, index, "goal position", p)?;
            changes.goal |= p != w.goal;
            w.goal = p;
        }
        Update::Obstacles { remove, add } => {
            let Some(set) = w.obstacles.as_mut() else {
                return Err(invalid_update(
                    index,
                    "obstacles updates are for sessions created from an `obstacles` map; \
                     use map_patch",
                ));
            };
            if remove.len() + add.len() > limits.max_obstacle_edits {
                return Err(invalid_update(
                    index,
                    format!(
                        "an obstacles update may add and remove at most {} shapes, got {}",
                        limits.max_obstacle_edits,
                        remove.len() + add.len()
                    ),
                ));
            }
            for id in remove {
                let (lo, hi) = set.remove(id).map_err(|e| invalid_update(index, e))?;
                changes.regions.push(Bounds::new(lo, hi));
                changes.boxes.push(CellBox::around_world(&w.base, lo, hi));
            }
            for o in add {
                let (lo, hi) = set.add(o).map_err(|e| invalid_update(index, e))?;
                changes.regions.push(Bounds::new(lo, hi));
                changes.boxes.push(CellBox::around_world(&w.base, lo, hi));
            }
            changes.obstacles = true;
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
            if w.obstacles.is_some() {
                return Err(invalid_update(
                    index,
                    "this session's map is geometric (an `obstacles` map); send obstacles \
                     updates instead of map_patch",
                ));
            }
            let (origin, extent): (Vec<usize>, Vec<usize>) = match (D, z, depth) {
                (2, None, None) => (vec![*x, *y], vec![*width, *height]),
                (3, Some(z), Some(d)) => (vec![*x, *y, *z], vec![*width, *height, *d]),
                (2, _, _) => {
                    return Err(invalid_update(index, "z and depth are for 3D maps only"));
                }
                _ => return Err(invalid_update(index, "a 3D map_patch needs z and depth")),
            };
            let size = w.base.size();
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
            let mut changed = false;
            for (i, &v) in data.iter().enumerate() {
                let mut cell = [0i64; D];
                let mut rest = i;
                for a in 0..D {
                    cell[a] = (origin[a] + rest % extent[a]) as i64;
                    rest /= extent[a];
                }
                let blocked = value_is_blocked(v, options);
                if w.base.is_blocked(cell) != blocked {
                    w.base.set_blocked(cell, blocked);
                    changed = true;
                }
                // Free cells carry their value as a cost, as when the map
                // was first read (map::values).
                let cost = if blocked { 0 } else { occupancy_to_cost(v) };
                if let Some(idx) = w.base.index(cell) {
                    if w.base.cost_at(idx) != cost {
                        w.base.costs_mut()[idx] = cost;
                        changed = true;
                    }
                }
            }
            w.base.compact_costs();
            // A patch that rewrites cells with their current values changes
            // nothing: no new map version, no region to re-check.
            if changed {
                let res = w.base.resolution();
                let o = w.base.origin();
                let lo: [f64; D] = std::array::from_fn(|a| o[a] + origin[a] as f64 * res);
                let hi: [f64; D] =
                    std::array::from_fn(|a| o[a] + (origin[a] + extent[a]) as f64 * res);
                changes.regions.push(Bounds::new(lo, hi));
                changes.boxes.push(CellBox::new(
                    std::array::from_fn(|a| origin[a]),
                    std::array::from_fn(|a| origin[a] + extent[a]),
                ));
                changes.cells = true;
            }
        }
    }
    Ok(())
}
