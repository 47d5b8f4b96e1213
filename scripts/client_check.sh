#!/usr/bin/env bash
# Usage: BIN=target/release/rrtformer scripts/client_check.sh   (from the repository root)
set -euo pipefail
# The Python client (clients/python): install it with its test extra into a
# throwaway venv, run its tests (they start "$BIN serve" themselves and check
# the models against openapi/openapi.json), then run the examples against a
# service started here.
BIN=${BIN:-target/release/rrtformer}
BIN=$(realpath "$BIN")
tmp=$(mktemp -d)
LOG="$tmp/service.log"
PID=
trap 'kill "$PID" 2>/dev/null || true; rm -rf "$tmp"' EXIT

. "$(dirname "$0")/service.sh"

python3 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install --quiet --disable-pip-version-check "./clients/python[test]"

echo "-- client tests"
RRTFORMER_BIN="$BIN" "$tmp/venv/bin/python" -m pytest -p no:cacheprovider -q clients/python/tests

echo "-- examples"
start_service
"$tmp/venv/bin/python" clients/python/examples/plan_pgm_yaml.py "http://$ADDR" > "$tmp/plan.out" \
  || { echo "plan_pgm_yaml.py failed:"; cat "$tmp/plan.out"; exit 1; }
head -n 1 "$tmp/plan.out"
"$tmp/venv/bin/python" clients/python/examples/follow_session.py "http://$ADDR" > "$tmp/follow.out" \
  || { echo "follow_session.py failed:"; cat "$tmp/follow.out"; exit 1; }
grep -q 'reason blocked' "$tmp/follow.out" && grep -q 'the stream ended with the session' "$tmp/follow.out" \
  || { echo "follow_session.py saw no re-plan or no end:"; cat "$tmp/follow.out"; exit 1; }
echo "follow_session.py: $(grep -c '^plan ' "$tmp/follow.out") plans followed"
"$tmp/venv/bin/python" clients/python/examples/fleet_batch.py "http://$ADDR" > "$tmp/fleet.out" \
  || { echo "fleet_batch.py failed:"; cat "$tmp/fleet.out"; exit 1; }
grep -q 'refused GOAL_OCCUPIED' "$tmp/fleet.out" \
  || { echo "fleet_batch.py saw no per-query problem:"; cat "$tmp/fleet.out"; exit 1; }
echo "fleet_batch.py: $(tail -n 1 "$tmp/fleet.out")"
kill -TERM "$PID"
wait "$PID" || true
PID=
echo "python client check: ok"
