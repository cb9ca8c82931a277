"""Jump point search (JPS) and JPS+: the reference implementation.

Jump point search (Harabor and Grastien, AAAI 2011; the rules without corner
cutting of "Improving Jump Point Search", ICAPS 2014) is A* on a uniform-cost
8-neighbour grid that does not put every neighbour of an expanded cell on the
open list. From a *jump point* it walks straight or diagonally ("jumps") in a
few directions and puts on the open list only the next cell where the walk must
branch: the goal, a cell with a *forced neighbour*, or a diagonal cell from
which a straight walk reaches one. The cells in between are the symmetric
detours A* would expand one by one; every optimal length survives the pruning.

The rules, for diagonal moves that need both side cells free
(``corner_cutting="never"``, the Moving AI rule), with ``d`` the direction of
the jump and ``s`` each of the two directions at right angles to a straight
``d``:

1. A straight jump from ``x`` visits ``x + d, x + 2d, ...`` and stops at the
   first cell ``y`` that is blocked (no jump point), the goal, or has a forced
   neighbour: for some ``s``, ``y + s`` is free and ``y - d + s`` is blocked (the
   cell beside ``y`` cannot be reached past the obstacle except through ``y``).
2. A diagonal jump ``d = (dr, dc)`` takes legal diagonal steps and stops at the
   first cell ``y`` that is the goal or from which a straight jump in ``(dr, 0)``
   or in ``(0, dc)`` finds a jump point; it ends with none when the next step is
   illegal (its target or a side cell blocked).
3. The directions searched from a jump point ``x`` depend on how it was
   reached: from the start, all eight; reached diagonally in ``(dr, dc)``:
   ``(dr, 0)``, ``(0, dc)`` and ``(dr, dc)`` (without corner cutting a diagonal
   move has no forced neighbours); reached straight in ``d``: ``d``, plus ``s``
   and ``d + s`` for each side ``s`` that has a forced neighbour at ``x``. They
   are searched in the contract's neighbour order N, E, S, W, NE, SE, SW, NW.

The search around the jumps is gridnav's A*: ``f = g + h``, a jump point's
``g`` is its parent's plus the jump's length (``k`` straight steps cost
``k * 1.0``, ``k`` diagonal steps ``k * sqrt2``), the open list pops the lowest
f, then the lowest h, then the first inserted (:mod:`gridnav.tiebreak`), a
closed jump point is never reopened, and a jump point keeps a new parent only
for a strictly smaller g. ``expanded`` counts jump points closed, ``visited``
jump points that entered the open list. The path is the jump points joined by
their straight and diagonal runs of king moves, so it is a cell path like A*'s
(of the same, optimal, length; among several optimal paths it may take
another); ``Outcome.extras["jump_points"]`` holds the jump points on it.

:class:`JumpPointSearchPlus` (JPS+, Harabor and Grastien 2014; Rabin 2015)
answers every jump from a table built once per map: for each cell and
direction, the distance to the jump point the jump finds when the goal is not
on its way, or minus the distance it can walk before a wall. The goal is
handled at query time by rules that reproduce exactly what the online jump
does, so JPS+ expands the same jump points in the same order and returns the
same path, counts and trace as :class:`JumpPointSearch`.

>>> import numpy as np
>>> from gridnav import Grid, plan
>>> blocked = np.zeros((7, 9), dtype=bool)
>>> blocked[1:6, 4] = True                       # a wall with gaps at both ends
>>> jps = plan(Grid(blocked), (3, 0), (3, 8), algorithm="jps", backend="python")
>>> astar = plan(Grid(blocked), (3, 0), (3, 8), backend="python")
>>> jps.length == astar.length, jps.expanded, astar.expanded
(True, 4, 29)
>>> jps.extras["jump_points"].tolist()
[[3, 0], [1, 2], [0, 3], [3, 6], [3, 8]]
"""

from __future__ import annotations

import heapq
import itertools
import time

import numpy as np

from ..grid import Cell, Grid
from ..heuristics import HEURISTICS
from ..neighborhoods import OFFSETS
from ..options import PlanOptions
from ..pipeline import Outcome
from ..result import PlanStatus
from ..tiebreak import priority_key
from ._common import TraceRecorder, reconstruct

__all__ = ["JumpPointSearch", "JumpPointSearchPlus", "successor_directions", "fill_path", "jump_table"]

