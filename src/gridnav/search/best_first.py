"""A*, Dijkstra and greedy best-first search: the reference implementation.

The loop follows the paper's description of A* (F = G + H, an open list, a
close list, parent links) with gridnav's written tie-break rule: the open list
pops the lowest F, then the lowest H, then the entry inserted first (see
:mod:`gridnav.tiebreak`). A closed cell is never reopened, which keeps the
classic close list of the paper; with a consistent heuristic and weight 1 this
still returns an optimal path.
"""

from __future__ import annotations

import heapq
import itertools
import time

import numpy as np

from ..grid import Cell, Grid
from ..heuristics import HEURISTICS, resolve_heuristic
from ..neighborhoods import check_corner_rule, neighbor_offsets
from ..result import PlanStatus, SearchTrace
from ..tiebreak import priority_key
from ._common import Outcome, legal_moves, reconstruct

__all__ = ["best_first_search"]


def best_first_search(
    grid: Grid,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str = "octile",
    neighborhood: int = 8,
    corner_cutting: str = "never",
    weight: float = 1.0,
    greedy: bool = False,
    max_expansions: int | None = None,
    time_limit_s: float | None = None,
    trace: bool = False,
) -> Outcome:
    """Run A* (``greedy=False``) or greedy best-first search and report what happened.

    With ``greedy=False`` the priority is ``F = G + weight * H``; with
    ``greedy=True`` it is ``H`` alone and a cell keeps the parent it was first
    reached from. ``H`` is the named heuristic times the grid's minimum cell
    cost. Start and goal must already be in-bounds ``(row, col)`` ints.
    """
    offsets = neighbor_offsets(neighborhood)
    rule = check_corner_rule(corner_cutting)
    estimate = HEURISTICS[resolve_heuristic(heuristic)].function
    blocked = grid.blocked
    cost = grid.cost
    h_scale = grid.min_cost
    goal_r, goal_c = goal

    def h_of(r: int, c: int) -> float:
        return estimate(abs(r - goal_r), abs(c - goal_c)) * h_scale

    if blocked[start]:
        return Outcome(PlanStatus.START_BLOCKED)
    if blocked[goal]:
        return Outcome(PlanStatus.GOAL_BLOCKED)
    deadline = None if time_limit_s is None else time.perf_counter() + time_limit_s

    # 1) The open list holds (F key, H key, insertion number, cell); G and the
    #    parent links live beside it. The start enters with G = 0.
    g: dict[Cell, float] = {start: 0.0}
    parent: dict[Cell, Cell | None] = {start: None}
    closed: set[Cell] = set()
    insertion = itertools.count()
    h_start = h_of(*start)
    f_start = h_start if greedy else weight * h_start
    open_list = [(priority_key(f_start), priority_key(h_start), next(insertion), start)]
    expanded = 0
    updates: list[tuple[int, int, int, float, float, float]] = []
    if trace:
        updates.append((0, start[0], start[1], 0.0, h_start, f_start))
    order: list[Cell] = []

    def outcome(status: PlanStatus) -> Outcome:
        found = status is PlanStatus.FOUND
        path = reconstruct(parent, goal) if found else None
        return Outcome(
            status, path, g[goal] if found else float("nan"), expanded, len(g),
            _trace(grid, order, updates) if trace else None,
        )

    while open_list:
        # 2) Take the cell with the lowest F off the open list. An entry for a
        #    cell that is already closed is stale: the cell was reached again
        #    more cheaply and that cheaper entry was popped first.
        _, _, _, node = heapq.heappop(open_list)
        if node in closed:
            continue
        if max_expansions is not None and expanded >= max_expansions:
            return outcome(PlanStatus.LIMIT_REACHED)
        if deadline is not None and time.perf_counter() > deadline:
            return outcome(PlanStatus.LIMIT_REACHED)

        # 3) Move it to the close list; stop once the goal is closed.
        closed.add(node)
        expanded += 1
        if trace:
            order.append(node)
        if node == goal:
            return outcome(PlanStatus.FOUND)

        # 4) Look at every neighbour that is on the map, free, not closed and
        #    allowed by the corner rule; keep the cheaper G and its parent.
        for (r, c), step in legal_moves(blocked, node, offsets, rule):
            if (r, c) in closed:
                continue
            new_g = g[node] + step * (1.0 if cost is None else float(cost[r, c]))
            known = (r, c) in g
            if known and (greedy or new_g >= g[(r, c)]):
                continue
            g[(r, c)] = new_g
            parent[(r, c)] = node
            h = h_of(r, c)
            f = h if greedy else new_g + weight * h
            heapq.heappush(open_list, (priority_key(f), priority_key(h), next(insertion), (r, c)))
            if trace:
                updates.append((expanded, r, c, new_g, h, f))

    # 5) The open list ran dry before the goal was closed: no path exists.
    return outcome(PlanStatus.NO_PATH)


def _trace(grid: Grid, order: list[Cell], updates: list[tuple[int, int, int, float, float, float]]) -> SearchTrace:
    g = np.full(grid.shape, np.nan)
    h = np.full(grid.shape, np.nan)
    f = np.full(grid.shape, np.nan)
    for _, r, c, gv, hv, fv in updates:
        g[r, c], h[r, c], f[r, c] = gv, hv, fv
    return SearchTrace(np.array(order, dtype=np.int64).reshape(-1, 2), g, h, f, list(updates))
