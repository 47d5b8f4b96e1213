"""The client's models and routes against ``openapi/openapi.json``, and proof that drift is caught."""

import copy
import json
from pathlib import Path
from typing import Any, Dict

import pytest
from schema_compat import model_errors, route_errors

from rrtformer_client import models, routes

DOCUMENT = Path(__file__).resolve().parents[3] / "openapi" / "openapi.json"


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
    }  # fmt: skip
    assert used <= set(doc["components"]["schemas"])
    assert all(hasattr(models, name) for name in used)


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
