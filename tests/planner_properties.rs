//! Property tests of the planning core against the independent validator:
//! for random maps, start/goal and seeds, every returned path starts at the
//! start, ends at the goal, has only free segments, a cost equal to its
//! summed segment lengths, and a non-increasing cost history; the same seed
//! reproduces the same path.

use proptest::prelude::*;
use rand::SeedableRng;
use rrtformer::engine::free_volume;
use rrtformer::map::Grid;
use rrtformer::planning::{
    self, Bounds, GoalBiased, GridChecker, InformedSampler, MotionValidator, PathLength,
    PlannerRng, Point, Problem, RrtStarConfig, Termination, UniformSampler,
};
use rrtformer::validate::{segment_is_free, validate_path};

/// A grid with random discs (2D) or balls (3D), centre-inside rule.
fn random_grid<const D: usize>(size: usize, blobs: &[(Vec<f64>, f64)]) -> Grid<D> {
    let mut g = Grid::<D>::empty([size; D], 1.0, [0.0; D]).unwrap();
    for idx in 0..g.cell_count() {
        let cell = g.cell_of_index(idx);
        let inside = blobs.iter().any(|(c, r)| {
            (0..D)
                .map(|a| (cell[a] as f64 + 0.5 - c[a]).powi(2))
                .sum::<f64>()
                <= r * r
        });
        if inside {
            let mut ic = [0i64; D];
            for a in 0..D {
                ic[a] = cell[a] as i64;
            }
            g.set_blocked(ic, true);
        }
    }
    g
}

fn blobs_strategy(
    dim: usize,
    size: f64,
    max_r: f64,
) -> impl Strategy<Value = Vec<(Vec<f64>, f64)>> {
    prop::collection::vec((prop::collection::vec(0.0..size, dim), 0.0..max_r), 0..12)
}

struct Run<const D: usize> {
    path: Vec<[f64; D]>,
    cost: Option<f64>,
    history: Vec<[f64; 2]>,
}

fn run<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    seed: u64,
    informed: bool,
    iterations: u64,
) -> Run<D> {
    let checker = GridChecker::new(grid);
    let (lo, hi) = grid.world_bounds();
    let problem = Problem {
        start: Point::<D>::from(start),
        goal: Point::<D>::from(goal),
        bounds: Bounds::new(lo, hi),
        free_volume: free_volume(grid),
        objective: PathLength,
    };
    let mut config = RrtStarConfig::new(4.0);
    config.prune = informed;
    let termination = Termination::default().with_max_iterations(Some(iterations));
    let mut rng = PlannerRng::seed_from_u64(seed);
    let biased = GoalBiased {
        inner: UniformSampler,
        bias: 0.05,
    };
    let out = if informed {
        let mut s = InformedSampler::new(biased);
        planning::plan(&problem, &checker, &mut s, &config, &termination, &mut rng)
    } else {
        let mut s = biased;
        planning::plan(&problem, &checker, &mut s, &config, &termination, &mut rng)
    };
    Run {
        path: out.path.iter().map(|p| (*p).into()).collect(),
        cost: out.cost,
        history: out.stats.cost_history,
    }
}

fn check_run<const D: usize>(
    grid: &Grid<D>,
    start: [f64; D],
    goal: [f64; D],
    r: &Run<D>,
) -> Result<(), TestCaseError> {
    if let Some(cost) = r.cost {
        validate_path(grid, start, goal, &r.path, cost)
            .map_err(|e| TestCaseError::fail(format!("invalid path: {e}")))?;
        prop_assert!(r
            .history
            .windows(2)
            .all(|w| w[1][1] <= w[0][1] && w[1][0] >= w[0][0]));
        prop_assert!((r.history.last().unwrap()[1] - cost).abs() < 1e-6);
    } else {
        prop_assert!(r.path.is_empty());
    }
    Ok(())
}

