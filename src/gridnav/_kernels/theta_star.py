"""Compiled Theta* and Lazy Theta*.

Every rule is the one of the reference (:mod:`gridnav.search.theta_star`),
restated for flat arrays:

* Nodes (cell centres, or grid corners) live on their own padded grid: node
  ``(i, j)`` is ``(i + 1) * node_width + (j + 1)``, with a ring that no move
  reaches. ``moves[n]`` has bit ``k`` set when the unit move ``k`` of
  :data:`gridnav.neighborhoods.OFFSETS` has line of sight (the corner rule for
  centres, the any-angle rule for corners), computed once per map with NumPy;
  ``pinched[n]`` marks the corners no path may pass through. The node grid is
  the map buffer (:class:`NodeMap`): its moves, offsets and steps where every
  kernel has them, the cell map's costs, and as the kernel's own per-map
  arrays the node options (``T_*``), the padded cell map's blocked cells,
  the pinched corners and the clearance map.
* Segments are priced by :func:`gridnav._kernels.sight.segment` on the padded
  cell map, operation for operation as :func:`gridnav.geometry._walk`.
* With ``sight_clearance`` (``T_CLEARANCE``) a long segment also passes
  :func:`gridnav._kernels.sight.walk_clear` on the clearance map ``bits``, and
  the unit moves that do not keep the clearance are taken out of ``moves``
  once per map (:func:`clear_moves`): the reference's rule for every segment.
* The search is on the search frame (:mod:`gridnav._kernels.open_list`): the
  frame's pops, limit, closing, counters, trace events, pauses and growth, one
  compiled call per query that also writes the polyline. The open list deletes
  lazily, as the reference (a node reached more cheaply is entered again; the
  stale entry is skipped when popped), so the pop order, and with it every
  count and trace event, is the reference's. What the kernel writes itself:
  Lazy Theta*'s SetVertex between the limit and the closing (hence
  :func:`open_list.over_limit <gridnav._kernels.open_list.over_limit>` then
  :func:`open_list.settle <gridnav._kernels.open_list.settle>` rather than
  ``expand``), and UpdateVertex, whose new G and parent go to
  :func:`open_list.reach <gridnav._kernels.open_list.reach>`.
"""

from __future__ import annotations

import math

import numpy as np

from ..clearance import SegmentClearance
from ..geometry import vertex_pinched
from ..grid import Grid
from ..neighborhoods import CORNER_RULES, OFFSETS
from ..result import PlanResult, outcome
from ..spaces import node_space
from ..tiebreak import any_angle_key_scale
from ._jit import njit
from .driver import _FOUND, _NAN, _STATUS, INITIAL_PATH_ROWS, KernelSearch, Region, event_regions
from .engine import PaddedMap, legal_move_map
from .layout import (
    EVENTS_PER_EXPANSION, EV_UPDATE, FOUND, LIMIT_REACHED, MF_KEY_SCALE, O_DC, O_DR, PHASE_PATH, PHASE_SEARCH,
    ROWS_PER_EXPANSION, RUNNING, S_SIZE, W_G, W_PARENT, W_STAMP, X_HEAP, X_PATH,
)
from .open_list import (
    cell_state, end_call, event, event_arrays, heap_array, map_arrays, next_entry, ol_flush, ol_new,
    over_limit, own_array, path_array, reach, resume_query, search_arrays, search_options, settle,
)
from .sight import NO_SIGHT, clearance_bits, free_runs, sees, segment, walk_clear

__all__ = ["theta_star", "polyline", "ThetaStarKernel", "LazyThetaStarKernel", "NodeMap", "corner_move_map",
           "clear_moves"]

