//! The browser viewer at `/viewer`: a page, its script and stylesheet
//! (`viewer/*`, plain files embedded in the binary like `/docs`, so the page
//! needs no internet access), and the example plan requests it offers: the
//! repository's `examples/*.json`, the bundled nav2 maps as `image`
//! requests, and `turtlebot`, the session `rrtformer sim --scenario
//! turtlebot` opens (built by the sim's own scenario code, so the page's
//! TurtleBot button and the sim cannot drift apart), with the scenario's
//! moving box, speed and tick in its list entry.

use std::sync::LazyLock;

use axum::body::Bytes;
use axum::extract::Path;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::docs::asset;
use crate::api::problem::{ApiError, ErrorCode};

/// The page.
pub const INDEX_HTML: &[u8] = include_bytes!("viewer/index.html");
/// Its script.
pub const APP_JS: &[u8] = include_bytes!("viewer/app.js");
/// Its stylesheet.
pub const APP_CSS: &[u8] = include_bytes!("viewer/app.css");

/// An example plan request (`name`, summary, request JSON text).
type Example = (&'static str, &'static str, String);

/// The seed of the `turtlebot` example: the first episode of `rrtformer
/// sim --scenario turtlebot`.
pub const TURTLEBOT_SEED: u64 = 0;

/// The `turtlebot` example: the sim's session body for its scenario of
/// [`TURTLEBOT_SEED`] (map with the box at tick 0, start, goal, the sim's
/// planner and budgets) and the scenario's motion. `None` if the sim could
/// not build it (it always can: the scenario needs no file).
fn turtlebot_example() -> Option<(String, ScenarioInfo)> {
    use crate::sim::episode::{session_body, SessionOptions};
    use crate::sim::scenarios::{Scenario, ScenarioKind};
    use crate::sim::world::Shape;
    let kind = ScenarioKind::Turtlebot;
    let s = Scenario::build(kind, TURTLEBOT_SEED, std::path::Path::new(".")).ok()?;
    let body = session_body(
        &s.world,
        s.start,
        s.goal,
        s.seed,
        &SessionOptions::default(),
    );
    let movers = s
        .world
        .movers()
        .iter()
        .map(|m| {
            let (shape, half, radius) = match m.shape {
                Shape::Box { half } => ("box", Some(half), None),
                Shape::Circle { radius } => ("circle", None, Some(radius)),
            };
            MoverInfo {
                shape,
                half,
                radius,
                centre: m.centre,
                velocity: m.velocity,
            }
        })
        .collect();
    let info = ScenarioInfo {
        name: kind.name(),
        seed: s.seed,
        speed: s.speed,
        dt: s.dt,
        max_ticks: s.max_ticks,
        robot_radius: s.world.robot_radius(),
        movers,
    };
    Some((body.to_string(), info))
}

/// A moving-obstacle scenario of `rrtformer sim`: what the page needs to
/// run it as the sim does (`src/sim`).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ScenarioInfo {
    /// The sim's name for it (`rrtformer sim --scenario`).
    pub name: &'static str,
    /// Its seed.
    pub seed: u64,
    /// Robot speed, world units per second.
    pub speed: f64,
    /// Simulated seconds per tick.
    pub dt: f64,
    /// Ticks after which the sim gives up.
    pub max_ticks: u64,
    /// Robot radius (the true map's obstacles are inflated by it).
    pub robot_radius: f64,
    /// The moving obstacles at tick 0 (their cells are blocked in the
    /// example's map).
    pub movers: Vec<MoverInfo>,
}

/// A moving obstacle: it moves at `velocity`, bounces off the static map
/// and the border, and waits for the robot (`src/sim/world.rs`).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct MoverInfo {
    /// `box` or `circle`.
    pub shape: &'static str,
    /// A box's half width and half height.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half: Option<[f64; 2]>,
    /// A circle's radius.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Its centre at tick 0.
    pub centre: [f64; 2],
    /// World units per second.
    pub velocity: [f64; 2],
}

