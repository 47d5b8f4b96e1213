//! `rrtformer datagen`: training sets for the learned (RRT*former) sampler.
//!
//! # Scenes and seeds
//! Scene `i` uses seed `first_seed + i`; `first_seed` must be ≥
//! [`MIN_TRAINING_SEED`] (1,000,000) so no evaluation seed (0–499,
//! `BENCHMARK.md`) is ever used. Which generator a seed goes to is a pure
//! function of the seed ([`family_of`]: a SplitMix64 hash of `seed ^
//! SALT_MIX` compared with the variety fraction), so a scene depends on its
//! seed alone.
//!
//! # The mix (defaults)
//! - 2D (model grid 100×100): 30 % `paper2d` (the benchmark generator, 16–20
//!   circles on 100×100), 25 % `variety2d` (circles and axis-aligned
//!   rectangles, small/medium/large size classes, 8–28 obstacles per
//!   100×100 area, map sizes 64–160 cells per axis, non-square; 25 % of them
//!   at 100×100), see [`variety`], and 45 % hard kinds, the generators of the
//!   benchmark's hard families on training seeds ([`Dim::HARD`]: narrow gaps,
//!   U-traps around the start and the goal, rooms with doors, warehouse
//!   aisles, mazes, large maps).
//! - 3D (model grid 50×50×50): 40 % `paper3d` (6–10 spheres on 50³), 30 %
//!   `variety3d` (spheres and boxes, 40–64 cells per axis; 25 % at 50³), 30 %
//!   `gaps3d` (slabs with narrow holes).
//!
//! # Maps and coordinates
//! Each source grid is resampled onto the model grid by
//! [`variety::to_model_grid`] (a model cell is blocked when any source cell it
//! overlaps is blocked; identity for paper scenes). Points are stored
//! normalised: source cell coordinates ÷ source size per axis (x first),
//! which equals model cell coordinates ÷ model size. Non-square maps are
//! stretched per axis.
//!
//! # Paths
//! [`theta_star`] (Lazy Theta* + string pulling) on the source grid, then
//! resampled by arc length at a step of [`STEP_CELLS`] *model* cells (4
//! source cells on maps up to the model's size, `4 × source / model` on the
//! largest axis of bigger ones, which is the step the planner's branches are
//! resampled at: arc length 0, s, 2s, …, then exactly the goal). Where the chord between two consecutive
//! samples cuts a corner of the polyline and is not free on the model grid,
//! the polyline's vertices between them are inserted (points stay on the
//! path, gaps stay ≤ s). Every segment is then checked on the model grid
//! with [`segment_is_free`] using the `f32` values as written. Because the
//! conservative resampling grows obstacles when the source size differs
//! from the model size, a source-grid path can touch a grown model cell;
//! such scenes are replanned with Theta* on the model grid itself (counted
//! as `replanned_on_model_grid` in `meta.json`), and dropped (counted in
//! `skipped`) if that fails too.
//!
//! # Output (format_version 1)
//! `.npy` files ([`npy`]), loadable with `numpy.load(p, mmap_mode="r")`:
//! `maps.npy` uint8 `[N, H, W]` / `[N, Z, Y, X]` (1 = blocked), `starts.npy`
//! and `goals.npy` float32 `[N, D]`, `nodes.npy` float32 `[M, D]`,
//! `offsets.npy` int64 `[N + 1]` (path n = `nodes[offsets[n]:offsets[n+1]]`),
//! plus `seeds.npy` uint64 `[N]`, `families.npy` uint8 `[N]` (0 = paper,
//! 1 = variety, 2 + i = the i-th hard kind; `meta.json`'s `family_codes`
//! names them), `source_sizes.npy` int32 `[N, D]`, `steps.npy` float32
//! `[N, D]` (the step in normalised units per axis, step cells / source
//! size), and `meta.json`; with `--guide`, `guides.npy` float32
//! `[N, H, W]` / `[N, Z, Y, X]` too (each scene's cost-to-go channel,
//! [`crate::learned::Guide`], towards its goal on the model grid).

