"""gridnav against the Python path planners people use, on the same queries.

Run by hand (not in CI), from a ``make venv`` set-up with the ``bench`` extra::

    make bench            # = .venv/bin/python bench/peers.py

Every peer answers the same queries; each query is timed once per peer, the
peers taking turns query by query (the order rotates) so that a slow spell of
a shared machine hits them all alike. A peer's figure for a map is its median
time per query; the ratio is that median over gridnav's median on the same
queries *under the same semantics* (gridnav runs once per semantics a peer
has). The two pure-Python peers answer only a few queries per map, spread over
the buckets, and skip the largest maps (the record says so):

==================  ======================  ===========================================
peer                semantics               cost check against gridnav
==================  ======================  ===========================================
pyastar2d           4 neighbours            equal length (both optimal)
tcod Pathfinder     8, no corner cutting    CustomGraph, integer edges 1000 / 1414, diagonal
                                            edges conditional on both side cells free;
                                            ``clear()`` timed with each query; length within
                                            0.1 % (1414 rounds sqrt 2)
tcod AStar          8, its own corner rule  legacy A*, diagonal 1.41; rule read off its paths;
                                            length within 0.5 %
python-pathfinding  8, no corner cutting    ``only_when_no_obstacle``; equal length
networkx            8, no corner cutting    ``astar_path`` on a grid graph; equal length
scikit-image MCP    8, corners cut          ``MCP_Geometric`` (Dijkstra); equal length
==================  ======================  ===========================================

pathplanning 0.2 (C++ behind ctypes, through its ``plan_discrete``; see
``pathplanning_peer.py``) runs four algorithms, each against gridnav's same
algorithm (gridnav's JPS, bidirectional A* and Theta* are timed on the maps
where it runs), in a table of its own:

===========================  ======================  ======================================
pathplanning                 semantics               check, gridnav it is timed against
===========================  ======================  ======================================
A*, bidirectional A*         8, no corner cutting    its ``NativeGraph`` of the Moving AI
                                                     rule (CSR), octile heuristic; lengths
                                                     against the published optima before
                                                     timing, then equal; astar, its
                                                     bidirectional_astar
JPS                          8, no corner cutting    published optima, equal; jps
Theta*                       cell centres, no        every segment by the exact oracle of
                             corner cutting          the tests; length ratio reported
                                                     (neither is optimal); theta_star
A* on its own grid graph     8, corners cut          equal length; astar 8-always
===========================  ======================  ======================================

Every returned path is also checked move by move (free cells, one king step,
the peer's corner rule). Per call: a trivial query (start next to goal) on open
10x10 and 512x512 maps, pathplanning's planners beside gridnav's
(``--no-per-call`` skips it). Results go to ``bench/results/peers.json`` and
``bench/results/peers.md``. Compilation, and each peer's first call, are warmed
up before timing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

import numpy as np

import gridnav
from gridnav import Grid, Planner

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
import pathplanning_peer as pp  # noqa: E402  (pathplanning's version check and grid rules, shared with hybrid_astar.py)
# Queries faster than this are timed several times (--repeats) and the fastest run counts.
REPEAT_BELOW_S = 2e-3
SQRT2 = math.sqrt(2.0)

# semantics name -> gridnav options
SEMANTICS = {
    "4": dict(neighborhood=4, heuristic="manhattan", corner_cutting="never"),
    "8-never": dict(neighborhood=8, heuristic="octile", corner_cutting="never"),
    "8-always": dict(neighborhood=8, heuristic="octile", corner_cutting="always"),
}
# gridnav's contenders: its A* under each semantics (always timed), and the algorithms a peer
# names as its match (timed on the maps where that peer runs)
GRIDNAV = {
    **SEMANTICS,
    "8-never bidirectional": dict(SEMANTICS["8-never"], algorithm="bidirectional_astar"),
    "8-never jps": dict(SEMANTICS["8-never"], algorithm="jps"),
    "theta* centres": dict(algorithm="theta_star", corner_cutting="never"),
}


# ---------------------------------------------------------------------- peers
class Peer:
    name = ""
    package = ""
    semantics = "8-never"
    rel_tol = 1e-9
    max_cells: int | None = None   # larger maps are skipped (time or memory), and the record says so
    max_queries: int | None = None  # slow peers answer only the first queries of each map
    against: str | None = None  # the gridnav contender (a key of GRIDNAV) it is timed against; None: semantics
    table = "peers"  # the results table it is shown in
    check_optima = False  # its lengths are checked against the published Moving AI optima before timing
    native_s: float | None = None  # set by query: the part of the call spent in the peer's compiled search

    @property
    def gridnav(self) -> str:
        return self.against or self.semantics

    def missing(self) -> str | None:  # why it cannot run here, or None
        return None

    def prepare(self, grid: Grid):  # untimed, once per map
        return None

    def query(self, state, start, goal):  # timed; returns an (N, 2) (row, col) array or None
        raise NotImplementedError

    def check(self, grid: Grid, path, ours, start, goal) -> str:
        """Raise if its answer is wrong; return the corner rule its path used."""
        return check_peer_path(self, grid, path, ours, start, goal)


class PyAstar2d(Peer):
    name, package, semantics = "pyastar2d", "pyastar2d", "4"

    def prepare(self, grid):
        import pyastar2d

        self.mod = pyastar2d
        return np.where(grid.blocked, np.inf, 1.0).astype(np.float32)

    def query(self, weights, start, goal):
        return self.mod.astar_path(weights, start, goal, allow_diagonal=False)


def _side_condition(free: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """cond[r, c] = free[r + dr, c] and free[r, c + dc] (False off the map)."""
    rows, cols = free.shape
    pad = np.zeros((rows + 2, cols + 2), dtype=bool)
    pad[1:-1, 1:-1] = free
    a = pad[1 + dr: rows + 1 + dr, 1: cols + 1]
    b = pad[1: rows + 1, 1 + dc: cols + 1 + dc]
    return (a & b).astype(np.int8)


class TcodStrict(Peer):
    name, package, semantics, rel_tol = "tcod Pathfinder (strict)", "tcod", "8-never", 1e-3

    def prepare(self, grid):
        import tcod.path

        free = ~grid.blocked
        cost = free.astype(np.int32)
        graph = tcod.path.CustomGraph(grid.shape)
        graph.add_edges(edge_map=[[0, 1000, 0], [1000, 0, 1000], [0, 1000, 0]], cost=cost)
        for dr, dc in [(-1, 1), (1, 1), (1, -1), (-1, -1)]:
            graph.add_edge((dr, dc), 1414, cost=cost, condition=_side_condition(free, dr, dc))
        graph.set_heuristic(cardinal=1000, diagonal=1414)
        return tcod.path.Pathfinder(graph)

    def query(self, pf, start, goal):
        pf.clear()
        pf.add_root(start)
        path = pf.path_to(goal)
        return path if len(path) else None


class TcodLegacy(Peer):
    name, package, semantics, rel_tol = "tcod AStar (legacy)", "tcod", "8-always", 5e-3

    def prepare(self, grid):
        import tcod.path

        return tcod.path.AStar((~grid.blocked).astype(np.int8), diagonal=1.41)

    def query(self, astar, start, goal):
        # A NumPy cost array is indexed [i, j]; the legacy API calls them (x, y).
        steps = astar.get_path(start[0], start[1], goal[0], goal[1])
        if not steps:
            return None if start != goal else np.array([start])
        return np.array([start, *steps])


class PythonPathfinding(Peer):
    name, package, semantics = "python-pathfinding", "pathfinding", "8-never"
    max_cells, max_queries = 1_100_000, 2

    def prepare(self, grid):
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid as PFGrid
        from pathfinding.finder.a_star import AStarFinder

        pf_grid = PFGrid(matrix=(~grid.blocked).astype(int).tolist())
        return pf_grid, AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

    def query(self, state, start, goal):
        pf_grid, finder = state
        pf_grid.cleanup()  # its per-query reset, O(cells): part of its cost
        path, _ = finder.find_path(pf_grid.node(start[1], start[0]), pf_grid.node(goal[1], goal[0]), pf_grid)
        return np.array([(n.y, n.x) for n in path]) if path else None


class Networkx(Peer):
    name, package, semantics = "networkx", "networkx", "8-never"
    max_cells, max_queries = 300_000, 3

    def prepare(self, grid):
        import networkx as nx

        self.nx = nx
        free = ~grid.blocked
        rows, cols = grid.shape
        graph = nx.Graph()
        cells = [tuple(map(int, rc)) for rc in np.argwhere(free)]
        graph.add_nodes_from(cells)
        for r, c in cells:
            for dr, dc in [(0, 1), (1, 0)]:
                if r + dr < rows and c + dc < cols and free[r + dr, c + dc]:
                    graph.add_edge((r, c), (r + dr, c + dc), weight=1.0)
            for dc in (1, -1):
                r2, c2 = r + 1, c + dc
                if r2 < rows and 0 <= c2 < cols and free[r2, c2] and free[r2, c] and free[r, c2]:
                    graph.add_edge((r, c), (r2, c2), weight=SQRT2)
        return graph

    def query(self, graph, start, goal):
        def octile(a, b):
            dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
            return (SQRT2 - 2.0) * min(dr, dc) + dr + dc

        try:
            return np.array(self.nx.astar_path(graph, start, goal, heuristic=octile, weight="weight"))
        except self.nx.NetworkXNoPath:
            return None


class SkimageMCP(Peer):
    name, package, semantics = "scikit-image MCP", "scikit-image", "8-always"

    def prepare(self, grid):
        from skimage.graph import MCP_Geometric

        return MCP_Geometric(np.where(grid.blocked, np.inf, 1.0), fully_connected=True)

    def query(self, mcp, start, goal):
        costs, _ = mcp.find_costs([start], [goal])
        if not np.isfinite(costs[goal]):
            return None
        return np.array(mcp.traceback(goal))


class Pathplanning(Peer):
    """pathplanning 0.2's planners through its public ``plan_discrete`` (see ``pathplanning_peer``)."""

    package, table, planner = "pathplanning", "pathplanning", ""

    def missing(self):
        return None if pp.peer_version() else "pathplanning>=0.2 is not importable (pip install -e '.[bench]')"

    def prepare(self, grid):
        return pp.grid_space(grid.blocked)

    def query(self, space, start, goal):
        result = pp.plan(space, pp.xy(start), pp.xy(goal), self.planner)
        self.native_s = result.stats.get("native_search_s")
        return pp.rc(result.path).astype(np.int64) if result.success else None


