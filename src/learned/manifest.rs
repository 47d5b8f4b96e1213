//! `models/manifest.json` (written by `models/training/export.py`), typed:
//! the parts the service reads — each model's graph files with their
//! sha256, its step and the branch length it was trained on. Every other
//! field (training figures, shapes for people, provenance) is ignored here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::LearnedError;

/// The manifest.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct Manifest {
    /// The models by name.
    #[serde(default)]
    pub models: BTreeMap<String, ManifestEntry>,
}

/// One model.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ManifestEntry {
    /// Its files.
    #[serde(default)]
    pub files: ModelFiles,
    /// How coordinates are normalised (its `step`).
    #[serde(default)]
    pub normalisation: Option<Normalisation>,
    /// The training configuration (`step`, `max_nodes`).
    #[serde(default)]
    pub config: Option<TrainingConfig>,
    /// The sampler graph's description (`max_nodes_trained`).
    #[serde(default)]
    pub sampler: Option<SamplerGraph>,
}

/// The graph files of a model, relative to the manifest's folder.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ModelFiles {
    /// The encoder graph.
    pub encoder: Option<FileRef>,
    /// The sampler graph.
    pub sampler: Option<FileRef>,
    /// The encoder graph as exported from PyTorch, where `encoder` is a
    /// graph rebuilt from it (`models/training/compact.py`).
    pub encoder_exported: Option<FileRef>,
    /// The sampler graph as exported, where `sampler` is the compact one.
    pub sampler_exported: Option<FileRef>,
}

/// A file and, when listed, its expected sha256 (lowercase hex).
#[derive(Debug, Clone, Deserialize)]
pub struct FileRef {
    /// Relative to the manifest's folder.
    pub path: String,
    /// Checked when the model loads.
    pub sha256: Option<String>,
}

/// `normalisation`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct Normalisation {
    /// The step between training nodes, in normalised coordinates.
    pub step: Option<f64>,
}

/// `config`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct TrainingConfig {
    /// As [`Normalisation::step`] (older manifests).
    pub step: Option<f64>,
    /// Branch tokens seen in training (older manifests).
    pub max_nodes: Option<usize>,
}

/// `sampler`.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct SamplerGraph {
    /// Branch tokens seen in training.
    pub max_nodes_trained: Option<usize>,
}

impl Manifest {
    /// Reads and parses `path`.
    ///
    /// # Errors
    /// [`LearnedError::Manifest`] when it cannot be read or parsed.
    pub fn read(path: &Path) -> Result<Self, LearnedError> {
        let err = |message: String| LearnedError::Manifest {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        serde_json::from_str(&text).map_err(|e| err(e.to_string()))
    }

    /// The entry of `name`.
    ///
    /// # Errors
    /// [`LearnedError::Manifest`] (naming `path`) when there is none.
    pub fn entry(&self, name: &str, path: &Path) -> Result<&ManifestEntry, LearnedError> {
        self.models.get(name).ok_or_else(|| LearnedError::Manifest {
            path: PathBuf::from(path),
            message: format!("no model named `{name}`"),
        })
    }
}

impl ManifestEntry {
    /// The file listed for graph `key` (`"encoder"` or `"sampler"`, or
    /// `"encoder_exported"` / `"sampler_exported"`).
    pub fn file(&self, key: &str) -> Option<&FileRef> {
        match key {
            "encoder" => self.files.encoder.as_ref(),
            "sampler" => self.files.sampler.as_ref(),
            "encoder_exported" => self.files.encoder_exported.as_ref(),
            "sampler_exported" => self.files.sampler_exported.as_ref(),
            _ => None,
        }
    }

    /// The training step, normalised: `normalisation.step`, else
    /// `config.step`.
    pub fn step(&self) -> Option<f64> {
        self.normalisation
            .as_ref()
            .and_then(|n| n.step)
            .or_else(|| self.config.as_ref().and_then(|c| c.step))
    }

    /// The branch length trained on: `sampler.max_nodes_trained`, else
    /// `config.max_nodes`.
    pub fn max_nodes(&self) -> Option<usize> {
        self.sampler
            .as_ref()
            .and_then(|s| s.max_nodes_trained)
            .or_else(|| self.config.as_ref().and_then(|c| c.max_nodes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped manifest parses, and reads what the loader needs.
    #[test]
    fn the_shipped_manifest_reads() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models/manifest.json"));
        let m = Manifest::read(path).unwrap();
        let e = m.entry("rrtformer2d", path).unwrap();
        assert_eq!(e.file("encoder").unwrap().path, "rrtformer2d.encoder.onnx");
        assert_eq!(
            e.file("sampler").unwrap().sha256.as_deref().map(str::len),
            Some(64)
        );
        assert_eq!(e.step(), Some(0.04));
        assert!(e.max_nodes().is_some());
        assert!(m.entry("nope", path).is_err());
    }

    #[test]
    fn older_fields_are_the_fallback() {
        let e: ManifestEntry =
            serde_json::from_str(r#"{"config": {"step": 0.05, "max_nodes": 12}, "extra": 1}"#)
                .unwrap();
        assert_eq!((e.step(), e.max_nodes()), (Some(0.05), Some(12)));
        assert!(e.file("encoder").is_none());
    }
}
