//! Hand-run timings of the scene generators and reference planners (not a
//! test): `cargo run --example scenes_timing` (add `--release` for optimised
//! figures).

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rrtformer::map::Grid;
use rrtformer::scenes::{astar, generate, nav2_real, paper2d, paper3d, theta_star};

/// A warehouse-like 1006×1674 map at 0.05 m: outer walls and random shelf
/// rectangles.
fn warehouse_like(seed: u64) -> Grid<2> {
    let (w, h) = (1006i64, 1674i64);
    let mut g =
        Grid::<2>::empty([w as usize, h as usize], 0.05, [-15.0, -40.0]).expect("valid map");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for x in 0..w {
        g.set_blocked([x, 0], true);
        g.set_blocked([x, h - 1], true);
    }
    for y in 0..h {
        g.set_blocked([0, y], true);
        g.set_blocked([w - 1, y], true);
    }
    for _ in 0..400 {
        let (x0, y0) = (rng.random_range(0..w), rng.random_range(0..h));
        let (dx, dy) = if rng.random::<bool>() {
            (rng.random_range(5..120), rng.random_range(5..20))
        } else {
            (rng.random_range(5..20), rng.random_range(5..120))
        };
        for x in x0..(x0 + dx).min(w) {
            for y in y0..(y0 + dy).min(h) {
                g.set_blocked([x, y], true);
            }
        }
    }
    g
}

fn main() {
    let t = Instant::now();
    let n = 500;
    for seed in 0..n {
        std::hint::black_box(paper2d(seed));
    }
    println!(
        "paper2d: {:.3} ms/scene (seeds 0..{n})",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );

    let t = Instant::now();
    let n3 = 50;
    for seed in 0..n3 {
        std::hint::black_box(paper3d(seed));
    }
    println!(
        "paper3d: {:.3} ms/scene (seeds 0..{n3})",
        t.elapsed().as_secs_f64() * 1e3 / n3 as f64
    );

    let t = Instant::now();
    let mut skips = 0;
    for seed in 0..n {
        let (_, _, k) = generate::paper2d_fixed_with_obstacles(seed);
        skips += k;
    }
    println!(
        "paper2d_fixed: {:.3} ms/scene, {skips} skipped attempts over seeds 0..{n}",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );

    let scenes: Vec<_> = (0..50).map(paper2d).collect();
    let t = Instant::now();
    let mut total = 0.0;
    for s in &scenes {
        total += theta_star(&s.grid, s.start, s.goal).expect("solvable").1;
    }
    println!(
        "theta* on paper2d: {:.3} ms/scene (seeds 0..50, mean cost {:.2})",
        t.elapsed().as_secs_f64() * 1e3 / 50.0,
        total / 50.0
    );

    let maps = vec![warehouse_like(1), warehouse_like(2), warehouse_like(3)];
    let t = Instant::now();
    let scene = nav2_real(&maps, 2).expect("nav2 scene");
    println!(
        "nav2_real on 1006x1674: {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let g = &scene.grid;
    let cell = |p: [f64; 2]| {
        let c = g.world_to_cell(p);
        [c[0].floor() as usize, c[1].floor() as usize]
    };
    let t = Instant::now();
    let a = astar(g, cell(scene.start), cell(scene.goal)).expect("A*");
    println!(
        "A* on 1006x1674: {:.1} ms, cost {:.2} m, {} cells",
        t.elapsed().as_secs_f64() * 1e3,
        a.1 * g.resolution(),
        a.0.len()
    );
    let t = Instant::now();
    let th = theta_star(g, scene.start, scene.goal).expect("theta*");
    println!(
        "theta* on 1006x1674: {:.1} ms, cost {:.2} m, {} waypoints",
        t.elapsed().as_secs_f64() * 1e3,
        th.1,
        th.0.len()
    );
}
