//! What the fuzz targets share: limits small enough that one input costs
//! milliseconds, the sessions they edit, and the invariants every target
//! checks (a refusal is fine; a panic, an `INTERNAL` answer — e.g. a path
//! the independent validator rejected — or a rejected update that changed
//! the session is a finding).

use std::sync::OnceLock;

use rrtformer::api::problem::{ApiError, ErrorCode};
use rrtformer::api::request::PlanRequest;
use rrtformer::api::session::Update;
use rrtformer::engine::PlanContext;
use rrtformer::map::MapLimits;
use rrtformer::session::{AnySession, UpdateLimits};

/// Maps of at most 256² (2D) or 64³ (3D) cells, shapes covering at most
/// 2^20 cells.
pub fn limits() -> MapLimits {
    MapLimits {
        max_cells_2d: 1 << 16,
        max_cells_3d: 1 << 18,
        max_raster_cells: 1 << 20,
    }
}

/// A context with [`limits`] and every plan capped at 5 ms.
pub fn context() -> PlanContext {
    PlanContext {
        map: limits(),
        max_time_ms_cap: Some(5.0),
        ..PlanContext::default()
    }
}

/// Panics (a finding) when `result` is an `INTERNAL` error.
pub fn check<T>(result: Result<T, ApiError>) {
    if let Err(e) = result {
        assert_ne!(e.code, ErrorCode::Internal, "INTERNAL: {}", e.detail);
    }
}

/// The sessions the update targets edit: a 2D grid with robot radius and
/// Nav2 inflation costs, a 2D `obstacles` map, a 3D grid.
pub fn sessions() -> &'static [AnySession] {
    static SESSIONS: OnceLock<Vec<AnySession>> = OnceLock::new();
    SESSIONS.get_or_init(|| {
        let mut cells = vec![0; 24 * 16];
        for y in 0..12 {
            cells[12 + 24 * y] = 100;
        }
        let bodies = [
            serde_json::json!({
                "map": {"format": "grid", "size": [24, 16], "resolution": 0.5, "cells": cells},
                "start": [1.25, 1.25], "goal": [10.75, 1.25], "planner": "rrt_star",
                "params": {"seed": 1, "robot_radius": 0.3, "inflation_radius": 1.0}
            }),
            serde_json::json!({
                "map": {"format": "obstacles", "bounds": [[0, 0], [12, 8]], "resolution": 0.25,
                        "circles": [[6, 4, 1.5]], "rectangles": [[2, 0, 0.5, 5]]},
                "start": [0.5, 0.5], "goal": [11.5, 7.5], "planner": "rrt_star",
                "params": {"seed": 2}
            }),
            serde_json::json!({
                "map": {"format": "grid", "size": [10, 8, 6], "cells": vec![0; 480]},
                "start": [0.5, 0.5, 0.5], "goal": [9.5, 7.5, 5.5], "planner": "rrt_star",
                "params": {"seed": 3}
            }),
        ];
        bodies
            .into_iter()
            .map(|b| {
                let req: PlanRequest = serde_json::from_value(b).expect("a valid request");
                AnySession::open(&req, Some(2.0), &context()).expect("a session")
            })
            .collect()
    })
}

/// Applies `updates` to a copy of session `which` (mod the count): a
/// refusal must leave it as it was, and no answer may be `INTERNAL`.
pub fn apply_to_session(which: u8, updates: &[Update]) {
    let all = sessions();
    let mut s = all[usize::from(which) % all.len()].clone();
    let before = s.map_version();
    let limits = UpdateLimits {
        max_patch_cells: 1 << 12,
        max_batch: 16,
        max_obstacle_edits: 16,
    };
    if let Err(e) = s.apply(updates, &limits, &context()) {
        assert_eq!(s.map_version(), before, "a rejected batch changed the map");
        check::<()>(Err(ApiError::from(e)));
    }
}

/// Decodes a map image with the map_server mode and negate flag chosen by
/// `how`: what decodes has one value per pixel, each −1..=100.
pub fn decode_image(bytes: &[u8], how: u8) {
    use rrtformer::map::image::{decode_map_image, MapMode, MapServerMeta};
    let meta = MapServerMeta {
        image: None,
        resolution: 0.05,
        origin: [0.0; 3],
        negate: how & 4 != 0,
        occupied_thresh: 0.65,
        free_thresh: 0.25,
        mode: [MapMode::Trinary, MapMode::Scale, MapMode::Raw][usize::from(how & 3) % 3],
    };
    if let Ok(([w, h], values)) = decode_map_image(bytes, &meta, &limits()) {
        assert_eq!(values.len(), w * h);
        assert!(values.iter().all(|v| (-1..=100).contains(v)));
    }
}
