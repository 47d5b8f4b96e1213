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
//! solution exists before that point it never engages. A [`StallTrigger`]
//! may engage it earlier, when the tree stops closing in on the goal near
//! it.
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
    stall: Option<StallTrigger>,
    progress: Progress,
}

/// Engages before `after_iterations` when the tree has stopped closing in
/// on the goal near it: from iteration `after_iterations` of the trigger on,
/// once `window` iterations have added no node `min_progress` nearer the
/// goal (Euclidean) than the nearest before, while that nearest node is
/// within `near_fraction` × the start-to-goal distance of the goal.
///
/// Why near the goal only: a tree held up close to the goal is held up by
/// obstacles around it (a trap, a room with one door, a gap), which is
/// where the cost-to-go guide and the model pay; a tree held up far from
/// the goal is usually still escaping the start's surroundings, which
/// uniform sampling does cheaply (the `trap-start2d` figures in
/// docs/benchmarks.md: engaging there doubled plans of 0.25 ms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallTrigger {
    /// Iterations before which it never fires.
    pub after_iterations: u64,
    /// Iterations without progress that fire it.
    pub window: u64,
    /// How much nearer than the nearest node so far counts as progress
    /// (world units).
    pub min_progress: f64,
    /// The nearest node must be within this fraction of the start-to-goal
    /// distance of the goal.
    pub near_fraction: f64,
}

impl StallTrigger {
    /// The measured setting (docs/benchmarks.md, "Engaging when the tree
    /// stalls near the goal"): from iteration 150, 100 iterations without
    /// coming half a step nearer, within 0.7 × the start-to-goal distance.
    pub fn for_step(step_size: f64) -> Self {
        Self {
            after_iterations: 150,
            window: 100,
            min_progress: 0.5 * step_size,
            near_fraction: 0.7,
        }
    }
}

/// The nearest any node has come to the goal, and when it last improved.
#[derive(Debug, Clone)]
struct Progress {
    /// Node ids below this have been looked at.
    seen: usize,
    nearest: f64,
    improved_at: u64,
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
            stall: None,
            progress: Progress {
                seen: 0,
                nearest: f64::INFINITY,
                improved_at: 0,
            },
        }
    }

    /// Also engages before `after_iterations` when the tree stalls near the
    /// goal (see [`StallTrigger`]; `None`: only at `after_iterations`).
    pub fn with_stall_trigger(mut self, stall: Option<StallTrigger>) -> Self {
        self.stall = stall;
        self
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

    fn engage_now<const D: usize>(&self, ctx: &SampleContext<'_, D>) -> bool {
        self.build.is_some()
            && ctx.best_cost.is_none()
            && (ctx.iteration >= self.after_iterations || self.stalled(ctx))
    }

    fn stalled<const D: usize>(&self, ctx: &SampleContext<'_, D>) -> bool {
        self.stall.is_some_and(|t| {
            ctx.iteration >= t.after_iterations
                && ctx.iteration.saturating_sub(self.progress.improved_at) >= t.window
                && self.progress.nearest <= t.near_fraction * (ctx.start - ctx.goal).norm()
        })
    }

    /// Looks at the nodes added since the last sample (one or none per
    /// iteration, so this is O(1) per sample; the first call also sees a
    /// warm tree's nodes, skipping those a repair removed).
    fn track_progress<const D: usize>(&mut self, ctx: &SampleContext<'_, D>) {
        let Some(t) = self.stall else { return };
        let tree = ctx.tree;
        for id in self.progress.seen..tree.id_count() {
            let node = tree.node(id as u32);
            if !node.alive {
                continue;
            }
            let d = (node.pos - ctx.goal).norm();
            if d < self.progress.nearest - t.min_progress {
                self.progress.nearest = d;
                self.progress.improved_at = ctx.iteration;
            }
        }
        self.progress.seen = tree.id_count();
    }
}

impl<const D: usize, C: Sampler<D>, S: Sampler<D>, E> Sampler<D> for Engaging<'_, C, S, E> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        if self.build.is_some() {
            self.track_progress(ctx);
        }
        if self.engage_now(ctx) {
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

    /// The goal inside a pocket open away from the start: the tree reaches
    /// the pocket's back wall near the goal and stalls there.
    fn pocket() -> Grid<2> {
        let mut g = Grid::<2>::empty([40, 40], 1.0, [0.0, 0.0]).unwrap();
        for i in 24..38 {
            g.set_blocked([24, i], true); // the back wall, facing the start
            g.set_blocked([i, 24], true); // the bottom
            g.set_blocked([i, 37], true); // the top; open at x = 38..40
        }
        g
    }

    fn run_on(grid: &Grid<2>, start: Point<2>, goal: Point<2>, sampler: &mut dyn Sampler<2>) {
        let checker = GridChecker::new(grid);
        let problem = Problem {
            start,
            goal,
            bounds: Bounds::new([0.0, 0.0], [40.0, 40.0]),
            free_volume: 1600.0,
            objective: crate::planning::PathLength,
        };
        let term = Termination::default()
            .with_max_iterations(Some(3000))
            .stop_on_first_solution(true);
        let mut rng = PlannerRng::seed_from_u64(5);
        plan(
            &problem,
            &checker,
            sampler,
            &RrtStarConfig::new(2.0),
            &term,
            &mut rng,
        );
    }

    fn stall_engaging<'a>() -> Engaging<'a, GoalBiased<UniformSampler>, Fixed, ()> {
        Engaging::new(
            cheap(),
            2000,
            Box::new(|| Ok(Fixed(Point::<2>::new(39.0, 30.0), 0))),
        )
        .with_stall_trigger(Some(StallTrigger::for_step(2.0)))
    }

    #[test]
    fn the_stall_trigger_engages_a_tree_held_up_near_the_goal() {
        let mut engaging = stall_engaging();
        let (start, goal) = (Point::<2>::new(3.0, 30.0), Point::<2>::new(30.0, 30.0));
        run_on(&pocket(), start, goal, &mut engaging);
        let at = engaging.engaged_at().expect("the stalled tree engaged");
        assert!((150..2000).contains(&at), "engaged at {at}");

        // Without the trigger the same run engages only at 2000 (if at all).
        let mut plain = Engaging::<_, Fixed, ()>::new(
            cheap(),
            2000,
            Box::new(|| Ok(Fixed(Point::<2>::new(39.0, 30.0), 0))),
        );
        run_on(&pocket(), start, goal, &mut plain);
        assert!(plain.engaged_at().is_none_or(|i| i >= 2000));
    }

    #[test]
    fn the_stall_trigger_stays_quiet_while_the_tree_closes_in_or_is_far_off() {
        // An open map: the tree closes in on the goal and solves it.
        let open = Grid::<2>::empty([40, 40], 1.0, [0.0, 0.0]).unwrap();
        let mut engaging = stall_engaging();
        run_on(
            &open,
            Point::<2>::new(3.0, 3.0),
            Point::<2>::new(36.0, 36.0),
            &mut engaging,
        );
        assert_eq!(engaging.engaged_at(), None);

        // The start inside the pocket, the goal far outside: the tree is
        // held up, but far from the goal, so it stays uniform until 2000.
        let mut engaging = stall_engaging();
        run_on(
            &pocket(),
            Point::<2>::new(30.0, 30.0),
            Point::<2>::new(3.0, 30.0),
            &mut engaging,
        );
        assert!(engaging.engaged_at().is_none_or(|i| i >= 2000));
    }
}
