//! [`Engaging`]: a sampler that hands over from a cheap one to an expensive
//! one once the search shows it is hard.
//!
//! An expensive sampler (a learned model: an encoder pass and about a
//! tenth of a millisecond per prediction, against about a microsecond per
//! uniform sample) only pays for itself where the cheap one struggles. Most
//! queries are solved by goal-biased uniform sampling within a few hundred
//! iterations; so `Engaging` draws from the cheap sampler until
//! `after_iterations` samples have gone by without a solution, and only
//! then builds the expensive sampler (lazily: a query that never engages
//! never pays its set-up either) and draws from it from then on. Once a
//! solution exists before that point it never engages.
//!
//! Before the hand-over the cheap sampler sees exactly the samples and the
//! random stream it would see alone, so a run that never engages is the
//! cheap sampler's run, sample for sample.

use super::sampler::{SampleContext, Sampler};
use super::{PlannerRng, Point};

/// Builds the expensive sampler at the hand-over.
pub type BuildSampler<'a, S, E> = Box<dyn FnOnce() -> Result<S, E> + 'a>;

/// Cheap samples until `after_iterations` without a solution, then the
/// expensive sampler (see the module docs).
pub struct Engaging<'a, C, S, E> {
    cheap: C,
    after_iterations: u64,
    build: Option<BuildSampler<'a, S, E>>,
    expensive: Option<S>,
    error: Option<E>,
    engaged_at: Option<u64>,
    cheap_samples: u64,
}

impl<'a, C, S, E> Engaging<'a, C, S, E> {
    /// Draws from `cheap` until `after_iterations` samples without a
    /// solution, then from what `build` returns (0 = build before the first
    /// sample). When `build` fails the run goes on with `cheap` and the
    /// error is kept ([`Engaging::error`]).
    pub fn new(cheap: C, after_iterations: u64, build: BuildSampler<'a, S, E>) -> Self {
        Self {
            cheap,
            after_iterations,
            build: Some(build),
            expensive: None,
            error: None,
            engaged_at: None,
            cheap_samples: 0,
        }
    }

    /// The iteration at which the expensive sampler took over (`None`: it
    /// never did, or building it failed).
    pub fn engaged_at(&self) -> Option<u64> {
        self.engaged_at.filter(|_| self.expensive.is_some())
    }

    /// The expensive sampler, once built.
    pub fn expensive(&self) -> Option<&S> {
        self.expensive.as_ref()
    }

    /// Why building the expensive sampler failed, if it did.
    pub fn error(&self) -> Option<&E> {
        self.error.as_ref()
    }

    /// Samples drawn from the cheap sampler.
    pub fn cheap_samples(&self) -> u64 {
        self.cheap_samples
    }

    fn engage_now(&self, iteration: u64, solved: bool) -> bool {
        self.build.is_some() && !solved && iteration >= self.after_iterations
    }
}