# --- the kernel's own per-map arrays (NodeMap) ------------------------------------------
OWN_OPTIONS = 0     # int64: the node options below
OWN_BLOCKED = 1     # uint8 per padded cell of the cell map: 1 blocked (the ring too)
OWN_PINCHED = 2     # uint8 per padded node: a corner no path may pass through
OWN_BITS = 3        # uint8 per padded cell with sight_clearance (one byte without): sight.OBSTACLE and sight.NEAR
OWN_RUN_COLS = 4    # uint8 per padded cell: the free run from it to higher columns (sight.free_runs)
OWN_RUN_ROWS = 5    # uint8 per padded cell: the free run from it to higher rows
# --- the node options (int64; T_LIMIT a float64 in its slot) --------------------------
T_CELL_WIDTH = 0    # padded cell-map width (cols + 2)
T_CORNERS = 1       # 1: nodes are grid corners
T_RULE = 2          # corner rule code (centres)
T_LAZY = 3          # 1: Lazy Theta* (uniform grids only)
T_CLEARANCE = 4     # 1: segments keep the clearance of ``bits`` (sight_clearance)
T_REACH = 5         # rows and columns around a near cell its obstacles can be (SegmentClearance.reach)
T_ROWS = 6          # map rows and columns (the clearance map's bounds)
T_COLS = 7
T_LIMIT = 8         # float64: the squared distance a segment keeps from every obstacle centre (SegmentClearance.limit)
N_T = 9
# Bytes per cell to add for a clearance map: its own byte, and room for scipy's distance transform with its
# indices and the squared distances, which peak at 69 bytes per cell (tracemalloc, 1000x1000) before the
# workspace exists: the 22 the planner counts anyway plus these 48 cover it.
CLEARANCE_BUILD_BYTES = 48


# The segment helpers take the padded node coordinates (row, col) the loop keeps (node ``(i, j)`` is at
# ``(i + 1, j + 1)``), so no flat index is divided back into coordinates per segment.
@njit(cache=True, inline="always")
def _price(blocked, cost, cell_width, corners, rule, has_cost, ar, ac, br, bc):
    return segment(blocked, cost, cell_width, corners, rule, has_cost, ar - 1, ac - 1, br - 1, bc - 1)


@njit(cache=True, inline="always")
def _sees(blocked, run_cols, run_rows, cell_width, corners, rule, ar, ac, br, bc):
    return sees(blocked, run_cols, run_rows, cell_width, corners, rule, ar - 1, ac - 1, br - 1, bc - 1)


@njit(cache=True, inline="always")
def _sees_clear(blocked, bits, cell_width, rows, cols, rule, reach_cells, limit, ar, ac, br, bc):
    return walk_clear(blocked, bits, cell_width, rows, cols, rule, True, reach_cells, limit, ar - 1, ac - 1, br - 1,
                      bc - 1)


@njit(cache=True, inline="always")
def _h(r, c, goal_r, goal_c, h_scale):
    dr = r - goal_r
    dc = c - goal_c
    return math.sqrt(float(dr * dr + dc * dc)) * h_scale


