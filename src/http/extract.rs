//! The JSON body extractor for `/v1`: media type and encoding checks, gzip
//! bodies (with the size limit applied to the *decompressed* bytes too), the
//! budget of body bytes in flight, parsing large bodies off the async
//! threads, and rejections in the service's problem format, never axum's
//! plain text; and [`QueryParams`], the query string the same way.

use std::io::Read;
use std::sync::{Arc, Mutex};

use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Query, Request};
use axum::http::header;
use axum::http::request::Parts;
use futures_util::StreamExt;
use serde::de::DeserializeOwned;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::api::problem::{ApiError, ErrorCode};

/// Bodies at least this large are parsed on a blocking thread, so that the
/// async threads keep answering (`/healthz` among them) while a 64 MiB map
/// is parsed; smaller ones are cheaper to parse in place.
pub(crate) const PARSE_OFF_RUNTIME_BYTES: usize = 256 * 1024;

/// The budget of request body bytes held at once, all requests together
/// (`max_body_bytes_in_flight`), counted in KiB.
#[derive(Debug, Clone)]
pub struct BodyBudget {
    permits: Arc<Semaphore>,
    bytes: usize,
}

impl BodyBudget {
    /// A budget of `bytes`.
    pub fn new(bytes: usize) -> Self {
        Self {
            permits: Arc::new(Semaphore::new(Self::kib(bytes))),
            bytes,
        }
    }

    fn kib(bytes: usize) -> usize {
        bytes.div_ceil(1024).min(Semaphore::MAX_PERMITS)
    }

    /// Takes `bytes` more from the budget, or `OVERLOADED` when that would
    /// exceed it (retry later: bodies in flight finish and give it back).
    ///
    /// # Errors
    /// `OVERLOADED` as above.
    pub fn reserve(&self, bytes: usize) -> Result<OwnedSemaphorePermit, ApiError> {
        let n = u32::try_from(Self::kib(bytes)).unwrap_or(u32::MAX);
        self.permits.clone().try_acquire_many_owned(n).map_err(|_| {
            ApiError::new(
                ErrorCode::Overloaded,
                format!(
                    "the service holds its maximum of {} bytes of request bodies in flight \
                     (max_body_bytes_in_flight); retry later",
                    self.bytes
                ),
            )
        })
    }

    /// Bytes of the budget now free (for tests and metrics).
    pub fn available_bytes(&self) -> usize {
        self.permits.available_permits() * 1024
    }
}

/// The part of the [`BodyBudget`] a request holds, released when the
/// request's response is ready (the middleware that created it drops it).
#[derive(Debug, Clone, Default)]
pub struct BodyReservation(Arc<Mutex<Vec<OwnedSemaphorePermit>>>);

impl BodyReservation {
    /// Keeps `permit` until the reservation is dropped.
    pub fn hold(&self, permit: OwnedSemaphorePermit) {
        if let Ok(mut held) = self.0.lock() {
            held.push(permit);
        }
    }
}

/// Largest body, also after decompression (set by the router).
#[derive(Debug, Clone, Copy)]
pub struct BodyLimit(pub usize);

/// A query string of type `T`; a malformed one (e.g. a parameter given
/// twice: schemathesis sent `?include=null&include=null`) is a 400
/// `INVALID_REQUEST` problem, not axum's plain-text rejection.
#[derive(Debug)]
pub struct QueryParams<T>(pub T);

impl<S, T> FromRequestParts<S> for QueryParams<T>
where
    S: Send + Sync,
    T: DeserializeOwned,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        Query::<T>::from_request_parts(parts, state)
            .await
            .map(|Query(q)| QueryParams(q))
            .map_err(|e| ApiError::new(ErrorCode::InvalidRequest, e.body_text()))
    }
}

/// A JSON request body of type `T`.
#[derive(Debug)]
pub struct JsonBody<T>(pub T);