class PathplanningMovingAI(Pathplanning):
    """A* or bidirectional A* on the graph of the Moving AI rule, the octile heuristic (``MovingAISpace``)."""

    semantics, check_optima = "8-never", True

    def prepare(self, grid):
        space = pp.MovingAISpace(grid.blocked)
        return space, {"max_materialized_nodes": grid.rows * grid.cols}

    def query(self, state, start, goal):
        space, params = state
        result = pp.plan(space, space.node(start), space.node(goal), self.planner, params)
        self.native_s = result.stats.get("native_search_s")
        return space.cells(result.path) if result.success else None


class PathplanningAStar(PathplanningMovingAI):
    name, planner = "pathplanning A*", "astar"


class PathplanningBidirectional(PathplanningMovingAI):
    name, planner, against = "pathplanning bidirectional A*", "bidirectional_astar", "8-never bidirectional"


class PathplanningGridAStar(Pathplanning):
    """A* on its own graph of the grid (corners cut), the Euclidean heuristic in C++."""

    name, planner, semantics = "pathplanning A* (its grid)", "astar", "8-always"

    def prepare(self, grid):
        return pp.native_grid(grid.blocked)


class PathplanningJPS(Pathplanning):
    name, planner, semantics, against, check_optima = "pathplanning JPS", "jps", "8-never", "8-never jps", True

    def query(self, space, start, goal):
        path = super().query(space, start, goal)
        return None if path is None else pp.king_cells(path)


