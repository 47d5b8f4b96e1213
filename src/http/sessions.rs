//! Planning sessions over HTTP: the in-memory store (ids, owners, idle
//! expiry, the session and update-rate limits), the thin handlers of
//! `/v1/sessions`, the stream, and the background improvements.
//!
//! Sessions live in this process's memory only: behind several replicas a
//! client must reach the replica that created its session (the ingress
//! hashes on the client's `X-Session-Key`, see `docker/README.md`), and
//! after a restart its id answers 404 (create a new one).
//! With auth on, a session is visible only to the API key that created it;
//! other keys get 404, as for an unknown id.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use tokio::sync::watch;
use uuid::Uuid;

use super::extract::JsonBody;
use super::openapi::{
    BadRequest, Internal, NotFound, Overloaded, PayloadTooLarge, TooManyRequests, Unauthorized,
    Unprocessable, UnsupportedMediaType,
};
use super::AppState;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::request::PlanRequest;
use crate::api::response::PlanResponse;
use crate::session::{Applied, ReplanReason, Session, Update, UpdateLimits};

/// A hash of the API key that created a session (`None` with auth off).
type Owner = Option<[u8; 32]>;

struct Entry {
    owner: Owner,
    last_used: Instant,
    handle: SessionHandle,
}

/// A session and the channel its plans are published on.
#[derive(Clone)]
pub struct SessionHandle {
    /// The session (locked only by planning workers, never on the async
    /// runtime: a re-plan may hold it for `replan_time_ms`).
    pub session: Arc<Mutex<Session>>,
    /// The latest plan event; every stream watches it. A watch channel keeps
    /// only the newest value, so a slow reader skips intermediate plans
    /// (latest wins) instead of buffering them.
    pub events: Arc<watch::Sender<Arc<PlanEvent>>>,
    /// What `GET /v1/sessions/{id}` answers, replaced after every change
    /// (the lock is held only to swap the pointer).
    view: Arc<RwLock<Arc<SessionInfo>>>,
    /// Admission of update messages (`max_update_rate`).
    rate: Arc<Mutex<TokenBucket>>,
    /// An improvement is queued or running.
    improving: Arc<AtomicBool>,
    /// Raised to stop a running improvement that a change made moot.
    improve_cancel: Arc<AtomicBool>,
}

impl SessionHandle {
    fn info(&self) -> Arc<SessionInfo> {
        self.view.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Publishes `s` after a change: a re-plan (or improvement) is pushed
    /// to every stream; a trimmed or kept plan on a new map version
    /// replaces the latest event silently, so that a stream opened later
    /// starts from it.
    fn publish(&self, s: &Session, reason: Option<ReplanReason>, silent_change: bool) {
        let id = self.info().id.clone();
        *self.view.write().unwrap_or_else(|e| e.into_inner()) = Arc::new(info_of(id, s));
        let event = |reason| {
            Arc::new(PlanEvent {
                map_version: s.map_version(),
                reason,
                plan: s.plan().clone(),
            })
        };
        if reason.is_some() {
            self.events.send_replace(event(reason));
        } else if silent_change {
            self.events.send_if_modified(|e| {
                *e = event(e.reason);
                false
            });
        }
    }
}

/// A token bucket: `rate` tokens per second, holding at most `burst`.
#[derive(Debug)]
struct TokenBucket {
    tokens: f64,
    burst: f64,
    rate: f64,
    last: Instant,
}

impl TokenBucket {
    fn new(rate: f64) -> Self {
        let burst = rate.max(1.0);
        Self {
            tokens: burst,
            burst,
            rate,
            last: Instant::now(),
        }
    }

