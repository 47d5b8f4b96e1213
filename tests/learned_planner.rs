//! `rrt_star_former` end to end with the committed models: every path passes
//! the independent validator (paper2d, paper3d, nav2 maps, a non-square map
//! of another size), the response names the model, α = 1 makes no inference
//! calls, the default planner follows the loaded models, and missing or
//! corrupt models are the documented errors.

mod common;

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use rrtformer::api::planners::PlannerKind;
use rrtformer::api::problem::ErrorCode;
use rrtformer::api::request::{PlanRequest, ResolvedParams};
use rrtformer::api::response::PlanStatus;
use rrtformer::bench::runner::load_nav2_maps;
use rrtformer::engine::{execute, solve, PlanContext, PlanJob, Solution};
use rrtformer::learned::{LearnedError, ModelRegistry};
use rrtformer::planning::Outcome;
use rrtformer::scenes::{gaps3d, generate, maze2d, trap_goal2d, Scene};
use rrtformer::validate::validate_path;
use serde_json::{json, Value};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn manifest() -> PathBuf {
    root().join("models/manifest.json")
}

/// The committed models (fetching ONNX Runtime first on a fresh clone).
fn registry() -> Arc<ModelRegistry> {
    static REG: OnceLock<Arc<ModelRegistry>> = OnceLock::new();
    REG.get_or_init(|| {
        common::ensure_onnxruntime();
        Arc::new(ModelRegistry::load(&manifest(), 1, 8).expect("committed models load"))
    })
    .clone()
}

fn limits() -> PlanContext {
    PlanContext {
        models: Some(registry()),
        ..PlanContext::default()
    }
}

/// Iteration-bounded (deterministic for a seed), with anytime improvement
/// after the first solution; the time budget is only a safety net.
fn params(seed: u64, step: f64, uniform_ratio: f64, iterations: u64) -> ResolvedParams {
    ResolvedParams {
        step_size: step,
        goal_tolerance: step,
        goal_bias: 0.05,
        max_time_ms: 20_000.0,
        max_iterations: Some(iterations),
        stop_on_first_solution: false,
        smooth: false,
        cost_weight: 0.0,
        seed,
        uniform_ratio,
        engage_after: 0,
        inference_lag: 320,
        guided_draws: true,
        engage_on_stall: true,
        model_calls: true,
    }
}

/// Checks `out`'s path on `scene` with the independent validator.
fn assert_valid<const D: usize>(scene: &Scene<D>, out: &Outcome<D>, label: &str) {
    let path: Vec<[f64; D]> = out.path.iter().map(|p| (*p).into()).collect();
    let cost = out.cost.expect("a solved outcome has a cost");
    validate_path(&scene.grid, scene.start, scene.goal, &path, cost)
        .unwrap_or_else(|d| panic!("{label}: {d}"));
}

/// Plans `scene` with `rrt_star_former` and checks the path independently.
fn plan_and_validate<const D: usize>(scene: &Scene<D>, uniform_ratio: f64, iterations: u64) -> u64 {
    let grid = &scene.grid;
    let step = 4.0 * grid.resolution();
    let job = PlanJob::new(
        grid,
        scene.start,
        scene.goal,
        PlannerKind::RrtStarFormer,
        params(scene.seed, step, uniform_ratio, iterations),
        false,
    )
    .expect("benchmark scenes have free ends");
    let sol = solve(&job, &limits(), None).unwrap_or_else(|e| panic!("seed {}: {e}", scene.seed));
    let out = sol.outcome;
    let learned = sol.learned.expect("learned report");
    assert!(
        out.solved(),
        "{} seed {}: no path in {iterations} iterations ({:?})",
        scene.family,
        scene.seed,
        learned.stats
    );
    assert_valid(
        scene,
        &out,
        &format!("{} seed {}", scene.family, scene.seed),
    );
    assert!(learned.stats.last_error.is_none(), "{:?}", learned.stats);
    learned.stats.inference_calls
}

#[test]
fn paths_pass_the_validator_on_many_2d_seeds() {
    let mut calls = 0;
    for seed in 0..40 {
        calls += plan_and_validate(&generate::paper2d(seed), 0.5, 20_000);
    }
    for seed in 0..10 {
        calls += plan_and_validate(&generate::paper2d_fixed(seed), 0.5, 20_000);
    }
    assert!(calls > 0, "the model never ran");
}

