//! Session engine tests: atomic batches, keep / trim / re-plan decisions,
//! tree reuse, improvements, and obstacle sessions.

use super::*;
use crate::api::session::NamedObstacle;
use crate::planning::StopReason;
use serde_json::json;

fn request() -> PlanRequest {
    // 20 × 10 free map, resolution 1.
    serde_json::from_value(json!({
        "map": {"format": "grid", "size": [20, 10], "resolution": 1.0, "cells": vec![0; 200]},
        "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
        "params": {"seed": 3, "max_time_ms": 50}
    }))
    .unwrap()
}

fn patch(x: usize, y: usize, width: usize, height: usize, value: i8) -> Update {
    Update::MapPatch {
        x,
        y,
        z: None,
        width,
        height,
        depth: None,
        data: vec![value; width * height],
    }
}

/// A wall at column x over rows 0..9 (row 9 stays open).
fn wall(x: usize) -> Update {
    patch(x, 0, 1, 9, 100)
}

fn robot(x: f64, y: f64) -> Update {
    Update::Robot {
        position: vec![x, y],
    }
}

fn open(req: &PlanRequest, replan_time_ms: Option<f64>) -> Session<2> {
    match AnySession::open(req, replan_time_ms, &PlanContext::default()).unwrap() {
        AnySession::D2(s) => s,
        AnySession::D3(_) => panic!("2D"),
    }
}

fn apply<const D: usize>(s: &mut Session<D>, updates: &[Update]) -> Result<Applied, SessionError> {
    s.apply(updates, &UpdateLimits::default(), &PlanContext::default())
}

/// The plan checked by the independent validator on the session's map,
/// from the robot to the goal.
fn assert_plan_valid<const D: usize>(s: &Session<D>) {
    let plan = s.plan();
    assert!(plan.solved());
    assert!(path_cost_now(s.grid(), plan, DEFAULT_COST_WEIGHT).is_some());
    assert_eq!(plan.path()[0], s.robot());
    assert_eq!(*plan.path().last().unwrap(), s.goal());
}

/// Whether `e` is an invalid update (at `index`, when given).
fn is_invalid_update(e: &SessionError, index: Option<usize>) -> bool {
    matches!(e, SessionError::InvalidUpdate { index: i, .. } if index.is_none_or(|x| x == *i))
}

#[test]
fn a_blocking_patch_replans_around_it_from_the_repaired_tree() {
    let mut s = open(&request(), Some(50.0));
    assert!(s.plan().solved());
    let a = apply(&mut s, &[wall(10)]).unwrap();
    assert_eq!((a.map_version, a.reason), (1, Some(ReplanReason::Blocked)));
    assert!(s.grid().is_blocked([10, 4]));
    assert_plan_valid(&s);
    let run = s.plan().run().unwrap();
    assert!(run.reused_nodes.unwrap() > 10, "{:?}", run.reused_nodes);
    assert_eq!(
        s.plan().stop(),
        PlanStop::Planner(StopReason::FirstSolution)
    );
    // A patch far from the new path keeps it.
    let before = s.plan().path().to_vec();
    let a = apply(&mut s, &[patch(0, 0, 1, 1, 100)]).unwrap();
    assert_eq!((a.map_version, a.reason, a.plan_changed), (2, None, false));
    assert_eq!(s.plan().path(), before);
    // Rewriting cells with the values they have is no change at all.
    let a = apply(&mut s, &[patch(0, 0, 1, 1, 100)]).unwrap();
    assert_eq!(a.map_version, 2);
}

#[test]
fn changes_that_did_not_block_the_path_are_still_repaired_later() {
    // Patch 1 cuts through the tree but not through the path; patch 2
    // blocks the path. The re-plan must re-check the region of patch 1
    // too, or a stale tree edge would cross it (and the validator would
    // turn the plan into an INTERNAL error).
    let mut s = open(&request(), Some(50.0));
    let a = apply(&mut s, &[patch(4, 0, 12, 4, 100)]).unwrap();
    if a.reason.is_some() {
        return; // the first path happened to run through patch 1
    }
    let a = apply(&mut s, &[wall(10)]).unwrap();
    assert_eq!(a.reason, Some(ReplanReason::Blocked));
    assert_plan_valid(&s);
}

