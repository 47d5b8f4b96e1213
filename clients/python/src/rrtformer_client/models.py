"""The service's JSON bodies as typed dictionaries.

Each class or alias is named after the schema of ``openapi/openapi.json``
it mirrors (``components.schemas``); the union members of ``Update`` and
``StreamMessage``, which the document writes inline, are named after their
``type``. Two ROS poses differ: a ``PoseStamped`` end's ``Pose`` (strict:
``Point3``, a full ``Quaternion`` or null) and a map origin's ``MapOrigin``
(lenient: every number defaults). Requests are plain dictionaries of these shapes and responses come back as the decoded
JSON, so nothing is converted on the way and fields a newer service adds
pass through. ``tests/test_schema_sync.py`` checks every field, type and
required key here against the document.
"""

from typing import Any, Dict, List, Optional, Union

from typing_extensions import Literal, NotRequired, TypedDict

# --- enumerations -----------------------------------------------------------

PlanStatus = Literal["solved", "no_valid_path", "timeout", "no_path"]
ReplanReason = Literal["blocked", "robot_moved", "goal_changed", "improved", "cost_increased"]
MapMode = Literal["trinary", "scale", "raw"]
OutputFormat = Literal["path", "nav_msgs/Path"]
ErrorCode = Literal[
    "INVALID_REQUEST",
    "INVALID_MAP",
    "MAP_TOO_LARGE",
    "BUDGET_EXCEEDED",
    "START_OUTSIDE_MAP",
    "GOAL_OUTSIDE_MAP",
    "START_OCCUPIED",
    "GOAL_OCCUPIED",
    "FRAME_MISMATCH",
    "INVALID_PARAMETER",
    "UNKNOWN_PLANNER",
    "UNSUPPORTED_MEDIA_TYPE",
    "PAYLOAD_TOO_LARGE",
    "NOT_FOUND",
    "METHOD_NOT_ALLOWED",
    "OVERLOADED",
    "UNAUTHORIZED",
    "MODEL_UNAVAILABLE",
    "INVALID_UPDATE",
    "TOO_MANY_SESSIONS",
    "RATE_LIMITED",
    "MAP_NOT_FOUND",
    "MAP_CHANGED",
    "PRECONDITION_FAILED",
    "INTERNAL",
]
NegateFlag = Union[bool, Literal[0, 1]]

# --- ROS messages (geometry_msgs, std_msgs, nav_msgs) -------------------------


class Header(TypedDict):
    """``std_msgs/Header``: only ``frame_id`` is read."""

    stamp: NotRequired[Dict[str, Any]]
    frame_id: NotRequired[str]


class Point3(TypedDict):
    """``geometry_msgs/Point``."""

    x: float
    y: float
    z: NotRequired[float]


class Quaternion(TypedDict):
    """``geometry_msgs/Quaternion``."""

    x: float
    y: float
    z: float
    w: float


class Pose(TypedDict):
    """``geometry_msgs/Pose``."""

    position: Point3
    orientation: NotRequired[Optional[Quaternion]]


class MapOriginPoint(TypedDict, total=False):
    """``geometry_msgs/Point`` of a map's origin: each coordinate defaults to 0 (``z`` is ignored)."""

    x: float
    y: float
    z: float


class MapOriginQuaternion(TypedDict, total=False):
    """``geometry_msgs/Quaternion`` of a map's origin: must be the identity (``w`` defaults to 1, the rest to 0)."""

    x: float
    y: float
    z: float
    w: float


class MapOrigin(TypedDict):
    """``geometry_msgs/Pose`` as a map's origin (``MapMetaData``, ``CostmapMetaData``): the pose of
    cell (0, 0)'s lower-left corner; ``orientation`` defaults to the identity."""

    position: MapOriginPoint
    orientation: NotRequired[MapOriginQuaternion]


class PoseStamped(TypedDict):
    """``geometry_msgs/PoseStamped``; ``header.frame_id`` must be the map's."""

    pose: Pose
    header: NotRequired[Optional[Header]]


class MapMetaData(TypedDict):
    """``nav_msgs/MapMetaData``."""

    resolution: float
    width: int
    height: int
    origin: MapOrigin
    map_load_time: NotRequired[Any]