/// `rrt_star_former` on `scene` to its first solution, engaged after 500
/// iterations with concurrent inference as by default, `tweak` applied to
/// the parameters; asserts it solved and checks the path independently.
fn first_solution<const D: usize>(
    scene: &Scene<D>,
    tweak: impl FnOnce(&mut ResolvedParams),
) -> Solution<D> {
    let step = 4.0 * scene.grid.resolution();
    let mut params = ResolvedParams {
        stop_on_first_solution: true,
        engage_after: 500,
        ..params(scene.seed, step, 0.5, 200_000)
    };
    tweak(&mut params);
    let label = format!("seed {} {params:?}", scene.seed);
    let job = PlanJob::new(
        &scene.grid,
        scene.start,
        scene.goal,
        PlannerKind::RrtStarFormer,
        params,
        false,
    )
    .expect("free ends");
    let sol = solve(&job, &limits(), None).expect("plans");
    let out = &sol.outcome;
    assert!(out.solved(), "{label}: {:?}", sol.learned);
    assert_valid(scene, out, &label);
    sol
}

/// Iterations to the first solution of `scene` with and without draws down
/// the guide; the guided run makes guided draws and the other none.
fn iterations_with_and_without_guide<const D: usize>(scene: &Scene<D>) -> [u64; 2] {
    [true, false].map(|guided| {
        let sol = first_solution(scene, |p| p.guided_draws = guided);
        let stats = sol.learned.expect("learned report").stats;
        let seed = scene.seed;
        assert_eq!(stats.guided_samples > 0, guided, "seed {seed}: {stats:?}");
        sol.outcome.stats.iterations_to_first_solution.unwrap()
    })
}

/// Asserts that guided draws reach the first solutions of `scenes` in
/// under half the iterations, summed, of the model alone.
fn guided_draws_halve_the_iterations<const D: usize>(scenes: impl Iterator<Item = Scene<D>>) {
    let mut sum = [0u64; 2];
    for scene in scenes {
        let [guided, alone] = iterations_with_and_without_guide(&scene);
        sum = [sum[0] + guided, sum[1] + alone];
    }
    assert!(sum[0] * 2 < sum[1], "guided {} against {}", sum[0], sum[1]);
}

#[test]
fn guided_draws_walk_down_the_cost_to_go_and_solve_mazes_in_fewer_iterations() {
    // Measured on maze2d: about a fifth of the iterations.
    guided_draws_halve_the_iterations((0..4).map(maze2d));
}

#[test]
fn guided_draws_find_the_holes_of_3d_walls_in_fewer_iterations() {
    // The 3D model takes no guide; its draws use the six-neighbour field
    // (Guide::compute_for_draws). Measured on gaps3d: about an eighth.
    guided_draws_halve_the_iterations((0..3).map(gaps3d));
}

#[test]
fn the_guide_alone_runs_no_model_and_still_plans_valid_paths() {
    // The benchmark's ablation (`rrt_star_former^`): no encoder, no
    // sampler call; the learned draws all go down the guide.
    for scene in (0..3).map(maze2d) {
        let sol = first_solution(&scene, |p| p.model_calls = false);
        let stats = sol.learned.expect("learned report").stats;
        let seed = scene.seed;
        assert_eq!(
            (stats.inference_calls, stats.encoder_calls),
            (0, 0),
            "seed {seed}"
        );
        assert_eq!(stats.learned_samples, 0, "seed {seed}: {stats:?}");
        assert!(stats.guided_samples > 0, "seed {seed}: {stats:?}");
    }
    let sol = first_solution(&gaps3d(0), |p| p.model_calls = false);
    let stats = sol.learned.expect("learned report").stats;
    assert_eq!(stats.inference_calls, 0);
    assert!(stats.guided_samples > 0, "{stats:?}");
}

/// The iteration at which the model engaged on `scene` (see
/// [`first_solution`]).
fn engaged_at<const D: usize>(scene: &Scene<D>, engage_on_stall: bool) -> Option<u64> {
    let sol = first_solution(scene, |p| p.engage_on_stall = engage_on_stall);
    sol.learned.expect("learned report").engaged_at
}

