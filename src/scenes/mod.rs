//! Deterministic benchmark scenes and reference planners.
//!
//! Every scene of `/work/shared/BENCHMARK.md` is produced from `(family, seed)`
//! alone by [`generate`]; [`reference`] holds the grid planners (8/26-connected
//! A*, any-angle Lazy Theta* with string pulling) that give the benchmark's
//! `reference_cost`, and the exact closed-cell line-of-sight test they use;
//! [`cost_reference`] the references on maps with cell costs (A* on the
//! objective, then cost-aware shortcutting).
//!
//! Collision semantics (closed cells) are the benchmark's: a point is free when
//! every cell whose closed square (cube) contains it is free; points outside
//! the map or on its boundary are never free; a segment is free when every
//! point on it is free. Everything here works in cell coordinates internally
//! ([`Grid::world_to_cell`]) and takes/returns world coordinates at the API.
//!
//! The hard families (narrow gaps, traps, floor plans, aisles, mazes, a large
//! map, 3D slabs) live in [`hard`] and [`indoor`]; each module's doc has a
//! table of its families.

pub mod cost_reference;
pub mod generate;
pub mod hard;
pub mod indoor;
pub mod reference;

use std::str::FromStr;

use crate::map::Grid;

pub use generate::{nav2_real, paper2d, paper2d_fixed, paper3d};
pub use hard::{gaps2d, gaps3d, trap_goal2d, trap_start2d};
pub use indoor::{large2d, maze2d, rooms2d, warehouse2d};
pub use reference::{astar, line_of_sight, theta_star};

/// A benchmark scene family (see `BENCHMARK.md`, "Scene families").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, strum::IntoStaticStr, strum::Display)]
#[strum(serialize_all = "kebab-case")]
pub enum Family {
    /// 100×100 cells, 16–20 random circles, random start/goal.
    Paper2d,
    /// As [`Family::Paper2d`], start (5, 5) and goal (90, 90).
    Paper2dFixed,
    /// 50×50×50 cells, 6–10 random spheres, random start/goal.
    Paper3d,
    /// One of the Nav2 example maps, random start/goal.
    Nav2Real,
    /// The `nav2-real` scenes on the same maps with a robot radius of
    /// 0.1 m and Nav2's inflation layer (radius 0.55 m, cost scaling 3,
    /// the TurtleBot3 settings): cost-aware planning.
    Nav2Costs,
    /// 100×100 cells, 2–4 walls with 2–3-cell gaps between start and goal
    /// ([`hard::gaps2d`]).
    Gaps2d,
    /// 100×100 cells, the start inside a cup opening away from the goal
    /// ([`hard::trap_start2d`]).
    TrapStart2d,
    /// 100×100 cells, the goal inside a cup opening away from the start
    /// ([`hard::trap_goal2d`]).
    TrapGoal2d,
    /// 200×200 cells at 0.05 m, rooms and doors ([`indoor::rooms2d`]).
    Rooms2d,
    /// 400×300 cells at 0.05 m, racks and aisles ([`indoor::warehouse2d`]).
    Warehouse2d,
    /// 74×74 cells, a perfect maze ([`indoor::maze2d`]).
    Maze2d,
    /// 1200×1200 cells at 0.05 m, walled halls and boxes ([`indoor::large2d`]).
    Large2d,
    /// 50×50×50 cells, 2–3 slabs with 3–4-cell holes ([`hard::gaps3d`]).
    Gaps3d,
}

impl Family {
    /// Every family, in declaration order.
    pub const ALL: [Family; 13] = [
        Family::Paper2d,
        Family::Paper2dFixed,
        Family::Paper3d,
        Family::Nav2Real,
        Family::Nav2Costs,
        Family::Gaps2d,
        Family::TrapStart2d,
        Family::TrapGoal2d,
        Family::Rooms2d,
        Family::Warehouse2d,
        Family::Maze2d,
        Family::Large2d,
        Family::Gaps3d,
    ];

    /// The family's stable name (`paper2d`, `paper2d-fixed`, `paper3d`,
    /// `nav2-real`, `nav2-costs`, `gaps2d`, `trap-start2d`, `trap-goal2d`, `rooms2d`,
    /// `warehouse2d`, `maze2d`, `large2d`, `gaps3d`): the variant in kebab case.
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// A string that names no [`Family`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scene family {0:?} (expected one of {known})", known = Family::ALL.map(Family::name).join(", "))]
pub struct ParseFamilyError(pub String);

impl FromStr for Family {
    type Err = ParseFamilyError;

    /// Parses the exact (case-sensitive) family name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| ParseFamilyError(s.to_string()))
    }
}

/// One benchmark problem: a grid plus start and goal in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene<const D: usize> {
    /// The family that generated it.
    pub family: Family,
    /// The seed it was requested with.
    pub seed: u64,
    /// The occupancy grid planners see.
    pub grid: Grid<D>,
    /// Start, world coordinates.
    pub start: [f64; D],
    /// Goal, world coordinates.
    pub goal: [f64; D],
}

