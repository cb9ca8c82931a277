"""Hybrid A*'s two engines on the same queries: the python reference against the compiled kernel.

Run by hand (not in CI), from a ``make venv`` set-up::

    .venv/bin/python bench/hybrid_astar_engines.py [--queries 40] [--rounds 3] [--max-expansions 20000]

The TurtleBot3 world map shipped in ``gridnav.examples`` (its unknown cells blocked, as loaded), a
0.5 x 0.3 m rectangular footprint centred on the reference point, turning radius 0.5 m, 72 heading
bins, Reeds-Shepp and Dubins motion; seeded random start and goal poses 2 to 10 m apart whose
footprints are free. One :class:`gridnav.Planner` per engine and motion, built (and its kernel
loaded) before timing; each query is planned by both engines in turn (the order alternating),
``rounds`` times, and every kernel result is checked equal to the reference's (status, counts, every
pose, cost). A figure is the median (or 95th percentile) over the queries of a query's median
``time_s`` over its rounds; the ratio is the reference's over the kernel's, per query, then its
median. ``max_expansions`` caps the queries that would search the whole map (both engines stop at the
same expansion). The first plan of a fresh process (``Planner(...).plan(...)`` with numba's cache
warm: importing gridnav and numba, loading the kernel, the footprint tables, the lazy obstacle field
and the search) is timed in a subprocess, several times. The machine's load average is recorded at the
start and the end. Results: ``bench/results/hybrid_astar_engines.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

import gridnav

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from peers import machine  # noqa: E402  (the same machine record as the other benchmarks)

FOOTPRINT = [(-0.25, -0.15), (0.25, -0.15), (0.25, 0.15), (-0.25, 0.15)]
RADIUS = 0.5
BINS = 72

_FRESH = """
import time
began = time.perf_counter()
import gridnav
grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
car = gridnav.Vehicle(footprint={footprint!r}, min_turning_radius={radius}, motion="reeds_shepp")
loaded = time.perf_counter()
result = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=car, heading_bins={bins},
                         backend={backend!r}).plan({start!r}, {goal!r})