#[test]
fn a_tree_stalled_at_a_trap_around_the_goal_engages_before_engage_after() {
    // trap-goal2d: the tree reaches the trap's wall near the goal and
    // stalls there (measured: 57 of 60 scenes engage, against 45 at 500).
    let mut early = 0;
    for seed in 0..6 {
        let scene = trap_goal2d(seed);
        if engaged_at(&scene, true).is_some_and(|i| i < 500) {
            early += 1;
        }
        let late = engaged_at(&scene, false);
        assert!(late.is_none_or(|i| i >= 500), "seed {seed}: {late:?}");
    }
    assert!(early >= 3, "{early} of 6 engaged early");
}

#[test]
fn the_stall_trigger_leaves_3d_maps_alone() {
    // In 3D the hand-over costs more than most plans (see the engine).
    for seed in 0..3 {
        let at = engaged_at(&gaps3d(seed), true);
        assert!(at.is_none_or(|i| i >= 500), "seed {seed}: {at:?}");
    }
}

#[test]
fn paths_pass_the_validator_on_3d_seeds() {
    let mut calls = 0;
    for seed in 0..15 {
        calls += plan_and_validate(&generate::paper3d(seed), 0.5, 20_000);
    }
    assert!(calls > 0, "the model never ran");
}

#[test]
fn paths_pass_the_validator_on_nav2_maps() {
    // 384 × 384 (tb3_sandbox), and the other bundled nav2 maps, resampled
    // to the model's 100 × 100.
    let maps = load_nav2_maps(&root().join("assets/maps/nav2")).expect("nav2 maps");
    for seed in 0..6 {
        let scene = generate::nav2_real(&maps, seed).expect("scene");
        plan_and_validate(&scene, 0.5, 30_000);
    }
}

fn non_square_request(planner: Option<&str>, params: Value) -> PlanRequest {
    // 150 × 70 cells at 0.1 m with two walls: neither square nor 100 wide.
    let (w, h) = (150usize, 70usize);
    let cells: Vec<i64> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if (x == 50 && y < 50) || (x == 100 && y > 20) {
                100
            } else {
                0
            }
        })
        .collect();
    let mut v = json!({
        "map": {"format": "grid", "size": [w, h], "resolution": 0.1, "origin": [-3.0, 2.0], "cells": cells},
        "start": [-2.5, 2.5],
        "goal": [11.5, 8.5],
        "params": params,
    });
    if let Some(p) = planner {
        v["planner"] = json!(p);
    }
    serde_json::from_value(v).unwrap()
}

#[test]
fn non_square_map_plans_and_names_the_model() {
    let req = non_square_request(
        Some("rrt_star_former"),
        // Without draws down the guide, which solve this map before the
        // model's first reply.
        json!({"seed": 4, "max_time_ms": 200, "engage_after": 0, "inference_lag": 100,
               "guided_draws": false}),
    );
    let r = execute(&req, &limits()).unwrap().response;
    assert_eq!(r.status, PlanStatus::Solved);
    assert_eq!(r.planner, "rrt_star_former");
    assert_eq!(r.stats.engaged_at_iteration, Some(0));
    let model = r.model.expect("model named");
    assert_eq!(model.name, "rrtformer2d");
    // The prefix is the manifest's digest of the sampler graph.
    let m: Value = serde_json::from_str(&std::fs::read_to_string(manifest()).unwrap()).unwrap();
    let digest = m["models"]["rrtformer2d"]["files"]["sampler"]["sha256"]
        .as_str()
        .unwrap();
    assert_eq!(model.sha256, digest[..12]);
    assert!(r.stats.inference_calls.unwrap() > 0);
    assert!(r.stats.learned_samples.unwrap() > 0);
    assert!(r.stats.encoder_time_ms.unwrap() > 0.0);
    assert!(r.stats.inference_time_ms.unwrap() > 0.0);
}

#[test]
fn uniform_ratio_one_makes_no_inference_calls() {
    let req = non_square_request(
        Some("rrt_star_former"),
        json!({"seed": 4, "max_time_ms": 50, "uniform_ratio": 1.0}),
    );
    let r = execute(&req, &limits()).unwrap().response;
    assert_eq!(r.status, PlanStatus::Solved);
    assert_eq!(r.stats.inference_calls, Some(0));
    assert_eq!(r.stats.learned_samples, Some(0));
    assert_eq!(r.stats.encoder_time_ms, Some(0.0));
    assert!(r.stats.uniform_samples.unwrap() > 0);
}

