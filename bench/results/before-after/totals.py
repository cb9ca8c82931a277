"""Best of 5 totals over every 20th Moving AI scenario of one map: python totals.py MAP NEIGHBOURS.

Run with each commit's installed gridnav, one after the other, to compare engines on whole query
sets. The data folder is $GRIDNAV_DATA, else ../shared/data beside the checkout.
"""

import os
import sys
import time
from pathlib import Path

import gridnav
from gridnav import Planner

data = Path(os.environ.get("GRIDNAV_DATA", Path(__file__).resolve().parents[3].parent / "shared" / "data")) / "movingai"
name, nb = sys.argv[1], int(sys.argv[2])
grid = gridnav.load_map(data / f"{name}.map")
scenarios = gridnav.load_scenarios(data / f"{name}.map.scen")[::20]
planner = Planner(grid, neighborhood=nb, heuristic="manhattan" if nb == 4 else "octile")
for s in scenarios[:5]:
    planner.plan(s.start, s.goal)  # warm-up
best = float("inf")
for _ in range(5):
    began = time.perf_counter()
    for s in scenarios:
        planner.plan(s.start, s.goal)
    best = min(best, time.perf_counter() - began)
print(f"{name} {nb}: {len(scenarios)} queries, best total {best * 1e3:.1f} ms")
