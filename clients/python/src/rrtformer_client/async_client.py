"""``AsyncClient``: the asyncio client (httpx) of one rrtformer service, and its session stream."""

from typing import Any, Dict, List, Optional, Sequence, Union, cast, overload

import httpx
from typing_extensions import Literal

from . import routes
from .errors import RrtformerError
from .models import (
    BatchQuery,
    Health,
    MapInfo,
    MapList,
    MapSpec,
    PlannersResponse,
    PlanRequest,
    PlanResponse,
    SessionCreated,
    SessionInfo,
    StoredMap,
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

    async def _send(
        self,
        route: routes.Route,
        body: Any = None,
        *,
        headers: Optional[Dict[str, str]] = None,
        query: Optional[Dict[str, str]] = None,
        **parameters: str,
    ) -> httpx.Response:
        path = route.path(**parameters)
        return await self._http.request(route.method, path, json=body, headers=headers, params=query)

    async def _call(
        self,
        route: routes.Route,
        body: Any = None,
        *,
        headers: Optional[Dict[str, str]] = None,
        query: Optional[Dict[str, str]] = None,
        **parameters: str,
    ) -> Any:
        return routes.answer(route, await self._send(route, body, headers=headers, query=query, **parameters))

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

    async def plan_batch(
        self, map: MapSpec, queries: Sequence[BatchQuery]
    ) -> List[Union[PlanResponse, RrtformerError]]:
        """Plan many queries on one map: one plan or (returned, not raised) problem per query, in order."""
        return routes.batch_results(await self._send(routes.PLAN_BATCH, {"map": map, "queries": list(queries)}))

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

    async def put_map(
        self, map_id: str, map: MapSpec, *, if_match: Optional[str] = None, if_none_match: Optional[str] = None
    ) -> MapInfo:
        """Store ``map`` under ``map_id`` (``if_none_match="*"``: only a new id; ``if_match``: only that digest)."""
        conditions = routes.conditions(if_match=if_match, if_none_match=if_none_match)
        return cast(MapInfo, await self._call(routes.PUT_MAP, map, headers=conditions, id=map_id))

    @overload
    async def get_map(
        self, map_id: str, *, include_map: Literal[False] = False, if_none_match: Optional[str] = None
    ) -> Optional[MapInfo]: ...

    @overload
    async def get_map(
        self, map_id: str, *, include_map: Literal[True], if_none_match: Optional[str] = None
    ) -> Optional[StoredMap]: ...

    @overload
    async def get_map(
        self, map_id: str, *, include_map: bool, if_none_match: Optional[str] = None
    ) -> Optional[MapInfo]: ...  # either answer (a StoredMap is a MapInfo); `"map" in answer` tells

    async def get_map(
        self, map_id: str, *, include_map: bool = False, if_none_match: Optional[str] = None
    ) -> Optional[StoredMap]:
        """The stored map's metadata, a ``MapInfo`` (``include_map``: a ``StoredMap`` with the ``map``);
        ``None`` when ``if_none_match`` is its digest or ``"*"`` (304 Not Modified). As ``Client.get_map``."""
        query = {"include": "map"} if include_map else None
        conditions = routes.conditions(if_none_match=if_none_match)
        return cast(Optional[StoredMap], await self._call(routes.GET_MAP, headers=conditions, query=query, id=map_id))

    async def delete_map(self, map_id: str, *, if_match: Optional[str] = None) -> None:
        """Remove a stored map (``if_match=digest``: only that version)."""
        await self._call(routes.DELETE_MAP, headers=routes.conditions(if_match=if_match), id=map_id)

    async def list_maps(self) -> List[MapInfo]:
        """The maps stored with this client's API key."""
        return cast(MapList, await self._call(routes.LIST_MAPS))["maps"]

    def stream(self, session_id: str, *, backoff: Backoff = Backoff()) -> SessionStream:
        """The session's WebSocket stream, reconnecting by ``backoff``: ``async with client.stream(id) as s``."""
        url = stream_url(str(self._http.base_url), routes.SESSION_STREAM.path(id=session_id))
        return SessionStream(url, headers=self._headers, backoff=backoff)
