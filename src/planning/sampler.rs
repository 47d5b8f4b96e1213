//! Samplers: where the planner looks next.
//!
//! The planner asks a [`Sampler`] for one point per iteration and knows
//! nothing else about it; uniform, goal-biased, informed (prolate
//! hyperspheroid) and — in the `learned` module — transformer-guided samplers
//! all plug in here. Samplers draw all randomness from the injected RNG.

use nalgebra::SMatrix;
use rand::Rng;
use rand_distr::StandardNormal;

use super::tree::Tree;
use super::{Bounds, PlannerRng, Point};

/// What a sampler may look at when choosing the next sample.
pub struct SampleContext<'a, const D: usize> {
    /// The sampling box (the map's world extent).
    pub bounds: &'a Bounds<D>,
    /// The tree's root.
    pub start: Point<D>,
    /// The goal point.
    pub goal: Point<D>,
    /// Cost of the best solution so far, if any.
    pub best_cost: Option<f64>,
    /// The tree so far (read-only), e.g. for branch-conditioned samplers.
    pub tree: &'a Tree<D>,
    /// Iterations so far (samples drawn before this one).
    pub iteration: u64,
}

/// A source of samples for the planner.
pub trait Sampler<const D: usize> {
    /// Draws the next sample. Must return a finite point; it need not be
    /// free or inside the bounds (the planner checks).
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D>;
}

/// Uniform samples over the bounds.
#[derive(Debug, Clone, Default)]
pub struct UniformSampler;

impl<const D: usize> Sampler<D> for UniformSampler {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        ctx.bounds.sample_uniform(rng)
    }
}

/// Returns the goal with probability `bias`, otherwise defers to `inner`.
#[derive(Debug, Clone)]
pub struct GoalBiased<S> {
    /// The sampler used when the coin says "not goal".
    pub inner: S,
    /// Probability of returning the goal itself, in [0, 1].
    pub bias: f64,
}

impl<const D: usize, S: Sampler<D>> Sampler<D> for GoalBiased<S> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        if self.bias > 0.0 && rng.random::<f64>() < self.bias {
            ctx.goal
        } else {
            self.inner.sample(ctx, rng)
        }
    }
}

/// Informed sampling (Gammell et al.): once a solution of cost `c` exists,
/// samples uniformly from the prolate hyperspheroid of points `x` with
/// `|x − start| + |x − goal| ≤ c` intersected with the bounds; before that,
/// defers to `inner`.
#[derive(Debug, Clone)]
pub struct InformedSampler<S, const D: usize> {
    /// Used while there is no solution yet.
    pub inner: S,
    rotation: Option<SMatrix<f64, D, D>>,
}

impl<S, const D: usize> InformedSampler<S, D> {
    /// Wraps `inner`.
    pub fn new(inner: S) -> Self {
        Self {
            inner,
            rotation: None,
        }
    }
}

/// Rejection attempts before giving up on the informed set for one sample.
const INFORMED_ATTEMPTS: usize = 64;

impl<const D: usize, S: Sampler<D>> Sampler<D> for InformedSampler<S, D> {
    fn sample(&mut self, ctx: &SampleContext<'_, D>, rng: &mut PlannerRng) -> Point<D> {
        let Some(c_best) = ctx.best_cost else {
            return self.inner.sample(ctx, rng);
        };
        let c_min = (ctx.goal - ctx.start).norm();
        if !(c_best.is_finite() && c_best > c_min + 1e-12) || c_min < 1e-12 {
            return ctx.bounds.sample_uniform(rng);
        }
        let rotation = *self
            .rotation
            .get_or_insert_with(|| rotation_to_world(&((ctx.goal - ctx.start) / c_min)));
        let centre = (ctx.start + ctx.goal) * 0.5;
        let r_major = c_best * 0.5;
        let r_minor = (c_best * c_best - c_min * c_min).sqrt() * 0.5;
        let ellipse_volume = unit_ball_volume(D) * r_major * r_minor.powi(D as i32 - 1);
        let in_ellipse = |p: &Point<D>| (p - ctx.start).norm() + (p - ctx.goal).norm() <= c_best;
        if ellipse_volume >= ctx.bounds.volume() {
            // The informed set covers the box: rejection-sample the box.
            for _ in 0..INFORMED_ATTEMPTS {
                let p = ctx.bounds.sample_uniform(rng);
                if in_ellipse(&p) {
                    return p;
                }
            }
            return ctx.bounds.sample_uniform(rng);
        }
        for _ in 0..INFORMED_ATTEMPTS {
            let ball = sample_unit_ball::<D>(rng);
            let mut scaled = ball;
            scaled[0] *= r_major;
            for a in 1..D {
                scaled[a] *= r_minor;
            }
            let p = rotation * scaled + centre;
            if ctx.bounds.contains(&p) {
                return p;
            }
        }
        ctx.bounds.sample_uniform(rng)
    }
}

