//! Criterion benches of the planner's kernels, so that every change to them
//! is measured: nearest neighbour, segment check, the no-valid-path
//! connectivity check, one RRT* iteration (as a
//! 1000-iteration run), a session edit's map work (the whole map prepared
//! again against only the cells around the edit), the map resampling for
//! the model (the pass, and cached on a grid), the cost-to-go guide (2D; 3D exact and for draws) and one
//! guided draw's walk down it, the encoder and one sampler call (2D and
//! 3D; the compact graph the service runs beside the exported one).
//!
//! `cargo bench --bench kernels` (the learned kernels need the ONNX Runtime
//! library: `bash scripts/fetch_onnxruntime.sh`; they are skipped without it).

#[path = "../src/main/onnxruntime.rs"]
mod onnxruntime;

use std::path::Path;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use rand::{Rng, SeedableRng};
use rrtformer::engine::free_volume;
use rrtformer::learned::{resample_occupancy, Guide, LearnedModel};
use rrtformer::map::coarsen::coarsen_blocked;
use rrtformer::map::inflate::{prepare, reprepare_within};
use rrtformer::map::{connectivity, CellBox, Grid, InflationLayer, MapOptions, WorkBudget};
use rrtformer::planning::nn::GridIndex;
use rrtformer::planning::{
    plan, Bounds, GoalBiased, GridChecker, MotionValidator, PathLength, PlannerRng, Point, Problem,
    RrtStarConfig, Termination, UniformSampler,
};
use rrtformer::scenes::{gaps2d, gaps3d, large2d, paper2d};

fn nearest_neighbour(c: &mut Criterion) {
    let mut rng = PlannerRng::seed_from_u64(1);
    let mut index = GridIndex::<2>::new([0.0, 0.0], [100.0, 100.0], 4.0);
    for id in 0..5000u32 {
        index.insert(
            id,
            &Point::<2>::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)),
        );
    }
    c.bench_function("nearest of 5000 nodes (2D)", |b| {
        b.iter_batched(
            || Point::<2>::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)),
            |q| index.nearest(&q),
            BatchSize::SmallInput,
        )
    });
}

fn segment_check(c: &mut Criterion) {
    let scene = paper2d(3);
    let checker = GridChecker::new(&scene.grid);
    let mut rng = PlannerRng::seed_from_u64(2);
    c.bench_function("segment check, 4-cell step (paper2d)", |b| {
        b.iter_batched(
            || {
                let a = Point::<2>::new(rng.random_range(5.0..95.0), rng.random_range(5.0..95.0));
                let t: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                (a, a + Point::<2>::new(4.0 * t.cos(), 4.0 * t.sin()))
            },
            |(a, b)| checker.is_motion_valid(&a, &b),
            BatchSize::SmallInput,
        )
    });
}

/// The no-valid-path check that runs before every plan (`engine::plan`).
fn connectivity_check(c: &mut Criterion) {
    let budget = WorkBudget::unlimited();
    for (name, scene) in [
        ("paper2d seed 3", paper2d(3)),
        ("large2d seed 0", large2d(0)),
    ] {
        let grid = &scene.grid;
        let cell = |p: [f64; 2]| grid.containing_cell(grid.world_to_cell(p)).unwrap();
        let (a, z) = (cell(scene.start), cell(scene.goal));
        c.bench_function(&format!("connectivity check ({name})"), |b| {
            b.iter(|| connectivity::connected(grid, a, z, &budget))
        });
    }
}

/// What one `map_patch` (6 × 6 cells) on a 4096² session costs the map:
/// before, the whole map was prepared again; now only the cells around the
/// patch (`reprepare_within`). Robot radius 0.2 m and Nav2's inflation
/// layer (0.55 m) at 0.05 m per cell, as on a TurtleBot costmap.
fn session_edit(c: &mut Criterion) {
    let mut base = Grid::<2>::empty([4096, 4096], 0.05, [0.0; 2]).unwrap();
    for i in 0..4096 {
        base.set_blocked([i, 2048], true);
        base.set_blocked([1024, i], true);
    }
    let opts = MapOptions {
        robot_radius: 0.2,
        inflation: Some(InflationLayer {
            radius: 0.55,
            cost_scaling_factor: 3.0,
        }),
        ..MapOptions::default()
    };
    let mut grid = prepare(&base, &opts);
    for x in 2000..2006 {
        for y in 3000..3006 {
            base.set_blocked([x, y], true);
        }
    }
    let edit = [CellBox::new([2000, 3000], [2006, 3006])];
    let mut group = c.benchmark_group("session edit 6x6 on 4096x4096");
    // About a second a run: ten samples are enough.
    group.sample_size(10);
    group.bench_function("whole map again", |b| b.iter(|| prepare(&base, &opts)));
    group.bench_function("around the edit", |b| {
        b.iter(|| reprepare_within(&base, &mut grid, &opts, &edit, &WorkBudget::unlimited()))
    });
    group.finish();
}

