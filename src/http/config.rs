//! Service configuration: one typed struct, layered as
//! defaults → optional TOML file (`--config`) → `RRTFORMER_*` environment
//! variables → command-line flags, validated once at start-up.

use std::net::SocketAddr;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// How log lines are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line.
    Json,
}

/// Everything the service can be told.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Listen address.
    pub addr: SocketAddr,
    /// Planning worker threads; 0 = one per core.
    pub workers: usize,
    /// Requests that may wait for a worker; more get 503 `OVERLOADED`.
    pub queue_capacity: usize,
    /// Largest request body, also after gzip decompression, in bytes.
    pub max_body_bytes: usize,
    /// Cap on any request's `max_time_ms`.
    pub max_time_ms: f64,
    /// Largest 2D map, cells.
    pub max_cells_2d: u64,
    /// Largest 3D map, cells.
    pub max_cells_3d: u64,
    /// Grid cells that an `obstacles` map's shapes may cover with their
    /// bounding boxes, all shapes together (the work of rasterising them);
    /// more is 413 `MAP_TOO_LARGE` before any work.
    pub max_raster_cells: u64,
    /// Request bodies (and stream messages) held at once, bytes, all
    /// requests together, counted from the first byte until the answer is
    /// sent; a request that would exceed it gets 503 `OVERLOADED`. A
    /// request's peak memory is about 3× its body, so this bounds the
    /// memory of requests in flight (see docker/README.md).
    pub max_body_bytes_in_flight: usize,
    /// API keys; when non-empty, `/v1` routes need `Authorization: Bearer <key>`.
    pub api_keys: Vec<String>,
    /// Paths that stay open when auth is on. `/docs` also opens everything
    /// under `/docs/` (the page's assets).
    pub auth_exempt: Vec<String>,
    /// Log line format.
    pub log_format: LogFormat,
    /// How long shutdown waits for in-flight requests, ms.
    pub shutdown_grace_ms: u64,
    /// `Retry-After` seconds sent with `OVERLOADED`, `TOO_MANY_SESSIONS` and
    /// `RATE_LIMITED`.
    pub retry_after_s: u64,
    /// The learned models' `manifest.json` (relative to the working
    /// directory), loaded at start-up; empty = run without learned models
    /// (`rrt_star_former` then answers `MODEL_UNAVAILABLE` and the default
    /// planner is `rrt_star`).
    pub models: String,
    /// The ONNX Runtime library; empty = search `ORT_DYLIB_PATH`,
    /// `vendor/onnxruntime/` and the executable's folder.
    pub onnxruntime: String,
    /// Encoder feature maps cached by map content (0 = no cache).
    pub feature_cache: usize,
    /// Planning sessions held at most; more get 503 `TOO_MANY_SESSIONS`.
    pub max_sessions: usize,
    /// Sessions one API key may hold (auth on); more get 503
    /// `TOO_MANY_SESSIONS`.
    pub max_sessions_per_key: usize,
    /// Memory of all sessions together, bytes (each session counts two
    /// bytes per map cell plus 256 KiB); a create that would exceed it gets
    /// 503 `TOO_MANY_SESSIONS` before it plans.
    pub max_session_bytes: u64,
    /// A session idle this long (seconds) is removed; its id answers 404.
    pub session_ttl_s: f64,
    /// Largest `map_patch` of a session update, cells.
    pub max_patch_cells: usize,
    /// Update messages (one update or a batch) a session accepts per
    /// second, with bursts of up to one second's worth; more get 429
    /// `RATE_LIMITED`.
    pub max_update_rate: f64,
    /// Memory of all stored maps together (`PUT /v1/maps/{id}`), bytes:
    /// each map counts its JSON size plus each planning grid built from it;
    /// the least recently used maps are evicted to make room.
    pub max_map_store_bytes: u64,
    /// Most queries in one `POST /v1/plan/batch` (at least 1); more get
    /// 400 `INVALID_REQUEST`. A batch also needs that many free places in
    /// the planning queue (`workers + queue_capacity`), or it gets 503.
    pub max_batch_queries: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            workers: 0,
            queue_capacity: 64,
            max_body_bytes: 64 * 1024 * 1024,
            max_time_ms: 10_000.0,
            max_cells_2d: 4096 * 4096,
            max_cells_3d: 256 * 256 * 256,
            max_raster_cells: crate::map::DEFAULT_MAX_RASTER_CELLS,
            max_body_bytes_in_flight: 256 * 1024 * 1024,
            api_keys: Vec::new(),
            auth_exempt: vec![
                "/healthz".into(),
                "/readyz".into(),
                "/metrics".into(),
                "/openapi.json".into(),
                "/docs".into(),
                "/viewer".into(),
            ],
            log_format: LogFormat::Text,
            shutdown_grace_ms: 15_000,
            retry_after_s: 1,
            models: "models/manifest.json".into(),
            onnxruntime: String::new(),
            feature_cache: crate::learned::DEFAULT_FEATURE_CACHE,
            max_sessions: 1000,
            max_sessions_per_key: 100,
            max_session_bytes: 1024 * 1024 * 1024,
            session_ttl_s: 600.0,
            max_patch_cells: 1 << 20,
            max_update_rate: 50.0,
            max_map_store_bytes: crate::engine::map_store::DEFAULT_MAP_STORE_BYTES,
            max_batch_queries: 64,
        }
    }
}

