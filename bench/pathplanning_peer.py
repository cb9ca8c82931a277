"""pathplanning (PyPI ``pathplanning``, a C++ search behind ctypes) as a peer: its version check and its grid rules.

``bench/hybrid_astar.py`` drives its Hybrid A*, ``bench/peers.py`` its grid A*, bidirectional A*,
JPS and Theta*; both need version 0.2 or later (:func:`peer_version`).

* **Cells.** pathplanning names a cell ``(x, y)`` and reads ``occupancy[y, x]``: gridnav's cell
  ``(row, col)`` is its ``(col, row)``, over the blocked array as it is. (The flip in
  ``hybrid_astar.py`` is for poses in metres, whose ``y`` grows upwards; cells are not flipped.)
  :func:`cell_check` proves the order on a known query.
* **Corner rule.** The graph it makes of a grid (``NativeGraph.from_grid``, which its
  ``Grid2DSearchSpace`` hands to A* and bidirectional A*) joins every two free king neighbours:
  it cuts corners, even between two blocked cells that touch at a corner. :class:`MovingAISpace`
  gives those two planners the graph of the Moving AI rule instead (a diagonal only with both
  side cells free), as CSR arrays of its ``NativeGraph.from_csr``. Its JPS and Theta* read the
  grid itself and never cut a corner (its registry says so; :func:`cell_check` shows it).
* **Heuristic.** On a graph given as CSR arrays it takes the heuristic as one value per node,
  asked of the space on every query (``native_heuristic_values(goal)``):
  :class:`MovingAISpace` returns the octile distance, a NumPy pass over every cell per query
  (part of its per-query cost, timed). On its own grid graph it computes the Euclidean distance
  in C++.
"""

from __future__ import annotations

import math
from importlib import metadata

import numpy as np

MIN_VERSION = (0, 2)
SQRT2 = math.sqrt(2.0)
# pathplanning's own order of the 8 king moves of a grid, (dx, dy)
MOTIONS = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))


def peer_version() -> str | None:
    """pathplanning's version when it is importable and at least 0.2, else None."""
    try:
        import pathplanning  # noqa: F401
        version = metadata.version("pathplanning")
    except ImportError:
        return None
    return version if tuple(int(p) for p in version.split(".")[:2]) >= MIN_VERSION else None


