"""``AsyncClient``: the asyncio client (httpx) of one rrtformer service, and its session stream."""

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
from .stream import Backoff, SessionStream, stream_url


class AsyncClient:
    """``Client``'s calls as coroutines, plus ``stream()``; the same arguments as ``Client``."""

    def __init__(
        self,
        base_url: str,
        *,
        api_key: Optional[str] = None,
        session_key: Optional[str] = None,
        timeout: float = 30.0,
    ) -> None:
        self._headers = routes.headers(api_key, session_key)
        self._http = httpx.AsyncClient(base_url=base_url, headers=self._headers, timeout=timeout)

    async def __aenter__(self) -> "AsyncClient":
        return self

    async def __aexit__(self, *exc_info: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        await self._http.aclose()

    async def _call(self, route: routes.Route, body: Any = None, **parameters: str) -> Any:
        response = await self._http.request(route.method, route.path(**parameters), json=body)
        return routes.answer(route, response)

    async def healthz(self) -> Health:
        """Liveness: ``{"status": "ok"}``."""
        return cast(Health, await self._call(routes.HEALTHZ))

    async def readyz(self) -> Health:
        """Readiness: ``status`` is ``ready`` or ``not_ready`` (answered with 503, not raised)."""
        return cast(Health, await self._call(routes.READYZ))

    async def planners(self) -> PlannersResponse:
        """The planners a request can name, their parameters, and the loaded models."""
        return cast(PlannersResponse, await self._call(routes.PLANNERS))

    async def plan(self, request: PlanRequest) -> PlanResponse:
        """Plan one path; an unsolved ``status`` is an answer, a refused request raises."""
        return cast(PlanResponse, await self._call(routes.PLAN, request))

    async def create_session(self, request: PlanRequest) -> SessionCreated:
        """Open a planning session (the plan request, plus ``params.replan_time_ms``)."""
        return cast(SessionCreated, await self._call(routes.CREATE_SESSION, request))

    async def get_session(self, session_id: str) -> SessionInfo:
        """A session's map version, robot, goal, latest plan and counters."""
        return cast(SessionInfo, await self._call(routes.GET_SESSION, id=session_id))

    async def update_session(self, session_id: str, updates: UpdateBatch) -> UpdateResult:
        """Apply one update or a list of them, in order and atomically."""
        return cast(UpdateResult, await self._call(routes.UPDATE_SESSION, updates, id=session_id))

    async def delete_session(self, session_id: str) -> None:
        """Close a session; its streams end (close code 1000)."""
        await self._call(routes.DELETE_SESSION, id=session_id)

    def stream(self, session_id: str, *, backoff: Backoff = Backoff()) -> SessionStream:
        """The session's WebSocket stream, reconnecting by ``backoff``: ``async with client.stream(id) as s``."""
        url = stream_url(str(self._http.base_url), routes.SESSION_STREAM.path(id=session_id))
        return SessionStream(url, headers=self._headers, backoff=backoff)
