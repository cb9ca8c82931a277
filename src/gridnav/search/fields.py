"""Distance fields by multi-source Dijkstra: the reference implementation.

Every source enters the open list with G = 0, in the order given; the open
list pops the lowest G (compared on the quantum of :mod:`gridnav.tiebreak`),
then the entry inserted first; a closed cell is never reopened; a cell's G and
nearest source change only on a strictly smaller G. A move into cell ``v``
costs ``step * cost[v]`` (the contract's rule), so on a cost map the two
directions differ:

* ``"to_sources"``: ``field[c]`` is the least cost of a path *from* ``c`` to a
  source. The search runs on the reversed moves: a cell ``u`` reached from
  ``x`` (a legal move ``u -> x``) gets ``G(x) + step * cost[x]``.
* ``"from_sources"``: ``field[c]`` is the least cost of a path from a source
  *to* ``c``: ``G(x) + step * cost[u]``, the plain forward search.

A move and its reverse are legal together (the same two side cells decide a
diagonal), so both directions walk the same moves. Cells that would get a G
above ``max_cost`` are never opened.
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np

from ..grid import Cell, Grid
from ..neighborhoods import neighbor_offsets
from ..tiebreak import field_key_scale, priority_key
from ._common import legal_moves

__all__ = ["FIELD_DIRECTIONS", "dijkstra_field"]

# Direction -> what field[c] is. Read by the docs, the CLI help and the checks.
FIELD_DIRECTIONS: dict[str, str] = {
    "to_sources": "least cost of a path from the cell to its nearest source (a navigation function)",
    "from_sources": "least cost of a path from the nearest source to the cell",
}


def dijkstra_field(grid: Grid, sources: tuple[Cell, ...], neighborhood: int, corner_cutting: str,
                   direction: str, max_cost: float | None) -> tuple[np.ndarray, np.ndarray]:
    """``(field, nearest)`` for free, in-bounds, distinct ``sources``; see the module docstring.

    ``field`` is float64, ``inf`` where no source is within reach (or within
    ``max_cost``); ``nearest`` is int64, the position in ``sources`` of the
    source the cell's value comes from, -1 where the field is ``inf``.
    """
    blocked = grid.blocked
    cost = grid.cost
    offsets = neighbor_offsets(neighborhood)
    to_sources = direction == "to_sources"
    limit = math.inf if max_cost is None else max_cost
    scale = field_key_scale(grid)  # the quantum of the keys, as the kernels'
    g: dict[Cell, float] = {}
    nearest: dict[Cell, int] = {}
    closed: set[Cell] = set()
    insertion = itertools.count()
    open_list = []
    # 1) Every source enters the open list with G = 0.
    for i, s in enumerate(sources):
        g[s], nearest[s] = 0.0, i
        open_list.append((priority_key(0.0, scale), next(insertion), s))
    while open_list:
        # 2) Take the lowest G; an entry of a closed cell is stale.
        _, _, node = heapq.heappop(open_list)
        if node in closed:
            continue
        closed.add(node)
        # 3) Relax every legal neighbour: the cost of the move between them in the field's direction.
        leave = 1.0 if cost is None else float(cost[node])
        for cell, step in legal_moves(blocked, node, offsets, corner_cutting):
            if cell in closed:
                continue
            new_g = g[node] + step * (leave if to_sources else (1.0 if cost is None else float(cost[cell])))
            if new_g > limit or (cell in g and new_g >= g[cell]):
                continue
            g[cell], nearest[cell] = new_g, nearest[node]
            heapq.heappush(open_list, (priority_key(new_g, scale), next(insertion), cell))
    field = np.full(grid.shape, np.inf)
    near = np.full(grid.shape, -1, dtype=np.int64)
    for cell, value in g.items():
        field[cell] = value
        near[cell] = nearest[cell]
    return field, near
