"""``Client``: the synchronous client (httpx) of one rrtformer service."""

from typing import Any, Optional, cast

import httpx

from . import routes
from .models import (
    Health,
    PlannersResponse,
    PlanRequest,
    PlanResponse,
    SessionCreated,
    SessionInfo,
    UpdateBatch,
    UpdateResult,
)


class Client:
    """Calls one service at ``base_url`` (e.g. ``http://127.0.0.1:8080``, a path prefix is kept).

    ``api_key`` is sent as ``Authorization: Bearer``; ``session_key`` as
    ``X-Session-Key``, the key a sticky ingress routes sessions on when
    several replicas run. ``timeout`` (seconds) bounds each request; a
    plan's own budget is ``params.max_time_ms``. Error answers raise
    ``RrtformerError``. Use it as a context manager or call ``close()``.
    """

    def __init__(
        self,
        base_url: str,
        *,
        api_key: Optional[str] = None,
        session_key: Optional[str] = None,
        timeout: float = 30.0,
    ) -> None:
        self._http = httpx.Client(base_url=base_url, headers=routes.headers(api_key, session_key), timeout=timeout)

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    def _call(self, route: routes.Route, body: Any = None, **parameters: str) -> Any:
        response = self._http.request(route.method, route.path(**parameters), json=body)
        return routes.answer(route, response)

    def healthz(self) -> Health:
        """Liveness: ``{"status": "ok"}``."""
        return cast(Health, self._call(routes.HEALTHZ))

    def readyz(self) -> Health:
        """Readiness: ``status`` is ``ready`` or ``not_ready`` (answered with 503, not raised)."""
        return cast(Health, self._call(routes.READYZ))

    def planners(self) -> PlannersResponse:
        """The planners a request can name, their parameters, and the loaded models."""
        return cast(PlannersResponse, self._call(routes.PLANNERS))

    def plan(self, request: PlanRequest) -> PlanResponse:
        """Plan one path; an unsolved ``status`` is an answer, a refused request raises."""
        return cast(PlanResponse, self._call(routes.PLAN, request))

    def create_session(self, request: PlanRequest) -> SessionCreated:
        """Open a planning session (the plan request, plus ``params.replan_time_ms``)."""
        return cast(SessionCreated, self._call(routes.CREATE_SESSION, request))

    def get_session(self, session_id: str) -> SessionInfo:
        """A session's map version, robot, goal, latest plan and counters."""
        return cast(SessionInfo, self._call(routes.GET_SESSION, id=session_id))

    def update_session(self, session_id: str, updates: UpdateBatch) -> UpdateResult:
        """Apply one update or a list of them, in order and atomically."""
        return cast(UpdateResult, self._call(routes.UPDATE_SESSION, updates, id=session_id))

    def delete_session(self, session_id: str) -> None:
        """Close a session; its streams end (close code 1000)."""
        self._call(routes.DELETE_SESSION, id=session_id)
