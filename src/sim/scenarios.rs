//! The scenarios: a world, a start, a goal, the robot's speed and the tick
//! length, each a function of the scenario and a seed alone.
//!
//! - `turtlebot`: the RRT*former paper's TurtleBot demo world — 5 m × 5 m
//!   at 0.05 m (100 × 100 cells), four static 1 m boxes centred at
//!   (1.5, 1.5), (3.5, 1.5), (1.5, 3.5), (3.5, 3.5), one 0.4 m box moving at
//!   0.2 m/s in a random direction from a random free place; start near
//!   (0.4, 0.4) and goal near (4.6, 4.6), each jittered by up to ±0.15 m;
//!   robot 0.25 m/s, dt 0.1 s.
//! - `paper2d`: the `paper2d` benchmark scene of the seed (100 × 100 cells
//!   of 1 unit, 16–20 circles) with 2–3 moving circles of radius 3–6 at
//!   4 units/s; robot 5 units/s, dt 0.1 s (half a cell per tick, as in
//!   `turtlebot`).
//! - `nav2`: the nav2 `tb3_sandbox` map (map_server YAML + PGM, loaded by
//!   [`crate::map::image::load_map_server_yaml`]) cropped to the bounding
//!   box of its free cells plus two cells (the image is mostly unknown
//!   padding), start and goal from [`crate::scenes::nav2_real`] on it (free,
//!   clearance ≥ 0.3 m, ≥ 40 % of the free area's diagonal apart,
//!   connected), and one 0.2 m-radius disc at 0.2 m/s that crosses the
//!   static shortest path half-way, at right angles; robot 0.25 m/s,
//!   dt 0.1 s.
//!
//! RNG: `ChaCha8Rng::seed_from_u64(seed ^ SALT_SIM)` per scenario.

use crate::bundle::Bundled;
use std::path::Path;
use std::str::FromStr;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::world::{rasterise, Mover, Shape, World};
use super::SimError;
use crate::map::{distance, Grid, MapLimits, MapOptions};
use crate::scenes::theta_star;

/// RNG salt of the sim scenarios (`b"rrtfsim\0"`).
pub const SALT_SIM: u64 = u64::from_be_bytes(*b"rrtfsim\0");

/// Which scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum ScenarioKind {
    /// The paper's TurtleBot world.
    Turtlebot,
    /// A `paper2d` scene with moving circles.
    Paper2d,
    /// The nav2 `tb3_sandbox` map with a crossing obstacle.
    Nav2,
}

impl ScenarioKind {
    /// Every scenario, in report order.
    pub const ALL: [ScenarioKind; 3] = [Self::Turtlebot, Self::Paper2d, Self::Nav2];

    /// Its name on the command line and in reports.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// One scenario by name, or `all` of them.
    ///
    /// # Errors
    /// The unknown name, with the known ones.
    pub fn parse_selection(s: &str) -> Result<Vec<Self>, String> {
        if s == "all" {
            Ok(Self::ALL.to_vec())
        } else {
            s.parse().map(|k| vec![k])
        }
    }
}

impl std::fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ScenarioKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown scenario {s:?} (turtlebot, paper2d, nav2)"))
    }
}

/// One episode's set-up.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Which scenario.
    pub kind: ScenarioKind,
    /// Its seed.
    pub seed: u64,
    /// The world at tick 0.
    pub world: World,
    /// Start, world coordinates.
    pub start: [f64; 2],
    /// Goal, world coordinates.
    pub goal: [f64; 2],
    /// Robot speed, world units per second.
    pub speed: f64,
    /// Simulated seconds per tick.
    pub dt: f64,
    /// Ticks after which the episode fails.
    pub max_ticks: u64,
}

impl Scenario {
    /// The scenario `kind` of `seed`; `maps_dir` holds the nav2 maps.
    ///
    /// # Errors
    /// [`SimError::Scenario`] when the nav2 map cannot be loaded or no
    /// start/goal pair (or obstacle placement) is found.
    pub fn build(kind: ScenarioKind, seed: u64, maps_dir: &Path) -> Result<Self, SimError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SALT_SIM ^ kind as u64);
        match kind {
            ScenarioKind::Turtlebot => Ok(turtlebot(seed, &mut rng)),
            ScenarioKind::Paper2d => paper2d(seed, &mut rng),
            ScenarioKind::Nav2 => nav2(seed, &mut rng, maps_dir),
        }
    }
}

/// A random direction scaled to `speed`.
fn heading(rng: &mut ChaCha8Rng, speed: f64) -> [f64; 2] {
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    [speed * a.cos(), speed * a.sin()]
}

