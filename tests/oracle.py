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


# ------------------------------------------------------------------ any-angle: exact geometry
# Points in doubled integer coordinates: cell (r, c) is the open square (2r, 2r + 2) x (2c, 2c + 2),
# a cell centre (r, c) is the point (2r + 1, 2c + 1), a grid corner (i, j) the point (2i, 2j).

def doubled(node, nodes):
    """A node as a point in doubled coordinates."""
    return (2 * node[0] + 1, 2 * node[1] + 1) if nodes == "centers" else (2 * node[0], 2 * node[1])


def _is_blocked(blocked, r, c):
    rows, cols = blocked.shape
    return not (0 <= r < rows and 0 <= c < cols) or bool(blocked[r, c])


def _pinch(blocked, i, j):
    """Two diagonally opposite cells around corner (i, j) are blocked (off-map counts as blocked)."""
    nw, ne = _is_blocked(blocked, i - 1, j - 1), _is_blocked(blocked, i - 1, j)
    sw, se = _is_blocked(blocked, i, j - 1), _is_blocked(blocked, i, j)
    return (nw and se) or (ne and sw)


def sees(blocked, p, q, pinch_ok=False):
    """Whether the closed segment p -> q (doubled points) lies in the free space under the any-angle rule.

    Free space: the closed free cells, less the edges with blocked cells on both sides and (unless
    ``pinch_ok``) the points where two blocked cells touch diagonally. Tested by separating axes
    on every cell near the segment, not by walking it.
    """
    (pr, pc), (qr, qc) = p, q
    if (pr, pc) == (qr, qc):
        return True
    dr, dc = qr - pr, qc - pc
    # 1) No blocked open square meets the segment (cells around the bounding box, off-map ones too).
    r_lo, r_hi = min(pr, qr) // 2 - 1, max(pr, qr) // 2 + 1
    c_lo, c_hi = min(pc, qc) // 2 - 1, max(pc, qc) // 2 + 1
    rr, cc = np.meshgrid(np.arange(r_lo, r_hi + 1), np.arange(c_lo, c_hi + 1), indexing="ij")
    rr, cc = rr.ravel(), cc.ravel()
    rows, cols = blocked.shape
    on = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
    bad = ~on
    bad[on] = blocked[rr[on], cc[on]]
    rr, cc = rr[bad], cc[bad]
    overlap = (max(pr, qr) > 2 * rr) & (min(pr, qr) < 2 * rr + 2) & (max(pc, qc) > 2 * cc) & (min(pc, qc) < 2 * cc + 2)
    side = [dr * (2 * cc + y - pc) - dc * (2 * rr + x - pr) for x in (0, 2) for y in (0, 2)]
    lo = np.minimum.reduce(side)
    hi = np.maximum.reduce(side)
    if np.any(overlap & (lo < 0) & (hi > 0)):
        return False
    # 2) Along a grid line: every unit edge needs a free cell beside it.
    if dr == 0 and pr % 2 == 0:
        i = pr // 2
        for c in range(min(pc, qc) // 2, max(pc, qc) // 2):
            if _is_blocked(blocked, i - 1, c) and _is_blocked(blocked, i, c):
                return False
    if dc == 0 and pc % 2 == 0:
        j = pc // 2
        for r in range(min(pr, qr) // 2, max(pr, qr) // 2):
            if _is_blocked(blocked, r, j - 1) and _is_blocked(blocked, r, j):
                return False
    # 3) No pinch point strictly inside the segment.
    if not pinch_ok:
        k = math.gcd(abs(dr), abs(dc))
        for s in range(1, k):
            xr, xc = pr + dr * s // k, pc + dc * s // k
            if xr % 2 == 0 and xc % 2 == 0 and _pinch(blocked, xr // 2, xc // 2):
                return False
    return True


def shortest_any_angle(blocked, start, goal, nodes="corners", pinch_ok=False) -> float:
    """The exact Euclidean shortest path length (in cells) between two nodes in the free space of :func:`sees`.

    A shortest path bends only at obstacle corners that stick into the free space (a corner
    with exactly one blocked cell around it; with ``pinch_ok`` also a corner where two blocked
    cells touch diagonally), so Dijkstra on the visibility graph over those corners plus the
    two ends is exact. Edges are kept only where the segment is tangent to the obstacle at each
    corner end (a segment that would cut into the corner's blocked cell is never on a shortest
    path). inf when the goal cannot be reached.
    """
    import heapq

    blocked = np.asarray(blocked, dtype=bool)
    rows, cols = blocked.shape
    s, t = doubled(start, nodes), doubled(goal, nodes)
    if s == t:
        return 0.0
    candidates = {}  # doubled point -> the quadrants (sign pairs) of its blocked cells
    for i in range(rows + 1):
        for j in range(cols + 1):
            quads = [(qr, qc) for qr, qc, r, c in ((-1, -1, i - 1, j - 1), (-1, 1, i - 1, j), (1, -1, i, j - 1),
                                                   (1, 1, i, j)) if _is_blocked(blocked, r, c)]
            if len(quads) == 1 or (pinch_ok and len(quads) == 2 and quads[0][0] != quads[1][0] and quads[0][1] != quads[1][1]):
                candidates[(2 * i, 2 * j)] = quads
    points = [s, t] + [p for p in candidates if p not in (s, t)]

    def tangent(p, d):
        for qr, qc in candidates.get(p, ()):
            if d[0] * qr > 0 and d[1] * qc > 0 or d[0] * qr < 0 and d[1] * qc < 0:
                return False  # the line through p cuts into that blocked quadrant
        return True

    dist = {s: 0.0}
    done = set()
    heap = [(0.0, s)]
    while heap:
        d, p = heapq.heappop(heap)
        if p in done:
            continue
        if p == t:
            return d
        done.add(p)
        for q in points:
            if q in done:
                continue
            v = (q[0] - p[0], q[1] - p[1])
            if not (tangent(p, v) or p == s) or not (tangent(q, v) or q == t):
                continue
            nd = d + math.hypot(v[0], v[1]) / 2
            if nd < dist.get(q, math.inf) and sees(blocked, p, q, pinch_ok):
                dist[q] = nd
                heapq.heappush(heap, (nd, q))
    return math.inf


def check_corner_polyline(blocked, path, start, goal, cost=None) -> float:
    """Assert that ``path`` is a polyline of grid corners from start to goal under the any-angle rule; return its cost.

    Every segment lies in the free space of :func:`sees`; no turning point is a pinch point.
    A segment's cost is its length inside each cell times that cell's cost (through the open
    squares); along a grid line each unit edge costs the cheaper free cell beside it.
    """
    from fractions import Fraction

    path = np.asarray(path)
    assert path.ndim == 2 and path.shape[1] == 2, path.shape
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    rows, cols = blocked.shape
    assert ((path >= 0) & (path <= [rows, cols])).all(), path
    for i, j in path[1:-1].tolist():
        assert not _pinch(blocked, i, j), f"the path turns at a pinch point ({i}, {j})"
    total = 0.0
    half = Fraction(1, 2)
    for a, b in zip(path[:-1].tolist(), path[1:].tolist()):
        assert sees(blocked, doubled(a, "corners"), doubled(b, "corners")), f"segment {a} -> {b} leaves the free space"
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        if cost is None:
            total += length
        elif a[0] == b[0] or a[1] == b[1]:
            for k in range(int(round(length))):
                if a[0] == b[0]:
                    c = min(a[1], b[1]) + k
                    sides = [(a[0] - 1, c), (a[0], c)]
                else:
                    r = min(a[0], b[0]) + k
                    sides = [(r, a[1] - 1), (r, a[1])]
                total += min(float(cost[x]) for x in sides if not _is_blocked(blocked, *x))
        else:
            inside = segment_cells_exact((Fraction(a[0]) - half, Fraction(a[1]) - half),
                                         (Fraction(b[0]) - half, Fraction(b[1]) - half))
            for (r, c), share in inside.items():
                total += float(share) * length * float(cost[r, c])
    return total
