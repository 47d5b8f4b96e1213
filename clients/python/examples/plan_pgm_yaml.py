"""Plan on a ROS map_server map (YAML + PGM) with the rrtformer service.

    python plan_pgm_yaml.py http://127.0.0.1:8080
    python plan_pgm_yaml.py http://127.0.0.1:8080 --map my_map.yaml --start 0 0 --goal 2.5 1

The default map is the repository's Nav2 ``tb3_sandbox`` (assets/maps/nav2/).
Prints the outcome, the cost and the waypoints; exits 1 when no path was found
and 2 when the service refused the request (its problem's code is printed).
"""

import argparse
import sys
from pathlib import Path

from rrtformer_client import Client, RrtformerError, map_from_pgm_yaml

SANDBOX = Path(__file__).resolve().parents[3] / "assets" / "maps" / "nav2" / "tb3_sandbox.yaml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base_url", help="the service, e.g. http://127.0.0.1:8080")
    parser.add_argument("--map", type=Path, default=SANDBOX, help="map_server YAML (default: tb3_sandbox)")
    parser.add_argument("--start", type=float, nargs=2, default=[-0.875, -2.325], metavar=("X", "Y"))
    parser.add_argument("--goal", type=float, nargs=2, default=[1.725, 1.675], metavar=("X", "Y"))
    parser.add_argument("--planner", default="rrt_star", help="see GET /v1/planners")
    parser.add_argument("--max-time-ms", type=float, default=200)
    args = parser.parse_args()

    with Client(args.base_url) as client:
        try:
            plan = client.plan(
                {
                    "map": map_from_pgm_yaml(args.map),
                    "start": args.start,
                    "goal": args.goal,
                    "planner": args.planner,
                    "params": {"max_time_ms": args.max_time_ms, "seed": 7},
                }
            )
        except RrtformerError as error:
            print(f"refused: {error.code} ({error.status}): {error.detail}", file=sys.stderr)
            return 2
    stats = plan["stats"]
    cost = "-" if plan["cost"] is None else f"{plan['cost']:.3f} m"
    print(f"{plan['status']} by {plan['planner']} (seed {plan['seed']}): cost {cost}, {len(plan['path'])} waypoints, "
          f"{stats['iterations']} iterations in {stats['planning_time_ms']:.1f} ms ({stats['stop_reason']})")
    for x, y in plan["path"]:
        print(f"  {x:8.3f} {y:8.3f}")
    return 0 if plan["status"] == "solved" else 1


if __name__ == "__main__":
    sys.exit(main())
