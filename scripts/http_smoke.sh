#!/usr/bin/env bash
# Usage: BIN=target/release/rrtformer scripts/http_smoke.sh   (from the repository root)
set -euo pipefail
# HTTP smoke test: start the built service on a free port, wait for /readyz,
# plan examples/grid_2d.json, then a request that names no planner (the
# bundled learned model must run), stop with SIGTERM and require exit code 0.
# Then a second service with a 300 ms shutdown grace period and a plan still
# running at SIGTERM must exit 1 (requests abandoned).
BIN=${BIN:-target/release/rrtformer}
LOG=$(mktemp)
PID=
trap 'kill "$PID" 2>/dev/null || true' EXIT

. "$(dirname "$0")/service.sh"

start_service
READY=
for _ in $(seq 1 100); do
  curl -sf "http://$ADDR/readyz" >/dev/null && { READY=1; break; }
  sleep 0.1
done
[ -n "$READY" ] || { echo "/readyz never became ready"; exit 1; }
OUT=$(curl -s -X POST "http://$ADDR/v1/plan" -H 'content-type: application/json' \
  --data @examples/grid_2d.json)
case "$OUT" in
  *'"status":"solved"'*) ;;
  *) echo "plan not solved: $OUT"; exit 1 ;;
esac
CELLS="$(printf '0,%.0s' $(seq 1 199))0"
OUT=$(curl -s -X POST "http://$ADDR/v1/plan" -H 'content-type: application/json' \
  --data "{\"map\":{\"format\":\"grid\",\"size\":[20,10],\"resolution\":1.0,\"cells\":[$CELLS]},\"start\":[1.5,1.5],\"goal\":[18.5,8.5],\"params\":{\"seed\":1}}")
case "$OUT" in
  *'"planner":"rrt_star_former"'*) ;;
  *) echo "the default planner is not rrt_star_former (the measured default with the models loaded): $OUT"; exit 1 ;;
esac
# The learned planner, named, engaged from the first sample: the bundled
# models are loaded and run.
OUT=$(curl -s -X POST "http://$ADDR/v1/plan" -H 'content-type: application/json' \
  --data "{\"map\":{\"format\":\"grid\",\"size\":[20,10],\"resolution\":1.0,\"cells\":[$CELLS]},\"start\":[1.5,1.5],\"goal\":[18.5,8.5],\"planner\":\"rrt_star_former\",\"params\":{\"seed\":1,\"engage_after\":0}}")
case "$OUT" in
  *'"planner":"rrt_star_former"'*'"model":{"name":"rrtformer2d"'*'"engaged_at_iteration":0'*) ;;
  *) echo "the learned planner did not run its model: $OUT"; exit 1 ;;
esac
kill -TERM "$PID"
RC=0; wait "$PID" || RC=$?
[ "$RC" -eq 0 ] || { echo "service exited with $RC after SIGTERM"; cat "$LOG.err"; exit 1; }
FIRST=$ADDR

RRTFORMER_SHUTDOWN_GRACE_MS=300 start_service --models "" --workers 1 --max-time-ms 20000
SLOW="{\"map\":{\"format\":\"grid\",\"size\":[20,10],\"resolution\":1.0,\"cells\":[$CELLS]},\"start\":[1.5,1.5],\"goal\":[18.5,8.5],\"planner\":\"rrt_star\",\"params\":{\"seed\":1,\"max_time_ms\":20000}}"
curl -s -m 30 -o /dev/null -X POST "http://$ADDR/v1/plan" -H 'content-type: application/json' \
  --data "$SLOW" &
CURL=$!
for _ in $(seq 1 100); do        # wait until the plan runs on the worker
  curl -s "http://$ADDR/metrics" | grep -q '^rrtformer_plans_in_flight 1' && break
  sleep 0.1
done
kill -TERM "$PID"
RC=0; wait "$PID" || RC=$?
wait "$CURL" 2>/dev/null || true
trap - EXIT
[ "$RC" -eq 1 ] || { echo "service exited with $RC (want 1) after its grace period ended with a plan running"; cat "$LOG.err"; exit 1; }
grep -q 'grace period (300 ms) ended with requests still in flight' "$LOG.err" \
  || { echo "no grace-period error"; cat "$LOG.err"; exit 1; }
rm -f "$LOG" "$LOG.err"
echo "http smoke test: ok ($FIRST; grace period: exit 1)"