class PathplanningThetaStar(Pathplanning):
    """Theta* on cell centres; line of sight refuses blocked cells and squeezing past a corner."""

    name, planner, semantics, against = "pathplanning Theta*", "theta_star", "8-never", "theta* centres"

    def check(self, grid, path, ours, start, goal):
        """Every segment in line of sight, no corner squeezed past: the exact oracle of the tests."""
        from oracle import check_polyline

        if path is None:
            if ours.found:
                raise AssertionError(f"{self.name} found no path for {start}->{goal}, gridnav did")
            return "never"
        check_polyline(grid.blocked, np.asarray(path), start, goal, "never")
        return "never"


PEERS: list[Peer] = [PyAstar2d(), TcodStrict(), TcodLegacy(), PythonPathfinding(), Networkx(), SkimageMCP(),
                     PathplanningAStar(), PathplanningBidirectional(), PathplanningJPS(), PathplanningThetaStar(),
                     PathplanningGridAStar()]


# ---------------------------------------------------------------- checking
def corner_rule_of(grid: Grid, path: np.ndarray) -> str:
    """The weakest corner rule the path needs; raises if it is not a chain of free king moves."""
    path = np.asarray(path, dtype=np.int64)
    steps = np.diff(path, axis=0)
    if len(steps) and (np.abs(steps).max() != 1 or (np.abs(steps).sum(axis=1) == 0).any()):
        raise AssertionError("path is not a chain of single king moves")
    if grid.blocked[path[:, 0], path[:, 1]].any():
        raise AssertionError("path enters a blocked cell")
    diagonal = np.all(steps != 0, axis=1)
    frm, d = path[:-1][diagonal], steps[diagonal]
    a = grid.blocked[frm[:, 0] + d[:, 0], frm[:, 1]]
    b = grid.blocked[frm[:, 0], frm[:, 1] + d[:, 1]]
    if (a & b).any():
        return "always"
    if (a | b).any():
        return "one"
    return "never"