class NavPath(TypedDict):
    """``nav_msgs/Path``, in a response that asked for ``"output": "nav_msgs/Path"``."""

    header: Header
    poses: List[PoseStamped]


Position = Union[List[float], PoseStamped]
"""World coordinates (2 or 3 numbers) or a ``PoseStamped`` in the map's frame."""

# --- maps -------------------------------------------------------------------


class GridSpec(TypedDict):
    """Explicit ROS cell values, row-major, x fastest; exactly one of ``cells`` / ``cells_base64``."""

    format: Literal["grid"]
    size: List[int]
    resolution: NotRequired[float]
    origin: NotRequired[Optional[List[float]]]
    cells: NotRequired[Optional[List[int]]]
    cells_base64: NotRequired[Optional[str]]


OccupancyData = Union[List[int], str]


class OccupancyGridSpec(TypedDict):
    """A ROS ``nav_msgs/OccupancyGrid`` as rosbridge serialises it."""

    format: Literal["occupancy_grid"]
    info: MapMetaData
    data: OccupancyData
    header: NotRequired[Header]


class CostmapMetaData(TypedDict):
    """``nav2_msgs/CostmapMetaData``."""

    resolution: float
    size_x: int
    size_y: int
    origin: MapOrigin
    map_load_time: NotRequired[Any]
    update_time: NotRequired[Any]
    layer: NotRequired[Optional[str]]


CostmapData = Union[List[int], str]


class CostmapSpec(TypedDict):
    """A Nav2 ``nav2_msgs/Costmap``: 0 free, 1–252 cost, 253 inscribed, 254 lethal, 255 unknown."""

    format: Literal["costmap"]
    metadata: CostmapMetaData
    data: CostmapData
    header: NotRequired[Header]


class ImageSpec(TypedDict):
    """A map_server image (PGM or PNG, base64) with its YAML text or its fields."""

    format: Literal["image"]
    image_base64: str
    yaml: NotRequired[Optional[str]]
    resolution: NotRequired[Optional[float]]
    origin: NotRequired[Optional[List[float]]]
    negate: NotRequired[Optional[NegateFlag]]
    occupied_thresh: NotRequired[Optional[float]]
    free_thresh: NotRequired[Optional[float]]
    mode: NotRequired[Optional[MapMode]]


class ObstaclesSpec(TypedDict):
    """Shapes rasterised onto a grid: circles and rectangles (2D), spheres and boxes (3D)."""

    format: Literal["obstacles"]
    bounds: List[List[float]]
    resolution: NotRequired[float]
    circles: NotRequired[List[List[float]]]
    rectangles: NotRequired[List[List[float]]]
    spheres: NotRequired[List[List[float]]]
    boxes: NotRequired[List[List[float]]]


class MapRef(TypedDict):
    """``{"id": …}`` in place of a map: the map stored under ``id`` (``PUT /v1/maps/{id}``).

    With ``digest`` (the stored map's ``MapInfo.digest``) a map replaced
    since is refused (409 ``MAP_CHANGED``) instead of planned on.
    """

    id: str
    digest: NotRequired[Optional[str]]


MapSpec = Union[GridSpec, OccupancyGridSpec, CostmapSpec, ImageSpec, ObstaclesSpec, MapRef]
"""A map in one of five formats (chosen by ``format``), or a ``MapRef`` to a stored one."""

# --- planning ---------------------------------------------------------------


class PlanParams(TypedDict, total=False):
    """Planner parameters; every one has a documented default (docs/api.md)."""

    step_size: Optional[float]
    goal_tolerance: Optional[float]
    goal_bias: Optional[float]
    max_time_ms: Optional[float]
    max_iterations: Optional[int]
    stop_on_first_solution: Optional[bool]
    robot_radius: Optional[float]
    occupied_threshold: Optional[int]
    allow_unknown: Optional[bool]
    cost_weight: Optional[float]
    lethal_threshold: Optional[int]
    inflation_radius: Optional[float]
    cost_scaling_factor: Optional[float]
    smooth: Optional[bool]
    seed: Optional[int]
    uniform_ratio: Optional[float]
    engage_after: Optional[int]
    inference_lag: Optional[int]
    replan_time_ms: Optional[float]