# Direction k is OFFSETS[k]: N, E, S, W (straight), NE, SE, SW, NW (diagonal).
DIRECTIONS: tuple[tuple[int, int], ...] = tuple((dr, dc) for dr, dc, _ in OFFSETS)
STEPS: tuple[float, ...] = tuple(step for _, _, step in OFFSETS)
INDEX: dict[tuple[int, int], int] = {d: k for k, d in enumerate(DIRECTIONS)}
ALL_DIRECTIONS = tuple(range(8))


def _sign(v: int) -> int:
    return (v > 0) - (v < 0)


class _FreeMap:
    """``free(r, c)``: on the map and not blocked (off the map counts as blocked)."""

    def __init__(self, blocked: np.ndarray):
        self.blocked = blocked
        self.rows, self.cols = blocked.shape

    def __call__(self, r: int, c: int) -> bool:
        return 0 <= r < self.rows and 0 <= c < self.cols and not self.blocked[r, c]

    def diagonal_step(self, r: int, c: int, dr: int, dc: int) -> bool:
        """Whether the diagonal step from ``(r, c)`` is legal: target and both side cells free."""
        return self(r + dr, c + dc) and self(r + dr, c) and self(r, c + dc)


def forced(free: _FreeMap, r: int, c: int, dr: int, dc: int, sr: int, sc: int) -> bool:
    """Whether side ``(sr, sc)`` of cell ``(r, c)``, reached straight in ``(dr, dc)``, is a forced neighbour.

    The side cell is free, and the side cell of the previous cell is blocked:
    without corner cutting the only short way into it passes through ``(r, c)``.
    """
    return free(r + sr, c + sc) and not free(r - dr + sr, c - dc + sc)


def sides(dr: int, dc: int) -> tuple[tuple[int, int], tuple[int, int]]:
    """The two directions at right angles to the straight direction ``(dr, dc)``."""
    return (dc, dr), (-dc, -dr)


def successor_directions(free: _FreeMap, node: Cell, parent: Cell | None) -> list[int]:
    """The directions searched from jump point ``node`` reached from ``parent`` (rule 3), in contract order."""
    if parent is None:
        return list(ALL_DIRECTIONS)
    dr, dc = _sign(node[0] - parent[0]), _sign(node[1] - parent[1])
    if dr and dc:
        wanted = {INDEX[(dr, 0)], INDEX[(0, dc)], INDEX[(dr, dc)]}
    else:
        wanted = {INDEX[(dr, dc)]}
        for sr, sc in sides(dr, dc):
            if forced(free, node[0], node[1], dr, dc, sr, sc):
                wanted |= {INDEX[(sr, sc)], INDEX[(dr + sr, dc + sc)]}
    return sorted(wanted)


def fill_path(jump_points: np.ndarray) -> np.ndarray:
    """The cell path through ``jump_points``, each run between two of them walked one king move at a time.

    Consecutive jump points lie on one row, column or diagonal (every jump is
    straight or diagonal), so the run between them is unique.
    """
    cells = [tuple(jump_points[0])]
    for (r0, c0), (r1, c1) in zip(jump_points[:-1].tolist(), jump_points[1:].tolist()):
        dr, dc = _sign(r1 - r0), _sign(c1 - c0)
        k = max(abs(r1 - r0), abs(c1 - c0))
        cells.extend((r0 + i * dr, c0 + i * dc) for i in range(1, k + 1))
    return np.array(cells, dtype=np.int64).reshape(-1, 2)


