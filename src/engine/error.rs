//! [`EngineError`]: why a plan could not be made, typed, and its one
//! mapping onto the wire's problem codes.

use crate::api::problem::{ApiError, ErrorCode};
use crate::validate::PathDefect;

/// Which end of the query a check is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

impl End {
    fn name(self) -> &'static str {
        match self {
            End::Start => "start",
            End::Goal => "goal",
        }
    }
}

/// What a blocked start or goal touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// An occupied cell of the map as sent.
    Obstacle,
    /// A cell of the map inflated by the robot radius (it may be free in
    /// the map as sent).
    Inflated,
    /// A cell sent as unknown (−1), which is an obstacle unless
    /// `allow_unknown`.
    Unknown,
}

/// Why the engine refused or failed a plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The request was rejected while it was parsed (bad map, parameter,
    /// planner name, dimension); the code and detail are the parser's.
    #[error("{0}")]
    Rejected(ApiError),
    /// A query end is not strictly inside the map.
    #[error("{} {point:?} is not inside the map bounds {bounds}", .end.name())]
    OutsideMap {
        /// Which end.
        end: End,
        /// The point, world coordinates.
        point: Vec<f64>,
        /// The map's world bounds, for the message.
        bounds: String,
    },
    /// A query end touches a blocked cell.
    #[error("{} {point:?} {}", .end.name(), blocked_detail(*.blocker))]
    Blocked {
        /// Which end.
        end: End,
        /// The point, world coordinates.
        point: Vec<f64>,
        /// What it touches.
        blocker: Blocker,
    },
    /// The learned planner was asked for and cannot run (no model for the
    /// dimension, or inference failed): never a silent fall-back.
    #[error("{0}")]
    ModelUnavailable(String),
    /// The planner produced a path the independent validator rejects: a bug,
    /// and the path is never returned.
    #[error("planner produced an invalid path: {0}")]
    InvalidPath(PathDefect),
}

fn blocked_detail(blocker: Blocker) -> &'static str {
    match blocker {
        Blocker::Obstacle => "touches an obstacle cell",
        Blocker::Inflated => "touches an obstacle cell (after inflating obstacles by robot_radius)",
        Blocker::Unknown => {
            "is on an unknown cell (-1), which counts as an obstacle; set allow_unknown to \
             plan through unknown space"
        }
    }
}

impl From<ApiError> for EngineError {
    fn from(e: ApiError) -> Self {
        EngineError::Rejected(e)
    }
}

impl From<EngineError> for ApiError {
    fn from(e: EngineError) -> Self {
        let code = match &e {
            EngineError::Rejected(api) => return api.clone(),
            EngineError::OutsideMap {
                end: End::Start, ..
            } => ErrorCode::StartOutsideMap,
            EngineError::OutsideMap { end: End::Goal, .. } => ErrorCode::GoalOutsideMap,
            EngineError::Blocked {
                end: End::Start, ..
            } => ErrorCode::StartOccupied,
            EngineError::Blocked { end: End::Goal, .. } => ErrorCode::GoalOccupied,
            EngineError::ModelUnavailable(_) => ErrorCode::ModelUnavailable,
            EngineError::InvalidPath(_) => ErrorCode::Internal,
        };
        ApiError::new(code, e.to_string())
    }
}
