"""``Client``: the synchronous client (httpx) of one rrtformer service."""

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

    def _send(
        self,
        route: routes.Route,
        body: Any = None,
        *,
        headers: Optional[Dict[str, str]] = None,
        query: Optional[Dict[str, str]] = None,
        **parameters: str,
    ) -> httpx.Response:
        return self._http.request(route.method, route.path(**parameters), json=body, headers=headers, params=query)

    def _call(
        self,
        route: routes.Route,
        body: Any = None,
        *,
        headers: Optional[Dict[str, str]] = None,
        query: Optional[Dict[str, str]] = None,
        **parameters: str,
    ) -> Any:
        return routes.answer(route, self._send(route, body, headers=headers, query=query, **parameters))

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

    def plan_batch(self, map: MapSpec, queries: Sequence[BatchQuery]) -> List[Union[PlanResponse, RrtformerError]]:
        """Plan many queries on one map (inline, or ``map_ref(id)``), built once for all of them.

        One item per query, in order: its ``PlanResponse`` (any ``status``), or
        the problem that refused it alone (e.g. ``GOAL_OCCUPIED``) as an
        ``RrtformerError`` returned in its place, not raised. A batch refused
        as a whole raises: ``BadRequestError`` (malformed, or not 1 to
        ``max_batch_queries`` queries), ``NotFoundError`` (``MAP_NOT_FOUND``),
        ``ConflictError`` (``MAP_CHANGED``), ``ServiceUnavailableError``
        (``OVERLOADED``: fewer free places in the queue than queries).
        """
        return routes.batch_results(self._send(routes.PLAN_BATCH, {"map": map, "queries": list(queries)}))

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

    def put_map(
        self, map_id: str, map: MapSpec, *, if_match: Optional[str] = None, if_none_match: Optional[str] = None
    ) -> MapInfo:
        """Store ``map`` under ``map_id`` (1–128 of ``A–Z a–z 0–9 . _ -``), replacing the map there.

        The service builds (and so checks) its planning grid first; plans,
        batches and sessions then send ``map_ref(map_id)`` instead of the map.
        The answer's ``digest`` changes exactly when the map does.
        ``if_none_match="*"`` stores only under a free id and ``if_match=digest``
        replaces only that version (``"*"``: only an existing map); otherwise
        ``PreconditionFailedError`` (412). Answered 201 (new id) or 200 (replaced).
        """
        conditions = routes.conditions(if_match=if_match, if_none_match=if_none_match)
        return cast(MapInfo, self._call(routes.PUT_MAP, map, headers=conditions, id=map_id))

    @overload
    def get_map(
        self, map_id: str, *, include_map: Literal[False] = False, if_none_match: Optional[str] = None
    ) -> Optional[MapInfo]: ...

    @overload
    def get_map(
        self, map_id: str, *, include_map: Literal[True], if_none_match: Optional[str] = None
    ) -> Optional[StoredMap]: ...

    @overload
    def get_map(
        self, map_id: str, *, include_map: bool, if_none_match: Optional[str] = None
    ) -> Optional[MapInfo]: ...  # either answer (a StoredMap is a MapInfo); `"map" in answer` tells

    def get_map(
        self, map_id: str, *, include_map: bool = False, if_none_match: Optional[str] = None
    ) -> Optional[StoredMap]:
        """The stored map's metadata; with ``include_map`` also the ``map`` as it was sent.

        The service answers a ``StoredMap`` either way. Without ``include_map``
        it has no ``map`` key, which is exactly a ``MapInfo``, and is typed
        as one; with it (``include_map=True``) it is a ``StoredMap`` whose
        ``map`` is present (a ``bool`` known only at run time: ``MapInfo``,
        and ``"map" in answer`` tells). Returns ``None`` when ``if_none_match`` is the
        stored map's digest, or ``"*"`` (any stored version): 304 Not
        Modified, the copy the caller holds is current. An unknown id raises
        ``NotFoundError`` (``MAP_NOT_FOUND``).
        """
        query = {"include": "map"} if include_map else None
        conditions = routes.conditions(if_none_match=if_none_match)
        return cast(Optional[StoredMap], self._call(routes.GET_MAP, headers=conditions, query=query, id=map_id))

    def delete_map(self, map_id: str, *, if_match: Optional[str] = None) -> None:
        """Remove a stored map (``if_match=digest``: only that version); sessions opened on it keep theirs."""
        self._call(routes.DELETE_MAP, headers=routes.conditions(if_match=if_match), id=map_id)

    def list_maps(self) -> List[MapInfo]:
        """The maps stored with this client's API key."""
        return cast(MapList, self._call(routes.LIST_MAPS))["maps"]