#[test]
fn the_default_planner_is_the_measured_best_with_or_without_models() {
    // The suite showed the bundled models with guided draws faster than
    // rrt_star on every hard family and level elsewhere
    // (PlannerKind::DEFAULT): with them loaded a request naming no planner
    // gets rrt_star_former; without them, rrt_star; naming one runs it.
    let req = non_square_request(None, json!({"seed": 1, "max_time_ms": 30}));
    let with = execute(&req, &limits()).unwrap().response;
    assert_eq!(with.planner, PlannerKind::DEFAULT.name());
    assert_eq!(with.planner, "rrt_star_former");
    assert_eq!(
        with.model.as_ref().map(|m| m.name.as_str()),
        Some("rrtformer2d")
    );
    let without = execute(&req, &PlanContext::default()).unwrap().response;
    assert_eq!(without.planner, "rrt_star");
    assert!(without.model.is_none() && without.stats.inference_calls.is_none());
    let mut named = req.clone();
    named.planner = Some("rrt_star".into());
    let uniform = execute(&named, &limits()).unwrap().response;
    assert_eq!(uniform.planner, "rrt_star");
    assert!(uniform.model.is_none());
    named.planner = Some("rrt_star_former".into());
    let learned = execute(&named, &limits()).unwrap().response;
    assert_eq!(learned.planner, "rrt_star_former");
    assert_eq!(learned.model.unwrap().name, "rrtformer2d");
}

#[test]
fn one_trajectory_call_serves_several_learned_samples() {
    // The bundled 3D model predicts a trajectory of `horizon` waypoints per
    // call; the sampler hands them out one learned draw at a time, so calls
    // are a fraction of the learned samples (a next-node model without
    // reuse would make one call per sample).
    let horizon = registry().for_dim(3).expect("3D model").info().horizon;
    assert!(horizon > 1, "the bundled 3D model is a trajectory model");
    let (mut calls, mut learned) = (0, 0);
    for seed in 0..4 {
        let scene = gaps3d(seed);
        let step = 4.0 * scene.grid.resolution();
        let mut p = params(seed, step, 0.5, 60_000);
        p.stop_on_first_solution = true;
        // The model alone: draws down the guide solve gaps3d before the
        // first trajectory arrives.
        p.guided_draws = false;
        let job = PlanJob::new(
            &scene.grid,
            scene.start,
            scene.goal,
            PlannerKind::RrtStarFormer,
            p,
            false,
        )
        .unwrap();
        let sol = solve(&job, &limits(), None).unwrap();
        assert!(sol.outcome.solved(), "gaps3d seed {seed}");
        let stats = sol.learned.unwrap().stats;
        calls += stats.inference_calls;
        learned += stats.learned_samples;
    }
    assert!(calls > 0);
    assert!(
        learned >= 2 * calls,
        "{learned} learned samples from {calls} calls (horizon {horizon})"
    );
}

#[test]
fn features_are_cached_by_map_content() {
    let limits = PlanContext {
        cache_features: true,
        ..limits()
    };
    let req = non_square_request(
        Some("rrt_star_former"),
        json!({"seed": 2, "max_time_ms": 20, "engage_after": 0}),
    );
    execute(&req, &limits).unwrap();
    let again = execute(&req, &limits).unwrap().response;
    assert_eq!(again.stats.encoder_cache_hit, Some(true));
    assert_eq!(again.stats.encoder_time_ms, Some(0.0));
}

