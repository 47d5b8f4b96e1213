# Sourced by the scripts that test a running service (http_smoke.sh,
# schema_check.sh). Needs BIN and LOG set.
#
# start_service ARGS...: starts "$BIN serve --addr 127.0.0.1:0 ARGS" and
# sets PID and ADDR (the service prints the port it got).
start_service() {
  "$BIN" serve --addr 127.0.0.1:0 "$@" >"$LOG" 2>"$LOG.err" &
  PID=$!
  ADDR=
  for _ in $(seq 1 100); do
    ADDR=$(sed -n 's|^rrtformer listening on http://||p' "$LOG")
    [ -n "$ADDR" ] && break
    kill -0 "$PID" 2>/dev/null || { echo "service exited:"; cat "$LOG.err"; exit 1; }
    sleep 0.1
  done
  [ -n "$ADDR" ] || { echo "service did not start"; cat "$LOG.err"; exit 1; }
}