class JumpPointSearch:
    """Online jump point search on one uniform-cost grid (8 neighbours, no corner cutting).

    ``search`` follows the module docstring; the heuristic is the one the
    options name (octile by default), times the grid's minimum cost (1).
    """

    def __init__(self, grid: Grid, options: PlanOptions):
        self.grid = grid
        self.free = _FreeMap(grid.blocked)
        self.estimate = HEURISTICS[options.effective_heuristic].function
        self.max_expansions = options.max_expansions
        self.time_limit_s = options.time_limit_s

    # ------------------------------------------------------------------ jumps
    def jump_straight(self, r: int, c: int, dr: int, dc: int, goal: Cell) -> Cell | None:
        """Rule 1: the jump point a straight jump from ``(r, c)`` finds, or None at a wall."""
        free = self.free
        (s1r, s1c), (s2r, s2c) = sides(dr, dc)
        while True:
            r, c = r + dr, c + dc
            if not free(r, c):
                return None
            if (r, c) == goal or forced(free, r, c, dr, dc, s1r, s1c) or forced(free, r, c, dr, dc, s2r, s2c):
                return (r, c)

    def jump_diagonal(self, r: int, c: int, dr: int, dc: int, goal: Cell) -> Cell | None:
        """Rule 2: the jump point a diagonal jump from ``(r, c)`` finds, or None when a step is illegal."""
        while self.free.diagonal_step(r, c, dr, dc):
            r, c = r + dr, c + dc
            if (r, c) == goal or self.jump_straight(r, c, dr, 0, goal) or self.jump_straight(r, c, 0, dc, goal):
                return (r, c)
        return None

    def jump(self, node: Cell, k: int, goal: Cell) -> Cell | None:
        """The jump point found from ``node`` in direction ``k``, or None."""
        dr, dc = DIRECTIONS[k]
        if dr and dc:
            return self.jump_diagonal(node[0], node[1], dr, dc, goal)
        return self.jump_straight(node[0], node[1], dr, dc, goal)

    # ----------------------------------------------------------------- search
    def search(self, start: Cell, goal: Cell, trace: bool = False) -> Outcome:
        """Search from ``start`` to ``goal`` (free, in-bounds ``(row, col)`` cells)."""
        grid, estimate = self.grid, self.estimate
        h_scale = grid.min_cost
        goal_r, goal_c = goal
        max_expansions = self.max_expansions
        deadline = None if self.time_limit_s is None else time.perf_counter() + self.time_limit_s
        recorder = TraceRecorder(grid.shape) if trace else None

        def h_of(r: int, c: int) -> float:
            return estimate(abs(r - goal_r), abs(c - goal_c)) * h_scale

        # 1) The open list holds (F key, H key, insertion number, jump point); the
        #    start is the first jump point, with G = 0.
        g: dict[Cell, float] = {start: 0.0}
        parent: dict[Cell, Cell | None] = {start: None}
        closed: set[Cell] = set()
        insertion = itertools.count()
        h_start = h_of(*start)
        open_list = [(priority_key(h_start), priority_key(h_start), next(insertion), start)]
        expanded = 0
        if recorder:
            recorder.reach(start, None, 0.0, h_start, h_start)

        def outcome(status: PlanStatus) -> Outcome:
            found = status is PlanStatus.FOUND
            jump_points = reconstruct(parent, goal) if found else None
            return Outcome(
                status, fill_path(jump_points) if found else None, g[goal] if found else float("nan"),
                expanded, len(g), recorder.finish() if recorder else None,
                extras={"jump_points": jump_points} if found else None,
            )

        while open_list:
            # 2) Take the jump point with the lowest F; skip entries of closed ones.
            _, _, _, node = heapq.heappop(open_list)
            if node in closed:
                continue
            if max_expansions is not None and expanded >= max_expansions:
                return outcome(PlanStatus.LIMIT_REACHED)
            if deadline is not None and time.perf_counter() > deadline:
                return outcome(PlanStatus.LIMIT_REACHED)

            # 3) Close it; stop once the goal is closed.
            closed.add(node)
            expanded += 1
            if recorder:
                recorder.expand(node, parent[node])
            if node == goal:
                return outcome(PlanStatus.FOUND)

            # 4) Jump in each direction the pruning rules keep; every jump point
            #    found is relaxed like an A* neighbour, the jump's length as its step.
            for k in successor_directions(self.free, node, parent[node]):
                found = self.jump(node, k, goal)
                if found is None or found in closed:
                    continue
                r, c = found
                steps = max(abs(r - node[0]), abs(c - node[1]))
                new_g = g[node] + steps * STEPS[k]
                known = found in g
                if known and new_g >= g[found]:
                    continue
                g[found] = new_g
                parent[found] = node
                h = h_of(r, c)
                f = new_g + h
                heapq.heappush(open_list, (priority_key(f), priority_key(h), next(insertion), found))
                if recorder:
                    recorder.reach(found, node, new_g, h, f, improved=known)

        # 5) The open list ran dry before the goal was closed: no path exists.
        return outcome(PlanStatus.NO_PATH)


