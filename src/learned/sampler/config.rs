//! [`LearnedSamplerConfig`]: the tuning of a [`super::LearnedSampler`] and
//! the measured defaults.

/// Tuning of a [`super::LearnedSampler`].
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedSamplerConfig {
    /// Probability α of a uniform sample instead of a learned one, in [0, 1].
    pub uniform_ratio: f64,
    /// A prediction is reused, translated to the current node nearest the
    /// goal, while that node is within this many training steps of the node
    /// the model was run for; beyond it the model runs again. 0 re-runs the
    /// model whenever the nearest node changes.
    pub reuse_radius_steps: f64,
    /// Learned draws from one node that add nothing to the tree (the
    /// motion collided) before the node counts as a dead end and the next
    /// nearest node is used instead.
    pub max_failures: u32,
    /// Floor of a draw's standard deviation, in training steps, per failed
    /// draw from the same node so far (none on the first draw).
    pub min_spread_steps: f64,
    /// Keep drawing learned samples after the first solution (the paper's
    /// behaviour). Off by default: afterwards every sample is uniform, which
    /// refines the path as well as plain RRT* does and runs no inference
    /// (with it on, the final cost at 1 s was 2 % worse than `rrt_star`'s on
    /// `paper2d`).
    pub learned_after_solution: bool,
    /// Unproductive model calls in a row before the model pauses (see the
    /// module docs); 0 never pauses it (the paper's behaviour).
    pub max_unproductive_calls: u32,
    /// Learned draws made uniform at the first pause (doubling after).
    pub stall_pause: u32,
    /// Concurrent inference: the sampler graph runs on a thread of its own
    /// and a request's prediction is used this many iterations after it
    /// was submitted (uniform draws meanwhile; the planner waits only if
    /// the thread is slower than that). While a trajectory is followed,
    /// its continuation is requested. The first request of a sampler whose
    /// encoder runs on the thread ([`super::LearnedSampler::with_deferred_features`])
    /// waits twice as long. 0 runs the model on the planner's thread and
    /// waits for every call.
    pub inference_lag: u64,
    /// Concurrent mode with a cost-to-go guide: a learned draw that finds
    /// no usable prediction walks one training step down the guide from
    /// its node instead of sampling uniformly (see `guided.rs`).
    pub guided_draws: bool,
    /// Run the model at all. False is an ablation, the guide alone: no
    /// encoder and no sampler-graph call; every learned draw goes down the
    /// cost-to-go guide (which the caller must then supply,
    /// [`super::LearnedSampler::with_guide`]), falling back to uniform
    /// where the guide has no way on.
    pub model_calls: bool,
}

impl Default for LearnedSamplerConfig {
    fn default() -> Self {
        Self {
            uniform_ratio: 0.5,
            reuse_radius_steps: DEFAULT_REUSE_RADIUS_STEPS,
            max_failures: DEFAULT_MAX_FAILURES,
            min_spread_steps: DEFAULT_MIN_SPREAD_STEPS,
            learned_after_solution: false,
            max_unproductive_calls: DEFAULT_MAX_UNPRODUCTIVE_CALLS,
            stall_pause: DEFAULT_STALL_PAUSE,
            inference_lag: DEFAULT_INFERENCE_LAG,
            guided_draws: true,
            model_calls: true,
        }
    }
}

/// Default [`LearnedSamplerConfig::inference_lag`], by measurement
/// (`bench --stop-on-first-solution`, 30 scenes each of gaps2d,
/// warehouse2d, rooms2d and large2d, engaged after 500 iterations,
/// learned ÷ uniform wall time, range over the four families):
/// 0 (synchronous) 1.59–2.59, 80 1.32–2.36, 160 1.32–1.96, 320 1.20–1.70.
/// Longer lags wait less for the thread but use the model less; at 320
/// (about twice a call's time in RRT* iterations) the planner rarely
/// waits.
pub const DEFAULT_INFERENCE_LAG: u64 = 320;

/// Default [`LearnedSamplerConfig::max_unproductive_calls`].
pub const DEFAULT_MAX_UNPRODUCTIVE_CALLS: u32 = 6;

/// Default [`LearnedSamplerConfig::stall_pause`].
pub const DEFAULT_STALL_PAUSE: u32 = 500;

/// Default [`LearnedSamplerConfig::min_spread_steps`] (a quarter step,
/// one cell on a 100-cell map).
pub const DEFAULT_MIN_SPREAD_STEPS: f64 = 0.25;

/// Default [`LearnedSamplerConfig::max_failures`].
pub const DEFAULT_MAX_FAILURES: u32 = 4;

/// Default [`LearnedSamplerConfig::reuse_radius_steps`]: one inference
/// serves the next few steps (the offset distribution changes slowly along
/// a branch). Measured with the model engaged from the first sample
/// (first solution, same seeds): 4 steps against 2 made 40 % fewer calls on
/// `paper2d` (5.0 against 8.4 per run, nodes 0.51 against 0.53 × uniform's)
/// and 70 % fewer on `nav2-real` (6.6 against 21.6, nodes 0.43 against
/// 0.45 ×); 6 and more saved few further calls and cost nodes.
pub const DEFAULT_REUSE_RADIUS_STEPS: f64 = 4.0;
