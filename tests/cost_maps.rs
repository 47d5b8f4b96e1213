//! Cost maps end to end (`execute`, as `POST /v1/plan` runs it): cell costs
//! steer the path when `cost_weight > 0` and are ignored at 0, the reported
//! objective is the validator's, and each cost input (occupancy values,
//! Nav2 costmaps, the inflation layer) reaches the planner.

use rrtformer::api::request::PlanRequest;
use rrtformer::api::response::{PlanResponse, PlanStatus};
use rrtformer::engine::{execute, PlanContext};
use rrtformer::map::values::occupancy_to_cost;
use serde_json::{json, Value};

/// 40 × 20 cells at 0.5 m; a band of `value` over columns 18–21, rows
/// 0–11, so the way round it is over its top (y > 6 m).
fn band_map(value: i64) -> Value {
    let (w, h) = (40, 20);
    let cells: Vec<i64> = (0..w * h)
        .map(|i| {
            if (18..22).contains(&(i % w)) && i / w < 12 {
                value
            } else {
                0
            }
        })
        .collect();
    json!({"format": "grid", "size": [w, h], "resolution": 0.5, "cells": cells})
}

fn plan(map: Value, params: Value) -> PlanResponse {
    let req: PlanRequest = serde_json::from_value(json!({
        "map": map, "start": [1.0, 2.0], "goal": [19.0, 2.0],
        "planner": "informed_rrt_star", "params": params
    }))
    .unwrap();
    let r = execute(&req, &PlanContext::default()).unwrap().response;
    assert_eq!(r.status, PlanStatus::Solved);
    r
}

fn band_fraction() -> f64 {
    f64::from(occupancy_to_cost(60)) / 252.0
}

#[test]
fn a_cost_band_is_avoided_with_a_weight_and_crossed_without() {
    let params =
        |w: f64| json!({"seed": 5, "max_iterations": 20000, "max_time_ms": 5000, "cost_weight": w});
    let around = plan(band_map(60), params(10.0));
    assert_eq!(around.max_cell_cost, Some(0.0), "goes round the band");
    assert!(around.path.iter().any(|p| p[1] > 6.0));
    let across = plan(band_map(60), params(0.0));
    assert!((across.max_cell_cost.unwrap() - band_fraction()).abs() < 1e-12);
    assert!(across.length.unwrap() < around.length.unwrap());
    // The objective is the length alone at weight 0 …
    assert_eq!(across.cost, across.length);
    // … and length + weight × ∫ c ds otherwise, as the validator measured.
    let l = around.length.unwrap();
    assert!((around.cost.unwrap() - (l + 10.0 * around.mean_cell_cost.unwrap() * l)).abs() < 1e-9);
    // Crossing with the weight on costs what the band says.
    let heavy = plan(band_map(60), params(0.5));
    let l = heavy.length.unwrap();
    let integral = heavy.mean_cell_cost.unwrap() * l;
    assert!((heavy.cost.unwrap() - (l + 0.5 * integral)).abs() < 1e-9);
    assert!(integral > 0.0, "a light weight still crosses");
}

#[test]
fn cost_weight_zero_plans_exactly_as_a_map_without_costs() {
    let params = json!({"seed": 11, "max_iterations": 3000, "cost_weight": 0.0});
    let with_costs = plan(band_map(60), params.clone());
    let without = plan(band_map(0), json!({"seed": 11, "max_iterations": 3000}));
    assert_eq!(with_costs.path, without.path);
    assert_eq!(with_costs.cost, without.cost);
    assert_eq!(
        with_costs.stats.cost_history.len(),
        without.stats.cost_history.len()
    );
}

#[test]
fn a_nav2_costmap_plans_round_its_costs_and_through_its_free_cells() {
    // The same band as a Nav2 costmap (cost 200), with a lethal cell row
    // and unknown cells in a corner.
    let (w, h) = (40usize, 20usize);
    let data: Vec<u8> = (0..w * h)
        .map(|i| match (i % w, i / w) {
            (18..=21, y) if y < 12 => 200,
            (x, 15) if x < 30 => 254,
            (x, y) if x > 36 && y > 17 => 255,
            _ => 0,
        })
        .collect();
    let map = json!({"format": "costmap", "header": {"frame_id": "map"},
        "metadata": {"resolution": 0.5, "size_x": w, "size_y": h,
                     "origin": {"position": {"x": 0.0, "y": 0.0}}},
        "data": data});
    let r = plan(
        map.clone(),
        json!({"seed": 2, "max_iterations": 20000, "max_time_ms": 5000, "cost_weight": 10.0}),
    );
    // With the weight the path goes between the band's top (6 m) and the
    // lethal row (7.5 m), through the band when the weight is 0.
    assert_eq!(r.max_cell_cost, Some(0.0));
    let r0 = plan(
        map,
        json!({"seed": 2, "max_iterations": 3000, "cost_weight": 0.0}),
    );
    assert!((r0.max_cell_cost.unwrap() - 200.0 / 252.0).abs() < 1e-12);
}

#[test]
fn the_inflation_layer_keeps_paths_off_obstacles() {
    // A 1-cell wall at x = 10 m with a gap at the top; the straight way
    // past its end hugs it.
    let (w, h) = (40, 20);
    let cells: Vec<i64> = (0..w * h)
        .map(|i| if i % w == 20 && i / w < 14 { 100 } else { 0 })
        .collect();
    let map = json!({"format": "grid", "size": [w, h], "resolution": 0.5, "cells": cells});
    let clearance = |r: &PlanResponse| {
        // Distance from the path to the wall's top end (10.25, 7.0).
        r.path
            .windows(2)
            .map(|s| point_segment_distance([10.25, 7.0], &s[0], &s[1]))
            .fold(f64::INFINITY, f64::min)
    };
    let plain = plan(
        map.clone(),
        json!({"seed": 4, "max_iterations": 20000, "max_time_ms": 5000}),
    );
    assert_eq!(plain.max_cell_cost, Some(0.0));
    let inflated = plan(
        map,
        json!({"seed": 4, "max_iterations": 20000, "max_time_ms": 5000,
               "inflation_radius": 2.0, "cost_scaling_factor": 2.0, "cost_weight": 5.0}),
    );
    assert!(
        inflated.max_cell_cost.unwrap() > 0.0,
        "the layer adds costs near the wall"
    );
    assert!(
        clearance(&inflated) > clearance(&plain) + 0.2,
        "{} vs {}",
        clearance(&inflated),
        clearance(&plain)
    );
}

fn point_segment_distance(p: [f64; 2], a: &[f64], b: &[f64]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a[0] + t * dx - p[0]).powi(2) + (a[1] + t * dy - p[1]).powi(2)).sqrt()
}
