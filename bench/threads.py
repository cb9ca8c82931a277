"""Queries in parallel on one Planner: ``plan_many`` with 2 threads against 1, on the same queries.

Run by hand: ``.venv/bin/python bench/threads.py`` (``make bench-threads``).

For each query set, ``Planner.plan_many(pairs, threads=1)`` and
``plan_many(pairs, threads=2)`` take turns, ``--rounds`` times (the order
alternating, so a busy spell of a shared machine hits both alike); a figure is
the median wall time of a whole batch, the speed-up the ratio of the medians.
The answers of both are compared (same status, path, cost, counts), so the
benchmark doubles as a correctness check. Query sets:

* the 512x512 Moving AI maps of the shared data: A* (octile, 8, never) on the
  scenarios of the upper half of the buckets (searches of a few ms);
* the 300x300 random map of the thread-safety test (30 % obstacles): 400
  random queries, A* and BFS (searches of 0.1-1 ms, where the part of a query
  that holds the GIL weighs more).

Results go to ``bench/results/threads.json`` and ``threads.md`` with the load
average before and after: the speed-up of two threads needs two idle cores.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def same(a, b) -> bool:
    return (a.status is b.status and a.path.tolist() == b.path.tolist() and a.expanded == b.expanded
            and a.visited == b.visited and (a.cost == b.cost or (np.isnan(a.cost) and np.isnan(b.cost))))


def query_sets(data: Path, per_map: int):
    import gridnav

    sets = []
    for scen in sorted((data / "movingai").glob("*.scen")):
        scenarios = gridnav.load_scenarios(scen)
        if (scenarios[0].width, scenarios[0].height) != (512, 512):
            continue
        grid = gridnav.load_map(scen.parent / Path(scenarios[0].map_name).name)
        upper = scenarios[len(scenarios) // 2:]
        picks = [upper[i] for i in np.linspace(0, len(upper) - 1, per_map).astype(int)]
        sets.append((f"{scen.stem.replace('.map', '')} astar", gridnav.Planner(grid), [(s.start, s.goal) for s in picks]))
    rng = np.random.default_rng(3)
    blocked = rng.random((300, 300)) < 0.3
    free = np.argwhere(~blocked)
    pairs = [(tuple(map(int, free[i])), tuple(map(int, free[j]))) for i, j in rng.integers(0, len(free), (400, 2))]
    grid = gridnav.Grid(blocked)
    sets.append(("random 300x300 astar", gridnav.Planner(grid), pairs))
    sets.append(("random 300x300 bfs", gridnav.Planner(grid, algorithm="bfs"), pairs))
    return sets


def measure(planner, pairs, rounds: int) -> dict:
    reference = planner.plan_many(pairs, threads=1)  # warm-up (compiles) and the answers to match
    times = {1: [], 2: []}
    for r in range(rounds):
        for threads in ((1, 2) if r % 2 == 0 else (2, 1)):
            began = time.perf_counter()
            results = planner.plan_many(pairs, threads=threads)
            times[threads].append(time.perf_counter() - began)
            mismatches = sum(not same(a, b) for a, b in zip(results, reference))
            if mismatches:
                raise SystemExit(f"{mismatches} answers of {threads} threads differ from 1 thread")
    one, two = statistics.median(times[1]), statistics.median(times[2])
    expanded = sum(r.expanded for r in reference)
    return {"queries": len(pairs), "expanded": expanded, "one_thread_s": one, "two_threads_s": two,
            "speedup": one / two, "ms_per_query_one_thread": 1e3 * one / len(pairs)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")))
    parser.add_argument("--per-map", type=int, default=60, help="queries per 512x512 map")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args()

    import gridnav

    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load_before = os.getloadavg()
    rows = []
    for name, planner, pairs in query_sets(args.data, args.per_map):
        row = {"set": name, **measure(planner, pairs, args.rounds)}
        rows.append(row)
        print(f"{name:<28} {row['queries']:>4} queries  1 thread {row['one_thread_s']:.3f} s  "
              f"2 threads {row['two_threads_s']:.3f} s  speed-up {row['speedup']:.2f}x", flush=True)
    load_after = os.getloadavg()
    speedups = [r["speedup"] for r in rows]
    record = {
        "benchmark": "gridnav.threads/1", "rows": rows, "median_speedup": statistics.median(speedups),
        "machine": {"cpus": cpus, "processor": platform.processor() or platform.machine(),
                    "python": platform.python_version(), "numpy": np.__version__,
                    "numba": __import__("numba").__version__, "gridnav": gridnav.__version__},
        "load_average_before": load_before, "load_average_after": load_after, "rounds": args.rounds,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "threads.json").write_text(json.dumps(record, indent=1) + "\n")
    lines = ["# Two threads against one on one Planner (`bench/threads.py`)", "",
             f"Machine: {cpus} CPUs, Python {record['machine']['python']}, numba {record['machine']['numba']}; "
             f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after (1-minute). Median batch time "
             f"of {args.rounds} rounds each.", "",
             "| queries | count | 1 thread (s) | 2 threads (s) | speed-up | ms/query |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['set']} | {r['queries']} | {r['one_thread_s']:.3f} | {r['two_threads_s']:.3f} | "
              f"{r['speedup']:.2f}x | {r['ms_per_query_one_thread']:.3f} |" for r in rows]
    lines += ["", f"Median speed-up: {record['median_speedup']:.2f}x."]
    (args.out / "threads.md").write_text("\n".join(lines) + "\n")
    print(f"median speed-up {record['median_speedup']:.2f}x; load average {load_before[0]:.2f} -> {load_after[0]:.2f}")


if __name__ == "__main__":
    main()
