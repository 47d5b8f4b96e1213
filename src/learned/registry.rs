//! [`ModelRegistry`]: the models a process serves (one per dimension), and
//! a bounded cache of their encoder features keyed by map content.
//!
//! The service loads the registry once at start-up from
//! `models/manifest.json` (every graph's sha256 checked), so a request never
//! pays for loading, and a map seen again (the same warehouse, re-planned
//! many times) never pays for the encoder again.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};

use super::guide::{cell_index, Guide};
use super::manifest::Manifest;
use super::model::{Features, LearnedModel};
use super::resample::resample_occupancy;
use super::LearnedError;
use crate::map::Grid;
use crate::planning::Point;

/// Default number of cached feature maps (2D features are 80 KB, 3D 280 KB).
pub const DEFAULT_FEATURE_CACHE: usize = 64;

/// The loaded models, at most one per dimension, and their feature cache.
pub struct ModelRegistry {
    manifest: PathBuf,
    models: Vec<Arc<LearnedModel>>,
    cache: FeatureCache,
}

impl std::fmt::Debug for ModelRegistry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelRegistry")
            .field("manifest", &self.manifest)
            .field(
                "models",
                &self
                    .models
                    .iter()
                    .map(|m| m.info().name.clone())
                    .collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// Encoder features for one planning run.
#[derive(Debug, Clone)]
pub struct MapFeatures {
    /// The features (shared with the cache).
    pub features: Arc<Features>,
    /// Time spent in the encoder for this run (zero on a cache hit).
    pub encoder_time: Duration,
    /// Whether the features came from the cache.
    pub cache_hit: bool,
    /// The cost-to-go guide, for a [guided](super::ModelInfo::guided) model.
    pub guide: Option<Arc<Guide>>,
}

/// What [`ModelRegistry::prepare`] found for a map.
#[derive(Debug)]
pub enum Prepared {
    /// The map's features (and guide, for a guided model) were cached.
    Cached(Arc<Features>, Option<Arc<Guide>>),
    /// They were not: the encoder has to run ([`ModelRegistry::encode`]).
    Encode(EncodeJob),
}

/// A map resampled to a model's size, waiting for the encoder (and the
/// guide towards `goal`, normalised, computed first: a guided model's
/// second channel, or for draws down it, see
/// [`LearnedSamplerConfig::guided_draws`](super::LearnedSamplerConfig::guided_draws)).
#[derive(Debug)]
pub struct EncodeJob {
    occupancy: Vec<f32>,
    goal: Option<Vec<f64>>,
    /// The guide, once computed ([`EncodeJob::guide`]).
    guide: Option<Arc<Guide>>,
    key: Option<[u8; 32]>,
}

/// Encoder features and, for a guided model, the guide they were computed
/// with.
pub type Encoded = (Arc<Features>, Option<Arc<Guide>>);

impl EncodeJob {
    /// `grid` resampled to `model`'s size, for queries towards `goal`
    /// (uncached).
    /// A guide is computed for a guided model, and for any model when
    /// `with_guide`.
    pub(crate) fn new<const D: usize>(
        model: &LearnedModel,
        grid: &Grid<D>,
        goal: &Point<D>,
        with_guide: bool,
    ) -> Self {
        let info = model.info();
        Self {
            occupancy: resample_occupancy(grid, &info.model_size),
            goal: (info.guided || with_guide).then(|| normalised(grid, goal).to_vec()),
            guide: None,
            key: None,
        }
    }

    /// Computes the guide now (if the job has one), for a sampler that
    /// draws down it before the encoder has run; [`EncodeJob::run`] reuses
    /// it.
    pub fn guide(&mut self, model: &LearnedModel) -> Option<Arc<Guide>> {
        if self.guide.is_none() {
            let info = model.info();
            let size = &info.model_size;
            // A guided model's channel is the field it was trained on; for
            // draws alone a cheaper one does.
            self.guide = self.goal.as_ref().map(|g| {
                Arc::new(if info.guided {
                    Guide::compute(&self.occupancy, size, g)
                } else {
                    Guide::compute_for_draws(&self.occupancy, size, g)
                })
            });
        }
        self.guide.clone()
    }

    /// The map at the model's size and the normalised goal, for a caller
    /// that computes its own field from them
    /// ([`LearnedSampler::with_guide_towards_tree`](super::LearnedSampler::with_guide_towards_tree));
    /// `None` when the job has no goal (no guide).
    pub fn guide_source(&self) -> Option<(Vec<f32>, Vec<f64>)> {
        let goal = self.goal.clone()?;
        Some((self.occupancy.clone(), goal))
    }

    /// Computes the guide (a guided model's) and runs the encoder.
    ///
    /// # Errors
    /// Encoder errors ([`LearnedError::Shape`], [`LearnedError::Inference`]).
    pub(crate) fn run(mut self, model: &LearnedModel) -> Result<Encoded, LearnedError> {
        let guide = self.guide(model);
        let mut input = self.occupancy;
        // Only a guided model takes the guide as a channel.
        if let Some(g) = guide.as_ref().filter(|_| model.info().guided) {
            input.extend_from_slice(g.values());
        }
        Ok((Arc::new(model.encode(&input)?), guide))
    }
}

impl ModelRegistry {
    /// Loads every model listed in `manifest` (a `manifest.json`; graph
    /// paths are relative to its folder), with `pool_size` ONNX Runtime
    /// sessions per graph and a feature cache of `cache_capacity` maps
    /// (0 disables caching).
    ///
    /// # Errors
    /// [`LearnedError::Manifest`] for an unreadable manifest, one without
    /// models, or two models of the same dimension; any error of
    /// [`LearnedModel::from_manifest`] (missing runtime, missing or corrupt
    /// graph, sha256 mismatch).
    pub fn load(
        manifest: &Path,
        pool_size: usize,
        cache_capacity: usize,
    ) -> Result<Self, LearnedError> {
        let err = |message: String| LearnedError::Manifest {
            path: manifest.to_path_buf(),
            message,
        };
        let names: Vec<String> = Manifest::read(manifest)?.models.into_keys().collect();
        if names.is_empty() {
            return Err(err("lists no models".into()));
        }
        let mut models: Vec<Arc<LearnedModel>> = Vec::new();
        for name in names {
            let model = LearnedModel::from_manifest(manifest, &name, pool_size)?;
            if let Some(other) = models.iter().find(|m| m.info().dim == model.info().dim) {
                return Err(err(format!(
                    "models `{}` and `{name}` are both {}D; keep one per dimension",
                    other.info().name,
                    model.info().dim
                )));
            }
            models.push(Arc::new(model));
        }
        models.sort_by_key(|m| m.info().dim);
        Ok(Self {
            manifest: manifest.to_path_buf(),
            models,
            cache: FeatureCache::new(cache_capacity),
        })
    }

    /// The manifest the models came from.
    pub fn manifest(&self) -> &Path {
        &self.manifest
    }

    /// Every loaded model, 2D first.
    pub fn models(&self) -> &[Arc<LearnedModel>] {
        &self.models
    }

    /// The model for maps of dimension `dim`, if one is loaded.
    pub fn for_dim(&self, dim: usize) -> Option<&Arc<LearnedModel>> {
        self.models.iter().find(|m| m.info().dim == dim)
    }

    /// Encoder features of `grid` for `model`: from the cache when this map
    /// (after resampling to the model's size) was encoded before, otherwise
    /// by running the encoder (and caching the result). `use_cache: false`
    /// always runs the encoder and leaves the cache alone (benchmarks).
    ///
    /// # Errors
    /// Encoder errors ([`LearnedError::Shape`], [`LearnedError::Inference`]).
    pub fn features<const D: usize>(
        &self,
        model: &LearnedModel,
        grid: &Grid<D>,
        goal: &Point<D>,
        use_cache: bool,
    ) -> Result<MapFeatures, LearnedError> {
        match self.prepare(model, grid, goal, use_cache, false) {
            Prepared::Cached(features, guide) => Ok(MapFeatures {
                features,
                encoder_time: Duration::ZERO,
                cache_hit: true,
                guide,
            }),
            Prepared::Encode(job) => {
                let t = Instant::now();
                let (features, guide) = self.encode(model, job)?;
                Ok(MapFeatures {
                    features,
                    encoder_time: t.elapsed(),
                    cache_hit: false,
                    guide,
                })
            }
        }
    }

    /// The cheap half of [`ModelRegistry::features`], for a caller that
    /// runs the encoder elsewhere (the learned sampler's inference thread):
    /// resamples `grid` to the model's size and looks it up in the cache (a
    /// guided model's features depend on the goal's model cell too, so they
    /// are cached per map and goal cell, with their guide). `with_guide`
    /// asks for the guide of a model that does not take it as a channel
    /// (for draws down it); that entry is then per goal cell too.
    pub fn prepare<const D: usize>(
        &self,
        model: &LearnedModel,
        grid: &Grid<D>,
        goal: &Point<D>,
        use_cache: bool,
        with_guide: bool,
    ) -> Prepared {
        let mut job = EncodeJob::new(model, grid, goal, with_guide);
        if use_cache {
            let info = model.info();
            let cell = job.goal.as_ref().map(|g| cell_index(g, &info.model_size));
            let key = content_key(&info.sampler_sha256, &job.occupancy, cell);
            if let Some((features, guide)) = self.cache.get(&key) {
                return Prepared::Cached(features, guide);
            }
            job.key = Some(key);
        }
        Prepared::Encode(job)
    }

    /// The expensive half: computes the guide (a guided model's) and runs
    /// the encoder on a [`Prepared::Encode`] job, and caches both (when the
    /// job was prepared with the cache on).
    ///
    /// # Errors
    /// Encoder errors ([`LearnedError::Shape`], [`LearnedError::Inference`]).
    pub fn encode(
        &self,
        model: &LearnedModel,
        mut job: EncodeJob,
    ) -> Result<Encoded, LearnedError> {
        let key = job.key.take();
        let encoded = job.run(model)?;
        if let Some(k) = key {
            self.cache.put(k, encoded.clone());
        }
        Ok(encoded)
    }

    /// Cached feature maps right now.
    pub fn cached_maps(&self) -> usize {
        self.cache.len()
    }
}

/// `p` in the model's normalised coordinates over `grid` (the whole grid
/// onto `[0, 1]^D` per axis).
pub(crate) fn normalised<const D: usize>(grid: &Grid<D>, p: &Point<D>) -> [f64; D] {
    let (size, origin) = (grid.size(), grid.origin());
    std::array::from_fn(|a| (p[a] - origin[a]) / (size[a] as f64 * grid.resolution()))
}

/// SHA-256 over the model id, the resampled occupancy bits and, when a
/// guide is computed with the features, the goal's model cell.
fn content_key(model_id: &str, occupancy: &[f32], goal_cell: Option<usize>) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(model_id.as_bytes());
    if let Some(cell) = goal_cell {
        h.update(b"goal");
        h.update((cell as u64).to_le_bytes());
    }
    h.update((occupancy.len() as u64).to_le_bytes());
    let mut byte = 0u8;
    for (i, &v) in occupancy.iter().enumerate() {
        if v > 0.5 {
            byte |= 1 << (i % 8);
        }
        if i % 8 == 7 {
            h.update([byte]);
            byte = 0;
        }
    }
    h.update([byte]);
    h.finalize().into()
}

