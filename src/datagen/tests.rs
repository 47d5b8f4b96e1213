//! Tests of `datagen`: format, determinism, seed policy, path validity.

use super::npy::parse_header;
use super::*;
use crate::validate::segment_is_free;

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rrtformer-datagen-{}-{name}", std::process::id()))
}

fn config(dim: usize, scenes: u64, out: PathBuf) -> DatagenConfig {
    DatagenConfig {
        dim,
        scenes,
        first_seed: MIN_TRAINING_SEED,
        variety_fraction: None,
        hard_fraction: None,
        out,
        threads: 2,
        progress: false,
        guide: false,
    }
}

/// Reads a file, checks its header, returns (shape, data bytes).
fn load(dir: &Path, name: &str, descr: &str) -> (Vec<usize>, Vec<u8>) {
    let bytes = std::fs::read(dir.join(name)).unwrap();
    let h = parse_header(&bytes).unwrap_or_else(|| panic!("{name}: bad header"));
    assert_eq!(h.descr, descr, "{name}");
    assert!(!h.fortran_order);
    assert_eq!(h.data_offset % 64, 0);
    let data = bytes[h.data_offset..].to_vec();
    let elems: usize = h.shape.iter().product();
    let size = match descr {
        "|u1" => 1,
        "<f4" | "<i4" => 4,
        _ => 8,
    };
    assert_eq!(data.len(), elems * size, "{name}");
    (h.shape, data)
}

fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