    fn try_take(&mut self) -> bool {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + dt * self.rate).min(self.burst);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

fn info_of(id: String, s: &Session) -> SessionInfo {
    SessionInfo {
        id,
        map_version: s.map_version(),
        robot: s.robot().to_vec(),
        goal: s.goal().to_vec(),
        plan: s.plan().clone(),
        updates_applied: s.updates_applied(),
        replans: s.replans(),
        improvements: s.improvements(),
    }
}

/// A `plan` message: the plan for `map_version`, and why it changed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PlanEvent {
    /// The map version the plan is valid on.
    pub map_version: u64,
    /// Why it changed (`null` for the plan sent when a stream opens).
    #[schema(required = true)]
    pub reason: Option<ReplanReason>,
    /// The plan.
    pub plan: PlanResponse,
}

/// The sessions of this process.
pub struct SessionStore {
    entries: Mutex<HashMap<Uuid, Entry>>,
    max_sessions: usize,
    ttl: Duration,
    max_update_rate: f64,
}

fn not_found(id: &str) -> ApiError {
    ApiError::new(
        ErrorCode::NotFound,
        format!("no session {id} (it may have expired after its idle TTL; create a new one)"),
    )
}

impl SessionStore {
    /// A store holding at most `max_sessions`, each removed after `ttl`
    /// without a request, each taking at most `max_update_rate` update
    /// messages per second.
    pub fn new(max_sessions: usize, ttl: Duration, max_update_rate: f64) -> Self {
        Self {
            entries: Mutex::new(HashMap::new()),
            max_sessions,
            ttl,
            max_update_rate,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<Uuid, Entry>> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn sweep(&self, entries: &mut HashMap<Uuid, Entry>) {
        let ttl = self.ttl;
        entries.retain(|_, e| e.last_used.elapsed() < ttl);
    }

    /// Adds a session and returns its new (random, v4) id.
    ///
    /// # Errors
    /// `TOO_MANY_SESSIONS` at the limit (after removing expired ones).
    pub fn insert(&self, owner: Owner, session: Session) -> Result<Uuid, ApiError> {
        let mut entries = self.lock();
        self.sweep(&mut entries);
        if entries.len() >= self.max_sessions {
            return Err(ApiError::new(
                ErrorCode::TooManySessions,
                format!(
                    "the service holds its maximum of {} sessions; delete one or retry later",
                    self.max_sessions
                ),
            ));
        }
        let id = Uuid::new_v4();
        let first = PlanEvent {
            map_version: session.map_version(),
            reason: None,
            plan: session.plan().clone(),
        };
        let (events, _) = watch::channel(Arc::new(first));
        let view = info_of(id.to_string(), &session);
        entries.insert(
            id,
            Entry {
                owner,
                last_used: Instant::now(),
                handle: SessionHandle {
                    session: Arc::new(Mutex::new(session)),
                    events: Arc::new(events),
                    view: Arc::new(RwLock::new(Arc::new(view))),
                    rate: Arc::new(Mutex::new(TokenBucket::new(self.max_update_rate))),
                    improving: Arc::new(AtomicBool::new(false)),
                    improve_cancel: Arc::new(AtomicBool::new(false)),
                },
            },
        );
        Ok(id)
    }

    /// The session `id` if it exists, has not expired and belongs to
    /// `owner`; touching it restarts its idle TTL.
    ///
    /// # Errors
    /// `NOT_FOUND` otherwise.
    pub fn get(&self, id: &str, owner: &Owner) -> Result<SessionHandle, ApiError> {
        let uuid = Uuid::parse_str(id).map_err(|_| not_found(id))?;
        let mut entries = self.lock();
        self.sweep(&mut entries);
        match entries.get_mut(&uuid) {
            Some(e) if &e.owner == owner => {
                e.last_used = Instant::now();
                Ok(e.handle.clone())
            }
            _ => Err(not_found(id)),
        }
    }

    /// Removes the session `id` of `owner`.
    ///
    /// # Errors
    /// `NOT_FOUND` as for [`SessionStore::get`].
    pub fn remove(&self, id: &str, owner: &Owner) -> Result<(), ApiError> {
        let uuid = Uuid::parse_str(id).map_err(|_| not_found(id))?;
        let mut entries = self.lock();
        self.sweep(&mut entries);
        match entries.get(&uuid) {
            Some(e) if &e.owner == owner => {
                entries.remove(&uuid);
                Ok(())
            }
            _ => Err(not_found(id)),
        }
    }

    /// Sessions held now (expired ones included until the next sweep).
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether no session is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The owner of a request: a hash of its bearer key when auth is on (the
/// auth middleware has already checked the key).
fn owner_of(state: &AppState, headers: &HeaderMap) -> Owner {
    if state.config.api_keys.is_empty() {
        return None;
    }
    let token = super::middleware::bearer_token(headers).unwrap_or_default();
    Some(Sha256::digest(token.as_bytes()).into())
}

/// `POST /v1/sessions` response.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionCreated {
    /// The session id (UUID v4); use it in the session's URLs.
    pub id: String,
    /// Always 0 for a new session.
    pub map_version: u64,
    /// The first plan.
    pub plan: PlanResponse,
}

/// `GET /v1/sessions/{id}` response.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionInfo {
    /// The session id.
    pub id: String,
    /// The current map version.
    pub map_version: u64,
    /// The robot's last known position.
    pub robot: Vec<f64>,
    /// The current goal.
    pub goal: Vec<f64>,
    /// The latest plan (valid on `map_version`, from `robot` to `goal`).
    pub plan: PlanResponse,
    /// Updates applied so far.
    pub updates_applied: u64,
    /// Re-plans so far (the first plan and improvements not counted).
    pub replans: u64,
    /// Improved plans installed after re-plans.
    pub improvements: u64,
}

/// One update or a batch, applied in order and atomically.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum UpdateBatch {
    /// A single update.
    One(Update),
    /// Several updates.
    Many(Vec<Update>),
}

/// `POST /v1/sessions/{id}/updates` response.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct UpdateResult {
    /// The map version after the batch.
    pub map_version: u64,
    /// Whether the plan was recomputed.
    pub replanned: bool,
    /// Why (`null` when the plan was kept: still free on the new map).
    #[schema(required = true)]
    pub reason: Option<ReplanReason>,
    /// The current plan.
    pub plan: PlanResponse,
}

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
    let limits = state.execution_limits(None);
    let session = state
        .on_worker(move || Session::open(&req, req.params.replan_time_ms, &limits))
        .await?;
    let plan = session.plan().clone();
    let id = state.sessions.insert(owner_of(&state, &headers), session)?;
    let body = SessionCreated {
        id: id.to_string(),
        map_version: 0,
        plan,
    };
    Ok((StatusCode::CREATED, Json(body)).into_response())
}

