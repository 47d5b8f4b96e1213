#!/usr/bin/env bash
# Peak resident memory of `rrtformer serve` while it takes one large
# session stream message (issue 10, part 2: "a 60 MB WebSocket message
# costs about 1 GB"), and the same batch as an HTTP body for comparison.
#
#   scripts/ws_memory_check.sh [MESSAGE_MB=60]
#
# For each way in (the session's WebSocket stream, then POST .../updates),
# on a fresh server: creates a 4096 x 4096 session (0.05 m cells, robot
# radius 0.2 m), builds one update batch of 1024 x 1024-cell map_patch
# updates (a wall every 64 rows) whose JSON is about MESSAGE_MB (under the
# 64 MiB message limit), sends it, and prints the answer, its time, and
# the server's peak resident memory during it above what it held before
# (VmHWM reset through /proc/PID/clear_refs just before sending). Installs
# the `websockets` client (PyPI, pinned) into a throwaway venv.
# WS_CHECK_BIN picks another binary.
set -euo pipefail
MB=${1:-60}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${WS_CHECK_BIN:-$ROOT/target/release/rrtformer}
TMP=$(mktemp -d)
trap 'kill $PID 2>/dev/null || true; rm -rf "$TMP"' EXIT
python3 -m venv "$TMP/venv"
"$TMP/venv/bin/pip" install --quiet websockets==15.0.1
cat >"$TMP/check.py" <<'PY'
import asyncio, base64, http.client, json, sys, time
import websockets

port, pid, mb, way = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
N = 4096

def mem():
    d = {}
    for line in open(f"/proc/{pid}/status"):
        k, _, v = line.partition(":")
        if k in ("VmRSS", "VmHWM"):
            d[k] = int(v.split()[0]) / 1024
    return d["VmRSS"], d["VmHWM"]

def reset_peak():
    with open(f"/proc/{pid}/clear_refs", "w") as f:
        f.write("5")

def post(path, body):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
    c.request("POST", path, body=body, headers={"Content-Type": "application/json"})
    r = c.getresponse()
    return r.status, r.read()

cells = base64.b64encode(bytes(N * N)).decode()
create = json.dumps({"map": {"format": "grid", "size": [N, N], "resolution": 0.05, "cells_base64": cells},
                     "start": [1.0, 1.0], "goal": [200.0, 200.0], "planner": "rrt_star",
                     "params": {"seed": 1, "max_time_ms": 2000, "robot_radius": 0.2}})
status, body = post("/v1/sessions", create)
assert status == 201, (status, body[:300])
sid = json.loads(body)["id"]
# Patches of 1024 x 1024 cells (a wall every 64 rows) until the batch is
# about `mb` MB.
free, wall = ",".join(["0"] * 1024), ",".join(["100"] * 1024)
rows = ",".join(wall if r % 64 == 32 else free for r in range(1024))
patches, size, k = [], 2, 0
while True:
    x, y = 1024 * (k % 4), 1024 * ((k // 4) % 4)
    text = '{"type":"map_patch","x":%d,"y":%d,"width":1024,"height":1024,"data":[%s]}' % (x, y, rows)
    if size + len(text) + 1 > mb * 1e6:
        break
    patches.append(text)
    size += len(text) + 1
    k += 1
batch = "[" + ",".join(patches) + "]"
print(f"session {sid[:8]} on {N} x {N}; batch of {len(patches)} patches, {len(batch) / 1e6:.1f} MB")

async def over_ws():
    uri = f"ws://127.0.0.1:{port}/v1/sessions/{sid}/stream"
    async with websockets.connect(uri, max_size=None, open_timeout=30) as ws:
        await ws.recv()  # the current plan
        rss0, _ = mem()
        reset_peak()
        t = time.perf_counter()
        await ws.send('{"seq": 1, "updates": %s}' % batch)
        while True:
            msg = json.loads(await ws.recv())
            if msg.get("type") in ("ack", "error"):
                break
        dt = time.perf_counter() - t
        rss1, hwm = mem()
        return msg.get("type"), msg.get("code"), dt, rss0, hwm, rss1

if way == "ws":
    kind, code, dt, rss0, hwm, rss1 = asyncio.run(over_ws())
    print(f"WebSocket message: {kind}{' ' + code if code else ''} in {dt:.2f} s; resident before {rss0:.0f} MiB, "
          f"peak {hwm:.0f} MiB (+{hwm - rss0:.0f} MiB = {(hwm - rss0) / (len(batch) / 2**20):.2f} x the message), after {rss1:.0f} MiB")
else:
    rss0, _ = mem()
    reset_peak()
    t = time.perf_counter()
    status, body = post(f"/v1/sessions/{sid}/updates", batch)
    dt = time.perf_counter() - t
    rss1, hwm = mem()
    print(f"HTTP body:         {status} in {dt:.2f} s; resident before {rss0:.0f} MiB, "
          f"peak {hwm:.0f} MiB (+{hwm - rss0:.0f} MiB = {(hwm - rss0) / (len(batch) / 2**20):.2f} x the body), after {rss1:.0f} MiB")
PY
for way in ws http; do
  PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
  "$BIN" serve --addr "127.0.0.1:$PORT" --models "" >"$TMP/serve.log" 2>&1 &
  PID=$!
  for _ in $(seq 100); do curl -sf "http://127.0.0.1:$PORT/healthz" >/dev/null && break; sleep 0.1; done
  "$TMP/venv/bin/python" "$TMP/check.py" "$PORT" "$PID" "$MB" "$way"
  kill $PID; wait $PID 2>/dev/null || true
done