RULE_ORDER = {"never": 0, "one": 1, "always": 2}


def check_peer_path(peer: Peer, grid: Grid, path, ours, start, goal) -> str:
    """Raise if the peer's answer disagrees with gridnav's; return the corner rule its path used."""
    if path is None:
        if ours.found:
            raise AssertionError(f"{peer.name} found no path for {start}->{goal}, gridnav did")
        return "never"
    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if tuple(path[0]) != tuple(start) or tuple(path[-1]) != tuple(goal):
        raise AssertionError(f"{peer.name} path does not join {start} to {goal}")
    rule = corner_rule_of(grid, path)
    if peer.semantics == "4" and (np.abs(np.diff(path, axis=0)).sum(axis=1) != 1).any():
        raise AssertionError(f"{peer.name} made a diagonal move in a 4-neighbour search")
    allowed = "never" if peer.semantics in ("4", "8-never") else "always"
    if RULE_ORDER[rule] > RULE_ORDER[allowed]:
        raise AssertionError(f"{peer.name} path cuts a corner ({rule}) under {peer.semantics}")
    length = gridnav.geometry.path_length(path)
    if length < ours.length - 1e-9 * ours.length - 1e-9:
        raise AssertionError(f"{peer.name} path {length} is shorter than gridnav's optimum {ours.length}")
    if length > ours.length * (1 + peer.rel_tol) + 1e-9:
        raise AssertionError(f"{peer.name} path {length} exceeds gridnav's {ours.length} beyond {peer.rel_tol}")
    return rule


# ------------------------------------------------------------------- maps
def movingai_maps(data: Path, per_map: int, optima: dict | None = None):
    """(name, grid, queries) of every Moving AI map; ``optima[name]`` gets the published (length, tolerance)."""
    for scen in sorted(data.glob("*.scen")):
        scenarios = gridnav.load_scenarios(scen)
        grid = gridnav.load_map(scen.parent / Path(scenarios[0].map_name).name)
        # Spread the queries over the scenario list, which runs from short to long buckets.
        picks = np.linspace(0, len(scenarios) - 1, per_map).round().astype(int)
        queries = [(scenarios[i].start, scenarios[i].goal) for i in picks]
        if optima is not None:
            optima[scen.name.split(".")[0]] = [(scenarios[i].optimal_length, scenarios[i].length_tolerance) for i in picks]
        yield scen.name.split(".")[0], grid, queries


def generated_maps(sizes, per_map: int, seed: int = 2026):
    rng = np.random.default_rng(seed)
    for size in sizes:
        blocked = rng.random((size, size)) < 0.2
        grid = Grid(blocked)
        planner = Planner(grid)
        free = np.argwhere(~blocked)
        queries = []
        while len(queries) < per_map:
            a, b = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
            if abs(a[0] - b[0]) + abs(a[1] - b[1]) > size // 2 and planner.plan(a, b).found:
                queries.append((a, b))
        yield f"random-{size}x{size}-20pct", grid, queries


