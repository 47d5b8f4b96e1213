//! Composable termination conditions (OMPL's `PlannerTerminationCondition`).
//!
//! A planner stops at the first condition that holds: time budget, iteration
//! cap, node cap, first solution, cost threshold, or an external cancellation flag
//! (set by a server on shutdown or client disconnect).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Why planning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum StopReason {
    /// The time budget ran out.
    TimeBudget,
    /// The iteration cap was reached.
    MaxIterations,
    /// The tree reached its node cap (a memory bound).
    MaxNodes,
    /// A first solution was found and `stop_on_first_solution` was set.
    FirstSolution,
    /// A solution at or below the cost threshold was found.
    CostThreshold,
    /// The cancellation flag was raised.
    Cancelled,
    /// The start and goal are not joined by free cells, so no path exists:
    /// found before planning (`map::connectivity`), the planner did not run.
    NoValidPath,
}

impl StopReason {
    /// The stable snake_case name (as serialised, e.g. `time_budget`).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// Any-of combination of stopping rules; the default never stops.
#[derive(Debug, Clone, Default)]
pub struct Termination {
    /// Wall-clock budget from the start of planning.
    pub time_budget: Option<Duration>,
    /// Maximum sampler calls.
    pub max_iterations: Option<u64>,
    /// Maximum tree size (bounds memory on long runs over large maps).
    pub max_nodes: Option<usize>,
    /// Stop as soon as any solution exists.
    pub stop_on_first_solution: bool,
    /// Stop once the best cost is at or below this.
    pub cost_threshold: Option<f64>,
    /// External cancellation.
    pub cancel: Option<Arc<AtomicBool>>,
    /// An absolute deadline (the caller's whole budget, when work before
    /// planning already used part of it); reported as
    /// [`StopReason::TimeBudget`].
    pub deadline: Option<Instant>,
}

impl Termination {
    /// A pure time budget.
    pub fn after(budget: Duration) -> Self {
        Self {
            time_budget: Some(budget),
            ..Self::default()
        }
    }

    /// Adds an iteration cap.
    pub fn with_max_iterations(mut self, n: Option<u64>) -> Self {
        self.max_iterations = n;
        self
    }

    /// Adds a node cap.
    pub fn with_max_nodes(mut self, n: Option<usize>) -> Self {
        self.max_nodes = n;
        self
    }

    /// Stops at the first solution when `yes`.
    pub fn stop_on_first_solution(mut self, yes: bool) -> Self {
        self.stop_on_first_solution = yes;
        self
    }

    /// Adds a cancellation flag.
    pub fn with_cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// Adds an absolute deadline.
    pub fn with_deadline(mut self, deadline: Instant) -> Self {
        self.deadline = Some(deadline);
        self
    }

    /// Whether to stop now, and why.
    pub fn check(
        &self,
        started: Instant,
        iterations: u64,
        nodes: usize,
        best_cost: Option<f64>,
    ) -> Option<StopReason> {
        if let Some(flag) = &self.cancel {
            if flag.load(Ordering::Relaxed) {
                return Some(StopReason::Cancelled);
            }
        }
        if let Some(best) = best_cost {
            if self.stop_on_first_solution {
                return Some(StopReason::FirstSolution);
            }
            if self.cost_threshold.is_some_and(|t| best <= t) {
                return Some(StopReason::CostThreshold);
            }
        }
        if self.max_iterations.is_some_and(|m| iterations >= m) {
            return Some(StopReason::MaxIterations);
        }
        if self.max_nodes.is_some_and(|m| nodes >= m) {
            return Some(StopReason::MaxNodes);
        }
        if self.time_budget.is_some() || self.deadline.is_some() {
            let now = Instant::now();
            let over_budget = self
                .time_budget
                .is_some_and(|b| now.saturating_duration_since(started) >= b);
            if over_budget || self.deadline.is_some_and(|d| now >= d) {
                return Some(StopReason::TimeBudget);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serialised_form() {
        for r in [
            StopReason::TimeBudget,
            StopReason::MaxIterations,
            StopReason::MaxNodes,
            StopReason::FirstSolution,
            StopReason::CostThreshold,
            StopReason::Cancelled,
        ] {
            assert_eq!(serde_json::to_value(r).unwrap(), r.name());
        }
    }

    #[test]
    fn conditions_combine_as_any_of() {
        let start = Instant::now();
        let t = Termination::default().with_max_iterations(Some(10));
        assert_eq!(t.check(start, 9, 1, None), None);
        assert_eq!(t.check(start, 10, 1, None), Some(StopReason::MaxIterations));
        let n = Termination::default().with_max_nodes(Some(5));
        assert_eq!(n.check(start, 100, 4, None), None);
        assert_eq!(n.check(start, 100, 5, None), Some(StopReason::MaxNodes));
        let t = t.stop_on_first_solution(true);
        assert_eq!(
            t.check(start, 1, 1, Some(3.0)),
            Some(StopReason::FirstSolution)
        );
        let flag = Arc::new(AtomicBool::new(false));
        let t = Termination::after(Duration::from_secs(60)).with_cancel(flag.clone());
        assert_eq!(t.check(start, 0, 1, None), None);
        flag.store(true, Ordering::Relaxed);
        assert_eq!(t.check(start, 0, 1, None), Some(StopReason::Cancelled));
        let t = Termination::after(Duration::ZERO);
        assert_eq!(t.check(start, 0, 1, None), Some(StopReason::TimeBudget));
    }
}
