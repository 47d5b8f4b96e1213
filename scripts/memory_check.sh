#!/usr/bin/env bash
# Peak resident memory of `rrtformer serve` under N concurrent worst-case
# plan bodies, and /healthz latency meanwhile (issue 10, part 2).
#
#   scripts/memory_check.sh [N=6] [BODY_MIB=64]
#
# Builds a BODY_MIB JSON body with a 4096² `cells` array (the default
# body limit is 64 MiB, so 64 means just under it), starts the release
# binary on a free port without models, posts it N times at once, and
# prints each answer's status, the server's VmHWM, and /healthz p50/p99
# from a keep-alive prober running throughout. Set
# RRTFORMER_MAX_BODY_BYTES_IN_FLIGHT etc. in the environment to try other
# budgets, and MEMORY_CHECK_BIN to measure another binary. Needs python3
# and curl; Linux (/proc).
set -euo pipefail
N=${1:-6}
MIB=${2:-64}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${MEMORY_CHECK_BIN:-$ROOT/target/release/rrtformer}  # not RRTFORMER_*: the service refuses unknown ones
TMP=$(mktemp -d)
trap 'kill $PID 2>/dev/null || true; rm -rf "$TMP"' EXIT

python3 - "$TMP/body.json" "$MIB" <<'PY'
import sys
path, mib = sys.argv[1], float(sys.argv[2])
n = 4096
target = int(mib * 2**20) - 16384  # the header and the commas between rows
# Pad the values with spaces so that the body reaches the target size.
row_budget = target // n
values = ["100" if x % 512 == 0 else "0" for x in range(n)]
extra = max(0, row_budget - (sum(map(len, values)) + n - 1))
row = [" " * (extra // n + (1 if x < extra % n else 0)) + v for x, v in enumerate(values)]
line = ",".join(row)
with open(path, "w") as f:
    f.write('{"map":{"format":"grid","size":[%d,%d],"resolution":0.05,"cells":[' % (n, n))
    for y in range(n):
        f.write(line if y == 0 else "," + line)
    f.write(']},"start":[1.0,1.0],"goal":[200.0,200.0],"planner":"rrt_star",'
            '"params":{"max_time_ms":2000,"robot_radius":0.2,"seed":1}}')
PY
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
"$BIN" serve --addr "127.0.0.1:$PORT" --models "" >"$TMP/serve.log" 2>&1 &
PID=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$PORT/healthz" >/dev/null && break; sleep 0.1; done
echo "body: $(du -m "$TMP/body.json" | cut -f1) MiB; at rest: $(grep VmRSS /proc/$PID/status | awk '{print $2, $3}')"

python3 - "$PORT" 8 >"$TMP/probe.txt" <<'PY' &
import http.client, sys, time
port, dur = int(sys.argv[1]), float(sys.argv[2])
c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
lat, end = [], time.time() + dur
while time.time() < end:
    t = time.perf_counter()
    c.request("GET", "/healthz")
    c.getresponse().read()
    lat.append((time.perf_counter() - t) * 1e3)
    time.sleep(0.01)
lat.sort()
n = len(lat)
print(f"/healthz during the load: n={n} p50={lat[n // 2]:.1f} ms "
      f"p99={lat[min(n - 1, int(n * 0.99))]:.1f} ms max={lat[-1]:.1f} ms")
PY
PROBE=$!
sleep 0.3
pids=()
for i in $(seq "$N"); do
  curl -s -o /dev/null -w "request $i: %{http_code} in %{time_total} s\n" \
    -H 'content-type: application/json' --data-binary @"$TMP/body.json" \
    "http://127.0.0.1:$PORT/v1/plan" &
  pids+=($!)
done
wait "${pids[@]}"
wait $PROBE
cat "$TMP/probe.txt"
echo "peak resident memory: $(grep VmHWM /proc/$PID/status | awk '{print $2, $3}')"
