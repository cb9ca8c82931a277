"""The compiled Hybrid A*: the reference's search (:mod:`gridnav.kinematic.hybrid_astar`) as one numba loop.

``algorithm="hybrid_astar"`` with ``backend="numba"`` (or ``"auto"`` where numba imports). The search is
the reference's, event for event: the same bins, primitives, costs, heuristic, tie rule, analytic
expansions, footprint checks, ``goal_tolerance`` and ``max_expansions``, so it expands the same bins in
the same order and returns the same poses, directions, cost, length, ``expanded`` and ``visited`` to the
last bit. It calls the reference's own compiled steps (:func:`~gridnav.kinematic.hybrid_astar.free_primitive`,
:func:`~gridnav.kinematic.hybrid_astar.step_cost`, :func:`~gridnav.kinematic.hybrid_astar.heuristic`,
:func:`~gridnav.kinematic.hybrid_astar.curve_samples`, ...); what differs is the bookkeeping around them:

* **Bins** ``(row, col, heading bin)`` are numbered ``(row * cols + col) * heading_bins + k``. A per-bin
  array of the map's size times the heading bins (int32, or int64 beyond 2**31 bins; its pages are
  mapped by the system only where a search writes) names each reached bin's *node*, a row of the node
  arrays: its bin, parent node, the primitive that reached it, closed or not, ``g`` and its pose. A
  node is that bin's only while the node's row names the bin back and was made in this query (the
  sparse-set rule), so nothing is cleared between queries and a query costs only the bins it reaches.
* **The open list** is the compiled frame's (:mod:`gridnav._kernels.open_list`: the binary heap of
  :mod:`gridnav._kernels.heap` and its hot entry), keyed by the float values of ``f`` and ``h``
  themselves (their IEEE bits, in the order of the numbers: both are >= 0) and the insertion number,
  so it pops in the reference's ``(f, h, push order)`` order; deletion is lazy and a popped entry is
  skipped by the reference's rule (its bin closed, or its ``f`` above the bin's ``g + h`` now).
* The node arrays and the heap grow (the kernel returns ``FULL`` and resumes once the driver has grown
  them); with ``time_limit_s`` the kernel returns every :data:`CHUNK_EXPANSIONS` expansions so the driver
  can read the clock, which compiled code cannot.

A :class:`HybridAStarKernel` is built once per :class:`gridnav.Planner` and keeps one workspace per
query running at the same time (threads), reused by later queries. The obstacle field is the
reference's lazy field (:meth:`~gridnav.kinematic.hybrid_astar.HybridAStar.obstacle_field`, one per
query running at the same time), its arrays handed to the kernel: the shared ``heuristic`` step settles
its cells as the search asks for them, in either engine.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._kernels._jit import njit
from .._kernels.driver import NO_BUDGET, PAGE, _WorkspacePool, load_kernels, needs_loading
from .._kernels.heap import ROOT, heap_rows
from .._kernels.layout import FOUND, FULL, LIMIT_REACHED, NO_PATH, PAUSED, RUNNING
from .._kernels.open_list import OL_F, OL_H, OL_HOT, OL_SIZE, ol_empty, ol_flush, ol_new, ol_pop, ol_push
from .._memory import check_fits
from ..grid import Grid
from ..result import PlanResult, PlanStatus, outcome
from .hybrid_astar import (
    ANALYTIC_EXPANSION_RATIO, I_ARC_PIECES, I_BINS, I_COLS, I_MAX_EXPANSIONS, I_PRIMITIVES, I_STRAIGHT_PIECES,
    I_TOLERANCE, P_ARC, P_RES, P_STRAIGHT, PRIMITIVE_DIRECTION, PRIMITIVE_STEERING, HybridAStar, bin_of, curve_cost,
    curve_samples, free_primitive, heuristic, primitive_poses, reached, step_cost,
)
from .vehicle import Vehicle

__all__ = ["HybridAStarKernel", "hybrid_astar_search", "hybrid_astar_path", "CHUNK_EXPANSIONS"]

# Expansions between two readings of the clock when a time limit is set (an expansion checks up to six
# primitives and computes their curve lengths: a few microseconds to tens of them).
CHUNK_EXPANSIONS = 256
# Rows of the node arrays and of the heap as first made; both double when an expansion might not fit.
INITIAL_NODES = 4096
# Bins whose node an int32 index can name; on a map with more bins (the map's cells times the heading
# bins) the per-bin index is int64.
INT32_BINS = 2**31 - 1

# Columns of the node arrays: int64 (bin, parent node, primitive, closed) and float64 (g, x, y, yaw).
N_BIN, N_PARENT, N_MOVE, N_CLOSED = range(4)
N_G, N_X, N_Y, N_YAW = range(4)
# Slots of the int64 state: counters, the heap's rows, the analytic expansion's countdown, the node found,
# whether it ended on the analytic curve, which array is full (FULL_HEAP, FULL_NODES).
S_EXPANDED, S_VISITED, S_COUNTER, S_SIZE, S_COUNTDOWN, S_FOUND, S_SHOT, S_FULL = range(8)
FULL_HEAP, FULL_NODES = 1, 2
# Slots of the float64 state: the least estimate seen (cells), the cost of the path found.
F_CLOSEST, F_COST = range(2)

_clock = time.perf_counter



@njit(cache=True)
def _schedule(h, res, closest, countdown, in_goal_cell):
    """Nav2's interval of analytic expansions after an expansion whose estimate is ``h`` (metres): ``(closest,
    countdown, due)``, ``closest`` the least estimate seen (cells), the curve due every ``max(1, floor(closest /
    ANALYTIC_EXPANSION_RATIO))`` expansions and in the goal's cell."""
    if h / res < closest:
        closest = h / res
    countdown -= 1
    if math.isfinite(closest) and (countdown <= 0 or in_goal_cell):
        return closest, max(1, int(closest / ANALYTIC_EXPANSION_RATIO)), True
    return closest, countdown, False