/// `GET /v1/sessions/{id}`.
#[utoipa::path(
    get,
    path = "/v1/sessions/{id}",
    tag = "sessions",
    operation_id = "get_session",
    summary = "A session's state",
    params(("id" = String, Path, description = "The session id")),
    responses(
        (status = 200, description = "The session.", body = SessionInfo),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
    ),
    security((), ("api_key" = [])),
)]
pub async fn get(
    State(state): State<AppState>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<Json<SessionInfo>, ApiError> {
    let handle = state.sessions.get(&id, &owner_of(&state, &headers))?;
    Ok(Json((*handle.info()).clone()))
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
    state.sessions.remove(&id, &owner_of(&state, &headers))?;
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
    let handle = state.sessions.get(&id, &owner_of(&state, &headers))?;
    let updates = match batch {
        UpdateBatch::One(u) => vec![u],
        UpdateBatch::Many(v) => v,
    };
    apply_updates(&state, handle, updates).await.map(Json)
}

/// Applies `updates` to a session on a planning worker and publishes a new
/// plan to its streams when it changed (shared by the HTTP route and the
/// stream); after a re-plan, schedules an improvement.
async fn apply_updates(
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
    let limits = state.execution_limits(None);
    let update_limits = UpdateLimits {
        max_patch_cells: state.config.max_patch_cells,
        ..UpdateLimits::default()
    };
    let h = handle.clone();
    let result = state
        .on_worker(move || {
            let mut s = h.session.lock().unwrap_or_else(|e| e.into_inner());
            let before = s.map_version();
            let applied: Applied = s.apply(&updates, &update_limits, &limits)?;
            if applied.reason.is_some() || applied.map_version != before {
                // A running improvement works on an outdated map or plan.
                h.improve_cancel.store(true, Ordering::SeqCst);
            }
            h.publish(
                &s,
                applied.reason,
                applied.plan_changed || applied.map_version != before,
            );
            Ok(UpdateResult {
                map_version: applied.map_version,
                replanned: applied.reason.is_some(),
                reason: applied.reason,
                plan: s.plan().clone(),
            })
        })
        .await?;
    if result.replanned && result.reason != Some(ReplanReason::Improved) {
        spawn_improvement(state, handle);
    }
    Ok(result)
}

/// Starts an improvement of a session's new plan (anytime RRT* from its
/// tree for another `replan_time_ms`) when a worker can be spared: at most
/// one per session, and only while another worker stays free for updates,
/// so improvements never queue in front of them. A better path is pushed
/// with `reason: improved`.
fn spawn_improvement(state: &AppState, handle: SessionHandle) {
    let spare = state.pool.size().saturating_sub(1).max(1);
    if state.pool.gauges().admitted.load(Ordering::SeqCst) >= spare
        || handle.improving.swap(true, Ordering::SeqCst)
    {
        return;
    }
    let state = state.clone();
    tokio::spawn(async move {
        let limits = state.execution_limits(Some(handle.improve_cancel.clone()));
        let h = handle.clone();
        let _ = state
            .on_worker(move || {
                h.improve_cancel.store(false, Ordering::SeqCst);
                let job = h
                    .session
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .improvement();
                // The session is not locked while the job runs.
                if let Some(done) = job.and_then(|j| j.run(&limits)) {
                    let mut s = h.session.lock().unwrap_or_else(|e| e.into_inner());
                    if s.finish_improvement(done) {
                        h.publish(&s, Some(ReplanReason::Improved), false);
                    }
                }
                Ok(())
            })
            .await;
        handle.improving.store(false, Ordering::SeqCst);
    });
}

/// A message from a stream client: one update or a batch, with an optional
/// client sequence number echoed in the answer.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StreamRequest {
    /// Echoed in the `ack` or `error`.
    #[serde(default)]
    pub seq: Option<u64>,
    /// One update.
    #[serde(default)]
    pub update: Option<Update>,
    /// Several updates, applied in order and atomically.
    #[serde(default)]
    pub updates: Option<Vec<Update>>,
}

