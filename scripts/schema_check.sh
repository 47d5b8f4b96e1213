#!/usr/bin/env bash
# Usage: BIN=target/release/rrtformer SCHEMATHESIS=path/to/schemathesis \
#        scripts/schema_check.sh            (from the repository root)
set -euo pipefail
# Schema testing against the running service: schemathesis (pinned in
# .ci/run) generates requests from openapi/openapi.json, positive and
# negative, examples, coverage, fuzzing and stateful sequences over the
# session links, and checks every response against the document.
#
# Gated (the run fails on any finding): no 5xx but the documented 503s,
# status codes, content types, response schemas and headers as
# documented, unsupported methods, auth, use after delete.
# Reported only: `positive_data_acceptance` / `negative_data_rejection`
# (a schema-valid request refused, a schema-violating one accepted), whose
# remaining findings are of kinds a JSON Schema cannot state or the server
# refuses on purpose (openapi/README.md lists them).
BIN=${BIN:-target/release/rrtformer}
SCHEMATHESIS=${SCHEMATHESIS:-schemathesis}
SEED=${SCHEMA_CHECK_SEED:-1}
EXAMPLES=${SCHEMA_CHECK_EXAMPLES:-30}
LOG=$(mktemp)
PID=
trap 'kill "$PID" 2>/dev/null || true' EXIT

. "$(dirname "$0")/service.sh"
start_service --max-time-ms 50
URL="http://$ADDR/openapi.json"

echo "-- gated checks (seed $SEED, $EXAMPLES examples per operation)"
"$SCHEMATHESIS" run "$URL" --checks all \
  --exclude-checks positive_data_acceptance,negative_data_rejection \
  --max-examples "$EXAMPLES" --seed "$SEED" --no-color

echo "-- reported only: schema-valid requests refused / schema-violating ones accepted"
"$SCHEMATHESIS" run "$URL" --checks positive_data_acceptance,negative_data_rejection \
  --max-examples "$EXAMPLES" --seed "$SEED" --no-color | sed -n '/^Failures:/,/^Test cases:/p' || true

kill -TERM "$PID"
wait "$PID" || true
PID=
