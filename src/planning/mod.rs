//! The planning core: plain Rust and nalgebra, no HTTP, async or ONNX.
//!
//! OMPL-like seams: a planner sees a [`Problem`] (start, goal, bounds), a
//! [`MotionValidator`] (the grid checker), a [`Sampler`] and a
//! [`Termination`] condition, and returns a typed [`Outcome`] with
//! statistics. Layout:
//! - [`checker`]: closed-cell validity and exact motion checks on a grid.
//! - [`nn`]: the nearest-neighbour index (grid hash).
//! - [`sampler`]: the `Sampler` trait; uniform, goal-biased, informed.
//! - [`engage`]: hand-over from a cheap sampler to an expensive one once
//!   the search shows it is hard.
//! - [`termination`]: composable stopping rules.
//! - [`objective`]: what a path costs: its length, or length plus cell costs.
//! - [`tree`]: the search tree with consistent costs.
//! - [`rrt_star`]: RRT* / Informed RRT*.
//! - [`repair`]: tree repair and re-rooting for dynamic re-planning.
//! - [`smoothing`]: shortcut post-processing.
//!
//! # Example
//!
//! Any [`Sampler`] plugs into the same planner:
//!
//! ```
//! use rand::SeedableRng;
//! use rrtformer::map::Grid;
//! use rrtformer::planning::*;
//!
//! /// Samples only the right half of the map.
//! struct RightHalf;
//! impl Sampler<2> for RightHalf {
//!     fn sample(&mut self, ctx: &SampleContext<'_, 2>, rng: &mut PlannerRng) -> Point<2> {
//!         let mut p = ctx.bounds.sample_uniform(rng);
//!         p.x = 0.5 * (p.x + ctx.bounds.hi.x);
//!         p
//!     }
//! }
//!
//! let grid = Grid::<2>::empty([40, 20], 0.5, [0.0, 0.0]).unwrap();
//! let problem = Problem {
//!     start: Point::<2>::new(1.0, 1.0),
//!     goal: Point::<2>::new(19.0, 9.0),
//!     bounds: Bounds::new([0.0, 0.0], [20.0, 10.0]),
//!     free_volume: 200.0,
//!     objective: PathLength,
//! };
//! let outcome = plan(
//!     &problem,
//!     &GridChecker::new(&grid),
//!     &mut GoalBiased { inner: RightHalf, bias: 0.05 },
//!     &RrtStarConfig::new(2.0),
//!     &Termination::default().with_max_iterations(Some(3000)),
//!     &mut PlannerRng::seed_from_u64(7),
//! );
//! assert!(outcome.solved());
//! assert_eq!(outcome.stop_reason, StopReason::MaxIterations);
//! ```

pub mod checker;
pub mod engage;
pub mod nn;
pub mod objective;
pub mod repair;
pub mod rrt_star;
pub mod sampler;
pub mod smoothing;
pub mod termination;
pub mod tree;

use rand::Rng;

pub use checker::{GridChecker, MotionValidator};
pub use engage::{BuildSampler, Engaging, StallTrigger};
pub use objective::{CostWeightedLength, Objective, PathLength};
pub use repair::{repair, thin, Changed, RepairStats};
pub use rrt_star::{path_length, plan, plan_from, Outcome, PlanStats, Problem, RrtStarConfig};
pub use sampler::{GoalBiased, InformedSampler, SampleContext, Sampler, UniformSampler};
pub use termination::{StopReason, Termination};
pub use tree::Tree;

/// A point (or vector) in world coordinates.
pub type Point<const D: usize> = nalgebra::SVector<f64, D>;

/// The planner's random number generator: seedable and portable, so the same
/// seed gives the same path on every machine.
pub type PlannerRng = rand_chacha::ChaCha8Rng;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds<const D: usize> {
    /// Lower corner.
    pub lo: Point<D>,
    /// Upper corner.
    pub hi: Point<D>,
}

impl<const D: usize> Bounds<D> {
    /// The box between two corners.
    pub fn new(lo: [f64; D], hi: [f64; D]) -> Self {
        Self {
            lo: Point::<D>::from(lo),
            hi: Point::<D>::from(hi),
        }
    }

    /// Uniform point in the box.
    pub fn sample_uniform(&self, rng: &mut PlannerRng) -> Point<D> {
        let mut p = Point::<D>::zeros();
        for a in 0..D {
            p[a] = self.lo[a] + rng.random::<f64>() * (self.hi[a] - self.lo[a]);
        }
        p
    }

    /// Whether `p` is inside (closed).
    pub fn contains(&self, p: &Point<D>) -> bool {
        (0..D).all(|a| p[a] >= self.lo[a] && p[a] <= self.hi[a])
    }

    /// The box's volume.
    pub fn volume(&self) -> f64 {
        (0..D).map(|a| self.hi[a] - self.lo[a]).product()
    }
}
