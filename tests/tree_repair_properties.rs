//! Property tests of tree repair (dynamic re-planning) against the
//! independent validator: grow a tree on a random map, drop random new
//! obstacles on it, repair only inside the changed boxes and re-root at a
//! random free point; every edge of the result is free on the new map, every
//! cost-to-come equals its parent's plus the edge length, the root is the
//! new point, and a re-plan grown from the repaired tree gives a valid path.

use proptest::prelude::*;
use rand::SeedableRng;
use rrtformer::engine::free_volume;
use rrtformer::map::Grid;
use rrtformer::planning::{
    self, repair, Bounds, Changed, GoalBiased, GridChecker, MotionValidator, PathLength,
    PlannerRng, Point, Problem, RrtStarConfig, Termination, Tree, UniformSampler,
};
use rrtformer::validate::{segment_is_free, validate_path};

const SIZE: usize = 32;

fn problem(grid: &Grid<2>, start: [f64; 2], goal: [f64; 2]) -> Problem<2> {
    Problem {
        start: Point::<2>::from(start),
        goal: Point::<2>::from(goal),
        bounds: Bounds::new([0.0, 0.0], [SIZE as f64, SIZE as f64]),
        free_volume: free_volume(grid),
        objective: PathLength,
    }
}

fn grow(
    grid: &Grid<2>,
    start: [f64; 2],
    goal: [f64; 2],
    seed: u64,
    tree: Tree<2>,
) -> planning::Outcome<2> {
    planning::plan_from(
        &problem(grid, start, goal),
        &GridChecker::new(grid),
        &mut GoalBiased {
            inner: UniformSampler,
            bias: 0.05,
        },
        &RrtStarConfig::new(3.0),
        &Termination::default().with_max_iterations(Some(600)),
        &mut PlannerRng::seed_from_u64(seed),
        tree,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn repaired_trees_are_valid_on_the_new_map(
        seed in 0u64..1_000_000,
        boxes in prop::collection::vec((0usize..SIZE - 4, 0usize..SIZE - 4, 1usize..6, 1usize..6), 1..5),
        root in (1.0f64..(SIZE as f64 - 1.0), 1.0f64..(SIZE as f64 - 1.0)),
    ) {
        let mut grid = Grid::<2>::empty([SIZE, SIZE], 1.0, [0.0, 0.0]).unwrap();
        let (start, goal) = ([1.5, 1.5], [30.5, 30.5]);
        let old = grow(&grid, start, goal, seed, Tree::new(Point::<2>::from(start))).tree;
        // New obstacles, and the boxes they changed.
        let mut regions = Vec::new();
        for &(x, y, w, h) in &boxes {
            for cx in x..(x + w).min(SIZE) {
                for cy in y..(y + h).min(SIZE) {
                    grid.set_blocked([cx as i64, cy as i64], true);
                }
            }
            regions.push(Bounds::new(
                [x as f64 - 1.0, y as f64 - 1.0],
                [(x + w) as f64 + 1.0, (y + h) as f64 + 1.0],
            ));
        }
        let root = Point::<2>::new(root.0, root.1);
        let checker = GridChecker::new(&grid);
        prop_assume!(checker.is_state_valid(&root));
        let (tree, stats) = repair(&old, root, &checker, &Changed::Regions(regions), 9.0);
        prop_assert_eq!(tree.pos(0), root);
        prop_assert_eq!(stats.kept + 1, tree.len());
        prop_assert_eq!(stats.kept + stats.dropped, old.len());
        for (a, b) in tree.edges() {
            prop_assert!(
                segment_is_free(&grid, a.into(), b.into()),
                "edge {:?} → {:?} crosses an obstacle", a, b
            );
        }
        for id in 1..tree.id_count() as u32 {
            let n = tree.node(id);
            let p = tree.node(n.parent);
            prop_assert!((n.cost - (p.cost + (n.pos - p.pos).norm())).abs() < 1e-9);
        }
        // Growing on: a path, if any, passes the validator.
        if checker.is_state_valid(&Point::<2>::from(goal)) {
            let out = grow(&grid, root.into(), goal, seed + 1, tree);
            if let Some(cost) = out.cost {
                let path: Vec<[f64; 2]> = out.path.iter().map(|p| (*p).into()).collect();
                prop_assert!(validate_path(&grid, root.into(), goal, &path, cost).is_ok());
            }
        }
    }
}

#[test]
fn a_reused_tree_finds_the_first_solution_with_fewer_samples() {
    // On a map with a wall, the first solution from scratch against the
    // first solution from the old tree repaired after the robot advanced.
    let mut grid = Grid::<2>::empty([SIZE, SIZE], 1.0, [0.0, 0.0]).unwrap();
    for y in 0..26 {
        grid.set_blocked([16, y], true);
    }
    let (start, goal) = ([1.5, 1.5], [30.5, 1.5]);
    let mut fresh_iters = 0;
    let mut warm_iters = 0;
    for seed in 0..10 {
        let old = grow(&grid, start, goal, seed, Tree::new(Point::<2>::from(start))).tree;
        let robot = Point::<2>::new(4.5, 6.5);
        let checker = GridChecker::new(&grid);
        let (warm, _) = repair(&old, robot, &checker, &Changed::Nothing, 9.0);
        let first = |tree: Tree<2>| {
            planning::plan_from(
                &problem(&grid, robot.into(), goal),
                &checker,
                &mut GoalBiased {
                    inner: UniformSampler,
                    bias: 0.05,
                },
                &RrtStarConfig::new(3.0),
                &Termination::default()
                    .with_max_iterations(Some(20_000))
                    .stop_on_first_solution(true),
                &mut PlannerRng::seed_from_u64(seed + 100),
                tree,
            )
        };
        let f = first(Tree::new(robot));
        let w = first(warm);
        fresh_iters += f.stats.iterations_to_first_solution.unwrap_or(20_000);
        warm_iters += w.stats.iterations_to_first_solution.unwrap_or(20_000);
    }
    assert!(
        warm_iters * 2 < fresh_iters,
        "reuse should at least halve the samples to a first solution: {warm_iters} vs {fresh_iters}"
    );
}
