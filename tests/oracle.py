"""Independent oracles for the tests, written without gridnav's own tables.

The move rules are spelled out again here on purpose: if gridnav's neighbourhood
or corner-rule table were wrong, a test that reused it could not notice.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

ROOT2 = math.sqrt(2.0)


def moves(blocked: np.ndarray, neighborhood: int, corner_cutting: str):
    """Yield every legal move ``(r, c, r2, c2, step_length)`` of the grid."""
    rows, cols = blocked.shape
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    if dr == 0 and dc == 0:
                        continue
                    diagonal = dr != 0 and dc != 0
                    if diagonal and neighborhood == 4:
                        continue
                    r2, c2 = r + dr, c + dc
                    if not (0 <= r2 < rows and 0 <= c2 < cols) or blocked[r2, c2]:
                        continue
                    if diagonal:
                        free_sides = int(not blocked[r + dr, c]) + int(not blocked[r, c + dc])
                        if corner_cutting == "never" and free_sides < 2:
                            continue
                        if corner_cutting == "one" and free_sides < 1:
                            continue
                    yield r, c, r2, c2, (ROOT2 if diagonal else 1.0)


def move_graph(blocked, neighborhood, corner_cutting, cost=None, unit=False) -> csr_matrix:
    """The directed graph of legal moves; an edge into v weighs step x cost[v] (1 if ``unit``)."""
    rows, cols = blocked.shape
    src, dst, weight = [], [], []
    for r, c, r2, c2, step in moves(blocked, neighborhood, corner_cutting):
        src.append(r * cols + c)
        dst.append(r2 * cols + c2)
        if unit:
            weight.append(1.0)
        else:
            weight.append(step * (1.0 if cost is None else float(cost[r2, c2])))
    n = rows * cols
    return csr_matrix((weight, (src, dst)), shape=(n, n))


def distances_from(blocked, source, neighborhood, corner_cutting, cost=None, unit=False) -> np.ndarray:
    """Shortest distance from ``source`` to every cell (inf where unreachable), grid-shaped."""
    graph = move_graph(blocked, neighborhood, corner_cutting, cost, unit)
    rows, cols = blocked.shape
    d = csgraph_dijkstra(graph, directed=True, indices=source[0] * cols + source[1])
    return d.reshape(rows, cols)


def distances_to(blocked, target, neighborhood, corner_cutting, cost=None) -> np.ndarray:
    """Shortest distance from every cell to ``target`` (inf where it cannot reach it)."""
    graph = move_graph(blocked, neighborhood, corner_cutting, cost).T.tocsr()
    rows, cols = blocked.shape
    d = csgraph_dijkstra(graph, directed=True, indices=target[0] * cols + target[1])
    return d.reshape(rows, cols)


def check_path(blocked, path, start, goal, neighborhood, corner_cutting, cost=None) -> float:
    """Assert that ``path`` is a legal walk from start to goal; return its cost."""
    path = np.asarray(path)
    assert path.ndim == 2 and path.shape[1] == 2, path.shape
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    legal = {(r, c, r2, c2): step for r, c, r2, c2, step in moves(blocked, neighborhood, corner_cutting)}
    total = 0.0
    for (r, c), (r2, c2) in zip(path[:-1].tolist(), path[1:].tolist()):
        step = legal.get((r, c, r2, c2))
        assert step is not None, f"illegal move ({r}, {c}) -> ({r2}, {c2})"
        total += step * (1.0 if cost is None else float(cost[r2, c2]))
    return total