/// A message from the server on a stream.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StreamMessage {
    /// The plan changed (also sent once when the stream opens).
    Plan(Box<PlanEvent>),
    /// An update message was applied.
    Ack {
        /// The client's `seq`.
        #[schema(required = true)]
        seq: Option<u64>,
        /// The map version after it.
        map_version: u64,
        /// Whether the plan changed (a `plan` message follows).
        replanned: bool,
    },
    /// An update message was rejected; the session is unchanged.
    Error {
        /// The client's `seq`.
        #[schema(required = true)]
        seq: Option<u64>,
        /// The stable error code (`INVALID_UPDATE`, ...).
        code: ErrorCode,
        /// What was wrong.
        detail: String,
    },
}

/// Interval of the server's keep-alive pings.
const PING_INTERVAL: Duration = Duration::from_secs(20);

/// `GET /v1/sessions/{id}/stream`.
#[utoipa::path(
    get,
    path = "/v1/sessions/{id}/stream",
    tag = "sessions",
    operation_id = "stream_session",
    summary = "Stream updates and plans (WebSocket)",
    description = "Upgrades to a WebSocket. The server first sends the current `plan` \
                   message, then a `plan` message whenever the plan changes (from this or \
                   any other client, or the HTTP `updates` route; a slow reader gets the \
                   latest plan, not every intermediate one). The client sends \
                   `{\"seq\": n, \"update\": {…}}` or `{\"seq\": n, \"updates\": […]}`; \
                   each is answered by an `ack` or an `error` (the session unchanged). \
                   Messages: the `StreamRequest` and `StreamMessage` schemas.",
    params(("id" = String, Path, description = "The session id")),
    responses(
        (status = 101, description = "Switching to the WebSocket protocol."),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
    ),
    security((), ("api_key" = [])),
)]
pub async fn stream(
    State(state): State<AppState>,
    headers: HeaderMap,
    Path(id): Path<String>,
    ws: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    let owner = owner_of(&state, &headers);
    let handle = state.sessions.get(&id, &owner)?;
    // One message is one update batch: the same size limit as a body.
    let max = state.config.max_body_bytes;
    Ok(ws
        .max_message_size(max)
        .max_frame_size(max)
        .on_upgrade(move |socket| run_stream(socket, state, id, owner, handle)))
}

async fn send(socket: &mut WebSocket, msg: &StreamMessage) -> bool {
    match serde_json::to_string(msg) {
        Ok(text) => socket.send(Message::Text(text.into())).await.is_ok(),
        Err(_) => false,
    }
}

async fn run_stream(
    mut socket: WebSocket,
    state: AppState,
    id: String,
    owner: Owner,
    handle: SessionHandle,
) {
    let mut events = handle.events.subscribe();
    // Hold only the receiver: when the session is deleted or expires, its
    // sender is dropped and `changed()` ends this stream.
    drop(handle);
    let first = events.borrow_and_update().clone();
    if !send(
        &mut socket,
        &StreamMessage::Plan(Box::new((*first).clone())),
    )
    .await
    {
        return;
    }
    let mut ping = tokio::time::interval(PING_INTERVAL);
    ping.tick().await;
    loop {
        tokio::select! {
            changed = events.changed() => {
                if changed.is_err() {
                    break; // the session is gone
                }
                let event = events.borrow_and_update().clone();
                if !send(&mut socket, &StreamMessage::Plan(Box::new((*event).clone()))).await {
                    break;
                }
            }
            msg = socket.recv() => {
                let text = match msg {
                    Some(Ok(Message::Text(t))) => t,
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                    Some(Ok(_)) => continue, // pings are answered by the library
                };
                let reply = handle_message(&state, &id, &owner, text.as_str()).await;
                if !send(&mut socket, &reply).await {
                    break;
                }
            }
            _ = ping.tick() => {
                if socket.send(Message::Ping(Vec::new().into())).await.is_err() {
                    break;
                }
            }
        }
    }
}