mod meta;
pub mod npy;
mod paths;
pub mod variety;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::learned::Guide;
use crate::map::Grid;
use crate::scenes::generate::{paper2d, paper3d};
use crate::scenes::reference::theta_star;
use crate::scenes::{self, Family, Scene};

use npy::{Dtype, NpyWriter};
use paths::resample;
use variety::{to_model_grid, VarietyParams, VARIETY2D, VARIETY3D};

/// The smallest allowed training seed.
pub const MIN_TRAINING_SEED: u64 = 1_000_000;
/// The resampling step, model cells (the benchmark's RRT* step at the
/// model's size).
pub const STEP_CELLS: f64 = 4.0;
/// The output format version.
pub const FORMAT_VERSION: u32 = 1;
/// Salt of the family choice (`b"dgmix\0\0\0"`).
pub const SALT_MIX: u64 = u64::from_be_bytes(*b"dgmix\0\0\0");
/// Default variety fraction, 2D.
pub const DEFAULT_VARIETY_2D: f64 = 0.25;
/// Default variety fraction, 3D.
pub const DEFAULT_VARIETY_3D: f64 = 0.3;
/// Default hard-kind fraction, 2D.
pub const DEFAULT_HARD_2D: f64 = 0.45;
/// Default hard-kind fraction, 3D.
pub const DEFAULT_HARD_3D: f64 = 0.3;
/// Salt of the hard kind's choice (`b"dghard\0\0"`).
const SALT_HARD: u64 = u64::from_be_bytes(*b"dghard\0\0");

/// What `datagen` should produce.
#[derive(Debug, Clone, PartialEq)]
pub struct DatagenConfig {
    /// 2 or 3.
    pub dim: usize,
    /// Number of seeds to try (skipped scenes are not replaced).
    pub scenes: u64,
    /// The first seed (≥ [`MIN_TRAINING_SEED`]).
    pub first_seed: u64,
    /// Fraction of variety scenes; `None` = the default for `dim`.
    pub variety_fraction: Option<f64>,
    /// Fraction of hard-kind scenes; `None` = the default for `dim`.
    pub hard_fraction: Option<f64>,
    /// Output folder (created).
    pub out: PathBuf,
    /// Worker threads (0 = available parallelism).
    pub threads: usize,
    /// Print progress to stderr.
    pub progress: bool,
    /// Also write `guides.npy`: each scene's cost-to-go guide towards its
    /// goal on the model grid ([`Guide`]), the second encoder channel of a
    /// guided model.
    pub guide: bool,
}

/// Why `datagen` refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum DatagenError {
    /// A bad argument.
    #[error("{0}")]
    Invalid(String),
    /// Writing failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Scenes written.
    pub count: usize,
    /// Path points written.
    pub nodes: usize,
    /// The `meta.json` object.
    pub meta: serde_json::Value,
    /// The folder written.
    pub out: PathBuf,
    /// How long it took.
    pub elapsed: std::time::Duration,
}

/// The one-line account the command prints.
impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "wrote {} scenes, {} nodes ({} examples) to {} in {:.1} s; skipped {}",
            self.count,
            self.nodes,
            self.nodes - self.count,
            self.out.display(),
            self.elapsed.as_secs_f64(),
            self.meta["skipped"]
        )
    }
}

/// A training generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrainFamily {
    /// The benchmark family (`paper2d` / `paper3d`).
    Paper,
    /// The variety generator (`variety2d` / `variety3d`).
    Variety,
    /// A hard benchmark family's generator, on a training seed.
    Hard(Family),
}

/// The fractions of the mix (the rest is paper scenes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mix {
    /// Fraction of variety scenes.
    pub variety: f64,
    /// Fraction of hard-kind scenes.
    pub hard: f64,
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(seed: u64, salt: u64) -> f64 {
    (splitmix64(seed ^ salt) >> 11) as f64 / (1u64 << 53) as f64
}

