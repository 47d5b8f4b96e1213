//! The thin handlers of `/v1/sessions`: create, read, delete and update,
//! and [`apply_updates`], the one path by which the HTTP route and the
//! stream change a session.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;

use super::dto;
use super::improve::spawn_improvement;
use super::store::SessionHandle;
use crate::api::map_spec::MapSpec;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::PlanRequest;
use crate::api::session::{SessionCreated, SessionInfo, Update, UpdateBatch, UpdateResult};
use crate::engine::PlanContext;
use crate::http::extract::{JsonBody, QueryParams};
use crate::http::responses::{
    BadRequest, Conflict, Internal, NotFound, Overloaded, PayloadTooLarge, TooManyRequests,
    Unauthorized, Unprocessable, UnsupportedMediaType,
};
use crate::http::{AppState, CancelOnDrop};
use crate::session::{footprint_bytes, AnySession, ReplanReason, UpdateLimits};

/// `POST /v1/sessions`.
#[utoipa::path(
    post,
    path = "/v1/sessions",
    tag = "sessions",
    operation_id = "create_session",
    summary = "Open a planning session",
    description = "Same body as `POST /v1/plan` (plus `params.replan_time_ms`, the budget of \
                   each re-plan, default 50 ms). Plans once and keeps the map, robot, goal and \
                   plan in this process's memory until the session is deleted or idle for \
                   `session_ttl_s`.",
    request_body(content = PlanRequest, content_type = "application/json"),
    responses(
        (status = 201, description = "Created, with the first plan.", body = SessionCreated),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
        (status = 409, response = Conflict),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Unprocessable),
        (status = 500, response = Internal),
        (status = 503, response = Overloaded),
    ),
    security((), ("api_key" = [])),
)]
pub async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Response, ApiError> {
    // Admitted (count, key quota, memory) before planning; the place is
    // given back if the plan fails or the client goes away.
    let declared = match &req.map {
        // A stored map's size is known; an unknown id fails when it plans.
        MapSpec::Stored(r) => state
            .maps
            .info(state.owner_of(&headers), &r.id)
            .map_or(0, |i| i.size.iter().map(|&s| s as u64).product()),
        spec => spec.declared_cells().unwrap_or(0),
    };
    let admission = state
        .sessions
        .admit(state.owner_of(&headers), footprint_bytes(declared))?;
    let cancel = Arc::new(AtomicBool::new(false));
    let mut guard = CancelOnDrop::new(cancel.clone());
    let limits = state.execution_limits(Some(cancel), state.owner_of(&headers));
    let session = state
        .on_worker(move || Ok(AnySession::open(&req, req.params.replan_time_ms, &limits)?))
        .await;
    guard.disarm();
    let session = session?;
    let plan = dto::plan_of(&session);
    let id = state.sessions.insert(admission, session)?;
    let body = SessionCreated {
        id: id.to_string(),
        map_version: 0,
        plan,
    };
    Ok((StatusCode::CREATED, Json(body)).into_response())
}

/// `GET /v1/sessions/{id}` query.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct GetSessionQuery {
    /// `map`: also return the session's current map (`map`).
    pub include: Option<String>,
}

/// `GET /v1/sessions/{id}`.
#[utoipa::path(
    get,
    path = "/v1/sessions/{id}",
    tag = "sessions",
    operation_id = "get_session",
    summary = "A session's state (and its map)",
    description = "Map version, robot, goal, the latest plan and counters. With \
                   `?include=map` also `map`: the map the session plans on now, after every \
                   update, as a `grid` with `cells_base64` (obstacles inflated by the \
                   session's `robot_radius`; 100 blocked, 0 free, 1–98 costs), read together \
                   with `map_version` and the plan (one consistent state).",
    params(("id" = String, Path, description = "The session id"), GetSessionQuery),
    responses(
        (status = 200, description = "The session (`?include=map`: with `map`).", body = SessionInfo),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
        (status = 503, response = Overloaded),
    ),
    security((), ("api_key" = [])),
)]
pub async fn get(
    State(state): State<AppState>,
    headers: HeaderMap,
    Path(id): Path<String>,
    QueryParams(query): QueryParams<GetSessionQuery>,
) -> Result<Json<SessionInfo>, ApiError> {
    let with_map = crate::http::maps::include_map(query.include.as_deref())?;
    let handle = state.sessions.get(&id, &state.owner_of(&headers))?;
    if !with_map {
        return Ok(Json((*handle.info()).clone()));
    }
    // The map is read under the session's lock, which a re-plan may hold
    // for `replan_time_ms`: on a worker, never on the async runtime. The
    // cached view is replaced under the same lock, so the two agree.
    let info = state
        .on_worker(move || {
            let s = handle.lock();
            let mut info = (*handle.info()).clone();
            info.map = Some(dto::map_of(&s));
            Ok(info)
        })
        .await?;
    Ok(Json(info))
}