done = time.perf_counter()
assert result.backend == {backend!r}
print(done - began, done - loaded, result.setup_s, result.time_s, result.status.value)
"""

# The same first plan, its parts paid one at a time before the Planner (which then pays only its own).
_STAGES = """
import time
import gridnav
grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
car = gridnav.Vehicle(footprint={footprint!r}, min_turning_radius={radius}, motion="reeds_shepp")
t = [time.perf_counter()]
import numba
t.append(time.perf_counter())
from scipy import ndimage
t.append(time.perf_counter())
from gridnav.kinematic.footprint import shared_checker
shared_checker(grid, car, {bins})
t.append(time.perf_counter())
from gridnav._kernels.fields import LazyField
field = LazyField.for_grid(gridnav.Grid(grid.blocked[:2, :2] & False))
field.start((0, 0))
field.value(1, 1)
t.append(time.perf_counter())
planner = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=car, heading_bins={bins})
t.append(time.perf_counter())
result = planner.plan({start!r}, {goal!r})
t.append(time.perf_counter())
print(*[b - a for a, b in zip(t, t[1:])])
"""
STAGES = ("importing numba", "importing scipy.ndimage", "the footprint tables (numba's first load)",
          "loading the lazy obstacle field's kernel (a field on a tiny map)", "Planner: loading the Hybrid A* kernel",
          "the plan (the obstacle field and the search)")


def pose_pairs(grid, vehicle, count, seed):
    checker = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=vehicle, backend="python").space
    rng = np.random.default_rng(seed)
    ox, oy = grid.origin
    width, height = grid.cols * grid.resolution, grid.rows * grid.resolution
    pairs = []
    while len(pairs) < count:
        a = (ox + rng.uniform(0, width), oy + rng.uniform(0, height), rng.uniform(-math.pi, math.pi))
        b = (ox + rng.uniform(0, width), oy + rng.uniform(0, height), rng.uniform(-math.pi, math.pi))
        if 2.0 <= math.dist(a[:2], b[:2]) <= 10.0 and not checker.blocked(a) and not checker.blocked(b):
            pairs.append((a, b))
    return pairs


def percentile(values, q):
    return float(np.percentile(np.asarray(values), q))


def run(args) -> dict:
    meta = machine()
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    meta["map"] = f"turtlebot3_world ({grid.rows}x{grid.cols} cells of {grid.resolution} m)"
    records = []
    for motion in ("reeds_shepp", "dubins"):
        vehicle = gridnav.Vehicle(footprint=FOOTPRINT, min_turning_radius=RADIUS, motion=motion)
        planners = {backend: gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=vehicle, heading_bins=BINS,
                                             max_expansions=args.max_expansions, backend=backend)
                    for backend in ("python", "numba")}
        pairs = pose_pairs(grid, vehicle, args.queries, seed=args.seed)
        for i, (start, goal) in enumerate(pairs):
            times = {"python": [], "numba": []}
            results = {}
            for r in range(args.rounds):
                order = ("python", "numba") if (i + r) % 2 == 0 else ("numba", "python")
                for backend in order:
                    result = planners[backend].plan(start, goal)
                    times[backend].append(result.time_s)
                    results[backend] = result
            a, b = results["python"], results["numba"]
            assert (a.status, a.expanded, a.visited, a.path.tolist()) == (b.status, b.expanded, b.visited,
                                                                          b.path.tolist()), (motion, start, goal)
            assert not a or a.cost == b.cost
            records.append({"motion": motion, "start": start, "goal": goal, "status": a.status.value,
                            "expanded": a.expanded, "visited": a.visited,
                            "python_ms": 1e3 * statistics.median(times["python"]),
                            "numba_ms": 1e3 * statistics.median(times["numba"])})
            print(motion, i, a.status.value, a.expanded, f"{records[-1]['python_ms']:.1f}",
                  f"{records[-1]['numba_ms']:.1f}", flush=True)
    start, goal = pairs[0]
    fresh = []
    for backend in ("numba", "python"):  # one unrecorded run each: numba's cache holds every signature
        code = _FRESH.format(footprint=FOOTPRINT, radius=RADIUS, bins=BINS, start=start, goal=goal, backend=backend)
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    for i in range(2 * args.fresh):  # the two engines in turn
        backend = ("numba", "python")[i % 2]
        code = _FRESH.format(footprint=FOOTPRINT, radius=RADIUS, bins=BINS, start=start, goal=goal, backend=backend)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
        fresh.append({"backend": backend, "total_s": float(out[0]), "planner_and_plan_s": float(out[1]),
                      "setup_s": float(out[2]), "time_s": float(out[3]), "status": out[4]})
    stages = []
    for _ in range(args.fresh):
        code = _STAGES.format(footprint=FOOTPRINT, radius=RADIUS, bins=BINS, start=start, goal=goal)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
        stages.append([float(v) for v in out])
    meta["load_average_end"] = list(os.getloadavg())
    return {"machine": meta, "queries": records, "fresh_process": fresh, "fresh_stages_s": stages,
            "settings": {"queries": args.queries, "rounds": args.rounds, "max_expansions": args.max_expansions,
                         "seed": args.seed, "footprint": FOOTPRINT, "radius": RADIUS, "heading_bins": BINS}}


def markdown(data: dict) -> str:
    meta, settings = data["machine"], data["settings"]
    load = meta["load_average_start"][0], meta["load_average_end"][0]
    out = [f"# Hybrid A*: the python reference against the compiled kernel", "",
           f"{meta['cpu']}, {meta['cpus']} CPUs (load average {load[0]:.1f} at start, {load[1]:.1f} at end), "
           f"Python {meta['python']}, numba {meta['versions']['numba']}, {meta['date']}.", "",
           f"{meta['map']}; footprint 0.5 x 0.3 m, turning radius {settings['radius']} m, "
           f"{settings['heading_bins']} heading bins; {settings['queries']} seeded random free pose pairs 2-10 m apart "
           f"per motion, each planned {settings['rounds']} times by each engine in turn; max_expansions "
           f"{settings['max_expansions']}. `time_s` per query (the search, the cells of the lazy obstacle field it "
           f"settles included), median over its rounds; every kernel result equals the reference's (status, expanded, "
           f"visited, every pose, cost).", "",
           "| motion | queries (found / no path / limit) | expansions (median, max) | reference median ms | "
           "reference p95 ms | kernel median ms | kernel p95 ms | reference / kernel (median of per-query ratios) |",
           "|---|---|---|---|---|---|---|---|"]
    for motion in ("reeds_shepp", "dubins"):
        rows = [r for r in data["queries"] if r["motion"] == motion]
        statuses = [r["status"] for r in rows]
        counts = "/".join(str(statuses.count(s)) for s in ("FOUND", "NO_PATH", "LIMIT_REACHED"))
        expanded = [r["expanded"] for r in rows]
        py, nb = [r["python_ms"] for r in rows], [r["numba_ms"] for r in rows]
        ratio = statistics.median(p / n for p, n in zip(py, nb))
        out.append(f"| {motion} | {len(rows)} ({counts}) | {int(statistics.median(expanded))}, {max(expanded)} | "
                   f"{statistics.median(py):.1f} | {percentile(py, 95):.1f} | {statistics.median(nb):.2f} | "
                   f"{percentile(nb, 95):.2f} | {ratio:.1f}x |")
    busy = [r for r in data["queries"] if r["expanded"] >= 100]
    if busy:
        per = [(r["python_ms"] / r["expanded"], r["numba_ms"] / r["expanded"]) for r in busy]
        out += ["", f"Per expansion, over the {len(busy)} queries of at least 100 expansions (median): reference "
                f"{1e3 * statistics.median(p for p, _ in per):.0f} us, kernel "
                f"{1e3 * statistics.median(n for _, n in per):.0f} us."]
    for backend, name in (("numba", "the kernel"), ("python", "the reference")):
        fresh = [f for f in data["fresh_process"] if f["backend"] == backend]
        if not fresh:
            continue
        total = [f["total_s"] for f in fresh]
        plan = [f["planner_and_plan_s"] for f in fresh]
        out += ["", f"First plan of a fresh process on {name} (`backend={backend!r}`), numba's cache warm "
                f"({len(fresh)} runs, the first query above, Reeds-Shepp): `import gridnav` to the result "
                f"{min(total):.2f}-{max(total):.2f} s (median {statistics.median(total):.2f}); "
                f"`Planner(...).plan(...)` "
                f"alone {min(plan):.2f}-{max(plan):.2f} s (median {statistics.median(plan):.2f}), of which `setup_s` "
                f"{statistics.median(f['setup_s'] for f in fresh):.2f} s and the search (`time_s`, the obstacle field "
                f"included) {statistics.median(f['time_s'] for f in fresh) * 1e3:.1f} ms."]
    stages = data.get("fresh_stages_s")
    if stages:
        parts = [f"{name} {statistics.median(run[i] for run in stages) * 1e3:.0f} ms" for i, name in enumerate(STAGES)]
        out += ["", f"Where the kernel's first plan goes (medians of {len(stages)} fresh processes, each part paid "
                f"before the next): " + "; ".join(parts) + "."]
    return "\n".join(out) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--queries", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--max-expansions", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--fresh", type=int, default=5)
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args()
    data = run(args)
    (args.out / "hybrid_astar_engines.json").write_text(json.dumps(data, indent=1) + "\n")
    (args.out / "hybrid_astar_engines.md").write_text(markdown(data))
    print(markdown(data))


if __name__ == "__main__":
    main()