class PlanRequest(TypedDict):
    """``POST /v1/plan`` and ``POST /v1/sessions`` body."""

    map: MapSpec
    start: Position
    goal: Position
    planner: NotRequired[Optional[str]]
    params: NotRequired[PlanParams]
    output: NotRequired[OutputFormat]
    include_tree: NotRequired[bool]


class ModelRef(TypedDict):
    """The learned model that guided sampling (``rrt_star_former`` only)."""

    name: str
    sha256: str
    encoder_sha256: str


class ResponseStats(TypedDict):
    """Statistics of a run (times in milliseconds, costs in world units)."""

    time_to_first_solution_ms: Optional[float]
    iterations_to_first_solution: Optional[int]
    nodes_at_first_solution: Optional[int]
    initial_cost: Optional[float]
    final_cost: Optional[float]
    planning_time_ms: float
    iterations: int
    nodes: int
    collision_checks: int
    cost_history: List[List[float]]
    stop_reason: str
    smoothed_cost: NotRequired[Optional[float]]
    reused_nodes: NotRequired[Optional[int]]
    learned_samples: NotRequired[Optional[int]]
    uniform_samples: NotRequired[Optional[int]]
    inference_calls: NotRequired[Optional[int]]
    inference_time_ms: NotRequired[Optional[float]]
    inference_wait_ms: NotRequired[Optional[float]]
    encoder_time_ms: NotRequired[Optional[float]]
    encoder_cache_hit: NotRequired[Optional[bool]]
    engaged_at_iteration: NotRequired[Optional[int]]
    model_stalls: NotRequired[Optional[int]]


class PlanResponse(TypedDict):
    """``POST /v1/plan`` answer, and every plan of a session."""

    status: PlanStatus
    nav2_error_code: int
    path: List[List[float]]
    cost: Optional[float]
    planner: str
    seed: int
    stats: ResponseStats
    length: NotRequired[Optional[float]]
    max_cell_cost: NotRequired[Optional[float]]
    mean_cell_cost: NotRequired[Optional[float]]
    model: NotRequired[Optional[ModelRef]]
    ros_path: NotRequired[Optional[NavPath]]
    tree: NotRequired[Optional[List[List[List[float]]]]]


class ParameterSpec(TypedDict):
    """One request parameter as ``GET /v1/planners`` lists it."""

    name: str
    type: str
    default: str
    minimum: Optional[float]
    maximum: Optional[float]
    description: str


class PlannerInfo(TypedDict):
    """One planner in ``GET /v1/planners``."""

    name: str
    description: str
    default_for: List[int]
    dimensions: List[int]
    parameters: List[ParameterSpec]


class ModelInfo(TypedDict):
    """A loaded learned model."""

    name: str
    sha256: str
    encoder_sha256: str
    dimension: int
    model_size: List[int]


class PlannersResponse(TypedDict):
    """``GET /v1/planners`` answer."""

    planners: List[PlannerInfo]
    models: List[ModelInfo]


class Health(TypedDict):
    """``GET /healthz`` and ``GET /readyz`` answer."""

    status: str
    workers: NotRequired[Optional[int]]
    models: NotRequired[Optional[List[str]]]


class Problem(TypedDict):
    """RFC 9457 problem object of every error answer, with the stable ``code``."""

    type: str
    title: str
    status: int
    detail: str
    code: ErrorCode


# --- stored maps and batches -------------------------------------------------


class MapInfo(TypedDict):
    """A stored map's metadata: ``PUT`` and ``GET /v1/maps/{id}``, and ``GET /v1/maps``."""

    id: str
    digest: str
    format: str
    dimension: int
    size: List[int]
    resolution: float
    origin: List[float]
    frame_id: str
    has_costs: bool
    bytes: int


class StoredMap(MapInfo):
    """``GET /v1/maps/{id}`` answer: the metadata, and with ``?include=map`` the map as it was sent.

    Without ``?include=map`` there is no ``map`` key: the answer is a ``MapInfo``
    (``Client.get_map`` types it so); with it, ``map`` is the map as stored.
    """

    map: NotRequired[Optional[MapSpec]]


