//! ROS `nav_msgs/OccupancyGrid` cell values → obstacle flags and costs.
//!
//! ROS occupancy values are `i8`: `0..=100` is the occupancy probability in
//! percent and `-1` means unknown. A cell is an obstacle when its value is
//! `>= MapOptions::occupied_threshold`; an unknown cell is an obstacle unless
//! [`MapOptions::allow_unknown`] is set (it then costs 0). Any other value
//! (`< -1` or `> 100`) is rejected.
//!
//! A free cell's value is also its traversal cost, translated to Nav2's
//! costmap scale exactly as Nav2's static layer does it
//! ([`occupancy_to_cost`]: 0 → 0, 1–98 → 1–252, 99 and 100 → 252 here,
//! where Nav2 would say inscribed/lethal, as only the threshold blocks).
//!
//! Binary maps that use `0` = free and `1` = obstacle are read with
//! `occupied_threshold = 1`: every value `>= 1` is then an obstacle.
//!
//! This module does not inflate; see [`super::inflate`].

use super::grid::MAX_CELL_COST;
use super::{Grid, MapError, MapOptions};

/// The ROS value for an unknown cell.
pub const UNKNOWN: i8 = -1;

/// Whether a single (already validated) ROS value is an obstacle under `opts`.
#[inline]
pub fn value_is_blocked(value: i8, opts: &MapOptions) -> bool {
    if value == UNKNOWN {
        !opts.allow_unknown
    } else {
        value >= opts.occupied_threshold
    }
}

/// A free cell's traversal cost (0–252) for a ROS occupancy value: Nav2's
/// `StaticLayer` translation, `1 + 251·(v − 1) / 97` for 1–98 (integer
/// division), 0 for 0 and unknown, the maximum for 99 and 100.
#[inline]
pub fn occupancy_to_cost(value: i8) -> u8 {
    match value {
        v if v <= 0 => 0,
        v if v >= 98 => MAX_CELL_COST,
        v => (1 + 251 * (i32::from(v) - 1) / 97) as u8,
    }
}

