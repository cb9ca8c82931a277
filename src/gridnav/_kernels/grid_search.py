"""Compiled search loops: A*, Dijkstra, greedy best-first and BFS on a padded grid.

Arrays in, arrays out, no Python objects in the loop. Every rule is the one of
the reference engine (:mod:`gridnav.search`), restated for flat arrays:

* The map is padded with one ring of blocked cells and flattened, so a cell is
  one integer ``i = (row + 1) * width + (col + 1)`` and a neighbour is
  ``i + OFFSET``: no bounds checks in the loop, a move off the map is never
  legal.
* ``moves[i]`` has bit ``k`` set when move ``k`` of
  :data:`gridnav.neighborhoods.OFFSETS` is legal from cell ``i`` (target free,
  corner rule met), computed once per map; neighbours are relaxed in that
  order.
* The open list is a binary heap of rows ``(f key, h key, insertion number,
  cell)`` compared in that order (:mod:`gridnav.tiebreak`). With 8
  neighbours it keeps one live row per open cell: when a cell's G improves,
  its row takes the smaller of its old and new keys in place (``pos[cell]`` is
  the row's index). The reference pushes a second entry instead and skips
  whichever pops last; both expand the cell at the smaller key, so the pop
  order is the same. With 4 neighbours (where most re-pushes go straight to
  the hot entry, so tracking rows costs more than it saves) ``pos`` is empty
  and deletion is lazy, as in the reference: an entry whose cell is closed is
  skipped.
* Per-query state costs nothing to reset: ``stamp[i]`` holds ``2 * gen`` when
  the cell was reached in query ``gen`` and ``2 * gen + 1`` once it is closed;
  any smaller value means "not reached in this query", so ``g`` and ``parent``
  of such a cell are never read.

A search can stop before it ends and be resumed by calling the kernel again
with the same arrays: after ``budget`` expansions (so the caller can read the
clock, which compiled code cannot) and when the heap has no room for one more
expansion's pushes (so the caller can grow it; the kernel never allocates).

The integer state vector ``ints`` and the float vector ``floats`` are indexed
by the ``I_*`` and ``F_*`` constants below.
"""

from __future__ import annotations

import math

import numpy as np

from ..neighborhoods import SQRT2
from ..tiebreak import QUANTUM_SCALE
from ._jit import njit

# --- layout of ``ints`` (int64) ------------------------------------------------
I_START = 0          # padded index of the start
I_GOAL = 1           # padded index of the goal
I_WIDTH = 2          # padded width (cols + 2)
I_NEIGHBORS = 3      # 4 or 8
I_RULE = 4           # corner rule code (neighborhoods.CORNER_RULES); already in ``moves``
I_HEURISTIC = 5      # heuristic code (heuristics.HEURISTICS[...].code)
I_GREEDY = 6         # 1: priority h and first parent kept
I_MAX_EXPANSIONS = 7  # -1: no limit
I_HAS_COST = 8       # 1: the cost array holds entry costs
I_GEN = 9            # generation of this query (>= 1)
I_EXPANDED = 10      # state: cells closed so far
I_VISITED = 11       # state: distinct cells that entered the open list
I_COUNTER = 12       # state: insertions so far (the tie-break's last key)
I_SIZE = 13          # state: heap entries / BFS queue tail
I_HEAD = 14          # state: BFS queue head
I_STARTED = 15       # state: 1 once the start is in the open list
N_INTS = 16

# --- layout of ``floats`` (float64) ---------------------------------------------
F_WEIGHT = 0
F_H_SCALE = 1
N_FLOATS = 2

# --- what a kernel call returns ---------------------------------------------------
FOUND = 0
NO_PATH = 1
LIMIT_REACHED = 2
PAUSED = 3     # ``budget`` expansions done: read the clock, call again
HEAP_FULL = 4  # grow the heap (keep its rows), call again

# --- layout of ``offsets`` (int64): three blocks of 8, one entry per OFFSETS row --
O_FLAT = 0       # d_row * width + d_col
O_DR = 8         # d_row
O_DC = 16        # d_col
N_OFFSETS = 24

# Room one expansion needs in the heap: one push per neighbour (plus the hot entry).
PUSHES_PER_EXPANSION = 8
# The cell of a dead heap row: padded index 0 is a corner of the ring, never on the
# map, so writing its ``pos`` is harmless and it is never mistaken for a cell.
DEAD = 0

_OCTILE_DIAGONAL = SQRT2 - 2.0

# Heuristic codes, as in heuristics.HEURISTICS.
H_MANHATTAN = 0
H_EUCLIDEAN = 1
H_OCTILE = 2
H_CHEBYSHEV = 3
H_ZERO = 4


@njit(cache=True, inline="always")
def _key(value):
    """tiebreak.priority_key: the same float operations, then an int64."""
    return np.int64(math.floor(value * QUANTUM_SCALE + 0.5))


