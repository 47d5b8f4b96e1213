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


@pytest.fixture(scope="module")
def doc() -> Dict[str, Any]:
    document: Dict[str, Any] = json.loads(DOCUMENT.read_text(encoding="utf-8"))
    return document


def test_models_match_the_document(doc: Dict[str, Any]) -> None:
    assert model_errors(doc, models) == []


def test_every_schema_a_call_sends_or_receives_is_modelled(doc: Dict[str, Any]) -> None:
    used = {
        "PlanRequest", "PlanResponse", "PlannersResponse", "Health", "Problem", "SessionCreated",
        "SessionInfo", "UpdateResult", "UpdateBatch", "PlanEvent", "StreamRequest", "StreamMessage",
        "MapSpec", "MapRef", "MapInfo", "StoredMap", "MapList", "BatchRequest", "BatchQuery", "BatchItem",
        "BatchResponse", "PoseStamped", "Pose", "MapOrigin",
    }  # fmt: skip
    assert used <= set(doc["components"]["schemas"])
    assert all(hasattr(models, name) for name in used)


def test_calls_on_a_stored_map_document_its_refusals(doc: Dict[str, Any]) -> None:
    # A `{"id": …}` map: 404 MAP_NOT_FOUND, and 409 MAP_CHANGED for a stale digest.
    for route in (routes.PLAN, routes.PLAN_BATCH, routes.CREATE_SESSION):
        responses = doc["paths"][route.template][route.method.lower()]["responses"]
        assert {"404", "409"} <= set(responses), f"{route.method} {route.template}"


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


def test_a_map_origin_standing_for_a_pose_stamped_pose_is_caught(doc: Dict[str, Any]) -> None:
    # Two Rust types named `Pose` once shared one schema name, the map origin's winning.
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["PoseStamped"]["properties"]["pose"] = {"$ref": REF + "MapOrigin"}
    assert model_errors(changed, models) == ["PoseStamped.pose: Pose stands for schema MapOrigin"]


def test_a_map_origin_made_strict_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["MapOriginQuaternion"]["required"] = ["x", "y", "z", "w"]
    assert model_errors(changed, models) == [
        f"MapOriginQuaternion.{axis}: required by schema MapOriginQuaternion, not by the model" for axis in "wxyz"
    ]


def test_a_stored_map_left_out_of_the_document_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    del changed["components"]["schemas"]["StoredMap"]
    changed["paths"]["/v1/maps/{id}"]["get"]["responses"]["200"]["content"]["application/json"]["schema"] = {
        "$ref": REF + "MapInfo"
    }
    assert model_errors(changed, models) == ["StoredMap: no schema of the document describes it"]
    assert route_errors(changed, routes.ROUTES) == ["GET /v1/maps/{id} 200: document says MapInfo, client StoredMap"]


def test_a_stored_map_whose_map_is_required_again_is_caught(doc: Dict[str, Any]) -> None:
    changed = copy.deepcopy(doc)
    changed["components"]["schemas"]["StoredMap"]["allOf"][1]["required"] = ["map"]
    assert model_errors(changed, models) == ["StoredMap.map: required by schema StoredMap, not by the model"]
