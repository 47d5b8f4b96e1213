#!/usr/bin/env bash
# Usage: BIN=target/release/rrtformer scripts/viewer_check.sh   (from the repository root)
set -euo pipefail
# The browser viewer (/viewer, issue 15) end to end: Debian's chromium
# (installed here when missing) driven by playwright-core (pinned in
# tests/viewer/package-lock.json) against a service started here. The test
# fails on any request leaving 127.0.0.1; it writes docs/viewer/plan.png and
# docs/viewer/session.png (SHOTS=dir to put them elsewhere) and prints the
# time to the first plan on nav2_warehouse.
BIN=${BIN:-target/release/rrtformer}
BIN=$(realpath "$BIN")
tmp=$(mktemp -d)
LOG="$tmp/service.log"
PID=
trap 'kill "$PID" 2>/dev/null || true; rm -rf "$tmp"' EXIT

. "$(dirname "$0")/service.sh"

if ! [ -x /usr/bin/chromium ]; then
  echo "-- installing chromium (Debian)"
  SUDO=; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
command -v npm >/dev/null || { echo "npm is needed (apt-get install nodejs npm)"; exit 1; }
npm ci --prefix tests/viewer --no-audit --no-fund --silent

start_service
echo "-- viewer test against http://$ADDR (chromium $(/usr/bin/chromium --version 2>/dev/null | awk '{print $2}'))"
BASE_URL="http://$ADDR" timeout 150 node tests/viewer/viewer.spec.mjs \
  || { echo "viewer test failed; service log:"; tail -n 20 "$LOG.err"; exit 1; }
kill -TERM "$PID"
wait "$PID" || true
PID=
echo "viewer check: ok"
