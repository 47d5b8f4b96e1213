//! The simulated world: a static map, obstacles that move across it, and the
//! cell patches that tell a planning session what changed.
//!
//! The world keeps its own truth: the occupancy of the static map plus the
//! rasterised moving obstacles (before inflation), and that occupancy
//! inflated by the robot radius with the crate's [`inflate`] — the same
//! rule the service applies to the cells it is sent. The sim checks the
//! robot's motion against this inflated truth, never against anything the
//! server said.

use crate::map::inflate::inflate;
use crate::map::{distance, Grid};

/// ROS value of a free cell.
pub const FREE: i8 = 0;
/// ROS value of an occupied cell.
pub const OCCUPIED: i8 = 100;

/// Ticks an obstacle waits for the robot before it turns round.
const MAX_WAIT_TICKS: u32 = 10;

/// The shape of a moving obstacle (world units). A cell belongs to the
/// obstacle when its centre lies inside or on the shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// An axis-aligned box with these half-extents.
    Box {
        /// Half the width and half the height.
        half: [f64; 2],
    },
    /// A disc.
    Circle {
        /// Radius.
        radius: f64,
    },
}

impl Shape {
    /// Distance from `p` to the shape centred at `centre` (0 inside).
    fn distance(&self, centre: [f64; 2], p: [f64; 2]) -> f64 {
        match *self {
            Shape::Box { half } => {
                let dx = ((p[0] - centre[0]).abs() - half[0]).max(0.0);
                let dy = ((p[1] - centre[1]).abs() - half[1]).max(0.0);
                dx.hypot(dy)
            }
            Shape::Circle { radius } => (distance(p, centre) - radius).max(0.0),
        }
    }

    /// Half of the shape's bounding box.
    fn half_extent(&self) -> [f64; 2] {
        match *self {
            Shape::Box { half } => half,
            Shape::Circle { radius } => [radius, radius],
        }
    }
}

/// An obstacle that moves at constant velocity and bounces off the static
/// map and the map border.
#[derive(Debug, Clone, PartialEq)]
pub struct Mover {
    /// Its shape.
    pub shape: Shape,
    /// Its centre, world coordinates.
    pub centre: [f64; 2],
    /// Its velocity, world units per second.
    pub velocity: [f64; 2],
    /// Consecutive ticks it has waited for the robot.
    waited: u32,
}

impl Mover {
    /// A mover at `centre` with `velocity`.
    pub fn new(shape: Shape, centre: [f64; 2], velocity: [f64; 2]) -> Self {
        Self {
            shape,
            centre,
            velocity,
            waited: 0,
        }
    }
}

