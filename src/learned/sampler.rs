//! [`LearnedSampler`]: the planner's [`Sampler`] backed by a [`LearnedModel`].
//!
//! Per sample:
//! 1. With probability `uniform_ratio` (α), and always once a solution
//!    exists (unless `learned_after_solution`), a uniform sample over the
//!    bounds (counted as uniform).
//! 2. Otherwise the draw continues the learned rollout: from the node the
//!    last successful learned draw added (its head), or, when there is none
//!    or it became a dead end (`max_failures` learned draws in a row from it
//!    added nothing to the tree), from the alive node nearest the goal that
//!    is not a dead end — nearest by the cost-to-go [`Guide`] for a guided
//!    model (the way to the goal around the obstacles the model grid
//!    shows), by straight-line distance otherwise. That node's branch ([`Tree::branch`]) is converted to normalised coordinates, resampled at
//!    the training step (from the root, so the tree node itself is the last
//!    token) and cut to the last `max_nodes` nodes, as the model was trained.
//! 3. The sampler graph predicts a mixture of trajectories: per component,
//!    Gaussians over the next `T` nodes (the model's horizon). Inference is
//!    the expensive part of a sample (~0.15 ms against ~1 µs for a uniform
//!    one), so one prediction serves many draws:
//!    - `T > 1`: a component is picked by `softmax(logits)` when the model
//!      runs, and its waypoints are handed out in order, one per learned
//!      draw, each `anchor + mean_t + exp(log_std_t) · N(0, 1)` (the anchor
//!      is the node the model ran for). A draw that grows the tree moves
//!      on to the next waypoint; the model runs again from the rollout's
//!      head once the trajectory is used up, or from another node once
//!      the draws from this one fail (see 2).
//!    - `T = 1` (the paper's next-node model): the prediction serves every
//!      draw while the draw's node stays within `reuse_radius_steps`
//!      training steps of the node the model ran for, translated to it
//!      (offsets are relative); a component is picked per draw.
//! 4. The draw maps back to world coordinates and clamps to the bounds.
//!
//! # Backing off when the model does not help
//!
//! A model call is *productive* when, by the next call (or within 64
//! learned draws, for a prediction that serves many draws), the tree's node
//! nearest the goal has come at least half a training step closer.
//! After `max_unproductive_calls` unproductive calls in a row (the model's
//! trajectories keep running into walls it cannot see a way through, as
//! with the holes of `gaps3d`), the sampler pauses the model: the next
//! `stall_pause` learned draws are uniform, the pause doubles at each
//! stall, and the model resumes from the node nearest the goal. Its cost
//! on a map where it does not help is so bounded (about
//! `max_unproductive_calls` calls per stall), while it keeps guiding
//! where it does.
//!
//! The map's encoder features are computed once: when the sampler is built,
//! or passed in (for a caller that caches them per map version), or — in
//! concurrent mode — on the inference thread before its first call
//! ([`LearnedSampler::with_deferred_features`]), so the planner keeps
//! sampling uniformly while the encoder runs instead of waiting for it.
//!
//! # Maps of another size than the model's
//!
//! The whole grid is mapped onto the model's `[0, 1]^D` per axis:
//! normalised `u = (world − origin) / (cells · resolution)` on each axis, so
//! a non-square map is scaled anisotropically. The occupancy is resampled
//! conservatively ([`resample_occupancy`]): a model cell is blocked iff any
//! source cell it overlaps is blocked, so no obstacle disappears (thin walls
//! survive downsampling; narrow gaps may close, which only makes the learned
//! guess more cautious — the planner checks every motion on the real grid).
//!
//! Inference errors never panic inside the planner: the sample falls back to
//! uniform and the error is kept in [`LearnedStats::last_error`];
//! `engine::solve` then fails the run with `MODEL_UNAVAILABLE` rather
//! than return a path planned without the model under its name.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::Rng;
use rand_distr::StandardNormal;

use super::guide::Guide;
use super::model::{Features, LearnedModel, Mixture};
use super::worker::{FeatureSource, InferenceWorker};
use pipeline::{Pending, Take};

