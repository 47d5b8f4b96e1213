//! [`SessionError`]: why a session could not be opened or a batch was not
//! applied, typed. The HTTP edge maps it onto the problem codes.

use crate::engine::EngineError;
use crate::map::MapError;

/// Why [`super::AnySession::open`] or an `apply` failed; the session is
/// unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SessionError {
    /// The engine refused or failed the first plan or a re-plan (a bad
    /// request, map or parameter; a learned model that cannot run; a path
    /// the validator rejects). A blocked robot or goal during a re-plan is
    /// not an error (the plan is blocked instead).
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// `replan_time_ms` is not a positive finite number.
    #[error("replan_time_ms must be a positive finite number, got {0}")]
    InvalidReplanTime(f64),
    /// A batch holds more updates than allowed.
    #[error("a batch may hold at most {max} updates, got {got}")]
    BatchTooLarge {
        /// The limit.
        max: usize,
        /// Updates in the batch.
        got: usize,
    },
    /// Update `index` of the batch is invalid (nothing was applied).
    #[error("updates[{index}]: {detail}")]
    InvalidUpdate {
        /// Its index in the batch.
        index: usize,
        /// What is wrong with it.
        detail: String,
    },
    /// The edited obstacle set could not be rasterised (not expected:
    /// every shape was checked when it was added).
    #[error("obstacles: {0}")]
    Obstacles(MapError),
    /// Bringing the map up to date ran out of the update's time budget or
    /// was cancelled (nothing was applied).
    #[error("{0}")]
    MapWork(MapError),
}

/// Update `index` is invalid because of `detail`.
pub(super) fn invalid_update(index: usize, detail: impl std::fmt::Display) -> SessionError {
    SessionError::InvalidUpdate {
        index,
        detail: detail.to_string(),
    }
}