/// Places a mover of `shape` uniformly at random where it fits and keeps
/// `keep_off` away from `start` and `goal` (up to 10 000 tries).
fn place(
    world: &World,
    rng: &mut ChaCha8Rng,
    shape: Shape,
    start: [f64; 2],
    goal: [f64; 2],
    keep_off: f64,
) -> Option<[f64; 2]> {
    let (lo, hi) = world.static_map().world_bounds();
    (0..10_000).find_map(|_| {
        let c = [
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
        ];
        let ok =
            world.fits(shape, c) && distance(c, start) > keep_off && distance(c, goal) > keep_off;
        ok.then_some(c)
    })
}

/// The `turtlebot` scenario (see the module docs).
pub fn turtlebot(seed: u64, rng: &mut ChaCha8Rng) -> Scenario {
    let mut grid = Grid::<2>::empty([100, 100], 0.05, [0.0, 0.0]).expect("a valid grid");
    for c in [[1.5, 1.5], [3.5, 1.5], [1.5, 3.5], [3.5, 3.5]] {
        for i in rasterise(&grid, Shape::Box { half: [0.5, 0.5] }, c) {
            grid.blocked_cells_mut()[i] = true;
        }
    }
    let mut jitter = |p: [f64; 2]| {
        [
            p[0] + rng.random_range(-0.15..=0.15),
            p[1] + rng.random_range(-0.15..=0.15),
        ]
    };
    let start = jitter([0.4, 0.4]);
    let goal = jitter([4.6, 4.6]);
    let world = World::new(grid, Vec::new(), 0.0);
    let shape = Shape::Box { half: [0.2, 0.2] };
    // The corridors are always there, so a place is always found.
    let centre = place(&world, rng, shape, start, goal, 0.8).unwrap_or([2.5, 2.5]);
    let mover = Mover::new(shape, centre, heading(rng, 0.2));
    Scenario {
        kind: ScenarioKind::Turtlebot,
        seed,
        world: World::new(world.static_map().clone(), vec![mover], 0.0),
        start,
        goal,
        speed: 0.25,
        dt: 0.1,
        max_ticks: 2000,
    }
}

fn paper2d(seed: u64, rng: &mut ChaCha8Rng) -> Result<Scenario, SimError> {
    let scene = crate::scenes::paper2d(seed);
    let world = World::new(scene.grid.clone(), Vec::new(), 0.0);
    let n = rng.random_range(2..=3);
    let mut movers = Vec::new();
    for _ in 0..n {
        let shape = Shape::Circle {
            radius: rng.random_range(3.0..=6.0),
        };
        let centre = place(&world, rng, shape, scene.start, scene.goal, 15.0)
            .ok_or_else(|| SimError::Scenario(format!("paper2d {seed}: no free place")))?;
        movers.push(Mover::new(shape, centre, heading(rng, 4.0)));
    }
    Ok(Scenario {
        kind: ScenarioKind::Paper2d,
        seed,
        world: World::new(scene.grid, movers, 0.0),
        start: scene.start,
        goal: scene.goal,
        speed: 5.0,
        dt: 0.1,
        max_ticks: 2000,
    })
}

/// The nav2 map the `nav2` scenario uses.
pub const NAV2_MAP: &str = "tb3_sandbox";

/// Loads `dir/NAV2_MAP.yaml` and crops it to its free cells' bounding box
/// plus two cells.
///
/// # Errors
/// [`SimError::Scenario`] when it cannot be loaded or has no free cell.
pub fn nav2_map(dir: &Path) -> Result<Grid<2>, SimError> {
    let dir = Bundled::Nav2Maps
        .resolve(dir)
        .map_err(|e| SimError::Scenario(e.to_string()))?;
    let path = dir.join(format!("{NAV2_MAP}.yaml"));
    let full = crate::map::image::load_map_server_yaml(
        &path,
        &MapOptions::default(),
        &MapLimits::default(),
    )
    .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
    let [w, h] = full.size();
    let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
    for (i, &b) in full.blocked_cells().iter().enumerate() {
        if !b {
            let c = [i % w, i / w];
            for a in 0..2 {
                lo[a] = lo[a].min(c[a]);
                hi[a] = hi[a].max(c[a]);
            }
        }
    }
    if lo[0] == usize::MAX {
        return Err(SimError::Scenario(format!(
            "{}: no free cell",
            path.display()
        )));
    }
    let x0 = lo[0].saturating_sub(2);
    let y0 = lo[1].saturating_sub(2);
    let x1 = (hi[0] + 2).min(w - 1);
    let y1 = (hi[1] + 2).min(h - 1);
    let (cw, ch) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut blocked = Vec::with_capacity(cw * ch);
    for y in y0..=y1 {
        blocked.extend_from_slice(&full.blocked_cells()[y * w + x0..=y * w + x1]);
    }
    let res = full.resolution();
    let o = full.origin();
    Grid::from_blocked(
        [cw, ch],
        res,
        [o[0] + x0 as f64 * res, o[1] + y0 as f64 * res],
        blocked,
    )
    .map_err(|e| SimError::Scenario(format!("cropping {}: {e}", path.display())))
}

