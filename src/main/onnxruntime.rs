//! Fetching a missing ONNX Runtime library. The library only searches for
//! it (`rrtformer::learned::runtime`); running a download script is left to
//! programs: the binary, and the tests and examples, which include this one
//! file with `#[path]` so that a fresh clone behaves the same everywhere.

use std::path::PathBuf;

use rrtformer::bundle::Bundled;
use rrtformer::learned::{init_runtime, LearnedError};

/// Loads ONNX Runtime with the default search; when no library is found
/// and the repository's `scripts/fetch_onnxruntime.sh` can be located (from
/// any directory, [`Bundled::FetchOnnxRuntime`]), runs that script once (it
/// takes the library from PyPI's `onnxruntime==1.31.1` wheel into the
/// repository's `vendor/`) and tries again. This is what lets
/// `cargo run --release -- serve` and `cargo test --release` work on a
/// fresh clone.
///
/// # Errors
/// As [`init_runtime`]; a failed fetch leaves the `RuntimeNotFound` error.
pub fn load_or_fetch() -> Result<PathBuf, LearnedError> {
    match init_runtime(None) {
        Err(LearnedError::RuntimeNotFound { searched }) => {
            let Ok(script) = Bundled::FetchOnnxRuntime.locate() else {
                return Err(LearnedError::RuntimeNotFound { searched });
            };
            // With a log subscriber (serve) everything goes through it, so
            // JSON logs stay JSON; without one (plan, tests) plain stderr.
            let logging = tracing::dispatcher::has_been_set();
            if logging {
                tracing::info!(script = %script.display(), "ONNX Runtime not found; fetching it");
            } else {
                eprintln!(
                    "ONNX Runtime not found; running `bash {}` …",
                    script.display()
                );
            }
            let out = std::process::Command::new("bash").arg(&script).output();
            match &out {
                Ok(o) if o.status.success() => {
                    let path = String::from_utf8_lossy(&o.stdout);
                    tracing::info!(path = %path.trim(), "ONNX Runtime fetched");
                }
                Ok(o) => {
                    let stderr = String::from_utf8_lossy(&o.stderr);
                    if logging {
                        tracing::warn!(status = %o.status, stderr = %stderr.trim(), "fetching ONNX Runtime failed");
                    } else {
                        eprint!("{stderr}");
                    }
                }
                Err(e) => tracing::warn!(error = %e, "cannot run bash"),
            }
            init_runtime(None)
        }
        other => other,
    }
}
