//! The HTTP/JSON service: `rrtformer serve`.
//!
//! Layout:
//! - [`config`]: the typed, layered configuration.
//! - [`server`]: binding, serving and graceful shutdown ([`serve`]).
//! - [`routes`]: thin handlers.
//! - [`extract`]: the JSON body extractor (media type, gzip, limits).
//! - [`error`]: problem+json responses.
//! - [`middleware`]: request ids, tracing, metrics, auth.
//! - [`pool`]: the bounded planning worker pool.
//! - [`metrics`]: Prometheus metrics.
//! - [`sessions`]: planning sessions (`/v1/sessions`): the in-memory store,
//!   the handlers, the stream and the background improvements.
//! - [`openapi`]: the OpenAPI 3.1 document (`/openapi.json`), built from
//!   the handlers; [`responses`] and [`examples`]: the reusable error
//!   responses and the examples the handlers' annotations name;
//!   [`openapi_exact`]: what the derives cannot say (exactly one of two
//!   fields, item bounds, closed update variants, links).
//! - [`asyncapi`]: the AsyncAPI 3.0 document of the session stream.
//! - [`docs`]: the offline Swagger UI page (`/docs`).
//!
//! The engine (`api`, `planning`, `map`) knows nothing of this module.

pub mod asyncapi;
pub mod config;
pub mod docs;
pub mod error;
pub mod examples;
pub mod extract;
pub mod maps;
pub mod metrics;
pub mod middleware;
pub mod openapi;
pub mod openapi_exact;
pub mod pool;
pub mod responses;
pub mod routes;
pub mod server;
pub mod sessions;
pub mod viewer;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use axum::routing::{get, post};
use axum::Router;

use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::PlanRequest;
use crate::engine::{execute, MapStore, Owner, PlanContext, PlanRun};
use crate::learned::{LearnedError, ModelRegistry};
use crate::map::MapLimits;
use config::Config;
use metrics::Metrics;
use pool::WorkerPool;
pub use server::{serve, ServeError};
use sha2::Digest;

/// What runs a plan request on a worker; tests inject failing ones.
pub type Executor =
    Arc<dyn Fn(&PlanRequest, &PlanContext) -> Result<PlanRun, ApiError> + Send + Sync>;

/// Shutdown, as the server and the open WebSocket streams see it.
#[derive(Debug)]
pub struct Shutdown {
    begun: tokio::sync::watch::Sender<bool>,
    // One clone per open stream: the server waits (briefly) for the count to
    // drop so every stream's close frame goes out before the process ends.
    streams: Arc<()>,
}

impl Default for Shutdown {
    fn default() -> Self {
        Self {
            begun: tokio::sync::watch::Sender::new(false),
            streams: Arc::new(()),
        }
    }
}

impl Shutdown {
    /// Marks the start of shutdown and wakes every stream.
    pub fn begin(&self) {
        self.begun.send_replace(true);
    }

    /// Whether shutdown has begun.
    pub fn has_begun(&self) -> bool {
        *self.begun.borrow()
    }

    /// Resolves once shutdown has begun.
    pub fn wait(&self) -> impl std::future::Future<Output = ()> + Send + 'static {
        let mut rx = self.begun.subscribe();
        async move {
            let _ = rx.wait_for(|b| *b).await;
        }
    }

    /// A token an open stream holds until it has closed.
    pub fn stream_token(&self) -> Arc<()> {
        self.streams.clone()
    }

    /// Streams still open.
    pub fn open_streams(&self) -> usize {
        Arc::strong_count(&self.streams) - 1
    }
}

/// Raises a cancel flag if dropped while armed: a request future dropped
/// because its client went away stops the work it started on a worker.
pub(crate) struct CancelOnDrop {
    flag: Arc<AtomicBool>,
    armed: bool,
}

impl CancelOnDrop {
    /// Armed, raising `flag` on drop.
    pub(crate) fn new(flag: Arc<AtomicBool>) -> Self {
        Self { flag, armed: true }
    }

