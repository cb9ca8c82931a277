"""One-to-many search benchmark: distance fields against tcod and scikit-image, bidirectional A* against A*.

Part 1, distance fields on 1024x1024 maps (20 % random obstacles, and two
Moving AI 512x512 maps scaled up 2x), from one source and from eight:

========================== ===================================== ==========================================
peer                       semantics                             check against gridnav's field
========================== ===================================== ==========================================
tcod ``dijkstra2d``        4 neighbours, cardinal cost 1         equal
tcod ``dijkstra2d``        8, corners cut, integer costs         within 0.02 % (costs 1000 / 1414, gridnav
                           1000 / 1414                           x 1000; 1414 / 1000 is sqrt(2) - 0.015 %)
scikit-image ``MCP``       4 (``fully_connected=False``)         equal (to 1e-9)
``MCP_Geometric``          8, fully connected (corners cut)      equal (to 1e-9)
========================== ===================================== ==========================================

gridnav runs ``distance_field(..., corner_cutting="always")`` for the 8-neighbour
rows (the peers' rule) through the public function, which builds its padded
map on every call; the peers' per-map set-up (the cost array, the MCP object)
is not timed, their per-field work is (tcod: filling the distance array and
``dijkstra2d``; MCP: ``find_costs``). Contenders take turns, the order
rotating, ``--repeats`` times; a figure is the median.

Part 2, bidirectional A* against A* (numba, octile, 8 neighbours, no corner
cutting) on every Moving AI scenario file of the shared data: ``--queries``
scenarios per file spread over the buckets, each timed (fastest of 3) with
both; the table gives per map the median time, the median ratio of the two
times, the share of queries bidirectional A* wins, the ratio of the expansions
and of the time per expansion.

Results: ``bench/results/fields.json`` and ``fields.md`` (``--name NAME`` for ``NAME.json`` and
``NAME.md``: ``--skip-fields --name bidirectional`` keeps part 2 in files of its own).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import gridnav
from gridnav import Grid

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from peers import machine  # noqa: E402  (the same machine record as the peers benchmark)


# --------------------------------------------------------------------------- part 1
def field_maps(data: Path, seed: int = 2026):
    rng = np.random.default_rng(seed)
    yield "random-1024x1024-20pct", Grid(rng.random((1024, 1024)) < 0.2)
    for name in ("16room_000", "maze512-1-0"):
        path = data / f"{name}.map"
        if path.exists():
            blocked = gridnav.load_map(path).blocked
            yield f"{name} x2 (1024x1024)", Grid(np.kron(blocked, np.ones((2, 2), dtype=bool)))


def pick_sources(grid: Grid, count: int, rng) -> list[tuple[int, int]]:
    """``count`` free cells of the largest connected region (4-connected), spread at random."""
    from scipy import ndimage

    labels, n = ndimage.label(~grid.blocked)
    sizes = np.bincount(labels.ravel())[1:]
    cells = np.argwhere(labels == 1 + int(np.argmax(sizes)))
    return [tuple(int(v) for v in cells[i]) for i in rng.choice(len(cells), size=count, replace=False)]


def contenders(grid: Grid, sources, neighborhood: int):
    """name -> (run: () -> field as gridnav's units, tolerance vs gridnav)."""
    import tcod.path
    from skimage.graph import MCP, MCP_Geometric

    rule = "always" if neighborhood == 8 else "never"
    passable = (~grid.blocked).astype(np.int32)
    src = tuple(np.array(sources).T)
    out = {}

    def ours():
        return gridnav.distance_field(grid, sources, neighborhood=neighborhood, corner_cutting=rule)

    def tcod_field():
        dist = tcod.path.maxarray(grid.shape, dtype=np.int32)
        dist[src] = 0
        if neighborhood == 8:
            tcod.path.dijkstra2d(dist, passable, 1000, 1414, out=dist)
        else:
            tcod.path.dijkstra2d(dist, passable, 1, None, out=dist)
        return dist

    mcp = (MCP_Geometric if neighborhood == 8 else MCP)(np.where(grid.blocked, np.inf, 1.0),
                                                        fully_connected=neighborhood == 8)

    def mcp_field():
        costs, _ = mcp.find_costs(list(sources))
        return costs

    out["gridnav"] = (ours, None)
    out["tcod dijkstra2d"] = (tcod_field, 2e-4 if neighborhood == 8 else 0.0)
    out["scikit-image MCP"] = (mcp_field, 1e-9)
    return out


def check(name: str, field: np.ndarray, reference: np.ndarray, neighborhood: int, tol: float) -> None:
    reached = np.isfinite(reference)
    if name.startswith("tcod"):
        unreached = field == np.iinfo(np.int32).max
        values = field.astype(np.float64) / (1000.0 if neighborhood == 8 else 1.0)
    else:
        unreached = ~np.isfinite(field)
        # MCP counts the cost of the start cell too (1 here); MCP_Geometric charges moves only.
        values = field - 1.0 if neighborhood == 4 else field
    assert np.array_equal(unreached, ~reached), f"{name}: reaches other cells than gridnav"
    err = np.abs(values[reached] - reference[reached]) / np.maximum(1.0, reference[reached])
    assert err.max(initial=0.0) <= tol + 1e-12, f"{name}: differs from gridnav by {err.max():.3g} (tolerance {tol})"


def bench_fields(data: Path, repeats: int) -> list[dict]:
    rng = np.random.default_rng(7)
    records = []
    for map_name, grid in field_maps(data):
        for n_sources in (1, 8):
            sources = pick_sources(grid, n_sources, rng)
            for neighborhood in (4, 8):
                runs = contenders(grid, sources, neighborhood)
                reference = runs["gridnav"][0]()  # warms the kernel up, and is the check's reference
                for name, (fn, tol) in runs.items():
                    if tol is not None:
                        check(name, fn(), reference, neighborhood, tol)
                times = {name: [] for name in runs}
                names = list(runs)
                for r in range(repeats):
                    for name in names[r % len(names):] + names[:r % len(names)]:
                        t0 = time.perf_counter()
                        runs[name][0]()
                        times[name].append(time.perf_counter() - t0)
                med = {name: statistics.median(ts) for name, ts in times.items()}
                rec = {"map": map_name, "sources": n_sources, "neighborhood": neighborhood,
                       "reached": int(np.isfinite(reference).sum()),
                       "median_s": med, "ratio_vs_gridnav": {k: v / med["gridnav"] for k, v in med.items()}}
                records.append(rec)
                print(f"{map_name}, {n_sources} source(s), {neighborhood} neighbours: " + ", ".join(
                    f"{k} {v * 1e3:.1f} ms ({rec['ratio_vs_gridnav'][k]:.2f}x)" for k, v in med.items()), flush=True)
    return records


# --------------------------------------------------------------------------- part 2
def bench_bidirectional(data: Path, per_map: int) -> list[dict]:
    records = []
    for scen in sorted(data.glob("*.scen")):
        scenarios = gridnav.load_scenarios(scen)
        grid = gridnav.load_map(scen.parent / Path(scenarios[0].map_name).name)
        picks = np.linspace(0, len(scenarios) - 1, per_map).round().astype(int)
        planners = {name: gridnav.Planner(grid, algorithm=name, heuristic="octile", backend="numba")
                    for name in ("astar", "bidirectional_astar")}
        for p in planners.values():
            p.plan(scenarios[0].start, scenarios[0].goal)  # compile / load the kernels
        rows = []
        for i in picks:
            s = scenarios[i]
            row = {"bucket": s.bucket, "optimal": s.optimal_length}
            for name, planner in planners.items():
                best = np.inf
                for _ in range(3):
                    t0 = time.perf_counter()
                    result = planner.plan(s.start, s.goal)
                    best = min(best, time.perf_counter() - t0)
                assert abs(result.length - s.optimal_length) <= s.length_tolerance, (scen.name, s.line, name)
                row[name] = {"time_s": best, "expanded": result.expanded}
            rows.append(row)
        ratio = [r["bidirectional_astar"]["time_s"] / r["astar"]["time_s"] for r in rows]
        exp_ratio = [r["bidirectional_astar"]["expanded"] / r["astar"]["expanded"] for r in rows]
        long_half = rows[len(rows) // 2:]
        rec = {
            "map": scen.name.split(".")[0], "shape": list(grid.shape), "queries": len(rows),
            "astar_median_s": statistics.median(r["astar"]["time_s"] for r in rows),
            "bidirectional_median_s": statistics.median(r["bidirectional_astar"]["time_s"] for r in rows),
            "median_time_ratio": statistics.median(ratio),
            "bidirectional_wins": sum(x < 1.0 for x in ratio) / len(ratio),
            "median_expanded_ratio": statistics.median(exp_ratio),
            # time per expansion, bidirectional over A*: what each expansion costs beyond A*'s
            "median_per_expansion_ratio": statistics.median(t / e for t, e in zip(ratio, exp_ratio)),
            "long_half_median_time_ratio": statistics.median(
                r["bidirectional_astar"]["time_s"] / r["astar"]["time_s"] for r in long_half),
            "rows": rows,
        }
        records.append(rec)
        print(f"{rec['map']}: A* {rec['astar_median_s'] * 1e3:.3f} ms, bidirectional "
              f"{rec['bidirectional_median_s'] * 1e3:.3f} ms, time ratio {rec['median_time_ratio']:.2f}, "
              f"wins {rec['bidirectional_wins']:.0%}, expansions ratio {rec['median_expanded_ratio']:.2f}", flush=True)
    return records


def markdown(meta: dict, fields: list[dict], bidir: list[dict]) -> str:
    out = [
        f"{meta['cpu']}, {meta['cpus']} CPUs (load average {meta['load_average_start'][0]:.1f} at start, "
        f"{meta['load_average_end'][0]:.1f} at end), Python {meta['python']}, {meta['date']}.",
    ]
    if fields:
        out += ["", "## Distance fields (median ms per field; in brackets the peer's time over gridnav's)", "",
                "| map | sources | neighbours | cells reached | gridnav | tcod dijkstra2d | scikit-image MCP |",
                "|---|---|---|---|---|---|---|"]
    for r in fields:
        m, q = r["median_s"], r["ratio_vs_gridnav"]
        out.append(f"| {r['map']} | {r['sources']} | {r['neighborhood']}{' (corners cut)' if r['neighborhood'] == 8 else ''} "
                   f"| {r['reached']} | {m['gridnav'] * 1e3:.1f} | {m['tcod dijkstra2d'] * 1e3:.1f} "
                   f"({q['tcod dijkstra2d']:.2f}x) | {m['scikit-image MCP'] * 1e3:.1f} ({q['scikit-image MCP']:.2f}x) |")
    if not bidir:
        return "\n".join(out) + "\n"
    out += [
        "",
        "## Bidirectional A* against A* (numba, octile, 8 neighbours, no corner cutting)",
        "",
        "Time ratio = bidirectional / A* per query (below 1: bidirectional wins); medians over the queries.",
        "",
        "| map | size | queries | A* ms | bidirectional ms | time ratio | longer half: time ratio | "
        "bidirectional faster | expansions ratio | time per expansion ratio |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in bidir:
        out.append(f"| {r['map']} | {r['shape'][0]}x{r['shape'][1]} | {r['queries']} | {r['astar_median_s'] * 1e3:.3f} "
                   f"| {r['bidirectional_median_s'] * 1e3:.3f} | {r['median_time_ratio']:.2f} | "
                   f"{r['long_half_median_time_ratio']:.2f} | {r['bidirectional_wins']:.0%} | "
                   f"{r['median_expanded_ratio']:.2f} | {r['median_per_expansion_ratio']:.2f} |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path,
                        default=Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")) / "movingai")
    parser.add_argument("--repeats", type=int, default=5, help="timings of each field per contender")
    parser.add_argument("--queries", type=int, default=40, help="scenarios per Moving AI file for part 2")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--skip-fields", action="store_true")
    parser.add_argument("--skip-bidirectional", action="store_true")
    parser.add_argument("--name", default="fields", help="the results' file name, without .json / .md")
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        print(f"error: Moving AI folder {args.data} not found; pass --data or set GRIDNAV_DATA", file=sys.stderr)
        return 2
    meta = machine()
    fields = [] if args.skip_fields else bench_fields(args.data, max(1, args.repeats))
    bidir = [] if args.skip_bidirectional else bench_bidirectional(args.data, args.queries)
    meta["load_average_end"] = list(os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    from gridnav.io.atomic import atomic_write_text

    atomic_write_text(args.out / f"{args.name}.json", json.dumps({"machine": meta, "fields": fields,
                                                                   "bidirectional": bidir}, indent=1) + "\n")
    atomic_write_text(args.out / f"{args.name}.md", markdown(meta, fields, bidir))
    print(markdown(meta, fields, bidir))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
