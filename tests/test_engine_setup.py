"""A result's time_s is the search: the compiled kernels load when the planner is built, and that is reported apart.

Each check runs in a fresh interpreter, where nothing is loaded yet. No check
reads a clock: what is tested is *when* the kernel is loaded (its compiled
signature exists before the first query), *where* the one-time cost is
reported (``Planner.setup_s``, the first result's ``setup_s``, nothing later),
and that the first workspace's memory pages are mapped when the planner is
built (the system's page table says so), so the first query does not stop for
page faults.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from gridnav.backends import numba_available

pytestmark = pytest.mark.skipif(not numba_available(), reason="numba cannot be imported here")

SCRIPT = """
import json, sys
import numpy as np
import gridnav

def in_memory():  # every compiled function of the engine with machine code in memory
    return sorted(f"{module}.{name}" for module, m in list(sys.modules.items()) if module.startswith("gridnav._kernels")
                  for name, f in vars(m).items() if getattr(f, "signatures", None))


grid = gridnav.Grid(np.zeros((5, 5), dtype=bool))
planner = gridnav.Planner(grid)
declared = sys.modules["gridnav._kernels.best_first"].AStarKernel.entry_points
loaded = [bool(f.signatures) for f in declared]
before = in_memory()
first, second = planner.plan((0, 0), (4, 4)), planner.plan((0, 0), (4, 4))
traced = planner.plan((0, 0), (4, 4), trace=True)
after = in_memory()
again = gridnav.Planner(grid)
dijkstra = gridnav.Planner(grid, algorithm="dijkstra")     # the same compiled function as A*
one_call = gridnav.plan(grid, (0, 0), (4, 4), algorithm="bfs")
python = gridnav.Planner(grid, backend="python")
print(json.dumps({
    "loaded_before_any_query": loaded, "loaded_by_the_queries": sorted(set(after) - set(before)),
    "setup_s": planner.setup_s, "detail": planner.setup_detail,
    "first": first.setup_s, "second": second.setup_s, "record": first.to_dict()["setup_s"],
    "again": [again.setup_s, again.plan((0, 0), (4, 4)).setup_s, again.setup_detail],
    "dijkstra": dijkstra.setup_s,
    "bfs_plan": one_call.setup_s,
    "python": [python.setup_s, python.setup_detail],
}))
"""


ANY_ANGLE = """
import json, sys
import numpy as np
import gridnav

grid = gridnav.Grid(np.zeros((5, 5), dtype=bool))
planner = gridnav.Planner(grid, algorithm="theta_star")
kernel = sys.modules["gridnav._kernels.theta_star"]
loaded = [bool(f.signatures) for f in kernel.ThetaStarKernel.entry_points]
first, second = planner.plan((0, 0), (4, 4)), planner.plan((0, 0), (4, 4))
lazy = gridnav.Planner(grid, algorithm="lazy_theta_star")       # the same compiled function as Theta*
corners = gridnav.Planner(grid, algorithm="theta_star", nodes="corners")
print(json.dumps({
    "loaded_before_any_query": loaded, "setup_s": planner.setup_s, "detail": planner.setup_detail,
    "first": first.setup_s, "second": second.setup_s,
    "lazy": [lazy.setup_s, lazy.plan((0, 0), (4, 4)).setup_s], "corners": corners.setup_s,
}))
"""


# Which pages of each kernel planner's first workspace the system has mapped before any query, read from
# /proc/self/pagemap (one 64-bit entry per page of the process; bit 63: present in memory, bit 62: swapped out).
PAGES = """
import json, mmap, os
import numpy as np
import gridnav
from gridnav._kernels.layout import N_W_HEADER, N_X_HEADER

def mapped(array, skip):  # of the pages holding array's bytes after its first `skip`: how many, how many mapped
    first = (array.ctypes.data + skip) // mmap.PAGESIZE
    last = (array.ctypes.data + array.nbytes - 1) // mmap.PAGESIZE
    with open("/proc/self/pagemap", "rb") as f:
        f.seek(8 * first)
        entries = np.frombuffer(f.read(8 * (last - first + 1)), dtype=np.uint64)
    return [len(entries), int(((entries >> np.uint64(62)) != 0).sum())]

grid = gridnav.Grid(np.zeros((300, 300), dtype=bool))  # a cell buffer of megabytes: np.zeros maps it lazily
facts = {}
for name, spec in gridnav.ALGORITHMS.items():
    if spec.kernel is None or spec.stateful or "cells" not in spec.spaces:
        continue
    planner = gridnav.Planner(grid, algorithm=name, backend="numba")
    ws = planner._impl.workspace
    facts[name] = {"cells": mapped(ws.buffer, 8 * N_W_HEADER), "extra": mapped(ws.extra, 8 * N_X_HEADER)}
    assert planner.plan((0, 0), (299, 299)).found
