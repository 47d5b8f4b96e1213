//! Time to first solution of `rrt_star` on fixed `paper2d`/`paper3d` seeds,
//! for profiling (`perf record cargo run --release --example first_solution`).
//! Usage: first_solution [paper2d|paper3d] [scenes] [repeats]

use rrtformer::api::planners::PlannerKind;
use rrtformer::api::request::ResolvedParams;
use rrtformer::engine::{solve, PlanContext, PlanJob};
use rrtformer::scenes::{generate, Scene};

fn run<const D: usize>(scenes: &[Scene<D>], repeats: usize) -> Vec<f64> {
    let mut times = Vec::new();
    for _ in 0..repeats {
        for s in scenes {
            // The grid in cache, as after decoding a request's map. Until
            // the grid cached its free bounds (696b294) `solve` scanned it
            // right before the planner's clock started; without this the
            // 3D figure reads 1.1 x slower for cold caches alone.
            std::hint::black_box(s.grid.blocked_cells().iter().filter(|&&b| b).count());
            let step = 4.0 * s.grid.resolution();
            let params = ResolvedParams {
                step_size: step,
                goal_tolerance: step,
                goal_bias: 0.05,
                max_time_ms: 1000.0,
                max_iterations: None,
                stop_on_first_solution: true,
                smooth: false,
                cost_weight: 0.0,
                seed: s.seed,
                uniform_ratio: 1.0,
                engage_after: 0,
                inference_lag: 0,
                guided_draws: true,
                engage_on_stall: true,
                model_calls: true,
            };
            let job = PlanJob::new(
                &s.grid,
                s.start,
                s.goal,
                PlannerKind::RrtStar,
                params,
                false,
            )
            .expect("benchmark scenes have free ends");
            let out = solve(&job, &PlanContext::default(), None).expect("rrt_star needs no model");
            times.push(
                out.outcome
                    .stats
                    .time_to_first_solution_ms
                    .unwrap_or(f64::NAN),
            );
        }
    }
    times
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family = args.get(1).map(String::as_str).unwrap_or("paper2d");
    let n: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let repeats: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut times = if family == "paper3d" {
        let scenes: Vec<_> = (0..n).map(generate::paper3d).collect();
        run(&scenes, repeats)
    } else {
        let scenes: Vec<_> = (0..n).map(generate::paper2d).collect();
        run(&scenes, repeats)
    };
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{family}: {} runs, median {:.4} ms, mean {:.4} ms, p90 {:.4} ms",
        times.len(),
        times[times.len() / 2],
        mean,
        times[times.len() * 9 / 10]
    );
}
