//! The two exported graphs of one model, batch 1.
//!
//! * `<name>.encoder.onnx`: `occupancy [1, 1, H, W]` (3D `[1, 1, Z, Y, X]`),
//!   float32, 1 = blocked, at the model's size → `features [1, C, h, w]`.
//!   Run once per map; the caller caches the [`Features`].
//! * `<name>.sampler.onnx`: `features`, `tokens [1, L, D]` (normalised
//!   coordinates, x first, oldest first), `mask [1, L]` (1 = real node,
//!   left-aligned, at least one), `start [1, D]`, `goal [1, D]` →
//!   `logits [1, K]`, `means [1, K, T, D]` (the offsets of the next `T`
//!   nodes from the last real token: one trajectory per component; `T` is
//!   the model's horizon, read from the graph, and a graph with `means
//!   [1, K, D]` has `T = 1`), `log_stds` of the same shape.
//!
//! # Sessions and `&mut self`
//!
//! `ort`'s `Session::run` takes `&mut self`, so each graph is held in a small
//! pool of `Mutex<Session>` (default one session per graph, one intra-op
//! thread each, full graph optimisation). A call takes the first free
//! session (`try_lock`) and otherwise waits on one picked round-robin, so
//! the model is `Sync` and can be shared (`Arc<LearnedModel>`) between
//! planner threads; with `pool_size` sessions, that many calls run in
//! parallel. One planning request is single-threaded, so the default pool of
//! one serialises only concurrent requests.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use super::manifest::{Manifest, ManifestEntry};
use ort::environment::Environment;
use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;
use ort::value::TensorRef;

use super::runtime::environment;
use super::LearnedError;

/// Static facts about a loaded model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// Model name (`rrtformer2d`, ...).
    pub name: String,
    /// Spatial dimension, 2 or 3.
    pub dim: usize,
    /// The encoder's input size per axis, x first.
    pub model_size: Vec<usize>,
    /// The training step (branch resampling spacing), normalised units.
    pub step: f64,
    /// Branch length (nodes) the sampler was trained on.
    pub max_nodes: usize,
    /// Mixture components K.
    pub n_components: usize,
    /// Future nodes predicted per call, `T` (1 = the next node only).
    pub horizon: usize,
    /// Whether the encoder takes the cost-to-go guide as a second channel
    /// ([`super::guide`]): its input is `[1, 2, ...]` instead of `[1, 1, ...]`.
    pub guided: bool,
    /// SHA-256 of the encoder graph file, hex.
    pub encoder_sha256: String,
    /// SHA-256 of the sampler graph file, hex.
    pub sampler_sha256: String,
}

/// Encoder output for one map (batch 1): shape `[1, C, ...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// The tensor's shape, batch first.
    pub shape: Vec<usize>,
    /// Row-major values.
    pub data: Vec<f32>,
}

/// One predicted mixture of trajectories: per component, diagonal
/// Gaussians over the offsets of the next `T` nodes from the last real node
/// (normalised units).
#[derive(Debug, Clone, PartialEq)]
pub struct Mixture {
    /// Component logits, `K`.
    pub logits: Vec<f32>,
    /// Means, `K × T × D` row-major.
    pub means: Vec<f32>,
    /// Log standard deviations, `K × T × D` row-major.
    pub log_stds: Vec<f32>,
    /// Horizon `T`.
    pub horizon: usize,
    /// Dimension `D`.
    pub dim: usize,
}

impl Mixture {
    /// Number of components `K`.
    pub fn components(&self) -> usize {
        self.logits.len()
    }

    /// Index of waypoint `t`'s first coordinate of component `k` in
    /// [`Mixture::means`] / [`Mixture::log_stds`].
    pub fn at(&self, k: usize, t: usize) -> usize {
        (k * self.horizon + t) * self.dim
    }
}

struct Pool {
    sessions: Vec<Mutex<Session>>,
    next: AtomicUsize,
}

impl Pool {
    fn get(&self) -> MutexGuard<'_, Session> {
        for s in &self.sessions {
            if let Ok(g) = s.try_lock() {
                return g;
            }
        }
        let i = self.next.fetch_add(1, Ordering::Relaxed) % self.sessions.len();
        self.sessions[i].lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// An encoder + sampler graph pair, ready to run (batch 1).
pub struct LearnedModel {
    info: ModelInfo,
    encoder: Pool,
    sampler: Pool,
}

impl std::fmt::Debug for LearnedModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedModel")
            .field("info", &self.info)
            .field("pool_size", &self.encoder.sessions.len())
            .finish()
    }
}

