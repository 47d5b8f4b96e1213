#!/usr/bin/env bash
# Evaluation of the learned sampler (issue 3): rrt_star, informed_rrt_star and
# rrt_star_former on every scene family, the α ablation on paper2d.
# Usage: bash scripts/eval_learned.sh [OUT_DIR]   (from the repository root,
# after `cargo build --release`). Takes about 20 minutes on 2 cores (JOBS=2).
#
# Two kinds of runs per family, both on evaluation seeds 0..N-1:
#   first/  500 scenes, --stop-on-first-solution: time, nodes, iterations and
#           cost of the first solution (identical to a 1 s run's, which
#           continues from there; the seed fixes the run);
#   budget/ scenes with the full 1 s budget: the final cost.
set -euo pipefail
OUT=${1:-bench-out/learned}
BIN=${BIN:-target/release/rrtformer}
JOBS=${JOBS:-2}
PLANNERS=rrt_star,informed_rrt_star,rrt_star_former
run() { # family kind scenes planners extra...
  local family=$1 kind=$2 scenes=$3 planners=$4
  shift 4
  "$BIN" bench --family "$family" --scenes "$scenes" --planners "$planners" \
    --budget-ms 1000 --jobs "$JOBS" --out "$OUT/$family/$kind" "$@"
}
for family in ${FAMILIES:-paper2d paper2d-fixed nav2-real paper3d}; do
  extra=""
  # The α ablation (the paper's Table I) on paper2d.
  [ "$family" = paper2d ] && extra=",rrt_star_former@0,rrt_star_former@1"
  run "$family" first 500 "$PLANNERS$extra" --stop-on-first-solution
  run "$family" budget "${BUDGET_SCENES:-100}" "$PLANNERS"
done
echo "reports: $OUT/*/*/report.md"
