//! Thin handlers: convert, call the engine on the worker pool, convert back.
//! (The session routes are in [`super::sessions`], `/openapi.json` is served
//! by [`super::openapi`], the document's own module.)

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use axum::extract::State;
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::examples::{plan_example, plan_response_example};
use super::extract::JsonBody;
use super::responses::{
    BadRequest, Conflict, Internal, NotFound, Overloaded, PayloadTooLarge, Unauthorized,
    Unprocessable, UnsupportedMediaType,
};
use super::{docs, AppState, CancelOnDrop};
use crate::api::planners::{parameters_of, ParameterSpec, PlannerKind};
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::PlanRequest;
use crate::api::response::PlanResponse;

/// `POST /v1/plan`.
#[utoipa::path(
    post,
    path = "/v1/plan",
    tag = "planning",
    operation_id = "plan",
    summary = "Plan a path",
    description = "Validates the map, start, goal and parameters, builds the map and plans on \
                   a worker thread within `params.max_time_ms` (capped by the service's \
                   `max_time_ms`; building the map counts against it), checks the path \
                   independently and returns it. Without a path it is still a 200: `status` \
                   is `no_valid_path` when the start and goal are not connected (found before \
                   planning), `timeout` when the budget ran out first, `no_path` when \
                   another limit did; 422 `BUDGET_EXCEEDED` when the budget ran out before \
                   planning could start. The body may be gzip-compressed \
                   (`Content-Encoding: gzip`).",
    params(
        ("Content-Encoding" = Option<String>, Header,
         description = "`gzip` or `identity` (default). The size limit also applies after decompression."),
    ),
    request_body(
        content = PlanRequest,
        content_type = "application/json",
        description = "The map, start, goal, planner and parameters. The examples are the \
                       repository's `examples/*.json` files.",
        examples(
            ("grid_2d" = (summary = "grid: a 20×15 grid of ROS cell values",
                          value = json!(plan_example("grid_2d")))),
            ("obstacles_2d" = (summary = "obstacles: circles and rectangles on a 20×20 m map",
                               value = json!(plan_example("obstacles_2d")))),
            ("occupancy_grid" = (summary = "occupancy_grid: a ROS nav_msgs/OccupancyGrid as rosbridge sends it",
                                 value = json!(plan_example("occupancy_grid")))),
            ("obstacles_3d" = (summary = "obstacles: spheres and boxes in a 10 m cube (3D)",
                               value = json!(plan_example("obstacles_3d")))),
        ),
    ),
    responses(
        (status = 200, description = "Planned: `solved` with a validated path, or \
                                      `no_valid_path`, `timeout` or `no_path` without one.",
         body = PlanResponse, example = json!(plan_response_example())),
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
pub async fn plan(
    State(state): State<AppState>,
    headers: HeaderMap,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Json<PlanResponse>, ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    let mut guard = CancelOnDrop::new(cancel.clone());
    let limits = state.execution_limits(Some(cancel), state.owner_of(&headers));
    let executor = state.executor.clone();
    let result = state.on_worker(move || executor(&req, &limits)).await;
    guard.disarm();
    let run = result?;
    state.observe_plan(&run.response);
    Ok(Json(run.response))
}

/// One planner in `GET /v1/planners`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PlannerInfo {
    /// Name to use in requests.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The map dimensions it runs on right now, when a request names no
    /// planner (`rrt_star_former` where a model is loaded, `rrt_star`
    /// elsewhere).
    pub default_for: Vec<usize>,
    /// The map dimensions it can run on right now (learned: those with a
    /// loaded model).
    pub dimensions: Vec<usize>,
    /// Accepted parameters.
    pub parameters: Vec<ParameterSpec>,
}

/// A loaded model.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ModelInfo {
    /// Model name.
    pub name: String,
    /// First 12 hex digits of the sampler graph's sha256 (as in plan
    /// responses' `model.sha256`).
    pub sha256: String,
    /// First 12 hex digits of the encoder graph's sha256.
    pub encoder_sha256: String,
    /// 2 or 3.
    pub dimension: usize,
    /// The model's input grid, cells per axis, x first; maps of other sizes
    /// are resampled to it.
    pub model_size: Vec<usize>,
}

/// `GET /v1/planners` body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PlannersResponse {
    /// Every planner.
    pub planners: Vec<PlannerInfo>,
    /// Loaded learned models.
    pub models: Vec<ModelInfo>,
}

/// `GET /v1/planners`.
#[utoipa::path(
    get,
    path = "/v1/planners",
    tag = "planning",
    operation_id = "planners",
    summary = "List planners and models",
    description = "The planners a request can name, the parameters they take and the \
                   loaded models.",
    responses(
        (status = 200, description = "Planners and models.", body = PlannersResponse),
        (status = 401, response = Unauthorized),
    ),
    security((), ("api_key" = [])),
)]
pub async fn planners(State(state): State<AppState>) -> Json<PlannersResponse> {
    let learned = |dim: usize| {
        state
            .models
            .as_ref()
            .is_some_and(|m| m.for_dim(dim).is_some())
    };
    Json(PlannersResponse {
        planners: PlannerKind::ALL
            .iter()
            .map(|&k| {
                let dims = [2, 3];
                PlannerInfo {
                    name: k.name(),
                    description: k.description(),
                    default_for: dims
                        .into_iter()
                        .filter(|&d| PlannerKind::resolve(None, learned(d)).is_ok_and(|p| p == k))
                        .collect(),
                    dimensions: dims
                        .into_iter()
                        .filter(|&d| !k.learned() || learned(d))
                        .collect(),
                    parameters: parameters_of(k),
                }
            })
            .collect(),
        models: state
            .models
            .iter()
            .flat_map(|m| m.models())
            .map(|m| {
                let info = m.info();
                ModelInfo {
                    name: info.name.clone(),
                    sha256: info.sampler_sha256.chars().take(12).collect(),
                    encoder_sha256: info.encoder_sha256.chars().take(12).collect(),
                    dimension: info.dim,
                    model_size: info.model_size.clone(),
                }
            })
            .collect(),
    })
}

