"""Plan a fleet's paths in one batch on a map stored once by id, with the rrtformer service.

    python fleet_batch.py http://127.0.0.1:8080
    python fleet_batch.py http://127.0.0.1:8080 --map my_map.yaml --id my_map --query 0 0 2.5 1 --query 1 1 0 3

Uploads a ROS map_server map (YAML + PGM, default the repository's Nav2
``tb3_sandbox``) once with ``put_map``, then plans every robot's query in one
``POST /v1/plan/batch`` that names the map by id and digest (so a map replaced
meanwhile is refused, not planned on). Prints one line per query, in order:
its status and cost, or the problem that refused it alone (the default fleet
has one robot sent into a pillar: ``GOAL_OCCUPIED``; ``--query`` replaces
the fleet). The stored map is removed at the end unless ``--keep``. Exits 1
when a query was refused or found no path (other than the default fleet's
pillar goal), and 2 when the service refused the upload or the batch.
"""

import argparse
import sys
from pathlib import Path
from typing import List

from rrtformer_client import Client, RrtformerError, map_from_pgm_yaml, map_ref
from rrtformer_client.models import BatchQuery

SANDBOX = Path(__file__).resolve().parents[3] / "assets" / "maps" / "nav2" / "tb3_sandbox.yaml"

# Free cells of tb3_sandbox (origin -10, -10; 0.05 m cells), and one goal inside a pillar.
FLEET = {
    "robot-1": ([-0.875, -2.325], [1.725, 1.675]),
    "robot-2": ([-1.975, 0.025], [2.025, 0.025]),
    "robot-3": ([0.525, -1.975], [-0.475, 2.025]),
    "robot-4": ([1.525, -1.475], [-1.175, -1.175]),  # the goal is in a pillar: refused alone
    "robot-5": ([-1.475, 1.525], [1.525, -0.475]),
}
EXPECTED_REFUSED = {"robot-4"}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base_url", help="the service, e.g. http://127.0.0.1:8080")
    parser.add_argument("--map", type=Path, default=SANDBOX, help="map_server YAML (default: tb3_sandbox)")
    parser.add_argument("--id", default="fleet-example", help="the id to store the map under")
    parser.add_argument(
        "--query",
        type=float,
        nargs=4,
        action="append",
        metavar=("SX", "SY", "GX", "GY"),
        help="a robot's start and goal, repeatable (default: a fleet of five on tb3_sandbox)",
    )
    parser.add_argument("--max-time-ms", type=float, default=200)
    parser.add_argument("--keep", action="store_true", help="leave the map stored (plan on it by id later)")
    args = parser.parse_args()

    fleet, expected_refused = FLEET, EXPECTED_REFUSED
    if args.query:
        fleet = {f"robot-{i}": (q[:2], q[2:]) for i, q in enumerate(args.query, 1)}
        expected_refused = set()
    queries: List[BatchQuery] = [
        {"start": start, "goal": goal, "params": {"max_time_ms": args.max_time_ms, "seed": 7}}
        for start, goal in fleet.values()
    ]
    with Client(args.base_url) as client:
        try:
            info = client.put_map(args.id, map_from_pgm_yaml(args.map))
            size = " × ".join(str(n) for n in info["size"])
            print(f"stored {info['id']!r}: {size} cells of {info['resolution']} m, digest {info['digest'][:12]}…")
            results = client.plan_batch(map_ref(info["id"], info["digest"]), queries)
        except RrtformerError as error:
            print(f"refused: {error.code} ({error.status}): {error.detail}", file=sys.stderr)
            return 2
        finally:
            if not args.keep:
                try:
                    client.delete_map(args.id)
                except RrtformerError:
                    pass  # never stored

    unexpected = 0
    for name, result in zip(fleet, results):  # one result per query, in the queries' order
        if isinstance(result, RrtformerError):  # returned in its place, not raised
            print(f"{name}: refused {result.code} ({result.status}): {result.detail}")
            unexpected += name not in expected_refused
        else:
            cost = "-" if result["cost"] is None else f"{result['cost']:.3f} m"
            print(
                f"{name}: {result['status']}, cost {cost}, {len(result['path'])} waypoints, "
                f"{result['stats']['planning_time_ms']:.0f} ms"
            )
            unexpected += result["status"] != "solved"
    planned = sum(not isinstance(result, RrtformerError) for result in results)
    print(f"{len(results)} queries in one batch: {planned} planned, {len(results) - planned} refused")
    return 1 if unexpected else 0


if __name__ == "__main__":
    sys.exit(main())