#[test]
fn a_bad_update_in_a_batch_changes_nothing() {
    let mut s = open(&request(), None);
    let before = s.plan().path().to_vec();
    let bad = Update::MapPatch {
        x: 19,
        y: 0,
        z: None,
        width: 2,
        height: 1,
        depth: None,
        data: vec![100, 100],
    };
    let e = apply(&mut s, &[wall(10), bad]).unwrap_err();
    assert!(is_invalid_update(&e, Some(1)), "{e:?}");
    assert!(e.to_string().starts_with("updates[1]:"), "{e}");
    assert_eq!(s.map_version(), 0);
    assert_eq!(s.plan().path(), before);
    assert!(
        !s.grid().is_blocked([10, 4]),
        "the valid first update was not applied"
    );
    for bad in [
        Update::MapPatch {
            x: 0,
            y: 0,
            z: None,
            width: 2,
            height: 2,
            depth: None,
            data: vec![0; 3],
        },
        patch(0, 0, 1, 1, 101),
        Update::MapPatch {
            x: 0,
            y: 0,
            z: Some(0),
            width: 1,
            height: 1,
            depth: Some(1),
            data: vec![0],
        },
        robot(25.0, 5.0),
        Update::Goal {
            position: vec![1.0],
        },
        Update::Obstacles {
            remove: vec!["circles/0".into()],
            add: Vec::new(),
        },
    ] {
        let e = apply(&mut s, std::slice::from_ref(&bad)).unwrap_err();
        assert!(is_invalid_update(&e, Some(0)), "{bad:?}: {e:?}");
    }
    let many = vec![robot(1.5, 5.5); UpdateLimits::default().max_batch + 1];
    let e = apply(&mut s, &many).unwrap_err();
    assert!(matches!(e, SessionError::BatchTooLarge { .. }), "{e:?}");
    assert_eq!(s.updates_applied(), 0);
}

#[test]
fn a_robot_on_its_path_trims_it_and_a_robot_off_it_replans() {
    let mut s = open(&request(), None);
    let before = s.plan().clone();
    // A point of the current path, a little way along.
    let p0 = before.path()[0];
    let p1 = before.path()[1];
    let (x, y) = (p0[0] + 0.5 * (p1[0] - p0[0]), p0[1] + 0.5 * (p1[1] - p0[1]));
    let a = apply(&mut s, &[robot(x, y)]).unwrap();
    assert_eq!((a.reason, a.plan_changed), (None, true));
    assert_eq!(s.replans(), 0);
    assert_plan_valid(&s);
    assert_eq!(s.plan().path()[1..], before.path()[1..]);
    assert!(s.plan().cost().unwrap() < before.cost().unwrap());
    // A trim changes the path only: the run's figures stay.
    let (now, was) = (s.plan().run().unwrap(), before.run().unwrap());
    assert_eq!(now.stats, was.stats);
    assert_eq!(now.tree.len(), was.tree.len());
    // Far from the path (more than a step): a re-plan from there.
    let a = apply(&mut s, &[robot(5.5, 0.5)]).unwrap();
    if a.reason.is_some() {
        assert_eq!(a.reason, Some(ReplanReason::RobotMoved));
        assert_eq!(a.map_version, 0);
    }
    assert_plan_valid(&s);
}

