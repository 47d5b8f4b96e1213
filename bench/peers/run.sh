#!/usr/bin/env bash
# Run the OMPL peer benchmark.
#   bench/peers/run.sh SCENES.jsonl RESULTS.jsonl [--planners a,b] [--budget-ms MS] [--no-fork]
# Builds bench/peers/build/ompl_peer via setup.sh first when it is missing
# (or older than ompl_peer.cpp).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BIN="$HERE/build/ompl_peer"
if [ "$#" -lt 2 ]; then
  echo "usage: $0 SCENES.jsonl RESULTS.jsonl [--planners ompl_rrt_star,ompl_informed_rrt_star] [--budget-ms MS] [--no-fork]" >&2
  exit 2
fi
if [ ! -x "$BIN" ] || [ "$HERE/ompl_peer.cpp" -nt "$BIN" ]; then
  "$HERE/setup.sh"
fi
exec "$BIN" "$@"
