//! [`PlanContext`]: what the caller (CLI, service, session, benchmark)
//! brings to every plan — limits, the loaded models, cancellation — as
//! opposed to what the request asks for.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use super::map_store::{MapStore, Owner};
use crate::learned::ModelRegistry;
use crate::map::{MapLimits, WorkBudget};

/// The caller's side of a plan: limits it imposes, the models it loaded and
/// how it cancels.
#[derive(Debug, Clone, Default)]
pub struct PlanContext {
    /// Map size limits.
    pub map: MapLimits,
    /// Upper bound on `max_time_ms`.
    pub max_time_ms_cap: Option<f64>,
    /// Raised to cancel the run early.
    pub cancel: Option<Arc<AtomicBool>>,
    /// When the whole request must be done: set by [`super::execute`] from
    /// `max_time_ms` when the request starts, so that building the map and
    /// planning share one budget (planning stops at it with `time_budget`).
    pub deadline: Option<Instant>,
    /// Keep the tree's edges in [`super::PlanRun::tree_edges`] (for drawing).
    pub keep_tree: bool,
    /// The learned models (`rrt_star_former`); `None` → that planner
    /// answers `MODEL_UNAVAILABLE` and the default planner is `rrt_star`.
    pub models: Option<Arc<ModelRegistry>>,
    /// Reuse encoder features of maps seen before (the service); benchmarks
    /// leave it off so every run pays for its encoder.
    pub cache_features: bool,
    /// The stored maps `{"id": …}` maps are read from (the service);
    /// `None` answers such maps `MAP_NOT_FOUND`.
    pub maps: Option<Arc<MapStore>>,
    /// Whose stored maps the request may name.
    pub owner: Owner,
}

impl PlanContext {
    /// The budget that bounds building a map: this context's deadline and
    /// cancellation flag.
    pub fn work_budget(&self) -> WorkBudget<'_> {
        WorkBudget::new(self.deadline, self.cancel.as_deref())
    }

    /// Whether a learned model for `dim`-dimensional maps is loaded.
    pub fn learned_available(&self, dim: usize) -> bool {
        self.models
            .as_ref()
            .is_some_and(|m| m.for_dim(dim).is_some())
    }
}