def jump_table(blocked: np.ndarray) -> np.ndarray:
    """JPS+'s table: ``(rows, cols, 8)`` int, per cell and direction, what a jump finds when the goal is elsewhere.

    ``t > 0``: the jump finds a jump point ``t`` steps away; ``t <= 0``: it
    finds none, and can take ``-t`` steps before the wall. Blocked cells hold 0.
    Built by one sweep per direction, each cell from the next one along the
    direction (``table[x] = table[x + d]`` extended by one step), so the sweep
    runs against the direction.
    """
    free = _FreeMap(blocked)
    rows, cols = blocked.shape
    table = np.zeros((rows, cols, 8), dtype=np.int64)
    order = sorted(range(8), key=lambda k: bool(DIRECTIONS[k][0] and DIRECTIONS[k][1]))  # straight first
    for k in order:
        dr, dc = DIRECTIONS[k]
        diagonal = bool(dr and dc)
        row_order = range(rows - 1, -1, -1) if dr > 0 else range(rows)
        col_order = range(cols - 1, -1, -1) if dc > 0 else range(cols)
        for r in row_order:
            for c in col_order:
                if not free(r, c):
                    continue
                nr, nc = r + dr, c + dc
                if diagonal:
                    if not free.diagonal_step(r, c, dr, dc):
                        continue  # 0: no step possible
                    # A diagonal jump stops at the next cell when a straight jump from there finds a jump point.
                    stops = table[nr, nc, INDEX[(dr, 0)]] > 0 or table[nr, nc, INDEX[(0, dc)]] > 0
                else:
                    if not free(nr, nc):
                        continue
                    stops = any(forced(free, nr, nc, dr, dc, sr, sc) for sr, sc in sides(dr, dc))
                if stops:
                    table[r, c, k] = 1
                else:
                    after = table[nr, nc, k]
                    table[r, c, k] = after + 1 if after > 0 else after - 1
    return table


class JumpPointSearchPlus(JumpPointSearch):
    """JPS+: the jumps of :class:`JumpPointSearch` read from :func:`jump_table`, built once per map.

    A jump in direction ``k`` from ``x`` reads ``t = table[x, k]``. The goal
    changes the answer only where it lies on the jump's way:

    * straight: if the goal is ``t_goal`` steps along the ray and ``t_goal <=
      |t|``, the goal is the jump point; else the jump point ``t`` away if ``t > 0``;
    * diagonal: the walk can take ``limit = |t|`` steps. At the step where its
      row (or column) reaches the goal's, the straight jump from there along
      that row (column) toward the goal reaches it if the goal is no farther
      than that straight jump can walk; the earlier such step, if within
      ``limit``, is the jump point; else the jump point ``t`` away if ``t > 0``.

    Before the first stop of the table, no straight jump from a diagonal cell
    finds a jump point (else the diagonal jump would have stopped there), so
    "can walk" is the whole story: the result is exactly the online jump's.
    """

    def __init__(self, grid: Grid, options: PlanOptions):
        super().__init__(grid, options)
        self.table = jump_table(grid.blocked)

    def _straight_to(self, r: int, c: int, k: int, dr: int, dc: int, goal: Cell) -> int:
        """Steps along straight direction ``k`` from ``(r, c)`` to the goal if the goal is on that ray, else 0."""
        gr, gc = goal
        if dr == 0 and gr == r and _sign(gc - c) == dc:
            return abs(gc - c)
        if dc == 0 and gc == c and _sign(gr - r) == dr:
            return abs(gr - r)
        return 0

    def jump(self, node: Cell, k: int, goal: Cell) -> Cell | None:
        r, c = node
        dr, dc = DIRECTIONS[k]
        t = int(self.table[r, c, k])
        limit = abs(t)
        if not (dr and dc):
            to_goal = self._straight_to(r, c, k, dr, dc, goal)
            if 0 < to_goal <= limit:
                return goal
            return (r + t * dr, c + t * dc) if t > 0 else None
        gr, gc = goal
        candidates = []
        if _sign(gr - r) == dr:  # the walk reaches the goal's row after |gr - r| steps
            candidates.append((abs(gr - r), INDEX[(0, dc)]))  # then a straight jump along the row
        if _sign(gc - c) == dc:  # the goal's column
            candidates.append((abs(gc - c), INDEX[(dr, 0)]))  # then a straight jump along the column
        for steps, straight in sorted(candidates):
            if steps > limit:
                break
            yr, yc = r + steps * dr, c + steps * dc
            if (yr, yc) == goal:
                return goal
            sdr, sdc = DIRECTIONS[straight]
            to_goal = self._straight_to(yr, yc, straight, sdr, sdc, goal)
            if 0 < to_goal <= abs(int(self.table[yr, yc, straight])):
                return (yr, yc)
        return (r + t * dr, c + t * dc) if t > 0 else None