mod backoff;
mod config;
mod draws;
mod guided;
mod pipeline;
mod ranking;
use super::registry::{EncodeJob, Encoded};
use super::resample::resample_polyline;
use super::LearnedError;
use crate::map::Grid;
use crate::planning::{PlannerRng, Point, SampleContext, Sampler, Tree};
use backoff::{config_pause, PROGRESS_WINDOW};
pub use config::{
    LearnedSamplerConfig, DEFAULT_INFERENCE_LAG, DEFAULT_MAX_FAILURES,
    DEFAULT_MAX_UNPRODUCTIVE_CALLS, DEFAULT_MIN_SPREAD_STEPS, DEFAULT_REUSE_RADIUS_STEPS,
    DEFAULT_STALL_PAUSE,
};
use draws::pick_component;
use guided::GuideSource;

/// Counters of one sampler's work.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LearnedStats {
    /// Samples drawn from a predicted mixture.
    pub learned_samples: u64,
    /// Uniform samples (the α coin, plus fallbacks).
    pub uniform_samples: u64,
    /// Sampler-graph runs.
    pub inference_calls: u64,
    /// Total time in the sampler graph.
    pub inference_time: Duration,
    /// Encoder runs (0 when features were passed in).
    pub encoder_calls: u64,
    /// Total time in the encoder.
    pub encoder_time: Duration,
    /// Draws down the cost-to-go guide while a model reply was on its way
    /// (not counted in `learned_samples` or `uniform_samples`).
    pub guided_samples: u64,
    /// Learned samples that fell back to uniform (inference error or a
    /// non-finite prediction); included in `uniform_samples`.
    pub fallbacks: u64,
    /// The last inference error, if any.
    pub last_error: Option<String>,
    /// Nodes given up as dead ends (learned draws from them kept failing).
    pub dead_ends: u64,
    /// Times the model was paused for making no progress.
    pub stalls: u64,
    /// Time the planner waited for the inference thread (concurrent mode;
    /// `inference_time` is then the thread's time, off the planner's).
    pub inference_wait: Duration,
    /// Time computing the cost-to-go field on the planner's thread at the
    /// first draw ([`LearnedSampler::with_guide_towards_tree`]).
    pub guide_time: Duration,
}

struct Prediction {
    /// The tree node the model was run for, and its normalised position.
    node: u32,
    anchor: Vec<f64>,
    mixture: Mixture,
    /// The trajectory being followed (`T > 1`), picked when the model ran.
    component: usize,
    /// The next waypoint to hand out (`T > 1`).
    next: usize,
}

/// Transformer-guided sampler (see the module docs).
pub struct LearnedSampler<const D: usize> {
    model: Arc<LearnedModel>,
    /// The map's features until the inference thread takes them.
    features: Option<FeatureSource>,
    config: LearnedSamplerConfig,
    origin: [f64; D],
    extent: [f64; D],
    /// The cost-to-go guide (a guided model's): nodes rank by it instead
    /// of by straight-line distance to the goal.
    guide: Option<Arc<Guide>>,
    /// What the first draw computes the field from, and whether the field
    /// held is that partial one (the whole one replaces it on arrival).
    guide_source: Option<GuideSource>,
    partial_guide: bool,
    stats: LearnedStats,
    // Nearest-to-goal search, incremental over node ids: a min-heap of
    // (squared distance to the goal, id) holding every node scanned so far
    // except dead ends.
    scanned: usize,
    candidates: BinaryHeap<Reverse<(OrdF64, u32)>>,
    dead_ends: HashSet<u32>,
    failures: u32,
    /// Tree size when the last learned sample was handed out (to see
    /// whether it added a node).
    pending: Option<usize>,
    /// The head of the learned rollout: the node the last successful
    /// learned draw added. Draws continue from it, as the model was trained
    /// (branch prefix → next node), even where the optimal path first moves
    /// away from the goal.
    head: Option<u32>,
    goal_seen: Option<Point<D>>,
    prediction: Option<Prediction>,
    /// The node (and its normalised position) the draws start from.
    from: Option<(u32, [f64; D])>,
    /// Normalised distance from the node nearest the goal to the goal at
    /// the last model call, and the unproductive calls in a row since.
    progress_mark: Option<f64>,
    unproductive: u32,
    /// Learned draws left to make uniform, and the next pause's length.
    pause_left: u32,
    next_pause: u32,
    /// Learned draws since progress was last checked.
    draws_since_check: u32,
    /// The inference thread (concurrent mode), its pending request, and the
    /// last request id.
    worker: Option<InferenceWorker>,
    in_flight: Option<Pending>,
    next_request: u64,
}

