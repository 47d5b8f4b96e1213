//! The planners a request can name, and how each is assembled from the
//! planning core's parts. New planners (the learned sampler) register here;
//! the core planner does not change.

use super::problem::{ApiError, ErrorCode};

/// A planner a request can ask for by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::IntoStaticStr)]
#[strum(serialize_all = "snake_case")]
pub enum PlannerKind {
    /// RRT* with goal-biased uniform sampling.
    RrtStar,
    /// Informed RRT*: RRT* with informed sampling and pruning.
    InformedRrtStar,
    /// RRT* whose sampler is the learned Transformer (RRT*former), mixed
    /// with uniform samples at `uniform_ratio`.
    RrtStarFormer,
}

/// Nav2's stock `planner_id` (the `GridBased` plugin of its default
/// configuration): a request that names it gets the default planner
/// (`PlanRequest::planner_name`).
pub const NAV2_DEFAULT_PLANNER_ID: &str = "GridBased";

impl PlannerKind {
    /// Every planner, in listing order.
    pub const ALL: [PlannerKind; 3] = [
        PlannerKind::RrtStarFormer,
        PlannerKind::RrtStar,
        PlannerKind::InformedRrtStar,
    ];

    /// The default when a request names no planner and a learned model for
    /// the map's dimension is loaded: `rrt_star_former`, by measurement. In
    /// the benchmark suite (`rrtformer bench --suite --scenes 40`,
    /// docs/benchmarks.md), engaged after 500 iterations with draws down
    /// the cost-to-go guide, it took 0.07–0.83 × `rrt_star`'s median
    /// first-solution time on every hard family (mazes 0.07, 3D gaps 0.20,
    /// gaps 0.30, large maps 0.42, rooms 0.47, cost maps 0.55, aisles 0.56,
    /// the trap round the goal 0.83) and 0.72 on the real nav2 maps, with
    /// 100 % success at 1 s and more plans solved by 50 ms, and 1.00–1.06 ×
    /// (the spread of identical runs: it rarely engages there) on the
    /// `paper2d` families, `paper3d` and the trap round the start.
    /// `informed_rrt_star` ties with `rrt_star` to the first solution (it
    /// is the same search until then).
    pub const DEFAULT: PlannerKind = PlannerKind::RrtStarFormer;

    /// The default when no learned model for the map's dimension is loaded.
    pub const FALLBACK_DEFAULT: PlannerKind = PlannerKind::RrtStar;

    /// The request name: the variant in snake case (`rrt_star`,
    /// `informed_rrt_star`, `rrt_star_former`).
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            PlannerKind::RrtStar => "RRT* with goal-biased uniform sampling",
            PlannerKind::InformedRrtStar => {
                "Informed RRT*: samples the prolate hyperspheroid of the best cost and prunes the tree"
            }
            PlannerKind::RrtStarFormer => {
                "RRT*former: RRT* sampling from a learned Transformer (ONNX) mixed with uniform samples at uniform_ratio"
            }
        }
    }

    /// Whether the planner samples the informed set and prunes.
    pub fn informed(self) -> bool {
        matches!(self, PlannerKind::InformedRrtStar)
    }

    /// Whether the planner needs a learned model.
    pub fn learned(self) -> bool {
        matches!(self, PlannerKind::RrtStarFormer)
    }

    /// The planner for a request's `planner` field: the named one, or, when
    /// none is named, [`Self::DEFAULT`] if `learned_available` (a model for
    /// the map's dimension is loaded) and [`Self::FALLBACK_DEFAULT`]
    /// otherwise. The response's `planner` field always names the one that
    /// ran.
    ///
    /// # Errors
    /// `UNKNOWN_PLANNER` listing the known names.
    pub fn resolve(name: Option<&str>, learned_available: bool) -> Result<Self, ApiError> {
        match name {
            Some(name) => Self::from_name(name),
            None if learned_available => Ok(Self::DEFAULT),
            None => Ok(Self::FALLBACK_DEFAULT),
        }
    }

    /// Looks a planner up by name.
    ///
    /// # Errors
    /// `UNKNOWN_PLANNER` listing the known names.
    pub fn from_name(name: &str) -> Result<Self, ApiError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let known: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
                ApiError::new(
                    ErrorCode::UnknownPlanner,
                    format!(
                        "unknown planner {name:?}; known planners: {}",
                        known.join(", ")
                    ),
                )
            })
    }
}

/// One request parameter as `GET /v1/planners` lists it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, utoipa::ToSchema)]
pub struct ParameterSpec {
    /// The key in `params`.
    pub name: &'static str,
    /// JSON type: `number`, `integer` or `boolean`.
    pub r#type: &'static str,
    /// The default, as text (some depend on the map).
    pub default: &'static str,
    /// Smallest accepted value, if bounded.
    #[schema(required = true)]
    pub minimum: Option<f64>,
    /// Largest accepted value, if bounded.
    #[schema(required = true)]
    pub maximum: Option<f64>,
    /// What it does.
    pub description: &'static str,
}

