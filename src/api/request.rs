//! The plan request and its parameters, as JSON DTOs, and their validation
//! into domain values ("parse, don't validate": past [`PlanParams::resolve`]
//! nothing re-checks).

use serde::{Deserialize, Serialize};

use super::integral;
use super::map_spec::MapSpec;
use super::nav_path::OutputFormat;
use super::planners::NAV2_DEFAULT_PLANNER_ID;
use super::pose::Position;
use super::problem::{ApiError, ErrorCode};

/// `POST /v1/plan` body and `rrtformer plan` input.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// The map, in one of the supported formats.
    pub map: MapSpec,
    /// Start: world coordinates (2 or 3 numbers, matching the map), or a
    /// `geometry_msgs/PoseStamped` in the map's frame.
    #[schema(example = json!([2.5, 2.5]))]
    pub start: Position,
    /// Goal, like `start`.
    #[schema(example = json!([17.5, 2.5]))]
    pub goal: Position,
    /// Planner name; see `GET /v1/planners`. Also accepted as `planner_id`
    /// (Nav2's `ComputePathToPose` field); `GridBased` (Nav2's default
    /// planner id) or an empty name means the default planner.
    #[serde(default, alias = "planner_id")]
    #[schema(example = "rrt_star")]
    pub planner: Option<String>,
    /// Optional parameters; every one has a documented default.
    #[serde(default, deserialize_with = "params_object")]
    pub params: PlanParams,
    /// `nav_msgs/Path` also returns the path as a ROS `nav_msgs/Path` in
    /// `ros_path` (the map's frame, one pose per cell, headings along the
    /// path). Default `path`: the point array only. `POST /v1/plan` only
    /// (sessions ignore it).
    #[serde(default, skip_serializing_if = "is_default_output")]
    pub output: OutputFormat,
    /// Also return the planner's final tree in `tree` (for drawing, e.g.
    /// by the viewer). Default false. `POST /v1/plan` only.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub include_tree: bool,
}

fn is_default_output(o: &OutputFormat) -> bool {
    *o == OutputFormat::Path
}

/// `params` as a JSON object only: serde's derive would also take a
/// struct written as an array (`"params": [null, null]`), which the schema
/// does not allow.
fn params_object<'de, D: serde::Deserializer<'de>>(d: D) -> Result<PlanParams, D::Error> {
    struct ParamsVisitor;

    impl<'de> serde::de::Visitor<'de> for ParamsVisitor {
        type Value = PlanParams;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("params as an object")
        }

        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<PlanParams, A::Error> {
            PlanParams::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }

    d.deserialize_map(ParamsVisitor)
}

impl PlanRequest {
    /// The request without its map.
    pub fn query(&self) -> PlanQuery<'_> {
        PlanQuery {
            start: &self.start,
            goal: &self.goal,
            planner: self.planner.as_deref(),
            params: &self.params,
            output: self.output,
        }
    }

    /// See [`PlanQuery::planner_name`].
    pub fn planner_name(&self) -> Option<&str> {
        self.query().planner_name()
    }

    /// The start and goal coordinates for a `dim`-dimensional map, once
    /// both are known to be in the map's frame.
    ///
    /// # Errors
    /// `FRAME_MISMATCH` naming the end and both frames.
    pub fn ends(&self, dim: usize) -> Result<(Vec<f64>, Vec<f64>), ApiError> {
        self.query().ends_in(dim, self.map.frame_id())
    }
}

/// What a plan asks for besides its map: a [`PlanRequest`]'s fields, or
/// one query of a batch.
#[derive(Debug, Clone, Copy)]
pub struct PlanQuery<'a> {
    /// Start.
    pub start: &'a Position,
    /// Goal.
    pub goal: &'a Position,
    /// The planner name as sent.
    pub planner: Option<&'a str>,
    /// Parameters.
    pub params: &'a PlanParams,
    /// Output shape.
    pub output: OutputFormat,
}

