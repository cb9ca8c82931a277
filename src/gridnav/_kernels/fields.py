"""Compiled distance fields: multi-source Dijkstra over the padded map, on the search frame.

The rules are those of the reference (:mod:`gridnav.search.fields`), restated
for flat arrays: the map is :class:`gridnav._kernels.engine.PaddedMap` (a ring
of blocked cells, one byte of legal moves per cell), the buffers a
:class:`gridnav._kernels.driver.Workspace` made for the call (a field visits
every reachable cell once, so there are no generation stamps), its growth the
driver's (:func:`gridnav._kernels.driver.resume`). One kernel,
:func:`distance_field`, relaxes every cell's neighbours once, in one place,
and takes its open list from one of two exact queues:

* **a ring of buckets** (most maps): keys fall into buckets of width ``W``
  (half the cheapest move, so a cell expanded from bucket ``b`` always lands in
  a later bucket), kept in a ring of ``B`` buckets (enough for the dearest
  move). A bucket is sorted (stable, by key) when its turn comes and consumed
  in that order; entries enter a bucket in insertion order, so it pops exactly
  the (key, insertion number) sequence of a heap. Deletion is lazy, as in the
  reference: an improved cell is appended again (unless its key ties the old
  one, whose older entry pops first anyway) and a popped entry of a closed cell
  is skipped;
* **the frame's open list** (:mod:`gridnav._kernels.open_list`), where the
  cost map's spread of costs would need more than :data:`MAX_BUCKETS` buckets:
  rows ``(G key, 0, insertion number, cell)``, each open cell's key lowered in
  place (``pos``), which pops the sequence of the reference's heap with stale
  entries.

So the field, the nearest-source array and the order of expansions are the
reference's, to the last bit. Per padded cell: legal moves 1 byte, closed flag
1, field 8, nearest source 4 (14 bytes; 22 with a cost array), plus 16 bytes
per queued entry (the heap: 4 bytes of heap position per cell and 32 per heap
row).

**A lazy field** (:class:`LazyField`) is the same Dijkstra from one source,
resumable: :func:`lazy_field_value` settles cells only until the cell asked
for is settled, and keeps its state in arrays for the next ask (the obstacle
heuristic of Hybrid A*, which reads the field around the query only, as Nav2's
Smac computes its ``ObstacleHeuristic`` on demand). The same moves, the same
``move_cost`` and the same additions in the same order give every settled
cell the bits of the whole field: a Dijkstra with positive moves settles a
cell at the least, over its neighbours settled before it (the cells of a lower
value, in whatever order ties and keys put them), of ``value + move``, so its
values do not depend on the pop order (tests/test_fields.py checks it against
:func:`compiled_field` in random orders of asks). A new source is a new
generation of the stamps (nothing cleared); the open list is the frame's with
heap positions, which never holds more rows than the cells reached (one live
entry per open cell, and at most one dead row per expansion: see
:func:`lazy_field_value`), so its heap is made once, one row per free cell.
"""

from __future__ import annotations

import numpy as np

from .._memory import check_fits
from ..tiebreak import field_key_scale
from ._jit import njit
from .driver import NO_BUDGET, Region, Workspace, resume
from .engine import PaddedMap, index_dtype
from .heap import heap_rows
from .keys import key
from .layout import (
    ENDS_DATA, ENDS_SOURCES, FOUND, M_BUCKET_WIDTH, M_BUCKETS, M_HAS_COST, M_NEIGHBORS, M_TO_SOURCES, M_WIDTH,
    MF_KEY_SCALE, MF_LIMIT, ROWS_PER_EXPANSION, S_AT, S_BUCKET, S_COUNT, S_COUNTER, S_EXPANDED, S_FULLEST, S_PENDING,
    S_SIZE, W_G, W_PARENT, W_POS, W_STAMP, X_BUCKET_CELL, X_BUCKET_KEY, X_BUCKET_SIZE, X_CURRENT, X_ENDS, X_HEAP,
    X_SCRATCH,
)
from .open_list import (
    MAX_GENERATION, OL_SIZE, cell_array, cell_state, extra_array, full, heap_array, map_arrays, move_cost, neighbour,
    ol_empty, ol_flush, ol_lower, ol_new, ol_pop_live, ol_push,
)

