"""The ``numba`` engine: per-map workspace + the compiled kernels of :mod:`.grid_search`.

One :class:`NumbaEngine` is built per :class:`gridnav.Planner` (so per map and
set of options). It pads and flattens the map once and keeps a workspace that
every query reuses without clearing it (generation stamps), so a query costs
only the cells it touches.

Workspace, per cell of the map padded by one ring (``(rows + 2) * (cols + 2)``):

========== ======= ==========================================================
array      bytes   what
========== ======= ==========================================================
moves      1       legal moves: bit k set when move k of OFFSETS is legal
stamp      4       generation stamp: reached / closed in the current query
g          8       cost from the start (read only where the stamp is current)
parent     4       padded index of the parent
pos        4       heap row of each open cell, 8 neighbours only (not ``bfs``)
queue      4       FIFO, only for ``bfs`` (instead of ``pos``)
cost       8       entry costs, only for grids with a cost array
========== ======= ==========================================================

That is 21 bytes per cell (29 with costs; 17 for the heap searches with 4
neighbours, which keep no ``pos``), plus the open list: 32 bytes per
heap row (f key, h key, insertion number, cell): with 8 neighbours one live
row per open cell plus a few dead ones, with 4 stale entries too (lazy
deletion). The heap starts at 1024 rows
and doubles when full, so it is sized by the largest search, not by the map.

Time limits: compiled code cannot read the clock, so with ``time_limit_s`` the
kernel runs in chunks of :data:`CHUNK_EXPANSIONS` expansions and this wrapper
reads the clock between chunks (the kernel's state lives in its arrays, so a
chunk resumes exactly where the last one stopped). A search therefore stops at
most one chunk (well under a millisecond of work) after its deadline.

>>> import numpy as np
>>> from gridnav import Grid, Planner
>>> planner = Planner(Grid(np.zeros((10, 10), dtype=bool)), backend="numba")
>>> result = planner.plan((0, 0), (9, 9))
>>> result.backend, result.path_nodes, round(result.cost, 4)
('numba', 10, 12.7279)
"""

from __future__ import annotations

import time

import numpy as np

from ..grid import Cell, Grid
from ..heuristics import HEURISTICS
from ..neighborhoods import CORNER_RULES, SQRT2, neighbor_offsets
from ..options import PlanOptions
from ..result import PlanResult, PlanStatus
from . import grid_search as k

__all__ = ["NumbaEngine", "CHUNK_EXPANSIONS", "INITIAL_HEAP_ROWS", "workspace_bytes_per_cell"]

# Expansions between two readings of the clock when a time limit is set.
CHUNK_EXPANSIONS = 4096
# Heap rows allocated up front; the heap doubles whenever one more expansion might not fit.
INITIAL_HEAP_ROWS = 1024
# Largest generation before the stamps are cleared (2 * gen + 1 must fit an int32).
MAX_GENERATION = 2**30 - 1
_NO_BUDGET = 2**62

_STATUS = {
    k.FOUND: PlanStatus.FOUND,
    k.NO_PATH: PlanStatus.NO_PATH,
    k.LIMIT_REACHED: PlanStatus.LIMIT_REACHED,
}
_EMPTY_PATH = np.zeros((0, 2), dtype=np.int64)
_EMPTY_PATH.setflags(write=False)


def workspace_bytes_per_cell(has_cost: bool, bfs: bool, neighborhood: int = 8) -> int:
    """Bytes of workspace per padded cell (the heap comes on top, sized by the search)."""
    extra = 4 if bfs or neighborhood == 8 else 0  # the BFS queue, or heap positions with 8 neighbours
    return 1 + 4 + 8 + 4 + (8 if has_cost else 0) + extra