impl<'a> PlanQuery<'a> {
    /// The planner the query names: `None` for the default, which also
    /// covers Nav2's stock `planner_id` `GridBased` and an empty name
    /// (Nav2's "the only planner").
    pub fn planner_name(&self) -> Option<&'a str> {
        self.planner
            .filter(|n| !n.is_empty() && *n != NAV2_DEFAULT_PLANNER_ID)
    }

    /// The start and goal coordinates for a `dim`-dimensional map in frame
    /// `map_frame`, once both are known to be in it.
    ///
    /// # Errors
    /// `FRAME_MISMATCH` naming the end and both frames.
    pub fn ends_in(&self, dim: usize, map_frame: &str) -> Result<(Vec<f64>, Vec<f64>), ApiError> {
        for (name, end) in [("start", self.start), ("goal", self.goal)] {
            end.check_frame(map_frame).map_err(|frame| {
                ApiError::new(
                    ErrorCode::FrameMismatch,
                    format!(
                        "{name} is in frame {frame:?} but the map is in {map_frame:?}; \
                         transform it into the map's frame (or leave header.frame_id empty)"
                    ),
                )
            })?;
        }
        Ok((self.start.coords(dim), self.goal.coords(dim)))
    }
}

/// Planner parameters as sent; an absent key means "use the default".
/// Out-of-range values are answered with 422 `INVALID_PARAMETER`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanParams {
    /// Maximum edge length, world units. Default: 4 cells (4 × resolution).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0)]
    pub step_size: Option<f64>,
    /// Goal region radius, world units. Default: `step_size`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0)]
    pub goal_tolerance: Option<f64>,
    /// Probability of sampling the goal. Default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub goal_bias: Option<f64>,
    /// Time budget in milliseconds for the whole request: building the map
    /// (decoding, rasterising, inflating) counts against it, planning gets
    /// the rest. A map that uses it all up answers `BUDGET_EXCEEDED`.
    /// Default 200.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 3_600_000.0, example = 200)]
    pub max_time_ms: Option<f64>,
    /// Iteration cap (sampler calls). Default: none.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(minimum = 1)]
    pub max_iterations: Option<u64>,
    /// Stop at the first solution. Default false (anytime improvement).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_on_first_solution: Option<bool>,
    /// Robot radius, world units; obstacles are inflated by it. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0)]
    pub robot_radius: Option<f64>,
    /// Cell value (0–100) from which a cell is an obstacle. Default 65;
    /// use 1 for binary 0/1 maps.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(minimum = 0, maximum = 100)]
    pub occupied_threshold: Option<i64>,
    /// Treat unknown cells (−1; 255 in a `costmap`) as free at cost 0.
    /// Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allow_unknown: Option<bool>,
    /// Weight of the cell costs in the objective: a path costs its length
    /// plus `cost_weight` × ∫ c ds, with c the cost of the cell under it
    /// as a fraction of the worst free cell (ROS value 98–99, Nav2 cost
    /// 252). 0 plans for length alone. Default 2 (Nav2 Smac's
    /// `cost_travel_multiplier`). Maps without intermediate values have no
    /// costs and plan for length whatever the weight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1000.0, example = 2.0)]
    pub cost_weight: Option<f64>,
    /// `costmap` maps only: a cell with value ≥ this (1–255) is an
    /// obstacle. Default 253 (Nav2's inscribed cost); 254 lets the robot's
    /// centre enter inscribed cells.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(minimum = 1, maximum = 255)]
    pub lethal_threshold: Option<i64>,
    /// Nav2 inflation layer: free cells within this distance (world units,
    /// cell centre to obstacle cell centre) of an obstacle get the cost
    /// 252 · exp(−`cost_scaling_factor` · (d − `robot_radius`)), when that
    /// is higher than their own. Default 0 (no inflation costs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, example = 0.55)]
    pub inflation_radius: Option<f64>,
    /// Nav2 inflation layer: how fast the cost decays with distance, per
    /// world unit. Default 10 (Nav2's default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, example = 10.0)]
    pub cost_scaling_factor: Option<f64>,
    /// Shortcut the path after planning. Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smooth: Option<bool>,
    /// RNG seed. Default: a random seed, echoed in the response.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(example = 7)]
    pub seed: Option<u64>,
    /// `rrt_star_former` only: probability α of a uniform sample instead of
    /// a learned one. Default 0.5; 1 makes no inference calls.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub uniform_ratio: Option<f64>,
    /// `rrt_star_former` only: iterations without a solution before the
    /// model engages; until then the planner is plain goal-biased RRT* (no
    /// encoder, no inference). 0 engages from the first sample (the paper's
    /// behaviour). Default 500.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(minimum = 0, example = 500)]
    pub engage_after: Option<u64>,
    /// `rrt_star_former` only: the model runs on an inference thread beside
    /// the planner, and each prediction is used this many iterations after
    /// it was requested (uniform samples meanwhile; the planner waits only
    /// if the thread is slower). Iteration counts, not timing, decide, so a
    /// seed still gives the same plan. A map whose encoder features are not
    /// cached is encoded on that thread first, and its first prediction is
    /// used after three times the lag. 0 runs the encoder and the model on the
    /// planner's thread and waits for every call. Default 320.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "integral::option"
    )]
    #[schema(minimum = 0, example = 320)]
    pub inference_lag: Option<u64>,
    /// `rrt_star_former` only: while a prediction is on its way (concurrent
    /// inference), a learned draw walks one training step down the
    /// cost-to-go guide (the geodesic distance to the goal over the model's
    /// grid) from its node instead of sampling uniformly. Default true;
    /// false leaves those draws uniform (an ablation: the model alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guided_draws: Option<bool>,
    /// `rrt_star_former` only, 2D maps: also engage the model before
    /// `engage_after` when the tree stalls near the goal (from iteration 150,
    /// after 100 iterations that brought no node half a step nearer the goal
    /// while the nearest is within 0.7 × the start-to-goal distance of it).
    /// Default true; false engages at `engage_after` alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engage_on_stall: Option<bool>,
    /// Planning sessions only (`POST /v1/sessions`): the time budget of
    /// each re-plan after an update, ms. Default 50. Ignored by `/v1/plan`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, example = 50)]
    pub replan_time_ms: Option<f64>,
}

