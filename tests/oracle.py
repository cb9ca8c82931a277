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


def _open_interval(p0, d, lo, hi):
    """The parameters t (a Fraction interval, possibly empty) with lo < p0 + t*d < hi."""
    from fractions import Fraction

    if d == 0:
        return (Fraction(0), Fraction(1)) if lo < p0 < hi else None
    t1, t2 = (lo - p0) / d, (hi - p0) / d
    return (min(t1, t2), max(t1, t2))


def segment_cells_exact(a, b):
    """Cells whose open square the segment between centre points ``a`` and ``b`` meets, with the t-length inside.

    Cell ``(r, c)`` is the open square (r - 1/2, r + 1/2) x (c - 1/2, c + 1/2);
    computed with Fractions, no shared code with gridnav.geometry.
    """
    from fractions import Fraction

    r0, c0 = Fraction(a[0]), Fraction(a[1])
    r1, c1 = Fraction(b[0]), Fraction(b[1])
    dr, dc = r1 - r0, c1 - c0
    half = Fraction(1, 2)
    out = {}
    for r in range(math.floor(min(r0, r1)) - 1, math.ceil(max(r0, r1)) + 2):
        for c in range(math.floor(min(c0, c1)) - 1, math.ceil(max(c0, c1)) + 2):
            ir = _open_interval(r0, dr, r - half, r + half)
            ic = _open_interval(c0, dc, c - half, c + half)
            if ir is None or ic is None:
                continue
            lo, hi = max(ir[0], ic[0], Fraction(0)), min(ir[1], ic[1], Fraction(1))
            if lo < hi:
                out[(r, c)] = hi - lo
    return out


def check_polyline(blocked, path, start, goal, corner_cutting, cost=None) -> float:
    """Assert that ``path`` is a polyline of cell centres from start to goal in line of sight; return its cost.

    Every cell whose open square a segment meets is on the map and free; where a
    segment passes through a corner point between two cells it enters, the two
    other cells at that corner follow the corner rule. A segment's cost is its
    length inside each cell times that cell's cost.
    """
    from fractions import Fraction

    path = np.asarray(path)
    assert path.ndim == 2 and path.shape[1] == 2, path.shape
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    rows, cols = blocked.shape
    total = 0.0
    for a, b in zip(path[:-1].tolist(), path[1:].tolist()):
        inside = segment_cells_exact(a, b)
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        for (r, c), share in inside.items():
            assert 0 <= r < rows and 0 <= c < cols and not blocked[r, c], f"segment {a} -> {b} enters ({r}, {c})"
            total += float(share) * length * (1.0 if cost is None else float(cost[r, c]))
        # Corner points on the segment: the cells not entered around such a point are its side cells.
        steps = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
        for k in range(1, 2 * int(steps) + 1):
            t = Fraction(k, 2 * int(steps))
            pr, pc = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
            if pr.denominator == 2 and pc.denominator == 2:  # a corner point
                around = [(int(pr - Fraction(1, 2)) + i, int(pc - Fraction(1, 2)) + j) for i in (0, 1) for j in (0, 1)]
                sides = [cell for cell in around if cell not in inside]
                if len(sides) == 2:
                    free = sum(0 <= r < rows and 0 <= c < cols and not blocked[r, c] for r, c in sides)
                    need = {"never": 2, "one": 1, "always": 0}[corner_cutting]
                    assert free >= need, f"segment {a} -> {b} squeezes past a corner at ({pr}, {pc})"
    return total


def is_legal_walk(blocked, path, start, goal, neighborhood, corner_cutting) -> bool:
    """Whether ``path`` is a legal walk from start to goal, checked with array operations.

    The rules of :func:`moves` for long paths on big maps (``check_path`` lists
    every move of the map first): each step is one of the 4 or 8 king moves onto
    a free cell of the map, and a diagonal step has both side cells free
    (``"never"``), at least one (``"one"``) or no condition (``"always"``).
    """
    blocked = np.asarray(blocked, dtype=bool)
    path = np.asarray(path)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        return False
    if tuple(path[0]) != tuple(start) or tuple(path[-1]) != tuple(goal):
        return False
    rows, cols = blocked.shape
    r, c = path[:, 0], path[:, 1]
    if r.min() < 0 or c.min() < 0 or r.max() >= rows or c.max() >= cols or blocked[r, c].any():
        return False
    dr, dc = np.diff(r), np.diff(c)
    if (np.abs(dr) > 1).any() or (np.abs(dc) > 1).any() or ((dr == 0) & (dc == 0)).any():
        return False
    diagonal = (dr != 0) & (dc != 0)
    if neighborhood == 4:
        return not diagonal.any()
    r0, c0 = r[:-1][diagonal], c[:-1][diagonal]
    free_sides = (~blocked[r0 + dr[diagonal], c0]).astype(int) + (~blocked[r0, c0 + dc[diagonal]]).astype(int)
    need = {"never": 2, "one": 1, "always": 0}[corner_cutting]
    return bool((free_sides >= need).all())
