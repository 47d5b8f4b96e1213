//! Errors as HTTP responses: RFC 9457 `application/problem+json` with the
//! stable `code`; the status comes from [`ErrorCode::http_status`], an
//! exhaustive match, so a new code forces a decision. 5xx bodies say little;
//! the details go to the log.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

use crate::api::problem::{ApiError, ErrorCode};

/// The problem media type.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// `Retry-After` sent with `OVERLOADED`, `TOO_MANY_SESSIONS` and
/// `RATE_LIMITED`; the service's middleware replaces it with the configured
/// `retry_after_s`.
pub const DEFAULT_RETRY_AFTER_S: u64 = 1;

/// What a client may see of `err`, over HTTP or a stream: an `INTERNAL`
/// detail (a bug; it may quote a panic) goes to the log and is replaced.
pub fn redact(err: ApiError) -> ApiError {
    if err.code != ErrorCode::Internal {
        return err;
    }
    tracing::error!(detail = %err.detail, "internal error");
    ApiError::new(
        ErrorCode::Internal,
        "the request could not be completed; see the service log",
    )
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let err = redact(self);
        let problem = err.to_problem();
        let status =
            StatusCode::from_u16(problem.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_vec(&problem).unwrap_or_default();
        let mut resp = (status, body).into_response();
        resp.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        match err.code {
            // Every "not now" answer says when to come back (RFC 9110
            // §10.2.3); the middleware puts the configured value in.
            ErrorCode::Overloaded | ErrorCode::TooManySessions | ErrorCode::RateLimited => {
                resp.headers_mut().insert(
                    header::RETRY_AFTER,
                    HeaderValue::from(DEFAULT_RETRY_AFTER_S),
                );
            }
            ErrorCode::Unauthorized => {
                resp.headers_mut()
                    .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
            }
            _ => {}
        }
        resp
    }
}