/// Default time budget.
pub const DEFAULT_MAX_TIME_MS: f64 = 200.0;
/// Default [`PlanParams::cost_weight`] (Nav2 Smac 2D's
/// `cost_travel_multiplier`).
pub const DEFAULT_COST_WEIGHT: f64 = 2.0;
/// Largest accepted [`PlanParams::cost_weight`].
pub const MAX_COST_WEIGHT: f64 = 1000.0;
/// Default [`PlanParams::cost_scaling_factor`] (Nav2's inflation layer).
pub const DEFAULT_COST_SCALING_FACTOR: f64 = 10.0;
/// Default goal bias.
pub const DEFAULT_GOAL_BIAS: f64 = 0.05;
/// Default α of `rrt_star_former` (the paper's best setting).
pub const DEFAULT_UNIFORM_RATIO: f64 = 0.5;
/// Default [`PlanParams::engage_after`] of `rrt_star_former`: most queries
/// that uniform sampling solves at all it solves within a few hundred
/// iterations (well under a millisecond), where a model cannot pay back
/// its encoder and first predictions.
pub const DEFAULT_ENGAGE_AFTER: u64 = 500;
/// Default [`PlanParams::inference_lag`] (see
/// `learned::sampler::DEFAULT_INFERENCE_LAG` for the measurement).
pub const DEFAULT_INFERENCE_LAG: u64 = 320;
/// Default step, in cells.
pub const DEFAULT_STEP_CELLS: f64 = 4.0;
/// Largest accepted time budget before any service cap (one hour).
pub const MAX_TIME_MS_LIMIT: f64 = 3_600_000.0;
/// Seeds are drawn below 2^53 so they survive a round trip through
/// JavaScript numbers.
pub const MAX_RANDOM_SEED: u64 = 1 << 53;

/// Validated parameters with defaults applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedParams {
    /// Step, world units.
    pub step_size: f64,
    /// Goal tolerance, world units.
    pub goal_tolerance: f64,
    /// Goal bias in [0, 1].
    pub goal_bias: f64,
    /// Time budget after any cap.
    pub max_time_ms: f64,
    /// Iteration cap.
    pub max_iterations: Option<u64>,
    /// Stop at the first solution.
    pub stop_on_first_solution: bool,
    /// Smooth afterwards.
    pub smooth: bool,
    /// Weight of the cell costs in the objective, in `[0, MAX_COST_WEIGHT]`.
    pub cost_weight: f64,
    /// The seed actually used.
    pub seed: u64,
    /// α of the learned sampler, in [0, 1].
    pub uniform_ratio: f64,
    /// Iterations without a solution before the learned sampler engages.
    pub engage_after: u64,
    /// See [`PlanParams::inference_lag`].
    pub inference_lag: u64,
    /// See [`PlanParams::guided_draws`].
    pub guided_draws: bool,
    /// See [`PlanParams::engage_on_stall`].
    pub engage_on_stall: bool,
    /// Run the learned sampler's model (always true from a request; false
    /// is the benchmark's guide-alone ablation,
    /// [`LearnedSamplerConfig::model_calls`](crate::learned::LearnedSamplerConfig::model_calls)).
    pub model_calls: bool,
}

