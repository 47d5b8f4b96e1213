"""The HTTP routes the clients call, shared by ``Client`` and ``AsyncClient``.

A ``Route`` is the method, the path template, the statuses that count as
success and the model of the answer; ``answer`` turns a response into that
model or raises the problem it carries. A new route of the service is one
constant here and one small method on each client (``ROUTES`` is what
``tests/test_schema_sync.py`` checks against the document). What the two
clients do alike beyond that is here too: the conditional headers of the
stored maps (``conditions``) and a batch's items (``batch_results``).
"""

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple, Union, cast
from urllib.parse import quote

import httpx

from .errors import RrtformerError, error_from_answer, error_from_problem
from .models import (
    BatchItem,
    BatchResponse,
    Health,
    MapInfo,
    MapList,
    PlannersResponse,
    PlanResponse,
    SessionCreated,
    SessionInfo,
    StoredMap,
    UpdateResult,
)

NO_BODY = (204, 304)  # success statuses that carry no body (RFC 9110 §15.3.5, §15.4.5)


@dataclass(frozen=True)
class Route:
    """One route: ``path(...)`` fills the template's ``{name}`` parts, each quoted as one segment."""

    method: str
    template: str
    ok: Tuple[int, ...]
    returns: Optional[type]

    def path(self, **parameters: str) -> str:
        return self.template.format(**{name: quote(value, safe="") for name, value in parameters.items()})


HEALTHZ = Route("GET", "/healthz", (200,), Health)
READYZ = Route("GET", "/readyz", (200, 503), Health)  # 503 is an answer here: not ready
PLANNERS = Route("GET", "/v1/planners", (200,), PlannersResponse)
PLAN = Route("POST", "/v1/plan", (200,), PlanResponse)
PLAN_BATCH = Route("POST", "/v1/plan/batch", (200,), BatchResponse)
CREATE_SESSION = Route("POST", "/v1/sessions", (201,), SessionCreated)
GET_SESSION = Route("GET", "/v1/sessions/{id}", (200,), SessionInfo)
DELETE_SESSION = Route("DELETE", "/v1/sessions/{id}", (204,), None)
UPDATE_SESSION = Route("POST", "/v1/sessions/{id}/updates", (200,), UpdateResult)
SESSION_STREAM = Route("GET", "/v1/sessions/{id}/stream", (101,), None)  # the WebSocket (stream.py)
LIST_MAPS = Route("GET", "/v1/maps", (200,), MapList)
PUT_MAP = Route("PUT", "/v1/maps/{id}", (201, 200), MapInfo)  # 201 stored under a new id, 200 replaced
GET_MAP = Route("GET", "/v1/maps/{id}", (200, 304), StoredMap)  # `map` only with ?include=map; 304: unchanged
DELETE_MAP = Route("DELETE", "/v1/maps/{id}", (204,), None)

ROUTES = (
    HEALTHZ, READYZ, PLANNERS, PLAN, PLAN_BATCH, CREATE_SESSION, GET_SESSION, DELETE_SESSION, UPDATE_SESSION,
    SESSION_STREAM, LIST_MAPS, PUT_MAP, GET_MAP, DELETE_MAP,
)  # fmt: skip


def headers(api_key: Optional[str], session_key: Optional[str]) -> Dict[str, str]:
    """Headers every request carries: the API key and the sticky-routing session key, when set."""
    result = {}
    if api_key is not None:
        result["Authorization"] = f"Bearer {api_key}"
    if session_key is not None:
        result["X-Session-Key"] = session_key
    return result


def conditions(*, if_match: Optional[str] = None, if_none_match: Optional[str] = None) -> Dict[str, str]:
    """``If-Match`` / ``If-None-Match`` headers of a stored-map call, for those given.

    Each value is ``*``, a digest (``MapInfo["digest"]``, quoted here as an
    entity tag, which the ``ETag`` is), or a header value that already
    holds quoted tags (``"a", "b"``), sent as it is.
    """
    result = {}
    if if_match is not None:
        result["If-Match"] = _entity_tags(if_match)
    if if_none_match is not None:
        result["If-None-Match"] = _entity_tags(if_none_match)
    return result


def _entity_tags(value: str) -> str:
    value = value.strip()
    if value == "*" or value.startswith(('"', "W/")):
        return value
    return f'"{value}"'


def answer(route: Route, response: httpx.Response) -> Any:
    """The decoded body of a successful answer (``None`` for a route or status without one), else raise."""
    if response.status_code not in route.ok:
        raise error_from_answer(response.status_code, response.reason_phrase, response.headers, response.content)
    return None if route.returns is None or response.status_code in NO_BODY else response.json()


def batch_results(response: httpx.Response) -> List[Union[PlanResponse, RrtformerError]]:
    """A ``POST /v1/plan/batch`` answer as one item per query, in order: the query's plan, or
    its problem as an ``RrtformerError`` (not raised; ``request_id`` is the batch's). A
    batch refused as a whole raises, as ``answer`` does."""
    body = cast(BatchResponse, answer(PLAN_BATCH, response))
    request_id = response.headers.get("x-request-id")
    return [_batch_item(item, request_id) for item in body["results"]]


def _batch_item(item: BatchItem, request_id: Optional[str]) -> Union[PlanResponse, RrtformerError]:
    if "code" in item:  # a Problem; a PlanResponse has no `code`
        return error_from_problem(item, request_id=request_id)
    return item
