"""The engine's own figures: start-up, per-call overhead, expansions per second.

Run by hand: ``.venv/bin/python bench/engine.py`` (part of ``make bench``).

* ``import gridnav`` in a fresh interpreter (median of 5 processes);
* first plan of a fresh install: compilation into an empty numba cache
  (``NUMBA_CACHE_DIR`` pointed at a new folder), in a fresh process;
* start-up with the cache filled: ``import gridnav`` + first plan, fresh process;
* time per call of ``Planner.plan`` on an open 10x10 map (corner to corner);
* expansions per second of ``astar`` (octile, 8, never) and ``dijkstra`` on the
  512x512 Moving AI maps: the median over queries spread across the buckets.

Results go to ``bench/results/engine.json`` and ``engine.md``.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FIRST_PLAN = (
    "import time; t = time.perf_counter(); import numpy as np, gridnav; "
    "gridnav.plan(gridnav.Grid(np.zeros((4, 4), dtype=bool)), (0, 0), (3, 3)); "
    "[gridnav.plan(gridnav.Grid(np.zeros((4, 4), dtype=bool)), (0, 0), (3, 3), algorithm=a) for a in ('greedy', 'bfs')]; "
    "print(time.perf_counter() - t)"
)


def _in_fresh_process(code: str, env: dict | None = None) -> float:
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env={**os.environ, **(env or {})})
    return float(out.stdout.strip().splitlines()[-1])


def startup() -> dict:
    imports = [_in_fresh_process("import time; t = time.perf_counter(); import gridnav; print(time.perf_counter() - t)")
               for _ in range(5)]
    with tempfile.TemporaryDirectory() as cache:
        env = {"NUMBA_CACHE_DIR": cache}
        compile_s = _in_fresh_process(FIRST_PLAN, env)
        cached = [_in_fresh_process(FIRST_PLAN, env) for _ in range(3)]
    return {"import_gridnav_s": statistics.median(imports), "first_plan_compiling_s": compile_s,
            "first_plan_cached_s": statistics.median(cached)}


def per_call_10x10(n: int = 20000) -> dict:
    import gridnav

    out = {}
    for algorithm in ("astar", "dijkstra", "bfs"):
        planner = gridnav.Planner(gridnav.Grid(np.zeros((10, 10), dtype=bool)), algorithm=algorithm)
        planner.plan((0, 0), (9, 9))
        laps = []
        for _ in range(5):
            began = time.perf_counter()
            for _ in range(n // 5):
                planner.plan((0, 0), (9, 9))
            laps.append((time.perf_counter() - began) / (n // 5))
        out[algorithm] = statistics.median(laps)
    return out


def expansions_per_second(data: Path, per_map: int = 40) -> dict:
    import gridnav

    out = {}
    for scen in sorted(data.glob("*.scen")):
        scenarios = gridnav.load_scenarios(scen)
        if (scenarios[0].width, scenarios[0].height) != (512, 512):
            continue
        grid = gridnav.load_map(scen.parent / Path(scenarios[0].map_name).name)
        picks = [scenarios[i] for i in np.linspace(0, len(scenarios) - 1, per_map).round().astype(int)]
        for algorithm in ("astar", "dijkstra"):
            planner = gridnav.Planner(grid, algorithm=algorithm)
            planner.plan(picks[0].start, picks[0].goal)
            rates = []
            for s in picks:
                r = planner.plan(s.start, s.goal)
                if r.expanded >= 1000:  # rates of tiny searches measure the call, not the loop
                    rates.append(r.expanded / r.time_s)
            out[f"{scen.name.split('.')[0]} {algorithm}"] = statistics.median(rates)
    return out


def main() -> int:
    data = Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")) / "movingai"
    record = {"startup": startup(), "per_call_10x10_s": per_call_10x10(),
              "expansions_per_s_512": expansions_per_second(data) if data.is_dir() else {},
              "load_average": list(os.getloadavg()), "cpus": os.cpu_count()}
    rates = record["expansions_per_s_512"]
    lines = [
        f"- `import gridnav`: {record['startup']['import_gridnav_s'] * 1e3:.0f} ms",
        f"- first plan of a fresh install (compiles the kernels): {record['startup']['first_plan_compiling_s']:.1f} s",
        f"- first plan with the cache filled (import included): {record['startup']['first_plan_cached_s']:.2f} s",
        "- per call on an open 10x10 map: " + ", ".join(f"{a} {t * 1e6:.1f} us" for a, t in record["per_call_10x10_s"].items()),
        "- expansions per second on the 512x512 maps (median over queries): "
        + ", ".join(f"{k} {v / 1e6:.1f} M" for k, v in rates.items()),
        f"- median of those: {statistics.median(rates.values()) / 1e6:.1f} M/s" if rates else "",
        f"- load average during the run: {record['load_average'][0]:.1f} on {record['cpus']} CPUs (shared machine)",
    ]
    from gridnav.io.atomic import atomic_write_text

    (HERE / "results").mkdir(exist_ok=True)
    atomic_write_text(HERE / "results" / "engine.json", json.dumps(record, indent=1) + "\n")
    atomic_write_text(HERE / "results" / "engine.md", "\n".join(l for l in lines if l) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