@njit(cache=True, _nrt=False)
def theta_star(mbuf, wbuf, xbuf, start, goal, fresh, trace, budget):
    """Theta* / Lazy Theta* (``T_LAZY``) from node ``start`` to node ``goal``: one query, resumable, as
    :func:`gridnav._kernels.best_first.best_first` (the path a polyline of nodes, by :func:`polyline`)."""
    head, floats, offsets, steps, moves, cost = map_arrays(mbuf)
    node_options = own_array(mbuf, head, OWN_OPTIONS).view(np.int64)
    blocked = own_array(mbuf, head, OWN_BLOCKED)
    pinched = own_array(mbuf, head, OWN_PINCHED)
    bits = own_array(mbuf, head, OWN_BITS)
    run_cols = own_array(mbuf, head, OWN_RUN_COLS)
    run_rows = own_array(mbuf, head, OWN_RUN_ROWS)
    state = cell_state(wbuf)
    stamp, g, parent = search_arrays(wbuf, W_STAMP, W_G, W_PARENT)
    no_pos = parent[:0]  # lazy deletion, as the reference
    heap = heap_array(xbuf, X_HEAP)
    ev = event_arrays(xbuf)
    node_width, n_nbrs, hcode, max_exp, has_cost, h_scale, key_scale = search_options(head, floats)
    cell_width = node_options[T_CELL_WIDTH]
    corners = node_options[T_CORNERS] != 0
    rule = node_options[T_RULE]
    lazy = node_options[T_LAZY] != 0
    clearance = node_options[T_CLEARANCE] != 0
    reach_cells = node_options[T_REACH]
    map_rows = node_options[T_ROWS]
    map_cols = node_options[T_COLS]
    limit = own_array(mbuf, head, OWN_OPTIONS).view(np.float64)[T_LIMIT]
    goal_r = goal // node_width
    goal_c = goal - goal_r * node_width
    tracing = trace != 0
    capacity = heap.shape[0] - 1
    room = ev[1].shape[0] - EVENTS_PER_EXPANSION - 1  # + 1: Lazy Theta*'s repair event

    gen, seen, closed, phase, expanded, visited, counter, events = resume_query(wbuf, state, xbuf, fresh)
    ol = ol_new(state[S_SIZE])

    # 1) The open list starts with the start, its own parent, G = 0.
    if fresh:
        start_r = start // node_width
        h0 = _h(start_r, start - start_r * node_width, goal_r, goal_c, h_scale)
        ol, events = reach(start, -1, 0.0, h0, h0, -1, seen, stamp, g, parent, heap, no_pos, ol, counter, key_scale,
                           tracing, ev, events)
        parent[start] = start  # its OPEN event names no parent
        counter += 1
        visited = 1

    status = RUNNING
    done = 0
    while phase == PHASE_SEARCH:
        # 2) Take the lowest F off the open list; skip stale entries of closed nodes.
        status, node, ol = next_entry(state, heap, no_pos, ol, stamp, closed, ROWS_PER_EXPANSION, done, budget,
                                      tracing, events, room)
        if status != RUNNING:
            break
        if over_limit(expanded, max_exp):
            status = LIMIT_REACHED
            break
        node_r = node // node_width
        node_c = node - node_r * node_width
        # 3) Lazy Theta*'s SetVertex: repair a parent that cannot see the node.
        up = parent[node]
        if lazy and up != node:
            up_r = up // node_width
            up_c = up - up_r * node_width
            if clearance:
                visible = _sees_clear(blocked, bits, cell_width, map_rows, map_cols, rule, reach_cells, limit,
                                      up_r, up_c, node_r, node_c)
            else:
                visible = _sees(blocked, run_cols, run_rows, cell_width, corners, rule, up_r, up_c, node_r, node_c)
            if not visible:
                best_g = math.inf
                best = node
                legal = moves[node]
                for k in range(8):
                    if (legal >> k) & 1 == 0:
                        continue
                    v = node + offsets[k]
                    if stamp[v] != closed:
                        continue
                    candidate = g[v] + steps[k]
                    if candidate < best_g:
                        best_g = candidate
                        best = v
                g[node] = best_g
                parent[node] = best
                up = best
                if tracing:
                    h = _h(node_r, node_c, goal_r, goal_c, h_scale)
                    events = event(ev, events, EV_UPDATE, node, best, best_g, h, best_g + h)
        # 4) Close it; stop once the goal is closed.
        status, phase, expanded, done, events = settle(state, node, stamp, closed, expanded, done, tracing, ev, events,
                                                       -1 if up == node else up, goal, False, stamp, gen)
        if phase != PHASE_SEARCH:
            break
        # 5) UpdateVertex for every neighbour that is not closed.
        g_node = g[node]
        g_up = g[up]
        if up == node:
            up_r = node_r
            up_c = node_c
        else:
            up_r = up // node_width
            up_c = up - up_r * node_width
        legal = moves[node]
        for k in range(8):
            if (legal >> k) & 1 == 0:
                continue
            v = node + offsets[k]
            sv = stamp[v]
            if sv == closed or (pinched[v] != 0 and v != goal):
                continue
            vr = node_r + offsets[O_DR + k]
            vc = node_c + offsets[O_DC + k]
            if has_cost:
                price = _price(blocked, cost, cell_width, corners, rule, has_cost, node_r, node_c, vr, vc)
            else:
                price = steps[k]
            if lazy:
                if up == node:
                    new_g = g_node + price
                    new_parent = node
                else:
                    dr = vr - up_r
                    dc = vc - up_c
                    new_g = g_up + math.sqrt(float(dr * dr + dc * dc))
                    new_parent = up
            else:
                new_g = g_node + price
                new_parent = node
                if up != node:
                    # Path 2 only when its lower bound could improve v (see the reference).
                    dr = vr - up_r
                    dc = vc - up_c
                    bound = g_up + math.sqrt(float(dr * dr + dc * dc)) * h_scale
                    old = g[v] if sv >= seen else math.inf
                    if bound >= old:
                        if not has_cost:
                            continue
                    elif not has_cost:
                        # Uniform: path 2 costs its length, the bound itself (h_scale is 1).
                        if clearance:
                            visible = _sees_clear(blocked, bits, cell_width, map_rows, map_cols, rule, reach_cells,
                                                  limit, up_r, up_c, vr, vc)
                        else:
                            visible = _sees(blocked, run_cols, run_rows, cell_width, corners, rule, up_r, up_c, vr, vc)
                        if visible:
                            new_g = bound
                            new_parent = up
                    elif bound <= new_g:
                        straight = _price(blocked, cost, cell_width, corners, rule, has_cost, up_r, up_c, vr, vc)
                        if straight != NO_SIGHT and g_up + straight <= new_g and (not clearance or _sees_clear(
                                blocked, bits, cell_width, map_rows, map_cols, rule, reach_cells, limit, up_r, up_c, vr,
                                vc)):
                            new_g = g_up + straight
                            new_parent = up
            if sv >= seen and new_g >= g[v]:
                continue
            h = _h(vr, vc, goal_r, goal_c, h_scale)
            if sv < seen:
                visited += 1
            ol, events = reach(v, new_parent, new_g, h, new_g + h, sv, seen, stamp, g, parent, heap, no_pos, ol,
                               counter, key_scale, tracing, ev, events)
            counter += 1

    state[S_SIZE] = ol_flush(heap, no_pos, ol)  # the hot entry back into the heap: a paused search resumes from it
    # 6) The polyline, into the workspace (the driver copies it out).
    rows, diagonal = np.int64(0), np.int64(0)
    if phase == PHASE_PATH:
        rows, diagonal = polyline(parent, goal, node_width, path_array(xbuf))
    return end_call(state, phase, status, expanded, visited, counter, events, rows, diagonal, g[goal])


