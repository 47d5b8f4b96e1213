//! The sim's client side of the service: create and delete a session over
//! HTTP/1.1, and the session stream over a WebSocket.
//!
//! Server messages are parsed leniently (unknown fields and unknown plan
//! reasons are kept, not rejected), since the protocol may grow fields.
//! The HTTP part is a minimal HTTP/1.1 client (plain `http://` only, one
//! request per connection) so that the library needs no HTTP client crate.

use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use serde::Deserialize;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

use super::SimError;

/// Where the service is: `host:port`, and an optional API key.
#[derive(Debug, Clone)]
pub struct Endpoint {
    /// `host:port`.
    pub authority: String,
    /// Sent as `Authorization: Bearer …` when set.
    pub api_key: Option<String>,
}

impl Endpoint {
    /// Parses `ws://host:port`, `http://host:port` or `host:port` (a path
    /// after the authority is ignored).
    ///
    /// # Errors
    /// [`SimError::Client`] for `https`/`wss` or an empty authority.
    pub fn parse(url: &str, api_key: Option<String>) -> Result<Self, SimError> {
        let rest = if let Some(r) = url.strip_prefix("ws://") {
            r
        } else if let Some(r) = url.strip_prefix("http://") {
            r
        } else if url.starts_with("https://") || url.starts_with("wss://") {
            return Err(SimError::Client(format!(
                "{url}: TLS is not supported; use http:// or ws://"
            )));
        } else {
            url
        };
        let authority = rest.split('/').next().unwrap_or_default().to_string();
        if authority.is_empty() {
            return Err(SimError::Client(format!("{url}: no host:port")));
        }
        Ok(Self { authority, api_key })
    }

    /// One HTTP/1.1 request; returns the status and the body.
    ///
    /// # Errors
    /// [`SimError::Client`] on I/O errors or a malformed response.
    pub async fn request(
        &self,
        method: &str,
        path: &str,
        body: Option<&str>,
    ) -> Result<(u16, String), SimError> {
        let io = |e: std::io::Error| SimError::Client(format!("{method} {path}: {e}"));
        let mut stream = tokio::net::TcpStream::connect(&self.authority)
            .await
            .map_err(io)?;
        let mut head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\nAccept: application/json\r\n",
            self.authority
        );
        if let Some(key) = &self.api_key {
            head.push_str(&format!("Authorization: Bearer {key}\r\n"));
        }
        let body = body.unwrap_or("");
        if !body.is_empty() {
            head.push_str(&format!(
                "Content-Type: application/json\r\nContent-Length: {}\r\n",
                body.len()
            ));
        }
        head.push_str("\r\n");
        stream.write_all(head.as_bytes()).await.map_err(io)?;
        stream.write_all(body.as_bytes()).await.map_err(io)?;
        let mut raw = Vec::new();
        stream.read_to_end(&mut raw).await.map_err(io)?;
        parse_response(&raw).map_err(|e| SimError::Client(format!("{method} {path}: {e}")))
    }

    /// `POST /v1/sessions` with `body`; returns the session id.
    ///
    /// # Errors
    /// [`SimError::Client`] for transport errors; [`SimError::Server`] with
    /// the status and body when it is not 201.
    pub async fn create_session(&self, body: &serde_json::Value) -> Result<String, SimError> {
        let (status, text) = self
            .request("POST", "/v1/sessions", Some(&body.to_string()))
            .await?;
        if status != 201 {
            return Err(SimError::Server { status, body: text });
        }
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| SimError::Client(format!("session response: {e}")))?;
        v["id"]
            .as_str()
            .map(String::from)
            .ok_or_else(|| SimError::Client(format!("session response without id: {text}")))
    }

    /// `DELETE /v1/sessions/{id}` (best effort).
    pub async fn delete_session(&self, id: &str) {
        let _ = self
            .request("DELETE", &format!("/v1/sessions/{id}"), None)
            .await;
    }

    /// Opens `GET /v1/sessions/{id}/stream`.
    ///
    /// # Errors
    /// [`SimError::Client`] when the upgrade fails.
    pub async fn connect(&self, id: &str) -> Result<Stream, SimError> {
        let url = format!("ws://{}/v1/sessions/{id}/stream", self.authority);
        let mut req = url
            .as_str()
            .into_client_request()
            .map_err(|e| SimError::Client(format!("{url}: {e}")))?;
        if let Some(key) = &self.api_key {
            let value = format!("Bearer {key}")
                .parse()
                .map_err(|e| SimError::Client(format!("api key: {e}")))?;
            req.headers_mut().insert("authorization", value);
        }
        // Nagle off: a tick's message must not wait for the server's
        // delayed ACK of the previous one.
        let (ws, _) = tokio_tungstenite::connect_async_with_config(req, None, true)
            .await
            .map_err(|e| SimError::Client(format!("{url}: {e}")))?;
        Ok(Stream { ws })
    }
}

