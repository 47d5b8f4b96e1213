"""The client's models and routes against ``openapi/openapi.json``, and proof that drift is caught."""

import copy
import json
from pathlib import Path
from typing import Any, Dict

import pytest
from schema_compat import model_errors, route_errors

from rrtformer_client import models, routes

DOCUMENT = Path(__file__).resolve().parents[3] / "openapi" / "openapi.json"
REF = "#/components/schemas/"

# Two bugs of the service's document, undone here only while they are there (each is a
# service fix to make; the models follow what the service reads and answers):
#  * Two Rust types named `Pose` (api::pose, a PoseStamped's, and api::map_spec, a map
#    origin's) and two named `Quaternion` share one component name, and since 29e9e51 the
#    map origin's won: `PoseStamped.pose` reads as a map origin (position `Point`, every
#    field optional, orientation "must be the identity", no null). The service still reads
#    a PoseStamped as api::pose::Pose, the schema the document had before.
#  * `GET /v1/maps/{id}?include=map` answers api::maps::StoredMap (MapInfo plus `map`),
#    which the document leaves out (the 200 names MapInfo alone).
POSE = {
    "type": "object",
    "required": ["position"],
    "properties": {
        "position": {"$ref": REF + "Point3"},
        "orientation": {"oneOf": [{"type": "null"}, {"$ref": REF + "Quaternion"}]},
    },
    "additionalProperties": False,
}
QUATERNION = {
    "type": "object",
    "required": ["x", "y", "z", "w"],
    "properties": {axis: {"type": "number"} for axis in "xyzw"},
    "additionalProperties": False,
}
STORED_MAP = {
    "allOf": [
        {"$ref": REF + "MapInfo"},
        {"type": "object", "required": ["map"], "properties": {"map": {"$ref": REF + "MapSpec"}}},
    ]
}


def undo_known_bugs(document: Dict[str, Any]) -> Dict[str, Any]:
    """A copy of ``document`` with the known bugs above undone, each only if it is there."""
    fixed = copy.deepcopy(document)
    schemas = fixed["components"]["schemas"]
    if schemas["Pose"]["properties"]["position"].get("$ref") == REF + "Point" and "Point3" in schemas:
        schemas["Pose"], schemas["Quaternion"] = POSE, QUATERNION
    schemas.setdefault("StoredMap", STORED_MAP)
    return fixed


@pytest.fixture(scope="module")
def raw_doc() -> Dict[str, Any]:
    document: Dict[str, Any] = json.loads(DOCUMENT.read_text(encoding="utf-8"))
    return document


@pytest.fixture(scope="module")
def doc(raw_doc: Dict[str, Any]) -> Dict[str, Any]:
    return undo_known_bugs(raw_doc)


def test_models_match_the_document(doc: Dict[str, Any]) -> None:
    assert model_errors(doc, models) == []


def test_known_bugs_are_undone_narrowly(raw_doc: Dict[str, Any], doc: Dict[str, Any]) -> None:
    raw, fixed = raw_doc["components"]["schemas"], doc["components"]["schemas"]
    changed = {name for name in set(raw) | set(fixed) if raw.get(name) != fixed.get(name)}
    assert changed <= {"Pose", "Quaternion", "StoredMap"}
    assert undo_known_bugs(doc) == doc  # a document without the bugs is left as it is
    # The raw document differs from the models by exactly the bugs present, nothing else.
    expected = []
    if "Pose" in changed:
        expected += [
            "Pose.orientation (Quaternion): schema refuses null, the model does",
            "Pose.position: Point3 stands for schema Point",
        ] + [f"Quaternion.{axis}: required by the model, optional in schema Quaternion" for axis in "wxyz"]
    if "StoredMap" in changed:
        expected.append("StoredMap: no schema of the document describes it")
    assert model_errors(raw_doc, models) == sorted(expected)


def test_every_schema_a_call_sends_or_receives_is_modelled(raw_doc: Dict[str, Any]) -> None:
    used = {
        "PlanRequest", "PlanResponse", "PlannersResponse", "Health", "Problem", "SessionCreated",
        "SessionInfo", "UpdateResult", "UpdateBatch", "PlanEvent", "StreamRequest", "StreamMessage",
        "MapSpec", "MapRef", "MapInfo", "MapList", "BatchRequest", "BatchQuery", "BatchItem", "BatchResponse",
    }  # fmt: skip
    assert used <= set(raw_doc["components"]["schemas"])
    assert all(hasattr(models, name) for name in used | {"StoredMap"})  # StoredMap: see undo_known_bugs


def test_routes_match_the_document(doc: Dict[str, Any]) -> None:
    assert route_errors(doc, routes.ROUTES) == []