/// `DELETE /v1/sessions/{id}`.
#[utoipa::path(
    delete,
    path = "/v1/sessions/{id}",
    tag = "sessions",
    operation_id = "delete_session",
    summary = "Close a session",
    params(("id" = String, Path, description = "The session id")),
    responses(
        (status = 204, description = "Deleted."),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
    ),
    security((), ("api_key" = [])),
)]
pub async fn delete(
    State(state): State<AppState>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<StatusCode, ApiError> {
    state.sessions.remove(&id, &state.owner_of(&headers))?;
    Ok(StatusCode::NO_CONTENT)
}

/// `POST /v1/sessions/{id}/updates`.
#[utoipa::path(
    post,
    path = "/v1/sessions/{id}/updates",
    tag = "sessions",
    operation_id = "update_session",
    summary = "Apply map, robot or goal updates",
    description = "One update or an array, applied in order and atomically: if any is \
                   invalid, none is applied and the answer is `INVALID_UPDATE` naming its \
                   index. Then the plan is kept if it is still free on the new map (a \
                   robot position on the path trims it to start there), or re-planned from \
                   the robot's position by repairing the previous tree, to the first \
                   solution within `replan_time_ms` (`reason`: `blocked`, `robot_moved`, \
                   `goal_changed`); a better path found afterwards is pushed to the stream \
                   with `reason: improved`. At most `max_update_rate` messages per second \
                   per session (429 `RATE_LIMITED`).",
    params(("id" = String, Path, description = "The session id")),
    request_body(content = UpdateBatch, content_type = "application/json"),
    responses(
        (status = 200, description = "Applied.", body = UpdateResult),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Unprocessable),
        (status = 429, response = TooManyRequests),
        (status = 500, response = Internal),
        (status = 503, response = Overloaded),
    ),
    security((), ("api_key" = [])),
)]
pub async fn update(
    State(state): State<AppState>,
    headers: HeaderMap,
    Path(id): Path<String>,
    JsonBody(batch): JsonBody<UpdateBatch>,
) -> Result<Json<UpdateResult>, ApiError> {
    let handle = state.sessions.get(&id, &state.owner_of(&headers))?;
    let updates = match batch {
        UpdateBatch::One(u) => vec![u],
        UpdateBatch::Many(v) => v,
    };
    apply_updates(&state, handle, updates).await.map(Json)
}

/// Applies `updates` to a session on a planning worker and publishes a new
/// plan to its streams when it changed (shared by the HTTP route and the
/// stream); after a re-plan, schedules an improvement.
///
/// # Errors
/// `RATE_LIMITED` beyond `max_update_rate`, the session's own errors
/// (nothing applied), and the worker pool's.
pub(super) async fn apply_updates(
    state: &AppState,
    handle: SessionHandle,
    updates: Vec<Update>,
) -> Result<UpdateResult, ApiError> {
    let admitted = handle
        .rate
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .try_take();
    if !admitted {
        return Err(ApiError::new(
            ErrorCode::RateLimited,
            format!(
                "this session accepts at most {} update messages per second; slow down \
                 (batch several updates into one message)",
                state.config.max_update_rate
            ),
        ));
    }
    let limits = state.execution_limits(None, None);
    let update_limits = UpdateLimits {
        max_patch_cells: state.config.max_patch_cells,
        ..UpdateLimits::default()
    };
    let h = handle.clone();
    // The batch's map work (re-rasterising, re-inflating around the edits)
    // is bounded like any request, by the service's `max_time_ms` cap,
    // counted from when a worker takes it; re-plans have their own budget.
    let cap = Duration::from_secs_f64(state.config.max_time_ms / 1e3);
    let (reason, result) = state
        .on_worker(move || {
            let limits = PlanContext {
                deadline: Some(Instant::now() + cap),
                ..limits
            };
            let mut s = h.lock();
            let before = s.map_version();
            let applied = s.apply(&updates, &update_limits, &limits)?;
            if applied.reason.is_some() || applied.map_version != before {
                // A running improvement works on an outdated map or plan.
                h.improve_cancel.store(true, Ordering::SeqCst);
            }
            h.publish(
                &s,
                applied.reason,
                applied.plan_changed || applied.map_version != before,
            );
            let result = UpdateResult {
                map_version: applied.map_version,
                replanned: applied.reason.is_some(),
                reason: applied.reason.map(Into::into),
                plan: dto::plan_of(&s),
            };
            Ok((applied.reason, result))
        })
        .await?;
    if reason.is_some_and(|r| r != ReplanReason::Improved) {
        spawn_improvement(state, handle);
    }
    Ok(result)
}
