"""Soak: 10**6 queries from 2 threads on one Planner; resident memory flat, every answer right.

Run by hand: ``.venv/bin/python bench/soak.py`` (``make soak``); not in CI.

A 128x128 map with 25 % random obstacles (seeded) and 5,000 distinct random
queries, answered once on their own first: each path found is checked move by
move (``tests/oracle.py``'s ``is_legal_walk``: free cells, king moves, the
corner rule) and its cost against scipy's Dijkstra for a sample. Then
``--queries`` queries (default 10**6) cycle through them in batches of 10,000
with ``Planner.plan_many(threads=2)``; every answer must equal the lone answer
of its query (status, path, cost, counts), so every path is a checked one.
Resident memory (``/proc/self/statm``) is sampled after each batch; it is
"flat" when the peak over the second half of the run is within ``--rss-slack``
MB of the RSS once the allocator has settled (after a tenth of the run).
Exits 1 when anything fails.

Results go to ``bench/results/soak.json`` and ``soak.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--queries", type=int, default=10**6)
    parser.add_argument("--batch", type=int, default=10_000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rss-slack", type=float, default=8.0, help="MB the RSS may rise after the first batch")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args()

    import gridnav
    from oracle import distances_from, is_legal_walk

    rng = np.random.default_rng(2024)
    blocked = rng.random((128, 128)) < 0.25
    free = np.argwhere(~blocked)
    pool = [(tuple(map(int, free[i])), tuple(map(int, free[j]))) for i, j in rng.integers(0, len(free), (5000, 2))]
    planner = gridnav.Planner(gridnav.Grid(blocked))
    alone = [planner.plan(s, g) for s, g in pool]
    found = 0
    for (s, g), r in zip(pool, alone):
        if r.found:
            found += 1
            if not is_legal_walk(blocked, r.path, s, g, 8, "never"):
                raise SystemExit(f"the lone answer of {s} -> {g} is not a legal walk")
    for k in range(0, len(pool), 250):  # optimal lengths against scipy's Dijkstra on a sample
        (s, g), r = pool[k], alone[k]
        best = distances_from(blocked, s, 8, "never")[g]
        if r.found != np.isfinite(best) or (r.found and abs(r.cost - best) > 1e-9 * best):
            raise SystemExit(f"{s} -> {g}: cost {r.cost} but Dijkstra says {best}")
    expected = [(r.status, r.path.tobytes(), r.cost, r.expanded, r.visited) for r in alone]

    samples = []
    wrong = 0
    done = 0
    began = time.perf_counter()
    while done < args.queries:
        n = min(args.batch, args.queries - done)
        indices = [(done + i) % len(pool) for i in range(n)]
        results = planner.plan_many([pool[i] for i in indices], threads=args.threads)
        for i, r in zip(indices, results):
            status, path, cost, expanded, visited = expected[i]
            if (r.status is not status or r.path.tobytes() != path or (r.found and r.cost != cost)
                    or r.expanded != expanded or r.visited != visited):
                wrong += 1
        done += n
        del results
        samples.append((done, rss_mb()))
        if len(samples) % 10 == 0:
            print(f"{done:>8} queries  {time.perf_counter() - began:7.1f} s  RSS {samples[-1][1]:.1f} MB  "
                  f"wrong {wrong}", flush=True)
    seconds = time.perf_counter() - began
    # The allocator settles during the first batches; from a tenth of the run on, RSS must stay put.
    settled = samples[max(len(samples) // 10, min(5, len(samples) - 1))][1]
    late = samples[len(samples) // 2:]
    late_peak = max(mb for _, mb in late)
    slope = (late[-1][1] - late[0][1]) / max(late[-1][0] - late[0][0], 1) * 1e5  # MB per 100k queries
    flat = late_peak - settled <= args.rss_slack
    record = {
        "benchmark": "gridnav.soak/1", "queries": done, "threads": args.threads, "distinct_queries": len(pool),
        "found": found, "wrong_answers": wrong, "seconds": seconds, "queries_per_second": done / seconds,
        "rss_first_batch_mb": samples[0][1], "rss_settled_mb": settled, "rss_peak_second_half_mb": late_peak,
        "rss_slope_second_half_mb_per_100k": slope, "rss_flat": flat,
        "rss_slack_mb": args.rss_slack, "workspaces": planner._impl.workspace_count,
        "rss_samples_mb": [mb for _, mb in samples[:: max(1, len(samples) // 50)]],
        "load_average_after": os.getloadavg(), "cpus": len(os.sched_getaffinity(0)),
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "soak.json").write_text(json.dumps(record, indent=1) + "\n")
    verdict = "PASS" if wrong == 0 and flat else "FAIL"
    text = (f"# Soak (`bench/soak.py`)\n\n{verdict}: {done} queries from {args.threads} threads on one Planner in "
            f"{seconds:.0f} s ({done / seconds:.0f} queries/s), {wrong} wrong answers; RSS {samples[0][1]:.1f} MB "
            f"after the first batch, {settled:.1f} MB after a tenth of the run, at most {late_peak:.1f} MB over the "
            f"second half ({slope:+.2f} MB per 100k queries there); {record['workspaces']} workspaces; load average "
            f"{record['load_average_after'][0]:.2f} at the end.\n")
    (args.out / "soak.md").write_text(text)
    print(text)
    sys.exit(0 if verdict == "PASS" else 1)


if __name__ == "__main__":
    main()
