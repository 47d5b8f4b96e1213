//! Problem objects (RFC 9457 `application/problem+json`) with stable codes.
//!
//! Every rejected request, from the CLI or the HTTP service, carries one
//! [`ErrorCode`]; its string form is part of the public contract.

use serde::{Deserialize, Serialize};

use crate::map::MapError;

/// Stable, machine-readable error codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum ErrorCode {
    /// Malformed JSON, missing fields, wrong dimension.
    InvalidRequest,
    /// Size/cells mismatch, bad base64 or image, bad YAML fields.
    InvalidMap,
    /// More cells than the configured limit, or `obstacles` whose shapes
    /// cover more cells than `max_raster_cells`.
    MapTooLarge,
    /// The request's `max_time_ms` ran out while its map was being built
    /// (decoded, rasterised, inflated), before planning could start.
    BudgetExceeded,
    /// The start is not strictly inside the map.
    StartOutsideMap,
    /// The goal is not strictly inside the map.
    GoalOutsideMap,
    /// The start touches an (inflated) obstacle.
    StartOccupied,
    /// The goal touches an (inflated) obstacle.
    GoalOccupied,
    /// A `PoseStamped` start or goal names another frame than the map's.
    FrameMismatch,
    /// A parameter is out of range or not finite.
    InvalidParameter,
    /// The planner name is not known.
    UnknownPlanner,
    /// The body's media type or encoding is not supported (HTTP).
    UnsupportedMediaType,
    /// The body (or its decompressed form) exceeds the limit (HTTP).
    PayloadTooLarge,
    /// No such route or resource (HTTP).
    NotFound,
    /// The route exists but not for this method (HTTP).
    MethodNotAllowed,
    /// The planning queue is full; retry after `Retry-After` (HTTP).
    Overloaded,
    /// Missing or wrong API key (HTTP).
    Unauthorized,
    /// `rrt_star_former` was asked for but no learned model for the map's
    /// dimension is loaded (or its inference failed).
    ModelUnavailable,
    /// A session update is invalid (the detail names its index); nothing
    /// of the batch was applied.
    InvalidUpdate,
    /// The service holds its maximum number of planning sessions.
    TooManySessions,
    /// A session received updates faster than `max_update_rate`.
    RateLimited,
    /// No stored map has the id (never stored, deleted, or evicted).
    MapNotFound,
    /// The request named a stored map's digest and the map has changed.
    MapChanged,
    /// An `If-Match` / `If-None-Match` condition on a stored map failed.
    PreconditionFailed,
    /// A bug: details are in the log, not in the response.
    Internal,
}

impl ErrorCode {
    /// Every code, for documentation and tests.
    pub const ALL: [ErrorCode; 25] = [
        ErrorCode::InvalidRequest,
        ErrorCode::InvalidMap,
        ErrorCode::MapTooLarge,
        ErrorCode::BudgetExceeded,
        ErrorCode::StartOutsideMap,
        ErrorCode::GoalOutsideMap,
        ErrorCode::StartOccupied,
        ErrorCode::GoalOccupied,
        ErrorCode::FrameMismatch,
        ErrorCode::InvalidParameter,
        ErrorCode::UnknownPlanner,
        ErrorCode::UnsupportedMediaType,
        ErrorCode::PayloadTooLarge,
        ErrorCode::NotFound,
        ErrorCode::MethodNotAllowed,
        ErrorCode::Overloaded,
        ErrorCode::Unauthorized,
        ErrorCode::ModelUnavailable,
        ErrorCode::InvalidUpdate,
        ErrorCode::TooManySessions,
        ErrorCode::RateLimited,
        ErrorCode::MapNotFound,
        ErrorCode::MapChanged,
        ErrorCode::PreconditionFailed,
        ErrorCode::Internal,
    ];

