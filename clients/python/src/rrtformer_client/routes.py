"""The HTTP routes the clients call, shared by ``Client`` and ``AsyncClient``.

A ``Route`` is the method, the path template, the statuses that count as
success and the model of the answer; ``answer`` turns a response into that
model or raises the problem it carries. A new route of the service is one
constant here and one small method on each client (``ROUTES`` is what
``tests/test_schema_sync.py`` checks against the document).
"""

from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple
from urllib.parse import quote

import httpx

from .errors import error_from_answer
from .models import Health, PlannersResponse, PlanResponse, SessionCreated, SessionInfo, UpdateResult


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
CREATE_SESSION = Route("POST", "/v1/sessions", (201,), SessionCreated)
GET_SESSION = Route("GET", "/v1/sessions/{id}", (200,), SessionInfo)
DELETE_SESSION = Route("DELETE", "/v1/sessions/{id}", (204,), None)
UPDATE_SESSION = Route("POST", "/v1/sessions/{id}/updates", (200,), UpdateResult)
SESSION_STREAM = Route("GET", "/v1/sessions/{id}/stream", (101,), None)  # the WebSocket (stream.py)

ROUTES = (HEALTHZ, READYZ, PLANNERS, PLAN, CREATE_SESSION, GET_SESSION, DELETE_SESSION, UPDATE_SESSION, SESSION_STREAM)


def headers(api_key: Optional[str], session_key: Optional[str]) -> Dict[str, str]:
    """Headers every request carries: the API key and the sticky-routing session key, when set."""
    result = {}
    if api_key is not None:
        result["Authorization"] = f"Bearer {api_key}"
    if session_key is not None:
        result["X-Session-Key"] = session_key
    return result


def answer(route: Route, response: httpx.Response) -> Any:
    """The decoded body of a successful answer (``None`` for a route without one), else raise."""
    if response.status_code not in route.ok:
        raise error_from_answer(response.status_code, response.reason_phrase, response.headers, response.content)
    return None if route.returns is None else response.json()