    /// The work finished: nothing to cancel.
    pub(crate) fn disarm(&mut self) {
        self.armed = false;
    }
}

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        if self.armed {
            self.flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

/// Shared state of the service.
#[derive(Clone)]
pub struct AppState {
    /// The configuration it was started with.
    pub config: Arc<Config>,
    /// Map size limits from the configuration.
    pub map_limits: MapLimits,
    /// Planning workers.
    pub pool: Arc<WorkerPool>,
    /// Metrics registry.
    pub metrics: Arc<Metrics>,
    /// Raised when shutdown begins (readiness turns false, streams close
    /// with 1001).
    pub shutdown: Arc<Shutdown>,
    /// The plan executor (the engine's `execute` outside tests).
    pub executor: Executor,
    /// The learned models, loaded at start-up (`None`: configured off).
    pub models: Option<Arc<ModelRegistry>>,
    /// Planning sessions.
    pub sessions: Arc<sessions::SessionStore>,
    /// Request body bytes in flight (`max_body_bytes_in_flight`).
    pub body_budget: extract::BodyBudget,
    /// Stored maps (`/v1/maps`).
    pub maps: Arc<MapStore>,
}

impl AppState {
    /// State for `config` with the real engine.
    pub fn new(config: Config) -> Self {
        Self::with_executor(config, Arc::new(execute))
    }

    /// State with a custom executor (tests).
    pub fn with_executor(config: Config, executor: Executor) -> Self {
        let pool = WorkerPool::new(config.worker_count(), config.queue_capacity);
        let sessions = sessions::SessionStore::new(sessions::SessionLimits {
            max_sessions: config.max_sessions,
            max_per_key: config.max_sessions_per_key,
            max_bytes: config.max_session_bytes,
            ttl: std::time::Duration::from_secs_f64(config.session_ttl_s),
            max_update_rate: config.max_update_rate,
        });
        let config_map_bytes = config.max_map_store_bytes;
        Self {
            body_budget: extract::BodyBudget::new(config.max_body_bytes_in_flight),
            map_limits: MapLimits {
                max_cells_2d: config.max_cells_2d,
                max_cells_3d: config.max_cells_3d,
                max_raster_cells: config.max_raster_cells,
            },
            config: Arc::new(config),
            pool: Arc::new(pool),
            metrics: Arc::new(Metrics::default()),
            shutdown: Arc::new(Shutdown::default()),
            executor,
            models: None,
            sessions: Arc::new(sessions),
            maps: Arc::new(MapStore::new(config_map_bytes)),
        }
    }

    /// What every request handed to the engine is bound by; `cancel` is
    /// raised when the client goes away.
    pub fn execution_limits(&self, cancel: Option<Arc<AtomicBool>>, owner: Owner) -> PlanContext {
        PlanContext {
            map: self.map_limits,
            max_time_ms_cap: Some(self.config.max_time_ms),
            cancel,
            deadline: None,
            keep_tree: false,
            models: self.models.clone(),
            cache_features: true,
            maps: Some(self.maps.clone()),
            owner,
        }
    }

    /// Records a planned response's planning and model time in the metrics
    /// (single plans and every query of a batch).
    pub fn observe_plan(&self, response: &crate::api::response::PlanResponse) {
        let s = &response.stats;
        let inference_ms = s.inference_time_ms.unwrap_or(0.0) + s.encoder_time_ms.unwrap_or(0.0);
        self.metrics.observe_plan(
            s.planning_time_ms / 1e3,
            response.model.is_some().then_some(inference_ms / 1e3),
        );
    }

    /// The owner of a request: a hash of its bearer key when auth is on
    /// (the auth middleware has already checked the key), `None` when it is
    /// off. Only the hash is kept, so no store holds a key.
    pub fn owner_of(&self, headers: &axum::http::HeaderMap) -> Owner {
        self.owner_of_token(middleware::bearer_token(headers))
    }

    /// [`AppState::owner_of`] for a key given some other way (a stream's
    /// `access_token`).
    pub fn owner_of_token(&self, token: Option<&str>) -> Owner {
        if self.config.api_keys.is_empty() {
            return None;
        }
        Some(sha2::Sha256::digest(token.unwrap_or_default().as_bytes()).into())
    }

    /// Runs `f` on a planning worker: `OVERLOADED` when the queue is full,
    /// `INTERNAL` when the job panicked (its message goes to the log only
    /// through the pool) or the worker vanished.
    ///
    /// # Errors
    /// Those, and `f`'s own error.
    pub async fn on_worker<R: Send + 'static>(
        &self,
        f: impl FnOnce() -> Result<R, ApiError> + Send + 'static,
    ) -> Result<R, ApiError> {
        let rx = self.pool.submit(f).map_err(|_| {
            self.metrics.reject_overload();
            ApiError::new(
                ErrorCode::Overloaded,
                "all planning workers are busy and the queue is full; retry later",
            )
        })?;
        match rx.await {
            Ok(Ok(r)) => r,
            Ok(Err(panic)) => Err(ApiError::new(
                ErrorCode::Internal,
                format!("planner panicked: {}", panic.0),
            )),
            Err(_) => Err(ApiError::new(
                ErrorCode::Internal,
                "planning worker vanished",
            )),
        }
    }

    /// The same state serving `models`.
    pub fn with_models(mut self, models: Option<Arc<ModelRegistry>>) -> Self {
        self.models = models;
        self
    }
}