/// An orthonormal matrix whose first column is the unit vector `a1`
/// (Gram–Schmidt completion). The hyperspheroid is symmetric about its major
/// axis, so any such frame gives the same sample distribution as Gammell et
/// al.'s SVD-built rotation.
fn rotation_to_world<const D: usize>(a1: &Point<D>) -> SMatrix<f64, D, D> {
    let mut frame = SMatrix::<f64, D, D>::zeros();
    frame.set_column(0, a1);
    let mut filled = 1;
    for k in 0..D {
        if filled == D {
            break;
        }
        let mut v = Point::<D>::zeros();
        v[k] = 1.0;
        for c in 0..filled {
            let q = frame.column(c).into_owned();
            v -= q * q.dot(&v);
        }
        let n = v.norm();
        if n > 1e-6 {
            frame.set_column(filled, &(v / n));
            filled += 1;
        }
    }
    frame
}

/// Uniform sample in the unit D-ball (Gaussian direction, radius u^(1/D)).
fn sample_unit_ball<const D: usize>(rng: &mut PlannerRng) -> Point<D> {
    loop {
        let mut v = Point::<D>::zeros();
        for a in 0..D {
            v[a] = rng.sample(StandardNormal);
        }
        let n = v.norm();
        if n > 1e-12 {
            let r = rng.random::<f64>().powf(1.0 / D as f64);
            return v * (r / n);
        }
    }
}

/// Volume of the unit ball in `d` dimensions (d = 1, 2, 3).
pub fn unit_ball_volume(d: usize) -> f64 {
    match d {
        1 => 2.0,
        2 => std::f64::consts::PI,
        3 => 4.0 / 3.0 * std::f64::consts::PI,
        _ => {
            // Γ-free recurrence V_d = 2π/d · V_{d−2}.
            let mut v = if d.is_multiple_of(2) { 1.0 } else { 2.0 };
            let mut k = if d.is_multiple_of(2) { 2 } else { 3 };
            while k <= d {
                v *= std::f64::consts::TAU / k as f64;
                k += 2;
            }
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn rotation_maps_first_axis_to_direction_and_is_orthonormal() {
        let a1 = Point::<3>::new(1.0, 2.0, -0.5).normalize();
        let c = rotation_to_world(&a1);
        let mut e1 = Point::<3>::zeros();
        e1[0] = 1.0;
        assert!((c * e1 - a1).norm() < 1e-9);
        assert!((c.transpose() * c - SMatrix::<f64, 3, 3>::identity()).norm() < 1e-9);
        assert!((c.determinant().abs() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn informed_samples_lie_in_the_ellipse_and_bounds() {
        let bounds = Bounds::<2>::new([0.0, 0.0], [100.0, 100.0]);
        let tree = Tree::<2>::new(Point::<2>::new(10.0, 10.0));
        let ctx = SampleContext {
            bounds: &bounds,
            start: Point::<2>::new(10.0, 10.0),
            goal: Point::<2>::new(60.0, 40.0),
            best_cost: Some(70.0),
            tree: &tree,
            iteration: 0,
        };
        let mut s = InformedSampler::<_, 2>::new(UniformSampler);
        let mut rng = PlannerRng::seed_from_u64(1);
        let mut far = 0;
        for _ in 0..2000 {
            let p = s.sample(&ctx, &mut rng);
            assert!(bounds.contains(&p));
            let f = (p - ctx.start).norm() + (p - ctx.goal).norm();
            assert!(f <= 70.0 + 1e-9, "sample outside informed set: {f}");
            if f > 65.0 {
                far += 1;
            }
        }
        // Uniform in the ellipse: the outer shell is well populated.
        assert!(far > 100, "samples not spread over the ellipse: {far}");
    }

    #[test]
    fn goal_bias_returns_goal_at_about_the_rate() {
        let bounds = Bounds::<2>::new([0.0, 0.0], [10.0, 10.0]);
        let tree = Tree::<2>::new(Point::<2>::new(1.0, 1.0));
        let goal = Point::<2>::new(9.0, 9.0);
        let ctx = SampleContext {
            bounds: &bounds,
            start: Point::<2>::new(1.0, 1.0),
            goal,
            best_cost: None,
            tree: &tree,
            iteration: 0,
        };
        let mut s = GoalBiased {
            inner: UniformSampler,
            bias: 0.2,
        };
        let mut rng = PlannerRng::seed_from_u64(3);
        let hits = (0..10_000)
            .filter(|_| s.sample(&ctx, &mut rng) == goal)
            .count();
        assert!((1800..2200).contains(&hits), "{hits}");
    }
}