    /// The code as it appears in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorCode::InvalidRequest => "INVALID_REQUEST",
            ErrorCode::InvalidMap => "INVALID_MAP",
            ErrorCode::MapTooLarge => "MAP_TOO_LARGE",
            ErrorCode::BudgetExceeded => "BUDGET_EXCEEDED",
            ErrorCode::StartOutsideMap => "START_OUTSIDE_MAP",
            ErrorCode::GoalOutsideMap => "GOAL_OUTSIDE_MAP",
            ErrorCode::StartOccupied => "START_OCCUPIED",
            ErrorCode::GoalOccupied => "GOAL_OCCUPIED",
            ErrorCode::FrameMismatch => "FRAME_MISMATCH",
            ErrorCode::InvalidParameter => "INVALID_PARAMETER",
            ErrorCode::UnknownPlanner => "UNKNOWN_PLANNER",
            ErrorCode::UnsupportedMediaType => "UNSUPPORTED_MEDIA_TYPE",
            ErrorCode::PayloadTooLarge => "PAYLOAD_TOO_LARGE",
            ErrorCode::NotFound => "NOT_FOUND",
            ErrorCode::MethodNotAllowed => "METHOD_NOT_ALLOWED",
            ErrorCode::Overloaded => "OVERLOADED",
            ErrorCode::Unauthorized => "UNAUTHORIZED",
            ErrorCode::ModelUnavailable => "MODEL_UNAVAILABLE",
            ErrorCode::InvalidUpdate => "INVALID_UPDATE",
            ErrorCode::TooManySessions => "TOO_MANY_SESSIONS",
            ErrorCode::RateLimited => "RATE_LIMITED",
            ErrorCode::MapNotFound => "MAP_NOT_FOUND",
            ErrorCode::MapChanged => "MAP_CHANGED",
            ErrorCode::PreconditionFailed => "PRECONDITION_FAILED",
            ErrorCode::Internal => "INTERNAL",
        }
    }

    /// The HTTP status this code answers with.
    pub fn http_status(self) -> u16 {
        match self {
            ErrorCode::InvalidRequest => 400,
            ErrorCode::Unauthorized => 401,
            ErrorCode::NotFound | ErrorCode::MapNotFound => 404,
            ErrorCode::MapChanged => 409,
            ErrorCode::PreconditionFailed => 412,
            ErrorCode::MethodNotAllowed => 405,
            ErrorCode::MapTooLarge | ErrorCode::PayloadTooLarge => 413,
            ErrorCode::UnsupportedMediaType => 415,
            ErrorCode::RateLimited => 429,
            ErrorCode::Overloaded | ErrorCode::ModelUnavailable | ErrorCode::TooManySessions => 503,
            ErrorCode::InvalidMap
            | ErrorCode::StartOutsideMap
            | ErrorCode::GoalOutsideMap
            | ErrorCode::StartOccupied
            | ErrorCode::GoalOccupied
            | ErrorCode::FrameMismatch
            | ErrorCode::InvalidParameter
            | ErrorCode::UnknownPlanner
            | ErrorCode::InvalidUpdate
            | ErrorCode::BudgetExceeded => 422,
            ErrorCode::Internal => 500,
        }
    }

    /// The `nav2_msgs/action/ComputePathToPose` result code a Nav2 planner
    /// server would give for this problem (200 `UNKNOWN` where Nav2 has
    /// none closer): a bridge can forward it as the action's `error_code`.
    pub fn nav2_error_code(self) -> u16 {
        match self {
            ErrorCode::UnknownPlanner => 201,
            ErrorCode::FrameMismatch => 202,
            ErrorCode::StartOutsideMap => 203,
            ErrorCode::GoalOutsideMap => 204,
            ErrorCode::StartOccupied => 205,
            ErrorCode::GoalOccupied => 206,
            ErrorCode::BudgetExceeded => 207,
            _ => 200,
        }
    }

    /// A short human-readable summary.
    pub fn title(self) -> &'static str {
        match self {
            ErrorCode::InvalidRequest => "The request is malformed",
            ErrorCode::InvalidMap => "The map is invalid",
            ErrorCode::MapTooLarge => "The map is too large",
            ErrorCode::BudgetExceeded => "The time budget ran out before planning",
            ErrorCode::StartOutsideMap => "The start is outside the map",
            ErrorCode::GoalOutsideMap => "The goal is outside the map",
            ErrorCode::StartOccupied => "The start is in collision",
            ErrorCode::GoalOccupied => "The goal is in collision",
            ErrorCode::FrameMismatch => "The pose is not in the map's frame",
            ErrorCode::InvalidParameter => "A parameter is invalid",
            ErrorCode::UnknownPlanner => "Unknown planner",
            ErrorCode::UnsupportedMediaType => "Unsupported media type",
            ErrorCode::PayloadTooLarge => "Payload too large",
            ErrorCode::NotFound => "Not found",
            ErrorCode::MethodNotAllowed => "Method not allowed",
            ErrorCode::Overloaded => "Service overloaded",
            ErrorCode::Unauthorized => "Unauthorized",
            ErrorCode::ModelUnavailable => "The learned model is unavailable",
            ErrorCode::InvalidUpdate => "A session update is invalid",
            ErrorCode::TooManySessions => "Too many planning sessions",
            ErrorCode::RateLimited => "Too many session updates",
            ErrorCode::MapNotFound => "No such stored map",
            ErrorCode::MapChanged => "The stored map has changed",
            ErrorCode::PreconditionFailed => "Precondition failed",
            ErrorCode::Internal => "Internal error",
        }
    }
}