fn parse_response(raw: &[u8]) -> Result<(u16, String), String> {
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or("no header end")?;
    let head = String::from_utf8_lossy(&raw[..split]);
    let body = &raw[split + 4..];
    let status: u16 = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or("no status")?;
    let chunked = head.lines().any(|l| {
        let l = l.to_ascii_lowercase();
        l.starts_with("transfer-encoding:") && l.contains("chunked")
    });
    let body = if chunked {
        dechunk(body)?
    } else {
        body.to_vec()
    };
    Ok((status, String::from_utf8_lossy(&body).into_owned()))
}

fn dechunk(mut b: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    loop {
        let eol = b.windows(2).position(|w| w == b"\r\n").ok_or("bad chunk")?;
        let size_text = String::from_utf8_lossy(&b[..eol]);
        let size = usize::from_str_radix(size_text.split(';').next().unwrap_or("").trim(), 16)
            .map_err(|e| format!("bad chunk size: {e}"))?;
        b = &b[eol + 2..];
        if size == 0 {
            return Ok(out);
        }
        if b.len() < size + 2 {
            return Err("truncated chunk".into());
        }
        out.extend_from_slice(&b[..size]);
        b = &b[size + 2..];
    }
}

/// A plan as the sim needs it (other fields ignored).
#[derive(Debug, Clone, Deserialize)]
pub struct Plan {
    /// `solved` or `no_path` (or a future status).
    pub status: String,
    /// Waypoints.
    #[serde(default)]
    pub path: Vec<Vec<f64>>,
    /// The planner's statistics (only the planning time is read).
    #[serde(default)]
    pub stats: Option<PlanStats>,
}

/// The part of a plan's `stats` the sim reports.
#[derive(Debug, Clone, Deserialize)]
pub struct PlanStats {
    /// Server-side planning time of this plan, ms.
    #[serde(default)]
    pub planning_time_ms: Option<f64>,
}

impl Plan {
    /// Whether it has a path to follow.
    pub fn solved(&self) -> bool {
        self.status == "solved" && self.path.len() >= 2
    }
}

/// A message from the server on the stream.
#[derive(Debug, Clone)]
pub enum ServerMessage {
    /// `plan`.
    Plan {
        /// The map version it is valid on.
        map_version: u64,
        /// Why it changed (`None` for the first).
        reason: Option<String>,
        /// The plan.
        plan: Plan,
    },
    /// `ack`.
    Ack {
        /// The echoed seq.
        seq: Option<u64>,
        /// The map version after the update.
        map_version: u64,
        /// Whether the plan changed.
        replanned: bool,
    },
    /// `error`.
    Error {
        /// The echoed seq.
        seq: Option<u64>,
        /// The error code.
        code: String,
        /// The detail.
        detail: String,
    },
    /// A message of another type (kept for the report).
    Other(String),
}

#[derive(Deserialize)]
struct Raw {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    map_version: Option<u64>,
    #[serde(default)]
    reason: Option<String>,
    #[serde(default)]
    plan: Option<Plan>,
    #[serde(default)]
    seq: Option<u64>,
    #[serde(default)]
    replanned: Option<bool>,
    #[serde(default)]
    code: Option<String>,
    #[serde(default)]
    detail: Option<String>,
}