def maze(size: int, corridor: int, rng: np.random.Generator) -> np.ndarray:
    """A perfect maze (randomised depth-first search) with corridors ``corridor`` cells wide, walls 1 cell.

    Like the Moving AI ``maze512-W-*`` maps (corridor width W); the map is padded
    with walls to ``size`` x ``size``.
    """
    pitch = corridor + 1
    n = (size - 1) // pitch
    blocked = np.ones((size, size), dtype=bool)
    seen = np.zeros((n, n), dtype=bool)

    def carve(r: int, c: int) -> None:
        y, x = 1 + r * pitch, 1 + c * pitch
        blocked[y:y + corridor, x:x + corridor] = False

    stack = [(0, 0)]
    seen[0, 0] = True
    carve(0, 0)
    while stack:
        r, c = stack[-1]
        options = [(r + dr, c + dc) for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))
                   if 0 <= r + dr < n and 0 <= c + dc < n and not seen[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        nr, nc = options[rng.integers(len(options))]
        seen[nr, nc] = True
        carve(nr, nc)
        # open the wall between the two maze cells
        y0, x0 = 1 + min(r, nr) * pitch, 1 + min(c, nc) * pitch
        if nr != r:
            blocked[y0 + corridor, x0:x0 + corridor] = False
        else:
            blocked[y0:y0 + corridor, x0 + corridor] = False
        stack.append((nr, nc))
    return blocked


def maze_maps(widths, per_map: int, size: int = 512, seed: int = 2026):
    rng = np.random.default_rng(seed)
    for width in widths:
        blocked = maze(size, width, rng)
        grid = Grid(blocked)
        free = np.argwhere(~blocked)
        queries = []
        while len(queries) < per_map:
            a, b = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
            if abs(a[0] - b[0]) + abs(a[1] - b[1]) > size // 2:
                queries.append((a, b))
        yield f"maze-{size}-{width}-generated", grid, queries


# -------------------------------------------------------------------- run
def timed(call, repeats: int):
    """(fastest time, answer) of ``call()``: a query that takes microseconds is at the mercy of one
    scheduler tick, so it runs twice and, while the fastest run is short, up to ``repeats`` times
    back to back (twice, so that a first run stretched by another job's time slice does not
    pass for a long query)."""
    best, answer = math.inf, None
    for attempt in range(max(2, repeats)):
        began = time.perf_counter()
        result = call()
        elapsed = time.perf_counter() - began
        if elapsed < best:
            best, answer = elapsed, result
        if attempt >= 1 and best > REPEAT_BELOW_S:
            break
    return best, answer


def check_optima(peer: Peer, state, grid: Grid, queries, optima, answered) -> int:
    """Before timing: the peer's length of each query it answers against the published optimum."""
    checked = 0
    for qi in sorted(answered):
        (start, goal), (optimum, tolerance) = queries[qi], optima[qi]
        path = peer.query(state, start, goal)
        if path is None:
            raise AssertionError(f"{peer.name} found no path for {start}->{goal} (published optimum {optimum})")
        length = gridnav.geometry.path_length(path)
        if abs(length - optimum) > tolerance:
            raise AssertionError(f"{peer.name} length {length} for {start}->{goal}, published optimum {optimum}")
        checked += 1
    return checked


def run(maps, peers: list[Peer], repeats: int = 1, optima: dict | None = None) -> list[dict]:
    """Time every contender on every map's queries; ``optima[map]`` holds the published (optimum, tolerance)."""
    records = []
    for map_name, grid, queries in maps:
        cells = grid.rows * grid.cols
        active, states, skipped = [], {}, {}
        for peer in peers:
            why = peer.missing()
            if why is None and peer.max_cells is not None and cells > peer.max_cells:
                why = f"map has {cells} cells > {peer.max_cells} (too slow / too much memory)"
            if why is not None:
                skipped[peer.name] = why
                continue
            states[peer.name] = peer.prepare(grid)
            peer.query(states[peer.name], *queries[0])  # warm-up (its library loaded, first-call costs paid)
            active.append(peer)
        wanted = list(SEMANTICS) + [k for k in GRIDNAV if k not in SEMANTICS and any(p.gridnav == k for p in active)]
        planners = {k: Planner(grid, **GRIDNAV[k]) for k in wanted}
        for planner in planners.values():
            planner.plan(*queries[0])  # warm-up (compiled code is loaded, caches filled)
        contenders = [("gridnav " + k, k) for k in wanted] + [(p.name, p) for p in active]
        times: dict[str, dict[int, float]] = {name: {} for name, _ in contenders}
        # Slow peers answer a few queries spread over the buckets, not just the shortest.
        answered = {p.name: set(range(len(queries))) if p.max_queries is None else
                    set(np.linspace(0, len(queries) - 1, min(p.max_queries, len(queries))).round().astype(int).tolist())
                    for p in active}
        optima_checked = {p.name: check_optima(p, states[p.name], grid, queries, optima[map_name], answered[p.name])
                          for p in active if p.check_optima and optima and map_name in optima}
        expansions: dict[str, list[int]] = {"gridnav " + k: [] for k in wanted}
        rules: dict[str, set[str]] = {p.name: set() for p in active}
        natives: dict[str, list[float]] = {p.name: [] for p in active}
        lengths: dict[str, list[float]] = {p.name: [] for p in active}
        clears = {p.name: 0 for p in active}
        for qi, (start, goal) in enumerate(queries):
            answers = {}
            order = contenders[qi % len(contenders):] + contenders[: qi % len(contenders)]
            for name, who in order:
                if isinstance(who, Peer):
                    if qi not in answered[who.name]:
                        continue
                    # the answer and the compiled part of the fastest run
                    times[name][qi], (answers[name], native) = timed(
                        lambda: (who.query(states[who.name], start, goal), who.native_s), repeats)
                    if isinstance(who, TcodStrict):
                        clears[who.name] += 1
                    if native is not None:
                        natives[name].append(native)
                else:
                    times[name][qi], answers[name] = timed(lambda: planners[who].plan(start, goal), repeats)
            for k in wanted:
                expansions["gridnav " + k].append(answers["gridnav " + k].expanded)
            for peer in active:
                if peer.name in answers:
                    ours = answers["gridnav " + peer.gridnav]
                    rules[peer.name].add(peer.check(grid, answers[peer.name], ours, start, goal))
                    if answers[peer.name] is not None and ours.found and ours.length > 0:
                        lengths[peer.name].append(gridnav.geometry.path_length(answers[peer.name]) / ours.length)
        record = {"map": map_name, "shape": list(grid.shape), "queries": len(queries), "peers": {}}
        for name, who in contenders:
            median = statistics.median(times[name].values())
            if isinstance(who, str):
                e = expansions[name]
                entry = {"semantics": who, "options": GRIDNAV[who], "queries": len(times[name]), "median_s": median,
                         "median_expanded": statistics.median(e), "expansions_per_s": sum(e) / sum(times[name].values()),
                         "table": "peers" if who in SEMANTICS else "pathplanning"}
            else:
                ref = statistics.median(times["gridnav " + who.gridnav][qi] for qi in times[name])
                entry = {"semantics": who.semantics, "against": "gridnav " + who.gridnav, "queries": len(times[name]),
                         "median_s": median, "ratio_vs_gridnav": median / ref,
                         "corner_rules_seen": sorted(rules[name]), "table": who.table}
                if lengths[name]:
                    entry["median_length_ratio_vs_gridnav"] = statistics.median(lengths[name])
                    entry["min_length_ratio_vs_gridnav"] = min(lengths[name])
                    entry["max_length_ratio_vs_gridnav"] = max(lengths[name])
                if natives[name]:  # the peer's own report of its compiled search, on the fastest runs
                    entry["median_native_search_s"] = statistics.median(natives[name])
                    entry["median_native_share"] = statistics.median(n / times[name][qi] for n, qi in
                                                                     zip(natives[name], sorted(times[name])))
                if name in optima_checked:
                    entry["published_optima_checked"] = optima_checked[name]
                if isinstance(who, TcodStrict):
                    entry["clear_calls"] = clears[name]
            record["peers"][name] = entry
        for name, why in skipped.items():
            record["peers"][name] = {"skipped": why, "table": next(p.table for p in peers if p.name == name)}
        records.append(record)
        line = ", ".join(
            f"{n}: {v['median_s'] * 1e3:.3f} ms" + (f" ({v['ratio_vs_gridnav']:.1f}x)" if "ratio_vs_gridnav" in v else "")
            for n, v in record["peers"].items() if "median_s" in v
        )
        print(f"{map_name} {grid.rows}x{grid.cols}: {line}", flush=True)
    return records


def machine() -> dict:
    cpu = platform.processor()
    try:
        for text in Path("/proc/cpuinfo").read_text().splitlines():
            if text.startswith("model name"):
                cpu = text.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for pkg in ["gridnav", "numba", "numpy", "pyastar2d", "tcod", "pathfinding", "networkx", "scikit-image",
                "pathplanning"]:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(), "cpu": cpu, "cpus": os.cpu_count(),
        "python": platform.python_version(), "platform": platform.platform(),
        "load_average_start": list(os.getloadavg()), "versions": versions,
    }


