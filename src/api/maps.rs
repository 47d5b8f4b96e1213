//! Stored maps and batch planning, as JSON DTOs: the map reference a plan,
//! batch or session may send instead of a map, a stored map's metadata,
//! and the batch request and its results.

use serde::{Deserialize, Serialize};

use super::map_spec::MapSpec;
use super::nav_path::OutputFormat;
use super::pose::Position;
use super::problem::Problem;
use super::request::{PlanParams, PlanQuery};
use super::response::PlanResponse;

/// Longest map id.
pub const MAX_MAP_ID_LEN: usize = 128;

/// Whether `id` is a valid map id: 1–128 characters from `A–Z a–z 0–9 . _ -`
/// (safe in a URL path segment as is).
pub fn valid_map_id(id: &str) -> bool {
    (1..=MAX_MAP_ID_LEN).contains(&id.len())
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
}

/// `{"id": "…"}` in place of a map: a map stored with `PUT /v1/maps/{id}`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MapRef {
    /// The stored map's id.
    #[schema(example = "warehouse")]
    pub id: String,
    /// The digest the client expects (`digest` of the stored map, its
    /// `ETag` without quotes): a map replaced since answers `409
    /// MAP_CHANGED` instead of planning on the new one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub digest: Option<String>,
}

/// A stored map's metadata (`PUT` and `GET /v1/maps/{id}`, the list).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MapInfo {
    /// The id it was stored under.
    pub id: String,
    /// sha256 (hex) of the map as stored (its JSON); also the `ETag`.
    pub digest: String,
    /// The format it was sent in (`grid`, `occupancy_grid`, `costmap`,
    /// `image`, `obstacles`).
    pub format: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Cells per axis, x first.
    pub size: Vec<usize>,
    /// World units per cell.
    pub resolution: f64,
    /// World position of cell 0's lower corner.
    pub origin: Vec<f64>,
    /// The map's frame (`PoseStamped` ends must name it).
    pub frame_id: String,
    /// Whether its cells carry traversal costs (see cost maps).
    pub has_costs: bool,
    /// Bytes it holds in the store's budget now: the map as sent plus each
    /// planning grid built from it (one per set of map parameters used).
    pub bytes: u64,
}

/// `GET /v1/maps` body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MapList {
    /// The caller's stored maps, by id.
    pub maps: Vec<MapInfo>,
}

/// `GET /v1/maps/{id}` body: the metadata, and with `?include=map` the map
/// as stored.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct StoredMap {
    /// The metadata.
    #[serde(flatten)]
    pub info: MapInfo,
    /// The map as it was sent (only with `?include=map`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSpec>,
}

/// `POST /v1/plan/batch` body: one map, many queries.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchRequest {
    /// The map, inline in any format or `{"id": …}` for a stored one; it is
    /// built once for all queries (once per distinct set of map
    /// parameters).
    pub map: MapSpec,
    /// The queries, answered in this order.
    #[schema(min_items = 1)]
    pub queries: Vec<BatchQuery>,
}

/// One query of a batch: a plan request without its map.
#[derive(Debug, Clone, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchQuery {
    /// Start, as in `POST /v1/plan`.
    #[schema(example = json!([2.5, 2.5]))]
    pub start: Position,
    /// Goal, as in `POST /v1/plan`.
    #[schema(example = json!([17.5, 2.5]))]
    pub goal: Position,
    /// Planner name (also `planner_id`), as in `POST /v1/plan`.
    #[serde(default, alias = "planner_id")]
    pub planner: Option<String>,
    /// Parameters, as in `POST /v1/plan`.
    #[serde(default)]
    pub params: PlanParams,
    /// As in `POST /v1/plan`.
    #[serde(default)]
    pub output: OutputFormat,
}

impl BatchQuery {
    /// The query as the engine takes it.
    pub fn query(&self) -> PlanQuery<'_> {
        PlanQuery {
            start: &self.start,
            goal: &self.goal,
            planner: self.planner.as_deref(),
            params: &self.params,
            output: self.output,
        }
    }
}

/// One query's answer: its plan, or the problem that refused it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum BatchItem {
    /// Planned (solved or not, as `POST /v1/plan` answers with 200).
    Plan(Box<PlanResponse>),
    /// Refused, as `POST /v1/plan` would refuse it alone.
    Problem(Problem),
}

/// `POST /v1/plan/batch` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct BatchResponse {
    /// One item per query, in the queries' order.
    pub results: Vec<BatchItem>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_ids_are_url_safe_and_bounded() {
        assert!(valid_map_id("warehouse-2.v1_a"));
        assert!(!valid_map_id(""));
        assert!(!valid_map_id("a/b"));
        assert!(!valid_map_id("a b"));
        assert!(!valid_map_id(&"x".repeat(129)));
        assert!(valid_map_id(&"x".repeat(128)));
    }
}
