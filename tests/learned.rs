//! The learned sampler against the ONNX Runtime library fetched by
//! `bash scripts/fetch_onnxruntime.sh` and the smoke-test models in
//! `tests/fixtures/learned/` (trained on synthetic data: they prove the
//! pipeline, not planning quality).

mod common;

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use rand::SeedableRng;
use rrtformer::engine::free_volume;
use rrtformer::learned::{
    init_runtime, resample_occupancy, Guide, LearnedError, LearnedModel, LearnedSampler,
    LearnedSamplerConfig, GUIDE_CLIP,
};
use rrtformer::map::Grid;
use rrtformer::planning::{
    self, Bounds, GridChecker, PathLength, PlannerRng, Point, Problem, RrtStarConfig,
    SampleContext, Sampler, Termination, Tree,
};
use rrtformer::validate::validate_path;
use serde_json::Value;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/learned")
}

/// Loads ONNX Runtime; when it is missing (a fresh clone), the tests'
/// helper runs `bash scripts/fetch_onnxruntime.sh` once first, so that plain
/// `cargo test --release` works. CI runs the script before the tests.
fn runtime() -> PathBuf {
    common::ensure_onnxruntime()
}

fn model(name: &str) -> Arc<LearnedModel> {
    static M2: OnceLock<Arc<LearnedModel>> = OnceLock::new();
    static M3: OnceLock<Arc<LearnedModel>> = OnceLock::new();
    let cell = if name == "rrtformer2d" { &M2 } else { &M3 };
    cell.get_or_init(|| {
        runtime();
        Arc::new(LearnedModel::load(&fixtures(), name).expect("fixture model loads"))
    })
    .clone()
}

#[test]
fn runtime_initialises_from_the_fetched_library() {
    let path = runtime();
    assert!(path.is_file(), "{}", path.display());
    // Idempotent.
    assert_eq!(init_runtime(None).unwrap(), path);
}

#[test]
fn missing_library_is_a_clear_error() {
    let missing = Path::new("/nonexistent/libonnxruntime.so.1.31.1");
    let err = init_runtime(Some(missing)).unwrap_err();
    assert!(
        matches!(&err, LearnedError::RuntimeNotFound { searched } if searched == &vec![missing.to_path_buf()]),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("bash scripts/fetch_onnxruntime.sh"), "{msg}");
    assert!(
        msg.contains("/nonexistent/libonnxruntime.so.1.31.1"),
        "{msg}"
    );
}

#[test]
fn missing_or_corrupt_model_files_are_clear_errors() {
    runtime();
    let err = LearnedModel::load(&fixtures(), "no_such_model").unwrap_err();
    assert!(
        matches!(&err, LearnedError::ModelFile { path, .. }
        if path.ends_with("no_such_model.encoder.onnx")),
        "{err:?}"
    );
    assert!(err.to_string().contains("does not exist"), "{err}");

    let dir = std::env::temp_dir().join(format!("rrtformer-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = PlannerRng::seed_from_u64(9);
    let junk: Vec<u8> = (0..4096)
        .map(|_| rand::Rng::random::<u8>(&mut rng))
        .collect();
    std::fs::write(dir.join("junk.encoder.onnx"), &junk).unwrap();
    std::fs::write(dir.join("junk.sampler.onnx"), &junk).unwrap();
    let err = LearnedModel::load(&dir, "junk").unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        matches!(&err, LearnedError::ModelFile { path, .. }
        if path.ends_with("junk.encoder.onnx")),
        "{err:?}"
    );

    let err =
        LearnedModel::from_manifest(&fixtures().join("manifest.json"), "nope", 1).unwrap_err();
    assert!(matches!(err, LearnedError::Manifest { .. }), "{err:?}");
}

fn floats(v: &Value) -> Vec<f32> {
    match v {
        Value::Array(a) => a.iter().flat_map(floats).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap() as f32],
        _ => panic!("not a number array: {v}"),
    }
}

fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

fn check_golden(name: &str) {
    check_golden_with(&model(name), &fixtures(), name);
}