@njit(cache=True, inline="always")
def _key(value, keys_f, keys_i):
    """The int64 key of a float ``>= 0`` (its IEEE bits: the same order as the numbers; -0.0 taken as 0.0)."""
    keys_f[0] = value + 0.0
    return keys_i[0]


@njit(cache=True, inline="always")
def _value(key, keys_f, keys_i):
    """The float of a key of :func:`_key`."""
    keys_i[1] = key
    return keys_f[1]


@njit(cache=True)
def hybrid_astar_search(tables, field, params, ints, start, goal, index, nodes_i, nodes_f, heap, state, fstate,
                        keys_f, keys_i, poses, cells, lengths, fresh, budget):
    """One Hybrid A* query (the reference's loop, numbered as there), resumable: returns its status.

    ``FOUND`` (``state[S_FOUND]`` the node, ``state[S_SHOT]`` 1 when the analytic curve ends the path,
    ``fstate[F_COST]`` the cost), ``NO_PATH``, ``LIMIT_REACHED`` (``max_expansions``), ``PAUSED`` (after
    ``budget`` expansions) or ``FULL`` (``state[S_FULL]`` names the array to grow); the last two are
    called again with ``fresh`` 0 to go on. ``field`` is the goal cell's lazy obstacle field
    (:attr:`gridnav._kernels.fields.LazyField.arrays`), settled by the heuristic as far as it asks;
    ``poses``, ``cells`` and ``lengths`` are scratch rows of one primitive; ``keys_f`` / ``keys_i`` two
    floats and their int64 view (the keys' bits).
    """
    pos = nodes_i[0, :0]  # no heap positions: lazy deletion, as the reference
    n_primitives = ints[I_PRIMITIVES]
    bins = ints[I_BINS]
    cols = ints[I_COLS]
    max_expansions = ints[I_MAX_EXPANSIONS]
    res = params[P_RES]
    capacity = heap.shape[0] - 1
    room = nodes_i.shape[0]
    goal_r, goal_c, _ = bin_of(goal[0], goal[1], goal[2], params, ints)
    if fresh:
        # 1) The start's bin, g = 0, on the open list.
        sr, sc, sk = bin_of(start[0], start[1], start[2], params, ints)
        b = (sr * cols + sc) * bins + sk
        nodes_i[0, N_BIN], nodes_i[0, N_PARENT], nodes_i[0, N_MOVE], nodes_i[0, N_CLOSED] = b, -1, -1, 0
        nodes_f[0, N_G], nodes_f[0, N_X], nodes_f[0, N_Y], nodes_f[0, N_YAW] = 0.0, start[0], start[1], start[2]
        index[b] = 0
        expanded, visited, counter, countdown, closest = 0, 1, 1, 0, math.inf
        state[S_FOUND], state[S_SHOT] = -1, 0
        k0 = _key(0.0, keys_f, keys_i)  # the only entry: its estimate waits for step 3, as the reference's
        ol = ol_push(heap, pos, ol_new(0), 0, k0, k0, 0)
    else:
        expanded, visited, counter = state[S_EXPANDED], state[S_VISITED], state[S_COUNTER]
        countdown, closest = state[S_COUNTDOWN], fstate[F_CLOSEST]
        ol = ol_new(state[S_SIZE])
    status = RUNNING
    done = 0
    while True:
        if ol_empty(ol):
            status = NO_PATH
            break
        if ol[OL_SIZE] + n_primitives > capacity:
            state[S_FULL] = FULL_HEAP
            status = FULL
            break
        if visited + n_primitives > room:
            state[S_FULL] = FULL_NODES
            status = FULL
            break
        if done >= budget:
            status = PAUSED
            break
        # 2) The entry of least (f, h, push order); skip it when its bin is closed or has a cheaper pose now.
        if ol[OL_HOT]:
            f, h = _value(ol[OL_F], keys_f, keys_i), _value(ol[OL_H], keys_f, keys_i)
        else:
            f, h = _value(heap[ROOT, 0], keys_f, keys_i), _value(heap[ROOT, 1], keys_f, keys_i)
        node, ol = ol_pop(heap, pos, ol)
        if nodes_i[node, N_CLOSED] != 0 or f > nodes_f[node, N_G] + h + 1e-12 * max(1.0, f):
            continue
        if max_expansions >= 0 and expanded >= max_expansions:
            status = LIMIT_REACHED
            break
        nodes_i[node, N_CLOSED] = 1
        expanded += 1
        done += 1
        g = nodes_f[node, N_G]
        pose = (nodes_f[node, N_X], nodes_f[node, N_Y], nodes_f[node, N_YAW])
        move = nodes_i[node, N_MOVE]
        if ints[I_TOLERANCE] and reached(pose[0], pose[1], pose[2], goal, params):
            state[S_FOUND] = node
            fstate[F_COST] = g
            status = FOUND
            break
        # 3) Analytic expansion at an interval that shrinks with the least estimate seen. The start tries its
        #    curve first and asks for its estimate only when the curve is blocked.
        b = nodes_i[node, N_BIN]
        cell = b // bins
        in_goal_cell = cell // cols == goal_r and cell % cols == goal_c
        if expanded == 1:
            shoot = True
        else:
            closest, countdown, shoot = _schedule(h, res, closest, countdown, in_goal_cell)
        if shoot:
            curve, directions, _ = curve_samples(pose, goal, params, ints)
            free, cost = curve_cost(tables, params, curve, directions, goal, move)
            if free:
                state[S_FOUND], state[S_SHOT] = node, 1
                fstate[F_COST] = g + cost
                status = FOUND
                break
        if expanded == 1:  # the start's curve is blocked: its estimate starts the schedule
            h = heuristic(field, cell // cols, cell % cols, pose, goal, params, ints)
            closest, countdown, _ = _schedule(h, res, closest, countdown, in_goal_cell)
        # 4)-7) Successors into their bins.
        for p in range(n_primitives):
            pieces = free_primitive(tables, params, ints, pose, p, poses, cells, lengths)
            if pieces < 0:
                continue
            end = (poses[pieces, 0], poses[pieces, 1], poses[pieces, 2])
            cr, cc, ck = bin_of(end[0], end[1], end[2], params, ints)
            child = (cr * cols + cc) * bins + ck
            slot = index[child]
            if not (0 <= slot < visited and nodes_i[slot, N_BIN] == child):
                slot = -1
            if (slot >= 0 and nodes_i[slot, N_CLOSED] != 0) or child == b:
                continue
            length = params[P_STRAIGHT if PRIMITIVE_STEERING[p] == 0 else P_ARC]
            new_g = g + step_cost(tables, params, p, move, end[0], end[1], length)
            if new_g >= (nodes_f[slot, N_G] if slot >= 0 else math.inf):
                continue
            h_child = heuristic(field, cr, cc, end, goal, params, ints)
            if not math.isfinite(h_child):
                continue
            if slot < 0:
                slot = visited
                visited += 1
                index[child] = slot
                nodes_i[slot, N_BIN], nodes_i[slot, N_CLOSED] = child, 0
            nodes_i[slot, N_PARENT], nodes_i[slot, N_MOVE] = node, p
            nodes_f[slot, N_G] = new_g
            nodes_f[slot, N_X], nodes_f[slot, N_Y], nodes_f[slot, N_YAW] = end
            ol = ol_push(heap, pos, ol, counter, _key(new_g + h_child, keys_f, keys_i), _key(h_child, keys_f, keys_i),
                         slot)
            counter += 1
    state[S_SIZE] = ol_flush(heap, pos, ol)  # the hot entry back into the heap: a paused search resumes from it
    state[S_EXPANDED], state[S_VISITED], state[S_COUNTER], state[S_COUNTDOWN] = expanded, visited, counter, countdown
    fstate[F_CLOSEST] = closest
    return status


@njit(cache=True)
def hybrid_astar_path(tables, params, ints, nodes_i, nodes_f, found, shot, goal, poses, cells, lengths):
    """The path of a query that found node ``found``: ``(poses (N, 3), directions (N,), length)``.

    The reference's ``_found``: the start pose, each node's primitive driven again from its parent's pose
    (closed, so the very pose it was driven from), then the analytic curve when ``shot``; a cusp's pose
    again with the direction that leaves it.
    """
    n_chain = 0
    node = found
    while node >= 0:
        n_chain += 1
        node = nodes_i[node, N_PARENT]
    chain = np.empty(n_chain, dtype=np.int64)
    node = found
    for i in range(n_chain - 1, -1, -1):
        chain[i] = node
        node = nodes_i[node, N_PARENT]
    if shot:
        last = chain[n_chain - 1]
        curve, curve_dirs, curve_length = curve_samples(
            (nodes_f[last, N_X], nodes_f[last, N_Y], nodes_f[last, N_YAW]), goal, params, ints)
        curve_cost(tables, params, curve, curve_dirs, goal, nodes_i[last, N_MOVE])  # its last pose: the goal
    else:
        curve, curve_dirs, curve_length = np.empty((0, 3)), np.empty(0, dtype=np.int8), 0.0
    # The count: the start, each primitive's poses, the curve's after its first, a pose per cusp.
    if n_chain > 1:
        first = PRIMITIVE_DIRECTION[nodes_i[chain[1], N_MOVE]]
    elif shot:
        first = curve_dirs[1]
    else:
        first = 1
    total, previous = 1, first
    for i in range(1, n_chain):
        move = nodes_i[chain[i], N_MOVE]
        direction = PRIMITIVE_DIRECTION[move]
        total += (ints[I_STRAIGHT_PIECES] if PRIMITIVE_STEERING[move] == 0 else ints[I_ARC_PIECES]) + \
            (direction != previous)
        previous = direction
    if shot:
        total += curve.shape[0] - 1 + (curve_dirs[1] != previous)
    out = np.empty((total, 3))
    out_dirs = np.empty(total, dtype=np.int8)
    out[0, 0], out[0, 1], out[0, 2] = nodes_f[chain[0], N_X], nodes_f[chain[0], N_Y], nodes_f[chain[0], N_YAW]
    out_dirs[0] = first
    at, previous, length = 1, first, 0.0
    for i in range(1, n_chain):
        parent = chain[i - 1]
        move = nodes_i[chain[i], N_MOVE]
        direction = PRIMITIVE_DIRECTION[move]
        if direction != previous:
            out[at] = out[at - 1]
            out_dirs[at] = direction
            at += 1
        pieces = primitive_poses(params, ints, (nodes_f[parent, N_X], nodes_f[parent, N_Y], nodes_f[parent, N_YAW]),
                                 move, poses, cells, lengths)
        for j in range(1, pieces + 1):
            out[at] = poses[j]
            out_dirs[at] = direction
            at += 1
        length += params[P_STRAIGHT if PRIMITIVE_STEERING[move] == 0 else P_ARC]
        previous = direction
    if shot:
        if curve_dirs[1] != previous:
            out[at] = out[at - 1]
            out_dirs[at] = curve_dirs[1]
            at += 1
        for j in range(1, curve.shape[0]):
            out[at] = curve[j]
            out_dirs[at] = curve_dirs[j]
            at += 1
        length += curve_length
    return out, out_dirs, length


class _Workspace:
    """The mutable part of a query: the per-bin node index, the node arrays, the heap, the state, scratch rows."""

    __slots__ = ("index", "nodes_i", "nodes_f", "heap", "state", "fstate", "keys_f", "keys_i", "poses", "cells",
                 "lengths")

    def __init__(self, bins: int, index_dtype: type, primitive_rows: int):
        self.index = np.zeros(bins, dtype=index_dtype)  # zero pages: mapped only where a search writes
        self.nodes_i = np.zeros((INITIAL_NODES, 4), dtype=np.int64)
        self.nodes_f = np.zeros((INITIAL_NODES, 4))
        self.heap = heap_rows(INITIAL_NODES)
        self.state = np.zeros(8, dtype=np.int64)
        self.fstate = np.zeros(2)
        self.keys_f = np.zeros(2)
        self.keys_i = self.keys_f.view(np.int64)
        self.poses, self.cells, self.lengths = np.empty((primitive_rows, 3)), np.empty((primitive_rows, 3)), \
            np.empty(primitive_rows)

    def grow(self, which: int) -> None:
        """Twice the rows of the heap (``FULL_HEAP``) or of the node arrays (``FULL_NODES``), the rows kept."""
        if which == FULL_HEAP:
            rows = self.heap.shape[0] - 1
            heap = heap_rows(2 * rows)
            size = int(self.state[S_SIZE])
            heap[:size + 1] = self.heap[:size + 1]
            self.heap = heap
        else:
            rows = self.nodes_i.shape[0]
            check_fits(f"Hybrid A*'s {2 * rows} search nodes", 2 * rows * 64, "give the search max_expansions")
            for name in ("nodes_i", "nodes_f"):
                old = getattr(self, name)
                new = np.zeros((2 * rows, 4), dtype=old.dtype)
                new[:rows] = old
                setattr(self, name, new)

    @property
    def nbytes(self) -> int:
        return int(sum(getattr(self, name).nbytes for name in self.__slots__ if name != "keys_i"))

    def map_pages(self) -> None:
        """Have the system map the pages of the zeroed arrays now (the driver's ``Workspace.map_pages``: the
        first query then pays no page faults for them)."""
        for array in (self.index, self.nodes_i, self.nodes_f):
            array.reshape(-1).view(np.uint8)[::PAGE] = 0


class HybridAStarKernel(HybridAStar, _WorkspacePool):
    """The compiled Hybrid A* for one grid and options (the module docstring); safe to share by threads.

    Built as the reference (its bins, primitives, parameters and obstacle field are the reference's);
    ``search`` runs the compiled loop. ``setup_s`` is the time the first instance in a process spent
    loading the compiled code (numba's cache, or compiling it on a fresh install).
    """

    #: The compiled functions queries call; loaded when the first planner of the class is built.
    entry_points = (hybrid_astar_search, hybrid_astar_path)

    def __init__(self, grid: Grid, options: Any):
        super().__init__(grid, options)
        rows, cols = grid.shape
        self._bins = rows * cols * self.bins
        self._index_dtype = np.int32 if self._bins <= INT32_BINS else np.int64
        itemsize = np.dtype(self._index_dtype).itemsize
        check_fits(f"a Hybrid A* workspace for the {rows}x{cols} grid and {self.bins} heading bins "
                   f"({itemsize} bytes per bin)", self._bins * itemsize + INITIAL_NODES * 96,
                   "plan on a part of the map, a coarser one, or with fewer heading_bins")
        self._pool_init()
        self.setup_compiled = False
        self.setup_s = 0.0
        if needs_loading(type(self)):
            self.setup_s, self.setup_compiled = load_kernels(type(self), self._warm_up)

    def new_workspace(self) -> _Workspace:
        """A fresh workspace for this map (one per concurrent query)."""
        return _Workspace(self._bins, self._index_dtype, self.primitive_rows)

    @property
    def workspace_bytes(self) -> int:  # type: ignore[override]
        """Bytes held by every workspace and obstacle field made so far (the per-bin index and the fields' arrays
        counted whole, though mostly unmapped; the fields' map buffer once)."""
        with self._lock:
            held = sum(ws.nbytes for ws in self._workspaces)
        with self._field_lock:
            fields = list(self._fields)
        return int(held + sum(f.nbytes for f in fields) + (fields[0].map.nbytes if fields else 0))

    def _warm_up(self) -> None:
        """A query that runs both compiled functions (a goal on the start: the first analytic curve ends it)."""
        tiny = type(self)(Grid(np.zeros((8, 8), dtype=bool), resolution=1.0),
                          self.options._derived(vehicle=Vehicle(radius=0.5, min_turning_radius=2.0),
                                                max_expansions=None, time_limit_s=None, goal_tolerance=None))
        tiny.search((4.0, 4.0, 0.0), (4.0, 4.0, 0.0), False)

    def search(self, start: tuple[float, float, float], goal: tuple[float, float, float],
               trace: bool = False) -> PlanResult:
        """Plan between free poses (the reference's ``search``); safe to call from several threads."""
        began = _clock()
        deadline = None if self.time_limit_s is None else began + self.time_limit_s
        with self.obstacle_field(self.bin_of(goal)[:2]) as lazy:  # this query's own, as the workspace
            return self._search(start, goal, lazy.arrays, deadline)

    def _search(self, start: tuple[float, float, float], goal: tuple[float, float, float], field: tuple,
                deadline: float | None) -> PlanResult:
        ws = self._take()
        try:
            def call(fresh: int, budget: int) -> int:
                return hybrid_astar_search(self.tables, field, self.params, self.ints, start, goal, ws.index,
                                           ws.nodes_i, ws.nodes_f, ws.heap, ws.state, ws.fstate, ws.keys_f,
                                           ws.keys_i, ws.poses, ws.cells, ws.lengths, fresh, budget)

            status = call(1, NO_BUDGET if deadline is None else 0)
            while status == PAUSED or status == FULL:
                if status == FULL:
                    ws.grow(int(ws.state[S_FULL]))
                elif _clock() > deadline:  # type: ignore[operator]
                    status = LIMIT_REACHED
                    break
                status = call(0, NO_BUDGET if deadline is None else CHUNK_EXPANSIONS)
            expanded, visited = int(ws.state[S_EXPANDED]), int(ws.state[S_VISITED])
            if status != FOUND:
                return outcome(PlanStatus.NO_PATH if status == NO_PATH else PlanStatus.LIMIT_REACHED,
                               expanded=expanded, visited=visited)
            path, directions, length = hybrid_astar_path(self.tables, self.params, self.ints, ws.nodes_i, ws.nodes_f,
                                                         int(ws.state[S_FOUND]), int(ws.state[S_SHOT]), goal,
                                                         ws.poses, ws.cells, ws.lengths)
            cost = float(ws.fstate[F_COST])
        finally:
            self._give_back(ws)
        path.setflags(write=False)
        directions.setflags(write=False)
        return outcome(PlanStatus.FOUND, path, cost, expanded, visited, length=length,
                       extras={"directions": directions, "heading_bins": self.bins})
