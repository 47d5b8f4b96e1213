//! Loading the ONNX Runtime shared library (once per process).
//!
//! `ort` is built with `load-dynamic`: nothing is downloaded at build time
//! and the library is loaded explicitly at run time with
//! [`ort::init_from`], which returns an error (instead of panicking) on a
//! missing file or a wrong version. [`init_runtime`] must run before any
//! session is created; [`crate::learned::LearnedModel`] calls it itself.
//!
//! Search order (first existing file wins):
//! 1. the explicit path (a configured path that does not exist is an error;
//!    there is no fallback past it),
//! 2. `$ORT_DYLIB_PATH`,
//! 3. `vendor/onnxruntime/libonnxruntime.so.1.31.1` (where
//!    `bash scripts/fetch_onnxruntime.sh` puts it) under each of
//!    [`crate::bundle::roots`]: the current directory, the repository around
//!    the executable, the source tree it was built from,
//! 4. `libonnxruntime.so.1.31.1`, then `libonnxruntime.so`, next to the
//!    executable.
//!
//! The library never downloads it: fetching a missing library
//! (`scripts/fetch_onnxruntime.sh`, found by [`Bundled::FetchOnnxRuntime`])
//! is the binary's job, and the tests' helper's, so that a fresh clone's
//! `cargo run --release -- serve` and `cargo test --release` work while a
//! library user never has a script run behind their back.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use super::LearnedError;
use crate::bundle::Bundled;

/// The library's file name (ONNX Runtime 1.31.1, `ort` API 31).
pub const ORT_LIBRARY_FILE: &str = "libonnxruntime.so.1.31.1";

struct Runtime {
    path: PathBuf,
    // Sessions are built against it (`Session::builder(&env)`); it must
    // outlive them, so it lives for the process.
    env: ort::environment::Environment,
}

static RUNTIME: OnceLock<Runtime> = OnceLock::new();
static INIT: Mutex<()> = Mutex::new(());

/// The candidate library paths, in search order (see the module docs).
pub fn candidates(explicit: Option<&Path>) -> Vec<PathBuf> {
    if let Some(p) = explicit {
        return vec![p.to_path_buf()];
    }
    let mut out = Vec::new();
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH").filter(|p| !p.is_empty()) {
        out.push(PathBuf::from(p));
    }
    out.extend(Bundled::OnnxRuntime.candidates());
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        out.push(dir.join(ORT_LIBRARY_FILE));
        out.push(dir.join("libonnxruntime.so"));
    }
    out
}

/// Loads ONNX Runtime once and returns the library's path.
///
/// Later calls return the path loaded first (a process holds one ONNX
/// Runtime), except that an explicit path that does not exist is always an
/// error.
///
/// # Errors
/// [`LearnedError::RuntimeNotFound`] when no candidate exists,
/// [`LearnedError::RuntimeLoad`] when the file is not a loadable ONNX Runtime
/// of a compatible version. Both name `bash scripts/fetch_onnxruntime.sh`.
pub fn init_runtime(explicit: Option<&Path>) -> Result<PathBuf, LearnedError> {
    if let Some(p) = explicit {
        if !p.is_file() {
            return Err(LearnedError::RuntimeNotFound {
                searched: vec![p.to_path_buf()],
            });
        }
    }
    if let Some(rt) = RUNTIME.get() {
        return Ok(rt.path.clone());
    }
    let _guard = INIT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(rt) = RUNTIME.get() {
        return Ok(rt.path.clone());
    }
    let searched = candidates(explicit);
    let Some(path) = searched.iter().find(|p| p.is_file()).cloned() else {
        return Err(LearnedError::RuntimeNotFound { searched });
    };
    let load_err = |message: String| LearnedError::RuntimeLoad {
        path: path.clone(),
        message,
    };
    let env = ort::init_from(&path)
        .map_err(|e| load_err(e.to_string()))?
        .with_name("rrtformer")
        .build()
        .map_err(|e| load_err(e.to_string()))?;
    let _ = RUNTIME.set(Runtime {
        path: path.clone(),
        env,
    });
    tracing::info!(path = %path.display(), "ONNX Runtime loaded");
    Ok(path)
}

/// The loaded library's path, if [`init_runtime`] succeeded.
pub fn loaded_path() -> Option<&'static Path> {
    RUNTIME.get().map(|r| r.path.as_path())
}

/// The process's ONNX Runtime environment, loading the runtime first
/// (default search) when needed.
///
/// # Errors
/// As [`init_runtime`].
pub(crate) fn environment() -> Result<&'static ort::environment::Environment, LearnedError> {
    if RUNTIME.get().is_none() {
        init_runtime(None)?;
    }
    RUNTIME
        .get()
        .map(|r| &r.env)
        .ok_or_else(|| LearnedError::RuntimeNotFound {
            searched: candidates(None),
        })
}
