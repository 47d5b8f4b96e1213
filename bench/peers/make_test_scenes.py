#!/usr/bin/env python3
"""Write three small test scenes for the OMPL peer (stdlib only).

  python3 bench/peers/make_test_scenes.py OUT.jsonl

1. test_discs2d: 100x100, res 1, a few blocked discs (a cell is blocked when
   its centre lies inside a disc), start (5.5, 5.5), goal (90.5, 90.5).
2. test_empty3d: empty 20x20x20, start (2.5, 2.5, 2.5), goal (17.5, 17.5, 17.5).
3. test_walled2d: 50x50, the goal enclosed by a closed square wall: no path.
"""
import json
import sys


def scene(family, seed, size, blocked, start, goal, step=4.0, tol=4.0, budget=1000, rng_seed=7):
    return {
        "family": family,
        "seed": seed,
        "dim": len(size),
        "size": list(size),
        "resolution": 1.0,
        "origin": [0.0] * len(size),
        "blocked": "".join("1" if b else "0" for b in blocked),
        "start": list(start),
        "goal": list(goal),
        "step": step,
        "goal_tolerance": tol,
        "goal_bias": 0.05,
        "budget_ms": budget,
        "rng_seed": rng_seed,
    }


def discs2d():
    w = h = 100
    discs = [(30.0, 30.0, 12.0), (60.0, 55.0, 15.0), (75.0, 20.0, 10.0), (25.0, 75.0, 10.0), (85.0, 75.0, 6.0)]
    blocked = []
    for y in range(h):
        for x in range(w):
            cx, cy = x + 0.5, y + 0.5
            blocked.append(any((cx - dx) ** 2 + (cy - dy) ** 2 <= r * r for dx, dy, r in discs))
    return scene("test_discs2d", 0, (w, h), blocked, (5.5, 5.5), (90.5, 90.5))


def empty3d():
    n = 20
    return scene("test_empty3d", 0, (n, n, n), [False] * n ** 3, (2.5, 2.5, 2.5), (17.5, 17.5, 17.5), step=2.0, tol=1.0)


def walled2d():
    w = h = 50
    blocked = [False] * (w * h)
    # closed square ring of cells [35, 45] x [35, 45] around the goal (40.5, 40.5)
    for y in range(35, 46):
        for x in range(35, 46):
            if x in (35, 45) or y in (35, 45):
                blocked[x + w * y] = True
    return scene("test_walled2d", 0, (w, h), blocked, (5.5, 5.5), (40.5, 40.5))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "test_scenes.jsonl"
    with open(out, "w") as f:
        for s in (discs2d(), empty3d(), walled2d()):
            f.write(json.dumps(s) + "\n")
    print(out)


if __name__ == "__main__":
    main()