fn nav2(seed: u64, rng: &mut ChaCha8Rng, maps_dir: &Path) -> Result<Scenario, SimError> {
    let grid = nav2_map(maps_dir)?;
    let scene = crate::scenes::nav2_real(std::slice::from_ref(&grid), seed)
        .ok_or_else(|| SimError::Scenario(format!("nav2 {seed}: no start/goal pair")))?;
    let (path, cost) = theta_star(&grid, scene.start, scene.goal)
        .ok_or_else(|| SimError::Scenario(format!("nav2 {seed}: no static path")))?;
    // A point along the static path (half-way first) and the path's
    // direction there.
    let along = |fraction: f64| {
        let mut walked = 0.0;
        for w in path.windows(2) {
            let l = distance(w[0], w[1]);
            if walked + l >= cost * fraction && l > 0.0 {
                let t = (cost * fraction - walked) / l;
                let mid = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ];
                return (mid, [(w[1][0] - w[0][0]) / l, (w[1][1] - w[0][1]) / l]);
            }
            walked += l;
        }
        (scene.start, [1.0, 0.0])
    };
    let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let world = World::new(grid.clone(), Vec::new(), 0.0);
    let shape = Shape::Circle { radius: 0.2 };
    // The obstacle starts beside the path and crosses it; where the map is
    // too tight half-way, the other side and other points along the path
    // are tried (in a fixed order, so the scenario stays a function of the
    // seed).
    let (centre, normal) = [0.5, 0.4, 0.6, 0.3, 0.7]
        .into_iter()
        .flat_map(|f| [(f, side), (f, -side)])
        .find_map(|(f, sd)| {
            let (mid, dir) = along(f);
            let normal = [-dir[1] * sd, dir[0] * sd];
            [1.0, 0.8, 0.6, 0.4, 0.3]
                .into_iter()
                .map(|d| [mid[0] - d * normal[0], mid[1] - d * normal[1]])
                .find(|&c| {
                    world.fits(shape, c)
                        && distance(c, scene.start) > 0.6
                        && distance(c, scene.goal) > 0.6
                })
                .map(|c| (c, normal))
        })
        .ok_or_else(|| SimError::Scenario(format!("nav2 {seed}: no place for the obstacle")))?;
    let mover = Mover::new(shape, centre, [0.2 * normal[0], 0.2 * normal[1]]);
    Ok(Scenario {
        kind: ScenarioKind::Nav2,
        seed,
        world: World::new(grid, vec![mover], 0.0),
        start: scene.start,
        goal: scene.goal,
        speed: 0.25,
        dt: 0.1,
        max_ticks: 3000,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::segment_is_free;

    #[test]
    fn scenario_names_round_trip() {
        assert_eq!(
            ScenarioKind::ALL.map(ScenarioKind::name),
            ["turtlebot", "paper2d", "nav2"]
        );
        for k in ScenarioKind::ALL {
            assert_eq!(k.name().parse::<ScenarioKind>(), Ok(k));
        }
    }

    #[test]
    fn turtlebot_start_and_goal_are_free_and_the_box_is_clear_of_them() {
        for seed in 0..20 {
            let s = Scenario::build(ScenarioKind::Turtlebot, seed, Path::new(".")).unwrap();
            assert!(segment_is_free(s.world.truth(), s.start, s.start));
            assert!(segment_is_free(s.world.truth(), s.goal, s.goal));
            assert_eq!(s.world.movers().len(), 1);
            assert_eq!(s.world.static_map().blocked_count(), 4 * 20 * 20);
        }
    }

    #[test]
    fn scenarios_are_a_function_of_the_seed() {
        let a = Scenario::build(ScenarioKind::Paper2d, 4, Path::new(".")).unwrap();
        let b = Scenario::build(ScenarioKind::Paper2d, 4, Path::new(".")).unwrap();
        assert_eq!(a.world.movers(), b.world.movers());
        assert_eq!((a.start, a.goal), (b.start, b.goal));
        assert!((2..=3).contains(&a.world.movers().len()));
    }

    #[test]
    fn every_nav2_seed_of_the_benchmark_builds() {
        let maps = Path::new(Bundled::Nav2Maps.rel());
        for seed in 0..50 {
            Scenario::build(ScenarioKind::Nav2, seed, maps)
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        }
    }
}
