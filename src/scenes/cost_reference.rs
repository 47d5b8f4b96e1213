//! The benchmark's grid references on maps with cell costs, on the same
//! objective as the planners (length + `weight` × ∫ c ds,
//! [`CostWeightedLength`]): A* whose moves between cell centres cost the
//! objective ([`astar_objective`], as Nav2's grid planners price moves),
//! and that path shortened by cost-aware shortcutting ([`smoothed`], as
//! Nav2 Smac's smoother follows its A*). On maps without costs the
//! references are plain A* and Theta* ([`super::reference`]).

use rand::SeedableRng;

use super::reference::astar_by;
use crate::map::Grid;
use crate::planning::{smoothing, CostWeightedLength, GridChecker, Objective, PlannerRng, Point};

/// Shortcut attempts of [`smoothed`] (after its greedy pass).
const SHORTCUT_ROUNDS: usize = 2000;

/// A* on the objective from the cell holding `start` to the cell holding
/// `goal`, as a world path start → cell centres → goal, with its objective
/// cost. `None` when a cell is outside the map or blocked, or no path
/// exists.
pub fn astar_objective<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    weight: f64,
) -> Option<(Vec<[f64; D]>, f64)> {
    let objective = CostWeightedLength::new(grid, weight);
    let res = grid.resolution();
    let centre = |c: [usize; D]| Point::<D>::from(grid.cell_center(c));
    let (s, g) = (
        grid.containing_cell(grid.world_to_cell(start))?,
        grid.containing_cell(grid.world_to_cell(goal))?,
    );
    // A* counts in cells.
    let (cells, _) = astar_by(grid, s, g, |a, b, _| {
        objective.motion_cost(&centre(a), &centre(b)) / res
    })?;
    let mut path = vec![start];
    path.extend(cells.iter().map(|c| grid.cell_center(*c)));
    path.push(goal);
    let points: Vec<Point<D>> = path.iter().map(|p| Point::<D>::from(*p)).collect();
    Some((path, objective.path_cost(&points)))
}

/// `path` after cost-aware shortcutting (never a higher objective; a fixed
/// seed), with its objective cost.
pub fn smoothed<const D: usize>(
    grid: &Grid<D>,
    path: &[[f64; D]],
    weight: f64,
) -> (Vec<[f64; D]>, f64) {
    let objective = CostWeightedLength::new(grid, weight);
    let points: Vec<Point<D>> = path.iter().map(|p| Point::<D>::from(*p)).collect();
    let mut rng = PlannerRng::seed_from_u64(0x5eed);
    let out = smoothing::shortcut(
        &points,
        &GridChecker::new(grid),
        &objective,
        &mut rng,
        SHORTCUT_ROUNDS,
    );
    let cost = objective.path_cost(&out);
    (out.iter().map(|p| (*p).into()).collect(), cost)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::validate_plan;

    /// 30 × 20 at 1 m: a costly band (c = 1) over columns 12–17 except at
    /// the top (rows 16–19).
    fn band() -> Grid<2> {
        let costs = (0..600)
            .map(|i| {
                if (12..18).contains(&(i % 30)) && i / 30 < 16 {
                    252
                } else {
                    0
                }
            })
            .collect();
        Grid::<2>::empty([30, 20], 1.0, [0.0; 2])
            .unwrap()
            .with_costs(costs)
            .unwrap()
    }

    #[test]
    fn the_references_go_round_a_costly_band_and_pass_the_validator() {
        let g = band();
        let (start, goal) = ([2.5, 2.5], [27.5, 2.5]);
        let (path, cost) = astar_objective(&g, start, goal, 5.0).unwrap();
        let m = validate_plan(&g, start, goal, &path, 5.0, cost).unwrap();
        assert_eq!(m.max_cell_cost, 0.0, "round the top of the band");
        let (short, short_cost) = smoothed(&g, &path, 5.0);
        let m2 = validate_plan(&g, start, goal, &short, 5.0, short_cost).unwrap();
        assert!(short_cost <= cost && m2.max_cell_cost == 0.0);
        assert!(short.len() < path.len());
        // Weight 0: straight across.
        let (_, flat) = astar_objective(&g, start, goal, 0.0).unwrap();
        assert!((flat - 25.0).abs() < 1e-9);
    }
}