/// A configuration that cannot be used; the message names the setting.
#[derive(Debug, thiserror::Error)]
#[error("invalid configuration: {0}")]
pub struct ConfigError(pub String);

/// The environment variables the service reads, with the field each sets.
pub const ENV_VARS: [(&str, &str); 25] = [
    ("RRTFORMER_ADDR", "addr"),
    ("RRTFORMER_WORKERS", "workers"),
    ("RRTFORMER_QUEUE_CAPACITY", "queue_capacity"),
    ("RRTFORMER_MAX_BODY_BYTES", "max_body_bytes"),
    ("RRTFORMER_MAX_TIME_MS", "max_time_ms"),
    ("RRTFORMER_MAX_CELLS_2D", "max_cells_2d"),
    ("RRTFORMER_MAX_CELLS_3D", "max_cells_3d"),
    ("RRTFORMER_MAX_RASTER_CELLS", "max_raster_cells"),
    (
        "RRTFORMER_MAX_BODY_BYTES_IN_FLIGHT",
        "max_body_bytes_in_flight",
    ),
    ("RRTFORMER_API_KEYS", "api_keys"),
    ("RRTFORMER_AUTH_EXEMPT", "auth_exempt"),
    ("RRTFORMER_LOG_FORMAT", "log_format"),
    ("RRTFORMER_SHUTDOWN_GRACE_MS", "shutdown_grace_ms"),
    ("RRTFORMER_RETRY_AFTER_S", "retry_after_s"),
    ("RRTFORMER_MODELS", "models"),
    ("RRTFORMER_ONNXRUNTIME", "onnxruntime"),
    ("RRTFORMER_FEATURE_CACHE", "feature_cache"),
    ("RRTFORMER_MAX_SESSIONS", "max_sessions"),
    ("RRTFORMER_MAX_SESSIONS_PER_KEY", "max_sessions_per_key"),
    ("RRTFORMER_MAX_SESSION_BYTES", "max_session_bytes"),
    ("RRTFORMER_SESSION_TTL_S", "session_ttl_s"),
    ("RRTFORMER_MAX_PATCH_CELLS", "max_patch_cells"),
    ("RRTFORMER_MAX_UPDATE_RATE", "max_update_rate"),
    ("RRTFORMER_MAX_MAP_STORE_BYTES", "max_map_store_bytes"),
    ("RRTFORMER_MAX_BATCH_QUERIES", "max_batch_queries"),
];

/// Overrides given on the command line (`None` = not given).
#[derive(Debug, Clone, Default)]
pub struct CliOverrides {
    /// `--addr`.
    pub addr: Option<SocketAddr>,
    /// `--workers`.
    pub workers: Option<usize>,
    /// `--queue-capacity`.
    pub queue_capacity: Option<usize>,
    /// `--max-time-ms`.
    pub max_time_ms: Option<f64>,
    /// `--log-json`.
    pub log_json: bool,
    /// `--models` (`""` = none).
    pub models: Option<String>,
}

fn parse_env<T: std::str::FromStr>(name: &str, value: &str) -> Result<T, ConfigError>
where
    T::Err: std::fmt::Display,
{
    value
        .trim()
        .parse()
        .map_err(|e| ConfigError(format!("{name}={value:?}: {e}")))
}

fn list(value: &str) -> Vec<String> {
    value
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect()
}