/// Liveness / readiness body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Health {
    /// `ok`, `ready` or `not_ready`.
    pub status: &'static str,
    /// Planning worker threads.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub workers: Option<usize>,
    /// Names of the loaded learned models (readiness only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub models: Option<Vec<String>>,
}

/// `GET /healthz`: the process is alive.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "operations",
    operation_id = "healthz",
    summary = "Liveness",
    description = "The process is alive. Never needs auth by default.",
    responses(
        (status = 200, description = "Alive.", body = Health,
         example = json!({"status": "ok"})),
    ),
)]
pub async fn healthz() -> Json<Health> {
    Json(Health {
        status: "ok",
        workers: None,
        models: None,
    })
}

/// `GET /readyz`: workers up and not shutting down. Models are loaded
/// before the listener opens, so a process that answers has its models.
#[utoipa::path(
    get,
    path = "/readyz",
    tag = "operations",
    operation_id = "readyz",
    summary = "Readiness",
    description = "Ready when the planning workers are up and shutdown has not begun. \
                   The learned models are loaded (and their sha256 checked) before the \
                   service listens; `models` lists them.",
    responses(
        (status = 200, description = "Ready.", body = Health,
         example = json!({"status": "ready", "workers": 4, "models": ["rrtformer2d", "rrtformer3d"]})),
        (status = 503, description = "Not ready (starting or shutting down).", body = Health,
         example = json!({"status": "not_ready", "workers": 4, "models": ["rrtformer2d", "rrtformer3d"]})),
    ),
)]
pub async fn readyz(State(state): State<AppState>) -> Response {
    let ready = state.pool.is_up() && !state.shutdown.has_begun();
    let body = Health {
        status: if ready { "ready" } else { "not_ready" },
        workers: Some(state.pool.size()),
        models: Some(
            state
                .models
                .iter()
                .flat_map(|m| m.models())
                .map(|m| m.info().name.clone())
                .collect(),
        ),
    };
    let status = if ready {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (status, Json(body)).into_response()
}

/// `GET /metrics`: Prometheus text format.
#[utoipa::path(
    get,
    path = "/metrics",
    tag = "operations",
    operation_id = "metrics",
    summary = "Prometheus metrics",
    description = "Request counts and latencies per route and status, planning times, \
                   overload rejections and worker-pool gauges, in the Prometheus text \
                   exposition format 0.0.4.",
    responses(
        (status = 200, description = "Metrics (`text/plain; version=0.0.4; charset=utf-8`).",
         body = String, content_type = "text/plain"),
    ),
)]
pub async fn metrics(State(state): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            "text/plain; version=0.0.4; charset=utf-8",
        )],
        state.metrics.render(state.pool.gauges()),
    )
        .into_response()
}

/// `GET /docs`: Swagger UI for `/openapi.json`, served from the binary.
#[utoipa::path(
    get,
    path = "/docs",
    tag = "documentation",
    operation_id = "docs",
    summary = "Interactive API page",
    description = "Swagger UI for `/openapi.json`. Its script and stylesheet are served by \
                   this service (`/docs/swagger-ui-bundle.js`, `/docs/swagger-ui.css`), so \
                   the page works without internet access.",
    responses(
        (status = 200, description = "An HTML page.", body = String, content_type = "text/html"),
    ),
)]
pub async fn docs() -> Response {
    docs::asset(docs::INDEX_HTML, "text/html; charset=utf-8")
}

/// `GET /docs/swagger-ui-bundle.js`.
#[utoipa::path(
    get,
    path = "/docs/swagger-ui-bundle.js",
    tag = "documentation",
    operation_id = "docs_swagger_ui_bundle",
    summary = "Swagger UI script",
    description = "The vendored Swagger UI bundle (npm `swagger-ui-dist`).",
    responses(
        (status = 200, description = "JavaScript.", body = String,
         content_type = "text/javascript"),
    ),
)]
pub async fn docs_bundle_js() -> Response {
    docs::asset(docs::SWAGGER_UI_BUNDLE_JS, "text/javascript; charset=utf-8")
}

/// `GET /docs/swagger-ui.css`.
#[utoipa::path(
    get,
    path = "/docs/swagger-ui.css",
    tag = "documentation",
    operation_id = "docs_swagger_ui_css",
    summary = "Swagger UI stylesheet",
    description = "The vendored Swagger UI stylesheet (npm `swagger-ui-dist`).",
    responses(
        (status = 200, description = "CSS.", body = String, content_type = "text/css"),
    ),
)]
pub async fn docs_css() -> Response {
    docs::asset(docs::SWAGGER_UI_CSS, "text/css; charset=utf-8")
}

/// Unknown route.
pub async fn not_found() -> ApiError {
    ApiError::new(ErrorCode::NotFound, "no such route; see /openapi.json")
}

/// Known route, wrong method.
pub async fn method_not_allowed() -> ApiError {
    ApiError::new(
        ErrorCode::MethodNotAllowed,
        "this route does not take that method; see /openapi.json",
    )
}
