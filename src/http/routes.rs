//! Thin handlers: convert, call the engine on the worker pool, convert back.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::extract::JsonBody;
use super::AppState;
use crate::api::plan::ExecutionLimits;
use crate::api::planners::{parameters, ParameterSpec, PlannerKind};
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::PlanRequest;
use crate::api::response::PlanResponse;

/// Raises the cancel flag if the request future is dropped (client gone)
/// before the plan finished, so the worker stops early.
struct CancelOnDrop {
    flag: Arc<AtomicBool>,
    armed: bool,
}

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        if self.armed {
            self.flag.store(true, Ordering::Relaxed);
        }
    }
}

/// `POST /v1/plan`.
pub async fn plan(
    State(state): State<AppState>,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Json<PlanResponse>, ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    let mut guard = CancelOnDrop {
        flag: cancel.clone(),
        armed: true,
    };
    let limits = ExecutionLimits {
        map: state.map_limits,
        max_time_ms_cap: Some(state.config.max_time_ms),
        cancel: Some(cancel),
        keep_tree: false,
    };
    let executor = state.executor.clone();
    let rx = state
        .pool
        .submit(move || executor(&req, &limits))
        .map_err(|_| {
            state.metrics.reject_overload();
            ApiError::new(
                ErrorCode::Overloaded,
                "all planning workers are busy and the queue is full; retry later",
            )
        })?;
    let result = rx
        .await
        .map_err(|_| ApiError::new(ErrorCode::Internal, "planning worker vanished"))?;
    guard.armed = false; // finished: nothing to cancel
    match result {
        Ok(Ok(run)) => {
            state
                .metrics
                .observe_plan(run.response.stats.planning_time_ms / 1e3, 0.0);
            Ok(Json(run.response))
        }
        Ok(Err(e)) => Err(e),
        Err(panic) => Err(ApiError::new(
            ErrorCode::Internal,
            format!("planner panicked: {}", panic.0),
        )),
    }
}

/// One planner in `GET /v1/planners`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PlannerInfo {
    /// Name to use in requests.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Whether it runs when a request names none.
    pub default: bool,
    /// Accepted parameters.
    pub parameters: Vec<ParameterSpec>,
}

/// A loaded model.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ModelInfo {
    /// Model name.
    pub name: String,
    /// First 12 hex digits of the model file's sha256.
    pub sha256: String,
    /// 2 or 3.
    pub dimension: usize,
}

/// `GET /v1/planners` body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PlannersResponse {
    /// Every planner.
    pub planners: Vec<PlannerInfo>,
    /// Loaded models (none until the learned sampler lands).
    pub models: Vec<ModelInfo>,
}

/// `GET /v1/planners`.
pub async fn planners() -> Json<PlannersResponse> {
    Json(PlannersResponse {
        planners: PlannerKind::ALL
            .iter()
            .map(|k| PlannerInfo {
                name: k.name(),
                description: k.description(),
                default: *k == PlannerKind::DEFAULT,
                parameters: parameters(),
            })
            .collect(),
        models: Vec::new(),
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
}

/// `GET /healthz`: the process is alive.
pub async fn healthz() -> Json<Health> {
    Json(Health {
        status: "ok",
        workers: None,
    })
}

/// `GET /readyz`: workers up (and, once there are models, models loaded).
pub async fn readyz(State(state): State<AppState>) -> Response {
    let ready = state.pool.is_up() && !state.shutting_down.load(Ordering::Relaxed);
    let body = Health {
        status: if ready { "ready" } else { "not_ready" },
        workers: Some(state.pool.size()),
    };
    let status = if ready {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (status, Json(body)).into_response()
}

/// `GET /metrics`: Prometheus text format.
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