fn check_golden_with(m: &LearnedModel, dir: &Path, name: &str) {
    let g: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("golden_{name}.json"))).unwrap(),
    )
    .unwrap();
    let tol = g["tolerance"].as_f64().unwrap() as f32;
    let cells: usize = m.info().model_size.iter().product();
    let mut occ = vec![0.0f32; cells];
    for i in g["occupancy"]["blocked_flat_indices"].as_array().unwrap() {
        occ[i.as_u64().unwrap() as usize] = 1.0;
    }
    // A guided model's second channel: the service's own guide must equal
    // the one the golden outputs were computed with.
    assert_eq!(m.info().guided, g.get("guide").is_some(), "{name}");
    if let Some(guide) = g.get("guide") {
        // As f64, like the exporter's (0.9 as f32 falls in the next cell).
        let goal: Vec<f64> = guide["goal"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let ours = Guide::compute(&occ, &m.info().model_size, &goal);
        assert!(max_diff(ours.values(), &floats(&guide["values"])) < 1e-5);
        occ.extend_from_slice(ours.values());
    }
    let f = m.encode(&occ).unwrap();
    let shape: Vec<usize> = g["features"]["shape"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(f.shape, shape);
    let first = floats(&g["features"]["first_32"]);
    assert!(max_diff(&f.data[..32], &first) < tol);
    let n = f.data.len() as f64;
    let sum: f64 = f.data.iter().map(|&v| v as f64).sum();
    let abs_sum: f64 = f.data.iter().map(|&v| (v as f64).abs()).sum();
    assert!(
        (sum - g["features"]["sum"].as_f64().unwrap()).abs() < tol as f64 * n.sqrt(),
        "{sum}"
    );
    assert!((abs_sum - g["features"]["abs_sum"].as_f64().unwrap()).abs() < tol as f64 * n.sqrt());

    let si = &g["sampler_inputs"];
    let d = m.info().dim;
    let rows = si["mask"].as_array().unwrap().len();
    let out = &g["outputs"];
    for b in 0..rows {
        // Row b exactly as exported, padding included (the mask must hide it).
        let tokens = floats(&si["tokens"][b]);
        let mask = floats(&si["mask"][b]);
        let mix = m
            .sample_params(
                &f,
                &tokens,
                &mask,
                &floats(&si["start"][b]),
                &floats(&si["goal"][b]),
            )
            .unwrap();
        assert_eq!(mix.components(), m.info().n_components);
        assert!(
            max_diff(&mix.logits, &floats(&out["logits"][b])) < tol,
            "{name} row {b} logits"
        );
        assert!(
            max_diff(&mix.means, &floats(&out["means"][b])) < tol,
            "{name} row {b} means"
        );
        assert!(
            max_diff(&mix.log_stds, &floats(&out["log_stds"][b])) < tol,
            "{name} row {b} log_stds"
        );
        // Without the padding: the same prediction.
        let real = mask.iter().filter(|&&v| v == 1.0).count();
        let short = m
            .sample_params(
                &f,
                &tokens[..real * d],
                &mask[..real],
                &floats(&si["start"][b]),
                &floats(&si["goal"][b]),
            )
            .unwrap();
        assert!(max_diff(&short.logits, &mix.logits) < tol);
    }
}

#[test]
fn smoke_model_2d_reproduces_its_golden_outputs() {
    check_golden("rrtformer2d");
}

#[test]
fn smoke_model_3d_reproduces_its_golden_outputs() {
    check_golden("rrtformer3d");
}

/// The trained model committed under `models/` loads and reproduces the
/// PyTorch outputs stored at export time.
#[test]
fn committed_2d_model_reproduces_its_golden_outputs() {
    runtime();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let m = LearnedModel::load(&dir, "rrtformer2d").expect("committed model loads");
    assert_eq!(m.info().dim, 2);
    check_golden_with(&m, &dir, "rrtformer2d");
}

#[test]
fn committed_3d_model_reproduces_its_golden_outputs() {
    runtime();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let m = LearnedModel::load(&dir, "rrtformer3d").expect("committed model loads");
    assert_eq!(
        (m.info().dim, m.info().model_size.clone()),
        (3, vec![50, 50, 50])
    );
    check_golden_with(&m, &dir, "rrtformer3d");
}

/// The graphs the service runs (`<name>.sampler.compact.onnx`, rebuilt by
/// `models/training/compact.py` with fused operators and folded constants,
/// and the 3D encoder with its centring folded) compute what the exported
/// graphs do: the features of a random map, and random branches of every
/// length with junk in the padding.
fn check_compact_against_exported(name: &str) {
    use rand::{Rng, SeedableRng};
    runtime();
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let exported = LearnedModel::load_exported(&models, name).unwrap();
    let compact = LearnedModel::load(&models, name).unwrap();
    assert_ne!(
        exported.info().sampler_sha256,
        compact.info().sampler_sha256,
        "the manifest names the compact graph"
    );

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let info = compact.info();
    let (d, cells) = (info.dim, info.model_size.iter().product::<usize>());
    let channels = if info.guided { 2 } else { 1 };
    let occ: Vec<f32> = (0..cells * channels)
        .map(|i| {
            if i < cells {
                f32::from(rng.random_bool(0.2))
            } else {
                rng.random::<f32>()
            }
        })
        .collect();
    // The 3D encoder has its input centring folded into the first
    // convolution (the 2D one is the exported graph itself).
    let features = compact.encode(&occ).unwrap();
    let reference = exported.encode(&occ).unwrap();
    assert_eq!(features.shape, reference.shape);
    assert!(
        max_diff(&features.data, &reference.data) < 1e-4,
        "{name} encoder"
    );
    let mut worst = 0.0f32;
    for l in 1..=info.max_nodes {
        for real in [1, l.div_ceil(2), l] {
            let tokens: Vec<f32> = (0..l * d).map(|_| rng.random_range(-0.05..1.05)).collect();
            let mask: Vec<f32> = (0..l).map(|i| f32::from(i < real)).collect();
            let start: Vec<f32> = (0..d).map(|_| rng.random()).collect();
            let goal: Vec<f32> = (0..d).map(|_| rng.random()).collect();
            let a = exported
                .sample_params(&features, &tokens, &mask, &start, &goal)
                .unwrap();
            let b = compact
                .sample_params(&features, &tokens, &mask, &start, &goal)
                .unwrap();
            assert_eq!((a.horizon, a.dim), (b.horizon, b.dim));
            worst = worst
                .max(max_diff(&a.logits, &b.logits))
                .max(max_diff(&a.means, &b.means))
                .max(max_diff(&a.log_stds, &b.log_stds));
        }
    }
    assert!(
        worst < 1e-4,
        "{name}: compact and exported graphs differ by {worst}"
    );
}

#[test]
fn the_compact_2d_sampler_graph_computes_what_the_exported_one_does() {
    check_compact_against_exported("rrtformer2d");
}

#[test]
fn the_compact_3d_sampler_graph_computes_what_the_exported_one_does() {
    check_compact_against_exported("rrtformer3d");
}

#[test]
fn model_info_comes_from_the_manifest() {
    let m = model("rrtformer2d");
    let i = m.info();
    assert_eq!(
        (i.dim, i.model_size.clone(), i.max_nodes, i.n_components),
        (2, vec![100, 100], 16, 6)
    );
    assert!((i.step - 0.04).abs() < 1e-12);
    let m =
        LearnedModel::from_manifest(&fixtures().join("manifest.json"), "rrtformer3d", 2).unwrap();
    assert_eq!(m.info().model_size, vec![50, 50, 50]);
}

#[test]
fn wrong_input_sizes_are_errors_not_panics() {
    let m = model("rrtformer2d");
    assert!(matches!(m.encode(&[0.0; 10]), Err(LearnedError::Shape(_))));
    let f = m.encode(&vec![0.0; 100 * 100]).unwrap();
    assert!(matches!(
        m.sample_params(&f, &[0.1], &[1.0], &[0.1, 0.1], &[0.9, 0.9]),
        Err(LearnedError::Shape(_))
    ));
    assert!(matches!(
        m.sample_params(&f, &[], &[], &[0.1, 0.1], &[0.9, 0.9]),
        Err(LearnedError::Shape(_))
    ));
}

/// An open 100 × 100 map of 1 m cells and its sampling bounds.
fn open_map() -> (Grid<2>, Bounds<2>) {
    let grid = Grid::<2>::empty([100, 100], 1.0, [0.0, 0.0]).unwrap();
    let (lo, hi) = grid.world_bounds();
    (grid, Bounds::new(lo, hi))
}

fn ctx<'a>(bounds: &'a Bounds<2>, tree: &'a Tree<2>, goal: Point<2>) -> SampleContext<'a, 2> {
    SampleContext {
        bounds,
        start: tree.pos(0),
        goal,
        best_cost: None,
        tree,
        iteration: 0,
    }
}

#[test]
fn learned_sampler_gives_finite_in_bounds_samples_and_caches_predictions() {
    let (grid, bounds) = open_map();
    let mut tree = Tree::<2>::new(Point::<2>::new(5.0, 5.0));
    let goal = Point::<2>::new(90.0, 90.0);
    // Synchronous inference and no back-off: this checks how draws are
    // served, on a tree that never grows (no progress, by design).
    let config = LearnedSamplerConfig {
        uniform_ratio: 0.1,
        inference_lag: 0,
        max_unproductive_calls: 0,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::new(model("rrtformer2d"), &grid, &goal, config).unwrap();
    assert_eq!(s.stats().encoder_calls, 1);
    let mut rng = PlannerRng::seed_from_u64(1);
    for _ in 0..500 {
        let p = s.sample(&ctx(&bounds, &tree, goal), &mut rng);
        assert!(
            p.iter().all(|v| v.is_finite()) && bounds.contains(&p),
            "{p}"
        );
    }
    let st = s.stats().clone();
    assert_eq!(st.learned_samples + st.uniform_samples, 500);
    assert!(
        st.uniform_samples > 20 && st.uniform_samples < 100,
        "{st:?}"
    );
    assert_eq!(st.fallbacks, 0, "{st:?}");
    // The nearest node never changed: one model call served every draw.
    assert_eq!(st.inference_calls, 1, "{st:?}");
    // A new nearest node within the reuse radius (2 steps = 8 cells) reuses
    // the prediction ...
    tree.add(Point::<2>::new(8.0, 8.0), 0);
    let mut rng = PlannerRng::seed_from_u64(2);
    for _ in 0..20 {
        s.sample(&ctx(&bounds, &tree, goal), &mut rng);
    }
    assert_eq!(s.stats().inference_calls, 1, "{:?}", s.stats());
    // ... one beyond it runs the model once more (3 draws: fewer than the
    // 4 failures that make a node a dead end; the tree is static here, so
    // every learned draw "fails").
    tree.add(Point::<2>::new(20.0, 20.0), 1);
    let before = s.stats().learned_samples;
    let mut drawn = 0;
    while s.stats().learned_samples < before + 3 && drawn < 200 {
        s.sample(&ctx(&bounds, &tree, goal), &mut rng);
        drawn += 1;
    }
    assert_eq!(s.stats().inference_calls, 2, "{:?}", s.stats());
    // Draws from (20, 20) keep failing: it becomes a dead end, and so does
    // (8, 8); the root (never a dead end) is used again, far from the last
    // prediction's anchor, so the model runs a third time.
    for _ in 0..40 {
        s.sample(&ctx(&bounds, &tree, goal), &mut rng);
    }
    assert_eq!(s.stats().dead_ends, 2, "{:?}", s.stats());
    assert_eq!(s.stats().inference_calls, 3, "{:?}", s.stats());
}

#[test]
fn the_field_towards_the_tree_gives_way_to_the_whole_one_with_the_first_reply() {
    let (grid, bounds) = open_map();
    // A tree (its root) near the goal: the first draw's field ends about
    // 30 cells from the goal, far short of the opposite corner.
    let tree = Tree::<2>::new(Point::<2>::new(80.5, 80.5));
    let goal = Point::<2>::new(90.5, 90.5);
    let occupancy = resample_occupancy(&grid, &[100, 100]);
    let goal_n = vec![0.905, 0.905];
    let m = model("rrtformer2d");
    let (occ, g, encoder) = (occupancy.clone(), goal_n.clone(), m.clone());
    // What the registry's job does on the inference thread: the encoder,
    // and the whole field with it.
    let encode = move || -> Result<_, LearnedError> {
        let features = encoder.encode(&occ)?;
        let whole = Guide::compute(&occ, &[100, 100], &g);
        Ok((Arc::new(features), Some(Arc::new(whole))))
    };
    let config = LearnedSamplerConfig {
        inference_lag: 10,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::with_deferred_features(m, encode, &grid, config)
        .unwrap()
        .with_guide_towards_tree(occupancy, goal_n);
    let (corner, root) = ([0.005, 0.005], [0.805, 0.805]);
    let mut rng = PlannerRng::seed_from_u64(3);
    let mut sample_at = |s: &mut LearnedSampler<2>, iteration: u64| {
        let c = SampleContext {
            iteration,
            ..ctx(&bounds, &tree, goal)
        };
        s.sample(&c, &mut rng);
    };
    sample_at(&mut s, 0);
    let partial = s.guide().expect("the first draw computes a field");
    let at_root = partial.at(&root);
    assert!(at_root < GUIDE_CLIP, "the tree's cell is reached");
    assert_eq!(partial.at(&corner), GUIDE_CLIP, "the far corner is not");
    assert!(s.stats().guide_time > std::time::Duration::ZERO);
    for iteration in 1..200 {
        sample_at(&mut s, iteration);
    }
    assert!(s.stats().inference_calls >= 1, "{:?}", s.stats());
    let whole = s.guide().expect("a field");
    assert!(
        whole.at(&corner) < GUIDE_CLIP,
        "the whole field replaced it"
    );
    assert_eq!(whole.at(&root), at_root, "the same value where both reach");
}

#[test]
fn uniform_ratio_one_makes_no_inference_calls() {
    let (grid, bounds) = open_map();
    let tree = Tree::<2>::new(Point::<2>::new(5.0, 5.0));
    let mut s = LearnedSampler::new(
        model("rrtformer2d"),
        &grid,
        &Point::<2>::new(90.0, 90.0),
        LearnedSamplerConfig {
            uniform_ratio: 1.0,
            ..LearnedSamplerConfig::default()
        },
    )
    .unwrap();
    let mut rng = PlannerRng::seed_from_u64(3);
    for _ in 0..200 {
        let p = s.sample(&ctx(&bounds, &tree, Point::<2>::new(90.0, 90.0)), &mut rng);
        assert!(bounds.contains(&p));
    }
    assert_eq!(s.stats().inference_calls, 0);
    assert_eq!(s.stats().uniform_samples, 200);
}

#[test]
fn after_the_first_solution_samples_are_uniform_unless_asked_otherwise() {
    let (grid, bounds) = open_map();
    let tree = Tree::<2>::new(Point::<2>::new(5.0, 5.0));
    let solved = |tree| SampleContext {
        best_cost: Some(150.0),
        ..ctx(&bounds, tree, Point::<2>::new(90.0, 90.0))
    };
    let mut s = LearnedSampler::new(
        model("rrtformer2d"),
        &grid,
        &Point::<2>::new(90.0, 90.0),
        LearnedSamplerConfig::default(),
    )
    .unwrap();
    let mut rng = PlannerRng::seed_from_u64(5);
    for _ in 0..100 {
        s.sample(&solved(&tree), &mut rng);
    }
    assert_eq!(s.stats().learned_samples, 0);
    assert_eq!(s.stats().uniform_samples, 100);
    assert_eq!(s.stats().inference_calls, 0);
    let config = LearnedSamplerConfig {
        learned_after_solution: true,
        inference_lag: 0,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::new(
        model("rrtformer2d"),
        &grid,
        &Point::<2>::new(90.0, 90.0),
        config,
    )
    .unwrap();
    for _ in 0..100 {
        s.sample(&solved(&tree), &mut rng);
    }
    assert!(s.stats().learned_samples > 20, "{:?}", s.stats());
}

#[test]
fn concurrent_inference_is_used_after_its_lag_and_is_deterministic() {
    let (grid, bounds) = open_map();
    let tree = Tree::<2>::new(Point::<2>::new(5.0, 5.0));
    let goal = Point::<2>::new(90.0, 90.0);
    let lag = 40;
    let run = || {
        let config = LearnedSamplerConfig {
            uniform_ratio: 0.0,
            inference_lag: lag,
            ..LearnedSamplerConfig::default()
        };
        let mut s = LearnedSampler::new(model("rrtformer2d"), &grid, &goal, config).unwrap();
        let mut rng = PlannerRng::seed_from_u64(3);
        let mut samples = Vec::new();
        for i in 0..200u64 {
            let c = SampleContext {
                iteration: i,
                ..ctx(&bounds, &tree, goal)
            };
            samples.push(s.sample(&c, &mut rng));
            if i < lag {
                // Until the first request is due, every draw is uniform.
                assert_eq!(s.stats().learned_samples, 0, "iteration {i}");
            }
        }
        (samples, s.stats().clone())
    };
    let (a, st) = run();
    assert!(st.inference_calls > 0 && st.learned_samples > 0, "{st:?}");
    assert!(st.last_error.is_none(), "{st:?}");
    // Timing decides nothing: the same seed gives the same samples.
    let (b, _) = run();
    assert_eq!(a, b);
}

#[test]
fn the_model_pauses_when_the_tree_makes_no_progress() {
    // A tree that never grows: every check finds no progress, so after
    // max_unproductive_calls checks the learned draws go uniform.
    let (grid, bounds) = open_map();
    let tree = Tree::<2>::new(Point::<2>::new(5.0, 5.0));
    let goal = Point::<2>::new(90.0, 90.0);
    let config = LearnedSamplerConfig {
        uniform_ratio: 0.0,
        inference_lag: 0,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::new(model("rrtformer2d"), &grid, &goal, config.clone()).unwrap();
    let mut rng = PlannerRng::seed_from_u64(4);
    for _ in 0..1_000 {
        s.sample(&ctx(&bounds, &tree, goal), &mut rng);
    }
    let st = s.stats();
    assert!(st.stalls >= 1, "{st:?}");
    assert!(
        st.uniform_samples >= u64::from(config.stall_pause),
        "{st:?}"
    );
    // Off: it never pauses.
    let off = LearnedSamplerConfig {
        max_unproductive_calls: 0,
        ..config
    };
    let mut s = LearnedSampler::new(model("rrtformer2d"), &grid, &goal, off).unwrap();
    for _ in 0..1_000 {
        s.sample(&ctx(&bounds, &tree, goal), &mut rng);
    }
    assert_eq!(
        (s.stats().stalls, s.stats().uniform_samples),
        (0, 0),
        "{:?}",
        s.stats()
    );
}

#[test]
fn dimension_mismatch_is_an_error() {
    let grid = Grid::<3>::empty([10, 10, 10], 1.0, [0.0; 3]).unwrap();
    let goal = Point::<3>::new(9.0, 9.0, 9.0);
    let err = LearnedSampler::new(
        model("rrtformer2d"),
        &grid,
        &goal,
        LearnedSamplerConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(err, LearnedError::Shape(_)), "{err:?}");
}

#[test]
fn learned_sampler_plans_a_valid_path_on_a_small_map() {
    // 60 × 40 cells at 0.5 m (resampled to the model's 100 × 100), a wall
    // with a gap.
    let mut grid = Grid::<2>::empty([60, 40], 0.5, [0.0, 0.0]).unwrap();
    for y in 0..30 {
        grid.set_blocked([30, y], true);
        grid.set_blocked([31, y], true);
    }
    let (lo, hi) = grid.world_bounds();
    let (start, goal) = ([2.0, 2.0], [28.0, 3.0]);
    let problem = Problem {
        start: Point::<2>::from(start),
        goal: Point::<2>::from(goal),
        bounds: Bounds::new(lo, hi),
        free_volume: free_volume(&grid),
        objective: PathLength,
    };
    // Synchronous inference: the map is easy enough to be solved before a
    // concurrent request would come due.
    let config = LearnedSamplerConfig {
        inference_lag: 0,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::new(model("rrtformer2d"), &grid, &problem.goal, config).unwrap();
    let out = planning::plan(
        &problem,
        &GridChecker::new(&grid),
        &mut s,
        &RrtStarConfig::new(2.0),
        &Termination::default().with_max_iterations(Some(3000)),
        &mut PlannerRng::seed_from_u64(11),
    );
    assert!(out.solved(), "{:?}", s.stats());
    let path: Vec<[f64; 2]> = out.path.iter().map(|p| (*p).into()).collect();
    validate_path(&grid, start, goal, &path, out.cost.unwrap()).unwrap();
    let st = s.stats();
    assert!(st.learned_samples > 0 && st.inference_calls > 0, "{st:?}");
    assert!(
        st.inference_calls < st.learned_samples,
        "predictions are reused: {st:?}"
    );
    eprintln!(
        "plan with the learned sampler: cost {:.2}, {st:?}",
        out.cost.unwrap()
    );
}

/// Not a benchmark: prints batch-1 latencies of the committed models on
/// this machine (one intra-op thread).
/// `cargo test --release --test learned latency -- --nocapture`.
#[test]
fn latency_report() {
    runtime();
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/manifest.json");
    for (name, l) in [
        ("rrtformer2d", 16usize),
        ("rrtformer2d", 8),
        ("rrtformer3d", 16),
    ] {
        let m = LearnedModel::from_manifest(&manifest, name, 1).expect("committed model");
        let d = m.info().dim;
        // A guided model's encoder takes the guide as a second channel.
        let channels = if m.info().guided { 2 } else { 1 };
        let cells: usize = m.info().model_size.iter().product();
        let occ = vec![0.0f32; channels * cells];
        let median = |f: &mut dyn FnMut(), reps: usize| {
            for _ in 0..3 {
                f();
            }
            let mut ts: Vec<f64> = (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            ts.sort_by(f64::total_cmp);
            ts[reps / 2]
        };
        let feats = m.encode(&occ).unwrap();
        let enc = median(&mut || drop(m.encode(&occ).unwrap()), 20);
        let tokens: Vec<f32> = (0..l * d).map(|i| 0.1 + 0.01 * (i / d) as f32).collect();
        let mask = vec![1.0; l];
        let (st, go) = (vec![0.1; d], vec![0.9; d]);
        let smp = median(
            &mut || drop(m.sample_params(&feats, &tokens, &mask, &st, &go).unwrap()),
            100,
        );
        eprintln!("{name}: encoder {enc:.3} ms, sampler (L = {l}) {smp:.3} ms (median, batch 1, 1 thread)");
    }
    let g = Grid::<2>::empty([200, 200], 0.5, [0.0, 0.0]).unwrap();
    assert_eq!(resample_occupancy(&g, &[100, 100]).len(), 10_000);
}

/// The committed 2D model, shared by the tests that need a guided model.
fn committed_2d() -> Arc<LearnedModel> {
    static M: OnceLock<Arc<LearnedModel>> = OnceLock::new();
    M.get_or_init(|| {
        runtime();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
        Arc::new(LearnedModel::load(&dir, "rrtformer2d").expect("committed model loads"))
    })
    .clone()
}

#[test]
fn a_guided_model_extends_the_node_nearest_by_the_guide_not_by_the_straight_line() {
    let m = committed_2d();
    assert!(m.info().guided, "the shipped 2D model reads the guide");
    // A wall at x = 50..52 from y = 0 to y = 89: the way from the lower
    // left to the lower right goes over the top. Node A (46, 10) is nearer
    // the goal in a straight line but behind the wall; node B (35, 85) is
    // nearer along the way.
    let mut grid = Grid::<2>::empty([100, 100], 1.0, [0.0, 0.0]).unwrap();
    for y in 0..90 {
        for x in 50..52 {
            grid.set_blocked([x, y], true);
        }
    }
    let (lo, hi) = grid.world_bounds();
    let bounds = Bounds::new(lo, hi);
    let goal = Point::<2>::new(90.0, 10.0);
    let mut tree = Tree::<2>::new(Point::<2>::new(10.0, 10.0));
    let a = Point::<2>::new(46.0, 10.0);
    let b = Point::<2>::new(35.0, 85.0);
    tree.add(a, 0);
    tree.add(b, 0);
    let config = LearnedSamplerConfig {
        uniform_ratio: 0.0,
        inference_lag: 0,
        ..LearnedSamplerConfig::default()
    };
    let mut s = LearnedSampler::new(m, &grid, &goal, config).unwrap();
    let mut rng = PlannerRng::seed_from_u64(9);
    let p = s.sample(&ctx(&bounds, &tree, goal), &mut rng);
    // A draw is about one step (4 cells) from the node it extends.
    assert!(
        (p - b).norm() < (p - a).norm() && (p - b).norm() < 12.0,
        "drew {p} (A {a}, B {b})"
    );
    assert_eq!(s.stats().learned_samples, 1, "{:?}", s.stats());
}