@njit(cache=True)
def polyline(parent, goal, node_width, out):
    """The nodes from the start (its own parent) to ``goal``, written into ``out`` as unpadded ``(row, col)``.

    Returns the rows and 0 (no king moves to count: the result measures the
    polyline when its length is read), or, when ``out`` has fewer rows,
    nothing written and ``(rows, -1)``, as
    :func:`gridnav._kernels.open_list.cell_path`.
    """
    n = 1
    node = goal
    while parent[node] != node:
        n += 1
        node = parent[node]
    if n > out.shape[0]:
        return n, -1
    node = goal
    for i in range(n - 1, -1, -1):
        r = node // node_width
        out[i, 0] = r - 1
        out[i, 1] = node - r * node_width - 1
        node = parent[node]
    return n, 0


@njit(cache=True)
def clear_moves(moves, blocked, bits, offsets, width, rows, cols, reach_cells, limit):
    """Clear the bit of every unit move of ``moves`` (cell centres) whose step does not keep the clearance.

    A step's walk visits its two cells only, so a move from and to cells not
    marked NEAR is left as it is. Returns how many moves were taken out.
    """
    removed = 0
    for r in range(rows):
        for c in range(cols):
            a = (r + 1) * width + (c + 1)
            legal = moves[a]
            if legal == 0:
                continue
            for k in range(8):
                if (legal >> k) & 1 == 0:
                    continue
                b = a + offsets[k]
                br = b // width - 1
                bc = b - (br + 1) * width - 1
                if not walk_clear(blocked, bits, width, rows, cols, 0, False, reach_cells, limit, r, c, br, bc):
                    moves[a] &= np.uint8(255 - (1 << k))
                    removed += 1
    return removed