fn rrt_star_iterations(c: &mut Criterion) {
    let scene = gaps2d(0);
    let checker = GridChecker::new(&scene.grid);
    let (lo, hi) = scene.grid.world_bounds();
    let problem = Problem {
        start: Point::<2>::from(scene.start),
        goal: Point::<2>::from(scene.goal),
        bounds: Bounds::new(lo, hi),
        free_volume: free_volume(&scene.grid),
        objective: PathLength,
    };
    let config = RrtStarConfig::new(4.0);
    let term = Termination::default().with_max_iterations(Some(1000));
    c.bench_function("rrt_star, 1000 iterations (gaps2d seed 0)", |b| {
        b.iter(|| {
            let mut rng = PlannerRng::seed_from_u64(7);
            let mut sampler = GoalBiased {
                inner: UniformSampler,
                bias: 0.05,
            };
            plan(&problem, &checker, &mut sampler, &config, &term, &mut rng)
        })
    });
}

fn learned_kernels(c: &mut Criterion) {
    let large = large2d(0);
    // The pass itself (a map decoded for one request pays it at every
    // hand-over), and a grid that has its coarse flags cached (a stored
    // map's, after its first engaged plan).
    c.bench_function("resample 1200x1200 to 100x100", |b| {
        b.iter(|| coarsen_blocked(large.grid.blocked_cells(), &large.grid.size(), &[100, 100]))
    });
    resample_occupancy(&large.grid, &[100, 100]);
    c.bench_function("resample 1200x1200 to 100x100, cached on the grid", |b| {
        b.iter(|| resample_occupancy(&large.grid, &[100, 100]))
    });
    for (name, scene) in [("gaps2d seed 0", gaps2d(0)), ("large2d seed 0", large)] {
        let occupancy = resample_occupancy(&scene.grid, &[100, 100]);
        let (lo, hi) = scene.grid.world_bounds();
        let goal: Vec<f64> = (0..2)
            .map(|a| (scene.goal[a] - lo[a]) / (hi[a] - lo[a]))
            .collect();
        c.bench_function(&format!("cost-to-go guide 100x100 ({name})"), |b| {
            b.iter(|| Guide::compute(&occupancy, &[100, 100], &goal))
        });
        // One guided draw's walk: a training step (4 model cells) down
        // the field from random free cells.
        let guide = Guide::compute(&occupancy, &[100, 100], &goal);
        let mut rng = PlannerRng::seed_from_u64(5);
        c.bench_function(&format!("guided draw, 4 cells down ({name})"), |b| {
            b.iter_batched(
                || [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)],
                |u| guide.descend(&u, 4),
                BatchSize::SmallInput,
            )
        });
    }
    // The 3D model takes no guide: its draws use the six-neighbour field.
    let scene = gaps3d(0);
    let occupancy = resample_occupancy(&scene.grid, &[50, 50, 50]);
    let (lo, hi) = scene.grid.world_bounds();
    let goal: Vec<f64> = (0..3)
        .map(|a| (scene.goal[a] - lo[a]) / (hi[a] - lo[a]))
        .collect();
    let mut group = c.benchmark_group("cost-to-go guide 50x50x50 (gaps3d seed 0)");
    group.sample_size(10);
    group.bench_function("exact, 26 neighbours", |b| {
        b.iter(|| Guide::compute(&occupancy, &[50, 50, 50], &goal))
    });
    group.bench_function("for draws, 6 neighbours", |b| {
        b.iter(|| Guide::compute_for_draws(&occupancy, &[50, 50, 50], &goal))
    });
    group.finish();
    if onnxruntime::load_or_fetch().is_err() {
        eprintln!("ONNX Runtime not available: skipping the encoder and sampler benches");
        return;
    }
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for (name, side, d) in [("rrtformer2d", 100usize, 2usize), ("rrtformer3d", 50, 3)] {
        let model = LearnedModel::load(&models, name).expect("bundled model");
        // A guided model takes the guide as a second channel.
        let channels = if model.info().guided { 2 } else { 1 };
        let occupancy = vec![0.0f32; channels * side.pow(d as u32)];
        c.bench_function(&format!("encoder ({name})"), |b| {
            b.iter(|| model.encode(&occupancy).unwrap())
        });
        let features = model.encode(&occupancy).unwrap();
        // The graph the service runs (the manifest's compact one) and, for
        // the comparison, the graph as exported from PyTorch.
        let exported = LearnedModel::load_exported(&models, name).expect("exported graph");
        if exported.info().encoder_sha256 != model.info().encoder_sha256 {
            c.bench_function(&format!("encoder ({name}, exported graph)"), |b| {
                b.iter(|| exported.encode(&occupancy).unwrap())
            });
        }
        for len in [8usize, 16] {
            let tokens: Vec<f32> = (0..len * d).map(|i| 0.1 + 0.02 * i as f32).collect();
            let mask = vec![1.0f32; len];
            let (start, goal) = (vec![0.1f32; d], vec![0.9f32; d]);
            // One call predicts `horizon` waypoints: the cost per predicted
            // step is this time ÷ horizon.
            let horizon = model.info().horizon;
            for (graph, m) in [("", &model), (", exported graph", &exported)] {
                c.bench_function(
                    &format!("sampler call, L = {len}, horizon {horizon} ({name}{graph})"),
                    |b| {
                        b.iter(|| {
                            m.sample_params(&features, &tokens, &mask, &start, &goal)
                                .unwrap()
                        })
                    },
                );
            }
        }
    }
}

criterion_group!(
    kernels,
    nearest_neighbour,
    segment_check,
    connectivity_check,
    session_edit,
    rrt_star_iterations,
    learned_kernels
);
criterion_main!(kernels);
