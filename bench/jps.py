"""Jump point search (jps, jps_plus) against gridnav's A* and PathFinding.js, on the queries of peers.py.

Run by hand (not in CI), from a ``make venv`` set-up::

    .venv/bin/python bench/jps.py                  # also PathFinding.js if node and bench/js are set up
    (cd bench/js && npm install)                   # once: PathFinding.js into bench/js/node_modules

The maps and queries are those of ``bench/peers.py`` (every Moving AI map of the
shared data with N scenarios spread over its buckets, the generated 20 % random
maps and the generated maze), planned under the Moving AI rules: 8 neighbours,
no corner cutting, octile heuristic. gridnav's ``astar``, ``jps`` and
``jps_plus`` answer every query through the public ``Planner.plan``, taking
turns query by query (the order rotates); a query under 2 ms is timed
``--repeats`` times back to back and the fastest run counts. Every JPS length
must equal A*'s (both are optimal) and every path is checked move by move.
Each planner is built, and JPS+'s table (and JPS's bit boards) computed, before
timing; those build times are recorded per map.

PathFinding.js (its ``JumpPointFinder`` with
``DiagonalMovement.OnlyWhenNoObstacles`` and the octile heuristic) answers the
same queries in one ``node`` process (``bench/js/pathfinding_bench.js``): its
search time excludes the ``grid.clone()`` each query needs (reported apart);
its paths get the same checks.

Targets printed at the end, each said met or missed: ``jps`` at least 10x
faster than ``astar`` (median of the per-map ratios over the game maps;
moonshot 30x), at least 20x fewer expansions, never slower on any map;
``jps_plus`` at least 1.5x faster than ``jps`` (median over all maps); JPS+'s
table under 1 s per 512x512 map. Results: ``bench/results/jps.json`` and
``jps.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from gridnav import Grid, Planner
from peers import (REPEAT_BELOW_S, SEMANTICS, Peer, check_peer_path, generated_maps, machine, maze_maps,
                   movingai_maps)

HERE = Path(__file__).resolve().parent
GAME_MAPS = ("Aftershock", "AR0011SR", "den312d", "ht_chantry", "lak303d", "16room_000")
CONTENDERS = ("astar", "jps", "jps_plus")
OPTIONS = dict(SEMANTICS["8-never"])  # 8 neighbours, octile, no corner cutting


class PathFindingJS(Peer):
    """For :func:`peers.check_peer_path`: PathFinding.js plans with 8 neighbours, no corner cutting."""

    name, package, semantics = "PathFinding.js JumpPointFinder", "pathfinding (npm)", "8-never"


def warm_up() -> None:
    """Compile (or load) every kernel here, so no build or query below pays for it."""
    grid = Grid(np.zeros((8, 8), dtype=bool))
    for algorithm in CONTENDERS:
        Planner(grid, algorithm=algorithm, **OPTIONS).plan((0, 0), (7, 7))


def time_query(planner: Planner, start, goal, repeats: int):
    best, result = math.inf, None
    for _ in range(repeats):
        began = time.perf_counter()
        result = planner.plan(start, goal)
        best = min(best, time.perf_counter() - began)
        if best > REPEAT_BELOW_S:
            break
    return best, result


def run_gridnav(maps, repeats: int) -> list[dict]:
    records = []
    for name, grid, queries in maps:
        planners, build = {}, {}
        for algorithm in CONTENDERS:
            began = time.perf_counter()
            planners[algorithm] = Planner(grid, algorithm=algorithm, **OPTIONS)
            build[algorithm] = time.perf_counter() - began
        for planner in planners.values():
            planner.plan(*queries[0])  # the first query fills caches
        times = {a: [] for a in CONTENDERS}
        expanded = {a: [] for a in CONTENDERS}
        lengths = []
        for qi, (start, goal) in enumerate(queries):
            order = CONTENDERS[qi % 3:] + CONTENDERS[:qi % 3]
            results = {}
            for algorithm in order:
                t, results[algorithm] = time_query(planners[algorithm], start, goal, repeats)
                times[algorithm].append(t)
                expanded[algorithm].append(results[algorithm].expanded)
            astar = results["astar"]
            for algorithm in ("jps", "jps_plus"):
                r = results[algorithm]
                if r.found != astar.found or (r.found and abs(r.length - astar.length) > 1e-9 * max(1.0, astar.length)):
                    raise AssertionError(f"{name}: {algorithm} length {r.length} != A*'s {astar.length} for {start}->{goal}")
                if r.found:
                    check_peer_path(PathFindingJS(), grid, r.path, astar, start, goal)  # legal moves, never cuts corners
            lengths.append(astar.length if astar.found else None)
        impl = {a: planners[a]._impl for a in CONTENDERS}
        padded = (grid.rows + 2) * (grid.cols + 2)
        record = {
            "map": name, "shape": list(grid.shape), "queries": [[list(s), list(g)] for s, g in queries],
            "optimal_lengths": lengths,
            "jps_plus_preprocessing_s": impl["jps_plus"].preprocessing_s,
            "jps_plus_bytes_per_cell": impl["jps_plus"].preprocessed_bytes / padded,
            "jps_bit_boards_s": impl["jps"].preprocessing_s,
            "jps_bit_boards_bytes_per_cell": impl["jps"].preprocessed_bytes / padded,
            "planner_build_s": build,
            "contenders": {},
        }
        for algorithm in CONTENDERS:
            record["contenders"][algorithm] = {
                "times_s": times[algorithm], "expanded": expanded[algorithm],
                "median_s": statistics.median(times[algorithm]),
                "median_expanded": statistics.median(expanded[algorithm]),
            }
        c = record["contenders"]
        record["astar_over_jps_time"] = c["astar"]["median_s"] / c["jps"]["median_s"]
        record["astar_over_jps_expanded"] = c["astar"]["median_expanded"] / c["jps"]["median_expanded"]
        record["jps_over_jps_plus_time"] = c["jps"]["median_s"] / c["jps_plus"]["median_s"]
        records.append(record)
        print(f"{name} {grid.rows}x{grid.cols}: astar {c['astar']['median_s'] * 1e3:.3f} ms, "
              f"jps {c['jps']['median_s'] * 1e3:.3f} ms ({record['astar_over_jps_time']:.1f}x, "
              f"{record['astar_over_jps_expanded']:.1f}x fewer expansions), jps_plus {c['jps_plus']['median_s'] * 1e3:.3f} ms "
              f"({record['jps_over_jps_plus_time']:.2f}x jps; table {record['jps_plus_preprocessing_s'] * 1e3:.1f} ms)",
              flush=True)
    return records


def run_pathfinding_js(maps, records: list[dict], repeats: int) -> dict | str:
    """PathFinding.js on the same queries; its record, or why it did not run."""
    node = shutil.which("node")
    script = HERE / "js" / "pathfinding_bench.js"
    if node is None:
        return "node is not on PATH"
    if not (HERE / "js" / "node_modules" / "pathfinding").is_dir():
        return "PathFinding.js is not installed: run (cd bench/js && npm install)"
    payload = {"repeats": repeats, "repeat_below_ms": REPEAT_BELOW_S * 1e3, "maps": []}
    for (name, grid, queries) in maps:
        payload["maps"].append({"name": name, "rows": ["".join("#" if b else "." for b in row) for row in grid.blocked],
                                "queries": [[*s, *g] for s, g in queries]})
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "queries.json"
        path.write_text(json.dumps(payload))
        proc = subprocess.run([node, str(script), str(path)], capture_output=True, text=True, check=True)
    out = json.loads(proc.stdout)
    peer = PathFindingJS()
    by_map = {r["map"]: r for r in records}
    for (name, grid, queries), theirs in zip(maps, out["maps"]):
        ours = by_map[name]
        for (start, goal), q, length in zip(queries, theirs["queries"], ours["optimal_lengths"]):
            ours_answer = SimpleNamespace(found=length is not None, length=length)  # what check_peer_path reads
            check_peer_path(peer, grid, q["path"] or None, ours_answer, start, goal)
            q.pop("path")
        theirs["median_s"] = statistics.median(q["ms"] for q in theirs["queries"]) / 1e3
        theirs["median_expanded"] = statistics.median(q["expanded"] for q in theirs["queries"])
        theirs["over_jps_time"] = theirs["median_s"] / ours["contenders"]["jps"]["median_s"]
        theirs["over_astar_time"] = theirs["median_s"] / ours["contenders"]["astar"]["median_s"]
        theirs["astar_over_expanded"] = ours["contenders"]["astar"]["median_expanded"] / theirs["median_expanded"]
    return out


def targets(records: list[dict]) -> dict:
    games = [r for r in records if r["map"] in GAME_MAPS]
    per_query = [a / j for r in games for a, j in zip(r["contenders"]["astar"]["times_s"], r["contenders"]["jps"]["times_s"])]
    slowest = min(records, key=lambda r: r["astar_over_jps_time"])
    big = [r for r in records if r["shape"] == [512, 512]]
    return {
        "game_maps": [r["map"] for r in games],
        "jps_speedup_median_over_game_maps": statistics.median(r["astar_over_jps_time"] for r in games),
        "jps_speedup_median_over_game_map_queries": statistics.median(per_query),
        "jps_fewer_expansions_median_over_game_maps": statistics.median(r["astar_over_jps_expanded"] for r in games),
        "jps_fewer_expansions_min_over_game_maps": min(r["astar_over_jps_expanded"] for r in games),
        "jps_speedup_min_over_all_maps": slowest["astar_over_jps_time"], "jps_slowest_map": slowest["map"],
        "jps_plus_over_jps_median_over_all_maps": statistics.median(r["jps_over_jps_plus_time"] for r in records),
        "jps_plus_over_jps_median_over_game_maps": statistics.median(r["jps_over_jps_plus_time"] for r in games),
        "jps_plus_preprocessing_max_s_512x512": max(r["jps_plus_preprocessing_s"] for r in big) if big else None,
    }


def verdicts(goals: dict) -> dict:
    """Each target of the issue, met (True) or missed (False), from :func:`targets`."""
    g = goals
    table = g["jps_plus_preprocessing_max_s_512x512"]
    return {
        "jps_10x_faster": g["jps_speedup_median_over_game_maps"] >= 10.0,
        "jps_30x_faster": g["jps_speedup_median_over_game_maps"] >= 30.0,
        "jps_20x_fewer_expansions": g["jps_fewer_expansions_median_over_game_maps"] >= 20.0,
        "jps_never_slower": g["jps_speedup_min_over_all_maps"] >= 1.0,
        "jps_plus_1_5x_faster": g["jps_plus_over_jps_median_over_all_maps"] >= 1.5,
        "jps_plus_table_under_1s": table is not None and table < 1.0,
    }


def verdict(goals: dict, name: str) -> str:
    return "met" if goals["met"][name] else "missed"


def markdown(meta: dict, records: list[dict], js, goals: dict) -> str:
    has_js = isinstance(js, dict)
    js_maps = {m["map"]: m for m in js["maps"]} if has_js else {}
    out = [
        "Median time per query (ms) and expansions, 8 neighbours, no corner cutting, octile; "
        f"{meta['cpu']}, {meta['cpus']} CPUs (load average {meta['load_average_start'][0]:.1f} at start, "
        f"{meta['load_average_end'][0]:.1f} at end), Python {meta['python']}, {meta['date']}. "
        f"Queries under {REPEAT_BELOW_S * 1e3:g} ms: fastest of {meta['repeats']} back-to-back runs. "
        "Ratios: A* time / jps time, A* expansions / jps expansions, jps time / jps_plus time"
        + ("; PathFinding.js: its JPS time (search only, `grid.clone()` apart) / gridnav jps's." if has_js else "."),
        "",
        "| map | A* ms (expanded) | jps ms (expanded) | jps_plus ms | A*/jps time | A*/jps expanded | jps/jps_plus "
        "| JPS+ table ms | " + ("PathFinding.js JPS ms (expanded) | PF.js/jps | PF.js/A* |" if has_js else ""),
        "|---|---|---|---|---|---|---|---|" + ("---|---|---|" if has_js else ""),
    ]
    for r in records:
        c = r["contenders"]
        cells = [
            f"{c['astar']['median_s'] * 1e3:.3f} ({c['astar']['median_expanded']:.0f})",
            f"{c['jps']['median_s'] * 1e3:.3f} ({c['jps']['median_expanded']:.0f})",
            f"{c['jps_plus']['median_s'] * 1e3:.3f}",
            f"{r['astar_over_jps_time']:.1f}x", f"{r['astar_over_jps_expanded']:.1f}x", f"{r['jps_over_jps_plus_time']:.2f}x",
            f"{r['jps_plus_preprocessing_s'] * 1e3:.1f}",
        ]
        if has_js:
            m = js_maps[r["map"]]
            cells += [f"{m['median_s'] * 1e3:.3f} ({m['median_expanded']:.0f})", f"{m['over_jps_time']:.1f}x",
                      f"{m['over_astar_time']:.2f}x"]
        out.append(f"| {r['map']} {r['shape'][0]}x{r['shape'][1]} | " + " | ".join(cells) + " |")
    g = goals
    out += [
        "",
        f"- jps vs A*, median of the per-map time ratios over the game maps ({', '.join(g['game_maps'])}): "
        f"**{g['jps_speedup_median_over_game_maps']:.1f}x**, target 10x: **{verdict(g, 'jps_10x_faster')}** "
        f"(moonshot 30x: {verdict(g, 'jps_30x_faster')}; median over their queries one by one: "
        f"{g['jps_speedup_median_over_game_map_queries']:.1f}x)",
        f"- expansions, A* / jps, median over the game maps: **{g['jps_fewer_expansions_median_over_game_maps']:.1f}x** "
        f"(lowest {g['jps_fewer_expansions_min_over_game_maps']:.1f}x), target 20x: "
        f"**{verdict(g, 'jps_20x_fewer_expansions')}**",
        f"- slowest map for jps against A*: {g['jps_slowest_map']}, **{g['jps_speedup_min_over_all_maps']:.2f}x**, "
        f"target never below 1x: **{verdict(g, 'jps_never_slower')}**",
        f"- jps_plus vs jps, median over all maps: **{g['jps_plus_over_jps_median_over_all_maps']:.2f}x** "
        f"(game maps {g['jps_plus_over_jps_median_over_game_maps']:.2f}x), target 1.5x: "
        f"**{verdict(g, 'jps_plus_1_5x_faster')}**",
        f"- JPS+ table, slowest 512x512 map: **{g['jps_plus_preprocessing_max_s_512x512'] * 1e3:.0f} ms**, "
        f"target under 1 s: **{verdict(g, 'jps_plus_table_under_1s')}**; "
        f"{records[0]['jps_plus_bytes_per_cell']:.0f} bytes per padded cell; JPS's bit boards "
        f"{max(r['jps_bit_boards_s'] for r in records) * 1e3:.1f} ms at most, "
        f"{statistics.median(r['jps_bit_boards_bytes_per_cell'] for r in records):.2f} bytes per cell",
    ]
    if has_js:
        ratios = [m["over_jps_time"] for m in js["maps"]]
        out.append(f"- PathFinding.js {js['pathfinding']} (node {js['node']}) JPS / gridnav jps: "
                   f"{min(ratios):.1f}x-{max(ratios):.1f}x (median {statistics.median(ratios):.1f}x); its "
                   f"`grid.clone()`, needed before each query, adds {min(m['clone_ms'] for m in js['maps']):.2f}-"
                   f"{max(m['clone_ms'] for m in js['maps']):.1f} ms")
    else:
        out.append(f"- PathFinding.js not run: {js}")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")) / "movingai")
    parser.add_argument("--queries", type=int, default=12, help="queries per map (as peers.py)")
    parser.add_argument("--sizes", type=int, nargs="*", default=[1024, 2048], help="generated square maps")
    parser.add_argument("--mazes", type=int, nargs="*", default=[8], help="corridor widths of generated 512x512 mazes")
    parser.add_argument("--repeats", type=int, default=5, help=f"runs of a query under {REPEAT_BELOW_S * 1e3:g} ms")
    parser.add_argument("--no-js", action="store_true", help="skip PathFinding.js")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        print(f"error: Moving AI folder {args.data} not found; pass --data or set GRIDNAV_DATA", file=sys.stderr)
        return 2
    meta = machine()
    meta["repeats"] = max(1, args.repeats)
    try:
        meta["versions"]["pathfinding.js"] = json.loads((HERE / "js" / "node_modules" / "pathfinding" / "package.json").read_text())["version"]
    except OSError:
        meta["versions"]["pathfinding.js"] = None
    meta["versions"]["gridnav"] = metadata.version("gridnav")
    warm_up()
    maps = [*movingai_maps(args.data, args.queries), *generated_maps(args.sizes, args.queries),
            *maze_maps(args.mazes, args.queries)]
    records = run_gridnav(maps, meta["repeats"])
    js = "skipped (--no-js)" if args.no_js else run_pathfinding_js(maps, records, meta["repeats"])
    meta["load_average_end"] = list(os.getloadavg())
    goals = targets(records)
    goals["met"] = verdicts(goals)
    args.out.mkdir(parents=True, exist_ok=True)
    from gridnav.io.atomic import atomic_write_text

    atomic_write_text(args.out / "jps.json", json.dumps({"machine": meta, "targets": goals, "maps": records,
                                                        "pathfinding_js": js}, indent=1) + "\n")
    text = markdown(meta, records, js, goals)
    atomic_write_text(args.out / "jps.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
