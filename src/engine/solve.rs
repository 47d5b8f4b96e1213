//! Assembling and running a planner for a [`PlanJob`]: the problem, the
//! termination rules, and the sampler — uniform, informed, or the learned
//! one, which is chosen and set up here and nowhere else.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::SeedableRng;

use super::context::PlanContext;
use super::error::EngineError;
use super::job::PlanJob;
use crate::api::response::ModelRef;
use crate::learned::{
    EncodeJob, Features, Guide, LearnedError, LearnedModel, LearnedSampler, LearnedSamplerConfig,
    LearnedStats, Prepared,
};
use crate::map::Grid;
use crate::planning::{
    self, Bounds, CostWeightedLength, Engaging, GoalBiased, GridChecker, InformedSampler, Outcome,
    PlannerRng, Point, Problem, RrtStarConfig, SampleContext, Sampler, StallTrigger, Termination,
    Tree, UniformSampler,
};

/// Tree size cap of every plan (about 150 MB of tree and index): long
/// budgets on large maps stop with `max_nodes` instead of exhausting memory.
pub const MAX_TREE_NODES: usize = 1_000_000;

/// What the learned sampler did in one run.
#[derive(Debug, Clone)]
pub struct LearnedReport {
    /// The model that ran.
    pub model: ModelRef,
    /// Its counters.
    pub stats: LearnedStats,
    /// The iteration at which the model took over (`None`: the query was
    /// solved, or the budget ran out, before `engage_after`).
    pub engaged_at: Option<u64>,
    /// Encoder time of this run (zero on a cache hit or without engaging).
    pub encoder_time: Duration,
    /// Whether the features came from the cache.
    pub cache_hit: bool,
    /// Set-up at the hand-over (map resampling, encoder or cache lookup,
    /// the sampler); inside the run's times.
    pub setup_time: Duration,
}

/// A planner's outcome plus, for `rrt_star_former`, the learned report.
#[derive(Debug, Clone)]
pub struct Solution<const D: usize> {
    /// The planner's outcome (times include the learned set-up).
    pub outcome: Outcome<D>,
    /// `Some` for the learned planner.
    pub learned: Option<LearnedReport>,
}

/// Free-space measure of a grid, world units^D.
pub fn free_volume<const D: usize>(grid: &Grid<D>) -> f64 {
    (grid.cell_count() - grid.blocked_count()) as f64 * grid.resolution().powi(D as i32)
}

pub(crate) fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Runs the job's planner, growing `warm` (a repaired tree rooted at the
/// start) when given. The path is the planner's own: not smoothed, not yet
/// validated (see [`super::plan()`]).
///
/// For `rrt_star_former` every model cost (resampling the map to the
/// model's size, the encoder or a cache lookup, each inference) happens
/// inside the planner's clock and budget: every reported time includes it.
///
/// # Errors
/// [`EngineError::ModelUnavailable`] when the job's planner is learned and
/// no model for `D` is loaded, or when the model fails to run.
pub fn solve<const D: usize>(
    job: &PlanJob<'_, D>,
    ctx: &PlanContext,
    warm: Option<Tree<D>>,
) -> Result<Solution<D>, EngineError> {
    let grid = job.grid();
    let params = job.params();
    let kind = job.kind();
    let checker = GridChecker::new(grid);
    let (lo, hi) = grid
        .free_world_bounds()
        .unwrap_or_else(|| grid.world_bounds());
    let problem = Problem {
        start: Point::<D>::from(job.start()),
        goal: Point::<D>::from(job.goal()),
        bounds: Bounds::new(lo, hi),
        free_volume: free_volume(grid),
        objective: CostWeightedLength::new(grid, params.cost_weight),
    };
    let mut config = RrtStarConfig::new(params.step_size);
    config.goal_tolerance = params.goal_tolerance;
    config.prune = kind.informed();
    let mut termination = Termination::after(Duration::from_secs_f64(params.max_time_ms / 1e3))
        .with_max_iterations(params.max_iterations)
        .with_max_nodes(Some(MAX_TREE_NODES))
        .stop_on_first_solution(params.stop_on_first_solution);
    if let Some(flag) = &ctx.cancel {
        termination = termination.with_cancel(flag.clone());
    }
    if let Some(deadline) = ctx.deadline {
        termination = termination.with_deadline(deadline);
    }
    let mut rng = PlannerRng::seed_from_u64(params.seed);
    let tree = warm.unwrap_or_else(|| Tree::new(problem.start));
    let run = move |sampler: &mut dyn Sampler<D>, rng: &mut PlannerRng| {
        planning::plan_from(
            &problem,
            &checker,
            sampler,
            &config,
            &termination,
            rng,
            tree,
        )
    };
    if kind.learned() {
        return solve_learned(job, ctx, |s| run(s, &mut rng));
    }
    let goal_biased = GoalBiased {
        inner: UniformSampler,
        bias: params.goal_bias,
    };
    let mut sampler: Box<dyn Sampler<D>> = if kind.informed() {
        Box::new(InformedSampler::new(goal_biased))
    } else {
        Box::new(goal_biased)
    };
    Ok(Solution {
        outcome: run(sampler.as_mut(), &mut rng),
        learned: None,
    })
}