def corner_move_map(blocked: np.ndarray) -> np.ndarray:
    """Bit ``k`` per padded corner: the unit move ``k`` of ``OFFSETS`` obeys the any-angle rule.

    Orthogonal moves run along a cell edge and need a free cell beside it;
    diagonal moves cross one cell, which must be free (off-map cells are
    blocked). Shape ``(rows + 3, cols + 3)``: the corners plus a ring, 0 there.
    """
    rows, cols = blocked.shape
    free = np.zeros((rows + 2, cols + 2), dtype=bool)  # free[r + 1, c + 1]: cell (r, c) is free
    free[1:-1, 1:-1] = ~blocked

    def cell(dr: int, dc: int) -> np.ndarray:  # for every corner (i, j): cell (i + dr, j + dc) is free
        return free[1 + dr:rows + 2 + dr, 1 + dc:cols + 2 + dc]

    nw, ne, sw, se = cell(-1, -1), cell(-1, 0), cell(0, -1), cell(0, 0)
    legal = {(-1, 0): nw | ne, (0, 1): ne | se, (1, 0): sw | se, (0, -1): nw | sw,
             (-1, 1): ne, (1, 1): se, (1, -1): sw, (-1, -1): nw}
    bits = np.zeros((rows + 1, cols + 1), dtype=np.uint8)
    for k, (dr, dc, _) in enumerate(OFFSETS):
        bits |= legal[(dr, dc)].astype(np.uint8) << np.uint8(k)
    moves = np.zeros((rows + 3, cols + 3), dtype=np.uint8)
    moves[1:-1, 1:-1] = bits
    return moves


class NodeMap(PaddedMap):
    """The map buffer of the node grid (cell centres, or grid corners): the kernel's per-map part.

    The node grid's legal unit moves, offsets and steps (8 neighbours) where
    :class:`gridnav._kernels.engine.PaddedMap` has a cell map's, the cell
    map's costs, and the kernel's own arrays: the node options (``T_*``), the
    padded cell map's blocked cells (``blocked``), the pinched corners
    (``pinched``) and, with a clearance (cell centres), the clearance map
    (:func:`gridnav._kernels.sight.clearance_bits`), the unit moves that do
    not keep it taken out of the moves (:func:`clear_moves`). ``cells``,
    ``width``, ``shape`` and ``unpad`` are the node grid's (what a trace names).
    """

    def __init__(self, grid: Grid, nodes: str, corner_cutting: str, clearance: SegmentClearance | None = None):
        rows, cols = grid.shape
        self.corners = corners = nodes == "corners"
        shape = (rows + 1, cols + 1) if corners else (rows, cols)
        if corners:
            moves = corner_move_map(grid.blocked).reshape(-1)
        else:
            moves = legal_move_map(grid.blocked, 8, corner_cutting).reshape(-1)
        self.cell_width = cell_width = cols + 2
        node_cells = (shape[0] + 2) * (shape[1] + 2)
        self.clearance = clearance
        bits = clearance_bits(clearance) if clearance is not None else np.zeros(1, dtype=np.uint8)
        cells = (rows + 2) * cell_width
        self._lay_out(grid, shape, 8, moves, (8 * N_T, cells, node_cells, bits.size, cells, cells))
        self.thaw()
        node_options = self.own_array(OWN_OPTIONS).view(np.int64)
        node_options[T_CELL_WIDTH] = cell_width
        node_options[T_CORNERS] = 1 if corners else 0
        node_options[T_RULE] = CORNER_RULES[corner_cutting]
        node_options[T_ROWS], node_options[T_COLS] = rows, cols
        blocked = self.own_array(OWN_BLOCKED).reshape(rows + 2, cell_width)
        blocked[:] = 1
        blocked[1:-1, 1:-1] = grid.blocked
        free_runs(self.own_array(OWN_BLOCKED), cell_width, self.own_array(OWN_RUN_COLS), self.own_array(OWN_RUN_ROWS))
        if corners:
            self.own_array(OWN_PINCHED).reshape(rows + 3, cols + 3)[1:-1, 1:-1] = vertex_pinched(grid.blocked)
        self.own_array(OWN_BITS)[:] = bits
        if clearance is not None:
            node_options[T_CLEARANCE] = 1
            node_options[T_REACH] = clearance.reach
            self.own_array(OWN_OPTIONS).view(np.float64)[T_LIMIT] = clearance.limit
        # The unit moves without the clearance taken out. Always called, so the planner's first build loads the
        # function with the kernel.
        clear_moves(self.moves, self.own_array(OWN_BLOCKED), self.own_array(OWN_BITS), self.offsets, cell_width,
                    rows if clearance is not None else 0, cols, 0 if clearance is None else clearance.reach,
                    0.0 if clearance is None else clearance.limit)
        self.freeze()


