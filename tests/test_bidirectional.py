"""Bidirectional A*: optimal on every Moving AI scenario of the shared data, and on problems built to trap a naive stop."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gridnav
from gridnav import Planner, load_map, load_scenarios
from gridnav.backends import numba_available

from conftest import MOVINGAI_ALL, MOVINGAI_STRIDE, movingai_sample, published_tolerance, require_shared_data
from oracle import check_path, distances_from
from test_numba_movingai import EXPECTED_SCENARIOS, _check_moves


@pytest.mark.slow
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_bidirectional_astar_meets_every_published_optimal_length():
    checked = total = 0
    for scen in sorted(require_shared_data("movingai").glob("*.scen")):
        scenarios = load_scenarios(scen)
        grid = load_map(scen.parent / Path(scenarios[0].map_name).name)
        planner = Planner(grid, algorithm="bidirectional_astar", heuristic="octile", neighborhood=8,
                          corner_cutting="never", backend="numba")
        total += len(scenarios)
        for s in movingai_sample(scenarios):  # every 10th and the longest; all with GRIDNAV_MOVINGAI=all
            result = planner.plan(s.start, s.goal)
            where = f"{scen.name} line {s.line}: {s.start} -> {s.goal}"
            assert result.found, where
            assert abs(result.length - s.optimal_length) <= published_tolerance(s), (where, result.length, s.optimal_length)
            _check_moves(grid, result.path)
            checked += 1
    assert total == EXPECTED_SCENARIOS
    assert checked == EXPECTED_SCENARIOS if MOVINGAI_ALL else checked >= EXPECTED_SCENARIOS // MOVINGAI_STRIDE


@pytest.mark.parametrize("backend", ["python"] + (["numba"] if numba_available() else []))
def test_the_first_meeting_is_not_taken_for_the_answer(backend):
    """Two fronts meet first on a cheap-looking detour; the stopping rule keeps searching until mu is proven."""
    rng = np.random.default_rng(2)
    worse = 0
    for _ in range(60):
        blocked = rng.random((18, 18)) < 0.3
        cost = 1.0 + 3.0 * (rng.random((18, 18)) < 0.3)
        blocked[0, 0] = blocked[17, 17] = False
        grid = gridnav.Grid(blocked, cost)
        dist = distances_from(blocked, (0, 0), 8, "never", cost)
        result = gridnav.plan(grid, (0, 0), (17, 17), algorithm="bidirectional_astar", backend=backend)
        if not np.isfinite(dist[17, 17]):
            assert not result
            continue
        assert check_path(blocked, result.path, (0, 0), (17, 17), 8, "never", cost) == pytest.approx(dist[17, 17])
        first = first_meeting_cost(grid)
        worse += first > dist[17, 17] + 1e-9
    assert worse > 0  # the naive rule would have been wrong on some of these maps


def first_meeting_cost(grid):
    """What the naive rule returns: alternate two Dijkstra searches, stop when one closes a cell the other closed."""
    import heapq

    from oracle import moves

    blocked, cost = grid.blocked, grid.cost
    out: dict = {}
    back: dict = {}
    for r, c, r2, c2, step in moves(blocked, 8, "never"):
        out.setdefault((r, c), []).append(((r2, c2), step * cost[r2, c2]))
        back.setdefault((r2, c2), []).append(((r, c), step * cost[r2, c2]))
    ends = ((0, 0), (17, 17))
    g = [{ends[0]: 0.0}, {ends[1]: 0.0}]
    heaps = [[(0.0, ends[0])], [(0.0, ends[1])]]
    closed = [set(), set()]
    side = 0
    while heaps[0] and heaps[1]:
        d, node = heapq.heappop(heaps[side])
        if node not in closed[side]:
            closed[side].add(node)
            if node in closed[1 - side]:
                return g[0][node] + g[1][node]
            for nxt, w in (out if side == 0 else back).get(node, []):
                if d + w < g[side].get(nxt, np.inf):
                    g[side][nxt] = d + w
                    heapq.heappush(heaps[side], (d + w, nxt))
        side = 1 - side
    return np.inf
