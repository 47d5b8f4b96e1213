"""Stored maps against the running service: put, get, list, delete, ETag conditions, and plans by id."""

import asyncio
import re
from typing import Optional

import pytest
from support import GOAL, START, crosses_wall, ends, grid, open_grid, repeatable, wall

from rrtformer_client import (
    AsyncClient,
    BadRequestError,
    Client,
    ConflictError,
    NotFoundError,
    PreconditionFailedError,
    UnprocessableError,
    map_ref,
)
from rrtformer_client.models import MapInfo, PlanRequest

DIGEST = re.compile(r"^[0-9a-f]{64}$")
STALE = "0" * 64  # a digest no stored map has


def digest_of(client: Client, map_id: str) -> str:
    info = client.get_map(map_id)
    assert info is not None
    return info["digest"]


def by_id(map_id: str, seed: int = 4, digest: Optional[str] = None) -> PlanRequest:
    return {"map": map_ref(map_id, digest), "start": START, "goal": GOAL, "params": repeatable(seed)}


def test_put_get_list_delete(client: Client, map_id: str) -> None:
    walled = grid(walled=True)
    info = client.put_map(map_id, walled)
    assert (info["id"], info["format"], info["dimension"], info["size"]) == (map_id, "grid", 2, [30, 20])
    assert (info["resolution"], info["origin"], info["frame_id"], info["has_costs"]) == (1.0, [0.0, 0.0], "map", False)
    assert DIGEST.match(info["digest"]) and info["bytes"] > 0

    assert client.put_map(map_id, walled)["digest"] == info["digest"]  # the same map again: the same digest
    got = client.get_map(map_id)
    assert got is not None and (got["id"], got["digest"]) == (map_id, info["digest"])
    assert "map" not in got  # a StoredMap without `map`: the MapInfo alone
    assert set(got) == set(MapInfo.__annotations__)
    stored = client.get_map(map_id, include_map=True)
    assert stored is not None and stored["map"] == walled and stored["digest"] == info["digest"]
    assert {m["id"]: m["digest"] for m in client.list_maps()}[map_id] == info["digest"]

    changed = client.put_map(map_id, grid())  # replaced: another digest
    assert changed["digest"] != info["digest"]
    stored = client.get_map(map_id, include_map=True)
    assert stored is not None and stored["map"] == grid()

    client.delete_map(map_id)
    assert map_id not in {m["id"] for m in client.list_maps()}
    with pytest.raises(NotFoundError) as raised:
        client.get_map(map_id)
    assert (raised.value.status, raised.value.code) == (404, "MAP_NOT_FOUND")
    with pytest.raises(NotFoundError):
        client.delete_map(map_id)


def test_if_none_match_star_stores_only_a_new_id(client: Client, map_id: str) -> None:
    first = client.put_map(map_id, grid(walled=True), if_none_match="*")
    with pytest.raises(PreconditionFailedError) as raised:
        client.put_map(map_id, grid(), if_none_match="*")
    assert (raised.value.status, raised.value.code) == (412, "PRECONDITION_FAILED")
    assert digest_of(client, map_id) == first["digest"]  # not replaced
    client.delete_map(map_id)


def test_if_match_replaces_and_deletes_only_that_version(client: Client, stored_map: MapInfo) -> None:
    map_id, first = stored_map["id"], stored_map["digest"]
    second = client.put_map(map_id, grid(), if_match=first)["digest"]
    assert second != first
    with pytest.raises(PreconditionFailedError) as raised:
        client.put_map(map_id, grid(walled=True), if_match=first)  # stale: the map is `second` now
    assert raised.value.code == "PRECONDITION_FAILED"
    with pytest.raises(PreconditionFailedError):
        client.put_map(map_id + "-absent", grid(), if_match="*")  # `*`: only an existing map
    with pytest.raises(PreconditionFailedError):
        client.delete_map(map_id, if_match=first)
    assert digest_of(client, map_id) == second  # neither replaced nor removed
    client.delete_map(map_id, if_match=f'"{second}"')  # a quoted entity tag goes as it is
    with pytest.raises(NotFoundError):
        client.get_map(map_id)