def per_call(peers: list[Peer], sizes=(10, 512), laps: int = 7) -> list[dict]:
    """The cost of a trivial query, start next to goal, on an open square map of each size.

    Each peer of the pathplanning table and the gridnav contender it is timed against: a lap is a
    run of calls back to back (200 on the smallest map, 20 on the others), the contenders taking
    turns lap by lap (the order alternating); the figure is the median lap's CPU time per call
    (``time.process_time``: the other jobs of a loaded machine do not count), best lap beside it.
    """
    active = [p for p in peers if p.table == "pathplanning" and p.missing() is None]
    keys = [k for k in GRIDNAV if any(p.gridnav == k for p in active)]
    rows = []
    for size in sizes:
        grid = Grid(np.zeros((size, size), dtype=bool))
        start, goal = (0, 0), (0, 1)
        contenders = []
        for k in keys:
            planner = Planner(grid, **GRIDNAV[k])
            contenders.append(("gridnav " + k, lambda planner=planner: planner.plan(start, goal)))
        for p in active:
            state = p.prepare(grid)
            contenders.append((p.name, lambda p=p, state=state: p.query(state, start, goal)))
        calls = 200 if size == min(sizes) else 20
        for _, call in contenders:
            call()  # warm-up
        cpu: dict[str, list[float]] = {name: [] for name, _ in contenders}
        for lap in range(laps):
            for name, call in (contenders if lap % 2 == 0 else contenders[::-1]):
                began = time.process_time()
                for _ in range(calls):
                    call()
                cpu[name].append((time.process_time() - began) / calls)
        rows.append({"size": size, "start": list(start), "goal": list(goal), "laps": laps, "calls_per_lap": calls,
                     "median_cpu_s": {n: statistics.median(v) for n, v in cpu.items()},
                     "best_cpu_s": {n: min(v) for n, v in cpu.items()},
                     "against": {p.name: "gridnav " + p.gridnav for p in active}})
        print(f"per call, open {size}x{size}: " + ", ".join(
            f"{n} {statistics.median(v) * 1e6:.1f} us" for n, v in cpu.items()), flush=True)
    return rows