def moving_ai_csr(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR arrays (indptr, indices, weights) of the 8-neighbour graph under the Moving AI rule.

    Node ``r * cols + c`` is cell ``(r, c)`` (every cell is a node; a blocked one has no edges).
    A unit move costs 1 and a diagonal sqrt(2), allowed only where both side cells are free.
    """
    blocked = np.asarray(blocked, dtype=bool)
    rows, cols = blocked.shape
    free = np.zeros((rows + 2, cols + 2), dtype=bool)
    free[1:-1, 1:-1] = ~blocked

    def shifted(dr: int, dc: int) -> np.ndarray:
        return free[1 + dr: rows + 1 + dr, 1 + dc: cols + 1 + dc]

    moves = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
    here = shifted(0, 0)
    legal = np.stack([here & shifted(dr, dc) & (True if dr == 0 or dc == 0 else shifted(dr, 0) & shifted(0, dc))
                      for dr, dc in moves], axis=-1).reshape(rows * cols, len(moves))
    offsets = np.array([dr * cols + dc for dr, dc in moves], dtype=np.int64)
    costs = np.array([SQRT2 if dr and dc else 1.0 for dr, dc in moves])
    ids = np.arange(rows * cols, dtype=np.int64)
    indptr = np.concatenate([[0], np.cumsum(legal.sum(axis=1))]).astype(np.int64)
    indices = (ids[:, None] + offsets[None, :])[legal]
    weights = np.broadcast_to(costs, legal.shape)[legal]
    return indptr, indices, weights


class MovingAISpace:
    """A graph for pathplanning's A* and bidirectional A*: the Moving AI rule, the octile heuristic.

    Its planners call ``to_native_graph()`` on every query: the native graph is built once, here,
    and handed back each time. A node is the integer ``r * cols + c``; ``native_heuristic_values``
    gives the octile distance of every node to the goal node.
    """

    def __init__(self, blocked: np.ndarray):
        from pathplanning.native import NativeGraph

        self.y_range, self.x_range = np.asarray(blocked).shape
        self.graph = NativeGraph.from_csr(*moving_ai_csr(blocked))
        ids = np.arange(self.y_range * self.x_range)
        self._rows, self._cols = (ids // self.x_range).astype(np.float64), (ids % self.x_range).astype(np.float64)

    def to_native_graph(self):
        return self.graph

    def native_heuristic_values(self, goal: int) -> np.ndarray:
        dr = np.abs(self._rows - goal // self.x_range)
        dc = np.abs(self._cols - goal % self.x_range)
        return dr + dc + (SQRT2 - 2.0) * np.minimum(dr, dc)

    def node(self, cell) -> int:
        return int(cell[0]) * self.x_range + int(cell[1])

    def cells(self, path) -> np.ndarray:
        """Its path of node ids as (row, col) cells."""
        ids = np.asarray(path, dtype=np.int64).reshape(-1)
        return np.column_stack([ids // self.x_range, ids % self.x_range])


def grid_space(blocked: np.ndarray):
    """Its ``Grid2DSearchSpace`` of the map (8 king moves; JPS and Theta* read the grid from it)."""
    from pathplanning.spaces.grid2d import Grid2DSearchSpace

    rows, cols = np.asarray(blocked).shape
    return Grid2DSearchSpace(width=cols, height=rows, occupancy=np.asarray(blocked, dtype=bool))


def native_grid(blocked: np.ndarray):
    """Its own graph of the map (corners cut), with the Euclidean heuristic computed in C++."""
    from pathplanning.native import NativeGraph

    rows, cols = np.asarray(blocked).shape
    return NativeGraph.from_grid(dimensions=2, width=cols, height=rows, depth=1, motions=MOTIONS,
                                 valid_nodes=~np.asarray(blocked, dtype=bool).reshape(-1), heuristic_mode="euclidean")


def xy(cell) -> tuple[int, int]:
    return int(cell[1]), int(cell[0])


def rc(path) -> np.ndarray:
    """Its path of (x, y) points as (row, col) points."""
    return np.asarray(path, dtype=np.float64).reshape(-1, 2)[:, ::-1]


def plan(graph, start, goal, planner: str, params: dict | None = None):
    from pathplanning import plan_discrete
    from pathplanning.core.contracts import DiscreteProblem

    return plan_discrete(DiscreteProblem(graph=graph, start=start, goal=goal, params=params), planner=planner)


def king_cells(points: np.ndarray) -> np.ndarray:
    """The cells of a path given by its turning points (JPS's jump points), each leg straight or diagonal."""
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        d = b - a
        n = int(np.abs(d).max())
        if n == 0 or (d[0] != 0 and d[1] != 0 and abs(d[0]) != abs(d[1])):
            raise AssertionError(f"leg {a.tolist()} -> {b.tolist()} is neither straight nor diagonal")
        out.append(a + np.outer(np.arange(1, n + 1), d // n))
    return np.concatenate(out)


def cell_check() -> dict:
    """Prove the cell order and each planner's corner rule on a known query.

    A 2 x 3 map, cell (0, 1) blocked, from (0, 0) to (0, 2). Cutting the corner of (0, 1) gives
    (0, 0), (1, 1), (0, 2) (2 sqrt 2); the Moving AI rule forbids it, the path goes round:
    (0, 0), (1, 0), (1, 1), (1, 2), (0, 2) (length 4). A transposed reading of the map (3 x 2)
    would have no cell (0, 2) at all.
    """
    blocked = np.zeros((2, 3), dtype=bool)
    blocked[0, 1] = True
    start, goal = (0, 0), (0, 2)
    space = MovingAISpace(blocked)
    params = {"max_materialized_nodes": blocked.size}
    answers = {}
    for planner in ("astar", "bidirectional_astar"):
        r = plan(space, space.node(start), space.node(goal), planner, params)
        answers[f"{planner} (Moving AI rule)"] = space.cells(r.path).tolist()
    r = plan(native_grid(blocked), xy(start), xy(goal), "astar")
    answers["astar (its grid graph)"] = rc(r.path).astype(int).tolist()
    for planner in ("jps", "theta_star"):
        r = plan(grid_space(blocked), xy(start), xy(goal), planner)
        answers[planner] = rc(r.path).astype(int).tolist()
    around = [[0, 0], [1, 0], [1, 1], [1, 2], [0, 2]]
    expect = {"astar (Moving AI rule)": around, "bidirectional_astar (Moving AI rule)": around,
              "astar (its grid graph)": [[0, 0], [1, 1], [0, 2]], "jps": around,
              "theta_star": [[0, 0], [1, 0], [1, 2], [0, 2]]}
    assert answers == expect, answers
    return answers
