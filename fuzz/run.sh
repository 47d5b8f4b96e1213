#!/usr/bin/env bash
# Runs fuzz targets with cargo fuzz (stable toolchain: no sanitizer, so
# `-s none`; Rust's own checks still panic on overflow-free bugs, bounds and
# unwraps), each for SECONDS, JOBS at a time, from the committed seeds
# (seeds/<target>) and the corpus grown by earlier runs (corpus/<target>,
# not committed). Prints each target's executions, coverage and findings;
# a crash leaves its input in artifacts/<target>/ and fails the run.
#
#   fuzz/run.sh [SECONDS=600] [JOBS=2] [TARGET ...]   (default: every target)
#
# Needs `cargo install cargo-fuzz` (cargo-fuzz 0.13).
set -uo pipefail
cd "$(dirname "$0")"
SECONDS_EACH=${1:-600}
JOBS=${2:-2}
shift 2 2>/dev/null || shift $#
TARGETS=("$@")
if [ ${#TARGETS[@]} -eq 0 ]; then
  mapfile -t TARGETS < <(cargo fuzz list)
fi
cargo fuzz build -O -s none >/dev/null || exit 1
mkdir -p logs
run_one() {
  local t=$1 dict=()
  case "$t" in pgm|png|map_yaml|grid_base64) ;; *) dict=(-dict=json.dict) ;; esac
  mkdir -p "corpus/$t"
  local t0=$SECONDS
  cargo fuzz run -O -s none "$t" "corpus/$t" "seeds/$t" -- \
    -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "${dict[@]}" >"logs/$t.log" 2>&1
  local rc=$?
  local took=$((SECONDS - t0)) execs cov
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "logs/$t.log" | tail -1)
  echo "$t: rc $rc, ${execs:-?} executions in ${took} s (build included), ${cov:-cov ?}, corpus $(ls "corpus/$t" | wc -l) inputs"
  return $rc
}
status=0
running=0
for t in "${TARGETS[@]}"; do
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n || status=1; running=$((running - 1)); fi
done
while [ "$running" -gt 0 ]; do wait -n || status=1; running=$((running - 1)); done
exit $status