/// A nav2 map (PGM + YAML, `assets/maps/nav2/`) as an `image` plan
/// request, with the start and goal of its first `nav2-real` scene.
fn nav2_request(pgm: &[u8], yaml: &str) -> String {
    use base64::Engine;
    let ends = crate::map::image::MapServerMeta::from_yaml(yaml)
        .and_then(|meta| {
            let (opts, limits) = (
                crate::map::MapOptions::default(),
                crate::map::MapLimits::default(),
            );
            crate::map::image::grid_from_map_image(pgm, &meta, &opts, &limits)
        })
        .ok()
        .and_then(|grid| crate::scenes::generate::nav2_real(&[grid], 0))
        .map(|s| (s.start, s.goal));
    let (start, goal) = ends.unwrap_or(([0.0; 2], [0.0; 2]));
    let yaml: String = yaml
        .lines()
        .filter(|l| !l.trim_start().starts_with("image:"))
        .map(|l| format!("{l}\n"))
        .collect();
    serde_json::json!({
        "map": {"format": "image", "yaml": yaml,
                "image_base64": base64::engine::general_purpose::STANDARD.encode(pgm)},
        "start": start, "goal": goal, "planner": "rrt_star",
        "params": {"max_time_ms": 1000, "seed": 7}
    })
    .to_string()
}

/// Every example, built once, with its list entry (the body is shared,
/// not copied, by every answer).
static EXAMPLES: LazyLock<Vec<(ExampleInfo, Bytes)>> = LazyLock::new(|| {
    let mut all: Vec<(ExampleInfo, Bytes)> = examples_text()
        .into_iter()
        .map(|(name, summary, text)| {
            let dimension = dimension_of(&text);
            let info = ExampleInfo {
                name,
                summary,
                dimension,
                scenario: None,
            };
            (info, Bytes::from(text))
        })
        .collect();
    if let Some((text, scenario)) = turtlebot_example() {
        let info = ExampleInfo {
            name: "turtlebot",
            summary: "the paper's TurtleBot world (rrtformer sim --scenario turtlebot, seed 0)",
            dimension: 2,
            scenario: Some(scenario),
        };
        all.push((info, Bytes::from(text)));
    }
    all
});

/// Every example's name, summary and request JSON.
fn examples_text() -> Vec<Example> {
    let file = |name, summary, text: &str| (name, summary, text.to_string());
    vec![
        file(
            "grid_2d",
            "grid: 20 × 15 ROS cell values with a wall",
            include_str!("../../examples/grid_2d.json"),
        ),
        file(
            "grid_3d",
            "grid: 20³ cells with a slab (3D)",
            include_str!("../../examples/grid_3d.json"),
        ),
        file(
            "occupancy_grid",
            "occupancy_grid: a ROS nav_msgs/OccupancyGrid",
            include_str!("../../examples/occupancy_grid.json"),
        ),
        file(
            "costmap",
            "costmap: a Nav2 costmap with a costly band",
            include_str!("../../examples/costmap.json"),
        ),
        file(
            "image_pgm",
            "image: a PGM with its map_server fields",
            include_str!("../../examples/image_pgm.json"),
        ),
        file(
            "image_png",
            "image: a PNG with its map_server fields",
            include_str!("../../examples/image_png.json"),
        ),
        file(
            "obstacles_2d",
            "obstacles: circles and rectangles",
            include_str!("../../examples/obstacles_2d.json"),
        ),
        file(
            "obstacles_3d",
            "obstacles: spheres and boxes (3D)",
            include_str!("../../examples/obstacles_3d.json"),
        ),
        file(
            "nav2_tb3_sandbox",
            "nav2 tb3_sandbox (384 × 384)",
            include_str!("../../examples/nav2_tb3_sandbox.json"),
        ),
        file(
            "nav2_compute_path_to_pose",
            "a Nav2 ComputePathToPose-shaped request",
            include_str!("../../examples/nav2_compute_path_to_pose.json"),
        ),
        (
            "nav2_depot",
            "nav2 depot",
            nav2_request(
                include_bytes!("../../assets/maps/nav2/depot.pgm"),
                include_str!("../../assets/maps/nav2/depot.yaml"),
            ),
        ),
        (
            "nav2_warehouse",
            "nav2 warehouse (1006 × 1674)",
            nav2_request(
                include_bytes!("../../assets/maps/nav2/warehouse.pgm"),
                include_str!("../../assets/maps/nav2/warehouse.yaml"),
            ),
        ),
    ]
}

/// One entry of `GET /viewer/examples`.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ExampleInfo {
    /// Name for `GET /viewer/examples/{name}`.
    pub name: &'static str,
    /// What it is.
    pub summary: &'static str,
    /// 2 or 3.
    pub dimension: usize,
    /// For a sim scenario's session (`turtlebot`): its moving obstacles,
    /// speed and tick.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<ScenarioInfo>,
}

/// `GET /viewer/examples` body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExampleList {
    /// The examples.
    pub examples: Vec<ExampleInfo>,
}