#[test]
fn goal_changes_replan_and_a_covered_goal_waits_for_the_map_to_clear() {
    let mut s = open(&request(), None);
    let a = apply(
        &mut s,
        &[Update::Goal {
            position: vec![15.5, 8.5],
        }],
    )
    .unwrap();
    assert_eq!(a.reason, Some(ReplanReason::GoalChanged));
    assert_plan_valid(&s);
    // The world closes over the goal: no path, and the session lives on.
    let tree_nodes = s.plan().tree().len();
    let a = apply(&mut s, &[patch(14, 7, 3, 3, 100)]).unwrap();
    assert_eq!(a.reason, Some(ReplanReason::Blocked));
    let blocked = s.plan();
    assert!(!blocked.solved() && blocked.path().is_empty() && blocked.run().is_none());
    assert_eq!(blocked.stop(), PlanStop::StartOrGoalBlocked);
    assert_eq!(
        (blocked.planner(), blocked.seed()),
        (PlannerKind::RrtStar, 3)
    );
    assert_eq!(blocked.tree().len(), tree_nodes, "the tree is kept");
    assert!(s.improvement().is_none());
    let a = apply(&mut s, &[patch(14, 7, 3, 3, 0)]).unwrap();
    // No path is never "still free": the next map change tries again.
    assert_eq!(a.reason, Some(ReplanReason::Blocked));
    assert_plan_valid(&s);
    assert_eq!(s.replans(), 3);
}

#[test]
fn an_improvement_lowers_the_cost_unless_the_session_moved_on() {
    let limits = PlanContext::default();
    let mut s = open(&request(), Some(30.0));
    apply(&mut s, &[wall(10)]).unwrap();
    let first = s.plan().cost().unwrap();
    let job = s.improvement().expect("a solved plan with a tree");
    let done = job.run(&limits).expect("the improvement ran");
    if s.finish_improvement(done) {
        assert!(s.plan().cost().unwrap() < first);
        assert_eq!(s.improvements(), 1);
        // The next robot update on the path pushes the improved plan again,
        // starting at the robot: clients that had moved on follow it too.
        let (p0, p1) = (s.plan().path()[0], s.plan().path()[1]);
        let on_path = robot(0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1]));
        let a = apply(&mut s, std::slice::from_ref(&on_path)).unwrap();
        assert_eq!(a.reason, Some(ReplanReason::Improved));
        assert_eq!(s.replans(), 1, "not a re-plan");
        let a = apply(&mut s, &[robot(p1[0], p1[1])]).unwrap();
        assert_eq!(a.reason, None, "pushed once");
    }
    assert_plan_valid(&s);
    // A job started before a map change is dropped.
    let job = s.improvement().unwrap();
    let done = job.run(&limits).unwrap();
    apply(&mut s, &[patch(0, 0, 1, 1, 100)]).unwrap();
    let before = s.plan().path().to_vec();
    assert!(!s.finish_improvement(done));
    assert_eq!(s.plan().path(), before);
}

fn obstacles_request() -> PlanRequest {
    serde_json::from_value(json!({
        "map": {"format": "obstacles", "bounds": [[0, 0], [20, 10]], "resolution": 0.5,
                "rectangles": [[9, 0, 2, 4]]},
        "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
        "params": {"seed": 5, "max_time_ms": 50}
    }))
    .unwrap()
}

#[test]
fn obstacle_sessions_add_and_remove_shapes_by_id() {
    let mut s = open(&obstacles_request(), None);
    // A box across the whole corridor above the rectangle: no way through.
    let add = Update::Obstacles {
        remove: Vec::new(),
        add: vec![NamedObstacle {
            id: "door".into(),
            circle: None,
            rectangle: Some(vec![9.0, 4.0, 2.0, 6.0]),
            sphere: None,
            cuboid: None,
        }],
    };
    let a = apply(&mut s, std::slice::from_ref(&add)).unwrap();
    assert_eq!((a.map_version, a.reason), (1, Some(ReplanReason::Blocked)));
    assert!(!s.plan().solved());
    // The same id twice, an unknown id, a patch: rejected, nothing changes.
    for bad in [
        add.clone(),
        Update::Obstacles {
            remove: vec!["nope".into()],
            add: Vec::new(),
        },
        patch(0, 0, 1, 1, 100),
    ] {
        let e = apply(&mut s, &[bad]).unwrap_err();
        assert!(is_invalid_update(&e, Some(0)), "{e:?}");
    }
    assert_eq!(s.map_version(), 1);
    // Removing the initial rectangle opens the bottom.
    let a = apply(
        &mut s,
        &[Update::Obstacles {
            remove: vec!["rectangles/0".into()],
            add: Vec::new(),
        }],
    )
    .unwrap();
    assert_eq!(a.reason, Some(ReplanReason::Blocked));
    assert_plan_valid(&s);
    assert!(s
        .plan()
        .path()
        .iter()
        .all(|p| p[1] < 4.0 || !(9.0..=11.0).contains(&p[0])));
}

