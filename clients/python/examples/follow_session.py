"""Follow a planning session's stream while map patches arrive, with the rrtformer service.

    python follow_session.py http://127.0.0.1:8080

Opens a session on an empty 30 × 20 grid, follows its WebSocket stream and,
meanwhile, closes one gap after another in a wall across the map: each patch
is sent on the stream (answered by an ``ack``), the last one over HTTP, and
every plan the stream pushes is printed with its map version and reason.
A dropped connection is reconnected on its own (the next plan printed is then
the session's latest). Deleting the session at the end closes the stream.
"""

import argparse
import asyncio
from typing import List

from rrtformer_client import AsyncClient, SessionStream
from rrtformer_client.models import MapPatchUpdate, PlanRequest

WIDTH, HEIGHT = 30, 20


def request() -> PlanRequest:
    return {
        "map": {"format": "grid", "size": [WIDTH, HEIGHT], "cells": [0] * (WIDTH * HEIGHT)},
        "start": [2.5, 10.5],
        "goal": [27.5, 10.5],
        "params": {"seed": 7, "max_time_ms": 100, "replan_time_ms": 50},
    }


def wall_piece(y: int, height: int) -> MapPatchUpdate:
    """Cells x = 15, y .. y + height - 1 blocked."""
    return {"type": "map_patch", "x": 15, "y": y, "width": 1, "height": height, "data": [100] * height}


async def show_plans(stream: SessionStream) -> None:
    async for event in stream:
        plan = event["plan"]
        path: List[List[float]] = plan["path"]
        top = max((y for _, y in path), default=float("nan"))
        print(f"plan  map_version {event['map_version']}  reason {event['reason']!s:12}  {plan['status']:8}"
              f"  cost {plan['cost'] or 0:6.2f}  {len(path):3} waypoints, max y {top:5.2f}")


async def main(base_url: str) -> None:
    async with AsyncClient(base_url, session_key="example-robot") as client:
        session = await client.create_session(request())
        print(f"session {session['id']}: first plan {session['plan']['status']}, cost {session['plan']['cost']:.2f}")
        async with client.stream(session["id"]) as stream:
            printer = asyncio.create_task(show_plans(stream))
            for y, height in ((6, 8), (3, 3), (14, 3)):  # the wall grows, the plans go around it
                await asyncio.sleep(0.3)
                ack = await stream.send(wall_piece(y, height))
                print(f"ack   map_version {ack['map_version']}  replanned {ack['replanned']}")
            await asyncio.sleep(0.3)
            result = await client.update_session(session["id"], wall_piece(0, 3))  # over HTTP this time
            print(f"http  map_version {result['map_version']}  replanned {result['replanned']}")
            await asyncio.sleep(0.3)
            await client.delete_session(session["id"])
            await printer  # the stream ends: the session is gone
        print("the stream ended with the session")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base_url", help="the service, e.g. http://127.0.0.1:8080")
    asyncio.run(main(parser.parse_args().base_url))