#[test]
fn a_map_encoded_on_the_inference_thread_gives_the_same_plan_every_run() {
    // Registries of their own, so each first plan is sure to miss the
    // cache: its encoder runs on the inference thread while the planner
    // samples uniformly. Iteration counts, not the thread's timing, decide
    // when a prediction is used, so two such runs are the same plan.
    common::ensure_onnxruntime();
    let fresh = || PlanContext {
        models: Some(Arc::new(ModelRegistry::load(&manifest(), 1, 8).unwrap())),
        cache_features: true,
        ..PlanContext::default()
    };
    let (a, b) = (fresh(), fresh());
    let req = non_square_request(
        Some("rrt_star_former"),
        json!({"seed": 5, "max_time_ms": 20000, "max_iterations": 1500,
               "engage_after": 0, "inference_lag": 100, "guided_draws": false}),
    );
    // With draws down the guide (computed at the hand-over) too: the same
    // plan from two fresh registries.
    let guided = non_square_request(
        Some("rrt_star_former"),
        json!({"seed": 5, "max_time_ms": 20000, "max_iterations": 1500,
               "engage_after": 0, "inference_lag": 100}),
    );
    let (g1, g2) = (
        execute(&guided, &fresh()).unwrap().response,
        execute(&guided, &fresh()).unwrap().response,
    );
    assert_eq!(g1.status, PlanStatus::Solved);
    assert!(g1.stats.guided_samples.unwrap() > 0, "{:?}", g1.stats);
    assert_eq!(g1.path, g2.path);
    assert_eq!(g1.stats.nodes, g2.stats.nodes);
    let first = execute(&req, &a).unwrap().response;
    let other = execute(&req, &b).unwrap().response;
    assert_eq!(first.status, PlanStatus::Solved);
    assert_eq!(first.stats.encoder_cache_hit, Some(false));
    assert!(first.stats.learned_samples.unwrap() > 0);
    let encoder = first.stats.encoder_time_ms.unwrap();
    assert!(encoder > 0.0, "{:?}", first.stats);
    assert_eq!(first.path, other.path);
    assert_eq!(first.stats.nodes, other.stats.nodes);
    assert_eq!(first.stats.inference_calls, other.stats.inference_calls);
    // The features went into the cache from the thread.
    let cached = execute(&req, &a).unwrap().response;
    assert_eq!(cached.status, PlanStatus::Solved);
    assert_eq!(cached.stats.encoder_cache_hit, Some(true));
    assert_eq!(cached.stats.encoder_time_ms, Some(0.0));
}

#[test]
fn the_model_engages_on_a_hard_query_and_not_on_a_trivial_one() {
    // Hard: two walls to get around, 14 m at a 0.4 m step; no RRT* solves
    // it in 50 iterations, so the model takes over at iteration 50.
    let hard = non_square_request(
        Some("rrt_star_former"),
        json!({"seed": 5, "max_time_ms": 500, "engage_after": 50, "stop_on_first_solution": true}),
    );
    let r = execute(&hard, &limits()).unwrap().response;
    assert_eq!(r.status, PlanStatus::Solved);
    assert_eq!(r.stats.engaged_at_iteration, Some(50));
    assert!(r.stats.inference_calls.unwrap() > 0);
    // Trivial: the goal is in plain sight on an empty map; the goal bias
    // solves it long before the default hand-over, so no model work at all.
    let trivial: PlanRequest = serde_json::from_value(json!({
        "map": {"format": "grid", "size": [100, 100], "resolution": 1.0,
                "cells": vec![0; 100 * 100]},
        "start": [10.5, 10.5], "goal": [30.5, 20.5],
        "planner": "rrt_star_former",
        "params": {"seed": 5, "stop_on_first_solution": true}
    }))
    .unwrap();
    let r = execute(&trivial, &limits()).unwrap().response;
    assert_eq!(r.status, PlanStatus::Solved);
    assert_eq!(r.stats.engaged_at_iteration, None);
    assert_eq!(r.stats.inference_calls, Some(0));
    assert_eq!(r.stats.encoder_time_ms, Some(0.0));
    // Before the hand-over the learned planner is plain RRT*, sample for
    // sample: the same path as rrt_star with the same seed.
    let mut plain = trivial.clone();
    plain.planner = Some("rrt_star".into());
    let p = execute(&plain, &limits()).unwrap().response;
    assert_eq!(p.path, r.path);
    assert_eq!(p.stats.iterations, r.stats.iterations);
}

