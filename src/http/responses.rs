//! The reusable error responses of the OpenAPI document: one per status,
//! each listing the [`ErrorCode`]s it carries with an example problem. The
//! handlers' `#[utoipa::path]` annotations name them
//! (`response = BadRequest`), and [`super::openapi`] registers them; this
//! module imports no handler, so neither has to import the other.

use utoipa::openapi::content::ContentBuilder;
use utoipa::openapi::example::ExampleBuilder;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::schema::{ObjectBuilder, Type};
use utoipa::openapi::{Ref, RefOr, Response, ResponseBuilder};
use utoipa::ToResponse;

use super::error::PROBLEM_JSON;
use crate::api::problem::{ApiError, ErrorCode};

/// A realistic `detail` for an example problem with `code`.
fn example_detail(code: ErrorCode) -> &'static str {
    match code {
        ErrorCode::InvalidRequest => "missing field `goal` at line 1 column 120",
        ErrorCode::InvalidMap => "grid has 299 cells but size [20, 15] needs 300",
        ErrorCode::MapTooLarge => "2D map has 67108864 cells; the limit is 16777216",
        ErrorCode::BudgetExceeded => {
            "the time budget (max_time_ms) ran out while inflating the map; raise max_time_ms, or send a smaller or coarser map"
        }
        ErrorCode::StartOutsideMap => "start (25, 2.5) is outside the map",
        ErrorCode::GoalOutsideMap => "goal (17.5, -1) is outside the map",
        ErrorCode::StartOccupied => "start (10.5, 2.5) is in collision",
        ErrorCode::GoalOccupied => "goal (17.5, 2.5) is in collision",
        ErrorCode::FrameMismatch => {
            "start is in frame \"odom\" but the map is in \"map\"; transform it into the map's frame (or leave header.frame_id empty)"
        }
        ErrorCode::InvalidParameter => "goal_bias must be in [0, 1], got 1.5",
        ErrorCode::UnknownPlanner => {
            "unknown planner \"rrt\"; known planners: rrt_star_former, rrt_star, informed_rrt_star"
        }
        ErrorCode::UnsupportedMediaType => "send the body as Content-Type: application/json",
        ErrorCode::PayloadTooLarge => "the body exceeds the limit of 67108864 bytes",
        ErrorCode::NotFound => "no such route; see /openapi.json",
        ErrorCode::MethodNotAllowed => "this route does not take that method; see /openapi.json",
        ErrorCode::Overloaded => "all planning workers are busy and the queue is full; retry later",
        ErrorCode::Unauthorized => "send Authorization: Bearer <api key>",
        ErrorCode::InvalidUpdate => {
            "updates[1]: patch at [95, 0] of size [10, 1] does not fit inside the map of [100, 100] cells"
        }
        ErrorCode::RateLimited => "this session accepts at most 50 update messages per second; slow down",
        ErrorCode::TooManySessions => "the service holds its maximum of 1000 sessions; delete one or retry later",
        ErrorCode::ModelUnavailable => {
            "no learned model for 3D maps is loaded (from models/manifest.json); name another planner"
        }
        ErrorCode::MapNotFound => {
            "no stored map \"warehouse\" (never stored, deleted, or evicted to make room): PUT it to /v1/maps/warehouse"
        }
        ErrorCode::MapChanged => "stored map \"warehouse\" changed: its digest is now 5f0c…",
        ErrorCode::PreconditionFailed => "precondition failed: If-Match: the stored map has another digest",
        ErrorCode::Internal => "the request could not be completed; see the service log",
    }
}

/// The codes a status carries, in [`ErrorCode::ALL`] order.
pub fn codes_for_status(status: u16) -> Vec<ErrorCode> {
    ErrorCode::ALL
        .into_iter()
        .filter(|c| c.http_status() == status)
        .collect()
}

/// A problem+json response for `status`, listing its codes with one example
/// each.
fn problem_response(status: u16, summary: &str) -> Response {
    let codes = codes_for_status(status);
    let list = codes
        .iter()
        .map(|c| format!("`{}` ({})", c.as_str(), c.title().to_lowercase()))
        .collect::<Vec<_>>()
        .join(", ");
    let mut content = ContentBuilder::new().schema(Some(Ref::from_schema_name("Problem")));
    for code in &codes {
        let problem = ApiError::new(*code, example_detail(*code)).to_problem();
        let value = serde_json::to_value(problem).unwrap_or_default();
        content = content.examples_from_iter([(
            code.as_str(),
            ExampleBuilder::new()
                .summary(code.title())
                .value(Some(value))
                .build(),
        )]);
    }
    let mut response = ResponseBuilder::new()
        .description(format!("{summary}. `code` is one of: {list}."))
        .content(PROBLEM_JSON, content.build());
    match status {
        503 | 429 => {
            response = response.header(
                "Retry-After",
                HeaderBuilder::new()
                    .schema(
                        ObjectBuilder::new()
                            .schema_type(Type::Integer)
                            .minimum(Some(0)),
                    )
                    .description(Some(
                        "With `OVERLOADED`, `TOO_MANY_SESSIONS` and `RATE_LIMITED`: seconds \
                         to wait before retrying (`retry_after_s`).",
                    ))
                    .build(),
            );
        }
        401 => {
            response = response.header(
                "WWW-Authenticate",
                HeaderBuilder::new()
                    .schema(ObjectBuilder::new().schema_type(Type::String))
                    .description(Some("`Bearer`."))
                    .build(),
            );
        }
        _ => {}
    }
    response.build()
}

macro_rules! problem_responses {
    ($($name:ident = $status:literal, $summary:literal;)*) => {$(
        #[doc = concat!("Reusable response: ", $summary, " (", stringify!($status), ").")]
        pub struct $name;

        impl<'r> ToResponse<'r> for $name {
            fn response() -> (&'r str, RefOr<Response>) {
                (stringify!($name), problem_response($status, $summary).into())
            }
        }
    )*};
}

problem_responses! {
    BadRequest = 400, "The body is not a valid request (malformed JSON, missing or unknown fields, wrong types)";
    Unauthorized = 401, "Auth is on and the request has no valid `Authorization: Bearer <key>`";
    NotFound = 404, "No such route, no such session (unknown, expired, or created with another API key), or no such stored map (unknown, deleted, evicted, or stored with another API key)";
    MethodNotAllowed = 405, "The route exists but not for this method";
    Conflict = 409, "The request names a stored map's `digest` and the map stored under that id now has another";
    PreconditionFailed = 412, "An `If-Match` or `If-None-Match` condition on the stored map does not hold";
    PayloadTooLarge = 413, "The map has more cells than the configured limit (or its obstacles would rasterise more than `max_raster_cells`), or the body (also after gzip decompression) is larger than `max_body_bytes`";
    UnsupportedMediaType = 415, "The body is not `application/json`, or its `Content-Encoding` is neither `gzip` nor `identity`";
    Unprocessable = 422, "The request is well-formed but cannot be planned (bad map, start or goal, parameter or planner name), or its `max_time_ms` ran out while the map was being built";
    TooManyRequests = 429, "A session received update messages faster than `max_update_rate` (per second); nothing of the rejected message was applied";
    Internal = 500, "A bug; the details are in the service log, not in the response";
    Overloaded = 503, "The service cannot take the request now: every planning worker is busy and the queue is full (retry after `Retry-After` seconds), the request bodies in flight would exceed `max_body_bytes_in_flight` (retry after `Retry-After` seconds), the learned model is unavailable, or the session limit is reached";
}
