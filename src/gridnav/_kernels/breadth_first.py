"""Compiled breadth-first search on a padded grid (rules of :mod:`gridnav.search.breadth_first`)."""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .engine import KernelSearch
from .events import NAN, record
from .layout import (
    EV_EXPAND, EV_OPEN, EVENTS_PER_EXPANSION, FOUND, I_EVENTS, I_EXPANDED, I_GEN, I_GOAL, I_HAS_COST, I_HEAD,
    I_MAX_EXPANSIONS, I_NEIGHBORS, I_SIZE, I_START, I_STARTED, I_TRACE, I_VISITED, LIMIT_REACHED, NO_PATH,
    PAUSED, TRACE_FULL,
)

__all__ = ["breadth_first", "BreadthFirstKernel"]


@njit(cache=True)
def breadth_first(moves, cost, offsets, steps, ints, stamp, g, parent, queue, depth, sources, goal_mark,
                  ev_kind, ev_cell, ev_parent, ev_value, budget):
    """Breadth-first search on the FIFO ``queue`` (one slot per cell), resumable.

    A cell is discovered once and keeps its first parent; ``g`` is the true
    cost (step x entry cost) of the path found. ``depth`` holds step counts
    when tracing (an event's ``f``), else it is empty. Returns ``FOUND``,
    ``NO_PATH``, ``LIMIT_REACHED``, ``PAUSED`` or ``TRACE_FULL``.
    """
    goal = ints[I_GOAL]  # -1 with several goals: they hold this generation in goal_mark
    several_goals = goal < 0
    gen = ints[I_GEN]
    n_nbrs = ints[I_NEIGHBORS]
    max_exp = ints[I_MAX_EXPANSIONS]
    has_cost = ints[I_HAS_COST] != 0
    tracing = ints[I_TRACE] != 0
    seen = 2 * ints[I_GEN]
    expanded = ints[I_EXPANDED]
    head = ints[I_HEAD]
    tail = ints[I_SIZE]
    events = ints[I_EVENTS]
    room = ev_kind.shape[0] - EVENTS_PER_EXPANSION

    if ints[I_STARTED] == 0:
        head = 0
        tail = 0
        for i in range(max(sources.size, 1)):
            start = ints[I_START] if sources.size == 0 else sources[i]
            stamp[start] = seen
            g[start] = 0.0
            parent[start] = -1
            queue[tail] = start
            tail += 1
            if tracing:
                depth[start] = 0
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_OPEN, start, -1, 0.0, 0.0, 0.0)
        ints[I_STARTED] = 1

    status = NO_PATH
    done = 0
    while head < tail:
        if done >= budget:
            status = PAUSED
            break
        if tracing and events > room:
            status = TRACE_FULL
            break
        node = queue[head]
        head += 1
        if max_exp >= 0 and expanded >= max_exp:
            status = LIMIT_REACHED
            break
        expanded += 1
        done += 1
        if tracing:
            events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_EXPAND, node, parent[node],
                            NAN, NAN, NAN)
        if node == goal or (several_goals and goal_mark[node] == gen):
            ints[I_GOAL] = node
            status = FOUND
            break
        g_node = g[node]
        legal = moves[node]
        for k in range(n_nbrs):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            if stamp[v] >= seen:
                continue
            if has_cost:
                g[v] = g_node + steps[k] * cost[v]
            else:
                g[v] = g_node + steps[k] * 1.0
            stamp[v] = seen
            parent[v] = node
            queue[tail] = v
            tail += 1
            if tracing:
                depth[v] = depth[node] + 1
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_OPEN, v, node, g[v], 0.0,
                                float(depth[v]))

    ints[I_EXPANDED] = expanded
    ints[I_VISITED] = tail
    ints[I_HEAD] = head
    ints[I_SIZE] = tail
    ints[I_EVENTS] = events
    return status


class BreadthFirstKernel(KernelSearch):
    """Drives :func:`breadth_first` for one grid and options."""

    def _new_arrays(self, cells: int) -> dict[str, np.ndarray]:
        return {"queue": np.empty(cells, dtype=self.index_dtype)}

    def _step(self, ws, ints: np.ndarray, budget: int) -> int:
        m = self.map
        if ints[I_TRACE] and "depth" not in ws.arrays:
            ws.arrays["depth"] = np.empty(m.cells, dtype=np.int32)
        depth = ws.arrays.get("depth", _NO_DEPTH)
        while True:
            status = breadth_first(m.moves, m.cost, m.offsets, m.steps, ints, ws.stamp, ws.g, ws.parent,
                                   ws.arrays["queue"], depth, ws.ends.sources, ws.goal_mark, ws.ev_kind, ws.ev_cell, ws.ev_parent, ws.ev_value,
                                   budget)
            if status != TRACE_FULL:
                return status
            ws.grow_events()


_NO_DEPTH = np.empty(0, dtype=np.int32)