__all__ = ["distance_field", "compiled_field", "bucket_ring", "sort_bucket", "MAX_BUCKETS", "LazyField",
           "lazy_field_start", "lazy_field_value"]

# The largest ring of buckets the bucket queue uses (B is about 3 x the ratio of the dearest move
# to the cheapest, so uniform maps need 5 and cost maps with costs 1..100 about 290).
MAX_BUCKETS = 4096
INITIAL_BUCKET_ROWS = 4096
# One expansion opens at most eight cells.
PUSHES_PER_EXPANSION = 8
INITIAL_HEAP_ROWS = 4096


@njit(cache=True)
def sort_bucket(keys, cells, count, current, scratch_keys, scratch_cells):
    """The first ``count`` ``cells`` in the order of their ``keys``, ties in the order given, into ``current``.

    A bottom-up merge sort, taking from the left run on ties (stable, so the
    order is what ``np.argsort(kind="mergesort")`` gives) and skipped when the
    keys are already in order (as they always are with 4 neighbours and no
    costs); ``keys`` and ``cells`` are used as scratch too.
    """
    ordered = True
    for i in range(1, count):
        if keys[i] < keys[i - 1]:
            ordered = False
            break
    if not ordered:
        src_k, src_c, dst_k, dst_c = keys, cells, scratch_keys, scratch_cells
        run = 1
        while run < count:
            for lo in range(0, count, 2 * run):
                mid = min(lo + run, count)
                hi = min(lo + 2 * run, count)
                a, b = lo, mid
                for o in range(lo, hi):
                    if b < hi and (a >= mid or src_k[b] < src_k[a]):
                        dst_k[o] = src_k[b]
                        dst_c[o] = src_c[b]
                        b += 1
                    else:
                        dst_k[o] = src_k[a]
                        dst_c[o] = src_c[a]
                        a += 1
            src_k, src_c, dst_k, dst_c = dst_k, dst_c, src_k, src_c
            run *= 2
        cells = src_c
    for i in range(count):
        current[i] = cells[i]


