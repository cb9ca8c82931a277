"""Compiled A*, Dijkstra and greedy best-first search on a padded grid.

Every rule is the one of the reference (:mod:`gridnav.search.best_first`),
restated for flat arrays (:mod:`gridnav._kernels.workspace` has the map
layout):

* ``moves[i]`` has bit ``k`` set when move ``k`` of
  :data:`gridnav.neighborhoods.OFFSETS` is legal from cell ``i``; neighbours are
  relaxed in that order.
* The open list is the binary heap of :mod:`gridnav._kernels.heap` on rows
  ``(f key, h key, insertion number, cell)``. With 8 neighbours it keeps one
  live row per open cell: when a cell's G improves, its row takes the smaller
  of its old and new keys in place (``pos[cell]`` is the row's index). The
  reference pushes a second entry instead and skips whichever pops last; both
  expand the cell at the smaller key, so the pop order is the same. With 4
  neighbours (where most re-pushes go straight to the hot entry, so tracking
  rows costs more than it saves) ``pos`` is empty and deletion is lazy, as in
  the reference: an entry whose cell is closed is skipped.
* Per-query state costs nothing to reset: ``stamp[i]`` holds ``2 * gen`` when
  the cell was reached in query ``gen`` and ``2 * gen + 1`` once it is closed;
  any smaller value means "not reached in this query", so ``g`` and ``parent``
  of such a cell are never read.

A search can stop before it ends and be resumed by calling the kernel again
with the same arrays: after ``budget`` expansions (so the caller can read the
clock, which compiled code cannot), when the heap has no room for one more
expansion's pushes, and when the trace buffers are full (so the caller can
grow them; the kernel never allocates).
"""

from __future__ import annotations

import numpy as np

from ..tiebreak import search_key_scale
from ._jit import njit
from .engine import KernelSearch
from .events import NAN, record
from .heap import ROOT, heap_rows, pop, push, sift_up
from .keys import estimate, key
from .layout import (
    EV_EXPAND, EV_OPEN, EV_UPDATE, EVENTS_PER_EXPANSION, F_H_SCALE, F_KEY_SCALE, F_WEIGHT, FOUND, HEAP_FULL, I_COUNTER,
    I_EVENTS, I_EXPANDED, I_GEN, I_GOAL, I_GREEDY, I_HAS_COST, I_HEURISTIC, I_MAX_EXPANSIONS, I_NEIGHBORS, I_SIZE,
    I_START, I_STARTED, I_TRACE, I_VISITED, I_WIDTH, LIMIT_REACHED, NO_PATH, O_DC, O_DR, PAUSED, TRACE_FULL,
)

__all__ = ["best_first", "AStarKernel", "DijkstraKernel", "GreedyKernel", "INITIAL_HEAP_ROWS"]

# Room one expansion needs in the heap: one push per neighbour (plus the hot entry).
PUSHES_PER_EXPANSION = 8
# The cell of a dead heap row: padded index 0 is a corner of the ring, never on the
# map, so writing its ``pos`` is harmless and it is never mistaken for a cell.
DEAD = 0
# Heap rows allocated up front; the heap doubles whenever one more expansion might not fit.
INITIAL_HEAP_ROWS = 1024


@njit(cache=True, inline="always")
def goals_estimate(hcode, r, c, targets, box):
    """The estimate to the nearest of several goals (:func:`gridnav.ends.goal_estimate`, same operations).

    The minimum over the ``targets`` rows, or with ``box`` (more goals than
    ``HEURISTIC_GOALS``) the estimate to the goals' bounding box.
    """
    if box.size:
        return estimate(hcode, max(box[0] - r, 0, r - box[2]), max(box[1] - c, 0, c - box[3]))
    best = estimate(hcode, abs(r - targets[0, 0]), abs(c - targets[0, 1]))
    for i in range(1, targets.shape[0]):
        e = estimate(hcode, abs(r - targets[i, 0]), abs(c - targets[i, 1]))
        if e < best:
            best = e
    return best


