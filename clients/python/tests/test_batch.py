"""Batches against the running service: results in order, per-query problems in place, whole-batch refusals."""

import asyncio
from typing import List, Union

import pytest
from support import GOAL, START, alone, crosses_wall, ends, grid, query

from rrtformer_client import (
    AsyncClient,
    BadRequestError,
    Client,
    ConflictError,
    NotFoundError,
    RrtformerError,
    ServiceUnavailableError,
    UnprocessableError,
    map_ref,
)
from rrtformer_client.models import MapInfo, PlanResponse

IN_THE_WALL = [15.5, 10.5]
LOWER_RIGHT = [27.5, 2.5]

Result = Union[PlanResponse, RrtformerError]


def plans(results: List[Result]) -> List[PlanResponse]:
    return [result for result in results if not isinstance(result, RrtformerError)]


def test_a_batch_answers_in_order_with_problems_in_place(client: Client, stored_map: MapInfo) -> None:
    unknown_planner = query(4)
    unknown_planner["planner"] = "no_such_planner"
    queries = [query(1), query(2, goal=IN_THE_WALL), query(3, goal=LOWER_RIGHT), unknown_planner, query(5, [99, 3])]
    results = client.plan_batch(map_ref(stored_map["id"], stored_map["digest"]), queries)

    assert len(results) == 5
    first, occupied, third, planner, outside = results
    assert not isinstance(first, RrtformerError) and not isinstance(third, RrtformerError)
    assert first["status"] == "solved" and ends(first["path"]) == [START, GOAL]
    assert third["status"] == "solved" and ends(third["path"]) == [START, LOWER_RIGHT]  # its own goal: in order
    assert not crosses_wall(first["path"]) and not crosses_wall(third["path"])  # on the stored, walled map

    assert isinstance(occupied, UnprocessableError)  # returned in its place, not raised
    assert (occupied.status, occupied.code, occupied.title) == (422, "GOAL_OCCUPIED", "The goal is in collision")
    assert "15.5" in occupied.detail
    assert occupied.problem is not None and occupied.problem["type"] == "urn:rrtformer:problem:GOAL_OCCUPIED"
    assert isinstance(planner, UnprocessableError) and planner.code == "UNKNOWN_PLANNER"
    assert isinstance(outside, UnprocessableError) and outside.code == "GOAL_OUTSIDE_MAP"
    request_ids = {error.request_id for error in (occupied, planner, outside)}
    assert len(request_ids) == 1 and None not in request_ids  # the batch's own request id

    # Each plan is the one POST /v1/plan gives for that query alone.
    single = client.plan(alone(map_ref(stored_map["id"]), query(3, goal=LOWER_RIGHT)))
    assert (single["path"], single["cost"]) == (third["path"], third["cost"])


def test_a_batch_on_an_inline_map_plans_each_query_as_alone(client: Client) -> None:
    seeds = [11, 12, 13, 14]
    results = client.plan_batch(grid(walled=True), [query(seed) for seed in seeds])
    batched = plans(results)
    assert len(batched) == len(seeds) == len(results)
    assert [plan["seed"] for plan in batched] == seeds
    assert len({str(plan["path"]) for plan in batched}) == len(seeds)  # distinct paths: the order is visible
    for seed, plan in zip(seeds, batched):
        assert plan["path"] == client.plan(alone(grid(walled=True), query(seed)))["path"]


def test_whole_batch_refusals_raise(client: Client, stored_map: MapInfo, map_id: str) -> None:
    with pytest.raises(NotFoundError) as not_found:
        client.plan_batch(map_ref(map_id + "-never-stored"), [query()])
    assert (not_found.value.status, not_found.value.code) == (404, "MAP_NOT_FOUND")

    client.put_map(stored_map["id"], grid())  # replaced: the digest below is stale
    with pytest.raises(ConflictError) as conflict:
        client.plan_batch(map_ref(stored_map["id"], stored_map["digest"]), [query()])
    assert (conflict.value.status, conflict.value.code) == (409, "MAP_CHANGED")

    with pytest.raises(BadRequestError) as empty:
        client.plan_batch(grid(), [])
    assert empty.value.code == "INVALID_REQUEST" and "max_batch_queries" in empty.value.detail
    with pytest.raises(BadRequestError) as too_many:
        client.plan_batch(grid(), [query()] * 65)  # max_batch_queries is 64
    assert "got 65" in too_many.value.detail
    with pytest.raises(BadRequestError) as malformed:
        client.plan_batch(grid(), [{**query(), "map": grid()}])  # type: ignore[typeddict-unknown-key]
    assert malformed.value.code == "INVALID_REQUEST" and "map" in malformed.value.detail


def test_a_batch_larger_than_the_free_queue_is_refused_whole(small_service: str) -> None:
    with Client(small_service) as client:
        assert len(plans(client.plan_batch(grid(), [query(1), query(2)]))) == 2  # 1 worker + 1 queue place
        with pytest.raises(ServiceUnavailableError) as raised:
            client.plan_batch(grid(), [query(1), query(2), query(3)])
    assert (raised.value.status, raised.value.code) == (503, "OVERLOADED")
    assert "3 free places" in raised.value.detail


def test_the_async_client_plans_batches_too(service: str, stored_map: MapInfo) -> None:
    async def batch() -> List[Result]:
        async with AsyncClient(service) as client:
            return await client.plan_batch(map_ref(stored_map["id"]), [query(2, goal=IN_THE_WALL), query(1)])

    occupied, plan = asyncio.run(batch())
    assert isinstance(occupied, UnprocessableError) and occupied.code == "GOAL_OCCUPIED"
    assert not isinstance(plan, RrtformerError) and plan["status"] == "solved" and not crosses_wall(plan["path"])
