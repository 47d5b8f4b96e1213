//! The learned (RRT*former) sampler: ONNX Runtime, the two exported graphs,
//! and a [`crate::planning::Sampler`] that draws from their predictions.
//!
//! - [`runtime`]: finds and loads the ONNX Runtime shared library
//!   (`ort` with `load-dynamic`; fetched by `bash scripts/fetch_onnxruntime.sh`).
//! - [`model`]: [`LearnedModel`] — the encoder (`map → features`, once per
//!   map) and the sampler graph (`features, branch tokens, start, goal →
//!   Gaussian mixture over the next offset`), batch 1.
//! - [`sampler`]: [`LearnedSampler`] — branch selection, resampling,
//!   prediction caching, mixture draws, uniform mixing and statistics.
//! - [`guide`]: [`Guide`] — the cost-to-go field over the model grid that a
//!   guided model reads as a second channel and the sampler ranks nodes by.
//! - [`manifest`]: `models/manifest.json`, typed (files and sha256, step,
//!   trained branch length).
//! - [`registry`]: [`ModelRegistry`] — the models a process serves (one per
//!   dimension, sha256-checked against the manifest) and a bounded cache of
//!   encoder features keyed by map content.
//!
//! The graphs' contract (shapes, normalisation, mask convention) is the one
//! `models/training/export.py` writes and `models/training/README.md`
//! documents. Nothing here knows about HTTP; errors are [`LearnedError`]s,
//! never panics.

pub mod guide;
pub mod manifest;
pub mod model;
pub mod registry;
mod resample;
pub mod runtime;
pub mod sampler;
mod worker;

use std::path::PathBuf;

pub use guide::{Guide, GUIDE_CLIP};
pub use model::{Features, LearnedModel, Mixture, ModelInfo};
pub use registry::{EncodeJob, MapFeatures, ModelRegistry, Prepared, DEFAULT_FEATURE_CACHE};
pub use resample::resample_occupancy;
pub use runtime::{init_runtime, ORT_LIBRARY_FILE};
pub use sampler::{LearnedSampler, LearnedSamplerConfig, LearnedStats};

/// The command that fetches the ONNX Runtime library; named in errors.
pub const FETCH_COMMAND: &str = "bash scripts/fetch_onnxruntime.sh";

/// Everything that can go wrong loading or running the learned sampler.
#[derive(Debug, thiserror::Error)]
pub enum LearnedError {
    /// No ONNX Runtime library at any searched location.
    #[error(
        "ONNX Runtime library not found (searched: {}); run `{FETCH_COMMAND}` \
         or set ORT_DYLIB_PATH to libonnxruntime.so.1.31.1",
        display_paths(.searched)
    )]
    RuntimeNotFound {
        /// The locations tried, in order.
        searched: Vec<PathBuf>,
    },
    /// A library was found but could not be loaded (not a library, wrong
    /// ONNX Runtime version, ...).
    #[error(
        "cannot load ONNX Runtime from {}: {message}; run `{FETCH_COMMAND}` \
         to fetch the expected version (1.31.1)",
        .path.display()
    )]
    RuntimeLoad {
        /// The library that failed.
        path: PathBuf,
        /// ONNX Runtime's / the loader's message.
        message: String,
    },
    /// A bundled default (the models' manifest) is nowhere to be found.
    #[error(transparent)]
    NotBundled(#[from] crate::bundle::NotBundled),
    /// A model file is missing, unreadable or not a valid ONNX graph.
    #[error("cannot load model file {}: {message}", .path.display())]
    ModelFile {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// `manifest.json` is missing, malformed or lacks the model.
    #[error("model manifest {}: {message}", .path.display())]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The graphs do not have the expected inputs/outputs, or an input has
    /// the wrong size.
    #[error("model shape mismatch: {0}")]
    Shape(String),
    /// ONNX Runtime failed while running a graph.
    #[error("inference failed: {0}")]
    Inference(String),
}

fn display_paths(paths: &[PathBuf]) -> String {
    if paths.is_empty() {
        return "nothing".into();
    }
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