/// A rejected request: a code plus a human-readable detail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {detail}", code.as_str())]
pub struct ApiError {
    /// The stable code.
    pub code: ErrorCode,
    /// What exactly was wrong (safe to show to the client).
    pub detail: String,
}

impl ApiError {
    /// An error with a code and detail.
    pub fn new(code: ErrorCode, detail: impl Into<String>) -> Self {
        Self {
            code,
            detail: detail.into(),
        }
    }

    /// The RFC 9457 body for this error.
    pub fn to_problem(&self) -> Problem {
        Problem {
            r#type: format!("urn:rrtformer:problem:{}", self.code.as_str()),
            title: self.code.title().to_string(),
            status: self.code.http_status(),
            detail: self.detail.clone(),
            code: self.code,
        }
    }
}

impl From<MapError> for ApiError {
    fn from(e: MapError) -> Self {
        match e {
            MapError::Invalid(_) => ApiError::new(ErrorCode::InvalidMap, e.to_string()),
            MapError::TooLarge { .. } | MapError::TooComplex { .. } => {
                ApiError::new(ErrorCode::MapTooLarge, e.to_string())
            }
            // The client is gone when it cancelled: nobody reads this one.
            MapError::OutOfTime { .. } | MapError::Cancelled => {
                ApiError::new(ErrorCode::BudgetExceeded, e.to_string())
            }
        }
    }
}

/// RFC 9457 problem details, plus the stable `code`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(example = json!({
    "type": "urn:rrtformer:problem:START_OCCUPIED",
    "title": "The start is in collision",
    "status": 422,
    "detail": "start (2.5, 2.5) is in an occupied cell",
    "code": "START_OCCUPIED"
}))]
pub struct Problem {
    /// A URI naming the problem type: `urn:rrtformer:problem:<code>`.
    #[schema(example = "urn:rrtformer:problem:START_OCCUPIED")]
    pub r#type: String,
    /// Summary of the problem type.
    pub title: String,
    /// The HTTP status code.
    #[schema(example = 422)]
    pub status: u16,
    /// This occurrence's explanation.
    pub detail: String,
    /// Stable machine-readable code.
    pub code: ErrorCode,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_serialise_as_their_stable_strings() {
        for code in ErrorCode::ALL {
            let json = serde_json::to_value(code).unwrap();
            assert_eq!(json, serde_json::Value::String(code.as_str().into()));
        }
        let mut names: Vec<&str> = ErrorCode::ALL.iter().map(|c| c.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), ErrorCode::ALL.len());
        let p = ApiError::new(ErrorCode::StartOccupied, "x").to_problem();
        assert_eq!(p.status, 422);
        assert_eq!(p.r#type, "urn:rrtformer:problem:START_OCCUPIED");
    }
}