fn dimension_of(text: &str) -> usize {
    let v: serde_json::Value = serde_json::from_str(text).unwrap_or_default();
    v["start"].as_array().map_or(2, |a| a.len().max(2))
}

/// `GET /viewer`.
#[utoipa::path(get, path = "/viewer", tag = "documentation", operation_id = "viewer",
    summary = "The browser viewer",
    description = "Plan on a map by clicking, and follow a planning session as it re-plans \
                   (docs/viewer.md). Served from the binary; needs no internet access.",
    responses((status = 200, description = "The page.", content_type = "text/html")))]
pub async fn page() -> Response {
    asset(INDEX_HTML, "text/html; charset=utf-8")
}

/// `GET /viewer/app.js`.
#[utoipa::path(get, path = "/viewer/app.js", tag = "documentation", operation_id = "viewer_js",
    summary = "The viewer's script",
    responses((status = 200, description = "JavaScript.", content_type = "text/javascript")))]
pub async fn script() -> Response {
    asset(APP_JS, "text/javascript; charset=utf-8")
}

/// `GET /viewer/app.css`.
#[utoipa::path(get, path = "/viewer/app.css", tag = "documentation", operation_id = "viewer_css",
    summary = "The viewer's stylesheet",
    responses((status = 200, description = "CSS.", content_type = "text/css")))]
pub async fn style() -> Response {
    asset(APP_CSS, "text/css; charset=utf-8")
}

/// `GET /viewer/examples`.
#[utoipa::path(get, path = "/viewer/examples", tag = "documentation",
    operation_id = "viewer_examples", summary = "The viewer's example requests",
    description = "The repository's example plan requests and the bundled nav2 maps.",
    responses((status = 200, description = "The examples.", body = ExampleList)))]
pub async fn examples() -> Json<ExampleList> {
    Json(ExampleList {
        examples: EXAMPLES.iter().map(|(info, _)| info.clone()).collect(),
    })
}

/// `GET /viewer/examples/{name}`.
#[utoipa::path(get, path = "/viewer/examples/{name}", tag = "documentation",
    operation_id = "viewer_example", summary = "One example plan request",
    params(("name" = String, Path, description = "A name from `GET /viewer/examples`.")),
    responses(
        (status = 200, description = "A `POST /v1/plan` body.", content_type = "application/json"),
        (status = 404, response = super::responses::NotFound),
    ))]
pub async fn example(Path(name): Path<String>) -> Result<Response, ApiError> {
    let (_, text) = EXAMPLES
        .iter()
        .find(|(info, _)| info.name == name)
        .ok_or_else(|| {
            ApiError::new(
                ErrorCode::NotFound,
                format!("no example {name:?}; see /viewer/examples"),
            )
        })?;
    Ok((
        StatusCode::OK,
        [
            (header::CONTENT_TYPE, "application/json"),
            (header::CACHE_CONTROL, "public, max-age=3600"),
        ],
        text.clone(),
    )
        .into_response())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::request::PlanRequest;

    #[test]
    fn every_example_is_a_plan_request_with_its_dimension() {
        for (name, _, text) in examples_text() {
            let req: PlanRequest =
                serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
            let dim = if name.ends_with("3d") { 3 } else { 2 };
            assert_eq!(dimension_of(&text), dim, "{name}");
            assert_eq!(req.start.coords(dim).len(), dim);
        }
    }

    #[test]
    fn the_turtlebot_example_is_the_sims_first_episode() {
        use crate::sim::scenarios::{Scenario, ScenarioKind};
        let (text, info) = turtlebot_example().expect("the scenario builds");
        let req: PlanRequest = serde_json::from_str(&text).unwrap();
        let s = Scenario::build(
            ScenarioKind::Turtlebot,
            TURTLEBOT_SEED,
            std::path::Path::new("."),
        )
        .unwrap();
        assert_eq!(req.start.coords(2), s.start.to_vec());
        assert_eq!(req.goal.coords(2), s.goal.to_vec());
        assert_eq!(req.params.replan_time_ms, Some(50.0));
        assert_eq!((info.speed, info.dt, info.movers.len()), (0.25, 0.1, 1));
        let m = &info.movers[0];
        assert_eq!((m.shape, m.half), ("box", Some([0.2, 0.2])));
        assert_eq!(m.centre, s.world.movers()[0].centre);
        // Listed with its scenario, and served.
        let listed = EXAMPLES
            .iter()
            .find(|(i, _)| i.name == "turtlebot")
            .unwrap();
        assert!(listed.0.scenario.is_some());
        assert_eq!(listed.1, Bytes::from(text));
    }
}