impl<const D: usize> std::fmt::Debug for LearnedSampler<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedSampler")
            .field("model", &self.model.info().name)
            .field("config", &self.config)
            .field("stats", &self.stats)
            .finish()
    }
}

impl<const D: usize> LearnedSampler<D> {
    /// Builds a sampler for `grid` and queries towards `goal`: resamples the
    /// map to the model's size (and computes the guide, for a guided model)
    /// and runs the encoder once.
    ///
    /// # Errors
    /// [`LearnedError::Shape`] when the model's dimension is not `D`;
    /// encoder errors.
    pub fn new(
        model: Arc<LearnedModel>,
        grid: &Grid<D>,
        goal: &Point<D>,
        config: LearnedSamplerConfig,
    ) -> Result<Self, LearnedError> {
        check_dim::<D>(&model)?;
        let job = EncodeJob::new(&model, grid, goal, false);
        let m = model.clone();
        Self::encoded_here(model, move || job.run(&m), grid, config)
    }

    /// Ranks nodes by `guide` (see [`Guide`]) instead of by straight-line
    /// distance to the goal; a guided model's sampler needs the guide its
    /// features were computed with.
    pub fn with_guide(mut self, guide: Option<Arc<Guide>>) -> Self {
        if let Some(g) = guide {
            self.set_guide(g);
        }
        self
    }

    /// Has the first draw compute the cost-to-go field from `occupancy`
    /// (the map at the model's size) towards `goal` (normalised) only as
    /// far as the tree then is ([`Guide::compute_towards`]), to rank nodes
    /// and draw down it until the whole field comes with the model's first
    /// reply (concurrent mode, features encoded on the inference thread).
    pub fn with_guide_towards_tree(mut self, occupancy: Vec<f32>, goal: Vec<f64>) -> Self {
        self.guide_source = Some(GuideSource { occupancy, goal });
        self
    }

    /// Builds a sampler from features already computed for `grid` (by
    /// [`LearnedModel::encode`] on [`resample_occupancy`]'s output), for
    /// callers that cache them per map version.
    ///
    /// # Errors
    /// [`LearnedError::Shape`] when the model's dimension is not `D`.
    pub fn with_features(
        model: Arc<LearnedModel>,
        features: Arc<Features>,
        grid: &Grid<D>,
        config: LearnedSamplerConfig,
    ) -> Result<Self, LearnedError> {
        Self::build(model, FeatureSource::Ready(features), grid, config)
    }

    /// Builds a sampler whose features `encode` computes (resampling is
    /// the caller's: [`ModelRegistry::prepare`](super::ModelRegistry::prepare)).
    /// In concurrent mode (`inference_lag > 0`) it runs on the inference
    /// thread before the first prediction, so the planner never waits for
    /// the encoder; its time is counted in [`LearnedStats::encoder_time`]
    /// when the first prediction arrives. Synchronous mode runs it here.
    ///
    /// # Errors
    /// [`LearnedError::Shape`] when the model's dimension is not `D`;
    /// `encode`'s errors in synchronous mode (in concurrent mode they fail
    /// the first prediction, see [`LearnedStats::last_error`]).
    pub fn with_deferred_features(
        model: Arc<LearnedModel>,
        encode: impl FnOnce() -> Result<Encoded, LearnedError> + Send + 'static,
        grid: &Grid<D>,
        config: LearnedSamplerConfig,
    ) -> Result<Self, LearnedError> {
        if config.inference_lag > 0 {
            return Self::build(
                model,
                FeatureSource::Deferred(Box::new(encode)),
                grid,
                config,
            );
        }
        Self::encoded_here(model, encode, grid, config)
    }

    /// Runs `encode` on this thread, counting it as the sampler's encoder
    /// call.
    fn encoded_here(
        model: Arc<LearnedModel>,
        encode: impl FnOnce() -> Result<Encoded, LearnedError>,
        grid: &Grid<D>,
        config: LearnedSamplerConfig,
    ) -> Result<Self, LearnedError> {
        check_dim::<D>(&model)?;
        let t = Instant::now();
        let (features, guide) = encode()?;
        let encoder_time = t.elapsed();
        let mut s = Self::build(model, FeatureSource::Ready(features), grid, config)?;
        s.stats.encoder_calls = 1;
        s.stats.encoder_time = encoder_time;
        Ok(s.with_guide(guide))
    }

