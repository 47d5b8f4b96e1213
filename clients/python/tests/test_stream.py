"""The session stream helper against the running service: plans, updates, the end, reconnects."""

import asyncio
import time
from typing import Awaitable, Callable, List, TypeVar

import pytest
from proxy import Proxy
from support import GOAL, START, crosses_wall, ends, open_grid, wall

from rrtformer_client import AsyncClient, Backoff, NotFoundError, SessionStream, StreamClosedError, StreamUpdateError
from rrtformer_client.models import PlanMessage, PlanResponse

T = TypeVar("T")
QUICK = Backoff(initial=0.05, maximum=0.2, tries=50)  # about 10 s of tries


def run(test: Callable[[AsyncClient], Awaitable[T]], service: str) -> T:
    async def with_client() -> T:
        async with AsyncClient(service) as client:
            return await asyncio.wait_for(test(client), timeout=60)

    return asyncio.run(with_client())


async def next_plan(stream: SessionStream) -> PlanMessage:
    return await asyncio.wait_for(stream.__anext__(), timeout=10)


async def plans_until(stream: SessionStream, map_version: int) -> List[PlanMessage]:
    """Every plan received up to and including the first on ``map_version``."""
    seen = [await next_plan(stream)]
    while seen[-1]["map_version"] != map_version:
        seen.append(await next_plan(stream))
    return seen


async def settled_plan(client: AsyncClient, session: str) -> PlanResponse:
    """The session's plan once no improvement replaces it any more (two reads 0.2 s apart agree)."""
    plan = (await client.get_session(session))["plan"]
    while True:
        await asyncio.sleep(0.2)
        again = (await client.get_session(session))["plan"]
        if again == plan:
            return plan
        plan = again


def test_the_first_plan_is_the_current_one_then_replans_follow(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        created = await client.create_session(open_grid())
        current = await settled_plan(client, created["id"])
        async with client.stream(created["id"]) as stream:
            first = await next_plan(stream)
            assert (first["type"], first["map_version"], first["plan"]) == ("plan", 0, current)

            result = await client.update_session(created["id"], wall())
            assert result["replanned"] and result["map_version"] == 1
            replan = (await plans_until(stream, 1))[-1]
            assert replan["reason"] in ("blocked", "improved")  # latest wins: an improvement may overtake
            assert replan["plan"]["status"] == "solved" and not crosses_wall(replan["plan"]["path"])
        await client.delete_session(created["id"])

    run(test, service)


def test_updates_sent_on_the_stream_are_answered(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        created = await client.create_session(open_grid())
        async with client.stream(created["id"]) as stream:
            await next_plan(stream)
            ack = await stream.send(wall())
            assert (ack["type"], ack["map_version"], ack["replanned"]) == ("ack", 1, True)
            replan = (await plans_until(stream, 1))[-1]
            assert not crosses_wall(replan["plan"]["path"])

            with pytest.raises(StreamUpdateError) as raised:
                await stream.send({"type": "map_patch", "x": 29, "y": 0, "width": 5, "height": 1, "data": [0] * 5})
            assert (raised.value.code, raised.value.status, raised.value.seq) == ("INVALID_UPDATE", None, 2)
            assert raised.value.detail.startswith("updates[0]")

            ack = await stream.send([{"type": "goal", "position": [27.5, 2.5]}])
            assert ack["seq"] == 3 and ack["map_version"] == 1 and ack["replanned"]
            goal_plan = await next_plan(stream)
            while goal_plan["plan"]["path"][-1] != [27.5, 2.5]:
                goal_plan = await next_plan(stream)
            assert goal_plan["reason"] in ("goal_changed", "improved")
        await client.delete_session(created["id"])

    run(test, service)


def test_the_stream_ends_when_the_session_is_deleted(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        created = await client.create_session(open_grid())
        async with client.stream(created["id"]) as stream:
            await next_plan(stream)
            await client.delete_session(created["id"])
            with pytest.raises(StopAsyncIteration):
                while True:
                    await next_plan(stream)
            with pytest.raises(StopAsyncIteration):  # and stays ended
                await next_plan(stream)
            assert stream.reconnects == 0

    run(test, service)


def test_a_dropped_connection_reconnects_to_the_latest_plan(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        proxy = Proxy(service.split("://", 1)[1])
        created = await client.create_session(open_grid())
        async with AsyncClient(await proxy.start()) as through_proxy:
            async with through_proxy.stream(created["id"], backoff=QUICK) as stream:
                assert (await next_plan(stream))["map_version"] == 0
                proxy.refusing = True
                proxy.cut()
                # While the stream is down, the session changes behind its back.
                result = await client.update_session(created["id"], wall())
                assert result["map_version"] == 1
                current = await settled_plan(client, created["id"])
                assert proxy.refused >= 2  # the stream kept trying meanwhile
                proxy.refusing = False
                seen = await plans_until(stream, 1)
                assert all(plan["map_version"] == 0 for plan in seen[:-1])  # from before the drop
                latest = seen[-1]
                assert latest["plan"] == current  # the plan a (re)connection starts from
                assert latest["plan"]["status"] == "solved" and not crosses_wall(latest["plan"]["path"])
                assert ends(latest["plan"]["path"]) == [START, GOAL]
                assert stream.reconnects == 1
                ack = await stream.send(wall(0))  # the new connection carries updates too
                assert ack["map_version"] == 2
            await proxy.stop()
        await client.delete_session(created["id"])

    run(test, service)


def test_reconnecting_gives_up_after_its_tries(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        proxy = Proxy(service.split("://", 1)[1])
        created = await client.create_session(open_grid())
        async with AsyncClient(await proxy.start()) as through_proxy:
            backoff = Backoff(initial=0.05, maximum=0.1, tries=4)
            async with through_proxy.stream(created["id"], backoff=backoff) as stream:
                await next_plan(stream)
                await proxy.stop()  # the service is unreachable from now on
                began = time.monotonic()
                with pytest.raises(StreamClosedError, match="in 4 tries"):
                    while True:
                        await next_plan(stream)
                assert time.monotonic() - began < 2.0  # 0 + 0.05 + 0.1 + 0.1 s of waiting, bounded
                with pytest.raises(StreamClosedError):
                    await stream.send(wall())
        await client.delete_session(created["id"])

    run(test, service)


def test_a_stream_of_an_unknown_session_is_not_found(service: str) -> None:
    async def test(client: AsyncClient) -> None:
        began = time.monotonic()
        with pytest.raises(NotFoundError) as raised:
            await client.stream("00000000-0000-4000-8000-000000000000").open()
        assert raised.value.code == "NOT_FOUND"
        assert time.monotonic() - began < 1.0  # not retried

    run(test, service)
