#!/usr/bin/env bash
# Usage: BIN=target/release/rrtformer scripts/http_smoke.sh   (from the repository root)
set -euo pipefail
# HTTP smoke test: start the built service on a free port, wait for /readyz,
# plan examples/grid_2d.json, then a request that names no planner (the
# bundled learned model must run), stop with SIGTERM and require exit code 0.
BIN=${BIN:-target/release/rrtformer}
LOG=$(mktemp)
"$BIN" serve --addr 127.0.0.1:0 >"$LOG" 2>"$LOG.err" &
PID=$!
trap 'kill "$PID" 2>/dev/null || true' EXIT
ADDR=
for _ in $(seq 1 100); do        # the service prints the port it got
  ADDR=$(sed -n 's|^rrtformer listening on http://||p' "$LOG")
  [ -n "$ADDR" ] && break
  kill -0 "$PID" 2>/dev/null || { echo "service exited:"; cat "$LOG.err"; exit 1; }
  sleep 0.1
done
[ -n "$ADDR" ] || { echo "service did not start"; cat "$LOG.err"; exit 1; }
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
  *'"planner":"rrt_star_former"'*'"model":{"name":"rrtformer2d"'*) ;;
  *) echo "the default planner is not the learned one: $OUT"; exit 1 ;;
esac
kill -TERM "$PID"
RC=0; wait "$PID" || RC=$?
trap - EXIT
[ "$RC" -eq 0 ] || { echo "service exited with $RC after SIGTERM"; cat "$LOG.err"; exit 1; }
rm -f "$LOG" "$LOG.err"
echo "http smoke test: ok ($ADDR)"