@njit(cache=True)
def best_first(moves, cost, offsets, steps, ints, floats, stamp, g, parent, pos, heap,
               sources, targets, box, goal_mark, ev_kind, ev_cell, ev_parent, ev_value, budget):
    """A* / Dijkstra (``I_GREEDY`` = 0) or greedy best-first search (1), resumable.

    ``offsets`` (laid out as the ``O_*`` blocks) and ``steps`` (step lengths)
    follow the rows of :data:`gridnav.neighborhoods.OFFSETS`; the ``ev_*``
    buffers receive trace events when ``ints[I_TRACE]`` is 1. ``sources``,
    ``targets``, ``box`` and ``goal_mark`` carry several starts and goals
    (:class:`gridnav._kernels.engine.QueryEnds`; empty for one of each).
    Returns one of ``FOUND``, ``NO_PATH``, ``LIMIT_REACHED``, ``PAUSED``,
    ``HEAP_FULL``, ``TRACE_FULL``.
    """
    width = ints[I_WIDTH]
    inv_width = 1.0 / width
    goal = ints[I_GOAL]  # -1 with several goals: they hold this generation in goal_mark
    goal_r = goal // width
    goal_c = goal - goal_r * width
    several_goals = goal < 0
    one_estimate = targets.shape[0] == 0 and box.size == 0
    gen = ints[I_GEN]
    n_nbrs = ints[I_NEIGHBORS]
    hcode = ints[I_HEURISTIC]
    greedy = ints[I_GREEDY] != 0
    max_exp = ints[I_MAX_EXPANSIONS]
    has_cost = ints[I_HAS_COST] != 0
    tracing = ints[I_TRACE] != 0
    seen = 2 * ints[I_GEN]
    closed = seen + 1
    weight = floats[F_WEIGHT]
    h_scale = floats[F_H_SCALE]
    key_scale = floats[F_KEY_SCALE]
    capacity = heap.shape[0] - 1  # rows 1..capacity
    room = ev_kind.shape[0] - EVENTS_PER_EXPANSION
    indexed = pos.size > 0  # keys lowered in place; else re-pushes, as the reference

    expanded = ints[I_EXPANDED]
    visited = ints[I_VISITED]
    counter = ints[I_COUNTER]
    size = ints[I_SIZE]
    events = ints[I_EVENTS]

    # 1) The open list starts with the start(s), G = 0.
    if ints[I_STARTED] == 0:
        size = 0
        for i in range(max(sources.size, 1)):
            start = ints[I_START] if sources.size == 0 else sources[i]
            sr = start // width
            sc = start - sr * width
            if one_estimate:
                h0 = estimate(hcode, abs(sr - goal_r), abs(sc - goal_c)) * h_scale
            else:
                h0 = goals_estimate(hcode, sr, sc, targets, box) * h_scale
            f0 = h0 if greedy else weight * h0
            stamp[start] = seen
            g[start] = 0.0
            parent[start] = -1
            size = push(heap, pos, size, key(f0, key_scale), key(h0, key_scale), counter, start)
            counter += 1
            visited += 1
            if tracing:
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_OPEN, start, -1, 0.0, h0, f0)
        ints[I_STARTED] = 1

    # The open list is the heap plus one "hot" entry held in registers, kept
    # below every heap row. A neighbour that would go straight to the top of
    # the heap (common: same F, lower H) waits there instead, so the next pop
    # costs nothing and the heap skips a sift-up and a sift-down. The pop
    # order is that of any exact priority queue on the same strict order.
    has_hot = False
    hot_f = np.int64(0)
    hot_h = np.int64(0)
    hot_o = np.int64(0)
    hot_cell = np.int64(0)

    status = NO_PATH
    done = 0
    while size > 0 or has_hot:
        if done >= budget:
            status = PAUSED
            break
        if size + PUSHES_PER_EXPANSION + 1 > capacity:
            status = HEAP_FULL
            break
        if tracing and events > room:
            status = TRACE_FULL
            break
        # 2) Take the lowest F off the open list; skip stale entries of closed cells.
        if has_hot:
            node = hot_cell
            has_hot = False
        else:
            node = pop(heap, pos, size)
            size -= 1
        if node == DEAD or stamp[node] == closed:  # dead row / stale entry (lazy scheme)
            continue
        if max_exp >= 0 and expanded >= max_exp:
            status = LIMIT_REACHED
            break
        # 3) Close it; stop once the goal is closed.
        stamp[node] = closed
        expanded += 1
        done += 1
        if tracing:
            events = record(ev_kind, ev_cell, ev_parent, ev_value, events, EV_EXPAND, node, parent[node],
                            NAN, NAN, NAN)
        if node == goal or (several_goals and goal_mark[node] == gen):
            ints[I_GOAL] = node
            status = FOUND
            break
        # 4) Relax every free, unclosed neighbour the corner rule allows.
        node_r = np.int64(node * inv_width)  # node // width without an integer division
        if node_r * width > node:
            node_r -= 1
        elif (node_r + 1) * width <= node:
            node_r += 1
        node_c = node - node_r * width
        g_node = g[node]
        legal = moves[node]  # bit k: move k reaches a free cell the corner rule allows
        for k in range(n_nbrs):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            sv = stamp[v]
            if sv == closed:
                continue
            if has_cost:
                new_g = g_node + steps[k] * cost[v]
            else:
                new_g = g_node + steps[k] * 1.0
            if sv >= seen and (greedy or new_g >= g[v]):
                continue
            vr = node_r + offsets[O_DR + k]
            vc = node_c + offsets[O_DC + k]
            if one_estimate:
                h = estimate(hcode, abs(vr - goal_r), abs(vc - goal_c)) * h_scale
            else:
                h = goals_estimate(hcode, vr, vc, targets, box) * h_scale
            f = h if greedy else new_g + weight * h
            fk = key(f, key_scale)
            hk = key(h, key_scale)
            g[v] = new_g
            parent[v] = node
            if tracing:
                events = record(ev_kind, ev_cell, ev_parent, ev_value, events,
                                EV_OPEN if sv < seen else EV_UPDATE, v, node, new_g, h, f)
            # A new row beats the hot entry or heap row it is compared with only on
            # (f key, h key): its insertion number is the newest, so it loses ties.
            beats_hot = has_hot and ((fk < hot_f) | ((fk == hot_f) & (hk < hot_h)))
            if sv < seen or not indexed:  # a new entry (or a re-push, lazy scheme)
                if sv < seen:
                    visited += 1
                    stamp[v] = seen
                if beats_hot:
                    size = push(heap, pos, size, hot_f, hot_h, hot_o, hot_cell)
                    hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                elif has_hot:
                    size = push(heap, pos, size, fk, hk, counter, v)
                elif size == 0 or (fk < heap[ROOT, 0]) | ((fk == heap[ROOT, 0]) & (hk < heap[ROOT, 1])):
                    has_hot = True
                    hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                else:
                    size = push(heap, pos, size, fk, hk, counter, v)
            else:
                # Open and reached more cheaply. The reference pushes a second
                # entry and skips whichever of the two pops last (the cell is
                # closed by then); the cell is expanded at the smaller of the two
                # keys. So the one row it has here takes the smaller key: the
                # new one, unless it ties the old one on (f key, h key) (the h
                # key is the cell's own; f keys can tie once quantised), where
                # the old, earlier insertion number wins. v is in the heap, not
                # the hot entry: the hot entry is a neighbour of this node put
                # there in this loop (the next pop takes it), and a node reaches
                # each neighbour once.
                i = pos[v]
                if (fk < heap[i, 0]) | ((fk == heap[i, 0]) & (hk < heap[i, 1])):
                    if beats_hot:
                        # v now pops before the hot entry: the hot entry takes v's
                        # row (it is below every row, so it rises to the root) and
                        # v becomes the hot entry.
                        sift_up(heap, pos, i, hot_f, hot_h, hot_o, hot_cell)
                        hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                    elif not has_hot and (fk < heap[ROOT, 0]) | ((fk == heap[ROOT, 0]) & (hk < heap[ROOT, 1])):
                        # v would rise to the root. Do what the lazy scheme does:
                        # v becomes the hot entry (the next pop is free) and its old
                        # row stays behind, dead, to be skipped if it is ever
                        # popped; its key keeps the heap in order. Taking the row
                        # out instead costs a sift-up and a pop, which the lazy
                        # scheme mostly never pays (the search ends first).
                        heap[i, 3] = DEAD
                        has_hot = True
                        hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                    else:
                        sift_up(heap, pos, i, fk, hk, counter, v)
            counter += 1  # one insertion number per push or re-push, as in the reference

    if has_hot:  # back into the heap, so a paused search resumes from its arrays alone
        size = push(heap, pos, size, hot_f, hot_h, hot_o, hot_cell)
    ints[I_EXPANDED] = expanded
    ints[I_VISITED] = visited
    ints[I_COUNTER] = counter
    ints[I_SIZE] = size
    ints[I_EVENTS] = events
    return status