/// The learned branch of [`solve`]: plain goal-biased RRT* until
/// `engage_after` iterations without a solution, then the learned sampler,
/// built at that moment (features from the cache or the encoder, the
/// sampler), so a query that never engages pays for no model work at all.
/// Every model cost is inside the run's clock and budget.
fn solve_learned<const D: usize>(
    job: &PlanJob<'_, D>,
    ctx: &PlanContext,
    run: impl FnOnce(&mut dyn Sampler<D>) -> Outcome<D>,
) -> Result<Solution<D>, EngineError> {
    let grid = job.grid();
    let params = job.params();
    let registry = ctx.models.as_ref().ok_or_else(|| {
        EngineError::ModelUnavailable(
            "rrt_star_former needs the learned models, and this process runs without them \
             (start the service with the bundled models/manifest.json, or name another planner)"
                .into(),
        )
    })?;
    let model = registry.for_dim(D).ok_or_else(|| {
        EngineError::ModelUnavailable(format!(
            "no learned model for {D}D maps is loaded (from {}); name another planner",
            registry.manifest().display()
        ))
    })?;
    let goal = Point::<D>::from(job.goal());
    let build = || -> Result<Engaged<D>, EngineError> {
        let t0 = Instant::now();
        let config = LearnedSamplerConfig {
            uniform_ratio: params.uniform_ratio,
            inference_lag: params.inference_lag,
            guided_draws: params.guided_draws,
            model_calls: params.model_calls,
            ..LearnedSamplerConfig::default()
        };
        let unavailable = |e: LearnedError| EngineError::ModelUnavailable(e.to_string());
        let (learned, encoder_time, cache_hit) = if !params.model_calls {
            // The guide alone (the benchmark's ablation): the same hand-over
            // (in 2D the field searched only as far as the tree), no
            // encoder; with no reply to bring the whole field, the partial
            // one stays.
            let (guide, towards) =
                match registry.prepare(model, grid, &goal, ctx.cache_features, true) {
                    Prepared::Cached(_, guide) => (guide, None),
                    Prepared::Encode(mut job) => hand_over_field::<D>(&mut job, model, true),
                };
            let s = LearnedSampler::with_features(model.clone(), no_features(), grid, config);
            let mut s = s.map_err(unavailable)?.with_guide(guide);
            if let Some((occupancy, goal)) = towards {
                s = s.with_guide_towards_tree(occupancy, goal);
            }
            (s, Duration::ZERO, false)
        } else if params.uniform_ratio >= 1.0 {
            // α = 1 never draws a learned sample: skip the encoder too, so
            // it makes no inference calls at all.
            let s = LearnedSampler::with_features(model.clone(), no_features(), grid, config);
            (s.map_err(unavailable)?, Duration::ZERO, false)
        } else if params.inference_lag == 0 {
            let f = registry
                .features(model, grid, &goal, ctx.cache_features)
                .map_err(|e| EngineError::ModelUnavailable(format!("encoder failed: {e}")))?;
            let s = LearnedSampler::with_features(model.clone(), f.features, grid, config);
            let s = s.map_err(unavailable)?.with_guide(f.guide);
            (s, f.encoder_time, f.cache_hit)
        } else {
            // Concurrent inference: a map not in the cache is encoded on
            // the inference thread, and the planner samples uniformly
            // meanwhile instead of waiting for the encoder.
            // Draws down the guide need one, whatever the model's inputs
            // (the 3D model takes none).
            let with_guide = params.guided_draws;
            match registry.prepare(model, grid, &goal, ctx.cache_features, with_guide) {
                Prepared::Cached(f, guide) => {
                    let s = LearnedSampler::with_features(model.clone(), f, grid, config);
                    (
                        s.map_err(unavailable)?.with_guide(guide),
                        Duration::ZERO,
                        true,
                    )
                }
                Prepared::Encode(mut job) => {
                    // A field here, so the sampler draws down it while the
                    // encoder runs: in 2D the sampler's first draw searches
                    // it only as far as the tree (the whole field, the
                    // model's input, is computed on the inference thread
                    // and comes with the first reply); in 3D the whole
                    // draws' field. Without guided draws a guided model's
                    // comes with the first reply, as before them.
                    let (guide, towards) = hand_over_field::<D>(&mut job, model, with_guide);
                    let (registry, m) = (registry.clone(), model.clone());
                    let encode = move || registry.encode(&m, job);
                    let s =
                        LearnedSampler::with_deferred_features(model.clone(), encode, grid, config);
                    let mut s = s.map_err(unavailable)?.with_guide(guide);
                    if let Some((occupancy, goal)) = towards {
                        s = s.with_guide_towards_tree(occupancy, goal);
                    }
                    (s, Duration::ZERO, false)
                }
            }
        };
        Ok(Engaged {
            sampler: GoalBiased {
                inner: learned,
                bias: params.goal_bias,
            },
            encoder_time,
            cache_hit,
            setup_time: t0.elapsed(),
        })
    };
    let plain = GoalBiased {
        inner: UniformSampler,
        bias: params.goal_bias,
    };
    // In 3D the hand-over costs several times a typical plan (the draws'
    // guide alone ~1.3 ms at 50³), so only the iteration threshold engages
    // there (docs/benchmarks.md: paper3d went 1.00 → 1.28 with the trigger).
    let stall =
        (params.engage_on_stall && D == 2).then(|| StallTrigger::for_step(params.step_size));
    let mut sampler =
        Engaging::new(plain, params.engage_after, Box::new(build)).with_stall_trigger(stall);
    let outcome = run(&mut sampler);
    if let Some(e) = sampler.error() {
        return Err(e.clone());
    }
    let engaged = sampler.expensive();
    let mut stats = engaged
        .map(|e| e.sampler.inner.stats().clone())
        .unwrap_or_default();
    if let Some(e) = &stats.last_error {
        return Err(EngineError::ModelUnavailable(format!(
            "sampler inference failed: {e}"
        )));
    }
    // Before the hand-over every sample was plain RRT*'s (goal samples
    // included, as the learned sampler's goal bias is not counted either).
    stats.uniform_samples += sampler.cheap_samples();
    // On the planner's thread at the hand-over, or on the inference thread
    // (then in the sampler's counters).
    let encoder_time = engaged.map_or(Duration::ZERO, |e| e.encoder_time) + stats.encoder_time;
    // The partial field of the sampler's first draw is set-up too.
    let setup_time = engaged.map_or(Duration::ZERO, |e| e.setup_time) + stats.guide_time;
    let info = model.info();
    Ok(Solution {
        outcome,
        learned: Some(LearnedReport {
            model: ModelRef {
                name: info.name.clone(),
                sha256: info.sampler_sha256.chars().take(12).collect(),
                encoder_sha256: info.encoder_sha256.chars().take(12).collect(),
            },
            stats,
            engaged_at: sampler.engaged_at(),
            encoder_time,
            cache_hit: engaged.is_some_and(|e| e.cache_hit),
            setup_time,
        }),
    })
}

/// Features for a sampler that never runs the model.
fn no_features() -> Arc<Features> {
    Arc::new(Features {
        shape: Vec::new(),
        data: Vec::new(),
    })
}

/// The field a sampler draws down from the hand-over, when `with_guide`:
/// in 2D the source of the field searched only as far as the tree (the
/// sampler's first draw computes it), in 3D the whole draws' field now.
type HandOverField = (Option<Arc<Guide>>, Option<(Vec<f32>, Vec<f64>)>);

fn hand_over_field<const D: usize>(
    job: &mut EncodeJob,
    model: &LearnedModel,
    with_guide: bool,
) -> HandOverField {
    let towards = (with_guide && D == 2).then(|| job.guide_source()).flatten();
    let guide = (with_guide && towards.is_none())
        .then(|| job.guide(model))
        .flatten();
    (guide, towards)
}

/// The learned sampler as built at the hand-over, with what building it
/// cost.
struct Engaged<const D: usize> {
    sampler: GoalBiased<LearnedSampler<D>>,
    encoder_time: Duration,
    cache_hit: bool,
    setup_time: Duration,
}

impl<const D: usize> Sampler<D> for Engaged<D> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        self.sampler.sample(ctx, rng)
    }
}