def flat_offsets(neighborhood: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``offsets`` (``O_*`` blocks) and ``steps`` arrays of the kernels for a padded width."""
    offsets = np.zeros(k.N_OFFSETS, dtype=np.int64)
    steps = np.zeros(8, dtype=np.float64)
    for i, (dr, dc, step) in enumerate(neighbor_offsets(neighborhood)):
        offsets[k.O_FLAT + i] = dr * width + dc
        offsets[k.O_DR + i] = dr
        offsets[k.O_DC + i] = dc
        steps[i] = step
    return offsets, steps


def legal_move_map(blocked: np.ndarray, neighborhood: int, corner_cutting: str) -> np.ndarray:
    """One byte per padded cell: bit ``k`` set when move ``k`` of ``OFFSETS`` is legal from that cell.

    Legal means what the reference's ``legal_moves`` checks: the target is on
    the map and free, and for a diagonal the corner rule allows it given the two
    side cells. Computed once per map, so the kernels read one byte per
    expansion instead of the target and side cells of every move. Blocked cells
    and the ring get 0 (they are never expanded).
    """
    rows, cols = blocked.shape
    free = np.zeros((rows + 2, cols + 2), dtype=bool)
    free[1:-1, 1:-1] = ~blocked
    inner = free[1:-1, 1:-1]
    moves = np.zeros((rows + 2, cols + 2), dtype=np.uint8)
    rule = CORNER_RULES[corner_cutting]

    def at(dr: int, dc: int) -> np.ndarray:  # free[r + dr, c + dc] for every map cell (r, c)
        return free[1 + dr:rows + 1 + dr, 1 + dc:cols + 1 + dc]

    bits = np.zeros((rows, cols), dtype=np.uint8)
    for i, (dr, dc, _) in enumerate(neighbor_offsets(neighborhood)):
        ok = inner & at(dr, dc)
        if dr != 0 and dc != 0 and rule != CORNER_RULES["always"]:
            side_row, side_col = at(dr, 0), at(0, dc)
            ok &= (side_row & side_col) if rule == CORNER_RULES["never"] else (side_row | side_col)
        bits |= ok.astype(np.uint8) << np.uint8(i)
    moves[1:-1, 1:-1] = bits
    return moves


class NumbaEngine:
    """Plans on one grid with one set of options, in compiled code, reusing its workspace.

    Gives the same status, path, cost, ``expanded`` and ``visited`` as the
    reference engine on every problem (the tests check it). Traced queries are
    not compiled: :class:`gridnav.Planner` hands them to the reference engine.
    """

    name = "numba"
    supports_trace = False

    def __init__(self, grid: Grid, options: PlanOptions):
        self.grid = grid
        self.options = options
        rows, cols = grid.shape
        self.width = width = cols + 2
        cells = (rows + 2) * width
        self._moves = legal_move_map(grid.blocked, options.neighborhood, options.corner_cutting).reshape(-1)
        if grid.cost is None:
            self._cost = np.zeros(1, dtype=np.float64)
        else:
            cost = np.ones((rows + 2, width), dtype=np.float64)
            cost[1:-1, 1:-1] = grid.cost
            self._cost = cost.reshape(-1)
        self._offsets, self._steps = flat_offsets(options.neighborhood, width)
        self._bfs = options.algorithm == "bfs"
        # np.zeros maps zeroed pages lazily; np.empty is never read where the stamp is stale.
        self._stamp = np.zeros(cells, dtype=np.int32)
        self._g = np.empty(cells, dtype=np.float64)
        self._parent = np.empty(cells, dtype=np.int32)
        if self._bfs:
            self._queue = np.empty(cells, dtype=np.int32)
            self._pos = None
            self._heap = None
        else:
            self._queue = None
            # Heap rows of open cells, read only for open cells; empty = the lazy scheme (4 neighbours).
            self._pos = np.empty(cells if options.neighborhood == 8 else 0, dtype=np.int32)
            self._heap = np.empty((min(INITIAL_HEAP_ROWS, max(cells, 16)), 4), dtype=np.int64)
        self._generation = 0
        template = np.zeros(k.N_INTS, dtype=np.int64)
        template[k.I_WIDTH] = width
        template[k.I_NEIGHBORS] = options.neighborhood
        template[k.I_RULE] = CORNER_RULES[options.corner_cutting]
        template[k.I_HEURISTIC] = HEURISTICS[options.effective_heuristic].code
        template[k.I_GREEDY] = 1 if options.algorithm == "greedy" else 0
        template[k.I_MAX_EXPANSIONS] = -1 if options.max_expansions is None else options.max_expansions
        template[k.I_HAS_COST] = 0 if grid.cost is None else 1
        self._template = template
        self._floats = np.array([options.weight, grid.min_cost], dtype=np.float64)

    @property
    def workspace_bytes(self) -> int:
        """Bytes held now: the per-cell arrays plus the heap as it has grown so far."""
        arrays = [self._moves, self._stamp, self._g, self._parent]
        if self.grid.cost is not None:
            arrays.append(self._cost)
        arrays += [self._queue] if self._bfs else [self._pos, self._heap]
        return int(sum(a.nbytes for a in arrays))

    def _next_generation(self) -> int:
        if self._generation >= MAX_GENERATION:
            self._stamp[:] = 0  # once every billion queries
            self._generation = 0
        self._generation += 1
        return self._generation

    def _run(self, ints: np.ndarray, budget: int) -> int:
        if self._bfs:
            return k.breadth_first(
                self._moves, self._cost, self._offsets, self._steps, ints,
                self._stamp, self._g, self._parent, self._queue, budget,
            )
        while True:
            status = k.best_first(
                self._moves, self._cost, self._offsets, self._steps, ints, self._floats,
                self._stamp, self._g, self._parent, self._pos, self._heap, budget,
            )
            if status != k.HEAP_FULL:
                return status
            grown = np.empty((2 * self._heap.shape[0], 4), dtype=np.int64)
            size = ints[k.I_SIZE]
            grown[:size] = self._heap[:size]
            self._heap = grown

    def plan(self, start: Cell, goal: Cell, trace: bool = False) -> PlanResult:
        """Plan one query; ``start`` and ``goal`` are validated in-bounds ``(row, col)``."""
        if trace:
            from ..search.engine import PythonEngine

            return PythonEngine(self.grid, self.options).plan(start, goal, trace=True)
        began = time.perf_counter()
        blocked = self.grid.blocked
        algorithm = self.options.algorithm
        if blocked[start]:
            return _unsolved(PlanStatus.START_BLOCKED, 0, 0, time.perf_counter() - began, algorithm)
        if blocked[goal]:
            return _unsolved(PlanStatus.GOAL_BLOCKED, 0, 0, time.perf_counter() - began, algorithm)
        width = self.width
        ints = self._template.copy()
        ints[k.I_START] = (start[0] + 1) * width + start[1] + 1
        goal_index = (goal[0] + 1) * width + goal[1] + 1
        ints[k.I_GOAL] = goal_index
        ints[k.I_GEN] = self._next_generation()

        limit = self.options.time_limit_s
        if limit is None:
            status = self._run(ints, _NO_BUDGET)
        else:
            deadline = began + limit
            status = self._run(ints, 0)  # only puts the start in the open list
            while status == k.PAUSED:
                if time.perf_counter() > deadline:
                    status = k.LIMIT_REACHED
                    break
                status = self._run(ints, CHUNK_EXPANSIONS)

        expanded = int(ints[k.I_EXPANDED])
        visited = int(ints[k.I_VISITED])
        if status != k.FOUND:
            return _unsolved(_STATUS[status], expanded, visited, time.perf_counter() - began, algorithm)
        path, diagonal = k.trace_path(self._parent, goal_index, width)
        steps = len(path) - 1
        length = 0.0 if steps < 1 else (steps - diagonal) + diagonal * SQRT2  # result.path_length
        return PlanResult(
            status=PlanStatus.FOUND, path=path, length=length, cost=float(self._g[goal_index]),
            expanded=expanded, visited=visited, time_s=time.perf_counter() - began,
            algorithm=algorithm, backend=self.name,
        )


def _unsolved(status: PlanStatus, expanded: int, visited: int, time_s: float, algorithm: str) -> PlanResult:
    return PlanResult(
        status=status, path=_EMPTY_PATH, length=float("nan"), cost=float("nan"),
        expanded=expanded, visited=visited, time_s=time_s, algorithm=algorithm, backend=NumbaEngine.name,
    )
