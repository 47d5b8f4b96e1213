//! `GET /v1/sessions/{id}/stream`: the WebSocket loop. The current plan on
//! connect, then every plan the session publishes (latest wins), and one
//! `ack` or `error` per client message (a binary frame too: it is answered
//! `INVALID_REQUEST`). Errors are redacted like HTTP 5xx bodies
//! ([`crate::http::error::redact`]): an `INTERNAL` detail goes to the log,
//! not to the client.
//!
//! Close codes: 1000 when the session is deleted or expires, 1001 when the
//! server shuts down, 1009 for a message larger than `max_body_bytes`. A
//! `GET` without the upgrade headers is answered with a problem object
//! (400 `INVALID_REQUEST`).

use std::time::Duration;

use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{close_code, CloseFrame, Message, Utf8Bytes, WebSocket, WebSocketUpgrade};
use axum::extract::{Path, State};
use axum::http::HeaderMap;
use axum::response::Response;

use super::handlers::apply_updates;
use super::store::{Owner, SessionHandle};
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::session::{StreamMessage, StreamRequest, UpdateResult};
use crate::http::error::redact;
use crate::http::extract::PARSE_OFF_RUNTIME_BYTES;
use crate::http::responses::{BadRequest, NotFound, Unauthorized};
use crate::http::AppState;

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
                   A binary frame is answered by an `error` (`INVALID_REQUEST`). \
                   Messages: the `StreamRequest` and `StreamMessage` schemas. A `GET` \
                   without the WebSocket upgrade headers answers 400 `INVALID_REQUEST` \
                   (a problem object).",
    params(
        ("id" = String, Path, description = "The session id"),
        ("access_token" = Option<String>, Query, description = "The API key, for clients that \
          cannot set `Authorization` on a WebSocket handshake (browsers); only this route takes \
          it."),
    ),
    responses(
        (status = 101, description = "Switching to the WebSocket protocol. Close codes: \
                                      1000 the session was deleted or expired, 1001 the \
                                      server is shutting down, 1009 a message was larger \
                                      than `max_body_bytes`."),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 404, response = NotFound),
    ),
    security((), ("api_key" = [])),
)]
pub async fn stream(
    State(state): State<AppState>,
    headers: HeaderMap,
    uri: axum::http::Uri,
    Path(id): Path<String>,
    ws: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Result<Response, ApiError> {
    let query_token = crate::http::middleware::stream_token(&uri);
    let token = crate::http::middleware::bearer_token(&headers).or(query_token.as_deref());
    let owner = state.owner_of_token(token);
    let handle = state.sessions.get(&id, &owner)?;
    let ws = ws.map_err(|r| {
        ApiError::new(
            ErrorCode::InvalidRequest,
            format!(
                "this route is a WebSocket; connect with a WebSocket client (GET with \
                 `Connection: upgrade`, `Upgrade: websocket`, `Sec-WebSocket-Version: 13` and \
                 `Sec-WebSocket-Key`): {}",
                r.body_text()
            ),
        )
    })?;
    // One message is one update batch: the same size limit as a body.
    let max = state.config.max_body_bytes;
    Ok(ws
        .max_message_size(max)
        .max_frame_size(max)
        .on_upgrade(move |socket| run_stream(socket, state, id, owner, handle)))
}

async fn close(socket: &mut WebSocket, code: u16, reason: &str) {
    let frame = CloseFrame {
        code,
        reason: reason.into(),
    };
    let _ = socket.send(Message::Close(Some(frame))).await;
}

/// Whether a receive error is a message or frame over the size limit
/// (tungstenite's `CapacityError`, seen through axum's opaque error).
fn is_too_big(e: &axum::Error) -> bool {
    let text = e.to_string();
    text.contains("too long") || text.contains("Space limit exceeded")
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
    let _open = state.shutdown.stream_token();
    let stopping = state.shutdown.wait();
    tokio::pin!(stopping);
    // The current plan, as documented: `reason: null` (the change that
    // made it happened before this client connected).
    let mut first = (*events.borrow_and_update().clone()).clone();
    first.reason = None;
    if !send(&mut socket, &StreamMessage::Plan(Box::new(first))).await {
        return;
    }
    let mut ping = tokio::time::interval(PING_INTERVAL);
    ping.tick().await;
    loop {
        tokio::select! {
            () = &mut stopping => {
                close(&mut socket, close_code::AWAY, "server shutting down").await;
                break;
            }
            changed = events.changed() => {
                if changed.is_err() {
                    close(&mut socket, close_code::NORMAL, "session closed").await;
                    break; // the session is gone
                }
                let event = events.borrow_and_update().clone();
                if !send(&mut socket, &StreamMessage::Plan(Box::new((*event).clone()))).await {
                    break;
                }
            }
            msg = socket.recv() => {
                let reply = match msg {
                    Some(Ok(Message::Text(t))) => handle_message(&state, &id, &owner, t).await,
                    Some(Ok(Message::Binary(_))) => reply(None, Err(ApiError::new(
                        ErrorCode::InvalidRequest,
                        "binary frames are not accepted: send each message as a JSON text frame",
                    ))),
                    Some(Err(e)) if is_too_big(&e) => {
                        let reason = format!("message larger than {} bytes", state.config.max_body_bytes);
                        close(&mut socket, close_code::SIZE, &reason).await;
                        break;
                    }
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                    Some(Ok(_)) => continue, // pings are answered by the library
                };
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

async fn handle_message(
    state: &AppState,
    id: &str,
    owner: &Owner,
    text: Utf8Bytes,
) -> StreamMessage {
    // A message counts against the bytes in flight like a request body,
    // until it is answered.
    let _held = match state.body_budget.reserve(text.len()) {
        Ok(permit) => permit,
        Err(e) => return reply(None, Err(e)),
    };
    let large = text.len() >= PARSE_OFF_RUNTIME_BYTES;
    let parse = move || serde_json::from_str::<StreamRequest>(text.as_str());
    let parsed = if large {
        match tokio::task::spawn_blocking(parse).await {
            Ok(parsed) => parsed,
            Err(_) => {
                let e = ApiError::new(ErrorCode::Internal, "parsing the message failed");
                return reply(None, Err(e));
            }
        }
    } else {
        parse()
    };
    let req = match parsed {
        Ok(r) => r,
        Err(e) => {
            let e = ApiError::new(ErrorCode::InvalidRequest, e.to_string());
            return reply(None, Err(e));
        }
    };
    let seq = req.seq;
    let updates = match (req.update, req.updates) {
        (Some(u), None) => vec![u],
        (None, Some(v)) => v,
        _ => {
            let e = ApiError::new(
                ErrorCode::InvalidRequest,
                "send exactly one of `update` and `updates`",
            );
            return reply(seq, Err(e));
        }
    };
    // Looked up again: the session may have been deleted or expired, and a
    // message keeps it alive like a request does.
    let result = match state.sessions.get(id, owner) {
        Ok(handle) => apply_updates(state, handle, updates).await,
        Err(e) => Err(e),
    };
    reply(seq, result)
}

/// The answer to client message `seq`: an `ack`, or an `error` whose detail
/// a client may see (see [`redact`]).
fn reply(seq: Option<u64>, result: Result<UpdateResult, ApiError>) -> StreamMessage {
    match result {
        Ok(r) => StreamMessage::Ack {
            seq,
            map_version: r.map_version,
            replanned: r.replanned,
        },
        Err(e) => {
            let e = redact(e);
            StreamMessage::Error {
                seq,
                code: e.code,
                detail: e.detail,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::response::IntoResponse;
    use http_body_util::BodyExt;

    #[tokio::test]
    async fn an_internal_error_is_redacted_as_over_http() {
        let raw = "planner panicked: index out of bounds: the len is 3 but the index is 7";
        let err = ApiError::new(ErrorCode::Internal, raw);
        let StreamMessage::Error { seq, code, detail } = reply(Some(4), Err(err.clone())) else {
            panic!("an error message")
        };
        assert_eq!((seq, code), (Some(4), ErrorCode::Internal));
        assert!(!detail.contains("panicked"), "{detail}");
        // The same words as the HTTP 500 body.
        let body = err.into_response().into_body().collect().await.unwrap();
        let problem: serde_json::Value = serde_json::from_slice(&body.to_bytes()).unwrap();
        assert_eq!(problem["detail"], detail.as_str());
        assert_eq!(problem["status"], 500);
        // Other errors keep their detail: it says what to fix.
        let bad = ApiError::new(
            ErrorCode::InvalidUpdate,
            "updates[0]: robot position must be finite",
        );
        let StreamMessage::Error { detail, .. } = reply(None, Err(bad.clone())) else {
            panic!("an error message")
        };
        assert_eq!(detail, bad.detail);
    }
}