    fn build(
        model: Arc<LearnedModel>,
        features: FeatureSource,
        grid: &Grid<D>,
        config: LearnedSamplerConfig,
    ) -> Result<Self, LearnedError> {
        check_dim::<D>(&model)?;
        let size = grid.size();
        let mut extent = [0.0; D];
        for a in 0..D {
            extent[a] = size[a] as f64 * grid.resolution();
        }
        let next_pause = config_pause(&config);
        Ok(Self {
            model,
            features: Some(features),
            config,
            origin: grid.origin(),
            extent,
            guide: None,
            guide_source: None,
            partial_guide: false,
            stats: LearnedStats::default(),
            scanned: 0,
            candidates: BinaryHeap::new(),
            dead_ends: HashSet::new(),
            failures: 0,
            pending: None,
            head: None,
            goal_seen: None,
            prediction: None,
            from: None,
            progress_mark: None,
            unproductive: 0,
            pause_left: 0,
            next_pause,
            draws_since_check: 0,
            worker: None,
            in_flight: None,
            next_request: 0,
        })
    }

    /// The work counters so far.
    pub fn stats(&self) -> &LearnedStats {
        &self.stats
    }

    /// The cost-to-go field the sampler ranks nodes by and draws down, if
    /// any (until the model's first reply possibly the partial one of
    /// [`LearnedSampler::with_guide_towards_tree`]).
    pub fn guide(&self) -> Option<&Guide> {
        self.guide.as_deref()
    }

    fn to_norm(&self, p: &Point<D>) -> [f64; D] {
        let mut u = [0.0; D];
        for a in 0..D {
            u[a] = (p[a] - self.origin[a]) / self.extent[a];
        }
        u
    }

    fn to_world(&self, u: &[f64; D]) -> Point<D> {
        let mut p = Point::<D>::zeros();
        for a in 0..D {
            p[a] = self.origin[a] + u[a] * self.extent[a];
        }
        p
    }

    /// Books the outcome of the previous learned draw: a draw that did not
    /// grow the tree is a failure of its node; `max_failures` of them in a
    /// row make the node a dead end.
    fn book_previous_draw(&mut self, tree: &Tree<D>) {
        let Some(before) = self.pending.take() else {
            return;
        };
        if tree.id_count() > before {
            self.failures = 0;
            self.head = Some((tree.id_count() - 1) as u32);
            if let Some(p) = self.prediction.as_mut() {
                p.next += 1;
            }
            return;
        }
        self.failures += 1;
        if self.failures >= self.config.max_failures {
            self.failures = 0;
            self.head = None;
            // A trajectory that keeps failing is given up; a next-node
            // prediction stays for the next node within its reuse radius.
            if self
                .prediction
                .as_ref()
                .is_some_and(|p| p.mixture.horizon > 1)
            {
                self.prediction = None;
            }
            self.in_flight = None; // its reply is skipped when it comes
            if let Some((id, _)) = self.from {
                if id != 0 {
                    self.dead_ends.insert(id);
                    self.stats.dead_ends += 1;
                }
            }
        }
    }

    /// The node the next learned draw starts from: the rollout's head while
    /// it is usable, otherwise the nearest non-dead-end node to the goal.
    fn draw_origin(&mut self, tree: &Tree<D>, goal: &Point<D>) -> u32 {
        let nearest = self.nearest_to_goal(tree, goal);
        match self.head {
            Some(h) if tree.node(h).alive && !self.dead_ends.contains(&h) => h,
            _ => {
                self.head = None;
                nearest
            }
        }
    }

    /// The model's inputs for the branch ending at `node`, followed by
    /// `tail` (normalised points not in the tree yet: the waypoints of the
    /// trajectory being followed, for a continuation), and the anchor the
    /// prediction's offsets start from (the last token).
    fn inputs(
        &self,
        node: u32,
        tail: &[[f64; D]],
        ctx: &SampleContext<'_, D>,
    ) -> (Vec<f32>, Vec<f32>, Vec<f64>) {
        let branch = ctx.tree.branch(node);
        let info = self.model.info();
        let norm: Vec<[f64; D]> = branch.iter().map(|p| self.to_norm(p)).collect();
        let mut nodes = resample_polyline(&norm, info.step);
        nodes.extend_from_slice(tail);
        if nodes.len() > info.max_nodes {
            nodes.drain(..nodes.len() - info.max_nodes);
        }
        let last = *nodes.last().expect("a branch has at least the root");
        let tokens: Vec<f32> = nodes
            .iter()
            .flat_map(|u| u.iter().map(|&v| v as f32))
            .collect();
        let mask = vec![1.0f32; nodes.len()];
        (tokens, mask, last.to_vec())
    }

