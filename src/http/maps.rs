//! Thin handlers of `/v1/maps` (maps stored once and planned on by id,
//! [`crate::engine::MapStore`]) and of `POST /v1/plan/batch` (many queries
//! on one map, each on a worker of its own).

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;

use super::extract::{JsonBody, QueryParams};
use super::responses::{
    BadRequest, Conflict, Internal, NotFound, Overloaded, PayloadTooLarge, PreconditionFailed,
    Unauthorized, Unprocessable, UnsupportedMediaType,
};
use super::{AppState, CancelOnDrop};
use crate::api::map_spec::MapSpec;
use crate::api::maps::{BatchItem, BatchRequest, BatchResponse, MapInfo, MapList, StoredMap};
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::response::PlanResponse;
use crate::engine::{self, MapSource, PlanContext, Precondition};
use crate::map::{AnyGrid, MapOptions, WorkBudget};

/// The quoted entity tag of a digest.
fn etag(digest: &str) -> HeaderValue {
    HeaderValue::from_str(&format!("\"{digest}\"")).unwrap_or(HeaderValue::from_static("\"\""))
}

/// The entity tags of an `If-Match` / `If-None-Match` value (`None` for
/// `*`), weak tags compared as strong ones (a map has one form).
fn tags(value: &str) -> Option<Vec<String>> {
    if value.trim() == "*" {
        return None;
    }
    Some(
        value
            .split(',')
            .map(|t| {
                t.trim()
                    .trim_start_matches("W/")
                    .trim_matches('"')
                    .to_string()
            })
            .filter(|t| !t.is_empty())
            .collect(),
    )
}

fn header_str(headers: &HeaderMap, name: header::HeaderName) -> Option<&str> {
    headers.get(name).and_then(|v| v.to_str().ok())
}

/// The precondition of a `PUT` or `DELETE` (RFC 9110 §13.1: `If-Match`
/// first).
fn precondition(headers: &HeaderMap) -> Precondition {
    if let Some(v) = header_str(headers, header::IF_MATCH) {
        return match tags(v) {
            None => Precondition::Exists,
            Some(t) => Precondition::DigestIn(t),
        };
    }
    match header_str(headers, header::IF_NONE_MATCH).map(tags) {
        Some(None) => Precondition::Absent,
        Some(Some(t)) => Precondition::DigestNotIn(t),
        None => Precondition::Always,
    }
}

/// A budget for building a stored map: the service's `max_time_ms`.
fn build_deadline(state: &AppState) -> Instant {
    Instant::now() + Duration::from_secs_f64(state.config.max_time_ms / 1e3)
}

/// `PUT /v1/maps/{id}`.
#[utoipa::path(
    put,
    path = "/v1/maps/{id}",
    tag = "maps",
    operation_id = "put_map",
    summary = "Store a map under an id",
    description = "Stores the map (any format `POST /v1/plan` takes; not a reference to \
                   another stored map: 422) under `id` for this API \
                   key, after building its planning grid, which also checks it; a map already \
                   there is replaced. Plans, batches and sessions then send \
                   `\"map\": {\"id\": …}` instead of the map. The answer's `digest` (also the \
                   `ETag`) changes exactly when the map does. `If-None-Match: *` stores only a \
                   new id; `If-Match: \"<digest>\"` replaces only that version.",
    params(
        ("id" = String, Path, description = "1–128 characters from `A–Z a–z 0–9 . _ -`."),
        ("If-Match" = Option<String>, Header, description = "`*` or quoted digests: replace only if the stored map is one of them."),
        ("If-None-Match" = Option<String>, Header, description = "`*`: store only if the id is free."),
    ),
    request_body(content = MapSpec, content_type = "application/json"),
    responses(
        (status = 201, description = "Stored under a new id.", body = MapInfo,
         headers(("ETag" = String, description = "The quoted digest."))),
        (status = 200, description = "Replaced the map stored under the id.", body = MapInfo,
         headers(("ETag" = String, description = "The quoted digest."))),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 412, response = PreconditionFailed),
        (status = 413, response = PayloadTooLarge),
        (status = 415, response = UnsupportedMediaType),
        (status = 422, response = Unprocessable),
        (status = 500, response = Internal),
        (status = 503, response = Overloaded),
    ),
    security((), ("api_key" = [])),
)]
pub async fn put_map(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    JsonBody(spec): JsonBody<MapSpec>,
) -> Result<Response, ApiError> {
    let owner = state.owner_of(&headers);
    let condition = precondition(&headers);
    let (store, limits, deadline) = (state.maps.clone(), state.map_limits, build_deadline(&state));
    // Building the grid is the work of a plan: on a worker.
    let (info, created) = state
        .on_worker(move || {
            let budget = WorkBudget::new(Some(deadline), None);
            store
                .put(owner, &id, spec, &condition, &limits, &budget)
                .map_err(ApiError::from)
        })
        .await?;
    let status = if created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    Ok((status, [(header::ETAG, etag(&info.digest))], Json(info)).into_response())
}