/// The parameters `kind` takes.
pub fn parameters_of(kind: PlannerKind) -> Vec<ParameterSpec> {
    let mut all = parameters();
    if kind.learned() {
        all.push(ParameterSpec {
            name: "uniform_ratio",
            r#type: "number",
            default: "0.5",
            minimum: Some(0.0),
            maximum: Some(1.0),
            description: "probability α of a uniform sample instead of a learned one \
                          (rrt_star_former only; 1 = plain RRT*, no inference)",
        });
        all.push(ParameterSpec {
            name: "engage_after",
            r#type: "integer",
            default: "500",
            minimum: Some(0.0),
            maximum: None,
            description: "iterations without a solution before the model engages; until then \
                          plain goal-biased RRT* with no inference (rrt_star_former only; \
                          0 = from the first sample)",
        });
        all.push(ParameterSpec {
            name: "inference_lag",
            r#type: "integer",
            default: "320",
            minimum: Some(0.0),
            maximum: None,
            description: "iterations between a prediction's request to the inference thread \
                          and its use (uniform samples meanwhile; rrt_star_former only; \
                          0 = on the planner's thread, waiting for every call)",
        });
        all.push(ParameterSpec {
            name: "guided_draws",
            r#type: "boolean",
            default: "true",
            minimum: None,
            maximum: None,
            description: "while a prediction is on its way, learned draws walk one training \
                          step down the cost-to-go guide instead of sampling uniformly \
                          (rrt_star_former only; false = the model alone)",
        });
        all.push(ParameterSpec {
            name: "engage_on_stall",
            r#type: "boolean",
            default: "true",
            minimum: None,
            maximum: None,
            description: "2D maps: also engage before engage_after once the tree stalls near \
                          the goal (from iteration 150, 100 iterations without a node half a \
                          step nearer while the nearest is within 0.7 x the start-goal \
                          distance; rrt_star_former only; false = at engage_after alone)",
        });
    }
    all
}

/// The parameters every RRT*-family planner takes.
pub fn parameters() -> Vec<ParameterSpec> {
    let p = |name, r#type, default, minimum, maximum, description| ParameterSpec {
        name,
        r#type,
        default,
        minimum,
        maximum,
        description,
    };
    vec![
        p(
            "step_size",
            "number",
            "4 × map resolution",
            Some(0.0),
            None,
            "maximum steering step, world units (exclusive minimum)",
        ),
        p(
            "goal_tolerance",
            "number",
            "step_size",
            Some(0.0),
            None,
            "goal region radius, world units; the final edge must be free",
        ),
        p(
            "goal_bias",
            "number",
            "0.05",
            Some(0.0),
            Some(1.0),
            "probability of sampling the goal",
        ),
        p(
            "max_time_ms",
            "number",
            "200",
            Some(0.0),
            Some(super::request::MAX_TIME_MS_LIMIT),
            "time budget (capped by the service's max_time_ms)",
        ),
        p(
            "max_iterations",
            "integer",
            "none",
            Some(1.0),
            None,
            "cap on sampler calls",
        ),
        p(
            "stop_on_first_solution",
            "boolean",
            "false",
            None,
            None,
            "stop at the first solution instead of improving until the budget ends",
        ),
        p(
            "robot_radius",
            "number",
            "0",
            Some(0.0),
            None,
            "obstacles are inflated by this, world units",
        ),
        p(
            "occupied_threshold",
            "integer",
            "65",
            Some(0.0),
            Some(100.0),
            "cell values at or above this are obstacles (1 for binary maps)",
        ),
        p(
            "allow_unknown",
            "boolean",
            "false",
            None,
            None,
            "treat unknown cells (-1, or 255 in a costmap) as free at cost 0",
        ),
        p(
            "cost_weight",
            "number",
            "2",
            Some(0.0),
            Some(super::request::MAX_COST_WEIGHT),
            "path cost = length + cost_weight × ∫ cell cost ds (cell cost 0–1 of the \
             worst free cell); 0 = length only",
        ),
        p(
            "lethal_threshold",
            "integer",
            "253",
            Some(1.0),
            Some(255.0),
            "costmap maps: values at or above this are obstacles",
        ),
        p(
            "inflation_radius",
            "number",
            "0",
            Some(0.0),
            None,
            "Nav2 inflation layer: cells this close to an obstacle get decaying costs, \
             world units (0 = none)",
        ),
        p(
            "cost_scaling_factor",
            "number",
            "10",
            Some(0.0),
            None,
            "Nav2 inflation layer: cost = 252·exp(−factor·(d − robot_radius))",
        ),
        p(
            "smooth",
            "boolean",
            "false",
            None,
            None,
            "shortcut the path after planning",
        ),
        p(
            "seed",
            "integer",
            "random, echoed",
            Some(0.0),
            None,
            "RNG seed",
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_names_are_the_wire_names_and_round_trip() {
        let names = PlannerKind::ALL.map(PlannerKind::name);
        assert_eq!(names, ["rrt_star_former", "rrt_star", "informed_rrt_star"]);
        for kind in PlannerKind::ALL {
            assert_eq!(PlannerKind::from_name(kind.name()), Ok(kind));
        }
        let err = PlannerKind::from_name("RRTstar").unwrap_err();
        assert_eq!(err.code, ErrorCode::UnknownPlanner);
        assert!(err
            .detail
            .contains("rrt_star_former, rrt_star, informed_rrt_star"));
    }
}