@njit(cache=True, inline="always")
def _estimate(code, dr, dc):
    """heuristics.py's five formulas on absolute differences, same operations in the same order."""
    if code == H_OCTILE:
        return _OCTILE_DIAGONAL * float(min(dr, dc)) + float(dr + dc)
    if code == H_MANHATTAN:
        return float(dr + dc)
    if code == H_EUCLIDEAN:
        return math.sqrt(float(dr * dr + dc * dc))
    if code == H_CHEBYSHEV:
        return float(max(dr, dc))
    return 0.0


@njit(cache=True, inline="always")
def _before(f1, h1, o1, f2, h2, o2):
    """(f1, h1, o1) < (f2, h2, o2), evaluated without branches (ties on F are common)."""
    return (f1 < f2) | ((f1 == f2) & ((h1 < h2) | ((h1 == h2) & (o1 < o2))))


@njit(cache=True, inline="always")
def _less(heap, a, b):
    """Whether heap row ``a`` pops before row ``b``: lower f key, then h key, then insertion."""
    return _before(heap[a, 0], heap[a, 1], heap[a, 2], heap[b, 0], heap[b, 1], heap[b, 2])


@njit(cache=True)
def _sift_up(heap, pos, i, fkey, hkey, order, cell):
    """Place a row at the hole ``i``: move parents down until the row's place is found.

    ``pos[cell]`` follows every row that moves, so a cell's row can be found
    (and its key lowered) in place; an empty ``pos`` (lazy scheme) is not kept.
    """
    while i > 0:
        p = (i - 1) >> 1
        if _before(heap[p, 0], heap[p, 1], heap[p, 2], fkey, hkey, order):
            break
        heap[i, 0] = heap[p, 0]
        heap[i, 1] = heap[p, 1]
        heap[i, 2] = heap[p, 2]
        heap[i, 3] = heap[p, 3]
        if pos.size:
            pos[heap[p, 3]] = i
        i = p
    heap[i, 0] = fkey
    heap[i, 1] = hkey
    heap[i, 2] = order
    heap[i, 3] = cell
    if pos.size:
        pos[cell] = i


@njit(cache=True)
def _push(heap, pos, size, fkey, hkey, order, cell):
    """Insert a row into the heap of ``size`` rows (room is guaranteed); return the new size."""
    _sift_up(heap, pos, size, fkey, hkey, order, cell)
    return size + 1


@njit(cache=True)
def _pop(heap, pos, size):
    """Remove the first row; return its cell. ``size`` is the count before the pop.

    Bottom-up deletion: the hole left at the root walks down to a leaf along
    the smaller children (one comparison per level), then the former last row
    is sifted up from there. The last row is usually among the largest, so it
    rarely rises far: about half the comparisons of the textbook sift-down.
    """
    cell = heap[0, 3]
    last = size - 1
    if last == 0:
        return cell
    i = 0
    while True:
        child = 2 * i + 1
        if child >= last:
            break
        right = child + 1
        if right < last and _less(heap, right, child):
            child = right
        heap[i, 0] = heap[child, 0]
        heap[i, 1] = heap[child, 1]
        heap[i, 2] = heap[child, 2]
        heap[i, 3] = heap[child, 3]
        if pos.size:
            pos[heap[child, 3]] = i
        i = child
    # Now the hole is at i; place the former last row there and sift it up.
    _sift_up(heap, pos, i, heap[last, 0], heap[last, 1], heap[last, 2], heap[last, 3])
    return cell