/// A rectangle of cells with their new ROS values: one `map_patch` update
/// (ROS `map_msgs/OccupancyGridUpdate` semantics, `data` row-major with x
/// fastest).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Patch {
    /// First column.
    pub x: usize,
    /// First row.
    pub y: usize,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width × height` values, [`FREE`] or [`OCCUPIED`].
    pub data: Vec<i8>,
}

impl Patch {
    /// The `map_patch` update as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "type": "map_patch",
            "x": self.x,
            "y": self.y,
            "width": self.width,
            "height": self.height,
            "data": self.data,
        })
    }
}

/// Cells (flat indices) whose centre lies inside or on `shape` at `centre`.
pub fn rasterise(grid: &Grid<2>, shape: Shape, centre: [f64; 2]) -> Vec<usize> {
    let [w, h] = grid.size();
    let half = shape.half_extent();
    let lo = grid.world_to_cell([centre[0] - half[0], centre[1] - half[1]]);
    let hi = grid.world_to_cell([centre[0] + half[0], centre[1] + half[1]]);
    let range = |l: f64, h: f64, n: usize| {
        let a = (l - 0.5).ceil().max(0.0);
        let b = (h - 0.5).floor().min(n as f64 - 1.0);
        if a > b {
            0..0
        } else {
            a as usize..b as usize + 1
        }
    };
    let mut out = Vec::new();
    for y in range(lo[1], hi[1], h) {
        for x in range(lo[0], hi[0], w) {
            let p = grid.cell_center([x, y]);
            if shape.distance(centre, p) <= 0.0 {
                out.push(y * w + x);
            }
        }
    }
    out
}

/// The patches that turn occupancy `old` into `new` (both `size[0] ×
/// size[1]`, row-major): changed cells are grouped into clusters (cells at
/// most two cells apart join), each cluster's bounding box is one patch,
/// and overlapping boxes are merged. Every changed cell is covered, and
/// every patch carries `new`'s values for its whole rectangle, so applying
/// the patches to `old` gives `new` exactly (see [`apply_patch`]).
pub fn diff(old: &[bool], new: &[bool], size: [usize; 2]) -> Vec<Patch> {
    let [w, h] = size;
    debug_assert_eq!(old.len(), w * h);
    debug_assert_eq!(new.len(), w * h);
    let changed: Vec<bool> = old.iter().zip(new).map(|(a, b)| a != b).collect();
    let mut seen = vec![false; w * h];
    let mut boxes: Vec<[usize; 4]> = Vec::new(); // x0, y0, x1, y1 inclusive
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !changed[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let mut b = [start % w, start / w, start % w, start / w];
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
            for ny in y.saturating_sub(2)..(y + 3).min(h) {
                for nx in x.saturating_sub(2)..(x + 3).min(w) {
                    let j = ny * w + nx;
                    if changed[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        boxes.push(b);
    }
    // Merge overlapping boxes until none overlap.
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                let (a, b) = (boxes[i], boxes[j]);
                if a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3] {
                    boxes[i] = [
                        a[0].min(b[0]),
                        a[1].min(b[1]),
                        a[2].max(b[2]),
                        a[3].max(b[3]),
                    ];
                    boxes.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
    boxes
        .into_iter()
        .map(|[x0, y0, x1, y1]| {
            let mut data = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    data.push(if new[y * w + x] { OCCUPIED } else { FREE });
                }
            }
            Patch {
                x: x0,
                y: y0,
                width: x1 - x0 + 1,
                height: y1 - y0 + 1,
                data,
            }
        })
        .collect()
}

/// Applies `patch` to the occupancy `cells` of a map `size` wide (values
/// ≥ 65, the service's default threshold, are occupied).
pub fn apply_patch(cells: &mut [bool], size: [usize; 2], patch: &Patch) {
    for r in 0..patch.height {
        for c in 0..patch.width {
            let v = patch.data[r * patch.width + c];
            cells[(patch.y + r) * size[0] + patch.x + c] = v >= 65;
        }
    }
}

/// The static map, the moving obstacles and the truth they make.
#[derive(Debug, Clone)]
pub struct World {
    /// The static map (not inflated).
    static_map: Grid<2>,
    /// The moving obstacles.
    movers: Vec<Mover>,
    /// Robot radius, world units (obstacles are inflated by it).
    robot_radius: f64,
    /// Static map plus rasterised movers, not inflated: what is sent.
    occupancy: Vec<bool>,
    /// `occupancy` inflated by `robot_radius`: what the robot must avoid.
    truth: Grid<2>,
}

impl World {
    /// A world of `static_map` (not inflated) and `movers`.
    pub fn new(static_map: Grid<2>, movers: Vec<Mover>, robot_radius: f64) -> Self {
        let mut w = Self {
            occupancy: static_map.blocked_cells().to_vec(),
            truth: static_map.clone(),
            static_map,
            movers,
            robot_radius,
        };
        w.rebuild();
        w
    }

    fn rebuild(&mut self) {
        let mut occ = self.static_map.blocked_cells().to_vec();
        for m in &self.movers {
            for i in rasterise(&self.static_map, m.shape, m.centre) {
                occ[i] = true;
            }
        }
        let mut raw = self.static_map.clone();
        raw.blocked_cells_mut().copy_from_slice(&occ);
        self.truth = inflate(&raw, self.robot_radius);
        self.occupancy = occ;
    }

    /// The static map (not inflated).
    pub fn static_map(&self) -> &Grid<2> {
        &self.static_map
    }

    /// The true map now, inflated by the robot radius.
    pub fn truth(&self) -> &Grid<2> {
        &self.truth
    }

    /// The occupancy now (static + movers, not inflated), row-major.
    pub fn occupancy(&self) -> &[bool] {
        &self.occupancy
    }

    /// The moving obstacles.
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// The robot radius.
    pub fn robot_radius(&self) -> f64 {
        self.robot_radius
    }

    /// The occupancy as ROS values (for the initial map of a session).
    pub fn cells(&self) -> Vec<i8> {
        self.occupancy
            .iter()
            .map(|&b| if b { OCCUPIED } else { FREE })
            .collect()
    }

    /// Whether a mover with `shape` at `centre` fits: inside the map and
    /// over no static obstacle cell.
    pub fn fits(&self, shape: Shape, centre: [f64; 2]) -> bool {
        let (lo, hi) = self.static_map.world_bounds();
        let half = shape.half_extent();
        if centre[0] - half[0] < lo[0]
            || centre[1] - half[1] < lo[1]
            || centre[0] + half[0] > hi[0]
            || centre[1] + half[1] > hi[1]
        {
            return false;
        }
        let blocked = self.static_map.blocked_cells();
        rasterise(&self.static_map, shape, centre)
            .into_iter()
            .all(|i| !blocked[i])
    }

    /// Whether a mover with `shape` at `centre` stays clear of the robot at
    /// `robot`: the shape keeps a distance of more than the robot radius plus
    /// two cells, which covers the rasterisation (a cell reaches √2/2 cells
    /// beyond the shape) and the inflation rounding (another √2/2 cells).
    pub fn clear_of_robot(&self, shape: Shape, centre: [f64; 2], robot: [f64; 2]) -> bool {
        shape_clear(
            shape,
            centre,
            robot,
            self.robot_radius,
            self.static_map.resolution(),
        )
    }

    /// Advances every mover by `dt` seconds: it bounces (reverses the
    /// velocity component(s) that would take it out of the map or onto the
    /// static map), and waits when its new place would come near the robot
    /// at `robot` (turning round after [`MAX_WAIT_TICKS`] waits). Returns the
    /// patches that bring the previous occupancy to the new one.
    pub fn step(&mut self, dt: f64, robot: [f64; 2]) -> Vec<Patch> {
        let old = self.occupancy.clone();
        for i in 0..self.movers.len() {
            let m = self.movers[i].clone();
            let [vx, vy] = m.velocity;
            let choice = [[vx, vy], [-vx, vy], [vx, -vy], [-vx, -vy]]
                .into_iter()
                .map(|v| (v, [m.centre[0] + v[0] * dt, m.centre[1] + v[1] * dt]))
                .find(|(_, c)| self.fits(m.shape, *c));
            let Some((v, next)) = choice else {
                continue; // boxed in: stay
            };
            let m = &mut self.movers[i];
            m.velocity = v;
            let clear = shape_clear(
                m.shape,
                next,
                robot,
                self.robot_radius,
                self.static_map.resolution(),
            );
            if clear {
                m.centre = next;
                m.waited = 0;
            } else {
                m.waited += 1;
                if m.waited >= MAX_WAIT_TICKS {
                    m.velocity = [-v[0], -v[1]];
                    m.waited = 0;
                }
            }
        }
        self.rebuild();
        diff(&old, &self.occupancy, self.static_map.size())
    }
}

fn shape_clear(shape: Shape, centre: [f64; 2], robot: [f64; 2], radius: f64, res: f64) -> bool {
    shape.distance(centre, robot) > radius + 2.0 * res
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn applying_the_diff_to_the_old_map_gives_the_new_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let size = [rng.random_range(1..40), rng.random_range(1..40)];
            let n = size[0] * size[1];
            let density = rng.random_range(0.0..0.5);
            let old: Vec<bool> = (0..n).map(|_| rng.random_bool(density)).collect();
            let flip = rng.random_range(0.0..0.2);
            let new: Vec<bool> = old.iter().map(|&b| b ^ rng.random_bool(flip)).collect();
            let patches = diff(&old, &new, size);
            let mut got = old.clone();
            for p in &patches {
                assert_eq!(p.data.len(), p.width * p.height);
                assert!(p.x + p.width <= size[0] && p.y + p.height <= size[1]);
                apply_patch(&mut got, size, p);
            }
            assert_eq!(got, new);
            if old == new {
                assert!(patches.is_empty());
            }
        }
    }

    #[test]
    fn two_distant_changes_make_two_small_patches() {
        let size = [50, 50];
        let old = vec![false; 2500];
        let mut new = old.clone();
        new[5 * 50 + 5] = true;
        new[40 * 50 + 40] = true;
        let patches = diff(&old, &new, size);
        assert_eq!(patches.len(), 2);
        assert!(patches.iter().all(|p| p.width == 1 && p.height == 1));
    }

    #[test]
    fn a_moving_box_bounces_and_its_patches_track_the_truth() {
        let grid = Grid::<2>::empty([40, 20], 1.0, [0.0, 0.0]).unwrap();
        let mover = Mover::new(Shape::Box { half: [2.0, 2.0] }, [5.0, 10.0], [30.0, 0.0]);
        let mut world = World::new(grid, vec![mover], 0.0);
        let mut replica = world.occupancy().to_vec();
        let mut xs = Vec::new();
        for _ in 0..40 {
            for p in world.step(0.1, [-100.0, -100.0]) {
                apply_patch(&mut replica, [40, 20], &p);
            }
            assert_eq!(replica, world.occupancy());
            xs.push(world.movers()[0].centre[0]);
        }
        let max = xs.iter().cloned().fold(f64::MIN, f64::max);
        assert!(max <= 38.0 + 1e-9, "stays inside: {max}");
        assert!(xs.last().unwrap() < &max, "it turned round");
    }

    #[test]
    fn a_mover_waits_for_the_robot() {
        let grid = Grid::<2>::empty([40, 20], 1.0, [0.0, 0.0]).unwrap();
        let mover = Mover::new(Shape::Circle { radius: 2.0 }, [5.0, 10.0], [10.0, 0.0]);
        let mut world = World::new(grid, vec![mover], 0.5);
        let robot = [10.0, 10.0];
        for _ in 0..20 {
            world.step(0.1, robot);
            let m = &world.movers()[0];
            assert!(world.clear_of_robot(m.shape, m.centre, robot));
            assert!(crate::validate::segment_is_free(
                world.truth(),
                robot,
                robot
            ));
        }
    }
}