fn i64s(b: &[u8]) -> Vec<i64> {
    b.chunks_exact(8)
        .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn i32s(b: &[u8]) -> Vec<i32> {
    b.chunks_exact(4)
        .map(|c| i32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Every check of the brief on one written folder; returns the scene count.
fn check_folder<const D: usize>(dir: &Path, model: [usize; D]) -> usize {
    let (mshape, maps) = load(dir, "maps.npy", "|u1");
    let n = mshape[0];
    let mut expect = vec![n];
    expect.extend(model.iter().rev());
    assert_eq!(mshape, expect);
    let (sshape, starts) = load(dir, "starts.npy", "<f4");
    let (_, goals) = load(dir, "goals.npy", "<f4");
    let (nshape, nodes) = load(dir, "nodes.npy", "<f4");
    let (oshape, offsets) = load(dir, "offsets.npy", "<i8");
    let (_, steps) = load(dir, "steps.npy", "<f4");
    let (_, sizes) = load(dir, "source_sizes.npy", "<i4");
    load(dir, "seeds.npy", "<u8");
    load(dir, "families.npy", "|u1");
    assert_eq!(sshape, vec![n, D]);
    assert_eq!(nshape[1], D);
    assert_eq!(oshape, vec![n + 1]);
    let (starts, goals, nodes) = (f32s(&starts), f32s(&goals), f32s(&nodes));
    let (offsets, steps, sizes) = (i64s(&offsets), f32s(&steps), i32s(&sizes));
    assert_eq!(offsets[0], 0);
    assert_eq!(offsets[n] as usize, nshape[0]);
    let cells: usize = model.iter().product();
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["format_version"], 1);
    assert_eq!(meta["count"], n);
    assert_eq!(meta["examples"], nshape[0] - n);
    for s in 0..n {
        let blocked: Vec<bool> = maps[s * cells..(s + 1) * cells]
            .iter()
            .map(|&b| b == 1)
            .collect();
        let grid = Grid::<D>::from_blocked(model, 1.0, [0.0; D], blocked).unwrap();
        let (lo, hi) = (offsets[s] as usize, offsets[s + 1] as usize);
        assert!(hi > lo + 1, "scene {s}: path of {} points", hi - lo);
        let pt = |i: usize| -> [f32; D] { nodes[i * D..(i + 1) * D].try_into().unwrap() };
        assert_eq!(&pt(lo)[..], &starts[s * D..(s + 1) * D]);
        assert_eq!(&pt(hi - 1)[..], &goals[s * D..(s + 1) * D]);
        let to_m = |p: [f32; D]| -> [f64; D] {
            let mut m = [0.0; D];
            for a in 0..D {
                assert!((0.0..=1.0).contains(&p[a]));
                m[a] = p[a] as f64 * model[a] as f64;
            }
            m
        };
        for i in lo..hi - 1 {
            let (a, b) = (pt(i), pt(i + 1));
            let mut src_d2 = 0.0;
            for ax in 0..D {
                let d = (b[ax] - a[ax]).abs() as f64;
                assert!(d <= steps[s * D + ax] as f64 + 1e-6, "scene {s} point {i}");
                src_d2 += (d * sizes[s * D + ax] as f64).powi(2);
            }
            // The step is 4 model cells, in source cells (never below 4).
            let step_cells = steps[s * D] as f64 * sizes[s * D] as f64;
            assert!(
                step_cells >= STEP_CELLS - 1e-3,
                "scene {s}: step {step_cells}"
            );
            assert!(src_d2.sqrt() <= step_cells + 1e-3, "scene {s} point {i}");
            assert!(
                segment_is_free(&grid, to_m(a), to_m(b)),
                "scene {s}: segment {i} not free on the model grid"
            );
        }
    }
    n
}

#[test]
fn refuses_evaluation_seeds_and_bad_arguments() {
    let mut c = config(2, 1, tmp("refuse"));
    c.first_seed = 999_999;
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    c.first_seed = 0;
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    c.first_seed = MIN_TRAINING_SEED;
    c.dim = 4;
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    c.dim = 2;
    c.variety_fraction = Some(1.5);
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    c.variety_fraction = Some(0.6);
    c.hard_fraction = Some(0.6);
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    c.hard_fraction = None;
    c.variety_fraction = None;
    c.first_seed = u64::MAX;
    assert!(matches!(run(&c), Err(DatagenError::Invalid(_))));
    assert!(!tmp("refuse").exists());
}

#[test]
fn mix_fractions_are_close_to_the_defaults() {
    let mix = Mix {
        variety: DEFAULT_VARIETY_2D,
        hard: DEFAULT_HARD_2D,
    };
    let fams: Vec<TrainFamily> = (MIN_TRAINING_SEED..MIN_TRAINING_SEED + 10_000)
        .map(|s| family_of::<2, Two>(s, mix))
        .collect();
    let v = fams.iter().filter(|&&f| f == TrainFamily::Variety).count();
    assert!((2300..2700).contains(&v), "{v}");
    let h = fams
        .iter()
        .filter(|f| matches!(f, TrainFamily::Hard(_)))
        .count();
    assert!((4300..4700).contains(&h), "{h}");
    // Every hard kind is drawn, in proportion to its weight.
    for &(kind, w) in Two::HARD {
        let n = fams
            .iter()
            .filter(|&&f| f == TrainFamily::Hard(kind))
            .count();
        let expect = 4500.0 * w / Two::HARD.iter().map(|k| k.1).sum::<f64>();
        assert!((n as f64 - expect).abs() < 0.25 * expect, "{kind}: {n}");
    }
    let only = |variety, hard| Mix { variety, hard };
    assert!((0..100).all(|s| family_of::<2, Two>(s, only(0.0, 0.0)) == TrainFamily::Paper));
    assert!((0..100).all(|s| family_of::<2, Two>(s, only(1.0, 0.0)) == TrainFamily::Variety));
    assert!((0..100).all(|s| matches!(
        family_of::<3, Three>(s, only(0.0, 1.0)),
        TrainFamily::Hard(_)
    )));
}

#[test]
fn hard_only_2d_paths_are_free_on_the_model_grid() {
    let dir = tmp("2d-hard");
    let mut c = config(2, 24, dir.clone());
    c.variety_fraction = Some(0.0);
    c.hard_fraction = Some(1.0);
    c.first_seed = 3_000_000;
    let s = run(&c).unwrap();
    assert!(s.count >= 18, "{:?}", s.meta["skipped"]);
    assert_eq!(check_folder::<2>(&dir, [100, 100]), s.count);
    let fam = s.meta["families"].as_object().unwrap();
    assert!(fam.len() >= 4, "{fam:?}");
    assert!(!fam.contains_key("paper2d") && !fam.contains_key("variety2d"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn two_d_files_are_valid_and_deterministic() {
    let (a, b) = (tmp("2d-a"), tmp("2d-b"));
    let sa = run(&config(2, 24, a.clone())).unwrap();
    let mut cb = config(2, 24, b.clone());
    cb.threads = 1;
    run(&cb).unwrap();
    for f in [
        "maps.npy",
        "starts.npy",
        "goals.npy",
        "nodes.npy",
        "offsets.npy",
        "seeds.npy",
        "families.npy",
        "source_sizes.npy",
        "steps.npy",
        "meta.json",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let n = check_folder::<2>(&a, [100, 100]);
    assert_eq!(n, sa.count);
    let fam = &sa.meta["families"];
    assert!(fam["paper2d"].as_u64().unwrap() > 0 && fam["variety2d"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&a).ok();
    std::fs::remove_dir_all(&b).ok();
}

#[test]
fn variety_only_2d_paths_are_free_on_the_model_grid() {
    let dir = tmp("2d-variety");
    let mut c = config(2, 30, dir.clone());
    c.variety_fraction = Some(1.0);
    c.hard_fraction = Some(0.0);
    c.first_seed = 2_000_000;
    let s = run(&c).unwrap();
    assert!(s.count >= 25, "{:?}", s.meta["skipped"]);
    assert_eq!(check_folder::<2>(&dir, [100, 100]), s.count);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn three_d_files_are_valid() {
    let dir = tmp("3d");
    let mut c = config(3, 6, dir.clone());
    c.variety_fraction = Some(0.5);
    let s = run(&c).unwrap();
    assert!(s.count >= 5);
    assert_eq!(check_folder::<3>(&dir, [50, 50, 50]), s.count);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resample_spacing_and_goal() {
    let model = Grid::<2>::empty([100, 100], 1.0, [0.0; 2]).unwrap();
    let poly = [[10.5, 10.5], [20.5, 10.5], [20.5, 13.5]];
    let (pts, corners) = resample(&poly, 4.0, [100, 100], &model).unwrap();
    assert_eq!(corners, 0);
    // Arc lengths 0, 4, 8, 12 (= (20.5, 12.5)), goal at 13.
    assert_eq!(pts.len(), 5);
    assert!((pts[3][0] - 0.205).abs() < 1e-6 && (pts[3][1] - 0.125).abs() < 1e-6);
    assert_eq!(pts[4], [0.205, 0.135]);
    // A blocked cell just inside the corner forces the corner in.
    let mut g = model.clone();
    g.set_blocked([19, 11], true);
    let (pts, corners) = resample(&poly, 4.0, [100, 100], &g).unwrap();
    assert_eq!(corners, 1);
    assert!(pts.contains(&[0.205, 0.105]));
}