def test_a_new_required_field_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    stats = changed["components"]["schemas"]["PlanResponse"]
    stats["properties"]["frame_id"] = {"type": "string"}
    stats["required"].append("frame_id")
    assert model_errors(changed, models) == ["PlanResponse.frame_id: required by schema PlanResponse, not by the model"]


def test_a_renamed_field_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    info = changed["components"]["schemas"]["SessionInfo"]
    info["properties"]["version"] = info["properties"].pop("map_version")
    info["required"] = ["version" if name == "map_version" else name for name in info["required"]]
    assert model_errors(changed, models) == [
        "SessionInfo.map_version: not a property of schema SessionInfo",
        "SessionInfo.map_version: required by the model, optional in schema SessionInfo",
        "SessionInfo.version: required by schema SessionInfo, not by the model",
    ]


def test_a_changed_type_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["UpdateResult"]["properties"]["replanned"] = {"type": "integer"}
    assert model_errors(changed, models) == ["UpdateResult.replanned: model bool, schema integer"]


def test_null_where_the_model_refuses_it_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["PlanResponse"]["properties"]["planner"]["type"] = ["string", "null"]
    assert model_errors(changed, models) == ["PlanResponse.planner: schema admits null, the model does not"]


def test_a_new_enum_value_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["PlanStatus"]["enum"].append("aborted")
    errors = model_errors(changed, models)
    assert errors and all("aborted" in error for error in errors)


def test_a_renamed_field_inside_an_update_variant_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    patch = next(v for v in changed["components"]["schemas"]["Update"]["oneOf"] if "data" in v["properties"])
    patch["properties"]["cells"] = patch["properties"].pop("data")
    patch["required"] = ["cells" if name == "data" else name for name in patch["required"]]
    errors = model_errors(changed, models)
    assert "MapPatchUpdate.data: not a property of schema MapPatchUpdate" in errors
    assert "MapPatchUpdate.cells: required by schema MapPatchUpdate, not by the model" in errors


def test_a_new_stream_message_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["StreamMessage"]["oneOf"].append(
        {"type": "object", "properties": {"type": {"type": "string", "enum": ["bye"]}}, "required": ["type"]}
    )
    assert model_errors(changed, models) == ["StreamMessage: schema alternative ('bye',) is not in the model"]


def test_a_moved_route_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["paths"]["/v2/plan"] = changed["paths"].pop("/v1/plan")
    assert route_errors(changed, routes.ROUTES) == ["POST /v1/plan: not in the document"]


def test_a_new_required_field_of_a_stored_map_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    info = changed["components"]["schemas"]["MapInfo"]
    info["properties"]["created_at"] = {"type": "string"}
    info["required"].append("created_at")
    assert model_errors(changed, models) == [
        "MapInfo.created_at: required by schema MapInfo, not by the model",
        "StoredMap.created_at: required by schema StoredMap, not by the model",  # StoredMap is MapInfo plus `map`
    ]


def test_a_renamed_map_reference_field_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    ref = changed["components"]["schemas"]["MapRef"]
    ref["properties"]["etag"] = ref["properties"].pop("digest")
    assert model_errors(changed, models) == ["MapRef.digest: not a property of schema MapRef"]


def test_a_map_reference_leaving_the_map_union_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    spec = changed["components"]["schemas"]["MapSpec"]
    spec["oneOf"] = [alt for alt in spec["oneOf"] if alt["$ref"] != REF + "MapRef"]
    errors = model_errors(changed, models)
    assert "MapSpec: MapRef matches no alternative of the schema" in errors
    assert "MapRef: no schema of the document describes it" not in errors  # still its own schema


def test_a_changed_batch_item_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["BatchItem"]["oneOf"].pop()  # the Problem alternative
    errors = model_errors(changed, models)
    assert "BatchItem: Problem matches no alternative of the schema" in errors
    assert "BatchResponse.results[] (BatchItem): Problem matches no alternative of the schema" in errors


def test_a_batch_query_field_made_required_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["BatchQuery"]["required"].append("planner")
    assert model_errors(changed, models) == ["BatchQuery.planner: required by schema BatchQuery, not by the model"]


def test_a_moved_map_route_and_a_dropped_304_are_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["paths"]["/v1/stored-maps"] = changed["paths"].pop("/v1/maps")
    del changed["paths"]["/v1/maps/{id}"]["get"]["responses"]["304"]
    assert route_errors(changed, routes.ROUTES) == [
        "GET /v1/maps: not in the document",
        "GET /v1/maps/{id}: 304 is not a documented answer",
    ]


def test_a_body_on_a_bodyless_answer_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    answer = changed["paths"]["/v1/maps/{id}"]["get"]["responses"]["304"]
    answer["content"] = {"application/json": {"schema": {"$ref": REF + "MapInfo"}}}
    assert route_errors(changed, routes.ROUTES) == ["GET /v1/maps/{id} 304: document says MapInfo, client None"]