fn invalid(detail: String) -> ApiError {
    ApiError::new(ErrorCode::InvalidParameter, detail)
}

fn positive(name: &str, v: f64) -> Result<f64, ApiError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(format!(
            "{name} must be a positive finite number, got {v}"
        )))
    }
}

fn non_negative(name: &str, v: f64) -> Result<f64, ApiError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(format!(
            "{name} must be a finite number ≥ 0, got {v}"
        )))
    }
}

impl PlanParams {
    /// Map-related options (thresholds, unknown, robot radius, inflation
    /// layer).
    ///
    /// # Errors
    /// `INVALID_PARAMETER` for a threshold out of its range or a negative
    /// or non-finite radius or scaling factor.
    pub fn map_options(&self) -> Result<crate::map::MapOptions, ApiError> {
        let defaults = crate::map::MapOptions::default();
        let occupied_threshold = match self.occupied_threshold {
            None => defaults.occupied_threshold,
            Some(t) if (0..=100).contains(&t) => t as i8,
            Some(t) => {
                return Err(invalid(format!(
                    "occupied_threshold must be in 0..=100, got {t}"
                )))
            }
        };
        let robot_radius = non_negative("robot_radius", self.robot_radius.unwrap_or(0.0))?;
        let lethal_cost = match self.lethal_threshold {
            None => defaults.lethal_cost,
            Some(t) if (1..=255).contains(&t) => t as u8,
            Some(t) => {
                return Err(invalid(format!(
                    "lethal_threshold must be in 1..=255, got {t}"
                )))
            }
        };
        let inflation_radius =
            non_negative("inflation_radius", self.inflation_radius.unwrap_or(0.0))?;
        let cost_scaling_factor = non_negative(
            "cost_scaling_factor",
            self.cost_scaling_factor
                .unwrap_or(DEFAULT_COST_SCALING_FACTOR),
        )?;
        Ok(crate::map::MapOptions {
            occupied_threshold,
            lethal_cost,
            allow_unknown: self.allow_unknown.unwrap_or(false),
            robot_radius,
            inflation: (inflation_radius > 0.0).then_some(crate::map::InflationLayer {
                radius: inflation_radius,
                cost_scaling_factor,
            }),
        })
    }

