"""A planner's first query against its later ones, each process fresh: ``time_s``, page faults, build time.

``.venv/bin/python bench/first_query.py [--processes N] [--queries N]`` (defaults 7 and 5; the
shared data where ``GRIDNAV_DATA`` or ``../shared/data`` has it). For every case a new interpreter
builds one ``Planner`` (numba) and plans the same query ``--queries`` times, reading the minor page
faults (``getrusage``) around each ``plan``; the figures are medians over the processes. It prints
them with the load average before and after: other jobs on a shared machine change every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

CASES = [  # map (example:NAME, or data:PATH below the shared data), start, goal (None: the scenario file's last)
    ("example:turtlebot3_world/map.yaml", (193, 160), (173, 230)),
    ("example:arena.map", (3, 3), (40, 45)),
    ("data:ros/nav2_depot/depot.yaml", (152, 193), (160, 400)),
    ("data:movingai/den312d.map", None, None),
]


def child(spec: str, start, goal, queries: int) -> None:
    import gridnav
    from gridnav import Planner, load_map

    if spec.startswith("example:"):
        path = str(gridnav.examples.path(spec[len("example:"):]))
    else:
        path = os.path.join(os.environ.get("GRIDNAV_DATA", "../shared/data"), spec[len("data:"):])
    grid = load_map(path)
    if start is None:
        scenario = gridnav.load_scenarios(path + ".scen")[-1]
        start, goal = scenario.start, scenario.goal

    def faults() -> int:
        return resource.getrusage(resource.RUSAGE_SELF).ru_minflt

    began = time.perf_counter()
    planner = Planner(grid, backend="numba")
    build_s = time.perf_counter() - began
    times, counts = [], []
    for _ in range(queries):
        before = faults()
        result = planner.plan(tuple(start), tuple(goal))
        counts.append(faults() - before)
        times.append(result.time_s)
    print(json.dumps({"build_s": build_s, "setup_s": planner.setup_s, "time_s": times, "faults": counts,
                      "expanded": result.expanded, "status": result.status.value}))


def _cell(text: str):
    return None if text == "-" else tuple(int(part) for part in text.split(","))


def _text(cell) -> str:
    return "-" if cell is None else f"{cell[0]},{cell[1]}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=7)
    parser.add_argument("--queries", type=int, default=5)
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        spec, start, goal = args.child
        return child(spec, _cell(start), _cell(goal), args.queries)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for spec, start, goal in CASES:
        runs = []
        for _ in range(args.processes):
            out = subprocess.run([sys.executable, __file__, "--queries", str(args.queries), "--child", spec,
                                  _text(start), _text(goal)], capture_output=True, text=True, check=True).stdout
            runs.append(json.loads(out))
        first = statistics.median(r["time_s"][0] for r in runs) * 1e3
        later = statistics.median(t for r in runs for t in r["time_s"][1:]) * 1e3
        print(f"{spec}: {runs[0]['status']}, {runs[0]['expanded']} expanded; first query {first:.4f} ms, later "
              f"{later:.4f} ms ({first / later:.1f}x); page faults in the first query "
              f"{statistics.median(r['faults'][0] for r in runs):g}, in later ones at most "
              f"{max(f for r in runs for f in r['faults'][1:])}; building the planner "
              f"{statistics.median(r['build_s'] - r['setup_s'] for r in runs) * 1e3:.2f} ms besides setup_s")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