#[test]
fn a_3d_session_replans_around_a_blocking_box_patch() {
    let req: PlanRequest = serde_json::from_value(json!({
        "map": {"format": "grid", "size": [16, 8, 8], "resolution": 1.0, "cells": vec![0; 16 * 64]},
        "start": [1.5, 4.5, 4.5], "goal": [14.5, 4.5, 4.5], "planner": "rrt_star",
        "params": {"seed": 9, "max_time_ms": 50}
    }))
    .unwrap();
    let AnySession::D3(mut s) = AnySession::open(&req, None, &PlanContext::default()).unwrap()
    else {
        panic!("3D")
    };
    // A slab across x = 8 leaving only the top layer open.
    let slab = Update::MapPatch {
        x: 8,
        y: 0,
        z: Some(0),
        width: 1,
        height: 8,
        depth: Some(7),
        data: vec![100; 56],
    };
    let a = apply(&mut s, &[slab]).unwrap();
    assert_eq!((a.map_version, a.reason), (1, Some(ReplanReason::Blocked)));
    assert!(s.grid().is_blocked([8, 3, 3]));
    assert_plan_valid(&s);
    assert!(s.plan().path().iter().any(|p| p[2] >= 7.0), "over the slab");
}

#[test]
fn open_refuses_what_a_plan_request_refuses_with_typed_errors() {
    let ctx = PlanContext::default();
    let e = AnySession::open(&request(), Some(0.0), &ctx).unwrap_err();
    assert_eq!(e, SessionError::InvalidReplanTime(0.0));
    let mut req = request();
    req.start = vec![25.0, 5.0].into();
    let e = AnySession::open(&req, None, &ctx).unwrap_err();
    assert!(
        matches!(
            e,
            SessionError::Engine(EngineError::OutsideMap {
                end: crate::engine::End::Start,
                ..
            })
        ),
        "{e:?}"
    );
    req.start = vec![1.5].into();
    let e = AnySession::open(&req, None, &ctx).unwrap_err();
    assert!(
        matches!(&e, SessionError::Engine(EngineError::Rejected(api)) if api.detail.contains("coordinates")),
        "{e:?}"
    );
}

#[test]
fn costs_under_the_path_replan_it_past_the_threshold_and_only_recost_it_below() {
    let mut s = open(&request(), None);
    let before = s.plan().cost().unwrap();
    // A light cost over the whole map (value 1: 1/252 of the worst): the
    // path stays, at its new cost, which the validator agrees with.
    let a = apply(&mut s, &[patch(0, 0, 20, 10, 1)]).unwrap();
    assert_eq!(a.reason, None);
    assert!(a.plan_changed);
    let light = s.plan().cost().unwrap();
    assert!(light > before && light < before * (1.0 + COST_INCREASE_REPLAN));
    assert_plan_valid(&s);
    // A heavy band across the whole height (value 60): every path crosses
    // it, and the rise is past the threshold, so it is re-planned.
    let a = apply(&mut s, &[patch(8, 0, 4, 10, 60)]).unwrap();
    assert_eq!(a.reason, Some(ReplanReason::CostIncreased));
    assert_plan_valid(&s);
    let heavy = s.plan().cost().unwrap();
    let length: f64 = s
        .plan()
        .path()
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum();
    assert!(
        heavy > length + 1.0,
        "the band's cost counts: {heavy} vs {length}"
    );
}