/// Parses one server message.
///
/// # Errors
/// A description when it is not JSON or a known type lacks a field.
pub fn parse_message(text: &str) -> Result<ServerMessage, String> {
    let r: Raw = serde_json::from_str(text).map_err(|e| format!("{e}: {text}"))?;
    let missing = |f: &str| format!("{} message without {f}: {text}", r.kind);
    Ok(match r.kind.as_str() {
        "plan" => ServerMessage::Plan {
            map_version: r.map_version.ok_or_else(|| missing("map_version"))?,
            reason: r.reason,
            plan: r.plan.ok_or_else(|| missing("plan"))?,
        },
        "ack" => ServerMessage::Ack {
            seq: r.seq,
            map_version: r.map_version.ok_or_else(|| missing("map_version"))?,
            replanned: r.replanned.ok_or_else(|| missing("replanned"))?,
        },
        "error" => ServerMessage::Error {
            seq: r.seq,
            code: r.code.unwrap_or_default(),
            detail: r.detail.unwrap_or_default(),
        },
        _ => ServerMessage::Other(text.to_string()),
    })
}

/// The session stream.
pub struct Stream {
    ws: tokio_tungstenite::WebSocketStream<
        tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>,
    >,
}

impl Stream {
    /// Sends one JSON message.
    ///
    /// # Errors
    /// [`SimError::Client`] when the socket is closed.
    pub async fn send(&mut self, v: &serde_json::Value) -> Result<(), SimError> {
        self.ws
            .send(Message::Text(v.to_string().into()))
            .await
            .map_err(|e| SimError::Client(format!("stream send: {e}")))
    }

    /// The next server message within `timeout` (`Ok(None)` on timeout);
    /// pings and other frames are skipped.
    ///
    /// # Errors
    /// [`SimError::Client`] when the stream ends or a message is malformed.
    pub async fn next(&mut self, timeout: Duration) -> Result<Option<ServerMessage>, SimError> {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            let msg = match tokio::time::timeout_at(deadline, self.ws.next()).await {
                Err(_) => return Ok(None),
                Ok(None) => return Err(SimError::Client("stream closed by the server".into())),
                Ok(Some(Err(e))) => return Err(SimError::Client(format!("stream: {e}"))),
                Ok(Some(Ok(m))) => m,
            };
            match msg {
                Message::Text(t) => {
                    return parse_message(t.as_str())
                        .map(Some)
                        .map_err(SimError::Client)
                }
                Message::Close(_) => {
                    return Err(SimError::Client("stream closed by the server".into()))
                }
                _ => continue,
            }
        }
    }

    /// Closes the stream (best effort).
    pub async fn close(mut self) {
        let _ = self.ws.close(None).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_with_extra_fields_and_new_reasons_parse() {
        let m = parse_message(
            r#"{"type":"plan","map_version":3,"reason":"improved","extra":1,
                "plan":{"status":"solved","path":[[0,0],[1,1]],"cost":1.4,"new":{}}}"#,
        )
        .unwrap();
        match m {
            ServerMessage::Plan {
                map_version,
                reason,
                plan,
            } => {
                assert_eq!(map_version, 3);
                assert_eq!(reason.as_deref(), Some("improved"));
                assert!(plan.solved());
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            parse_message(r#"{"type":"ack","seq":4,"map_version":1,"replanned":false,"x":0}"#),
            Ok(ServerMessage::Ack {
                seq: Some(4),
                replanned: false,
                ..
            })
        ));
        assert!(matches!(
            parse_message(r#"{"type":"hello"}"#),
            Ok(ServerMessage::Other(_))
        ));
    }

    #[test]
    fn chunked_and_plain_responses_parse() {
        let plain = b"HTTP/1.1 201 Created\r\ncontent-length: 2\r\n\r\n{}";
        assert_eq!(parse_response(plain).unwrap(), (201, "{}".to_string()));
        let chunked =
            b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n3\r\nabc\r\n2\r\nde\r\n0\r\n\r\n";
        assert_eq!(parse_response(chunked).unwrap(), (200, "abcde".to_string()));
    }

    #[test]
    fn endpoints_parse() {
        assert_eq!(
            Endpoint::parse("ws://127.0.0.1:9/x", None)
                .unwrap()
                .authority,
            "127.0.0.1:9"
        );
        assert_eq!(
            Endpoint::parse("http://h:1", None).unwrap().authority,
            "h:1"
        );
        assert!(Endpoint::parse("https://h:1", None).is_err());
    }
}
