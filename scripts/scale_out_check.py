"""The routing of scripts/scale_out.sh, tested through its nginx front with the Python client.

- Stateless plans spread over all three replicas (each one's planning count grows).
- A session's create, updates and WebSocket stream, sent with one X-Session-Key, all
  reach one replica: exactly one replica knows the session, with every update applied,
  and the stream pushes the re-plan of an update.
- When that replica is killed, the session answers 404 through the front, and a client
  that creates it again (same key) carries on, on another replica.
- Throughput of the three replicas against one (same per-replica workers), closed loop.

Usage: python scale_out_check.py DIR   (DIR as given to scale_out.sh start)
"""

import asyncio
import os
import signal
import sys
import threading
import time
import urllib.error
import urllib.request
from typing import Dict, List

from rrtformer_client import AsyncClient, Client, NotFoundError

FRONT = "http://127.0.0.1:19090"
PORTS = [19091, 19092, 19093]


def grid(wall: bool) -> dict:
    w, h = 30, 20
    cells = [100 if wall and x == 15 and y < 17 else 0 for y in range(h) for x in range(w)]
    return {"format": "grid", "size": [w, h], "resolution": 1.0, "cells": cells}


def plan_request(seed: int) -> dict:
    return {"map": grid(True), "start": [2.5, 2.5], "goal": [27.5, 2.5], "planner": "rrt_star",
            "params": {"seed": seed, "stop_on_first_solution": True, "max_time_ms": 2000}}


def planned(port: int) -> int:
    text = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=5).read().decode()
    for line in text.splitlines():
        if line.startswith("rrtformer_planning_duration_seconds_count"):
            return int(float(line.split()[-1]))
    return 0


def holders(session_id: str, ports: List[int]) -> Dict[int, dict]:
    """The replicas (asked directly) that know the session."""
    out = {}
    for port in ports:
        with Client(f"http://127.0.0.1:{port}") as direct:
            try:
                out[port] = dict(direct.get_session(session_id))
            except NotFoundError:
                pass
    return out


def check(ok: bool, what: str) -> None:
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        sys.exit(1)


def spread() -> None:
    before = {p: planned(p) for p in PORTS}
    with Client(FRONT) as front:
        for seed in range(60):
            assert front.plan(plan_request(seed))["status"] == "solved"
    delta = {p: planned(p) - before[p] for p in PORTS}
    print(f"      plans per replica over 60 through the front: {delta}")
    check(all(d > 0 for d in delta.values()) and sum(delta.values()) == 60, "stateless plans spread over all three replicas")


async def session_on_one_replica(key: str) -> tuple:
    body = {"map": grid(False), "start": [2.5, 10.5], "goal": [27.5, 10.5], "planner": "rrt_star",
            "params": {"seed": 3, "max_time_ms": 100}}
    with Client(FRONT, session_key=key) as front:
        created = front.create_session(body)
        sid = created["id"]
        for x in (3.0, 3.5, 4.0, 4.5):
            front.update_session(sid, {"type": "robot", "position": [x, 10.5]})
    async with AsyncClient(FRONT, session_key=key) as client:
        async with client.stream(sid) as stream:
            first = await stream.__anext__()
            check(first["plan"]["status"] == "solved", "the stream (WebSocket through nginx) starts with the plan")
            wall = {"type": "map_patch", "x": 10, "y": 0, "width": 1, "height": 19, "data": [100] * 19}
            with Client(FRONT, session_key=key) as front:
                front.update_session(sid, wall)
            pushed = await asyncio.wait_for(stream.__anext__(), 10)
            check(pushed["reason"] == "blocked", "an update's re-plan reaches the stream")
    found = holders(sid, PORTS)
    check(len(found) == 1, f"exactly one replica holds the session (it is on {list(found)})")
    port, info = next(iter(found.items()))
    check(info["updates_applied"] == 5, "every update reached that replica (5 applied)")
    return sid, port, body


def failover(sid: str, port: int, body: dict, key: str, directory: str) -> None:
    with open(os.path.join(directory, f"replica-{port}.pid")) as f:
        os.kill(int(f.read()), signal.SIGKILL)
    time.sleep(0.5)
    with Client(FRONT, session_key=key) as front:
        try:
            front.get_session(sid)
            check(False, "the killed replica's session answers 404")
        except NotFoundError as e:
            check(e.code == "NOT_FOUND", "the killed replica's session answers 404 NOT_FOUND through the front")
        again = front.create_session(body)
        front.update_session(again["id"], {"type": "robot", "position": [3.0, 10.5]})
        alive = [p for p in PORTS if p != port]
        found = holders(again["id"], alive)
        check(len(found) == 1 and found[next(iter(found))]["updates_applied"] == 1,
              f"the re-created session carries on, on replica {list(found)}")


def throughput(base: str, seconds: float, clients: int) -> float:
    """Plans per second from `clients` closed-loop clients."""
    done = [0] * clients
    stop = time.monotonic() + seconds

    def run(i: int) -> None:
        with Client(base) as c:
            seed = i * 100000
            while time.monotonic() < stop:
                c.plan(plan_request(seed))
                seed += 1
                done[i] += 1

    threads = [threading.Thread(target=run, args=(i,)) for i in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return sum(done) / seconds


def main() -> None:
    directory = sys.argv[1]
    spread()
    key = "robot-7"
    sid, port, body = asyncio.run(session_on_one_replica(key))
    alive = [p for p in PORTS if p != port]
    one = throughput(f"http://127.0.0.1:{alive[0]}", 4.0, 4)
    front = throughput(FRONT, 4.0, 4)
    print(f"      throughput, 4 closed-loop clients: one replica {one:.0f} plans/s, "
          f"front over the replicas {front:.0f} plans/s (ratio {front / one:.2f}; one machine, 2 cores)")
    failover(sid, port, body, key, directory)
    print("scale-out check: ok")


if __name__ == "__main__":
    main()