def test_an_unchanged_map_is_none(client: Client, stored_map: MapInfo) -> None:
    map_id, digest = stored_map["id"], stored_map["digest"]
    assert client.get_map(map_id, if_none_match=digest) is None  # 304
    assert client.get_map(map_id, include_map=True, if_none_match=digest) is None
    assert client.get_map(map_id, if_none_match="*") is None  # `*`: any stored version (RFC 9110 §13.1.2)
    assert client.get_map(map_id, include_map=True, if_none_match="*") is None
    fresh = client.get_map(map_id, if_none_match=STALE)  # another digest: the map as it is now
    assert fresh is not None and fresh["digest"] == digest
    client.put_map(map_id, grid())
    replaced = client.get_map(map_id, if_none_match=digest)
    assert replaced is not None and replaced["digest"] != digest
    assert client.get_map(map_id, if_none_match="*") is None  # still stored, so still "unchanged" for `*`
    client.delete_map(map_id)
    with pytest.raises(NotFoundError):
        client.get_map(map_id, if_none_match="*")  # no map: nothing matches `*`


def test_a_plan_by_id_is_the_plan_on_the_map_inline(client: Client, stored_map: MapInfo) -> None:
    request = open_grid(walled=True)
    request["params"] = repeatable(4)
    inline = client.plan(request)
    stored = client.plan(by_id(stored_map["id"]))
    assert stored["status"] == "solved" and not crosses_wall(stored["path"])
    assert (stored["path"], stored["cost"]) == (inline["path"], inline["cost"])  # same seed, same map: same path
    pinned = client.plan(by_id(stored_map["id"], digest=stored_map["digest"]))
    assert pinned["path"] == inline["path"]
    other_seed = client.plan(by_id(stored_map["id"], seed=5))
    assert other_seed["path"] != inline["path"]  # so equal paths above are no accident


def test_a_replaced_map_is_a_conflict_for_its_old_digest(client: Client, stored_map: MapInfo) -> None:
    new = client.put_map(stored_map["id"], grid())["digest"]
    with pytest.raises(ConflictError) as raised:
        client.plan(by_id(stored_map["id"], digest=stored_map["digest"]))
    assert (raised.value.status, raised.value.code) == (409, "MAP_CHANGED")
    assert new in raised.value.detail  # it says which digest the map has now
    assert client.plan(by_id(stored_map["id"], digest=new))["status"] == "solved"


def test_an_unknown_id_is_not_found(client: Client, map_id: str) -> None:
    with pytest.raises(NotFoundError) as raised:
        client.plan(by_id(map_id))
    assert (raised.value.status, raised.value.code) == (404, "MAP_NOT_FOUND")
    assert map_id in raised.value.detail


def test_a_session_on_a_stored_map(client: Client, stored_map: MapInfo) -> None:
    request = open_grid()
    request["map"] = map_ref(stored_map["id"], stored_map["digest"])
    created = client.create_session(request)
    plan = created["plan"]
    assert plan["status"] == "solved" and ends(plan["path"]) == [START, GOAL]
    assert not crosses_wall(plan["path"])  # planned on the stored, walled map
    client.delete_map(stored_map["id"])  # the session keeps its own copy
    result = client.update_session(created["id"], wall(0))  # the wall taken away: a map the session has
    assert result["map_version"] == 1
    assert client.get_session(created["id"])["map_version"] == 1
    client.delete_session(created["id"])


def test_bad_ids_and_maps_are_refused(client: Client, map_id: str) -> None:
    with pytest.raises(BadRequestError) as raised:
        client.put_map("no spaces", grid())
    assert raised.value.code == "INVALID_REQUEST"
    with pytest.raises(UnprocessableError) as unprocessable:
        client.put_map(map_id, map_ref("another"))  # a stored map cannot be a reference
    assert unprocessable.value.code == "INVALID_MAP"
    with pytest.raises(NotFoundError):
        client.get_map(map_id)  # nothing was stored


def test_the_async_client_stores_maps_too(service: str, map_id: str) -> None:
    async def round_trip() -> None:
        async with AsyncClient(service) as client:
            info = await client.put_map(map_id, grid(walled=True), if_none_match="*")
            assert await client.get_map(map_id, if_none_match=info["digest"]) is None
            assert await client.get_map(map_id, if_none_match="*") is None
            stored = await client.get_map(map_id, include_map=True)
            assert stored is not None and stored["map"] == grid(walled=True)
            assert map_id in {m["id"] for m in await client.list_maps()}
            plan = await client.plan(by_id(map_id, digest=info["digest"]))
            assert plan["status"] == "solved" and not crosses_wall(plan["path"])
            with pytest.raises(PreconditionFailedError):
                await client.delete_map(map_id, if_match=STALE)
            await client.delete_map(map_id, if_match=info["digest"])
            with pytest.raises(NotFoundError):
                await client.get_map(map_id)

    asyncio.run(round_trip())
