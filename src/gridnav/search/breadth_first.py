"""Breadth-first search: fewest steps, the reference implementation.

BFS ignores step lengths, cell costs and heuristics: it finds a path with the
fewest moves under the neighbourhood and corner rule. Cells are expanded in
first-in, first-out order; a cell keeps the parent it was first reached from.
Its ``cost`` is still the true cost (step length x entry cost) of that path.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from ..grid import Cell, Grid
from ..neighborhoods import check_corner_rule, neighbor_offsets
from ..result import PlanStatus, SearchTrace
from ._common import Outcome, legal_moves, reconstruct

__all__ = ["breadth_first_search"]


def breadth_first_search(
    grid: Grid,
    start: Cell,
    goal: Cell,
    *,
    neighborhood: int = 8,
    corner_cutting: str = "never",
    max_expansions: int | None = None,
    time_limit_s: float | None = None,
    trace: bool = False,
) -> Outcome:
    """Expand cells in the order they were reached until the goal is taken off the queue."""
    offsets = neighbor_offsets(neighborhood)
    rule = check_corner_rule(corner_cutting)
    blocked = grid.blocked
    cost = grid.cost
    if blocked[start]:
        return Outcome(PlanStatus.START_BLOCKED)
    if blocked[goal]:
        return Outcome(PlanStatus.GOAL_BLOCKED)
    deadline = None if time_limit_s is None else time.perf_counter() + time_limit_s

    g: dict[Cell, float] = {start: 0.0}  # true cost of the path found to each cell
    steps: dict[Cell, int] = {start: 0}
    parent: dict[Cell, Cell | None] = {start: None}
    queue = deque([start])
    expanded = 0
    order: list[Cell] = []
    updates = [(0, start[0], start[1], 0.0, 0.0, 0.0)] if trace else []

    def outcome(status: PlanStatus) -> Outcome:
        found = status is PlanStatus.FOUND
        tr = None
        if trace:
            gs, hs, fs = (np.full(grid.shape, np.nan) for _ in range(3))
            for _, r, c, gv, hv, fv in updates:
                gs[r, c], hs[r, c], fs[r, c] = gv, hv, fv
            tr = SearchTrace(np.array(order, dtype=np.int64).reshape(-1, 2), gs, hs, fs, updates)
        return Outcome(
            status, reconstruct(parent, goal) if found else None,
            g[goal] if found else float("nan"), expanded, len(g), tr,
        )

    while queue:
        node = queue.popleft()
        if max_expansions is not None and expanded >= max_expansions:
            return outcome(PlanStatus.LIMIT_REACHED)
        if deadline is not None and time.perf_counter() > deadline:
            return outcome(PlanStatus.LIMIT_REACHED)
        expanded += 1
        if trace:
            order.append(node)
        if node == goal:
            return outcome(PlanStatus.FOUND)
        for (r, c), step in legal_moves(blocked, node, offsets, rule):
            if (r, c) in g:
                continue
            g[(r, c)] = g[node] + step * (1.0 if cost is None else float(cost[r, c]))
            steps[(r, c)] = steps[node] + 1
            parent[(r, c)] = node
            queue.append((r, c))
            if trace:
                updates.append((expanded, r, c, g[(r, c)], 0.0, float(steps[(r, c)])))
    return outcome(PlanStatus.NO_PATH)
