#!/usr/bin/env bash
# Soak test (issue 10, part 5): `rrtformer serve` under a steady mix of plans
# and session updates for MINUTES, resident memory sampled every 10 s
# (scripts/soak.py says what it sends). Prints one line per sample, the
# counts, and the resident-memory summary after the first two minutes.
#
#   scripts/soak.sh [MINUTES=30] [PLAN_RATE=20] [SESSIONS=10] [UPDATE_RATE=20]
#
# SOAK_BIN picks another binary, SOAK_OUT the CSV (default
# bench-out/soak.csv). Needs python3 and curl; Linux (/proc).
set -euo pipefail
MINUTES=${1:-30}
PLAN_RATE=${2:-20}
SESSIONS=${3:-10}
UPDATE_RATE=${4:-20}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BIN=${SOAK_BIN:-$ROOT/target/release/rrtformer}
OUT=${SOAK_OUT:-$ROOT/bench-out/soak.csv}
mkdir -p "$(dirname "$OUT")"
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
LOG=$(mktemp)
"$BIN" serve --addr "127.0.0.1:$PORT" >"$LOG" 2>&1 &
PID=$!
trap 'kill $PID 2>/dev/null || true; rm -f "$LOG"' EXIT
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$PORT/healthz" >/dev/null && break; sleep 0.1; done
echo "== soak: $MINUTES min, $PLAN_RATE plans/s, $SESSIONS sessions, $UPDATE_RATE update batches/s, pid $PID, port $PORT"
status=0
python3 scripts/soak.py "$PORT" "$PID" "$MINUTES" "$PLAN_RATE" "$SESSIONS" "$UPDATE_RATE" "$OUT" || status=$?
python3 - "$OUT" <<'PY'
import csv, statistics, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if float(r["elapsed_s"]) >= 120]
if rows:
    rss = [float(r["rss_mib"]) for r in rows]
    med = statistics.median(rss)
    print(f"resident memory after 2 min: median {med:.1f} MiB, min {min(rss):.1f} ({(min(rss) / med - 1) * 100:+.1f} %), "
          f"max {max(rss):.1f} ({(max(rss) / med - 1) * 100:+.1f} %), first {rss[0]:.1f}, last {rss[-1]:.1f}; "
          f"peak (VmHWM) {rows[-1]['hwm_mib']} MiB")
PY
if ! kill -0 $PID 2>/dev/null; then echo "the service died"; status=1; fi
exit $status