impl<const D: usize, C: Sampler<D>, S: Sampler<D>, E> Sampler<D> for Engaging<'_, C, S, E> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        if self.engage_now(ctx.iteration, ctx.best_cost.is_some()) {
            if let Some(build) = self.build.take() {
                self.engaged_at = Some(ctx.iteration);
                match build() {
                    Ok(s) => self.expensive = Some(s),
                    Err(e) => self.error = Some(e),
                }
            }
        }
        match &mut self.expensive {
            Some(s) => s.sample(ctx, rng),
            None => {
                self.cheap_samples += 1;
                self.cheap.sample(ctx, rng)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::map::Grid;
    use crate::planning::{
        plan, Bounds, GoalBiased, GridChecker, Problem, RrtStarConfig, Termination, UniformSampler,
    };

    /// A sampler that always returns one point and counts its calls.
    struct Fixed(Point<2>, u64);

    impl Sampler<2> for Fixed {
        fn sample(&mut self, _: &SampleContext<'_, 2>, _: &mut PlannerRng) -> Point<2> {
            self.1 += 1;
            self.0
        }
    }

    fn walled() -> Grid<2> {
        // A wall at x = 10 with a gap at the top: the goal is behind it.
        let mut g = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        for y in 0..17 {
            g.set_blocked([10, y], true);
        }
        g
    }

    fn problem() -> Problem<2> {
        Problem {
            start: Point::<2>::new(2.5, 2.5),
            goal: Point::<2>::new(17.5, 2.5),
            bounds: Bounds::new([0.0, 0.0], [20.0, 20.0]),
            free_volume: 383.0,
            objective: crate::planning::PathLength,
        }
    }

    fn run(sampler: &mut dyn Sampler<2>, iterations: u64) -> crate::planning::Outcome<2> {
        let grid = walled();
        let checker = GridChecker::new(&grid);
        let term = Termination::default().with_max_iterations(Some(iterations));
        let mut rng = PlannerRng::seed_from_u64(3);
        plan(
            &problem(),
            &checker,
            sampler,
            &RrtStarConfig::new(2.0),
            &term,
            &mut rng,
        )
    }

    fn cheap() -> GoalBiased<UniformSampler> {
        GoalBiased {
            inner: UniformSampler,
            bias: 0.05,
        }
    }

    #[test]
    fn a_run_that_never_engages_is_the_cheap_samplers_run() {
        let alone = run(&mut cheap(), 3000);
        let built = std::cell::Cell::new(false);
        let mut engaging = Engaging::<_, Fixed, ()>::new(
            cheap(),
            u64::MAX,
            Box::new(|| {
                built.set(true);
                Ok(Fixed(Point::<2>::new(1.0, 1.0), 0))
            }),
        );
        let with = run(&mut engaging, 3000);
        assert_eq!(alone.path, with.path);
        assert_eq!(alone.stats.iterations, with.stats.iterations);
        assert!(
            !built.get(),
            "the expensive sampler was built without engaging"
        );
        assert_eq!(engaging.engaged_at(), None);
        assert_eq!(engaging.cheap_samples(), 3000);
    }

    #[test]
    fn it_engages_at_the_threshold_and_not_after_a_solution() {
        let mut engaging = Engaging::<_, _, ()>::new(
            cheap(),
            50,
            Box::new(|| Ok(Fixed(Point::<2>::new(5.0, 18.0), 0))),
        );
        run(&mut engaging, 200);
        assert_eq!(engaging.engaged_at(), Some(50));
        assert_eq!(engaging.cheap_samples(), 50);
        assert_eq!(engaging.expensive().map(|s| s.1), Some(150));

        // An open map is solved by the goal bias long before iteration 1000.
        let open = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        let checker = GridChecker::new(&open);
        let term = Termination::default().with_max_iterations(Some(2000));
        let mut rng = PlannerRng::seed_from_u64(3);
        let mut engaging = Engaging::<_, Fixed, ()>::new(
            cheap(),
            1000,
            Box::new(|| Ok(Fixed(Point::<2>::new(5.0, 18.0), 0))),
        );
        let out = plan(
            &problem(),
            &checker,
            &mut engaging,
            &RrtStarConfig::new(2.0),
            &term,
            &mut rng,
        );
        assert!(out.stats.iterations_to_first_solution.unwrap() < 1000);
        assert_eq!(engaging.engaged_at(), None);
        assert!(engaging.expensive().is_none());
    }

    #[test]
    fn a_failed_build_keeps_the_error_and_the_cheap_sampler() {
        let mut engaging =
            Engaging::<_, Fixed, &str>::new(cheap(), 0, Box::new(|| Err("no model")));
        let out = run(&mut engaging, 3000);
        assert_eq!(engaging.error(), Some(&"no model"));
        assert_eq!(engaging.engaged_at(), None);
        assert_eq!(engaging.cheap_samples(), 3000);
        assert!(out.solved());
    }
}