/// The generator of `seed`: with `u = hash(seed) / 2^64`, variety when
/// `u < variety`, a hard kind when `u < variety + hard` (which one by a
/// second hash, in proportion to [`Dim::HARD`]'s weights), paper otherwise.
fn family_of<const D: usize, K: Dim<D>>(seed: u64, mix: Mix) -> TrainFamily {
    let u = unit(seed, SALT_MIX);
    if u < mix.variety {
        return TrainFamily::Variety;
    }
    if u >= mix.variety + mix.hard || K::HARD.is_empty() {
        return TrainFamily::Paper;
    }
    let total: f64 = K::HARD.iter().map(|k| k.1).sum();
    let mut r = unit(seed, SALT_HARD) * total;
    for &(kind, w) in K::HARD {
        if r < w {
            return TrainFamily::Hard(kind);
        }
        r -= w;
    }
    TrainFamily::Hard(K::HARD[K::HARD.len() - 1].0)
}

/// The code of a family in `families.npy`.
fn family_code<const D: usize, K: Dim<D>>(f: TrainFamily) -> u8 {
    match f {
        TrainFamily::Paper => 0,
        TrainFamily::Variety => 1,
        TrainFamily::Hard(kind) => 2 + K::HARD.iter().position(|k| k.0 == kind).unwrap_or(0) as u8,
    }
}

/// The name of a family in `meta.json`.
fn family_name<const D: usize, K: Dim<D>>(f: TrainFamily) -> &'static str {
    match f {
        TrainFamily::Paper => K::PAPER_NAME,
        TrainFamily::Variety => K::VARIETY_NAME,
        TrainFamily::Hard(kind) => kind.name(),
    }
}

/// One finished scene.
#[derive(Debug, Clone, PartialEq)]
struct Sample<const D: usize> {
    seed: u64,
    family: TrainFamily,
    map: Vec<u8>,
    source_size: [usize; D],
    path: Vec<[f32; D]>,
    replanned: bool,
    corners: usize,
}

/// Why a scene was dropped (keys of `meta.json`'s `skipped`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Skip {
    NoScene,
    NoPath,
    BlockedOnModelGrid,
}

impl Skip {
    fn key(self) -> &'static str {
        match self {
            Skip::NoScene => "generator_gave_up",
            Skip::NoPath => "theta_star_no_path",
            Skip::BlockedOnModelGrid => "invalid_on_model_grid",
        }
    }
}

/// Per-dimension behaviour.
trait Dim<const D: usize> {
    const MODEL: [usize; D];
    const PAPER_NAME: &'static str;
    const VARIETY_NAME: &'static str;
    /// The hard kinds and their relative weights. The large maps weigh
    /// half (their reference paths cost the most to compute, and each gives
    /// about as many examples as a small map at the model step).
    const HARD: &'static [(Family, f64)];
    fn params() -> VarietyParams<D>;
    /// Source grid, start, goal (cell = world coordinates).
    fn paper(seed: u64) -> (Grid<D>, [f64; D], [f64; D]);
    /// A hard kind's scene (world coordinates).
    fn hard(kind: Family, seed: u64) -> Option<Scene<D>>;
}

/// A scene in cell units: a resolution-1 grid at the origin, start and goal
/// as cell coordinates (what the paper generators give directly).
fn in_cells<const D: usize>(s: Scene<D>) -> Option<(Grid<D>, [f64; D], [f64; D])> {
    let start = s.grid.world_to_cell(s.start);
    let goal = s.grid.world_to_cell(s.goal);
    let grid = Grid::from_blocked(
        s.grid.size(),
        1.0,
        [0.0; D],
        s.grid.blocked_cells().to_vec(),
    );
    Some((grid.ok()?, start, goal))
}

struct Two;
struct Three;

impl Dim<2> for Two {
    const MODEL: [usize; 2] = [100, 100];
    const PAPER_NAME: &'static str = "paper2d";
    const VARIETY_NAME: &'static str = "variety2d";
    const HARD: &'static [(Family, f64)] = &[
        (Family::Gaps2d, 1.0),
        (Family::TrapStart2d, 1.0),
        (Family::TrapGoal2d, 1.0),
        (Family::Rooms2d, 1.0),
        (Family::Warehouse2d, 1.0),
        (Family::Maze2d, 1.0),
        (Family::Large2d, 0.5),
    ];
    fn params() -> VarietyParams<2> {
        VARIETY2D
    }
    fn paper(seed: u64) -> (Grid<2>, [f64; 2], [f64; 2]) {
        let s = paper2d(seed);
        (s.grid, s.start, s.goal)
    }
    fn hard(kind: Family, seed: u64) -> Option<Scene<2>> {
        Some(match kind {
            Family::Gaps2d => scenes::gaps2d(seed),
            Family::TrapStart2d => scenes::trap_start2d(seed),
            Family::TrapGoal2d => scenes::trap_goal2d(seed),
            Family::Rooms2d => scenes::rooms2d(seed),
            Family::Warehouse2d => scenes::warehouse2d(seed),
            Family::Maze2d => scenes::maze2d(seed),
            Family::Large2d => scenes::large2d(seed),
            _ => return None,
        })
    }
}

