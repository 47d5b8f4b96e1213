#!/usr/bin/env bash
# Scale-out for real on one machine: three `rrtformer serve` replicas behind
# nginx (scripts/scale_out.sh), checked through the front with the Python
# client (scripts/scale_out_check.py): plans spread over the replicas, a
# session's requests and stream stay on one, a killed replica's sessions
# answer 404 and are re-created elsewhere. Installs nginx (Debian package)
# when it is missing. Needs BIN.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${BIN:?set BIN to the rrtformer binary}"
if ! command -v nginx >/dev/null; then
  echo "installing nginx (Debian package)"
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nginx >/dev/null
fi
work="$(mktemp -d)"
trap 'bash scripts/scale_out.sh stop "$work/front"; rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check ./clients/python
BIN="$BIN" bash scripts/scale_out.sh start "$work/front"
timeout 300 "$work/venv/bin/python" scripts/scale_out_check.py "$work/front"
