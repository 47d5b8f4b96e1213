//! The planners a request can name, and how each is assembled from the
//! planning core's parts. New planners (the learned sampler) register here;
//! the core planner does not change.

use super::problem::{ApiError, ErrorCode};

/// A planner a request can ask for by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// RRT* with goal-biased uniform sampling.
    RrtStar,
    /// Informed RRT*: RRT* with informed sampling and pruning.
    InformedRrtStar,
}

impl PlannerKind {
    /// Every planner, in listing order.
    pub const ALL: [PlannerKind; 2] = [PlannerKind::RrtStar, PlannerKind::InformedRrtStar];

    /// The default when a request names none.
    pub const DEFAULT: PlannerKind = PlannerKind::RrtStar;

    /// The request name.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::RrtStar => "rrt_star",
            PlannerKind::InformedRrtStar => "informed_rrt_star",
        }
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            PlannerKind::RrtStar => "RRT* with goal-biased uniform sampling",
            PlannerKind::InformedRrtStar => {
                "Informed RRT*: samples the prolate hyperspheroid of the best cost and prunes the tree"
            }
        }
    }

    /// Whether the planner samples the informed set and prunes.
    pub fn informed(self) -> bool {
        matches!(self, PlannerKind::InformedRrtStar)
    }

    /// Looks a planner up by name (`None` → the default).
    ///
    /// # Errors
    /// `UNKNOWN_PLANNER` listing the known names.
    pub fn from_name(name: Option<&str>) -> Result<Self, ApiError> {
        let Some(name) = name else {
            return Ok(Self::DEFAULT);
        };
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
