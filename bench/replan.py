"""Replanning on a changing map: D* Lite's update + plan against a new Grid and a fresh plan.

Run by hand: ``.venv/bin/python bench/replan.py`` (``make bench-replan``).

* **Drive.** On each map a robot drives from a start to a goal along its
  current path, one cell per step. Every ``--every`` steps ``--cells`` cells
  near the path ahead become blocked (within ``--ahead`` cells along the path,
  up to 2 cells to either side: people, carts, boxes) and the obstacles that
  appeared ``--lifetime`` steps before are gone again. At each such event
  gridnav's ``ReplanningPlanner`` gets the change (``update``) and plans from
  the robot's cell (``plan``); what a user does today is timed against it on
  the same map state: a new ``Grid`` of the map and a fresh ``gridnav.plan``
  (A*, the same options). The two take turns going first. Both costs must be
  equal (to 1e-9, relative) at every event, and the statuses the same; the
  table says how many were equal to the last bit.
* **Large change.** After a first plan, 10 % of the map's cells (and 1 %,
  for information) change state at once, chosen at random; the same
  comparison for that one plan.

Moving AI maps from the shared data (a long scenario of the last buckets per
drive) and the ROS maps (obstacles inflated by a robot radius, start and goal
far apart in the largest free region). Every figure is a sum or median of
wall times measured here, in one run; the load average of the shared machine
is recorded beside them. Results: ``bench/results/replan.json`` and
``replan.md``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import sys
import time
from collections import deque
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

MOVINGAI = ["16room_000", "AR0011SR", "Aftershock", "Berlin_1_256", "den312d", "lak303d", "maze512-1-0",
            "random512-10-0"]
ROS = [("turtlebot3_world/map.yaml", 0.1), ("nav2_depot/depot.yaml", 0.2)]
OPTIONS = dict(heuristic="octile", neighborhood=8, corner_cutting="never")
TOLERANCE = 1e-9


def movingai_problems(data: Path, drives: int):
    import gridnav

    for name in MOVINGAI:
        path = data / "movingai" / f"{name}.map"
        if not path.exists():
            continue
        grid = gridnav.load_map(path)
        scen = gridnav.load_scenarios(data / "movingai" / f"{name}.map.scen")
        # Among the longest (a .scen file is not always in bucket order).
        long = sorted(scen, key=lambda sc: sc.optimal_length)[-max(drives * 10, 10):]
        picks = [long[i] for i in np.linspace(0, len(long) - 1, drives).astype(int)]
        yield name, grid, [(s.start, s.goal) for s in picks]


def ros_problems(data: Path, drives: int, seed: int):
    import gridnav
    from gridnav.robot import free_labels

    rng = np.random.default_rng(seed)
    for rel, radius in ROS:
        path = data / "ros" / rel
        if not path.exists():
            continue
        grid = gridnav.inflate(gridnav.load_map(path), radius)
        labels = free_labels(grid, 8, "never")
        largest = np.bincount(labels[labels > 0]).argmax()
        cells = np.argwhere(labels == largest)
        # Far apart within the region (a map_server map is mostly unknown margin around it).
        extent = int((cells.max(axis=0) - cells.min(axis=0)).max())
        pairs = []
        for _ in range(100_000):
            if len(pairs) == drives:
                break
            a, b = cells[rng.integers(len(cells), size=2)]
            if np.abs(a - b).max() > 0.4 * extent:
                pairs.append((tuple(int(v) for v in a), tuple(int(v) for v in b)))
        yield f"{Path(rel).parent.name} (r={radius} m)", grid, pairs


def _timed(fn):
    began = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - began


def drive(grid, start, goal, rng, every: int, n_cells: int, lifetime: int, ahead: tuple[int, int],
          max_steps: int) -> dict:
    import gridnav

    planner = gridnav.ReplanningPlanner(grid, goal, **OPTIONS)
    first = planner.plan(start)
    if not first:
        return {"events": 0}
    base = grid.blocked
    blocked = base.copy()
    path = first.path
    alive: deque = deque()
    events = 0
    d_total = f_total = 0.0
    d_times, f_times, expansions, exact, worst = [], [], [], 0, 0.0
    changed = 0
    for step in range(1, max_steps + 1):
        if len(path) > 1:
            start = tuple(int(v) for v in path[1])
            path = path[1:]
        if start == goal:
            break
        if step % every:
            continue
        # Obstacles appear near the path ahead; those of `lifetime` steps ago are gone.
        gone = np.zeros((0, 2), dtype=np.int64)
        while alive and alive[0][0] <= step:
            gone = np.concatenate([gone, alive.popleft()[1]])
        if len(path) > ahead[0] + 1:
            idx = rng.integers(ahead[0], min(ahead[1], len(path) - 1), size=n_cells)
            new = path[idx] + rng.integers(-2, 3, size=(n_cells, 2))
            new = new[(new[:, 0] >= 0) & (new[:, 0] < grid.rows) & (new[:, 1] >= 0) & (new[:, 1] < grid.cols)]
            new = new[~blocked[new[:, 0], new[:, 1]]]
            new = new[[tuple(c) not in (start, goal) for c in new.tolist()]]
        else:
            new = np.zeros((0, 2), dtype=np.int64)
        if len(new):
            alive.append((step + lifetime, new))
        blocked[gone[:, 0], gone[:, 1]] = base[gone[:, 0], gone[:, 1]]
        blocked[new[:, 0], new[:, 1]] = True
        changed += len(gone) + len(new)

        def incremental():
            planner.update(gone, base[gone[:, 0], gone[:, 1]])
            planner.update(new, True)
            return planner.plan(start)

        def fresh():
            return gridnav.plan(gridnav.Grid(blocked), start, goal, **OPTIONS)

        if events % 2 == 0:
            res, d_s = _timed(incremental)
            ref, f_s = _timed(fresh)
        else:
            ref, f_s = _timed(fresh)
            res, d_s = _timed(incremental)
        events += 1
        assert res.status == ref.status, (step, res, ref)
        if res:
            rel = abs(res.cost - ref.cost) / ref.cost if ref.cost else abs(res.cost)
            assert rel <= TOLERANCE, (step, res.cost, ref.cost)
            worst = max(worst, rel)
            exact += res.cost == ref.cost
            path = res.path
        else:
            exact += 1  # both without a path: the robot waits for the obstacles to go
        d_total += d_s
        f_total += f_s
        d_times.append(d_s)
        f_times.append(f_s)
        expansions.append(res.expanded)
    return {
        "events": events, "cells_changed": changed, "dstar_lite_s": d_total, "fresh_s": f_total,
        "dstar_lite_median_s": statistics.median(d_times) if d_times else None,
        "fresh_median_s": statistics.median(f_times) if f_times else None,
        "expanded_median": statistics.median(expansions) if expansions else None,
        "costs_equal_bitwise": exact, "max_relative_cost_difference": worst, "restarts": planner.restarts,
        "first_plan_expanded": first.expanded,
    }


def large_change(grid, start, goal, fraction: float, rng) -> dict:
    import gridnav

    planner = gridnav.ReplanningPlanner(grid, goal, **OPTIONS)
    planner.plan(start)
    flip = rng.random(grid.shape) < fraction
    flip[start] = flip[goal] = False
    cells = np.argwhere(flip)
    values = ~grid.blocked[flip]
    blocked = grid.blocked.copy()
    blocked[flip] = values

    def incremental():
        planner.update(cells, values)
        return planner.plan(start)

    ref, f_s = _timed(lambda: gridnav.plan(gridnav.Grid(blocked), start, goal, **OPTIONS))
    res, d_s = _timed(incremental)
    assert res.status == ref.status and (not res or abs(res.cost - ref.cost) <= TOLERANCE * ref.cost)
    return {"cells_changed": int(len(cells)), "dstar_lite_s": d_s, "fresh_s": f_s, "ratio": d_s / f_s,
            "restarts": planner.restarts}


def warm_up() -> None:
    import gridnav

    grid = gridnav.Grid(np.zeros((8, 8), dtype=bool))
    planner = gridnav.ReplanningPlanner(grid, (7, 7), **OPTIONS)
    planner.plan((0, 0))
    planner.update([(3, 3)], True)
    planner.update_costs([(4, 4)], 2.0)
    planner.plan((1, 1))
    gridnav.plan(grid, (0, 0), (7, 7), **OPTIONS)


def markdown(meta: dict, records: list[dict]) -> str:
    out = [
        f"Replanning: a robot drive with cells changing near the path every {meta['every']} steps "
        f"({meta['cells']} new obstacles within {meta['ahead'][0]}-{meta['ahead'][1]} cells ahead, each gone after "
        f"{meta['lifetime']} steps), and one large change. D* Lite = `ReplanningPlanner.update` + `plan`; fresh = "
        f"a new `Grid` + `gridnav.plan` (A*). {meta['cpu']}, {meta['cpus']} CPUs, load average "
        f"{meta['load_average_start'][0]:.1f} at start, {meta['load_average_end'][0]:.1f} at end (shared machine), "
        f"Python {meta['python']}, numba {meta['versions'].get('numba')}, {meta['date']}.",
        "",
        "| map | drives | events | cells changed | D* Lite total (ms) | fresh total (ms) | fresh / D* Lite | "
        "median per event: D* Lite / fresh (ms) | median expansions | costs equal (bitwise) | "
        "10 % change: D* Lite / fresh | 1 % change: D* Lite / fresh |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for rec in records:
        d = rec["drive"]
        big = rec["large"]
        cells = [
            f"{rec['map']} {rec['shape'][0]}x{rec['shape'][1]}", str(d["drives"]), str(d["events"]),
            str(d["cells_changed"]), f"{d['dstar_lite_s'] * 1e3:.1f}", f"{d['fresh_s'] * 1e3:.1f}",
            f"**{d['ratio']:.1f}x**",
            f"{d['dstar_lite_median_s'] * 1e3:.3f} / {d['fresh_median_s'] * 1e3:.3f}", f"{d['expanded_median']:g}",
            f"{d['costs_equal_bitwise']}/{d['events']}",
            f"{big['0.1']['ratio']:.2f}x", f"{big['0.01']['ratio']:.2f}x",
        ]
        out.append("| " + " | ".join(cells) + " |")
    totals = meta["totals"]
    out += [
        "",
        f"All drives: D* Lite {totals['dstar_lite_s'] * 1e3:.1f} ms, fresh {totals['fresh_s'] * 1e3:.1f} ms: "
        f"**{totals['ratio']:.1f}x** less time (target 10x), every cost equal to the fresh plan's within "
        f"{TOLERANCE:g} (relative; largest difference {totals['max_relative_cost_difference']:.1e}). "
        f"Large change of 10 % of the cells: D* Lite / fresh, median over the maps' scenarios "
        f"{totals['large_0.1_median_ratio']:.2f}x, worst map {totals['large_0.1_worst_ratio']:.2f}x "
        f"(target: at most 1.5x). The 10 % and 1 % columns are the ratio of the summed times of "
        f"{meta['large_per_map']} scenarios per map.",
    ]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")))
    parser.add_argument("--drives", type=int, default=3, help="drives per map")
    parser.add_argument("--every", type=int, default=3, help="steps between changes")
    parser.add_argument("--cells", type=int, default=4, help="new obstacles per change")
    parser.add_argument("--lifetime", type=int, default=12, help="steps an obstacle stays")
    parser.add_argument("--ahead", type=int, nargs=2, default=[3, 25], help="where along the path they appear")
    parser.add_argument("--max-steps", type=int, default=600)
    parser.add_argument("--large", type=int, default=3, help="scenarios per map for the large change")
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    if not (args.data / "movingai").is_dir():
        print(f"error: {args.data}/movingai not found; pass --data or set GRIDNAV_DATA", file=sys.stderr)
        return 2
    from peers import machine

    meta = machine()
    meta.update(every=args.every, cells=args.cells, lifetime=args.lifetime, ahead=list(args.ahead),
                drives=args.drives, large_per_map=args.large, seed=args.seed)
    warm_up()
    rng = np.random.default_rng(args.seed)
    records = []
    # One map at a time (a map's figures are printed as soon as it is done).
    problems = itertools.chain(movingai_problems(args.data, args.drives), ros_problems(args.data, args.drives, args.seed))
    for name, grid, pairs in problems:
        drives = [drive(grid, s, g, rng, args.every, args.cells, args.lifetime, tuple(args.ahead), args.max_steps)
                  for s, g in pairs]
        drives = [d for d in drives if d["events"]]
        if not drives:
            print(f"{name}: no drive had a change on its way; left out", flush=True)
            continue
        summary = {
            "drives": len(drives), "events": sum(d["events"] for d in drives),
            "cells_changed": sum(d["cells_changed"] for d in drives),
            "dstar_lite_s": sum(d["dstar_lite_s"] for d in drives), "fresh_s": sum(d["fresh_s"] for d in drives),
            "dstar_lite_median_s": statistics.median(d["dstar_lite_median_s"] for d in drives),
            "fresh_median_s": statistics.median(d["fresh_median_s"] for d in drives),
            "expanded_median": statistics.median(d["expanded_median"] for d in drives),
            "costs_equal_bitwise": sum(d["costs_equal_bitwise"] for d in drives),
            "max_relative_cost_difference": max(d["max_relative_cost_difference"] for d in drives),
        }
        summary["ratio"] = summary["fresh_s"] / summary["dstar_lite_s"]
        large = {}
        for fraction in (0.1, 0.01):
            runs = [large_change(grid, s, g, fraction, rng) for s, g in pairs[:args.large]]
            large[str(fraction)] = {
                "runs": runs, "ratio": sum(r["dstar_lite_s"] for r in runs) / sum(r["fresh_s"] for r in runs),
                "median_ratio": statistics.median(r["ratio"] for r in runs),
            }
        rec = {"map": name, "shape": list(grid.shape), "drive": summary, "drives": drives, "large": large}
        records.append(rec)
        print(f"{name}: drive {summary['ratio']:.1f}x over {summary['events']} events; "
              f"10 % change {large['0.1']['ratio']:.2f}x, 1 % {large['0.01']['ratio']:.2f}x", flush=True)
    d_all = sum(r["drive"]["dstar_lite_s"] for r in records)
    f_all = sum(r["drive"]["fresh_s"] for r in records)
    big = [r["large"]["0.1"]["ratio"] for r in records]
    meta["totals"] = {
        "dstar_lite_s": d_all, "fresh_s": f_all, "ratio": f_all / d_all,
        "max_relative_cost_difference": max(r["drive"]["max_relative_cost_difference"] for r in records),
        "large_0.1_median_ratio": statistics.median(
            run["ratio"] for r in records for run in r["large"]["0.1"]["runs"]),
        "large_0.1_worst_ratio": max(big),
    }
    meta["load_average_end"] = list(os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    from gridnav.io.atomic import atomic_write_text

    atomic_write_text(args.out / "replan.json", json.dumps({"machine": meta, "maps": records}, indent=1) + "\n")
    text = markdown(meta, records)
    atomic_write_text(args.out / "replan.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