/// `GET /v1/maps/{id}` query.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct GetMapQuery {
    /// `map`: also return the map as stored.
    pub include: Option<String>,
}

/// `GET /v1/maps/{id}`.
#[utoipa::path(
    get,
    path = "/v1/maps/{id}",
    tag = "maps",
    operation_id = "get_map",
    summary = "A stored map's metadata (and the map)",
    description = "The metadata of the map stored under `id`; with `?include=map` also the \
                   map as it was sent. `If-None-Match: \"<digest>\"` answers 304 while the map \
                   is unchanged.",
    params(
        ("id" = String, Path, description = "The map's id."),
        GetMapQuery,
        ("If-None-Match" = Option<String>, Header, description = "Quoted digests (or `*`): 304 when the stored map is one of them."),
    ),
    responses(
        (status = 200, description = "The metadata (`?include=map`: with `map`).", body = StoredMap,
         headers(("ETag" = String, description = "The quoted digest."))),
        (status = 304, description = "Unchanged since the `If-None-Match` digest."),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
    ),
    security((), ("api_key" = [])),
)]
pub async fn get_map(
    State(state): State<AppState>,
    Path(id): Path<String>,
    QueryParams(query): QueryParams<GetMapQuery>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let with_map = include_map(query.include.as_deref())?;
    let (info, spec) = state
        .maps
        .get(state.owner_of(&headers), &id)
        .map_err(ApiError::from)?;
    let tag = etag(&info.digest);
    // RFC 9110 §13.1.2: `*` matches any current representation.
    let unchanged = match header_str(&headers, header::IF_NONE_MATCH).map(tags) {
        Some(None) => true,
        Some(Some(t)) => t.contains(&info.digest),
        None => false,
    };
    if unchanged {
        return Ok((StatusCode::NOT_MODIFIED, [(header::ETAG, tag)]).into_response());
    }
    let body = StoredMap {
        info,
        map: with_map.then(|| (*spec).clone()),
    };
    Ok(([(header::ETAG, tag)], Json(body)).into_response())
}

/// `DELETE /v1/maps/{id}`.
#[utoipa::path(
    delete,
    path = "/v1/maps/{id}",
    tag = "maps",
    operation_id = "delete_map",
    summary = "Remove a stored map",
    description = "Removes the map stored under `id` (sessions opened on it keep their own \
                   copy). `If-Match: \"<digest>\"` removes only that version.",
    params(
        ("id" = String, Path, description = "The map's id."),
        ("If-Match" = Option<String>, Header, description = "`*` or quoted digests."),
    ),
    responses(
        (status = 204, description = "Removed."),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
        (status = 412, response = PreconditionFailed),
    ),
    security((), ("api_key" = [])),
)]
pub async fn delete_map(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<StatusCode, ApiError> {
    state
        .maps
        .delete(state.owner_of(&headers), &id, &precondition(&headers))
        .map_err(ApiError::from)?;
    Ok(StatusCode::NO_CONTENT)
}

/// `GET /v1/maps`.
#[utoipa::path(
    get,
    path = "/v1/maps",
    tag = "maps",
    operation_id = "list_maps",
    summary = "The stored maps",
    description = "The maps this API key stored, by id.",
    responses(
        (status = 200, description = "The maps.", body = MapList),
        (status = 401, response = Unauthorized),
    ),
    security((), ("api_key" = [])),
)]
pub async fn list_maps(State(state): State<AppState>, headers: HeaderMap) -> Json<MapList> {
    Json(MapList {
        maps: state.maps.list(state.owner_of(&headers)),
    })
}

/// A batch's planning grids, one per set of map options, each built once
/// by the first query that needs it (the others wait for it).
type GridSlot = Arc<OnceLock<Result<(Arc<MapSpecOf>, Arc<AnyGrid>), ApiError>>>;

/// The map a batch's grids were built from: the request's, or a stored one.
#[derive(Debug)]
enum MapSpecOf {
    Request,
    Stored(Arc<MapSpec>),
}