#[test]
fn a_session_with_cost_weight_zero_ignores_cost_patches() {
    let mut req = request();
    req.params.cost_weight = Some(0.0);
    let mut s = open(&req, None);
    let before = s.plan().cost().unwrap();
    let a = apply(&mut s, &[patch(8, 0, 4, 10, 60)]).unwrap();
    assert_eq!(a.reason, None);
    assert_eq!(s.plan().cost().unwrap(), before);
}

/// Updates re-prepare the planning grid only around their edits
/// (`reprepare_within`): after every batch it is exactly the grid that
/// preparing the whole base map again gives, for patches and for shapes,
/// with the robot radius and Nav2's inflation layer.
#[test]
fn updates_keep_the_planning_grid_equal_to_a_full_preparation() {
    let full = |s: &Session<2>| {
        let budget = crate::map::WorkBudget::unlimited();
        prepare_within(&s.world.base, &s.settings.options, &budget).unwrap()
    };
    let mut req = request();
    req.params.robot_radius = Some(0.6);
    req.params.inflation_radius = Some(2.0);
    let mut s = open(&req, None);
    for batch in [
        vec![wall(10)],
        vec![patch(0, 0, 3, 2, 100), patch(17, 8, 3, 2, 40)],
        vec![patch(10, 0, 1, 9, 0)],
        vec![patch(5, 3, 2, 2, -1), patch(6, 4, 4, 1, 100)],
    ] {
        apply(&mut s, &batch).unwrap();
        assert_eq!(s.world.grid, full(&s), "{batch:?}");
    }
    let mut req = obstacles_request();
    req.params.robot_radius = Some(0.4);
    let mut s = open(&req, None);
    let shape = |id: &str, rect: Vec<f64>| NamedObstacle {
        id: id.into(),
        circle: None,
        rectangle: Some(rect),
        sphere: None,
        cuboid: None,
    };
    for (remove, add) in [
        (vec![], vec![shape("a", vec![3.0, 7.0, 1.5, 2.0])]),
        (
            vec!["rectangles/0".to_string()],
            vec![shape("b", vec![0.0, 0.0, 0.7, 0.7])],
        ),
        (vec!["a".to_string()], vec![]),
    ] {
        apply(&mut s, &[Update::Obstacles { remove, add }]).unwrap();
        assert_eq!(s.world.grid, full(&s));
    }
}

/// An update whose map work outlives its deadline is refused whole.
#[test]
fn an_update_past_its_deadline_changes_nothing() {
    let mut s = open(&request(), None);
    let ctx = PlanContext {
        deadline: Some(std::time::Instant::now() - std::time::Duration::from_millis(1)),
        ..PlanContext::default()
    };
    let e = s
        .apply(&[wall(10)], &UpdateLimits::default(), &ctx)
        .unwrap_err();
    assert!(
        matches!(
            e,
            SessionError::MapWork(crate::map::MapError::OutOfTime { .. })
        ),
        "{e:?}"
    );
    assert_eq!(s.map_version(), 0);
    assert!(!s.grid().is_blocked([10, 4]));
    // An obstacles session: re-rasterising is bounded the same way.
    let mut s = open(&obstacles_request(), None);
    let add = Update::Obstacles {
        remove: Vec::new(),
        add: vec![NamedObstacle {
            id: "late".into(),
            circle: Some(vec![15.0, 7.0, 1.0]),
            rectangle: None,
            sphere: None,
            cuboid: None,
        }],
    };
    let e = s.apply(&[add], &UpdateLimits::default(), &ctx).unwrap_err();
    assert!(matches!(e, SessionError::MapWork(_)), "{e:?}");
    assert_eq!(s.map_version(), 0);
}