    /// Applies defaults for a map of the given resolution and checks ranges.
    /// `time_cap_ms` (a service's configured maximum) bounds the budget.
    ///
    /// # Errors
    /// `INVALID_PARAMETER` naming the first bad parameter.
    pub fn resolve(
        &self,
        resolution: f64,
        time_cap_ms: Option<f64>,
    ) -> Result<ResolvedParams, ApiError> {
        let step_size = positive(
            "step_size",
            self.step_size.unwrap_or(DEFAULT_STEP_CELLS * resolution),
        )?;
        let goal_tolerance = positive("goal_tolerance", self.goal_tolerance.unwrap_or(step_size))?;
        let goal_bias = self.goal_bias.unwrap_or(DEFAULT_GOAL_BIAS);
        if !(0.0..=1.0).contains(&goal_bias) {
            return Err(invalid(format!(
                "goal_bias must be in [0, 1], got {goal_bias}"
            )));
        }
        let mut max_time_ms = positive(
            "max_time_ms",
            self.max_time_ms.unwrap_or(DEFAULT_MAX_TIME_MS),
        )?;
        if max_time_ms > MAX_TIME_MS_LIMIT {
            return Err(invalid(format!(
                "max_time_ms must be at most {MAX_TIME_MS_LIMIT}, got {max_time_ms}"
            )));
        }
        if let Some(cap) = time_cap_ms {
            max_time_ms = max_time_ms.min(cap);
        }
        if self.max_iterations == Some(0) {
            return Err(invalid("max_iterations must be at least 1".into()));
        }
        let uniform_ratio = self.uniform_ratio.unwrap_or(DEFAULT_UNIFORM_RATIO);
        if !(0.0..=1.0).contains(&uniform_ratio) {
            return Err(invalid(format!(
                "uniform_ratio must be in [0, 1], got {uniform_ratio}"
            )));
        }
        let cost_weight = non_negative(
            "cost_weight",
            self.cost_weight.unwrap_or(DEFAULT_COST_WEIGHT),
        )?;
        if cost_weight > MAX_COST_WEIGHT {
            return Err(invalid(format!(
                "cost_weight must be at most {MAX_COST_WEIGHT}, got {cost_weight}"
            )));
        }
        let seed = match self.seed {
            Some(s) => s,
            None => rand::random::<u64>() % MAX_RANDOM_SEED,
        };
        Ok(ResolvedParams {
            step_size,
            goal_tolerance,
            goal_bias,
            max_time_ms,
            max_iterations: self.max_iterations,
            stop_on_first_solution: self.stop_on_first_solution.unwrap_or(false),
            smooth: self.smooth.unwrap_or(false),
            cost_weight,
            seed,
            uniform_ratio,
            engage_after: self.engage_after.unwrap_or(DEFAULT_ENGAGE_AFTER),
            inference_lag: self.inference_lag.unwrap_or(DEFAULT_INFERENCE_LAG),
            guided_draws: self.guided_draws.unwrap_or(true),
            engage_on_stall: self.engage_on_stall.unwrap_or(true),
            model_calls: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_must_be_an_object() {
        let req = |params: serde_json::Value| {
            serde_json::from_value::<PlanRequest>(serde_json::json!({
                "map": {"format": "grid", "size": [1, 1], "cells": [0]},
                "start": [0.5, 0.5], "goal": [0.5, 0.5], "params": params
            }))
        };
        assert_eq!(
            req(serde_json::json!({"seed": 3})).unwrap().params.seed,
            Some(3)
        );
        let e = req(serde_json::json!([null, null]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("params as an object"), "{e}");
        // Absent is the defaults.
        let none: PlanRequest = serde_json::from_value(serde_json::json!({
            "map": {"format": "grid", "size": [1, 1], "cells": [0]},
            "start": [0.5, 0.5], "goal": [0.5, 0.5]
        }))
        .unwrap();
        assert_eq!(none.params, PlanParams::default());
    }

    #[test]
    fn defaults_scale_with_resolution() {
        let r = PlanParams {
            seed: Some(3),
            ..PlanParams::default()
        }
        .resolve(0.05, None)
        .unwrap();
        assert!((r.step_size - 0.2).abs() < 1e-12);
        assert_eq!(r.goal_tolerance, r.step_size);
        assert_eq!(r.goal_bias, 0.05);
        assert_eq!(r.max_time_ms, 200.0);
        assert_eq!(r.seed, 3);
        let capped = PlanParams {
            max_time_ms: Some(50_000.0),
            ..PlanParams::default()
        }
        .resolve(1.0, Some(10_000.0))
        .unwrap();
        assert_eq!(capped.max_time_ms, 10_000.0);
        assert!(capped.seed < MAX_RANDOM_SEED);
    }

    #[test]
    fn bad_values_are_invalid_parameter() {
        let cases = [
            PlanParams {
                step_size: Some(0.0),
                ..Default::default()
            },
            PlanParams {
                step_size: Some(-1.0),
                ..Default::default()
            },
            PlanParams {
                goal_tolerance: Some(f64::INFINITY),
                ..Default::default()
            },
            PlanParams {
                goal_bias: Some(1.5),
                ..Default::default()
            },
            PlanParams {
                max_time_ms: Some(0.0),
                ..Default::default()
            },
            PlanParams {
                max_iterations: Some(0),
                ..Default::default()
            },
            PlanParams {
                uniform_ratio: Some(-0.1),
                ..Default::default()
            },
            PlanParams {
                uniform_ratio: Some(f64::NAN),
                ..Default::default()
            },
        ];
        for c in cases {
            assert_eq!(
                c.resolve(1.0, None).unwrap_err().code,
                ErrorCode::InvalidParameter,
                "{c:?}"
            );
        }
        let bad_map = [
            PlanParams {
                occupied_threshold: Some(101),
                ..Default::default()
            },
            PlanParams {
                robot_radius: Some(-0.1),
                ..Default::default()
            },
        ];
        for c in bad_map {
            assert_eq!(
                c.map_options().unwrap_err().code,
                ErrorCode::InvalidParameter
            );
        }
    }
}
