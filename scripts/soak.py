#!/usr/bin/env python3
"""Soak load for `rrtformer serve` (issue 10, part 5): a steady mix of plans
and session updates for a fixed time, recording the server's resident
memory. Standard library only; run by scripts/soak.sh, which starts the
service.

  soak.py PORT PID MINUTES PLAN_RATE SESSIONS UPDATE_RATE OUT_CSV

- Plans: every repository example (examples/*.json: grid, occupancy_grid,
  costmap, image PGM/PNG, obstacles, 2D and 3D) in turn, each with a new
  seed and a 50 ms budget, at PLAN_RATE per second in total (two client
  threads, keep-alive connections).
- Sessions: SESSIONS sessions on a 200 x 200 grid, each with a 6 x 6 box
  moving across its path (one atomic batch per step: restore the cells it
  left, block the cells it enters, report the robot), UPDATE_RATE batches
  per second in total; every minute one session is deleted and a new one
  created (churn), and every stored map PUT is replaced by a new one.
- Every 10 s: VmRSS and VmHWM of PID, counts by status, latency p50/p99 of
  plans and updates since the last sample, written to OUT_CSV and stdout.

Exits non-zero on any 5xx (503 OVERLOADED counted apart) or on a transport
error.
"""
import base64
import glob
import http.client
import json
import sys
import threading
import time

PORT, PID = int(sys.argv[1]), int(sys.argv[2])
MINUTES, PLAN_RATE = float(sys.argv[3]), float(sys.argv[4])
SESSIONS, UPDATE_RATE, OUT = int(sys.argv[5]), float(sys.argv[6]), sys.argv[7]
END = time.time() + MINUTES * 60
N = 200

lock = threading.Lock()
counts = {}
lat = {"plan": [], "update": []}
failures = []


def record(kind, status, ms):
    with lock:
        key = f"{kind}_{status}"
        counts[key] = counts.get(key, 0) + 1
        if status < 300 and kind in lat:
            lat[kind].append(ms)
        elif status >= 500 and status != 503:
            failures.append(f"{kind} {status}")


class Client:
    def __init__(self):
        self.c = http.client.HTTPConnection("127.0.0.1", PORT, timeout=30)

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        headers = {"Content-Type": "application/json"} if data else {}
        for attempt in (0, 1):
            try:
                t = time.perf_counter()
                self.c.request(method, path, body=data, headers=headers)
                r = self.c.getresponse()
                payload = r.read()
                return r.status, payload, (time.perf_counter() - t) * 1e3
            except (http.client.HTTPException, OSError) as e:
                self.c.close()
                self.c = http.client.HTTPConnection("127.0.0.1", PORT, timeout=30)
                if attempt:
                    failures.append(f"{method} {path}: {e!r}")
                    return 599, b"", 0.0


def paced(rate, step):
    """Calls step(i) at `rate` per second until END (open loop, no catch-up
    bursts beyond one second)."""
    i, t0 = 0, time.time()
    while time.time() < END:
        due = t0 + i / rate
        now = time.time()
        if due > now:
            time.sleep(due - now)
        elif now - due > 1.0:
            t0, i = now, 0
        try:
            step(i)
        except Exception as e:  # a script bug must end the run, not one thread
            failures.append(f"{step.__qualname__}: {e!r}")
            return
        i += 1


def planner(offset):
    examples = [json.load(open(f)) for f in sorted(glob.glob("examples/*.json"))]
    client = Client()

    def step(i):
        req = dict(examples[(2 * i + offset) % len(examples)])
        req["params"] = dict(req.get("params") or {}, max_time_ms=50, seed=i * 2 + offset)
        status, _, ms = client.call("POST", "/v1/plan", req)
        record("plan", status, ms)

    paced(PLAN_RATE / 2, step)


def session_body(k):
    return {
        "map": {"format": "grid", "size": [N, N], "resolution": 0.05, "cells_base64": EMPTY},
        "start": [0.5, 5.0], "goal": [9.5, 5.0], "planner": "rrt_star",
        "params": {"seed": k, "max_time_ms": 200, "robot_radius": 0.1},
    }