class MapList(TypedDict):
    """``GET /v1/maps`` answer."""

    maps: List[MapInfo]


class BatchQuery(TypedDict):
    """One query of a batch: a ``PlanRequest`` without its map."""

    start: Position
    goal: Position
    planner: NotRequired[Optional[str]]
    params: NotRequired[PlanParams]
    output: NotRequired[OutputFormat]


class BatchRequest(TypedDict):
    """``POST /v1/plan/batch`` body: one map (inline or a ``MapRef``), the queries in order."""

    map: MapSpec
    queries: List[BatchQuery]


BatchItem = Union[PlanResponse, Problem]
"""One query's answer: its plan (any ``status``), or the problem that refused it."""


class BatchResponse(TypedDict):
    """``POST /v1/plan/batch`` answer: one item per query, in the queries' order."""

    results: List[BatchItem]


# --- sessions ---------------------------------------------------------------


class NamedObstacle(TypedDict):
    """A shape with an id, as sent in an ``obstacles`` update's ``add``."""

    id: str
    circle: NotRequired[Optional[List[float]]]
    rectangle: NotRequired[Optional[List[float]]]
    sphere: NotRequired[Optional[List[float]]]
    box: NotRequired[Optional[List[float]]]


class MapPatchUpdate(TypedDict):
    """Cells replaced in a rectangle (box in 3D), ``map_msgs/OccupancyGridUpdate`` semantics."""

    type: Literal["map_patch"]
    x: int
    y: int
    width: int
    height: int
    data: List[int]
    z: NotRequired[Optional[int]]
    depth: NotRequired[Optional[int]]


class ObstaclesUpdate(TypedDict):
    """Shapes removed (first) and added, for sessions created from an ``obstacles`` map."""

    type: Literal["obstacles"]
    add: NotRequired[List[NamedObstacle]]
    remove: NotRequired[List[str]]


class RobotUpdate(TypedDict):
    """The robot's current position: plan from there."""

    type: Literal["robot"]
    position: List[float]


class GoalUpdate(TypedDict):
    """A new goal."""

    type: Literal["goal"]
    position: List[float]


Update = Union[MapPatchUpdate, ObstaclesUpdate, RobotUpdate, GoalUpdate]
UpdateBatch = Union[Update, List[Update]]


class SessionCreated(TypedDict):
    """``POST /v1/sessions`` answer (201)."""

    id: str
    map_version: int
    plan: PlanResponse


class SessionInfo(TypedDict):
    """``GET /v1/sessions/{id}`` answer.

    With ``?include=map`` it also has ``map``: the map the session plans on now
    (a ``grid`` with ``cells_base64``, obstacles inflated by its ``robot_radius``).
    """

    id: str
    map_version: int
    robot: List[float]
    goal: List[float]
    plan: PlanResponse
    updates_applied: int
    replans: int
    improvements: int
    map: NotRequired[Optional[MapSpec]]


class UpdateResult(TypedDict):
    """``POST /v1/sessions/{id}/updates`` answer."""

    map_version: int
    replanned: bool
    reason: Optional[ReplanReason]
    plan: PlanResponse


class PlanEvent(TypedDict):
    """A session's plan, the map version it is valid on, and why it changed (``None``: the first plan)."""

    map_version: int
    reason: Optional[ReplanReason]
    plan: PlanResponse


# --- the session stream (WebSocket) -----------------------------------------


class StreamRequest(TypedDict, total=False):
    """A client message on the stream: one update or a batch, with an optional ``seq``."""

    seq: Optional[int]
    update: Optional[Update]
    updates: Optional[List[Update]]


class PlanMessage(PlanEvent):
    """Stream message ``plan``: sent on connect and whenever the plan changes."""

    type: Literal["plan"]


class AckMessage(TypedDict):
    """Stream message ``ack``: an update message was applied."""

    type: Literal["ack"]
    seq: Optional[int]
    map_version: int
    replanned: bool


class ErrorMessage(TypedDict):
    """Stream message ``error``: an update message was rejected, the session unchanged."""

    type: Literal["error"]
    seq: Optional[int]
    code: ErrorCode
    detail: str


StreamMessage = Union[PlanMessage, AckMessage, ErrorMessage]