    fn start_goal(&self, ctx: &SampleContext<'_, D>) -> (Vec<f32>, Vec<f32>) {
        let start: Vec<f32> = self.to_norm(&ctx.start).iter().map(|&v| v as f32).collect();
        let goal: Vec<f32> = self.to_norm(&ctx.goal).iter().map(|&v| v as f32).collect();
        (start, goal)
    }

    /// Makes `mixture` the prediction for draws from `node`.
    fn install(
        &mut self,
        node: u32,
        anchor: Vec<f64>,
        mixture: Mixture,
        rng: &mut PlannerRng,
    ) -> Result<(), LearnedError> {
        if mixture.dim != D || mixture.horizon == 0 {
            return Err(LearnedError::Shape(format!(
                "mixture of dimension {} and horizon {}",
                mixture.dim, mixture.horizon
            )));
        }
        // A trajectory is followed whole; a next-node model picks per draw.
        let component = if mixture.horizon > 1 {
            pick_component(&mixture.logits, rng).unwrap_or(0)
        } else {
            0
        };
        self.prediction = Some(Prediction {
            node,
            anchor,
            mixture,
            component,
            next: 0,
        });
        Ok(())
    }

    /// Runs the model for `node` on the planner's thread.
    fn predict(
        &mut self,
        node: u32,
        ctx: &SampleContext<'_, D>,
        rng: &mut PlannerRng,
    ) -> Result<(), LearnedError> {
        let (tokens, mask, anchor) = self.inputs(node, &[], ctx);
        let (start, goal) = self.start_goal(ctx);
        let Some(FeatureSource::Ready(features)) = &self.features else {
            return Err(LearnedError::Inference(
                "the map's features are not computed".into(),
            ));
        };
        let t = Instant::now();
        let result = self
            .model
            .sample_params(features, &tokens, &mask, &start, &goal);
        self.stats.inference_calls += 1;
        self.stats.inference_time += t.elapsed();
        self.install(node, anchor, result?, rng)
    }

    /// Whether the cached prediction may serve draws from `node` at `u`:
    /// a trajectory (`T > 1`) while waypoints are left; a next-node
    /// prediction (`T = 1`) within the reuse radius of where it ran.
    fn prediction_serves(&self, node: u32, u: &[f64; D]) -> bool {
        let Some(p) = &self.prediction else {
            return false;
        };
        if p.mixture.horizon > 1 {
            // Waypoints are anchored where the model ran: they guide the
            // tree wherever the draw's nearest node is, until used up or
            // given up (failed draws, see `book_previous_draw`).
            return p.next < p.mixture.horizon;
        }
        if p.node == node {
            return true;
        }
        let radius = self.config.reuse_radius_steps * self.model.info().step;
        let d2: f64 = (0..D).map(|a| (u[a] - p.anchor[a]).powi(2)).sum();
        d2 <= radius * radius
    }

    fn draw(&self, rng: &mut PlannerRng) -> Option<Point<D>> {
        let pred = self.prediction.as_ref()?;
        let (_, from) = self.from?;
        // No floor on a node's first draw: the model's own spread is
        // usually right, and extra noise only lengthens the path.
        let floor =
            self.model.info().step * self.config.min_spread_steps * f64::from(self.failures);
        let m = &pred.mixture;
        // A trajectory's waypoints are offsets from the node the model ran
        // for; a next-node offset translates to the draw's node.
        let (k, t, mut u) = if m.horizon > 1 {
            let mut anchor = [0.0; D];
            anchor.copy_from_slice(&pred.anchor);
            (pred.component, pred.next.min(m.horizon - 1), anchor)
        } else {
            (pick_component(&m.logits, rng)?, 0, from)
        };
        let at = m.at(k, t);
        for a in 0..D {
            let mean = m.means[at + a] as f64;
            // The predicted spread is often a tenth of a cell: too sure to
            // get around an obstacle the 4×-downsampled features blur. A
            // floor that widens with each failed draw from the same node
            // lets retries explore instead of repeating the collision.
            let sd = (m.log_stds[at + a] as f64).exp().max(floor);
            u[a] += mean + sd * rng.sample::<f64, _>(StandardNormal);
        }
        let p = self.to_world(&u);
        p.iter().all(|v| v.is_finite()).then_some(p)
    }
}