def table_names(records: list[dict], table: str) -> list[str]:
    """The columns of one results table: its peers, after the gridnav contenders they are timed against."""
    peers, ours = [], []
    for rec in records:
        for n, v in rec["peers"].items():
            if v.get("table") == table and "median_expanded" not in v and n not in peers:
                peers.append(n)
    for rec in records:
        for n, v in rec["peers"].items():
            wanted = v.get("table") == table or any(rec["peers"][p].get("against") == n for p in peers if p in rec["peers"])
            if "median_expanded" in v and wanted and n not in ours:
                ours.append(n)
    return ours + peers


def markdown_table(records: list[dict], names: list[str]) -> list[str]:
    out = ["| map | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for rec in records:
        cells = []
        for n in names:
            v = rec["peers"].get(n)
            if v is None or "skipped" in v:
                cells.append("skipped")
            elif "ratio_vs_gridnav" in v:
                text = f"{v['median_s'] * 1e3:.3f} ({v['ratio_vs_gridnav']:.1f}x"
                if "median_length_ratio_vs_gridnav" in v and v["median_length_ratio_vs_gridnav"] != 1.0:
                    text += f"; length {v['median_length_ratio_vs_gridnav']:.4f}"
                cells.append(text + ")")
            else:
                cells.append(f"{v['median_s'] * 1e3:.3f} ({v['expansions_per_s'] / 1e6:.1f} M exp/s)")
        out.append(f"| {rec['map']} {rec['shape'][0]}x{rec['shape'][1]} | " + " | ".join(cells) + " |")
    return out


def markdown(meta: dict, records: list[dict], calls: list[dict] | None = None) -> str:
    out = [
        f"Median time per query (ms) and ratio to gridnav under the same semantics; "
        f"{meta['cpu']}, {meta['cpus']} CPUs (load average {meta['load_average_start'][0]:.1f} "
        f"at start, {meta['load_average_end'][0]:.1f} at end), Python {meta['python']}, {meta['date']}. "
        f"Each query runs twice, the faster run counting; under {REPEAT_BELOW_S * 1e3:g} ms, the fastest of "
        f"{max(2, meta['repeats'])} back-to-back runs.",
        "",
        *markdown_table(records, table_names(records, "peers")),
    ]
    names = table_names(records, "pathplanning")
    if names:
        version = meta["versions"].get("pathplanning")
        out += ["", f"## pathplanning {version}, algorithm by algorithm", "",
                "Each pathplanning planner beside the gridnav planner it is timed against (in brackets: its median "
                "over gridnav's on the same queries). A* and bidirectional A* on the graph of the Moving AI rule "
                "(diagonals only with both side cells free) with the octile heuristic, JPS and Theta* on its grid "
                "(they never cut corners), and A* on its own graph of the grid, which cuts corners (against "
                "gridnav 8-always). A*, bidirectional A* and JPS lengths are checked against the published "
                "optima before timing; Theta* paths by the exact line-of-sight oracle of the tests, and "
                "`length` is the median of its length over gridnav's Theta* (cell centres, no corner cutting), "
                "shown where it is not 1.", "",
                *markdown_table(records, names)]
    if calls:
        out += ["", "## Per call: a trivial query, start next to goal", "",
                "CPU time per call in microseconds on an open square map, start (0, 0), goal (0, 1): the median "
                "lap (best lap in brackets), the contenders taking turns lap by lap.", "",
                "| map | " + " | ".join(calls[0]["median_cpu_s"]) + " |", "|---|" + "---|" * len(calls[0]["median_cpu_s"])]
        for row in calls:
            cells = []
            for n, v in row["median_cpu_s"].items():
                text = f"{v * 1e6:.1f} (best {row['best_cpu_s'][n] * 1e6:.1f})"
                if n in row["against"]:
                    text += f", {v / row['median_cpu_s'][row['against'][n]]:.0f}x"
                cells.append(text)
            out.append(f"| open {row['size']}x{row['size']} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=Path(os.environ.get("GRIDNAV_DATA", HERE.parent.parent / "shared" / "data")) / "movingai")
    parser.add_argument("--queries", type=int, default=12, help="queries per map")
    parser.add_argument("--sizes", type=int, nargs="*", default=[1024, 2048], help="generated square maps")
    parser.add_argument("--mazes", type=int, nargs="*", default=[8],
                        help="corridor widths of generated 512x512 mazes (like Moving AI's maze512-W)")
    parser.add_argument("--maps", nargs="*", default=None, help="only the maps of these names")
    parser.add_argument("--peers", nargs="*", default=None,
                        help="only the peers whose name starts with one of these (gridnav runs anyway)")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--name", default="peers", help="the results' file name, without .json / .md")
    parser.add_argument("--repeats", type=int, default=5,
                        help=f"runs of a query shorter than {REPEAT_BELOW_S * 1e3:g} ms; the fastest counts")
    parser.add_argument("--no-per-call", action="store_true", help="skip the per-call figures")
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        print(f"error: Moving AI folder {args.data} not found; pass --data or set GRIDNAV_DATA", file=sys.stderr)
        return 2
    meta = machine()
    meta["repeats"] = max(1, args.repeats)
    meta["command"] = " ".join(["bench/peers.py", *(sys.argv[1:] if argv is None else argv)])
    peers = [p for p in PEERS if args.peers is None or any(p.name.startswith(x) for x in args.peers)]
    if pp.peer_version() is None:
        print("pathplanning>=0.2 is not importable (pip install -e '.[bench]'): its columns are skipped")
        meta["pathplanning_cell_check"] = None
    else:
        meta["pathplanning_cell_check"] = pp.cell_check()  # asserts inside: cell order and corner rules
    optima: dict = {}
    maps = [*movingai_maps(args.data, args.queries, optima), *generated_maps(args.sizes, args.queries),
            *maze_maps(args.mazes, args.queries)]
    maps = [m for m in maps if args.maps is None or m[0] in args.maps]
    records = run(maps, peers, repeats=max(1, args.repeats), optima=optima)
    calls = None if args.no_per_call else per_call(peers)
    meta["load_average_end"] = list(os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    from gridnav.io.atomic import atomic_write_text

    text = markdown(meta, records, calls)
    atomic_write_text(args.out / f"{args.name}.json",
                      json.dumps({"machine": meta, "maps": records, "per_call": calls}, indent=1) + "\n")
    atomic_write_text(args.out / f"{args.name}.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
