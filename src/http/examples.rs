//! The request and response examples of the OpenAPI document: the
//! repository's own `examples/*.json` files and a captured response. The
//! handlers' annotations embed them; this module imports no handler.

/// The request examples: name, summary and file text (the repository's own
/// `examples/*.json`).
pub const PLAN_EXAMPLES: [(&str, &str, &str); 4] = [
    (
        "grid_2d",
        "grid: a 20×15 grid of ROS cell values",
        include_str!("../../examples/grid_2d.json"),
    ),
    (
        "obstacles_2d",
        "obstacles: circles and rectangles on a 20×20 m map",
        include_str!("../../examples/obstacles_2d.json"),
    ),
    (
        "occupancy_grid",
        "occupancy_grid: a ROS nav_msgs/OccupancyGrid as rosbridge sends it",
        include_str!("../../examples/occupancy_grid.json"),
    ),
    (
        "obstacles_3d",
        "obstacles: spheres and boxes in a 10 m cube (3D)",
        include_str!("../../examples/obstacles_3d.json"),
    ),
];

/// The JSON of example `name` from [`PLAN_EXAMPLES`].
///
/// Only called while the document is built, at start-up; the files are
/// compiled in and a unit test proves each parses as a `PlanRequest`.
pub fn plan_example(name: &str) -> serde_json::Value {
    let text = PLAN_EXAMPLES
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, text)| *text)
        .expect("plan_example is only called with names from PLAN_EXAMPLES");
    serde_json::from_str(text).expect("examples/*.json are valid JSON (unit-tested)")
}

/// A real `POST /v1/plan` response: `rrtformer plan examples/grid_2d.json`
/// as captured in `openapi/examples/grid_2d.response.json` (timings are
/// from the machine that ran it).
pub const PLAN_RESPONSE_EXAMPLE: &str =
    include_str!("../../openapi/examples/grid_2d.response.json");

/// [`PLAN_RESPONSE_EXAMPLE`] as JSON (document build only; unit-tested).
pub fn plan_response_example() -> serde_json::Value {
    serde_json::from_str(PLAN_RESPONSE_EXAMPLE)
        .expect("the response example is valid JSON (unit-tested)")
}