/// Builds a grid from ROS occupancy values (row-major, x fastest).
///
/// A cell is an obstacle when its value is `>= opts.occupied_threshold`
/// (use a threshold of `1` for binary 0/1 maps); `-1` (unknown) is an
/// obstacle unless `opts.allow_unknown`. Free cells carry their value as a
/// cost ([`occupancy_to_cost`]). The grid is not inflated.
///
/// # Errors
/// [`MapError::Invalid`] when a value lies outside `-1..=100` (the message
/// names the first offending index), when `opts.occupied_threshold` is not
/// in `0..=100`, or for any reason [`Grid::from_blocked`] rejects the size,
/// resolution, origin or cell count.
pub fn grid_from_values<const D: usize>(
    size: [usize; D],
    resolution: f64,
    origin: [f64; D],
    values: &[i8],
    opts: &MapOptions,
) -> Result<Grid<D>, MapError> {
    if !(0..=100).contains(&opts.occupied_threshold) {
        return Err(MapError::Invalid(format!(
            "occupied_threshold must be in 0..=100, got {}",
            opts.occupied_threshold
        )));
    }
    let expected = size
        .iter()
        .try_fold(1usize, |acc, &s| acc.checked_mul(s))
        .ok_or_else(|| MapError::Invalid("map cell count overflows".into()))?;
    if values.len() != expected {
        return Err(MapError::Invalid(format!(
            "map has {} cell values but size {size:?} needs {expected}",
            values.len()
        )));
    }
    if let Some((i, &v)) = values
        .iter()
        .enumerate()
        .find(|(_, &v)| !(-1..=100).contains(&v))
    {
        return Err(MapError::Invalid(format!(
            "cell value {v} at index {i} is outside -1..=100"
        )));
    }
    let blocked: Vec<bool> = values.iter().map(|&v| value_is_blocked(v, opts)).collect();
    let costs: Vec<u8> = values
        .iter()
        .zip(&blocked)
        .map(|(&v, &b)| if b { 0 } else { occupancy_to_cost(v) })
        .collect();
    Grid::from_blocked(size, resolution, origin, blocked)?.with_costs(costs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(threshold: i8, allow_unknown: bool) -> MapOptions {
        MapOptions {
            occupied_threshold: threshold,
            allow_unknown,
            ..MapOptions::default()
        }
    }

    #[test]
    fn threshold_and_unknown() {
        let values = [0, 64, 65, 100, -1, 1];
        let g = grid_from_values([3, 2], 1.0, [0.0; 2], &values, &opts(65, false)).unwrap();
        assert_eq!(g.blocked_cells(), &[false, false, true, true, true, false]);
        let g = grid_from_values([3, 2], 1.0, [0.0; 2], &values, &opts(65, true)).unwrap();
        assert_eq!(g.blocked_cells(), &[false, false, true, true, false, false]);
    }

    #[test]
    fn free_values_become_nav2_costs() {
        assert_eq!(occupancy_to_cost(0), 0);
        assert_eq!(occupancy_to_cost(-1), 0);
        assert_eq!(occupancy_to_cost(1), 1);
        assert_eq!(occupancy_to_cost(50), (1 + 251 * 49 / 97) as u8);
        assert_eq!(occupancy_to_cost(98), 252);
        assert_eq!(occupancy_to_cost(100), 252);
        let values = [0, 30, 64, 65, -1, 0];
        let g = grid_from_values([3, 2], 1.0, [0.0; 2], &values, &opts(65, true)).unwrap();
        let costs = g.costs().unwrap();
        assert_eq!(costs[0], 0);
        assert_eq!(costs[1], occupancy_to_cost(30));
        assert_eq!(costs[2], occupancy_to_cost(64));
        assert_eq!(costs[3], 0, "obstacles carry no cost");
        assert_eq!(costs[4], 0, "allowed unknown is free at cost 0");
        // Pure occupancy maps keep no cost layer.
        let g = grid_from_values([2, 1], 1.0, [0.0; 2], &[0, 100], &opts(65, false)).unwrap();
        assert!(!g.has_costs());
    }

    #[test]
    fn binary_maps_use_threshold_one() {
        let values = [0, 1, 1, 0];
        let g = grid_from_values([2, 2], 0.5, [1.0, 2.0], &values, &opts(1, false)).unwrap();
        assert_eq!(g.blocked_cells(), &[false, true, true, false]);
        // The default threshold (65) would treat 1 as free.
        let g = grid_from_values([2, 2], 0.5, [1.0, 2.0], &values, &MapOptions::default()).unwrap();
        assert_eq!(g.blocked_count(), 0);
    }

    #[test]
    fn rejects_out_of_range_values_naming_index() {
        let err =
            grid_from_values([2, 2], 1.0, [0.0; 2], &[0, 0, 101, 0], &opts(65, false)).unwrap_err();
        match err {
            MapError::Invalid(m) => assert!(m.contains("index 2"), "{m}"),
            other => panic!("unexpected {other:?}"),
        }
        assert!(matches!(
            grid_from_values([2, 2], 1.0, [0.0; 2], &[0, -2, 0, 0], &opts(65, false)),
            Err(MapError::Invalid(_))
        ));
    }

    #[test]
    fn rejects_mismatch_and_bad_threshold() {
        assert!(matches!(
            grid_from_values([2, 2], 1.0, [0.0; 2], &[0, 0, 0], &opts(65, false)),
            Err(MapError::Invalid(_))
        ));
        assert!(matches!(
            grid_from_values([1, 1], 1.0, [0.0; 2], &[0], &opts(-1, false)),
            Err(MapError::Invalid(_))
        ));
        assert!(matches!(
            grid_from_values([1, 1, 1], 0.0, [0.0; 3], &[0], &opts(65, false)),
            Err(MapError::Invalid(_))
        ));
    }
}
