#!/usr/bin/env python3
"""Sanity-check ompl_peer output (stdlib only).

  python3 bench/peers/check_results.py SCENES.jsonl RESULTS.jsonl

Checks every result line has the shared schema, that cost_history is strictly
decreasing in cost and non-decreasing in time, that successful paths start at
the scene's start and end exactly at its goal, that final_cost equals the path
length and the last cost_history entry, and prints a summary table.
"""
import json
import math
import sys

KEYS = ["family", "seed", "planner", "success", "time_to_first_solution_ms", "initial_cost", "cost_at_100ms",
        "cost_at_500ms", "final_cost", "planning_time_ms", "nodes", "iterations", "cost_history", "path"]


def main():
    scenes = {}
    for line in open(sys.argv[1]):
        if line.strip():
            s = json.loads(line)
            scenes[(s["family"], json.dumps(s["seed"]))] = s
    problems = 0
    print(f"{'family':16} {'planner':24} {'ok':>3} {'first_ms':>9} {'initial':>9} {'@100ms':>9} {'@500ms':>9} "
          f"{'final':>9} {'straight':>9} {'iters':>7} {'nodes':>7}")
    for n, line in enumerate(open(sys.argv[2]), 1):
        r = json.loads(line)
        errs = [k for k in KEYS if k not in r]
        s = scenes.get((r.get("family"), json.dumps(r.get("seed"))))
        if s is None:
            errs.append("no matching scene")
        h = r.get("cost_history", [])
        for i in range(1, len(h)):
            if not (h[i][1] < h[i - 1][1] and h[i][0] >= h[i - 1][0]):
                errs.append(f"cost_history not monotone at {i}")
        p = r.get("path", [])
        straight = math.dist(s["start"], s["goal"]) if s else float("nan")
        if r.get("success"):
            if s and (p[0] != s["start"] or p[-1] != s["goal"]):
                errs.append("path endpoints differ from start/goal")
            length = sum(math.dist(p[i - 1], p[i]) for i in range(1, len(p)))
            if abs(length - r["final_cost"]) > 1e-6 * max(1.0, length):
                errs.append(f"final_cost {r['final_cost']} != path length {length}")
            if not h or abs(h[-1][1] - r["final_cost"]) > 1e-9 * max(1.0, length):
                errs.append("final_cost != last cost_history entry")
            if h and abs(h[0][0] - r["time_to_first_solution_ms"]) > 1e-9:
                errs.append("first cost_history time != time_to_first_solution_ms")
            if r["final_cost"] < straight - 1e-9:
                errs.append("final_cost shorter than the straight line")
            if r.get("path_valid") is False:
                errs.append("path_valid false")
        elif h or p:
            errs.append("failed run with history/path")
        if "error" in r:
            errs.append("error: " + r["error"])

        def f(v):
            return f"{v:9.2f}" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{'-':>9}"

        print(f"{r.get('family', '?'):16} {r.get('planner', '?'):24} {'yes' if r.get('success') else 'no':>3} "
              f"{f(r.get('time_to_first_solution_ms'))} {f(r.get('initial_cost'))} {f(r.get('cost_at_100ms'))} "
              f"{f(r.get('cost_at_500ms'))} {f(r.get('final_cost'))} {f(straight)} "
              f"{r.get('iterations')!s:>7} {r.get('nodes')!s:>7}")
        for e in errs:
            print(f"  line {n}: {e}")
        problems += len(errs)
    print("OK" if problems == 0 else f"{problems} problem(s)")
    return 0 if problems == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