print(json.dumps(facts))
"""


def run(env: dict[str, str] | None = None, script: str = SCRIPT) -> dict:
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600,
                          env={**os.environ, **(env or {})})
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_the_kernel_is_loaded_when_the_planner_is_built_and_reported_once():
    facts = run()
    # Every compiled function A* declares is in memory before the first query, and the queries load nothing
    # more: so the first query's time_s has no load in it.
    assert facts["loaded_before_any_query"] == [True]
    assert facts["loaded_by_the_queries"] == []
    assert facts["setup_s"] > 0 and "numba" in facts["detail"]
    assert facts["first"] == facts["setup_s"] == facts["record"]  # the planner's first result carries it
    assert facts["second"] == 0.0
    assert facts["again"] == [0.0, 0.0, ""]  # later planners pay nothing
    assert facts["dijkstra"] == 0.0  # its kernel function is A*'s, already in memory
    assert facts["bfs_plan"] > 0  # plan() builds a planner: the call that loads BFS's kernel says so
    assert facts["python"][0] > 0 and facts["python"][1] == "importing the python reference engine"


def test_any_angle_kernels_load_when_the_planner_is_built_too():
    """Theta*'s kernel has its own node grid, and still loads with the planner, as every other kernel."""
    facts = run(script=ANY_ANGLE)
    assert facts["loaded_before_any_query"] == [True]  # the kernel (it writes the polyline too)
    assert facts["setup_s"] > 0 and "numba" in facts["detail"]
    assert facts["first"] == facts["setup_s"] and facts["second"] == 0.0
    assert facts["lazy"] == [0.0, 0.0]  # Lazy Theta* runs Theta*'s compiled function, already in memory
    assert facts["corners"] == 0.0


@pytest.mark.skipif(not os.access("/proc/self/pagemap", os.R_OK), reason="no /proc/self/pagemap (Linux) to read")
def test_the_first_workspace_is_mapped_when_the_planner_is_built():
    """np.zeros leaves a large buffer's pages unmapped until they are first written; the first query would pay a
    page fault for every page it touches (most of its time on a small search). The planner maps them when built."""
    facts = run(script=PAGES)
    assert "astar" in facts and "theta_star" in facts
    for name, buffers in facts.items():
        pages, mapped = buffers["cells"]
        assert pages > 100 and mapped == pages, (name, buffers)
        pages, mapped = buffers["extra"]
        assert mapped == pages, (name, buffers)


def test_a_workspace_beyond_the_limit_is_left_to_map_its_pages_as_the_search_touches_them(monkeypatch):
    """Mapping costs about 0.25 ms a MB and makes every page resident: a huge map's planner skips it."""
    import numpy as np

    import gridnav
    from gridnav._kernels import driver

    calls = []
    original = driver.Workspace.map_pages
    monkeypatch.setattr(driver.Workspace, "map_pages", lambda self: calls.append(self.nbytes) or original(self))
    grid = gridnav.Grid(np.zeros((64, 64), dtype=bool))
    gridnav.Planner(grid, backend="numba")
    made = len(calls)
    assert made >= 1 and max(calls) <= driver.MAP_PAGES_MAX_BYTES
    monkeypatch.setattr(driver, "MAP_PAGES_MAX_BYTES", min(calls) - 1)
    gridnav.Planner(grid, backend="numba")
    assert len(calls) == made


@pytest.mark.slow
def test_setup_detail_tells_a_compilation_from_a_cache_load(tmp_path):
    cache = {"NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    fresh = run(cache)
    assert fresh["detail"] == "importing numba, compiling the kernel (numba caches it for later processes)"
    cached = run(cache)
    assert cached["detail"] == "importing numba, loading the compiled kernel from numba's cache"
    assert fresh["loaded_before_any_query"] == cached["loaded_before_any_query"] == [True]
    assert fresh["loaded_by_the_queries"] == cached["loaded_by_the_queries"] == []


def test_a_search_after_setup_still_equals_the_reference():
    """Loading on a tiny map first changes nothing in the planner's own searches."""
    import numpy as np

    import gridnav

    rng = np.random.default_rng(3)
    blocked = rng.random((30, 40)) < 0.3
    blocked[0, 0] = blocked[-1, -1] = False
    grid = gridnav.Grid(blocked)
    # A pose search: a wall with a door near its bottom end (0.1 m cells), a small disc driving through it.
    wall = np.zeros((30, 40), dtype=bool)
    wall[:, 20] = True
    wall[25:28, 20] = False
    poses = (gridnav.Grid(wall, resolution=0.1), (0.5, 1.5, 0.0), (3.5, 1.5, 0.0),
             {"vehicle": gridnav.Vehicle(radius=0.04, min_turning_radius=0.3), "max_expansions": 3000})
    for algorithm in [name for name, spec in gridnav.ALGORITHMS.items() if spec.kernel is not None]:
        on, start, goal, options = poses if "poses" in gridnav.ALGORITHMS[algorithm].spaces else \
            (grid, (0, 0), (29, 39), {})
        fast = gridnav.Planner(on, algorithm=algorithm, backend="numba", **options).plan(start, goal)
        slow = gridnav.Planner(on, algorithm=algorithm, backend="python", **options).plan(start, goal)
        assert (fast.status, fast.path.tolist(), fast.expanded, fast.visited) == (
            slow.status, slow.path.tolist(), slow.expanded, slow.visited), algorithm
        assert fast.found, algorithm