@njit(cache=True, _nrt=False)
def distance_field(mbuf, wbuf, xbuf, start, goal, fresh, trace, budget):
    """Fill the field (``W_G``, inf where no source reaches) and the nearest source (``W_PARENT``, -1 there).

    The sources are the ``X_ENDS`` array's (padded indices of free, distinct
    cells); ``M_TO_SOURCES`` selects the reversed moves (a move costs what the
    cell it leaves in the search costs, the cell entered on the way to the
    source); cells whose G would exceed ``MF_LIMIT`` are never opened;
    ``M_BUCKETS`` is the ring's size (0: the heap). The frame kernels'
    signature and return value (``start``, ``goal``, ``trace`` and ``budget``
    unused; ``FOUND`` once the field is complete, else ``FULL``).
    """
    head, floats, offsets, steps, moves, cost = map_arrays(mbuf)
    state = cell_state(wbuf)
    closed = cell_array(wbuf, W_STAMP).view(np.uint8)
    dist = cell_array(wbuf, W_G).view(np.float64)
    nearest = cell_array(wbuf, W_PARENT)
    pos = cell_array(wbuf, W_POS)
    heap = heap_array(xbuf, X_HEAP)
    ends = extra_array(xbuf, X_ENDS)
    sources = ends[ENDS_DATA:ENDS_DATA + ends[ENDS_SOURCES]]
    n_nbrs = head[M_NEIGHBORS]
    has_cost = head[M_HAS_COST] != 0
    to_sources = head[M_TO_SOURCES] != 0
    n_buckets = head[M_BUCKETS]
    buckets = n_buckets > 0
    width_key = max(head[M_BUCKET_WIDTH], 1)
    limit = floats[MF_LIMIT]
    key_scale = floats[MF_KEY_SCALE]
    lanes = max(n_buckets, 1)
    bucket_key = extra_array(xbuf, X_BUCKET_KEY).reshape(lanes, -1)
    bucket_cell = extra_array(xbuf, X_BUCKET_CELL).reshape(lanes, -1)
    bucket_size = extra_array(xbuf, X_BUCKET_SIZE)
    current = extra_array(xbuf, X_CURRENT)
    scratch = extra_array(xbuf, X_SCRATCH).reshape(2, -1)
    capacity = bucket_key.shape[1] if buckets else heap.shape[0] - 1
    ol = ol_new(state[S_SIZE])
    counter = state[S_COUNTER]
    expanded = state[S_EXPANDED]
    b_abs = state[S_BUCKET]
    at = state[S_AT]
    count = state[S_COUNT]
    pending = state[S_PENDING]
    fullest = state[S_FULLEST]

    # 1) Every source enters the open list with G = 0 (bucket 0, in order).
    if fresh:
        dist[:] = np.inf
        nearest[:] = -1
        zero = key(0.0, key_scale)
        for i in range(sources.size):
            s = sources[i]
            dist[s] = 0.0
            nearest[s] = i
            if buckets:
                bucket_key[0, i] = zero
                bucket_cell[0, i] = s
            else:
                ol = ol_push(heap, pos, ol, counter, zero, 0, s)
                counter += 1
        if buckets:
            bucket_size[0] = sources.size
            pending = sources.size
            fullest = sources.size

    status = FOUND
    while True:
        # 2) The lowest G: the next cell of the sorted bucket, or the front of the heap.
        if buckets:
            if at == count:
                if pending == 0:
                    break
                b = b_abs % n_buckets
                while bucket_size[b] == 0:  # the next non-empty bucket, sorted by key (ties in insertion order)
                    b_abs += 1
                    b = b_abs % n_buckets
                count = bucket_size[b]
                sort_bucket(bucket_key[b], bucket_cell[b], count, current, scratch[0], scratch[1])
                bucket_size[b] = 0
                pending -= count
                at = 0
                fullest = 0
                for i in range(n_buckets):
                    fullest = max(fullest, bucket_size[i])
            if fullest + PUSHES_PER_EXPANSION > capacity:
                status = full(state, X_BUCKET_KEY, 0)
                break
            node = current[at]
            at += 1
            if closed[node]:  # a stale entry
                continue
        else:
            if ol_empty(ol):
                break
            if ol[OL_SIZE] + ROWS_PER_EXPANSION > capacity:
                status = full(state, X_HEAP, 0)
                break
            node, ol = ol_pop_live(heap, pos, ol, closed, 1)
            if node < 0:
                break
        # 3) Close it; relax every legal neighbour by the cost of the move in the field's direction.
        closed[node] = 1
        expanded += 1
        g_node = dist[node]
        leave = cost[node] if has_cost else 1.0
        src = nearest[node]
        legal = moves[node]
        for k in range(n_nbrs):
            v = neighbour(legal, k, node, offsets, closed, 1)[0]
            if v < 0:
                continue
            new_g = g_node + move_cost(steps, cost, has_cost, k, v, leave, to_sources)
            old = dist[v]
            if new_g > limit or new_g >= old:
                continue
            fk = key(new_g, key_scale)
            if buckets:
                if old == np.inf or fk < key(old, key_scale):  # on a tie the older entry pops first: no new one
                    b = (fk // width_key) % n_buckets
                    j = bucket_size[b]
                    bucket_key[b, j] = fk
                    bucket_cell[b, j] = v
                    bucket_size[b] = j + 1
                    fullest = max(fullest, j + 1)
                    pending += 1
            else:
                if old == np.inf:
                    ol = ol_push(heap, pos, ol, counter, fk, 0, v)
                else:  # on a tie the row keeps its older insertion number
                    ol = ol_lower(heap, pos, ol, counter, fk, 0, v)
                counter += 1
            dist[v] = new_g
            nearest[v] = src
    state[S_SIZE] = ol_flush(heap, pos, ol)
    state[S_COUNTER] = counter
    state[S_EXPANDED] = expanded
    state[S_BUCKET] = b_abs
    state[S_AT] = at
    state[S_COUNT] = count
    state[S_PENDING] = pending
    state[S_FULLEST] = fullest
    return status, expanded, expanded, 0, 0.0, 0.0


def bucket_ring(grid, neighborhood: int) -> tuple[int, int] | None:
    """``(W, B)``: the bucket width (in key units) and ring size for ``grid``, or None (use the heap)."""
    from ..neighborhoods import neighbor_offsets
    from ..tiebreak import priority_key

    free = ~grid.blocked
    if grid.cost is None:
        cheapest, dearest = 1.0, 1.0
    else:
        costs = grid.cost[free]
        cheapest, dearest = float(costs.min()), float(costs.max())
    longest = max(step for _, _, step in neighbor_offsets(neighborhood))
    scale = field_key_scale(grid)
    width = priority_key(cheapest, scale) // 2  # a move costs at least 2W - 1 in keys: it always leaves its bucket
    if width < 1:
        return None
    n_buckets = priority_key(longest * dearest, scale) // width + 3
    return (width, n_buckets) if n_buckets <= MAX_BUCKETS else None


def compiled_field(grid, sources, neighborhood: int, corner_cutting: str, direction: str,
                   max_cost: float | None, queue: str = "auto") -> tuple[np.ndarray, np.ndarray]:
    """The kernel's ``(field, nearest)`` for free, distinct ``sources``; as :func:`gridnav.search.fields.dijkstra_field`.

    ``queue``: ``"auto"`` (buckets when the ring is small enough, else the
    heap), ``"heap"`` or ``"buckets"`` (for tests; falls back to the heap
    where buckets cannot be used).
    """
    m = PaddedMap(grid, neighborhood, corner_cutting)
    rows, cols = grid.shape
    padded = np.array([(r + 1) * m.width + c + 1 for r, c in sources], dtype=np.int64)
    ring = None if queue == "heap" else bucket_ring(grid, neighborhood)
    m.thaw()
    m.ints[M_TO_SOURCES] = 1 if direction == "to_sources" else 0
    m.floats[MF_LIMIT] = np.inf if max_cost is None else float(max_cost)
    m.floats[MF_KEY_SCALE] = field_key_scale(grid)
    cells = (Region(W_STAMP, np.uint8), Region(W_G, np.float64), Region(W_PARENT, "index"))
    extra = [Region(X_ENDS, np.int64, rows=ENDS_DATA + len(padded))]
    if ring is not None:
        width, n_buckets = ring
        m.ints[M_BUCKET_WIDTH], m.ints[M_BUCKETS] = width, n_buckets
        capacity = max(INITIAL_BUCKET_ROWS, PUSHES_PER_EXPANSION + len(padded))
        ring_group = (X_BUCKET_KEY, X_BUCKET_CELL, X_CURRENT, X_SCRATCH)
        extra += [Region(X_BUCKET_KEY, np.int64, rows=capacity, lanes=n_buckets, group=ring_group),
                  Region(X_BUCKET_CELL, np.int64, rows=capacity, lanes=n_buckets, group=ring_group),
                  Region(X_CURRENT, np.int64, rows=capacity, group=ring_group),
                  Region(X_SCRATCH, np.int64, rows=capacity, lanes=2, group=ring_group),
                  Region(X_BUCKET_SIZE, np.int64, rows=n_buckets)]
    else:
        cells += (Region(W_POS, "index"),)
        extra.append(Region(X_HEAP, np.int64, 4, max(16, min(m.cells, INITIAL_HEAP_ROWS)) + 1))
    m.freeze()
    ws = Workspace(m.cells, cells, tuple(extra), index_dtype(m.cells))
    ends = ws.extra_array(X_ENDS)
    ends[ENDS_SOURCES] = len(padded)
    ends[ENDS_DATA:ENDS_DATA + len(padded)] = padded
    first = distance_field(m.buffer, ws.buffer, ws.extra, -1, -1, 1, 0, NO_BUDGET)
    resume(distance_field, m.buffer, ws, -1, -1, 0, first, None)
    field = ws.cell_array(W_G, np.float64)[:m.cells].reshape(rows + 2, m.width)[1:-1, 1:-1].copy()
    near = ws.cell_array(W_PARENT)[:m.cells].reshape(rows + 2, m.width)[1:-1, 1:-1].astype(np.int64)
    return field, near


# ------------------------------------------------------------------------------ the lazy field
# Slots of a lazy field's int64 state: the generation of its stamps, its source (padded; -1 before the first),
# the heap's rows and the insertion counter between asks, the cells settled for this source, whether the
# open list ran empty (every cell not settled then is out of reach: inf).
LF_GEN, LF_SOURCE, LF_SIZE, LF_COUNTER, LF_SETTLED, LF_EXHAUSTED = range(6)
LF_SLOTS = 6


@njit(cache=True)
def lazy_field_start(field, source):
    """Begin the field of padded cell ``source``: the next generation of the stamps (every cell unreached, nothing
    cleared but once every ~10**9 sources), the source at 0 on an empty open list."""
    mbuf, stamp, dist, pos, heap, state = field
    gen = state[LF_GEN]
    if gen >= MAX_GENERATION:
        stamp[:] = 0
        gen = 0
    gen += 1
    key_scale = map_arrays(mbuf)[1][MF_KEY_SCALE]
    state[LF_GEN], state[LF_SOURCE], state[LF_SETTLED], state[LF_EXHAUSTED] = gen, source, 0, 0
    stamp[source] = 2 * gen
    dist[source] = 0.0
    state[LF_SIZE] = ol_flush(heap, pos, ol_push(heap, pos, ol_new(0), 0, key(0.0, key_scale), 0, source))
    state[LF_COUNTER] = 1


@njit(cache=True)
def lazy_field_value(field, row, col):
    """The field at ``(row, col)``: the Dijkstra of :func:`distance_field` resumed until that cell is settled
    (``inf`` when the open list runs empty first: no path to the source), its state kept for the next ask.

    ``field`` is :attr:`LazyField.arrays`. Each expansion relaxes the cell's legal moves as the whole-field
    kernel's heap queue does (``move_cost``, a new key only when it is lower, the open list's ``ol_lower``
    in place). Rows of the heap: an open cell has one live entry (a row or the hot entry), and a dead row is
    left only by a lowering that takes the hot entry when there is none, which happens at most once per
    expansion (the hot entry then stays until the next pop); so rows <= open cells + expansions <= the cells
    reached, and a heap of one row per free cell never fills.
    """
    mbuf, stamp, dist, pos, heap, state = field
    head, floats, offsets, steps, moves, cost = map_arrays(mbuf)
    cell = (row + 1) * head[M_WIDTH] + col + 1
    gen = state[LF_GEN]
    seen, closed = 2 * gen, 2 * gen + 1
    if stamp[cell] == closed:
        return dist[cell]
    if state[LF_EXHAUSTED] != 0:
        return np.inf
    n_nbrs = head[M_NEIGHBORS]
    has_cost = head[M_HAS_COST] != 0
    to_sources = head[M_TO_SOURCES] != 0
    key_scale = floats[MF_KEY_SCALE]
    ol = ol_new(state[LF_SIZE])
    counter = state[LF_COUNTER]
    settled = state[LF_SETTLED]
    value = np.inf
    while True:
        # The cell of least G; none left: every cell not settled is out of reach.
        node, ol = ol_pop_live(heap, pos, ol, stamp, closed)
        if node < 0:
            state[LF_EXHAUSTED] = 1
            break
        # Close it; relax every legal neighbour by the cost of the move in the field's direction.
        stamp[node] = closed
        settled += 1
        g_node = dist[node]
        leave = cost[node] if has_cost else 1.0
        legal = moves[node]
        for k in range(n_nbrs):
            v, sv = neighbour(legal, k, node, offsets, stamp, closed)
            if v < 0:
                continue
            new_g = g_node + move_cost(steps, cost, has_cost, k, v, leave, to_sources)
            if sv == seen and new_g >= dist[v]:
                continue
            fk = key(new_g, key_scale)
            if sv != seen:
                stamp[v] = seen
                ol = ol_push(heap, pos, ol, counter, fk, 0, v)
            else:  # on a tie the row keeps its older insertion number
                ol = ol_lower(heap, pos, ol, counter, fk, 0, v)
            counter += 1
            dist[v] = new_g
        if node == cell:
            value = g_node
            break
    state[LF_SIZE] = ol_flush(heap, pos, ol)  # the hot entry back into the heap: the next ask resumes from the arrays
    state[LF_COUNTER] = counter
    state[LF_SETTLED] = settled
    return value


class LazyField:
    """The distance field from one source cell, computed only as far as it is asked (the module docstring).

    As :func:`gridnav.distance_field` with one source (``neighborhood``, ``corner_cutting``, ``direction``;
    no ``max_cost``): :meth:`start` takes a source, :meth:`value` (or :func:`lazy_field_value` on
    :attr:`arrays`, in compiled code) the field at a cell, equal to the whole field's to the last bit. The
    map's buffer may be shared by many lazy fields (:meth:`for_grid` makes one, :meth:`on_map` another
    field over it); a field's arrays are its own and mutated by every ask, so one field serves one query at
    a time. Per padded cell 4 bytes of stamps, 8 of values and 4 (8 beyond 2**31 cells) of heap positions,
    and 32 bytes of heap per free cell, the pages mapped only as a search reaches them.

    >>> import numpy as np, gridnav
    >>> grid = gridnav.Grid(np.array([[0, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=bool))
    >>> field = LazyField.for_grid(grid, neighborhood=8)
    >>> field.start((0, 0))
    >>> field.value(0, 2), field.settled
    (2.0, 3)
    >>> field.value(2, 0), field.value(1, 0), field.settled
    (6.0, inf, 7)
    >>> bool(gridnav.distance_field(grid, (0, 0))[2, 0] == field.value(2, 0))
    True
    """

    def __init__(self, padded: PaddedMap, free_cells: int):
        self.map = padded
        cells = padded.cells
        positions = index_dtype(cells)
        rows = max(1, free_cells)
        check_fits(f"a lazy distance field over {cells} cells", cells * (12 + positions.itemsize) + (rows + 1) * 32,
                   "plan on a part of the map, or a coarser one")
        self._stamp = np.zeros(cells, dtype=np.int32)  # zero pages: mapped only where a search writes
        self._dist = np.empty(cells)
        self._pos = np.empty(cells, dtype=positions)
        self._heap = heap_rows(rows)
        self._state = np.zeros(LF_SLOTS, dtype=np.int64)
        self._state[LF_SOURCE] = -1
        self._free_cells = free_cells
        #: What the compiled functions take: the map's buffer, stamps, values, heap positions, heap, state.
        self.arrays = (padded.buffer, self._stamp, self._dist, self._pos, self._heap, self._state)

    @classmethod
    def for_grid(cls, grid, neighborhood: int = 8, corner_cutting: str = "never",
                 direction: str = "to_sources") -> "LazyField":
        """A lazy field over ``grid`` (its blocked cells and costs) with the move rules of a distance field."""
        m = PaddedMap(grid, neighborhood, corner_cutting)
        m.thaw()
        m.ints[M_TO_SOURCES] = 1 if direction == "to_sources" else 0
        m.floats[MF_KEY_SCALE] = field_key_scale(grid)
        m.freeze()
        return cls(m, grid.free_count)

    def on_map(self) -> "LazyField":
        """Another lazy field over the same map (its buffer shared, its own arrays)."""
        return type(self)(self.map, self._free_cells)

    @property
    def source(self) -> tuple[int, int] | None:
        """The source cell ``(row, col)`` of the field, None before :meth:`start`."""
        s = int(self._state[LF_SOURCE])
        return None if s < 0 else (s // self.map.width - 1, s % self.map.width - 1)

    @property
    def settled(self) -> int:
        """Cells settled from the source so far."""
        return int(self._state[LF_SETTLED])

    def start(self, source: tuple[int, int]) -> None:
        """Begin the field of ``source`` (a cell on the map), whatever it held before."""
        lazy_field_start(self.arrays, (source[0] + 1) * self.map.width + source[1] + 1)

    def value(self, row: int, col: int) -> float:
        """The field at ``(row, col)`` (a cell on the map), settling cells until it is known."""
        return float(lazy_field_value(self.arrays, row, col))

    @property
    def nbytes(self) -> int:
        """Bytes of the field's own arrays (not the shared map), mapped or not."""
        return int(sum(a.nbytes for a in self.arrays[1:]))