class ThetaStarKernel(KernelSearch):
    """Drives :func:`theta_star` for one grid and options; workspaces reused across queries.

    Its own map (:class:`NodeMap`) replaces the cell map; the index dtype, the
    memory check, the workspaces shared by threads, the loading when the
    planner is built, the time-limit chunks and the buffers' growth are the
    driver's (:class:`gridnav._kernels.driver.KernelSearch`).
    """

    entry_points = (theta_star,)
    lazy = False

    def _padded_cells(self) -> int:
        rows, cols = self.grid.shape
        return (rows + 3) * (cols + 3) if self.options.nodes == "corners" else (rows + 2) * (cols + 2)

    def _bytes_per_cell(self) -> int:
        # stamp 4, g 8, parent 4 (8 above INT32_CELLS), moves, pinched and blocked 1 each, the free runs 2, costs
        # 8, and the temporaries of the move maps while they are built (under 2 measured with tracemalloc on
        # 1000x1000).
        per_cell = 4 + 8 + self.index_dtype.itemsize + 5 + (8 if self.grid.cost is not None else 0)
        if self.options.sight_clearance > 0:  # the clearance map, and the distance transform's temporaries
            per_cell += 1 + CLEARANCE_BUILD_BYTES
        return per_cell + 3

    def _new_map(self) -> PaddedMap:
        grid, options = self.grid, self.options
        key_scale = any_angle_key_scale(grid, node_space(options.nodes))  # refuses as the reference does
        clearance = None
        if options.sight_clearance > 0:  # the reference's rule (gridnav.search.theta_star), from the same class
            clearance = SegmentClearance(grid.obstacle_cells, options.sight_clearance)
            clearance = clearance if clearance.active else None
        m = NodeMap(grid, options.nodes, options.corner_cutting, clearance)
        self._key_scale = key_scale
        return m

    def _configure(self, m) -> None:
        m.floats[MF_KEY_SCALE] = self._key_scale
        m.own_array(OWN_OPTIONS).view(np.int64)[T_LAZY] = 1 if self.lazy and self.grid.cost is None else 0

    def _cell_regions(self) -> tuple[Region, ...]:
        return Region(W_STAMP, np.int32), Region(W_G, np.float64), Region(W_PARENT, "index")

    def _extra_regions(self) -> tuple[Region, ...]:
        return (Region(X_HEAP, np.int64, 4, self._heap_rows()), Region(X_PATH, np.int64, 2, INITIAL_PATH_ROWS),
                *event_regions())

    def _result(self, ws, r: tuple, events) -> PlanResult:
        """The polyline (its length measured when read) and ``extras["nodes"]``."""
        status, expanded, visited, rows, cost, length = r
        extras = {"nodes": self.options.nodes}
        if status != FOUND:
            return outcome(_STATUS[status], None, _NAN, expanded, visited, events, None, extras)
        return outcome(_FOUND, ws.path[:rows].copy(), cost, expanded, visited, events, None, extras)


class LazyThetaStarKernel(ThetaStarKernel):
    """Compiled Lazy Theta* (Theta*'s eager updates on cost grids, as the reference)."""

    lazy = True