/// A content key → (last use, features and guide).
type CacheEntries = HashMap<[u8; 32], (u64, Encoded)>;

/// A small least-recently-used map from content keys to features.
struct FeatureCache {
    capacity: usize,
    entries: Mutex<CacheEntries>,
    clock: std::sync::atomic::AtomicU64,
}

impl FeatureCache {
    fn new(capacity: usize) -> Self {
        Self {
            capacity,
            entries: Mutex::new(HashMap::new()),
            clock: std::sync::atomic::AtomicU64::new(0),
        }
    }

    fn tick(&self) -> u64 {
        self.clock
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    }

    fn get(&self, key: &[u8; 32]) -> Option<Encoded> {
        let now = self.tick();
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        let entry = entries.get_mut(key)?;
        entry.0 = now;
        Some(entry.1.clone())
    }

    fn put(&self, key: [u8; 32], features: Encoded) {
        if self.capacity == 0 {
            return;
        }
        let now = self.tick();
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if entries.len() >= self.capacity && !entries.contains_key(&key) {
            // Linear scan: the cache holds tens of entries.
            if let Some(oldest) = entries.iter().min_by_key(|(_, v)| v.0).map(|(k, _)| *k) {
                entries.remove(&oldest);
            }
        }
        entries.insert(key, (now, features));
    }

    fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn features(v: f32) -> Encoded {
        let f = Features {
            shape: vec![1, 1],
            data: vec![v],
        };
        (Arc::new(f), None)
    }

    #[test]
    fn cache_evicts_the_least_recently_used_entry() {
        let c = FeatureCache::new(2);
        c.put([1; 32], features(1.0));
        c.put([2; 32], features(2.0));
        assert!(c.get(&[1; 32]).is_some()); // 2 is now the oldest
        c.put([3; 32], features(3.0));
        assert_eq!(c.len(), 2);
        assert!(c.get(&[2; 32]).is_none());
        assert_eq!(c.get(&[1; 32]).unwrap().0.data, vec![1.0]);
        assert_eq!(c.get(&[3; 32]).unwrap().0.data, vec![3.0]);
        let off = FeatureCache::new(0);
        off.put([1; 32], features(1.0));
        assert_eq!(off.len(), 0);
    }

    #[test]
    fn content_key_depends_on_every_cell_and_the_model() {
        let mut occ = vec![0.0f32; 17];
        let a = content_key("m", &occ, None);
        occ[16] = 1.0;
        let b = content_key("m", &occ, None);
        assert_ne!(a, b);
        assert_ne!(content_key("n", &occ, None), b);
        // Length is part of the key: trailing free cells are not ignored.
        assert_ne!(
            content_key("m", &[0.0; 8], None),
            content_key("m", &[0.0; 9], None)
        );
        // A guided model's features depend on the goal's cell.
        assert_ne!(
            content_key("m", &occ, Some(3)),
            content_key("m", &occ, Some(4))
        );
        assert_ne!(content_key("m", &occ, Some(0)), b);
    }
}
