"""Compiled bidirectional A* (the rules of :mod:`gridnav.search.bidirectional`).

Two heaps of :mod:`gridnav._kernels.heap` rows ``(f key, h key, insertion
number, cell)`` with lazy deletion, as the reference: an improved cell is
pushed again and the stale entry is dropped when it reaches the top. The
forward search uses the workspace's ``stamp``, ``g`` and ``parent``; the
backward one has its own three arrays. Besides ``ints``, the search's state
lives in ``side_state`` (backward heap size, open cells of each search, the
meeting cell) and ``mu`` (the best path cost so far), so a paused search
resumes from its arrays alone.

Per padded cell: moves 1 byte, two stamps 8, two G arrays 16, two parent
arrays 8 (33 bytes; 41 with a cost array), plus 32 bytes per row of each heap.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import king_length
from ..tiebreak import search_key_scale
from ._jit import njit
from .engine import KernelSearch
from .events import NAN, record
from .heap import ROOT, heap_rows, pop, push
from .keys import estimate, key
from .layout import (
    EV_EXPAND, EV_OPEN, EV_UPDATE, EVENTS_PER_EXPANSION, F_H_SCALE, F_KEY_SCALE, FOUND, HEAP_FULL, I_COUNTER, I_EVENTS,
    I_EXPANDED, I_GEN, I_GOAL, I_HAS_COST, I_HEURISTIC, I_MAX_EXPANSIONS, I_NEIGHBORS, I_SIZE, I_START,
    I_STARTED, I_TRACE, I_VISITED, I_WIDTH, LIMIT_REACHED, NO_PATH, O_DC, O_DR, PAUSED, TRACE_FULL,
)

__all__ = ["bidirectional_astar", "BidirectionalAStarKernel"]

# Slots of ``side_state`` (int64).
B_SIZE = 0       # rows in the backward heap
B_OPEN_F = 1     # open cells of the forward search
B_OPEN_B = 2     # open cells of the backward search
B_MEET = 3       # padded index of the cell where the best path meets, -1 for none
N_SIDE_STATE = 4
PUSHES_PER_EXPANSION = 8
INITIAL_HEAP_ROWS = 1024
_NO_POS = np.empty(0, dtype=np.int32)


@njit(cache=True)
def bidirectional_astar(moves, cost, offsets, steps, ints, floats, stamp_f, g_f, parent_f, stamp_b, g_b, parent_b,
                        heap_f, heap_b, side_state, mu, no_pos, ev_kind, ev_cell, ev_parent, ev_value, budget):
    """Resumable bidirectional A*; returns ``FOUND``, ``NO_PATH``, ``LIMIT_REACHED``, ``PAUSED``, ``HEAP_FULL`` or ``TRACE_FULL``.

    ``ints`` as the other kernels (``I_SIZE`` is the forward heap's size);
    the start differs from the goal (the driver answers that case itself).
    """
    width = ints[I_WIDTH]
    start = ints[I_START]
    goal = ints[I_GOAL]
    start_r = start // width
    start_c = start - start_r * width
    goal_r = goal // width
    goal_c = goal - goal_r * width
    n_nbrs = ints[I_NEIGHBORS]
    hcode = ints[I_HEURISTIC]
    max_exp = ints[I_MAX_EXPANSIONS]
    has_cost = ints[I_HAS_COST] != 0
    tracing = ints[I_TRACE] != 0
    seen = 2 * ints[I_GEN]
    closed = seen + 1
    h_scale = floats[F_H_SCALE]
    key_scale = floats[F_KEY_SCALE]
    room = ev_kind.shape[0] - EVENTS_PER_EXPANSION

    expanded = ints[I_EXPANDED]
    visited = ints[I_VISITED]
    counter = ints[I_COUNTER]
    size_f = ints[I_SIZE]
    size_b = side_state[B_SIZE]
    open_f = side_state[B_OPEN_F]
    open_b = side_state[B_OPEN_B]
    meet = side_state[B_MEET]
    best = mu[0]
    events = ints[I_EVENTS]

    # 1) Each search's open list starts with its end, G = 0.
    if ints[I_STARTED] == 0:
        h0 = estimate(hcode, abs(start_r - goal_r), abs(start_c - goal_c)) * h_scale
        stamp_f[start] = seen
        g_f[start] = 0.0
        parent_f[start] = -1
        size_f = push(heap_f, no_pos, 0, key(h0, key_scale), key(h0, key_scale), counter, start)
        counter += 1
        if tracing:
            events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_OPEN, start, -1, 0.0, h0, h0)
        stamp_b[goal] = seen
        g_b[goal] = 0.0
        parent_b[goal] = -1
        size_b = push(heap_b, no_pos, 0, key(h0, key_scale), key(h0, key_scale), counter, goal)
        counter += 1
        if tracing:
            events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_OPEN, goal, -1, 0.0, h0, h0)
        visited = 2
        open_f = 1
        open_b = 1
        meet = -1
        best = math.inf
        ints[I_STARTED] = 1

    status = NO_PATH
    done = 0
    while True:
        # 2) Drop stale entries off both tops.
        while size_f > 0 and stamp_f[heap_f[ROOT, 3]] == closed:
            pop(heap_f, no_pos, size_f)
            size_f -= 1
        while size_b > 0 and stamp_b[heap_b[ROOT, 3]] == closed:
            pop(heap_b, no_pos, size_b)
            size_b -= 1
        if size_f == 0 or size_b == 0:
            status = FOUND if meet >= 0 else NO_PATH
            break
        # 3) The stopping rule: no path through either open list can beat mu.
        if meet >= 0 and key(best, key_scale) <= max(heap_f[ROOT, 0], heap_b[ROOT, 0]):
            status = FOUND
            break
        if done >= budget:
            status = PAUSED
            break
        if size_f + PUSHES_PER_EXPANSION >= heap_f.shape[0] - 1 or size_b + PUSHES_PER_EXPANSION >= heap_b.shape[0] - 1:
            status = HEAP_FULL
            break
        if tracing and events > room:
            status = TRACE_FULL
            break
        # 4) The search with fewer open cells takes its lowest f; a cell the other one closed is dropped.
        forward = open_f <= open_b
        if forward:
            node = pop(heap_f, no_pos, size_f)
            size_f -= 1
            open_f -= 1
            if stamp_b[node] == closed:
                continue
        else:
            node = pop(heap_b, no_pos, size_b)
            size_b -= 1
            open_b -= 1
            if stamp_f[node] == closed:
                continue
        if max_exp >= 0 and expanded >= max_exp:
            status = LIMIT_REACHED
            break
        if forward:
            stamp_f[node] = closed
            g_node = g_f[node]
            if tracing:
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_EXPAND, node, parent_f[node],
                                NAN, NAN, NAN)
        else:
            stamp_b[node] = closed
            g_node = g_b[node]
            if tracing:
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_EXPAND, node, parent_b[node],
                                NAN, NAN, NAN)
        expanded += 1
        done += 1
        node_r = node // width
        node_c = node - node_r * width
        leave = cost[node] if has_cost else 1.0
        legal = moves[node]
        # 5) Relax its neighbours; a cell the other search has reached closes a path: keep the cheapest.
        for k in range(n_nbrs):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            vr = node_r + offsets[O_DR + k]
            vc = node_c + offsets[O_DC + k]
            if forward:
                sv = stamp_f[v]
                if sv == closed:
                    continue
                if has_cost:
                    new_g = g_node + steps[k] * cost[v]
                else:
                    new_g = g_node + steps[k] * 1.0
                known = sv >= seen
                if known and new_g >= g_f[v]:
                    continue
                other_known = stamp_b[v] >= seen
                if not known:
                    open_f += 1
                    stamp_f[v] = seen
                    if not other_known:
                        visited += 1
                g_f[v] = new_g
                parent_f[v] = node
                h = estimate(hcode, abs(vr - goal_r), abs(vc - goal_c)) * h_scale
                f = new_g + h
                size_f = push(heap_f, no_pos, size_f, key(f, key_scale), key(h, key_scale), counter, v)
                if other_known and new_g + g_b[v] < best:
                    best = new_g + g_b[v]
                    meet = v
            else:
                sv = stamp_b[v]
                if sv == closed:
                    continue
                new_g = g_node + steps[k] * leave
                known = sv >= seen
                if known and new_g >= g_b[v]:
                    continue
                other_known = stamp_f[v] >= seen
                if not known:
                    open_b += 1
                    stamp_b[v] = seen
                    if not other_known:
                        visited += 1
                g_b[v] = new_g
                parent_b[v] = node
                h = estimate(hcode, abs(vr - start_r), abs(vc - start_c)) * h_scale
                f = new_g + h
                size_b = push(heap_b, no_pos, size_b, key(f, key_scale), key(h, key_scale), counter, v)
                if other_known and new_g + g_f[v] < best:
                    best = new_g + g_f[v]
                    meet = v
            counter += 1
            if tracing:
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events,
                                EV_UPDATE if known else EV_OPEN, v, node, new_g, h, f)

    ints[I_EXPANDED] = expanded
    ints[I_VISITED] = visited
    ints[I_COUNTER] = counter
    ints[I_SIZE] = size_f
    ints[I_EVENTS] = events
    side_state[B_SIZE] = size_b
    side_state[B_OPEN_F] = open_f
    side_state[B_OPEN_B] = open_b
    side_state[B_MEET] = meet
    mu[0] = best
    return status


@njit(cache=True)
def joined_path(parent_f, parent_b, meet, width):
    """start -> meet along the forward parents, then meet -> goal along the backward ones; and the diagonal count."""
    ahead = 0
    node = meet
    while node >= 0:
        ahead += 1
        node = parent_f[node]
    behind = 0
    node = parent_b[meet]
    while node >= 0:
        behind += 1
        node = parent_b[node]
    path = np.empty((ahead + behind, 2), dtype=np.int64)
    i = ahead - 1  # the forward half, written backwards from the meeting cell
    node = meet
    while node >= 0:
        r = node // width
        path[i, 0] = r - 1
        path[i, 1] = node - r * width - 1
        i -= 1
        node = parent_f[node]
    i = ahead  # the backward half, in order from the meeting cell
    node = parent_b[meet]
    while node >= 0:
        r = node // width
        path[i, 0] = r - 1
        path[i, 1] = node - r * width - 1
        i += 1
        node = parent_b[node]
    diagonal = 0
    for i in range(1, ahead + behind):
        if path[i, 0] != path[i - 1, 0] and path[i, 1] != path[i - 1, 1]:
            diagonal += 1
    return path, diagonal


class BidirectionalAStarKernel(KernelSearch):
    """Drives :func:`bidirectional_astar` for one grid and options."""

    def _configure(self, template: np.ndarray) -> None:
        self.floats[F_KEY_SCALE] = search_key_scale(self.grid, self.options)  # refuses as the reference does

    def _new_arrays(self, cells: int) -> dict[str, np.ndarray]:
        return {
            "stamp_b": np.zeros(cells, dtype=np.int32),
            "g_b": np.empty(cells, dtype=np.float64),
            "parent_b": np.empty(cells, dtype=self.index_dtype),
            "heap_f": heap_rows(min(INITIAL_HEAP_ROWS, max(cells, 16))),
            "heap_b": heap_rows(min(INITIAL_HEAP_ROWS, max(cells, 16))),
            "side_state": np.zeros(N_SIDE_STATE, dtype=np.int64),
            "mu": np.full(1, np.inf),
        }

    def _search(self, ws, starts, goals, trace):
        if starts == goals:  # one cell, expanded once (the reference's answer)
            from ..search.bidirectional import BidirectionalAStar

            return BidirectionalAStar(self.grid, self.options).search(starts[0], goals[0], trace)
        return super()._search(ws, starts, goals, trace)

    def _step(self, ws, ints: np.ndarray, budget: int) -> int:
        m, a = self.map, ws.arrays
        if ints[I_STARTED] == 0:
            a["side_state"][:] = 0
            if ws.generation == 1:  # a fresh workspace: the backward stamps start below every generation
                a["stamp_b"][:] = 0
        while True:
            status = bidirectional_astar(m.moves, m.cost, m.offsets, m.steps, ints, self.floats, ws.stamp, ws.g,
                                         ws.parent, a["stamp_b"], a["g_b"], a["parent_b"], a["heap_f"], a["heap_b"],
                                         a["side_state"], a["mu"], _NO_POS, ws.ev_kind, ws.ev_cell, ws.ev_parent,
                                         ws.ev_value, budget)
            if status == HEAP_FULL:
                for name, size in (("heap_f", ints[I_SIZE]), ("heap_b", a["side_state"][B_SIZE])):
                    heap = a[name]
                    if size + PUSHES_PER_EXPANSION >= heap.shape[0] - 1:
                        grown = heap_rows(2 * (heap.shape[0] - 1))
                        grown[1:size + 1] = heap[1:size + 1]
                        a[name] = grown
            elif status == TRACE_FULL:
                ws.grow_events()
            else:
                return status

    def _found(self, ws, ints):
        a = ws.arrays
        meet = int(a["side_state"][B_MEET])
        path, diagonal = joined_path(ws.parent, a["parent_b"], meet, self.map.width)
        return path, float(a["mu"][0]), king_length(len(path) - 1 - diagonal, diagonal)