impl Dim<3> for Three {
    const MODEL: [usize; 3] = [50, 50, 50];
    const PAPER_NAME: &'static str = "paper3d";
    const VARIETY_NAME: &'static str = "variety3d";
    const HARD: &'static [(Family, f64)] = &[(Family::Gaps3d, 1.0)];
    fn params() -> VarietyParams<3> {
        VARIETY3D
    }
    fn paper(seed: u64) -> (Grid<3>, [f64; 3], [f64; 3]) {
        let s = paper3d(seed);
        (s.grid, s.start, s.goal)
    }
    fn hard(kind: Family, seed: u64) -> Option<Scene<3>> {
        (kind == Family::Gaps3d).then(|| scenes::gaps3d(seed))
    }
}

/// The resampling step of a source grid, source cells: [`STEP_CELLS`] model
/// cells on the largest axis (stretched maps keep it per axis), never below
/// [`STEP_CELLS`] source cells.
fn step_cells<const D: usize>(src: [usize; D], model: [usize; D]) -> f64 {
    (0..D)
        .map(|a| src[a] as f64 / model[a] as f64)
        .fold(1.0, f64::max)
        * STEP_CELLS
}

/// Normalised `f32` of a source point, and that value in model cells.
fn to_model<const D: usize>(
    p: [f64; D],
    src: [usize; D],
    model: [usize; D],
) -> ([f32; D], [f64; D]) {
    let mut q = [0f32; D];
    let mut m = [0f64; D];
    for a in 0..D {
        q[a] = (p[a] / src[a] as f64) as f32;
        m[a] = q[a] as f64 * model[a] as f64;
    }
    (q, m)
}

fn make_sample<const D: usize, K: Dim<D>>(seed: u64, mix: Mix) -> Result<Sample<D>, Skip> {
    let family = family_of::<D, K>(seed, mix);
    let (grid, start, goal) = match family {
        TrainFamily::Paper => K::paper(seed),
        TrainFamily::Variety => {
            let s = variety::variety(&K::params(), seed).ok_or(Skip::NoScene)?;
            (s.grid, s.start, s.goal)
        }
        TrainFamily::Hard(kind) => K::hard(kind, seed)
            .and_then(in_cells)
            .ok_or(Skip::NoScene)?,
    };
    let src = grid.size();
    let step = step_cells(src, K::MODEL);
    let model = to_model_grid(&grid, K::MODEL).ok_or(Skip::NoScene)?;
    let (path, _) = theta_star(&grid, start, goal).ok_or(Skip::NoPath)?;
    let map: Vec<u8> = model.blocked_cells().iter().map(|&b| b as u8).collect();
    if let Some((path, corners)) = resample(&path, step, src, &model) {
        return Ok(Sample {
            seed,
            family,
            map,
            source_size: src,
            path,
            replanned: false,
            corners,
        });
    }
    // Replan on the model grid (model cells), back to source cells.
    let (_, ms) = to_model(start, src, K::MODEL);
    let (_, mg) = to_model(goal, src, K::MODEL);
    let (mpath, _) = theta_star(&model, ms, mg).ok_or(Skip::BlockedOnModelGrid)?;
    let back: Vec<[f64; D]> = mpath
        .iter()
        .map(|p| {
            let mut q = [0.0; D];
            for a in 0..D {
                q[a] = p[a] * src[a] as f64 / K::MODEL[a] as f64;
            }
            q
        })
        .collect();
    let (path, corners) = resample(&back, step, src, &model).ok_or(Skip::BlockedOnModelGrid)?;
    Ok(Sample {
        seed,
        family,
        map,
        source_size: src,
        path,
        replanned: true,
        corners,
    })
}

