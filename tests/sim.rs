//! `rrtformer sim` end to end: the world's patches reproduce its true map
//! when applied to the map the server was given; the swept-segment check
//! flags a robot that drives through the moving box; and short `turtlebot`
//! episodes against the in-process service (bundled models, real
//! WebSocket) reach the goal with zero collisions.

mod common;

use std::path::Path;

use rrtformer::http::config::Config;
use rrtformer::sim::episode::{advance, SessionOptions};
use rrtformer::sim::scenarios::{Scenario, ScenarioKind};
use rrtformer::sim::world::{apply_patch, World};
use rrtformer::sim::{run_episodes, Server};
use rrtformer::validate::segment_is_free;

fn turtlebot(seed: u64) -> Scenario {
    Scenario::build(ScenarioKind::Turtlebot, seed, Path::new(".")).unwrap()
}

#[test]
fn patches_applied_to_the_initial_map_track_the_true_map() {
    for seed in 0..3 {
        let mut world = turtlebot(seed).world;
        let size = world.static_map().size();
        // What the server holds: the initial cells, then every patch.
        let mut server: Vec<bool> = world.cells().iter().map(|&v| v >= 65).collect();
        let mut changed_ticks = 0;
        for _ in 0..300 {
            let patches = world.step(0.1, [0.1, 0.1]);
            changed_ticks += usize::from(!patches.is_empty());
            for p in &patches {
                apply_patch(&mut server, size, p);
            }
            assert_eq!(server, world.occupancy(), "seed {seed}");
        }
        // The box moves 0.02 m a tick, 0.4 cells: the map changes often.
        assert!(changed_ticks > 50, "seed {seed}: {changed_ticks}");
    }
}

#[test]
fn the_sweep_check_flags_a_drive_through_the_moving_box() {
    let s = turtlebot(0);
    let world: &World = &s.world;
    let m = world.movers()[0].clone();
    // A straight drive across the box's centre, from 0.5 m left of it.
    let a = [m.centre[0] - 0.5, m.centre[1]];
    let b = [m.centre[0] + 0.5, m.centre[1]];
    assert!(!segment_is_free(world.truth(), a, b));
    // Walking the same line in 0.025 m ticks hits it in some tick.
    let mut robot = a;
    let mut hits = 0;
    for _ in 0..40 {
        let (swept, _) = advance(&[a, b], robot, 0.025);
        hits += swept
            .windows(2)
            .filter(|w| !segment_is_free(world.truth(), w[0], w[1]))
            .count();
        robot = *swept.last().unwrap();
    }
    assert!(hits > 0);
    // A static box is flagged too; the free corridor at y = 0.5 is not.
    let stat = world.static_map();
    assert!(!segment_is_free(stat, [1.2, 0.5], [1.8, 2.5]));
    assert!(segment_is_free(stat, [0.2, 0.5], [4.8, 0.5]));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn turtlebot_episodes_reach_the_goal_without_collisions() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = Config {
        workers: 2,
        models: root.join("models/manifest.json").display().to_string(),
        ..Config::default()
    };
    // The library never fetches ONNX Runtime; the binary and this helper do.
    common::ensure_onnxruntime();
    let server = Server::start(config).await.expect("in-process server");
    let opts = SessionOptions {
        replan_time_ms: 30.0,
        initial_time_ms: 300.0,
        ..SessionOptions::default()
    };
    let episodes = run_episodes(
        &server.endpoint,
        &[ScenarioKind::Turtlebot],
        0..2,
        &root.join("assets/maps/nav2"),
        &opts,
        2,
    )
    .await;
    server.stop().await.expect("the in-process server drains");
    assert_eq!(episodes.len(), 2);
    for e in &episodes {
        let c = &e.counters;
        assert_eq!(e.failure, None, "seed {}", e.seed);
        assert!(e.reached, "seed {}: {} ticks", e.seed, c.ticks);
        assert_eq!(c.collisions, 0, "seed {}", e.seed);
        assert!(c.errors.is_empty(), "seed {}: {:?}", e.seed, c.errors);
        // Every tick was answered and timed; the robot went the distance.
        assert_eq!(
            (c.replan_latency_ms.len() + c.ack_latency_ms.len()) as u64,
            c.ticks
        );
        let optimal = e.optimal.expect("a static path");
        assert!(c.travelled >= 0.9 * optimal && c.travelled < 3.0 * optimal);
        assert!(c.ticks as f64 >= 0.9 * optimal / 0.025);
    }
}