impl Config {
    /// Loads the layers in order and validates the result.
    ///
    /// # Errors
    /// [`ConfigError`] for an unreadable or malformed file, an unknown
    /// `RRTFORMER_*` variable, an unparsable value, or a value out of range.
    pub fn load(
        file: Option<&Path>,
        env: impl IntoIterator<Item = (String, String)>,
        cli: &CliOverrides,
    ) -> Result<Self, ConfigError> {
        let mut c = match file {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| ConfigError(format!("cannot read {}: {e}", path.display())))?;
                toml::from_str(&text)
                    .map_err(|e| ConfigError(format!("{}: {e}", path.display())))?
            }
            None => Config::default(),
        };
        for (name, value) in env {
            if !name.starts_with("RRTFORMER_") {
                continue;
            }
            match name.as_str() {
                "RRTFORMER_ADDR" => c.addr = parse_env(&name, &value)?,
                "RRTFORMER_WORKERS" => c.workers = parse_env(&name, &value)?,
                "RRTFORMER_QUEUE_CAPACITY" => c.queue_capacity = parse_env(&name, &value)?,
                "RRTFORMER_MAX_BODY_BYTES" => c.max_body_bytes = parse_env(&name, &value)?,
                "RRTFORMER_MAX_TIME_MS" => c.max_time_ms = parse_env(&name, &value)?,
                "RRTFORMER_MAX_CELLS_2D" => c.max_cells_2d = parse_env(&name, &value)?,
                "RRTFORMER_MAX_CELLS_3D" => c.max_cells_3d = parse_env(&name, &value)?,
                "RRTFORMER_MAX_RASTER_CELLS" => c.max_raster_cells = parse_env(&name, &value)?,
                "RRTFORMER_MAX_BODY_BYTES_IN_FLIGHT" => {
                    c.max_body_bytes_in_flight = parse_env(&name, &value)?
                }
                "RRTFORMER_API_KEYS" => c.api_keys = list(&value),
                "RRTFORMER_AUTH_EXEMPT" => c.auth_exempt = list(&value),
                "RRTFORMER_LOG_FORMAT" => {
                    c.log_format = match value.trim() {
                        "text" => LogFormat::Text,
                        "json" => LogFormat::Json,
                        other => {
                            return Err(ConfigError(format!(
                                "{name}={other:?}: expected text or json"
                            )))
                        }
                    }
                }
                "RRTFORMER_SHUTDOWN_GRACE_MS" => c.shutdown_grace_ms = parse_env(&name, &value)?,
                "RRTFORMER_RETRY_AFTER_S" => c.retry_after_s = parse_env(&name, &value)?,
                "RRTFORMER_MODELS" => c.models = value.trim().to_string(),
                "RRTFORMER_ONNXRUNTIME" => c.onnxruntime = value.trim().to_string(),
                "RRTFORMER_FEATURE_CACHE" => c.feature_cache = parse_env(&name, &value)?,
                "RRTFORMER_MAX_SESSIONS" => c.max_sessions = parse_env(&name, &value)?,
                "RRTFORMER_MAX_SESSIONS_PER_KEY" => {
                    c.max_sessions_per_key = parse_env(&name, &value)?
                }
                "RRTFORMER_MAX_SESSION_BYTES" => c.max_session_bytes = parse_env(&name, &value)?,
                "RRTFORMER_SESSION_TTL_S" => c.session_ttl_s = parse_env(&name, &value)?,
                "RRTFORMER_MAX_PATCH_CELLS" => c.max_patch_cells = parse_env(&name, &value)?,
                "RRTFORMER_MAX_UPDATE_RATE" => c.max_update_rate = parse_env(&name, &value)?,
                "RRTFORMER_MAX_MAP_STORE_BYTES" => {
                    c.max_map_store_bytes = parse_env(&name, &value)?
                }
                "RRTFORMER_MAX_BATCH_QUERIES" => c.max_batch_queries = parse_env(&name, &value)?,
                _ => {
                    let known: Vec<&str> = ENV_VARS.iter().map(|v| v.0).collect();
                    return Err(ConfigError(format!(
                        "unknown environment variable {name}; known: {}",
                        known.join(", ")
                    )));
                }
            }
        }
        if let Some(a) = cli.addr {
            c.addr = a;
        }
        if let Some(w) = cli.workers {
            c.workers = w;
        }
        if let Some(q) = cli.queue_capacity {
            c.queue_capacity = q;
        }
        if let Some(t) = cli.max_time_ms {
            c.max_time_ms = t;
        }
        if cli.log_json {
            c.log_format = LogFormat::Json;
        }
        if let Some(m) = &cli.models {
            c.models = m.clone();
        }
        c.validate()?;
        Ok(c)
    }

    /// Checks ranges.
    ///
    /// # Errors
    /// [`ConfigError`] naming the first bad setting.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.max_time_ms.is_finite() && self.max_time_ms > 0.0) {
            return Err(ConfigError(format!(
                "max_time_ms must be positive, got {}",
                self.max_time_ms
            )));
        }
        if self.max_body_bytes < 1024 {
            return Err(ConfigError(format!(
                "max_body_bytes must be at least 1024, got {}",
                self.max_body_bytes
            )));
        }
        if self.workers > 1024 {
            return Err(ConfigError(format!(
                "workers must be at most 1024, got {}",
                self.workers
            )));
        }
        if self.max_cells_2d == 0 || self.max_cells_3d == 0 || self.max_raster_cells == 0 {
            return Err(ConfigError(
                "max_cells_2d, max_cells_3d and max_raster_cells must be positive".into(),
            ));
        }
        if self.max_body_bytes_in_flight < self.max_body_bytes {
            return Err(ConfigError(format!(
                "max_body_bytes_in_flight ({}) must be at least max_body_bytes ({}), or the \
                 largest allowed body could never be accepted",
                self.max_body_bytes_in_flight, self.max_body_bytes
            )));
        }
        if self.api_keys.iter().any(|k| k.len() < 16) {
            return Err(ConfigError(
                "every API key must be at least 16 characters".into(),
            ));
        }
        if !(self.session_ttl_s.is_finite() && self.session_ttl_s > 0.0) {
            return Err(ConfigError(format!(
                "session_ttl_s must be positive, got {}",
                self.session_ttl_s
            )));
        }
        if !(self.max_update_rate.is_finite() && self.max_update_rate > 0.0) {
            return Err(ConfigError(format!(
                "max_update_rate must be positive, got {}",
                self.max_update_rate
            )));
        }
        if self.max_batch_queries == 0 {
            return Err(ConfigError("max_batch_queries must be at least 1".into()));
        }
        if self.auth_exempt.iter().any(|p| p.starts_with("/v1")) {
            return Err(ConfigError("auth_exempt may not open /v1 routes".into()));
        }
        Ok(())
    }

    /// Worker threads after resolving 0 to the core count.
    pub fn worker_count(&self) -> usize {
        if self.workers == 0 {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        } else {
            self.workers
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    #[test]
    fn layers_apply_in_order() {
        let dir = std::env::temp_dir().join(format!("rrtformer-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("c.toml");
        std::fs::write(
            &file,
            "workers = 3\nqueue_capacity = 5\nmax_time_ms = 2000.0\n",
        )
        .unwrap();
        let c = Config::load(
            Some(&file),
            env(&[("RRTFORMER_QUEUE_CAPACITY", "7"), ("PATH", "/bin")]),
            &CliOverrides {
                max_time_ms: Some(500.0),
                ..CliOverrides::default()
            },
        )
        .unwrap();
        assert_eq!((c.workers, c.queue_capacity, c.max_time_ms), (3, 7, 500.0));
        assert_eq!(c.addr, Config::default().addr);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_configuration_fails_with_the_setting_named() {
        let e = Config::load(
            None,
            env(&[("RRTFORMER_WORKERS", "many")]),
            &CliOverrides::default(),
        )
        .unwrap_err();
        assert!(e.0.contains("RRTFORMER_WORKERS"), "{e}");
        let e = Config::load(
            None,
            env(&[("RRTFORMER_WORKRES", "2")]),
            &CliOverrides::default(),
        )
        .unwrap_err();
        assert!(e.0.contains("unknown environment variable"), "{e}");
        let e = Config::load(
            None,
            env(&[("RRTFORMER_API_KEYS", "short")]),
            &CliOverrides::default(),
        )
        .unwrap_err();
        assert!(e.0.contains("16 characters"), "{e}");
        let e = Config::load(
            None,
            env(&[("RRTFORMER_MAX_TIME_MS", "-1")]),
            &CliOverrides::default(),
        )
        .unwrap_err();
        assert!(e.0.contains("max_time_ms"), "{e}");
        let keys = Config::load(
            None,
            env(&[("RRTFORMER_API_KEYS", "0123456789abcdef, fedcba9876543210")]),
            &CliOverrides::default(),
        )
        .unwrap();
        assert_eq!(keys.api_keys.len(), 2);
    }
}
