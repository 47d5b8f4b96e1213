"""What the tests share: the repository root, an open grid and a wall across its straight path."""

from pathlib import Path
from typing import List, Optional, Sequence

from rrtformer_client.models import BatchQuery, GridSpec, MapPatchUpdate, MapSpec, PlanParams, PlanRequest

REPO_ROOT = Path(__file__).resolve().parents[3]

WIDTH, HEIGHT = 30, 20
START, GOAL = [2.5, 10.5], [27.5, 10.5]
WALL_X, WALL_Y, WALL_HEIGHT = 15, 4, 12  # cells x = 15, y = 4..15: the straight path is blocked


def grid(walled: bool = False) -> GridSpec:
    """The free 30 × 20 grid of 1 m cells, with the wall when ``walled``."""
    cells = [0] * (WIDTH * HEIGHT)
    if walled:
        for y in range(WALL_Y, WALL_Y + WALL_HEIGHT):
            cells[y * WIDTH + WALL_X] = 100
    return {"format": "grid", "size": [WIDTH, HEIGHT], "resolution": 1.0, "cells": cells}


def open_grid(seed: int = 7, walled: bool = False) -> PlanRequest:
    """A free 30 × 20 grid (with the wall when ``walled``), start and goal on the row y = 10.5."""
    return {
        "map": grid(walled),
        "start": START,
        "goal": GOAL,
        "params": {"seed": seed, "max_time_ms": 100, "replan_time_ms": 50},
    }


def repeatable(seed: int) -> PlanParams:
    """Parameters whose plan depends on the seed alone: a fixed number of iterations, time to spare."""
    return {"seed": seed, "max_iterations": 400, "max_time_ms": 5000}


def query(seed: int = 7, goal: Optional[List[float]] = None) -> BatchQuery:
    """A batch query from START to ``goal`` (default GOAL), repeatable by its seed."""
    return {"start": START, "goal": GOAL if goal is None else goal, "params": repeatable(seed)}


def alone(map: MapSpec, batch_query: BatchQuery) -> PlanRequest:
    """The ``POST /v1/plan`` body of one batch query (as ``query`` makes them) on ``map``."""
    return {"map": map, "start": batch_query["start"], "goal": batch_query["goal"], "params": batch_query["params"]}


def wall(value: int = 100) -> MapPatchUpdate:
    """The session update that puts the wall in (``value`` 0 takes it away again)."""
    data = [value] * WALL_HEIGHT
    return {"type": "map_patch", "x": WALL_X, "y": WALL_Y, "width": 1, "height": WALL_HEIGHT, "data": data}


def crosses_wall(path: Sequence[Sequence[float]]) -> bool:
    """Whether any segment of ``path`` passes through the wall's cells (sampled every 1 cm)."""
    for (x0, y0), (x1, y1) in zip(path, path[1:]):
        steps = max(1, int(max(abs(x1 - x0), abs(y1 - y0)) / 0.01))
        for i in range(steps + 1):
            x, y = x0 + (x1 - x0) * i / steps, y0 + (y1 - y0) * i / steps
            if WALL_X < x < WALL_X + 1 and WALL_Y < y < WALL_Y + WALL_HEIGHT:
                return True
    return False


def ends(path: List[List[float]]) -> List[List[float]]:
    """The first and last waypoint."""
    return [path[0], path[-1]]