/// A totally ordered `f64` (distances are finite) for the candidate heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

fn check_dim<const D: usize>(model: &LearnedModel) -> Result<(), LearnedError> {
    let info = model.info();
    if info.dim != D || info.model_size.len() != D || info.model_size.contains(&0) {
        return Err(LearnedError::Shape(format!(
            "model `{}` is {}D (size {:?}); the map is {D}D",
            info.name, info.dim, info.model_size
        )));
    }
    Ok(())
}

impl<const D: usize> Sampler<D> for LearnedSampler<D> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        if let Some(source) = self.guide_source.take() {
            self.guide_towards_tree(source, ctx.tree);
        }
        // Book the previous learned draw before anything else can grow the
        // tree in its name.
        self.book_previous_draw(ctx.tree);
        // Once a solution exists the model has done its job (guiding the
        // tree to the goal); refinement needs samples spread over the whole
        // free space, which uniform sampling gives without inference.
        let refining = ctx.best_cost.is_some() && !self.config.learned_after_solution;
        if refining
            || (self.config.uniform_ratio > 0.0 && rng.random::<f64>() < self.config.uniform_ratio)
        {
            self.stats.uniform_samples += 1;
            return ctx.bounds.sample_uniform(rng);
        }
        if self.pause_left > 0 {
            // Paused for making no progress (see the module docs).
            self.pause_left -= 1;
            self.stats.uniform_samples += 1;
            return ctx.bounds.sample_uniform(rng);
        }
        // Progress is also checked every PROGRESS_WINDOW learned draws: a
        // next-node prediction can serve thousands of draws without a new
        // call (seen on maze2d: 36 000 draws from 10 calls, no solution
        // in 1 s).
        self.draws_since_check += 1;
        if self.draws_since_check >= PROGRESS_WINDOW && self.stalled(ctx) {
            self.prediction = None;
            self.stats.uniform_samples += 1;
            return ctx.bounds.sample_uniform(rng);
        }
        let id = self.draw_origin(ctx.tree, &ctx.goal);
        if self.from.is_some_and(|(prev, _)| prev != id) {
            self.failures = 0;
        }
        let u = self.to_norm(&ctx.tree.node(id).pos);
        if !self.config.model_calls {
            // The guide alone (an ablation): no request, no per-call stall check.
            return self.draw_while_waiting(id, u, ctx, rng);
        }
        if !self.prediction_serves(id, &u) {
            if self.config.inference_lag > 0 {
                match self.take_pending(ctx, rng) {
                    Take::Ready => {}
                    Take::Waiting => {
                        self.prediction = None;
                        return self.draw_while_waiting(id, u, ctx, rng);
                    }
                    Take::Nothing => {
                        self.prediction = None;
                        if !self.stalled(ctx) {
                            self.request(id, false, ctx);
                        }
                        return self.draw_while_waiting(id, u, ctx, rng);
                    }
                }
            } else {
                self.prediction = None;
                if self.stalled(ctx) {
                    self.stats.uniform_samples += 1;
                    return ctx.bounds.sample_uniform(rng);
                }
                if let Err(e) = self.predict(id, ctx, rng) {
                    self.stats.last_error = Some(e.to_string());
                }
            }
        }
        // Concurrent mode: while a trajectory is followed, its continuation
        // is computed on the inference thread.
        if self.config.inference_lag > 0
            && self.in_flight.is_none()
            && self
                .prediction
                .as_ref()
                .is_some_and(|p| p.mixture.horizon > 1)
            && !self.stalled(ctx)
        {
            self.request(id, true, ctx);
        }
        // Draws start from the node itself (its exact position; the
        // prediction's offsets are relative, so they translate).
        self.from = Some((id, u));
        match self.draw(rng) {
            Some(mut p) => {
                for a in 0..D {
                    p[a] = p[a].clamp(ctx.bounds.lo[a], ctx.bounds.hi[a]);
                }
                self.stats.learned_samples += 1;
                self.pending = Some(ctx.tree.id_count());
                p
            }
            None => {
                self.stats.fallbacks += 1;
                self.stats.uniform_samples += 1;
                ctx.bounds.sample_uniform(rng)
            }
        }
    }
}