/// `POST /v1/plan/batch`.
#[utoipa::path(
    post,
    path = "/v1/plan/batch",
    tag = "planning",
    operation_id = "plan_batch",
    summary = "Plan many queries on one map",
    description = "One map (inline, or `{\"id\": …}` for a stored one) and up to \
                   `max_batch_queries` queries, each a `POST /v1/plan` body without its map. \
                   The map is built once (once per distinct set of map parameters); the \
                   queries run in parallel on the planning workers, each validated on its own, \
                   and the answer lists one item per query in order: its plan, or the problem \
                   that refused it, without failing the others. The batch takes one place in \
                   the planning queue per query, all or none: 503 when fewer are free.",
    request_body(content = BatchRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "One plan or problem per query, in order.", body = BatchResponse),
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
pub async fn plan_batch(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(req): JsonBody<BatchRequest>,
) -> Result<Json<BatchResponse>, ApiError> {
    let n = req.queries.len();
    let max = state.config.max_batch_queries;
    if n == 0 || n > max {
        return Err(ApiError::new(
            ErrorCode::InvalidRequest,
            format!("a batch has 1 to {max} queries (max_batch_queries), got {n}"),
        ));
    }
    // A stored map that is unknown or changed fails the whole batch, as
    // its map would fail every query.
    if let MapSpec::Stored(r) = &req.map {
        let info = state.maps.info(state.owner_of(&headers), &r.id)?;
        if r.digest.as_ref().is_some_and(|d| *d != info.digest) {
            return Err(crate::engine::StoreError::Changed {
                id: r.id.clone(),
                digest: info.digest,
            }
            .into());
        }
    }
    let cancel = Arc::new(AtomicBool::new(false));
    let mut guard = CancelOnDrop::new(cancel.clone());
    let ctx = state.execution_limits(Some(cancel), state.owner_of(&headers));
    let req = Arc::new(req);
    let grids: Arc<Mutex<Vec<(MapOptions, GridSlot)>>> = Arc::default();
    let jobs: Vec<_> = (0..n)
        .map(|i| {
            let (req, ctx, grids) = (req.clone(), ctx.clone(), grids.clone());
            move || run_query(&req, i, &ctx, &grids)
        })
        .collect();
    let receivers = state.pool.submit_all(jobs).map_err(|_| {
        state.metrics.reject_overload();
        ApiError::new(
            ErrorCode::Overloaded,
            format!(
                "a batch of {n} queries needs {n} free places in the planning queue and fewer \
                 are free; retry later, or send a smaller batch"
            ),
        )
    })?;
    let mut results = Vec::with_capacity(n);
    for rx in receivers {
        let item = match rx.await {
            Ok(Ok(Ok(response))) => {
                state.observe_plan(&response);
                BatchItem::Plan(Box::new(response))
            }
            Ok(Ok(Err(e))) => BatchItem::Problem(e.to_problem()),
            Ok(Err(_)) | Err(_) => BatchItem::Problem(
                ApiError::new(ErrorCode::Internal, "the query could not be completed").to_problem(),
            ),
        };
        results.push(item);
    }
    guard.disarm();
    Ok(Json(BatchResponse { results }))
}

/// Query `i` of a batch on a worker: its map options' grid (built here if
/// it is the first query needing them), then the plan as `POST /v1/plan`
/// makes it.
fn run_query(
    req: &BatchRequest,
    i: usize,
    ctx: &PlanContext,
    grids: &Mutex<Vec<(MapOptions, GridSlot)>>,
) -> Result<PlanResponse, ApiError> {
    let query = req.queries[i].query();
    let (options, ctx) = engine::before_the_map(&query, ctx)?;
    let ctx = &ctx;
    let slot = {
        let mut g = grids.lock().unwrap_or_else(|e| e.into_inner());
        match g.iter().find(|(o, _)| *o == options) {
            Some((_, slot)) => slot.clone(),
            None => {
                let slot = GridSlot::default();
                g.push((options, slot.clone()));
                slot
            }
        }
    };
    let built = slot.get_or_init(|| {
        engine::resolve_map(&req.map, &options, ctx).map(|(source, grid)| {
            let of = match source {
                MapSource::Inline(_) => MapSpecOf::Request,
                MapSource::Stored(spec) => MapSpecOf::Stored(spec),
            };
            (Arc::new(of), grid)
        })
    });
    let (of, grid) = built.as_ref().map_err(Clone::clone)?;
    let spec: &MapSpec = match &**of {
        MapSpecOf::Request => &req.map,
        MapSpecOf::Stored(s) => s,
    };
    Ok(engine::execute_with(&query, spec, grid.clone(), ctx)?.response)
}

/// The `include` query of the routes that can return a map (a stored map,
/// a session's): absent or `map`.
pub(crate) fn include_map(include: Option<&str>) -> Result<bool, ApiError> {
    match include {
        None => Ok(false),
        Some("map") => Ok(true),
        Some(other) => Err(ApiError::new(
            ErrorCode::InvalidRequest,
            format!("include={other:?}: the only value is `map`"),
        )),
    }
}
