//! The planning-session wire types: the bodies of `/v1/sessions` and the
//! messages of its stream. Sessions themselves ([`crate::session`]) work on
//! domain types; the HTTP edge converts to these.

mod de;

use serde::{Deserialize, Serialize};

use super::problem::ErrorCode;
use super::response::PlanResponse;

// `Deserialize` is in `de` (one pass, no untyped buffer).
/// One incremental change, as sent to `POST /v1/sessions/{id}/updates` or
/// over the stream.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Update {
    /// Cells replaced in a rectangle (box in 3D), with ROS
    /// `map_msgs/OccupancyGridUpdate` semantics: `x`, `y` (`z`) is the
    /// lower corner in cells, `data` the new ROS values (−1, 0–100),
    /// row-major with x fastest; the map's value rules and robot-radius
    /// inflation apply as for the initial map. Not for sessions created
    /// from an `obstacles` map (use `obstacles`).
    MapPatch {
        /// First cell column.
        x: usize,
        /// First cell row.
        y: usize,
        /// First cell layer (3D maps only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<usize>,
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// Layers (3D maps only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        depth: Option<usize>,
        /// `width × height (× depth)` ROS values.
        data: Vec<i8>,
    },
    /// Shapes removed and added, for sessions created from an `obstacles`
    /// map. `remove` is applied first, so moving an obstacle is a remove
    /// and an add of the same id. The create request's shapes have the ids
    /// `circles/0`, `rectangles/1`, `spheres/0`, `boxes/2`, … .
    Obstacles {
        /// Ids to remove.
        #[serde(default)]
        remove: Vec<String>,
        /// Shapes to add, each with a new id.
        #[serde(default)]
        add: Vec<NamedObstacle>,
    },
    /// The robot's current position (world coordinates): plan from there.
    Robot {
        /// Position, 2 or 3 numbers.
        position: Vec<f64>,
    },
    /// A new goal (world coordinates).
    Goal {
        /// Position, 2 or 3 numbers.
        position: Vec<f64>,
    },
}

/// A shape with an id, as sent in an `obstacles` update's `add`. Exactly
/// one of the shape fields is given, matching the map's dimension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NamedObstacle {
    /// Unique within the session.
    #[schema(example = "box-7")]
    pub id: String,
    /// 2D `[x, y, r]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circle: Option<Vec<f64>>,
    /// 2D `[x, y, w, h]`: lower-left corner, width, height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rectangle: Option<Vec<f64>>,
    /// 3D `[x, y, z, r]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<Vec<f64>>,
    /// 3D `[x, y, z, w, h, d]`: lower corner and extents.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<Vec<f64>>,
}

/// Why a plan changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// The map changed under the current path.
    Blocked,
    /// The robot reported a position off its path.
    RobotMoved,
    /// The goal changed.
    GoalChanged,
    /// A cheaper path on the same map, found after a re-plan (pushed when
    /// found, and again, trimmed to the robot, with the next robot update).
    Improved,
    /// A patch raised the cell costs under the current path by more than
    /// 10 % of its cost: re-planned on the new costs.
    CostIncreased,
}

/// A `plan` message: the plan for `map_version`, and why it changed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PlanEvent {
    /// The map version the plan is valid on.
    pub map_version: u64,
    /// Why it changed (`null` for the plan sent when a stream opens).
    #[schema(required = true)]
    pub reason: Option<ReplanReason>,
    /// The plan.
    pub plan: PlanResponse,
}

/// `POST /v1/sessions` response.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionCreated {
    /// The session id (UUID v4); use it in the session's URLs.
    pub id: String,
    /// Always 0 for a new session.
    pub map_version: u64,
    /// The first plan.
    pub plan: PlanResponse,
}

/// `GET /v1/sessions/{id}` response.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionInfo {
    /// The session id.
    pub id: String,
    /// The current map version.
    pub map_version: u64,
    /// The robot's last known position.
    pub robot: Vec<f64>,
    /// The current goal.
    pub goal: Vec<f64>,
    /// The latest plan (valid on `map_version`, from `robot` to `goal`).
    pub plan: PlanResponse,
    /// Updates applied so far.
    pub updates_applied: u64,
    /// Re-plans so far (the first plan and improvements not counted).
    pub replans: u64,
    /// Improved plans installed after re-plans.
    pub improvements: u64,
    /// Only with `?include=map`: the map the session plans on now (at
    /// `map_version`), always a `grid` with `cells_base64` — obstacles
    /// inflated by the session's `robot_radius` (what the planner avoids),
    /// 100 for a blocked cell, 0 for a free one, a free cell's cost (the
    /// inflation layer's included) as the least ROS value 1–98 whose cost is
    /// at least it; no −1 (unknown cells were resolved at creation). Read it
    /// with `occupied_threshold` 99 or 100 to keep the costs as costs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<super::map_spec::MapSpec>,
}

// `Deserialize` is in `de` (one pass, and errors that keep their reason).
/// One update or a batch, applied in order and atomically.
#[derive(Debug, utoipa::ToSchema)]
#[serde(untagged)]
pub enum UpdateBatch {
    /// A single update.
    One(Update),
    /// Several updates.
    Many(Vec<Update>),
}

/// `POST /v1/sessions/{id}/updates` response.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct UpdateResult {
    /// The map version after the batch.
    pub map_version: u64,
    /// Whether the plan was recomputed.
    pub replanned: bool,
    /// Why (`null` when the plan was kept: still free on the new map).
    #[schema(required = true)]
    pub reason: Option<ReplanReason>,
    /// The current plan.
    pub plan: PlanResponse,
}

/// A message from a stream client: one update or a batch, with an optional
/// client sequence number echoed in the answer.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StreamRequest {
    /// Echoed in the `ack` or `error`.
    #[serde(default, deserialize_with = "crate::api::integral::option")]
    pub seq: Option<u64>,
    /// One update.
    #[serde(default)]
    pub update: Option<Update>,
    /// Several updates, applied in order and atomically.
    #[serde(default)]
    pub updates: Option<Vec<Update>>,
}

/// A message from the server on a stream.
#[derive(Debug, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StreamMessage {
    /// The plan changed (also sent once when the stream opens).
    Plan(Box<PlanEvent>),
    /// An update message was applied.
    Ack {
        /// The client's `seq`.
        #[schema(required = true)]
        seq: Option<u64>,
        /// The map version after it.
        map_version: u64,
        /// Whether the plan changed (a `plan` message follows).
        replanned: bool,
    },
    /// An update message was rejected; the session is unchanged.
    Error {
        /// The client's `seq`.
        #[schema(required = true)]
        seq: Option<u64>,
        /// The stable error code (`INVALID_UPDATE`, ...).
        code: ErrorCode,
        /// What was wrong.
        detail: String,
    },
}
