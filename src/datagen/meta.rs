//! `meta.json` of a `datagen` folder: the mix, the counts, the conventions
//! and what each file holds.

use std::collections::BTreeMap;

use super::{
    family_code, family_name, variety, DatagenConfig, Dim, Mix, TrainFamily, FORMAT_VERSION,
    STEP_CELLS,
};

/// What one run wrote and dropped.
pub(super) struct Counts<'a> {
    pub count: usize,
    pub nodes: usize,
    pub family_counts: &'a BTreeMap<&'static str, usize>,
    pub skipped: &'a BTreeMap<&'static str, usize>,
    pub replanned: usize,
    pub corners: usize,
}

/// The `meta.json` object of a run.
pub(super) fn describe<const D: usize, K: Dim<D>>(
    config: &DatagenConfig,
    mix: Mix,
    counts: Counts<'_>,
) -> serde_json::Value {
    let Counts {
        count,
        nodes: m,
        family_counts,
        skipped,
        replanned,
        corners,
    } = counts;
    let model: Vec<usize> = K::MODEL.to_vec();
    let step_native: Vec<f64> = K::MODEL.iter().map(|&s| STEP_CELLS / s as f64).collect();
    let params = K::params();
    let paper_desc = if D == 2 {
        "paper2d benchmark generator (BENCHMARK.md): 100x100, 16-20 circles r in [0, 12], \
         start/goal clearance >= 2, distance >= 50"
    } else {
        "paper3d benchmark generator (BENCHMARK.md): 50^3, 6-10 spheres r in [8, 12], \
         start/goal clearance >= 2, distance >= 40"
    };
    let variety_desc = format!(
        "{}: circles/spheres (45 %) and axis-aligned boxes (55 %); size classes small/medium/large \
         (50/35/15 %) with radius or half-extent {:?} cells at model size, scaled by the map's \
         smallest side; {}-{} obstacles per model-size area, scaled by area; map size = model size \
         with p = {}, else {}-{} cells per axis (independently, non-square); start/goal clearance \
         >= {}, distance >= {} x diagonal, A*-solvable; resampled to the model grid conservatively",
        K::VARIETY_NAME,
        params.classes,
        params.count.0,
        params.count.1,
        variety::NATIVE_SIZE_FRACTION,
        params.size_range.0,
        params.size_range.1,
        params.min_clearance,
        params.min_distance_fraction
    );
    let mut codes = serde_json::Map::new();
    for f in [TrainFamily::Paper, TrainFamily::Variety]
        .into_iter()
        .chain(K::HARD.iter().map(|k| TrainFamily::Hard(k.0)))
    {
        codes.insert(
            family_code::<D, K>(f).to_string(),
            family_name::<D, K>(f).into(),
        );
    }
    let hard_weights: serde_json::Map<String, serde_json::Value> = K::HARD
        .iter()
        .map(|&(k, w)| (k.name().to_string(), w.into()))
        .collect();
    serde_json::json!({
        "format_version": FORMAT_VERSION,
        "dim": D,
        "model_size": model,
        "count": count,
        "seeds_tried": config.scenes,
        "first_seed": config.first_seed,
        "mix": {
            K::PAPER_NAME: {"fraction": 1.0 - mix.variety - mix.hard, "description": paper_desc},
            K::VARIETY_NAME: {"fraction": mix.variety, "description": variety_desc},
            "hard": {
                "fraction": mix.hard,
                "weights": hard_weights,
                "description": "the benchmark's hard-family generators (scenes::hard, \
                                scenes::indoor) on training seeds, in cell units",
            },
            "selection": "u = splitmix64(seed ^ b\"dgmix\") / 2^64: variety when u < variety, \
                          hard when u < variety + hard (kind by splitmix64(seed ^ b\"dghard\") \
                          over the weights), paper otherwise",
        },
        "family_codes": codes,
        "families": family_counts,
        "skipped": skipped,
        "replanned_on_model_grid": replanned,
        "corner_points_inserted": corners,
        "step_cells": STEP_CELLS,
        "step_normalised": step_native,
        "step_note": "step_normalised is 4 cells at the model size; per-scene steps (4 model \
                      cells on the largest axis, at least 4 source cells, / source size per \
                      axis) are in steps.npy",
        "normalisation": "cell coordinates / model size, x first",
        "map_resampling": "model cell blocked iff any source cell it overlaps is blocked",
        "path_planner": "lazy theta* + string pulling",
        "path_resampling": "arc length 0, s, 2s, ... (s = the scene's step), exact goal last; polyline \
                            vertices inserted where a chord is not free on the model grid",
        "nodes": m,
        "examples": m - count,
        "files": {
            "maps.npy": "uint8 [N, H, W] (2D, [n, y, x]) or [N, Z, Y, X] (3D); 1 = blocked",
            "starts.npy": "float32 [N, D]", "goals.npy": "float32 [N, D]",
            "nodes.npy": "float32 [M, D], paths concatenated",
            "offsets.npy": "int64 [N + 1], path n = nodes[offsets[n]:offsets[n+1]]",
            "seeds.npy": "uint64 [N]",
            "families.npy": "uint8 [N], 0 = paper, 1 = variety, 2+ = hard kinds (family_codes)",
            "source_sizes.npy": "int32 [N, D] source map size, x first",
            "steps.npy": "float32 [N, D] step in normalised units",
        },
    })
}