async fn handle_message(state: &AppState, id: &str, owner: &Owner, text: &str) -> StreamMessage {
    let req: StreamRequest = match serde_json::from_str(text) {
        Ok(r) => r,
        Err(e) => {
            return StreamMessage::Error {
                seq: None,
                code: ErrorCode::InvalidRequest,
                detail: e.to_string(),
            }
        }
    };
    let seq = req.seq;
    let updates = match (req.update, req.updates) {
        (Some(u), None) => vec![u],
        (None, Some(v)) => v,
        _ => {
            return StreamMessage::Error {
                seq,
                code: ErrorCode::InvalidRequest,
                detail: "send exactly one of `update` and `updates`".into(),
            }
        }
    };
    // Looked up again: the session may have been deleted or expired, and a
    // message keeps it alive like a request does.
    let result = match state.sessions.get(id, owner) {
        Ok(handle) => apply_updates(state, handle, updates).await,
        Err(e) => Err(e),
    };
    match result {
        Ok(r) => StreamMessage::Ack {
            seq,
            map_version: r.map_version,
            replanned: r.replanned,
        },
        Err(e) => StreamMessage::Error {
            seq,
            code: e.code,
            detail: e.detail,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::PlanContext;
    use serde_json::json;

    fn session() -> Session {
        let req: PlanRequest = serde_json::from_value(json!({
            "map": {"format": "grid", "size": [20, 10], "resolution": 1.0, "cells": vec![0; 200]},
            "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
            "params": {"seed": 3, "max_time_ms": 20}
        }))
        .unwrap();
        Session::open(&req, None, &PlanContext::default()).unwrap()
    }

    fn patch(x: usize, v: i8) -> Update {
        serde_json::from_value(
            json!({"type": "map_patch", "x": x, "y": 0, "width": 1, "height": 9, "data": vec![v; 9]}),
        )
        .unwrap()
    }

    #[tokio::test]
    async fn a_slow_watcher_gets_the_latest_plan_not_every_one() {
        let store = SessionStore::new(10, Duration::from_secs(60), 100.0);
        let id = store.insert(None, session()).unwrap();
        let handle = store.get(&id.to_string(), &None).unwrap();
        let mut watcher = handle.events.subscribe();
        watcher.borrow_and_update();
        // Three re-plans while the watcher does not read.
        let limits = PlanContext::default();
        for (x, v) in [(10, 100), (10, 0), (12, 100)] {
            let mut s = handle.session.lock().unwrap();
            let a = s
                .apply(&[patch(x, v)], &UpdateLimits::default(), &limits)
                .unwrap();
            handle.publish(&s, a.reason.or(Some(ReplanReason::Blocked)), false);
        }
        watcher.changed().await.unwrap();
        let seen = watcher.borrow_and_update().clone();
        assert_eq!(seen.map_version, 3, "the newest plan, not the first");
        assert!(!watcher.has_changed().unwrap(), "nothing else is queued");
        // A silent change (a trimmed or kept plan) is not pushed, but a
        // stream opened later starts from it; GET reflects it at once.
        let far = patch(0, 100);
        {
            let mut s = handle.session.lock().unwrap();
            s.apply(&[far], &UpdateLimits::default(), &limits).unwrap();
            handle.publish(&s, None, true);
        }
        assert!(!watcher.has_changed().unwrap());
        assert_eq!(handle.events.subscribe().borrow().map_version, 4);
        assert_eq!(handle.info().map_version, 4);
    }

    #[test]
    fn the_token_bucket_admits_a_burst_then_the_rate() {
        let mut b = TokenBucket::new(2.0);
        assert!(b.try_take() && b.try_take());
        assert!(!b.try_take());
        b.last -= Duration::from_millis(600);
        assert!(b.try_take(), "1.2 tokens came back");
        assert!(!b.try_take());
    }
}