#[test]
fn a_model_that_predicts_nonsense_still_gives_valid_paths_and_the_same_success() {
    // The fixtures are trained on straight lines that ignore obstacles:
    // their samples head through walls. Engaged from the first sample, the
    // planner must still solve what rrt_star solves, with valid paths.
    let fixtures = ModelRegistry::load(&root().join("tests/fixtures/learned/manifest.json"), 1, 0)
        .expect("fixture models load");
    let ctx = PlanContext {
        models: Some(Arc::new(fixtures)),
        ..PlanContext::default()
    };
    for seed in 0..8 {
        let scene = generate::paper2d(seed);
        let step = 4.0 * scene.grid.resolution();
        for (kind, engage_after) in [(PlannerKind::RrtStar, 0), (PlannerKind::RrtStarFormer, 0)] {
            let mut p = params(seed, step, 0.5, 20_000);
            p.engage_after = engage_after;
            // On the planner's thread, so the fixtures' garbage is drawn
            // from the first sample on (these maps are solved before a
            // concurrent prediction would come due).
            p.inference_lag = 0;
            p.stop_on_first_solution = true;
            let job = PlanJob::new(&scene.grid, scene.start, scene.goal, kind, p, false).unwrap();
            let sol = solve(&job, &ctx, None).unwrap();
            let out = sol.outcome;
            assert!(out.solved(), "seed {seed}, {}: unsolved", kind.name());
            assert_valid(&scene, &out, &format!("seed {seed}, {}", kind.name()));
            if kind.learned() {
                assert!(sol.learned.unwrap().stats.learned_samples > 0);
            }
        }
    }
}

#[test]
fn learned_planner_errors_are_documented_codes() {
    // Named without models: MODEL_UNAVAILABLE, never a silent fall-back.
    let req = non_square_request(Some("rrt_star_former"), json!({"seed": 1}));
    let e = execute(&req, &PlanContext::default()).unwrap_err();
    assert_eq!(e.code, ErrorCode::ModelUnavailable);
    assert!(e.detail.contains("name another planner"), "{}", e.detail);
    // uniform_ratio on a planner that has no learned sampler.
    let req = non_square_request(Some("rrt_star"), json!({"uniform_ratio": 0.5}));
    assert_eq!(
        execute(&req, &limits()).unwrap_err().code,
        ErrorCode::InvalidParameter
    );
    // engage_after on a planner without a model.
    let req = non_square_request(Some("informed_rrt_star"), json!({"engage_after": 10}));
    assert_eq!(
        execute(&req, &limits()).unwrap_err().code,
        ErrorCode::InvalidParameter
    );
    // guided_draws likewise.
    let req = non_square_request(Some("rrt_star"), json!({"guided_draws": false}));
    let e = execute(&req, &limits()).unwrap_err();
    assert_eq!(e.code, ErrorCode::InvalidParameter);
    assert!(e.detail.contains("guided_draws"), "{}", e.detail);
    let req = non_square_request(Some("rrt_star"), json!({"engage_on_stall": true}));
    let e = execute(&req, &limits()).unwrap_err();
    assert_eq!(e.code, ErrorCode::InvalidParameter);
    assert!(e.detail.contains("engage_on_stall"), "{}", e.detail);
    // Out of range.
    let req = non_square_request(Some("rrt_star_former"), json!({"uniform_ratio": 1.5}));
    assert_eq!(
        execute(&req, &limits()).unwrap_err().code,
        ErrorCode::InvalidParameter
    );
}

#[test]
fn a_corrupt_or_missing_model_file_fails_loading_with_the_fix() {
    registry(); // runtime loaded
    let dir = std::env::temp_dir().join(format!("rrtformer-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(root().join("models")).unwrap() {
        let p = entry.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    // Flip one byte of the 2D sampler graph the manifest names.
    let sampler = dir.join("rrtformer2d.sampler.compact.onnx");
    let mut bytes = std::fs::read(&sampler).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&sampler, &bytes).unwrap();
    let err = ModelRegistry::load(&dir.join("manifest.json"), 1, 0).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(&err, LearnedError::ModelFile { path, .. } if path.ends_with("rrtformer2d.sampler.compact.onnx")),
        "{err:?}"
    );
    assert!(msg.contains("sha256") && msg.contains("restore"), "{msg}");
    // Missing.
    std::fs::remove_file(&sampler).unwrap();
    let err = ModelRegistry::load(&dir.join("manifest.json"), 1, 0).unwrap_err();
    assert!(err.to_string().contains("does not exist"), "{err}");
    let err = ModelRegistry::load(&dir.join("no-manifest.json"), 1, 0).unwrap_err();
    assert!(matches!(err, LearnedError::Manifest { .. }), "{err:?}");
    std::fs::remove_dir_all(&dir).ok();
}