class _BestFirstKernel(KernelSearch):
    """Drives :func:`best_first` for one grid and options."""

    greedy = False

    def _configure(self, template: np.ndarray) -> None:
        template[I_GREEDY] = 1 if self.greedy else 0
        self.floats[F_KEY_SCALE] = search_key_scale(self.grid, self.options)  # refuses as the reference does

    def _new_arrays(self, cells: int) -> dict[str, np.ndarray]:
        # Heap rows of open cells, read only for open cells; empty = the lazy scheme (4 neighbours).
        return {
            "pos": np.empty(cells if self.options.neighborhood == 8 else 0, dtype=self.index_dtype),
            "heap": heap_rows(min(INITIAL_HEAP_ROWS, max(cells, 16))),
        }

    def _step(self, ws, ints: np.ndarray, budget: int) -> int:
        m = self.map
        while True:
            ends = ws.ends
            status = best_first(m.moves, m.cost, m.offsets, m.steps, ints, self.floats, ws.stamp, ws.g, ws.parent,
                                ws.arrays["pos"], ws.arrays["heap"], ends.sources, ends.targets, ends.box,
                                ws.goal_mark, ws.ev_kind, ws.ev_cell, ws.ev_parent, ws.ev_value, budget)
            if status == HEAP_FULL:
                heap = ws.arrays["heap"]
                pos = ws.arrays["pos"]
                if pos.size and 2 * heap.shape[0] > np.iinfo(pos.dtype).max:  # heap rows outgrow int32 positions
                    ws.arrays["pos"] = pos.astype(np.int64)
                grown = heap_rows(2 * (heap.shape[0] - 1))
                size = ints[I_SIZE]
                grown[1:size + 1] = heap[1:size + 1]
                ws.arrays["heap"] = grown
            elif status == TRACE_FULL:
                ws.grow_events()
            else:
                return status


class AStarKernel(_BestFirstKernel):
    """Compiled A* (and weighted A*)."""


class DijkstraKernel(_BestFirstKernel):
    """Compiled Dijkstra: the zero heuristic, which the registry's options give it."""


class GreedyKernel(_BestFirstKernel):
    """Compiled greedy best-first search."""

    greedy = True

