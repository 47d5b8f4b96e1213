//! A file that is not a loadable ONNX Runtime is a clear error, not a panic.
//! Its own test binary (= process): once a process has loaded ONNX Runtime,
//! later calls return the loaded library, so `tests/learned.rs` cannot
//! check this.

use rrtformer::learned::{init_runtime, LearnedError};

#[test]
fn a_non_library_file_is_a_clear_load_error() {
    let path = std::env::temp_dir().join(format!("rrtformer-fake-ort-{}.so", std::process::id()));
    std::fs::write(&path, b"not a shared library").unwrap();
    let err = init_runtime(Some(&path)).unwrap_err();
    std::fs::remove_file(&path).ok();
    assert!(
        matches!(&err, LearnedError::RuntimeLoad { path: p, .. } if p == &path),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("bash scripts/fetch_onnxruntime.sh"), "{msg}");
    assert!(msg.contains("1.31.1"), "{msg}");
}