impl<S, T> FromRequest<S> for JsonBody<T>
where
    S: Send + Sync,
    T: DeserializeOwned + Send + 'static,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, _state: &S) -> Result<Self, Self::Rejection> {
        let limit = req
            .extensions()
            .get::<BodyLimit>()
            .map(|l| l.0)
            .unwrap_or(64 * 1024 * 1024);
        let headers = req.headers();
        let media_ok = headers
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .map(|v| {
                let essence = v
                    .split(';')
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_ascii_lowercase();
                essence == "application/json" || essence.ends_with("+json")
            })
            .unwrap_or(false);
        if !media_ok {
            return Err(ApiError::new(
                ErrorCode::UnsupportedMediaType,
                "send the body as Content-Type: application/json",
            ));
        }
        let gzip = match headers
            .get(header::CONTENT_ENCODING)
            .and_then(|v| v.to_str().ok())
        {
            None => false,
            Some(v) if v.trim().eq_ignore_ascii_case("identity") => false,
            Some(v) if v.trim().eq_ignore_ascii_case("gzip") => true,
            Some(v) => {
                return Err(ApiError::new(
                    ErrorCode::UnsupportedMediaType,
                    format!("Content-Encoding {v:?} is not supported; use gzip or none"),
                ))
            }
        };
        let declared = headers
            .get(header::CONTENT_LENGTH)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse::<usize>().ok());
        if declared.is_some_and(|n| n > limit) {
            return Err(too_large(limit));
        }
        let budget = req.extensions().get::<BodyBudget>().cloned();
        let reservation = req.extensions().get::<BodyReservation>().cloned();
        let hold = move |bytes: usize| -> Result<(), ApiError> {
            if let (Some(budget), Some(held)) = (&budget, &reservation) {
                held.hold(budget.reserve(bytes)?);
            }
            Ok(())
        };
        // Reserve what the client declared before reading any of it; a body
        // without a length reserves as it arrives.
        let mut reserved = declared.unwrap_or(0);
        hold(reserved)?;
        let mut stream = req.into_body().into_data_stream();
        let mut body = Vec::with_capacity(declared.unwrap_or(0));
        while let Some(chunk) = stream.next().await {
            let chunk = chunk.map_err(|e| {
                ApiError::new(
                    ErrorCode::InvalidRequest,
                    format!("reading the body failed: {e}"),
                )
            })?;
            if body.len() + chunk.len() > limit {
                return Err(too_large(limit));
            }
            body.extend_from_slice(&chunk);
            if body.len() > reserved {
                // In steps of 64 KiB (fewer semaphore calls), never past
                // the body limit (a budget is at least that large).
                let more = (body.len() - reserved).max(64 * 1024).min(limit - reserved);
                hold(more)?;
                reserved += more;
            }
        }
        let body = Bytes::from(body);
        let parse = move || -> Result<T, ApiError> {
            let plain = if gzip {
                let out = gunzip(&body, limit)?;
                // The compressed body is dropped before parsing; the
                // decompressed one is reserved on top of it.
                drop(body);
                hold(out.len())?;
                Bytes::from(out)
            } else {
                body
            };
            serde_json::from_slice(&plain).map_err(|e| {
                ApiError::new(ErrorCode::InvalidRequest, format!("invalid JSON body: {e}"))
            })
        };
        let value = if reserved >= PARSE_OFF_RUNTIME_BYTES || gzip {
            tokio::task::spawn_blocking(parse).await.map_err(|_| {
                ApiError::new(ErrorCode::Internal, "parsing the request body failed")
            })??
        } else {
            parse()?
        };
        Ok(JsonBody(value))
    }
}

fn too_large(limit: usize) -> ApiError {
    ApiError::new(
        ErrorCode::PayloadTooLarge,
        format!("the request body exceeds the limit of {limit} bytes"),
    )
}

/// Decompresses at most `limit` bytes; more is `PAYLOAD_TOO_LARGE`.
fn gunzip(bytes: &[u8], limit: usize) -> Result<Vec<u8>, ApiError> {
    let mut out = Vec::new();
    let mut decoder = flate2::read::GzDecoder::new(bytes).take(limit as u64 + 1);
    decoder
        .read_to_end(&mut out)
        .map_err(|e| ApiError::new(ErrorCode::InvalidRequest, format!("invalid gzip body: {e}")))?;
    if out.len() > limit {
        return Err(too_large(limit));
    }
    Ok(out)
}