def box(x, y, v):
    return {"type": "map_patch", "x": x, "y": y, "width": 6, "height": 6, "data": [v] * 36}


def sessions():
    client = Client()
    ids, pos = [], []
    for k in range(SESSIONS):
        status, payload, _ = client.call("POST", "/v1/sessions", session_body(k))
        if status != 201:
            failures.append(f"create {status} {payload[:200]!r}")
            return
        ids.append(json.loads(payload)["id"])
        pos.append(0)
    created = [time.time()]
    churned = [0]

    def step(i):
        k = i % SESSIONS
        # The box walks down the middle column; the robot creeps along.
        y0 = pos[k] % (N - 6)
        y1 = (pos[k] + 2) % (N - 6)
        pos[k] += 2
        robot = [0.5 + (pos[k] % 150) * 0.05, 5.0]
        batch = [box(97, y0, 0), box(97, y1, 100), {"type": "robot", "position": robot}]
        status, _, ms = client.call("POST", f"/v1/sessions/{ids[k]}/updates", batch)
        record("update", status, ms)
        if time.time() - created[0] >= 60:
            created[0] = time.time()
            churned[0] += 1
            j = churned[0] % SESSIONS
            record("delete", client.call("DELETE", f"/v1/sessions/{ids[j]}")[0], 0)
            status, payload, _ = client.call("POST", "/v1/sessions", session_body(churned[0]))
            record("create", status, 0)
            if status == 201:
                ids[j], pos[j] = json.loads(payload)["id"], 0
            # A stored map replaced every minute.
            grid = {"format": "grid", "size": [N, N], "resolution": 0.05, "cells_base64": EMPTY}
            record("put_map", client.call("PUT", f"/v1/maps/soak-{churned[0] % 3}", grid)[0], 0)

    paced(UPDATE_RATE, step)


def rss():
    fields = {}
    with open(f"/proc/{PID}/status") as f:
        for line in f:
            k, _, v = line.partition(":")
            if k in ("VmRSS", "VmHWM"):
                fields[k] = int(v.split()[0]) / 1024
    return fields.get("VmRSS", 0.0), fields.get("VmHWM", 0.0)


def pct(v, p):
    if not v:
        return float("nan")
    v = sorted(v)
    return v[min(len(v) - 1, int(p * len(v)))]


EMPTY = base64.b64encode(bytes(N * N)).decode()
threads = [threading.Thread(target=planner, args=(o,), daemon=True) for o in (0, 1)]
threads.append(threading.Thread(target=sessions, daemon=True))
for t in threads:
    t.start()
t0 = time.time()
with open(OUT, "w") as out:
    out.write("elapsed_s,rss_mib,hwm_mib,plans_ok,updates_ok,other,plan_p50_ms,plan_p99_ms,update_p50_ms,update_p99_ms\n")
    while time.time() < END + 1 and not (failures and not all(t.is_alive() for t in threads)):
        time.sleep(10)
        r, h = rss()
        with lock:
            ok_p, ok_u = len(lat["plan"]), len(lat["update"])
            other = sum(v for k, v in counts.items() if not k.endswith(("_200", "_201", "_204")))
            row = (time.time() - t0, r, h, ok_p, ok_u, other, pct(lat["plan"], 0.5),
                   pct(lat["plan"], 0.99), pct(lat["update"], 0.5), pct(lat["update"], 0.99))
            lat = {"plan": [], "update": []}
        out.write(",".join(f"{x:.1f}" if isinstance(x, float) else str(x) for x in row) + "\n")
        out.flush()
        print("t=%5.0fs rss=%6.1f MiB hwm=%6.1f MiB plans=%d updates=%d other=%d plan p50/p99=%.1f/%.1f ms update p50/p99=%.1f/%.1f ms" % row, flush=True)
for t in threads:
    t.join(timeout=70)
print("counts:", json.dumps(dict(sorted(counts.items()))))
if failures:
    print("FAILURES:", failures[:20])
    sys.exit(1)