/// Which of a manifest entry's graphs [`LearnedModel::load_with`] opens.
#[derive(Debug, Clone, Copy)]
enum Graphs {
    /// `files.encoder` / `files.sampler`: what the service runs.
    Listed,
    /// `files.*_exported` where listed: the graphs as exported from PyTorch.
    Exported,
}

fn model_err(path: &Path, message: impl std::fmt::Display) -> LearnedError {
    LearnedError::ModelFile {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

fn open_session(env: &Environment, path: &Path) -> Result<Session, LearnedError> {
    if !path.is_file() {
        return Err(model_err(path, "file does not exist"));
    }
    Session::builder(env)
        .map_err(|e| model_err(path, e))?
        .with_intra_threads(1)
        .map_err(|e| model_err(path, e))?
        .with_inter_threads(1)
        .map_err(|e| model_err(path, e))?
        .with_optimization_level(GraphOptimizationLevel::All)
        .map_err(|e| model_err(path, e))?
        .commit_from_file(path)
        .map_err(|e| model_err(path, e))
}

fn input_shape(s: &Session, name: &str, path: &Path) -> Result<Vec<i64>, LearnedError> {
    outlet_shape(s.inputs(), name, path, "input")
}

fn outlet_shape(
    outlets: &[ort::value::Outlet],
    name: &str,
    path: &Path,
    what: &str,
) -> Result<Vec<i64>, LearnedError> {
    let o = outlets.iter().find(|o| o.name() == name).ok_or_else(|| {
        LearnedError::Shape(format!("{} has no {what} named `{name}`", path.display()))
    })?;
    o.dtype()
        .tensor_shape()
        .map(|s| s.to_vec())
        .ok_or_else(|| LearnedError::Shape(format!("{what} `{name}` is not a tensor")))
}

/// SHA-256 of a file, lowercase hex.
fn file_sha256(path: &Path) -> Result<String, LearnedError> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).map_err(|e| model_err(path, e))?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Checks a graph file against the manifest's `files.<key>.sha256`, when the
/// manifest has one, and returns the file's digest.
fn verified_sha256(
    path: &Path,
    entry: Option<&ManifestEntry>,
    key: &str,
) -> Result<String, LearnedError> {
    if !path.is_file() {
        return Err(model_err(path, "file does not exist"));
    }
    let actual = file_sha256(path)?;
    let expected = entry
        .and_then(|e| e.file(key)?.sha256.as_deref())
        .map(str::to_ascii_lowercase);
    match expected {
        Some(exp) if exp != actual => Err(model_err(
            path,
            format!(
                "sha256 is {actual} but the manifest lists {exp}; the file is corrupt or \
                 out of date (restore it from git, or re-export the model)"
            ),
        )),
        _ => Ok(actual),
    }
}

impl LearnedModel {
    /// Loads `<dir>/<name>.encoder.onnx` and `<dir>/<name>.sampler.onnx`.
    /// When `<dir>/manifest.json` has an entry for `name`, its file names,
    /// step and trained branch length are used; otherwise the sizes come
    /// from the graphs and the step defaults to 4 cells.
    ///
    /// # Errors
    /// A missing or corrupt file is [`LearnedError::ModelFile`]; ONNX Runtime
    /// problems are [`LearnedError::RuntimeNotFound`] / `RuntimeLoad`.
    pub fn load(dir: &Path, name: &str) -> Result<Self, LearnedError> {
        let path = dir.join("manifest.json");
        let manifest = if path.is_file() {
            Manifest::read(&path).ok()
        } else {
            None
        };
        let entry = manifest.as_ref().and_then(|m| m.models.get(name));
        Self::load_with(dir, name, entry, 1, Graphs::Listed)
    }

    /// As [`LearnedModel::load`], but the graphs as exported from PyTorch
    /// where the manifest lists them (`files.encoder_exported`,
    /// `files.sampler_exported`: the reference the compact graphs the
    /// service runs are checked against), the listed ones otherwise.
    ///
    /// # Errors
    /// As [`LearnedModel::load`].
    pub fn load_exported(dir: &Path, name: &str) -> Result<Self, LearnedError> {
        let manifest = Manifest::read(&dir.join("manifest.json")).ok();
        let entry = manifest.as_ref().and_then(|m| m.models.get(name));
        Self::load_with(dir, name, entry, 1, Graphs::Exported)
    }

    /// Loads the model `name` listed in a `manifest.json` (e.g.
    /// `models/manifest.json`); file paths are relative to its directory.
    ///
    /// # Errors
    /// [`LearnedError::Manifest`] when the manifest is unreadable or lacks
    /// `name`; otherwise as [`LearnedModel::load`].
    pub fn from_manifest(
        manifest: &Path,
        name: &str,
        pool_size: usize,
    ) -> Result<Self, LearnedError> {
        let parsed = Manifest::read(manifest)?;
        let entry = parsed.entry(name, manifest)?;
        let dir = manifest.parent().unwrap_or(Path::new("."));
        Self::load_with(dir, name, Some(entry), pool_size, Graphs::Listed)
    }

    fn load_with(
        dir: &Path,
        name: &str,
        entry: Option<&ManifestEntry>,
        pool_size: usize,
        graphs: Graphs,
    ) -> Result<Self, LearnedError> {
        let env = environment()?;
        // The manifest key of each graph: its exported variant where asked
        // for and listed.
        let key = |graph: &'static str, exported: &'static str| match graphs {
            Graphs::Exported if entry.is_some_and(|e| e.file(exported).is_some()) => exported,
            _ => graph,
        };
        let (enc_key, smp_key) = (
            key("encoder", "encoder_exported"),
            key("sampler", "sampler_exported"),
        );
        let file = |graph: &str, key: &str| -> PathBuf {
            let default = format!("{name}.{graph}.onnx");
            dir.join(
                entry
                    .and_then(|e| e.file(key))
                    .map_or(default, |f| f.path.clone()),
            )
        };
        let (enc_path, smp_path) = (file("encoder", enc_key), file("sampler", smp_key));
        let encoder_sha256 = verified_sha256(&enc_path, entry, enc_key)?;
        let sampler_sha256 = verified_sha256(&smp_path, entry, smp_key)?;
        let pool_size = pool_size.max(1);
        let mut encoders = Vec::with_capacity(pool_size);
        let mut samplers = Vec::with_capacity(pool_size);
        for _ in 0..pool_size {
            encoders.push(open_session(env, &enc_path)?);
            samplers.push(open_session(env, &smp_path)?);
        }

        let occ = input_shape(&encoders[0], "occupancy", &enc_path)?;
        if !(occ.len() == 4 || occ.len() == 5)
            || occ[2..].iter().any(|&s| s <= 0)
            || !(occ[1] == 1 || occ[1] == 2)
        {
            return Err(LearnedError::Shape(format!(
                "encoder input `occupancy` has shape {occ:?}; expected [B, C, H, W] or [B, C, Z, Y, X] \
                 with C = 1 (occupancy) or 2 (occupancy and the cost-to-go guide) and fixed sizes"
            )));
        }
        let guided = occ[1] == 2;
        let dim = occ.len() - 2;
        // Array axes are [y, x] / [z, y, x]; model_size is x first.
        let model_size: Vec<usize> = occ[2..].iter().rev().map(|&s| s as usize).collect();
        outlet_shape(encoders[0].outputs(), "features", &enc_path, "output")?;
        for n in ["features", "tokens", "mask", "start", "goal"] {
            input_shape(&samplers[0], n, &smp_path)?;
        }
        let logits = outlet_shape(samplers[0].outputs(), "logits", &smp_path, "output")?;
        let means = outlet_shape(samplers[0].outputs(), "means", &smp_path, "output")?;
        outlet_shape(samplers[0].outputs(), "log_stds", &smp_path, "output")?;
        let horizon = match means.as_slice() {
            [_, _, _] => 1,
            [_, _, t, _] if *t > 0 => *t as usize,
            _ => {
                return Err(LearnedError::Shape(format!(
                    "sampler output `means` has shape {means:?}; expected [B, K, D] or [B, K, T, D] with a fixed T"
                )))
            }
        };
        let n_components = match logits.as_slice() {
            [_, k] if *k > 0 => *k as usize,
            _ => {
                return Err(LearnedError::Shape(format!(
                    "sampler output `logits` has shape {logits:?}; expected [B, K]"
                )))
            }
        };
        let step = entry
            .and_then(ManifestEntry::step)
            .unwrap_or(4.0 / model_size[0] as f64);
        let max_nodes = entry
            .and_then(ManifestEntry::max_nodes)
            .unwrap_or(16)
            .max(1);
        Ok(Self {
            info: ModelInfo {
                name: name.to_owned(),
                dim,
                model_size,
                step,
                max_nodes,
                n_components,
                horizon,
                guided,
                encoder_sha256,
                sampler_sha256,
            },
            encoder: Pool {
                sessions: encoders.into_iter().map(Mutex::new).collect(),
                next: AtomicUsize::new(0),
            },
            sampler: Pool {
                sessions: samplers.into_iter().map(Mutex::new).collect(),
                next: AtomicUsize::new(0),
            },
        })
    }

    /// Static facts about the model.
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    /// Runs the encoder on one occupancy map at the model's size, row-major
    /// `[y, x]` (`[z, y, x]`), x fastest, 1.0 = blocked; for a
    /// [guided](ModelInfo::guided) model followed by the guide's channel
    /// ([`super::guide::Guide::values`]), twice as many values.
    ///
    /// # Errors
    /// [`LearnedError::Shape`] for a wrong length, [`LearnedError::Inference`]
    /// when ONNX Runtime fails.
    pub fn encode(&self, map: &[f32]) -> Result<Features, LearnedError> {
        let channels = if self.info.guided { 2 } else { 1 };
        let cells: usize = self.info.model_size.iter().product::<usize>() * channels;
        if map.len() != cells {
            return Err(LearnedError::Shape(format!(
                "encoder input has {} values, the model takes {cells} ({channels} × {:?}, x first)",
                map.len(),
                self.info.model_size
            )));
        }
        let mut shape = vec![1usize, channels];
        shape.extend(self.info.model_size.iter().rev());
        let input = TensorRef::from_array_view((shape, map)).map_err(inference)?;
        let mut session = self.encoder.get();
        let out = session
            .run(ort::inputs!["occupancy" => input])
            .map_err(inference)?;
        let (shape, data) = out["features"]
            .try_extract_tensor::<f32>()
            .map_err(inference)?;
        Ok(Features {
            shape: shape.iter().map(|&s| s as usize).collect(),
            data: data.to_vec(),
        })
    }

    /// Runs the sampler graph for one branch (batch 1).
    ///
    /// `tokens` is `L × D` (oldest first), `mask` is `L` (1 = real node,
    /// left-aligned, `mask[0] = 1`), `start` and `goal` are `D`; all in
    /// normalised coordinates (cell coordinate / model size, x first).
    ///
    /// # Errors
    /// [`LearnedError::Shape`] for inconsistent lengths,
    /// [`LearnedError::Inference`] when ONNX Runtime fails.
    pub fn sample_params(
        &self,
        features: &Features,
        tokens: &[f32],
        mask: &[f32],
        start: &[f32],
        goal: &[f32],
    ) -> Result<Mixture, LearnedError> {
        let d = self.info.dim;
        let l = mask.len();
        if l == 0 || tokens.len() != l * d || start.len() != d || goal.len() != d {
            return Err(LearnedError::Shape(format!(
                "sampler inputs: tokens {} values, mask {l}, start {}, goal {} (D = {d}, need L ≥ 1, tokens = L·D)",
                tokens.len(),
                start.len(),
                goal.len()
            )));
        }
        if features.shape.first() != Some(&1) {
            return Err(LearnedError::Shape(format!(
                "features have shape {:?}; batch 1 expected",
                features.shape
            )));
        }
        let f = TensorRef::from_array_view((features.shape.clone(), features.data.as_slice()))
            .map_err(inference)?;
        let t = TensorRef::from_array_view(([1usize, l, d], tokens)).map_err(inference)?;
        let m = TensorRef::from_array_view(([1usize, l], mask)).map_err(inference)?;
        let s = TensorRef::from_array_view(([1usize, d], start)).map_err(inference)?;
        let g = TensorRef::from_array_view(([1usize, d], goal)).map_err(inference)?;
        let mut session = self.sampler.get();
        let out = session
            .run(ort::inputs![
                "features" => f,
                "tokens" => t,
                "mask" => m,
                "start" => s,
                "goal" => g,
            ])
            .map_err(inference)?;
        let take = |name: &str| -> Result<Vec<f32>, LearnedError> {
            let (_, data) = out[name].try_extract_tensor::<f32>().map_err(inference)?;
            Ok(data.to_vec())
        };
        let t = self.info.horizon;
        let mix = Mixture {
            logits: take("logits")?,
            means: take("means")?,
            log_stds: take("log_stds")?,
            horizon: t,
            dim: d,
        };
        let k = mix.logits.len();
        if k == 0 || mix.means.len() != k * t * d || mix.log_stds.len() != k * t * d {
            return Err(LearnedError::Shape(format!(
                "sampler outputs: logits {k}, means {}, log_stds {} (T = {t}, D = {d})",
                mix.means.len(),
                mix.log_stds.len()
            )));
        }
        Ok(mix)
    }
}

fn inference(e: impl std::fmt::Display) -> LearnedError {
    LearnedError::Inference(e.to_string())
}
