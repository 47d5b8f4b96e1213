//! Cross-cutting request handling: request ids and tracing spans, metrics,
//! body limits, and API-key auth.

use std::time::Instant;

use axum::extract::{MatchedPath, Request, State};
use axum::http::{header, HeaderValue};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use subtle::ConstantTimeEq;
use tracing::Instrument;

use super::extract::{BodyLimit, BodyReservation};
use super::AppState;
use crate::api::problem::{ApiError, ErrorCode};

/// The request id header.
pub const REQUEST_ID: &str = "x-request-id";

fn valid_request_id(v: &HeaderValue) -> Option<String> {
    let s = v.to_str().ok()?;
    (!s.is_empty() && s.len() <= 128 && s.bytes().all(|b| b.is_ascii_graphic()))
        .then(|| s.to_string())
}

/// Request id (echoed or generated), a tracing span around the request,
/// per-route metrics and the body limit for the JSON extractor.
pub async fn observe(State(state): State<AppState>, mut req: Request, next: Next) -> Response {
    let started = Instant::now();
    let id = req
        .headers()
        .get(REQUEST_ID)
        .and_then(valid_request_id)
        .unwrap_or_else(|| uuid::Uuid::new_v4().to_string());
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_else(|| "unmatched".into());
    req.extensions_mut()
        .insert(BodyLimit(state.config.max_body_bytes));
    // The body bytes this request reserves are held until its response is
    // ready (or the client goes away and this future is dropped).
    let reservation = BodyReservation::default();
    req.extensions_mut().insert(state.body_budget.clone());
    req.extensions_mut().insert(reservation.clone());
    let span =
        tracing::info_span!("request", request_id = %id, method = %req.method(), route = %route);
    let mut resp = next.run(req).instrument(span.clone()).await;
    drop(reservation);
    let elapsed = started.elapsed().as_secs_f64();
    let status = resp.status().as_u16();
    state.metrics.observe_request(&route, status, elapsed);
    span.in_scope(|| tracing::info!(status, latency_ms = elapsed * 1e3, "request finished"));
    if let Ok(v) = HeaderValue::from_str(&id) {
        resp.headers_mut().insert(REQUEST_ID, v);
    }
    if resp.headers().contains_key(header::RETRY_AFTER) {
        resp.headers_mut().insert(
            header::RETRY_AFTER,
            HeaderValue::from(state.config.retry_after_s),
        );
    }
    resp
}

/// The token of an `Authorization: Bearer <token>` header (the scheme name
/// is case-insensitive, RFC 9110 §11.1).
pub(crate) fn bearer_token(headers: &axum::http::HeaderMap) -> Option<&str> {
    headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().split_once(' '))
        .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
        .map(|(_, token)| token.trim())
}

/// The API key a session stream's URL carries (`?access_token=<key>`):
/// a browser's WebSocket cannot send an `Authorization` header, so the
/// stream route alone also takes the key there (the logs name the route,
/// never the query).
pub(crate) fn stream_token(uri: &axum::http::Uri) -> Option<String> {
    #[derive(serde::Deserialize)]
    struct TokenQuery {
        access_token: Option<String>,
    }
    let path = uri.path();
    if !(path.starts_with("/v1/sessions/") && path.ends_with("/stream")) {
        return None;
    }
    axum::extract::Query::<TokenQuery>::try_from_uri(uri)
        .ok()
        .and_then(|q| q.0.access_token)
}

/// API-key auth: with keys configured, every path not in `auth_exempt`
/// (and always every `/v1` path) needs `Authorization: Bearer <key>` (the
/// session stream also `?access_token=<key>`, [`stream_token`]); an
/// exempt `/docs` or `/viewer` also exempts the paths under it. Keys
/// are compared in constant time and never logged.
pub async fn auth(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let keys = &state.config.api_keys;
    if keys.is_empty() {
        return next.run(req).await;
    }
    let path = req.uri().path();
    let exempt = !path.starts_with("/v1")
        && state.config.auth_exempt.iter().any(|p| {
            p == path
                || (matches!(p.as_str(), "/docs" | "/viewer") && path.starts_with(&format!("{p}/")))
        });
    if exempt {
        return next.run(req).await;
    }
    let query_token = stream_token(req.uri());
    let presented = bearer_token(req.headers()).or(query_token.as_deref());
    let ok = presented.is_some_and(|p| {
        // Check every key so the time does not depend on which one matched.
        keys.iter().fold(0u8, |acc, k| {
            acc | p.as_bytes().ct_eq(k.as_bytes()).unwrap_u8()
        }) == 1
    });
    if ok {
        next.run(req).await
    } else {
        ApiError::new(
            ErrorCode::Unauthorized,
            "send Authorization: Bearer <api key>",
        )
        .into_response()
    }
}