fn free_point<const D: usize>(grid: &Grid<D>, p: [f64; D]) -> bool {
    GridChecker::new(grid).is_state_valid(&Point::<D>::from(p))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn paths_2d_pass_the_independent_validator(
        blobs in blobs_strategy(2, 60.0, 10.0),
        start in prop::array::uniform2(0.5f64..59.5),
        goal in prop::array::uniform2(0.5f64..59.5),
        seed in any::<u64>(),
        informed in any::<bool>(),
    ) {
        let grid = random_grid::<2>(60, &blobs);
        prop_assume!(free_point(&grid, start) && free_point(&grid, goal));
        let r = run(&grid, start, goal, seed, informed, 3000);
        check_run(&grid, start, goal, &r)?;
    }

    #[test]
    fn paths_3d_pass_the_independent_validator(
        blobs in blobs_strategy(3, 24.0, 6.0),
        start in prop::array::uniform3(0.5f64..23.5),
        goal in prop::array::uniform3(0.5f64..23.5),
        seed in any::<u64>(),
        informed in any::<bool>(),
    ) {
        let grid = random_grid::<3>(24, &blobs);
        prop_assume!(free_point(&grid, start) && free_point(&grid, goal));
        let r = run(&grid, start, goal, seed, informed, 1500);
        check_run(&grid, start, goal, &r)?;
    }

    /// The planner's checker may be stricter than the validator, never looser.
    #[test]
    fn checker_free_implies_validator_free(
        blobs in blobs_strategy(2, 30.0, 6.0),
        segs in prop::collection::vec((prop::array::uniform2(-1.0f64..31.0), prop::array::uniform2(-1.0f64..31.0)), 50),
        snap in any::<bool>(),
    ) {
        let grid = random_grid::<2>(30, &blobs);
        let checker = GridChecker::new(&grid);
        let mut disagreements = 0;
        for (mut a, mut b) in segs {
            if snap {
                // Integer and half-integer endpoints hit edges and corners exactly.
                for v in a.iter_mut().chain(b.iter_mut()) {
                    *v = (*v * 2.0).round() / 2.0;
                }
            }
            let planner_free = checker.is_motion_valid(&Point::<2>::from(a), &Point::<2>::from(b));
            let validator_free = segment_is_free(&grid, a, b);
            prop_assert!(!planner_free || validator_free, "checker accepted {a:?} → {b:?}");
            if planner_free != validator_free {
                disagreements += 1;
            }
        }
        // Stricter only at exact contacts, which random segments rarely hit.
        prop_assert!(snap || disagreements == 0);
    }
}

#[test]
fn same_seed_same_path_different_seed_differs() {
    let blobs = vec![(vec![30.0, 30.0], 10.0), (vec![15.0, 45.0], 7.0)];
    let grid = random_grid::<2>(60, &blobs);
    let (s, g) = ([3.0, 3.0], [57.0, 56.0]);
    let a = run(&grid, s, g, 42, false, 4000);
    let b = run(&grid, s, g, 42, false, 4000);
    let c = run(&grid, s, g, 43, false, 4000);
    assert!(a.cost.is_some());
    assert_eq!(a.path, b.path);
    assert_eq!(a.cost, b.cost);
    assert_ne!(a.path, c.path);
}

#[test]
fn walled_off_goal_gives_no_path() {
    let mut grid = Grid::<2>::empty([40, 40], 1.0, [0.0, 0.0]).unwrap();
    for y in 0..40 {
        grid.set_blocked([20, y], true);
    }
    let r = run(&grid, [5.0, 5.0], [35.0, 35.0], 1, false, 3000);
    assert!(r.cost.is_none() && r.path.is_empty());
}

#[test]
fn rrt_star_improves_towards_the_straight_line_on_an_empty_map() {
    let grid = Grid::<2>::empty([50, 50], 1.0, [0.0, 0.0]).unwrap();
    let (s, g) = ([2.0, 2.0], [48.0, 47.0]);
    let straight = ((46.0f64).powi(2) + 45.0f64.powi(2)).sqrt();
    for informed in [false, true] {
        let r = run(&grid, s, g, 5, informed, 20_000);
        let cost = r.cost.unwrap();
        assert!(
            cost < straight * 1.02,
            "informed={informed}: {cost} vs {straight}"
        );
        assert!(r.history.len() > 1);
    }
}
