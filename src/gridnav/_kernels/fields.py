"""Compiled distance fields: multi-source Dijkstra over the padded map.

The rules are those of the reference (:mod:`gridnav.search.fields`), restated
for flat arrays: the map is :class:`gridnav._kernels.engine.PaddedMap` (a ring
of blocked cells, one byte of legal moves per cell), the open list is the heap
of :mod:`gridnav._kernels.heap` on rows ``(G key, 0, insertion number,
cell)``. Each open cell has one row (``pos[cell]``), whose key is lowered in
place when the cell's G improves; the reference pushes a second entry and
skips the stale one, which pops the same sequence (the row keeps its older
insertion number when the two keys tie once quantised, as the older entry
would pop first). So the field, the nearest-source array and the order of
expansions are the reference's, to the last bit.

Most maps take a faster exact queue, :func:`bucket_field`: keys fall into
buckets of width ``W`` (half the cheapest move, so a cell expanded from bucket
``b`` always lands in a later bucket), kept in a ring of ``B`` buckets (enough
for the dearest move). A bucket is sorted (stable, by key) when its turn comes
and consumed in that order; entries enter a bucket in insertion order, so it
pops exactly the (key, insertion number) sequence of the heap. Deletion is
lazy, as in the reference: an improved cell is appended again (unless its key
ties the old one, whose older entry pops first anyway) and a popped entry of a
closed cell is skipped. Where the cost map's spread of costs would need more
than :data:`MAX_BUCKETS` buckets, the heap kernel :func:`field_kernel` runs.

A field visits every reachable cell once, so there are no generation stamps:
each call gets fresh arrays. Per padded cell: legal moves 1 byte, closed flag
1, field 8, nearest source 4 (14 bytes; 22 with a cost array), plus 16 bytes
per queued entry (the heap kernel: 4 bytes of heap position per cell and 32
per heap row).
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .engine import PaddedMap
from .heap import heap_rows, pop, push, sift_up
from ..tiebreak import field_key_scale
from .keys import key

__all__ = ["field_kernel", "bucket_field", "compiled_field", "MAX_BUCKETS"]

# Slots of the kernels' ``state`` vector, so a call that stopped for more room resumes.
S_STARTED = 0
S_SIZE = 1      # heap rows (heap kernel)
S_COUNTER = 2   # insertions so far (heap kernel)
S_BUCKET = 3    # absolute index of the bucket being consumed (bucket kernel)
S_AT = 4        # next entry of that bucket's sorted list
S_COUNT = 5     # entries in that list
S_PENDING = 6   # entries waiting in the other buckets
S_FULLEST = 7   # an upper bound on the entries of any bucket
N_STATE = 8
# Returned by the kernels.
DONE = 0
HEAP_FULL = 1
# The largest ring of buckets the bucket kernel uses (B is about 3 x the ratio of the dearest move
# to the cheapest, so uniform maps need 5 and cost maps with costs 1..100 about 290).
MAX_BUCKETS = 4096
INITIAL_BUCKET_ROWS = 4096
# One expansion opens at most eight cells.
PUSHES_PER_EXPANSION = 8
INITIAL_HEAP_ROWS = 4096


@njit(cache=True)
def field_kernel(moves, cost, offsets, steps, n_nbrs, sources, to_sources, has_cost, limit, key_scale,
                 dist, nearest, closed, pos, heap, state):
    """Fill ``dist`` and ``nearest`` (padded, ``dist`` starting at inf); return ``DONE`` or ``HEAP_FULL``.

    ``sources`` are padded indices of free, distinct cells; ``to_sources``
    selects the reversed moves (a move's cost is that of the cell it leaves in
    the search, i.e. the cell entered on the way to the source); cells whose G
    would exceed ``limit`` are never opened.
    """
    size = state[S_SIZE]
    counter = state[S_COUNTER]
    # 1) Every source enters the open list with G = 0.
    if state[S_STARTED] == 0:
        zero = key(0.0, key_scale)
        for i in range(sources.size):
            s = sources[i]
            dist[s] = 0.0
            nearest[s] = i
            size = push(heap, pos, size, zero, 0, counter, s)
            counter += 1
        state[S_STARTED] = 1
    capacity = heap.shape[0] - 1
    status = DONE
    while size > 0:
        if size + PUSHES_PER_EXPANSION > capacity:
            status = HEAP_FULL
            break
        # 2) Take the lowest G off the open list and close it (one row per open cell: never stale).
        node = pop(heap, pos, size)
        size -= 1
        closed[node] = 1
        g_node = dist[node]
        leave = cost[node] if has_cost else 1.0
        src = nearest[node]
        legal = moves[node]
        # 3) Relax every legal neighbour by the cost of the move in the field's direction.
        for k in range(n_nbrs):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            if closed[v]:
                continue
            if to_sources:
                new_g = g_node + steps[k] * leave
            elif has_cost:
                new_g = g_node + steps[k] * cost[v]
            else:
                new_g = g_node + steps[k] * 1.0
            old = dist[v]
            if new_g > limit or new_g >= old:
                continue
            fk = key(new_g, key_scale)
            if old == np.inf:
                size = push(heap, pos, size, fk, 0, counter, v)
            else:
                i = pos[v]
                if fk < heap[i, 0]:  # on a tie the row keeps its older insertion number
                    sift_up(heap, pos, i, fk, 0, counter, v)
            dist[v] = new_g
            nearest[v] = src
            counter += 1
    state[S_SIZE] = size
    state[S_COUNTER] = counter
    return status


@njit(cache=True)
def bucket_field(moves, cost, offsets, steps, n_nbrs, sources, to_sources, has_cost, limit, key_scale, width_key,
                 dist, nearest, closed, bucket_key, bucket_cell, bucket_size, current, state):
    """:func:`field_kernel`'s field through the ring of buckets (module docstring); ``DONE`` or ``HEAP_FULL``.

    ``bucket_key`` / ``bucket_cell`` are ``(B, capacity)``; ``HEAP_FULL`` means a
    bucket might overflow in the next expansion: the caller doubles the
    capacity (of ``current`` too, the sorted cells of the bucket being consumed)
    and calls again.
    """
    n_buckets = bucket_key.shape[0]
    capacity = bucket_key.shape[1]
    if state[S_STARTED] == 0:
        # 1) Every source enters the open list with G = 0 (bucket 0, in order).
        zero = key(0.0, key_scale)
        for i in range(sources.size):
            s = sources[i]
            dist[s] = 0.0
            nearest[s] = i
            bucket_key[0, i] = zero
            bucket_cell[0, i] = s
        bucket_size[0] = sources.size
        state[S_PENDING] = sources.size
        state[S_FULLEST] = sources.size
        state[S_STARTED] = 1
    b_abs = state[S_BUCKET]
    at = state[S_AT]
    count = state[S_COUNT]
    pending = state[S_PENDING]
    fullest = state[S_FULLEST]
    status = DONE
    while True:
        if at == count:
            # 2) The next non-empty bucket, sorted by key (stable: ties keep the insertion order).
            if pending == 0:
                break
            b = b_abs % n_buckets
            while bucket_size[b] == 0:
                b_abs += 1
                b = b_abs % n_buckets
            count = bucket_size[b]
            ordered = True  # often so (always with 4 neighbours and no costs): then the sort is the identity
            for i in range(1, count):
                if bucket_key[b, i] < bucket_key[b, i - 1]:
                    ordered = False
                    break
            if ordered:
                for i in range(count):
                    current[i] = bucket_cell[b, i]
            else:
                order = np.argsort(bucket_key[b, :count], kind="mergesort")
                for i in range(count):
                    current[i] = bucket_cell[b, order[i]]
            bucket_size[b] = 0
            pending -= count
            at = 0
            fullest = 0
            for i in range(n_buckets):
                fullest = max(fullest, bucket_size[i])
        if fullest + PUSHES_PER_EXPANSION > capacity:
            status = HEAP_FULL
            break
        # 3) Take the next cell; an entry of a closed cell is stale.
        node = current[at]
        at += 1
        if closed[node]:
            continue
        closed[node] = 1
        g_node = dist[node]
        leave = cost[node] if has_cost else 1.0
        src = nearest[node]
        legal = moves[node]
        # 4) Relax every legal neighbour by the cost of the move in the field's direction.
        for k in range(n_nbrs):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            if closed[v]:
                continue
            if to_sources:
                new_g = g_node + steps[k] * leave
            elif has_cost:
                new_g = g_node + steps[k] * cost[v]
            else:
                new_g = g_node + steps[k] * 1.0
            old = dist[v]
            if new_g > limit or new_g >= old:
                continue
            fk = key(new_g, key_scale)
            if old == np.inf or fk < key(old, key_scale):  # on a tie the older entry pops first: no new one
                b = (fk // width_key) % n_buckets
                j = bucket_size[b]
                bucket_key[b, j] = fk
                bucket_cell[b, j] = v
                bucket_size[b] = j + 1
                fullest = max(fullest, j + 1)
                pending += 1
            dist[v] = new_g
            nearest[v] = src
    state[S_BUCKET] = b_abs
    state[S_AT] = at
    state[S_COUNT] = count
    state[S_PENDING] = pending
    state[S_FULLEST] = fullest
    return status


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
    """The kernels' ``(field, nearest)`` for free, distinct ``sources``; as :func:`gridnav.search.fields.dijkstra_field`.

    ``queue``: ``"auto"`` (buckets when the ring is small enough, else the
    heap), ``"heap"`` or ``"buckets"`` (for tests; falls back to the heap
    where buckets cannot be used).
    """
    m = PaddedMap(grid, neighborhood, corner_cutting)
    rows, cols = grid.shape
    padded = np.array([(r + 1) * m.width + c + 1 for r, c in sources], dtype=np.int64)
    dist = np.full(m.cells, np.inf)
    index = np.int32 if m.cells <= 2**31 - 1 else np.int64
    nearest = np.full(m.cells, -1, dtype=index)
    closed = np.zeros(m.cells, dtype=np.uint8)
    state = np.zeros(N_STATE, dtype=np.int64)
    limit = np.inf if max_cost is None else float(max_cost)
    common = (m.moves, m.cost, m.offsets, m.steps, neighborhood, padded, direction == "to_sources",
              grid.cost is not None, limit, field_key_scale(grid))
    ring = None if queue == "heap" else bucket_ring(grid, neighborhood)
    if ring is not None:
        width, n_buckets = ring
        capacity = max(INITIAL_BUCKET_ROWS, PUSHES_PER_EXPANSION + len(padded))
        keys = np.empty((n_buckets, capacity), dtype=np.int64)
        cells = np.empty((n_buckets, capacity), dtype=np.int64)
        sizes = np.zeros(n_buckets, dtype=np.int64)
        current = np.empty(capacity, dtype=np.int64)
        while bucket_field(*common, width, dist, nearest, closed, keys, cells, sizes, current, state) == HEAP_FULL:
            capacity *= 2
            keys, cells = _widen(keys, capacity), _widen(cells, capacity)
            current = np.concatenate([current, np.empty(capacity - len(current), dtype=np.int64)])
    else:
        pos = np.empty(m.cells, dtype=index)
        heap = heap_rows(max(16, min(m.cells, INITIAL_HEAP_ROWS)))
        while field_kernel(*common, dist, nearest, closed, pos, heap, state) == HEAP_FULL:
            grown = heap_rows(2 * (heap.shape[0] - 1))
            size = state[S_SIZE]
            grown[1:size + 1] = heap[1:size + 1]
            heap = grown
    field = dist.reshape(rows + 2, m.width)[1:-1, 1:-1].copy()
    near = nearest.reshape(rows + 2, m.width)[1:-1, 1:-1].astype(np.int64)
    return field, near


def _widen(rows: np.ndarray, capacity: int) -> np.ndarray:
    grown = np.empty((rows.shape[0], capacity), dtype=rows.dtype)
    grown[:, :rows.shape[1]] = rows
    return grown