@njit(cache=True)
def best_first(moves, cost, offsets, steps, ints, floats, stamp, g, parent, pos, heap, budget):
    """A* / Dijkstra (``I_GREEDY`` = 0) or greedy best-first search (1), resumable.

    ``offsets`` (laid out as the ``O_*`` blocks) and ``steps`` (step lengths)
    follow the rows of :data:`gridnav.neighborhoods.OFFSETS`. Returns one of ``FOUND``,
    ``NO_PATH``, ``LIMIT_REACHED``, ``PAUSED``, ``HEAP_FULL``.
    """
    width = ints[I_WIDTH]
    goal = ints[I_GOAL]
    goal_r = goal // width
    goal_c = goal - goal_r * width
    n_nbrs = ints[I_NEIGHBORS]
    hcode = ints[I_HEURISTIC]
    greedy = ints[I_GREEDY] != 0
    max_exp = ints[I_MAX_EXPANSIONS]
    has_cost = ints[I_HAS_COST] != 0
    seen = 2 * ints[I_GEN]
    closed = seen + 1
    weight = floats[F_WEIGHT]
    h_scale = floats[F_H_SCALE]
    capacity = heap.shape[0]
    indexed = pos.size > 0  # keys lowered in place; else re-pushes, as the reference

    expanded = ints[I_EXPANDED]
    visited = ints[I_VISITED]
    counter = ints[I_COUNTER]
    size = ints[I_SIZE]

    # 1) The open list starts with the start, G = 0.
    if ints[I_STARTED] == 0:
        start = ints[I_START]
        sr = start // width
        sc = start - sr * width
        h0 = _estimate(hcode, abs(sr - goal_r), abs(sc - goal_c)) * h_scale
        f0 = h0 if greedy else weight * h0
        stamp[start] = seen
        g[start] = 0.0
        parent[start] = -1
        size = _push(heap, pos, 0, _key(f0), _key(h0), counter, start)
        counter += 1
        visited = 1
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
        # 2) Take the lowest F off the open list; skip stale entries of closed cells.
        if has_hot:
            node = hot_cell
            has_hot = False
        else:
            node = _pop(heap, pos, size)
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
        if node == goal:
            status = FOUND
            break
        # 4) Relax every free, unclosed neighbour the corner rule allows.
        node_r = node // width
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
            h = _estimate(hcode, abs(vr - goal_r), abs(vc - goal_c)) * h_scale
            f = h if greedy else new_g + weight * h
            fk = _key(f)
            hk = _key(h)
            g[v] = new_g
            parent[v] = node
            # A new row beats the hot entry or heap row it is compared with only on
            # (f key, h key): its insertion number is the newest, so it loses ties.
            beats_hot = has_hot and ((fk < hot_f) | ((fk == hot_f) & (hk < hot_h)))
            if sv < seen or not indexed:  # a new entry (or a re-push, lazy scheme)
                if sv < seen:
                    visited += 1
                    stamp[v] = seen
                if beats_hot:
                    size = _push(heap, pos, size, hot_f, hot_h, hot_o, hot_cell)
                    hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                elif has_hot:
                    size = _push(heap, pos, size, fk, hk, counter, v)
                elif size == 0 or (fk < heap[0, 0]) | ((fk == heap[0, 0]) & (hk < heap[0, 1])):
                    has_hot = True
                    hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                else:
                    size = _push(heap, pos, size, fk, hk, counter, v)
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
                        _sift_up(heap, pos, i, hot_f, hot_h, hot_o, hot_cell)
                        hot_f, hot_h, hot_o, hot_cell = fk, hk, counter, v
                    elif not has_hot and (fk < heap[0, 0]) | ((fk == heap[0, 0]) & (hk < heap[0, 1])):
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
                        _sift_up(heap, pos, i, fk, hk, counter, v)
            counter += 1  # one insertion number per push or re-push, as in the reference

    if has_hot:  # back into the heap, so a paused search resumes from its arrays alone
        size = _push(heap, pos, size, hot_f, hot_h, hot_o, hot_cell)
    ints[I_EXPANDED] = expanded
    ints[I_VISITED] = visited
    ints[I_COUNTER] = counter
    ints[I_SIZE] = size
    return status


@njit(cache=True)
def breadth_first(moves, cost, offsets, steps, ints, stamp, g, parent, queue, budget):
    """Breadth-first search on the FIFO ``queue`` (one slot per cell), resumable.

    A cell is discovered once and keeps its first parent; ``g`` is the true
    cost (step x entry cost) of the path found. Returns ``FOUND``,
    ``NO_PATH``, ``LIMIT_REACHED`` or ``PAUSED``.
    """
    width = ints[I_WIDTH]
    goal = ints[I_GOAL]
    n_nbrs = ints[I_NEIGHBORS]
    max_exp = ints[I_MAX_EXPANSIONS]
    has_cost = ints[I_HAS_COST] != 0
    seen = 2 * ints[I_GEN]
    expanded = ints[I_EXPANDED]
    head = ints[I_HEAD]
    tail = ints[I_SIZE]

    if ints[I_STARTED] == 0:
        start = ints[I_START]
        stamp[start] = seen
        g[start] = 0.0
        parent[start] = -1
        queue[0] = start
        head = 0
        tail = 1
        ints[I_STARTED] = 1

    status = NO_PATH
    done = 0
    while head < tail:
        if done >= budget:
            status = PAUSED
            break
        node = queue[head]
        head += 1
        if max_exp >= 0 and expanded >= max_exp:
            status = LIMIT_REACHED
            break
        expanded += 1
        done += 1
        if node == goal:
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

    ints[I_EXPANDED] = expanded
    ints[I_VISITED] = tail
    ints[I_HEAD] = head
    ints[I_SIZE] = tail
    return status


@njit(cache=True)
def trace_path(parent, goal, width):
    """The path start -> goal as an (N, 2) int64 array of unpadded (row, col), and its diagonal count."""
    n = 0
    node = goal
    while node >= 0:
        n += 1
        node = parent[node]
    path = np.empty((n, 2), dtype=np.int64)
    node = goal
    diagonal = 0
    i = n - 1
    prev_r = -1
    prev_c = -1
    while node >= 0:
        r = node // width
        c = node - r * width
        path[i, 0] = r - 1
        path[i, 1] = c - 1
        if i < n - 1 and r != prev_r and c != prev_c:
            diagonal += 1
        prev_r = r
        prev_c = c
        i -= 1
        node = parent[node]
    return path, diagonal
