"""The HTTP calls against the running service: probes, planners, plans, and problems raised."""

import asyncio
import math

import pytest
from support import GOAL, REPO_ROOT, START, crosses_wall, ends, open_grid

from rrtformer_client import AsyncClient, BadRequestError, Client, UnprocessableError, map_from_pgm_yaml


def test_probes(client: Client) -> None:
    assert client.healthz()["status"] == "ok"
    ready = client.readyz()
    assert ready["status"] == "ready"
    assert ready["models"] == ["rrtformer2d", "rrtformer3d"]


def test_planners(client: Client) -> None:
    answer = client.planners()
    planners = {planner["name"]: planner for planner in answer["planners"]}
    assert {"rrt_star", "rrt_star_former", "informed_rrt_star"} <= set(planners)
    assert planners["rrt_star_former"]["default_for"] == [2, 3]  # the measured default, models loaded
    assert planners["rrt_star"]["default_for"] == []
    assert "max_time_ms" in {parameter["name"] for parameter in planners["rrt_star"]["parameters"]}
    assert {model["name"] for model in answer["models"]} == {"rrtformer2d", "rrtformer3d"}


def test_plan_on_a_grid(client: Client) -> None:
    plan = client.plan(open_grid(walled=True))
    assert plan["status"] == "solved" and plan["nav2_error_code"] == 0
    assert ends(plan["path"]) == [START, GOAL]
    assert not crosses_wall(plan["path"])
    length = sum(math.dist(a, b) for a, b in zip(plan["path"], plan["path"][1:]))
    assert plan["cost"] == pytest.approx(length, rel=1e-6)
    assert (plan["seed"], plan["planner"]) == (7, "rrt_star_former")
    assert plan["stats"]["iterations"] > 0


def test_plan_from_a_pgm_and_its_yaml(client: Client) -> None:
    start, goal = [-0.875, -2.325], [1.725, 1.675]  # free cells of tb3_sandbox (examples/nav2_tb3_sandbox.json)
    plan = client.plan(
        {
            "map": map_from_pgm_yaml(REPO_ROOT / "assets/maps/nav2/tb3_sandbox.yaml"),
            "start": start,
            "goal": goal,
            "params": {"seed": 7, "max_time_ms": 200},
        }
    )
    # Both ends lie in the map only with the YAML's origin (-10, -10) applied.
    assert plan["status"] == "solved"
    assert ends(plan["path"]) == [start, goal]
    assert plan["cost"] is not None and plan["cost"] >= math.dist(start, goal)


def test_start_in_an_obstacle_raises_its_problem(client: Client) -> None:
    request = open_grid(walled=True)
    request["start"] = [15.5, 10.5]  # in the wall
    with pytest.raises(UnprocessableError) as raised:
        client.plan(request)
    error = raised.value
    assert (error.status, error.code) == (422, "START_OCCUPIED")
    assert error.title == "The start is in collision"
    assert "15.5" in error.detail
    assert error.problem is not None and error.problem["type"] == "urn:rrtformer:problem:START_OCCUPIED"
    assert error.request_id


def test_a_malformed_request_is_a_bad_request(client: Client) -> None:
    request = open_grid()
    del request["goal"]  # type: ignore[misc]
    with pytest.raises(BadRequestError) as raised:
        client.plan(request)
    assert (raised.value.status, raised.value.code) == (400, "INVALID_REQUEST")
    assert "goal" in raised.value.detail


def test_the_async_client_plans_too(service: str) -> None:
    async def plan_three() -> None:
        async with AsyncClient(service) as client:
            plans = await asyncio.gather(*(client.plan(open_grid(seed)) for seed in (1, 2, 3)))
        assert [plan["seed"] for plan in plans] == [1, 2, 3]
        assert all(plan["status"] == "solved" and ends(plan["path"]) == [START, GOAL] for plan in plans)

    asyncio.run(plan_three())