/// Runs `datagen` and writes the files of the module docs to `config.out`.
///
/// # Errors
/// [`DatagenError::Invalid`] for `first_seed` < [`MIN_TRAINING_SEED`], a
/// `dim` other than 2 or 3, fractions outside [0, 1] or summing above 1, or
/// a seed range that overflows; [`DatagenError::Io`] when a file cannot be written.
pub fn run(config: &DatagenConfig) -> Result<Summary, DatagenError> {
    if config.first_seed < MIN_TRAINING_SEED {
        return Err(DatagenError::Invalid(format!(
            "first seed {} is below {MIN_TRAINING_SEED}: training data must never use an \
             evaluation seed",
            config.first_seed
        )));
    }
    if config.first_seed.checked_add(config.scenes).is_none() {
        return Err(DatagenError::Invalid("seed range overflows u64".into()));
    }
    let (default_variety, default_hard) = match config.dim {
        2 => (DEFAULT_VARIETY_2D, DEFAULT_HARD_2D),
        3 => (DEFAULT_VARIETY_3D, DEFAULT_HARD_3D),
        d => {
            return Err(DatagenError::Invalid(format!(
                "dimension must be 2 or 3, got {d}"
            )))
        }
    };
    let mix = Mix {
        variety: config.variety_fraction.unwrap_or(default_variety),
        hard: config.hard_fraction.unwrap_or(default_hard),
    };
    for (name, f) in [("variety", mix.variety), ("hard", mix.hard)] {
        if !(0.0..=1.0).contains(&f) {
            return Err(DatagenError::Invalid(format!(
                "{name} fraction must be in [0, 1], got {f}"
            )));
        }
    }
    if mix.variety + mix.hard > 1.0 + 1e-12 {
        return Err(DatagenError::Invalid(format!(
            "variety + hard fractions must not exceed 1, got {} + {}",
            mix.variety, mix.hard
        )));
    }
    match config.dim {
        2 => run_dim::<2, Two>(config, mix),
        _ => run_dim::<3, Three>(config, mix),
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> DatagenError + '_ {
    move |source| DatagenError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn run_dim<const D: usize, K: Dim<D>>(
    config: &DatagenConfig,
    mix: Mix,
) -> Result<Summary, DatagenError> {
    let out = &config.out;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let threads = if config.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        config.threads
    };
    let p = |name: &str| out.join(name);
    let maps_path = p("maps.npy");
    let nodes_path = p("nodes.npy");
    let mut maps =
        NpyWriter::create(&maps_path, Dtype::U8, &reverse(K::MODEL)).map_err(io_err(&maps_path))?;
    let mut nodes =
        NpyWriter::create(&nodes_path, Dtype::F32, &[D]).map_err(io_err(&nodes_path))?;
    let guides_path = p("guides.npy");
    let mut guides = config
        .guide
        .then(|| NpyWriter::create(&guides_path, Dtype::F32, &reverse(K::MODEL)))
        .transpose()
        .map_err(io_err(&guides_path))?;
    let (mut starts, mut goals, mut steps) = (Vec::new(), Vec::new(), Vec::new());
    let (mut seeds, mut fams, mut sizes) = (Vec::new(), Vec::new(), Vec::new());
    let mut offsets: Vec<i64> = vec![0];
    let mut family_counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut skipped: BTreeMap<&str, usize> = BTreeMap::new();
    let (mut replanned, mut corners) = (0usize, 0usize);
    let batch = (threads * 16).max(1) as u64;
    let started = std::time::Instant::now();
    let mut next_report = 0u64;
    let mut done = 0u64;
    while done < config.scenes {
        let n = batch.min(config.scenes - done);
        let base = config.first_seed + done;
        let per = n.div_ceil(threads as u64);
        let results: Vec<Result<Sample<D>, Skip>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads as u64)
                .map(|t| {
                    s.spawn(move || {
                        let lo = (t * per).min(n);
                        let hi = ((t + 1) * per).min(n);
                        (lo..hi)
                            .map(|i| make_sample::<D, K>(base + i, mix))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_default())
                .collect()
        });
        if results.len() as u64 != n {
            return Err(DatagenError::Invalid("a worker thread failed".into()));
        }
        for r in results {
            match r {
                Err(skip) => *skipped.entry(skip.key()).or_default() += 1,
                Ok(s) => {
                    maps.write(&s.map).map_err(io_err(&maps_path))?;
                    let flat: Vec<f32> = s.path.iter().flat_map(|p| p.iter().copied()).collect();
                    nodes
                        .write(&npy::f32_bytes(&flat))
                        .map_err(io_err(&nodes_path))?;
                    starts.extend_from_slice(&s.path[0]);
                    let goal = s.path[s.path.len() - 1];
                    goals.extend_from_slice(&goal);
                    if let Some(w) = guides.as_mut() {
                        let occ: Vec<f32> = s.map.iter().map(|&b| f32::from(b)).collect();
                        let g = goal.map(f64::from);
                        let guide = Guide::compute(&occ, &K::MODEL, &g);
                        w.write(&npy::f32_bytes(guide.values()))
                            .map_err(io_err(&guides_path))?;
                    }
                    let step = step_cells(s.source_size, K::MODEL);
                    for a in 0..D {
                        steps.push((step / s.source_size[a] as f64) as f32);
                        sizes.push(s.source_size[a] as i32);
                    }
                    offsets.push(offsets[offsets.len() - 1] + s.path.len() as i64);
                    seeds.push(s.seed);
                    fams.push(family_code::<D, K>(s.family));
                    let name = family_name::<D, K>(s.family);
                    *family_counts.entry(name).or_default() += 1;
                    replanned += s.replanned as usize;
                    corners += s.corners;
                }
            }
        }
        done += n;
        if config.progress && (done >= next_report || done == config.scenes) {
            next_report = done + 500;
            eprintln!(
                "[datagen] {done}/{} scenes, {} written, {:.1} s",
                config.scenes,
                seeds.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    let count = maps.finish().map_err(io_err(&maps_path))?;
    let m = nodes.finish().map_err(io_err(&nodes_path))?;
    if let Some(w) = guides {
        w.finish().map_err(io_err(&guides_path))?;
    }
    let small: [(&str, Dtype, Vec<usize>, Vec<u8>); 7] = [
        (
            "starts.npy",
            Dtype::F32,
            vec![count, D],
            npy::f32_bytes(&starts),
        ),
        (
            "goals.npy",
            Dtype::F32,
            vec![count, D],
            npy::f32_bytes(&goals),
        ),
        (
            "offsets.npy",
            Dtype::I64,
            vec![count + 1],
            npy::i64_bytes(&offsets),
        ),
        ("seeds.npy", Dtype::U64, vec![count], npy::u64_bytes(&seeds)),
        ("families.npy", Dtype::U8, vec![count], fams),
        (
            "source_sizes.npy",
            Dtype::I32,
            vec![count, D],
            npy::i32_bytes(&sizes),
        ),
        (
            "steps.npy",
            Dtype::F32,
            vec![count, D],
            npy::f32_bytes(&steps),
        ),
    ];
    for (name, dtype, shape, data) in &small {
        let path = p(name);
        npy::write_array(&path, *dtype, shape, data).map_err(io_err(&path))?;
    }
    let meta = meta::describe::<D, K>(
        config,
        mix,
        meta::Counts {
            count,
            nodes: m,
            family_counts: &family_counts,
            skipped: &skipped,
            replanned,
            corners,
        },
    );
    let meta_path = p("meta.json");
    let text = serde_json::to_string_pretty(&meta).unwrap_or_default();
    std::fs::write(&meta_path, text + "\n").map_err(io_err(&meta_path))?;
    Ok(Summary {
        count,
        nodes: m,
        meta,
        out: out.clone(),
        elapsed: started.elapsed(),
    })
}

/// `[x, y, z]` sizes as a C-order shape `[z, y, x]`.
fn reverse<const D: usize>(s: [usize; D]) -> Vec<usize> {
    s.iter().rev().copied().collect()
}

#[cfg(test)]
mod tests;