/// Clearance of a world point: the Euclidean distance (world units) from `p`
/// to the nearest obstacle cell's closed square (cube) or to the map boundary
/// (everything outside the map counts as obstacle), capped at `max`.
///
/// Exact, and it only scans the cells within `max` of `p`. A point outside the
/// map, on its boundary, touching an obstacle cell, or not finite has
/// clearance 0; a `max` that is not a positive number gives 0.
pub fn clearance<const D: usize>(grid: &Grid<D>, p: [f64; D], max: f64) -> f64 {
    if max.is_nan() || max <= 0.0 || D == 0 {
        return 0.0;
    }
    let res = grid.resolution();
    let c = grid.world_to_cell(p);
    let size = grid.size();
    // Distance (cells) to the outside of the map.
    let mut best = max / res;
    for axis in 0..D {
        if !c[axis].is_finite() {
            return 0.0;
        }
        let s = size[axis] as f64;
        let d = c[axis].min(s - c[axis]);
        if d <= 0.0 {
            return 0.0;
        }
        best = best.min(d);
    }
    // Cells whose closed square lies within `best` of `c` on every axis.
    let mut lo = [0i64; D];
    let mut hi = [0i64; D];
    for axis in 0..D {
        let last = size[axis] as i64 - 1;
        lo[axis] = ((c[axis] - best).floor() as i64).clamp(0, last);
        hi[axis] = ((c[axis] + best).floor() as i64).clamp(0, last);
    }
    let mut best_sq = best * best;
    let mut k = lo;
    loop {
        if grid.is_blocked(k) {
            let mut d2 = 0.0;
            for axis in 0..D {
                let kf = k[axis] as f64;
                let d = (kf - c[axis]).max(c[axis] - (kf + 1.0)).max(0.0);
                d2 += d * d;
            }
            if d2 < best_sq {
                best_sq = d2;
                if d2 == 0.0 {
                    return 0.0;
                }
            }
        }
        // Odometer over the box lo..=hi.
        let mut axis = 0;
        loop {
            if axis == D {
                return (best_sq.sqrt() * res).min(max);
            }
            if k[axis] < hi[axis] {
                k[axis] += 1;
                break;
            }
            k[axis] = lo[axis];
            axis += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_names_round_trip() {
        for f in Family::ALL {
            assert_eq!(f.to_string().parse::<Family>(), Ok(f));
        }
        assert_eq!(
            Family::ALL.map(Family::name),
            [
                "paper2d",
                "paper2d-fixed",
                "paper3d",
                "nav2-real",
                "nav2-costs",
                "gaps2d",
                "trap-start2d",
                "trap-goal2d",
                "rooms2d",
                "warehouse2d",
                "maze2d",
                "large2d",
                "gaps3d"
            ]
        );
        assert_eq!("paper2d-fixed".parse(), Ok(Family::Paper2dFixed));
        assert_eq!("nav2-real".parse(), Ok(Family::Nav2Real));
        assert!("Paper2d".parse::<Family>().is_err());
        assert!("".parse::<Family>().is_err());
    }

    #[test]
    fn clearance_to_boundary_and_cells() {
        let mut g = Grid::<2>::empty([10, 10], 1.0, [0.0; 2]).unwrap();
        assert!((clearance(&g, [5.0, 5.0], 100.0) - 5.0).abs() < 1e-12);
        assert!((clearance(&g, [1.5, 5.0], 100.0) - 1.5).abs() < 1e-12);
        assert_eq!(clearance(&g, [5.0, 5.0], 2.0), 2.0);
        assert_eq!(clearance(&g, [0.0, 5.0], 2.0), 0.0);
        assert_eq!(clearance(&g, [-1.0, 5.0], 2.0), 0.0);
        assert_eq!(clearance(&g, [10.0, 5.0], 2.0), 0.0);
        assert_eq!(clearance(&g, [f64::NAN, 5.0], 2.0), 0.0);
        assert_eq!(clearance(&g, [5.0, 5.0], f64::NAN), 0.0);
        assert_eq!(clearance(&g, [5.0, 5.0], -1.0), 0.0);
        g.set_blocked([6, 6], true);
        // Corner (6, 6) of the blocked cell: distance √2 from (5, 5).
        assert!((clearance(&g, [5.0, 5.0], 100.0) - 2f64.sqrt()).abs() < 1e-12);
        // Edge x = 6 at distance 0.5; touching the closed square gives 0.
        assert!((clearance(&g, [5.5, 6.5], 100.0) - 0.5).abs() < 1e-12);
        assert_eq!(clearance(&g, [6.0, 6.0], 100.0), 0.0);
        assert_eq!(clearance(&g, [6.0, 6.5], 100.0), 0.0);
        assert!((clearance(&g, [5.0, 7.0], 100.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn clearance_world_units_and_3d() {
        let mut g = Grid::<2>::empty([20, 20], 0.05, [-1.0, -1.0]).unwrap();
        g.set_blocked([10, 10], true);
        // Cell 10 spans world [-0.5, -0.45]; point 0.1 m left of it.
        let c = clearance(&g, [-0.6, -0.475], 10.0);
        assert!((c - 0.1).abs() < 1e-9, "{c}");
        let mut g3 = Grid::<3>::empty([10, 10, 10], 1.0, [0.0; 3]).unwrap();
        g3.set_blocked([7, 7, 7], true);
        let c3 = clearance(&g3, [5.0, 5.0, 5.0], 100.0);
        assert!((c3 - 12f64.sqrt()).abs() < 1e-12, "{c3}");
    }
}