/// Loads the models `config.models` names (with `config.onnxruntime`, or
/// the default library search), one ONNX Runtime session per worker; the
/// default `models/manifest.json` is found from any working directory
/// ([`crate::bundle`]);
/// `Ok(None)` when `config.models` is empty. The library never downloads
/// anything: the binary (and the tests' helper) fetch a missing ONNX Runtime
/// before calling this.
///
/// # Errors
/// The [`LearnedError`] that names the fix (fetch the library, restore a
/// model file, ...). The service does not start without the models it was
/// told to load.
pub fn load_models(config: &Config) -> Result<Option<Arc<ModelRegistry>>, LearnedError> {
    if config.models.trim().is_empty() {
        return Ok(None);
    }
    let manifest =
        crate::bundle::Bundled::Models.resolve(std::path::Path::new(config.models.trim()))?;
    let explicit = Some(config.onnxruntime.trim())
        .filter(|p| !p.is_empty())
        .map(std::path::Path::new);
    crate::learned::init_runtime(explicit)?;
    let registry = ModelRegistry::load(&manifest, config.worker_count(), config.feature_cache)?;
    Ok(Some(Arc::new(registry)))
}

/// The router with every route and layer.
///
/// Also builds the OpenAPI document (once per process) so that no request
/// ever does.
pub fn app(state: AppState) -> Router {
    let _ = openapi::document_json();
    Router::new()
        .route("/v1/plan", post(routes::plan))
        .route("/v1/plan/batch", post(maps::plan_batch))
        .route("/v1/maps", get(maps::list_maps))
        .route(
            "/v1/maps/{id}",
            get(maps::get_map)
                .put(maps::put_map)
                .delete(maps::delete_map),
        )
        .route("/v1/planners", get(routes::planners))
        .route("/v1/sessions", post(sessions::create))
        .route(
            "/v1/sessions/{id}",
            get(sessions::get).delete(sessions::delete),
        )
        .route("/v1/sessions/{id}/updates", post(sessions::update))
        .route("/v1/sessions/{id}/stream", get(sessions::stream))
        .route("/healthz", get(routes::healthz))
        .route("/readyz", get(routes::readyz))
        .route("/metrics", get(routes::metrics))
        .route("/openapi.json", get(openapi::openapi_json))
        .route("/docs", get(routes::docs))
        .route("/docs/swagger-ui-bundle.js", get(routes::docs_bundle_js))
        .route("/docs/swagger-ui.css", get(routes::docs_css))
        .route("/viewer", get(viewer::page))
        .route("/viewer/app.js", get(viewer::script))
        .route("/viewer/app.css", get(viewer::style))
        .route("/viewer/examples", get(viewer::examples))
        .route("/viewer/examples/{name}", get(viewer::example))
        .fallback(routes::not_found)
        .method_not_allowed_fallback(routes::method_not_allowed)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            middleware::auth,
        ))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            middleware::observe,
        ))
        // Our extractor enforces the limit (also on gzip output); disable
        // axum's default 2 MB cap so it does not answer first.
        .layer(axum::extract::DefaultBodyLimit::disable())
        // Responses to a client that accepts gzip are compressed (plans
        // with trees, stored maps, the docs bundle). Request bodies are
        // decompressed by `extract::JsonBody` instead: it reserves their
        // bytes against the shared body budget while it reads.
        .layer(tower_http::compression::CompressionLayer::new())
        .with_state(state)
}
