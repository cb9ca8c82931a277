"""Hybrid A*: a best-first search over poses whose every step a car can drive, ending on an exact curve.

The reference implementation of ``algorithm="hybrid_astar"`` (``backend="python"``), after
Dolgov, Thrun, Montemerlo and Diebel, "Practical search techniques in path planning for
autonomous driving" (STAIR 2008), with the knobs of Nav2's Smac Hybrid-A* planner
(``nav2_smac_planner``). The textbook's steps, numbered as in the loop of :meth:`HybridAStar.search`:

1. Bins. The continuous pose space is cut into bins ``(cell, heading bin)``: the map's cells and
   ``heading_bins`` equal headings (bin ``k`` centred on ``k * 2 pi / heading_bins``). Each bin keeps
   the one continuous pose that reached it most cheaply, so the path is made of real poses, not bin
   centres. Open list: bins ordered by ``f = g + h`` (ties: the lower ``h``, then the first pushed).
2. Pop the bin of least ``f``; a bin is expanded once (the close list).
3. Analytic expansion: every few expansions, the shortest obstacle-free curve from the bin's pose to
   the goal pose (Reeds-Shepp when the vehicle reverses, else Dubins; :mod:`gridnav.kinematic.curves`)
   is sampled at most one cell apart and checked by the footprint checker's step rule; when it is free
   the search ends on it, so the path ends exactly at the goal pose. The interval shrinks near the
   goal: ``max(1, floor(h_min / analytic_expansion_ratio))`` expansions, ``h_min`` the least estimate
   (in cells) seen so far and the ratio Nav2's ``analytic_expansion_ratio`` default 3.5. The start's
   curve is tried before the start's estimate is asked for (step 6), so a query that ends on it
   leaves the obstacle field unsettled out to the start. The answer is the one of asking first: the
   curve is tried at the first expansion whenever the estimate is finite, and a free curve keeps the
   reference point inside free cells all the way (its footprint, grown by the step rule, touches no
   blocked cell), so the start's cell reaches the goal's by king moves and the estimate is finite.
4. Successors: the motion primitives from the bin's pose, straight and the two arcs of the minimum
   turning radius ``R`` forward, and the same three in reverse for Reeds-Shepp. As in Nav2's
   ``HybridMotionTable`` the arcs turn by a whole number of heading bins, at least the angle whose
   chord is a cell's diagonal, so each primitive leaves its cell; the straight is as long as that
   chord. A primitive is cut into steps at most one cell long, each checked by the footprint rule
   (both ends grown by half the distance any body point travels in it: ``docs/contract.md``); a step
   refused at its start, and the analytic curve's last step, are checked again in pieces along the
   motion (:func:`free_step`).
5. Cost of a primitive (Nav2's ``NodeHybrid::getTraversalCost``): its length in metres times the
   cell-cost factor at its end (``1 + cost_penalty * (c / c_min - 1)``), times
   ``non_straight_penalty`` for an arc (plus ``change_penalty`` when the arc follows a different
   primitive), times ``reverse_penalty`` in reverse.
6. Heuristic ``h``: the larger of the obstacle heuristic (the 8-neighbour distance field from the
   goal's cell over the blocked cells, :func:`gridnav.distance_field`, in metres) and the obstacle-free
   curve length to the goal pose (Reeds-Shepp or Dubins, exact). Neither is admissible for every map
   (the distance field is between cell centres along king moves), so the search is not optimal; it is
   complete only up to its bins, as every Hybrid A* is. The field is computed lazily, as Nav2's
   ``ObstacleHeuristic`` is: a Dijkstra from the goal's cell settles cells only until the cell asked
   for is settled and resumes at the next ask (:class:`gridnav._kernels.fields.LazyField`, every value
   the whole field's to the last bit), so a short query pays for the cells around it, not for the
   map. A :class:`gridnav.Planner` keeps the fields it has begun and gives a query an idle one of the
   same goal cell when there is one (its settled cells reused); each query running at the same time
   has a field of its own.
7. A successor enters its bin when the bin is not closed and it is cheaper than the pose there.
   With ``goal_tolerance=(metres, radians)`` a popped pose that near the goal pose ends the search.

The loop is written as a class with hooks (:meth:`HybridAStar.successors`,
:meth:`HybridAStar.heuristic`, :meth:`HybridAStar.analytic_expansion`) so that it can move onto the
shared best-first frame of :mod:`gridnav.search` once that frame takes states other than cells.
The loop is Python; the steps it calls (a primitive's poses and check, a bin, a cost, the heuristic,
the analytic curve, its check and cost) are the compiled functions of this module, which the compiled
engine (:mod:`gridnav.kinematic.hybrid_astar_kernel`, ``backend="numba"``) calls too: both engines compute
every pose and cost with the same floating-point operations and return the same result to the last bit.
"""

from __future__ import annotations

import heapq
import itertools
import math
import threading
import time
from contextlib import contextmanager
from typing import Any, Iterator

import numpy as np

from .._kernels._jit import njit
from .._kernels.fields import LazyField, lazy_field_value
from ..grid import Grid
from ..result import PlanStatus, outcome
from ..spaces import PoseSpace
from .curves import dubins as dubins_core
from .curves import reeds_shepp as rs_core
from .footprint import FIRST_BLOCKED, cost_factor, pose_code, segment_code, step_dilation

__all__ = ["HybridAStar", "ANALYTIC_EXPANSION_RATIO", "PRIMITIVES", "drive"]

# Nav2's analytic_expansion_ratio (smac_planner_hybrid.cpp, default 3.5): the analytic expansion is
# tried every h / ratio expansions (h in cells), so more often near the goal.
ANALYTIC_EXPANSION_RATIO = 3.5

# The motion primitives in Nav2's order (HybridMotionTable): (steering, direction); steering +1 left,
# 0 straight, -1 right; direction +1 forward, -1 reverse. Dubins uses the first three.
PRIMITIVES = ((0, 1), (1, 1), (-1, 1), (0, -1), (1, -1), (-1, -1))
PRIMITIVE_STEERING = np.array([s for s, _ in PRIMITIVES], dtype=np.int64)
PRIMITIVE_DIRECTION = np.array([d for _, d in PRIMITIVES], dtype=np.int64)

_TWO_PI = 2.0 * math.pi

# A step the footprint's step rule refuses at its start (a pose nearer a wall than half the step's travel, 2.5 cm
# for a 5 cm cell), and the analytic curve's last step into the goal, are checked again in pieces from the start,
# a refused piece halved, down to 1 / 2**SPLIT_DEPTH of the step (each piece by the same rule, its ends grown by
# half its own travel): such a pose still has the successors the rule proves free, and a goal that near a wall
# its curve. A step refused at its end only (towards a wall: most refusals) is not cut, which would cost several
# checks each time for a pose only a little nearer the wall.
SPLIT_DEPTH = 3

# The search's numbers, one float64 array (``HybridAStar.params``) the compiled steps below take.
(P_RES, P_OX, P_OY, P_RADIUS, P_BIN_SIZE, P_NON_STRAIGHT, P_CHANGE, P_REVERSE, P_TOL_M, P_TOL_RAD,
 P_STRAIGHT, P_ARC, P_STRAIGHT_STEP, P_ARC_STEP) = range(14)
# Its whole numbers, one int64 array (``HybridAStar.ints``).
I_ROWS, I_COLS, I_BINS, I_PRIMITIVES, I_STRAIGHT_PIECES, I_ARC_PIECES, I_REVERSES, I_TOLERANCE, I_MAX_EXPANSIONS = \
    range(9)

# The steps of the search below are compiled (numba) and shared by this reference and the compiled engine
# (:mod:`gridnav.kinematic.hybrid_astar_kernel`), so both compute every pose, cost and test with the same
# floating-point operations; under ``NUMBA_DISABLE_JIT=1`` they run as Python.


@njit(cache=True)
def _wrap(angle):
    """``angle`` in (-pi, pi]."""
    a = np.fmod(angle + math.pi, _TWO_PI)
    if a <= 0.0:
        a += _TWO_PI
    return a - math.pi


@njit(cache=True)
def drive(pose, steering, signed_length, radius):
    """The pose after driving ``signed_length`` metres (negative: reverse) with ``steering`` at ``radius``."""
    x, y, yaw = pose
    if steering == 0:
        return (x + signed_length * math.cos(yaw), y + signed_length * math.sin(yaw), yaw)
    turn = steering * signed_length / radius
    end = yaw + turn
    k = radius * steering
    return (x + k * (math.sin(end) - math.sin(yaw)), y - k * (math.cos(end) - math.cos(yaw)), end)


@njit(cache=True)
def bin_of(x, y, yaw, params, ints):
    """``(row, col, heading bin)`` of a pose on the map (bin ``k`` centred on ``k * 2 pi / bins``; any finite yaw)."""
    u = int(math.floor((x - params[P_OX]) / params[P_RES]))
    up = int(math.floor((y - params[P_OY]) / params[P_RES]))
    bins = ints[I_BINS]
    k = np.fmod(np.floor(yaw / params[P_BIN_SIZE] + 0.5), bins)  # exact: a whole number of any size
    if k < 0.0:
        k += bins
    return ints[I_ROWS] - 1 - up, u, int(k)


@njit(cache=True)
def step_cost(tables, params, index, parent_index, x, y, length):
    """Nav2's traversal cost of primitive ``index`` (module docstring, step 5), ending at ``(x, y)``."""
    cost = length * cost_factor(tables, (x - params[P_OX]) / params[P_RES], (y - params[P_OY]) / params[P_RES])
    if PRIMITIVE_STEERING[index] != 0:
        change = parent_index >= 0 and parent_index != index
        cost *= params[P_NON_STRAIGHT] + (params[P_CHANGE] if change else 0.0)
    if PRIMITIVE_DIRECTION[index] < 0:
        cost *= params[P_REVERSE]
    return cost


@njit(cache=True)
def primitive_poses(params, ints, pose, index, poses, cells, lengths):
    """Primitive ``index`` from ``pose``: its ``pieces + 1`` poses (``pose`` first, the pieces equal and at
    most a cell long) into ``poses``, their cells into ``cells`` and the pieces' lengths in cells into
    ``lengths``; returns ``pieces``."""
    steering = PRIMITIVE_STEERING[index]
    direction = PRIMITIVE_DIRECTION[index]
    if steering == 0:
        pieces, step = ints[I_STRAIGHT_PIECES], params[P_STRAIGHT_STEP]
    else:
        pieces, step = ints[I_ARC_PIECES], params[P_ARC_STEP]
    res, ox, oy = params[P_RES], params[P_OX], params[P_OY]
    for i in range(pieces + 1):
        if i == 0:
            x, y, yaw = pose
        else:
            x, y, yaw = drive(pose, steering, direction * step * i, params[P_RADIUS])
            lengths[i - 1] = step / res
        poses[i, 0], poses[i, 1], poses[i, 2] = x, y, yaw
        cells[i, 0], cells[i, 1], cells[i, 2] = (x - ox) / res, (y - oy) / res, yaw
    return pieces


@njit(cache=True)
def free_step(tables, params, pose, a, b, steering, signed_length, length, into_goal):
    """Whether the step driven from ``pose`` (metres; ``a`` is it in cells, ``b`` the step's end in cells) for
    ``signed_length`` metres at ``steering`` is free by the footprint's step rule (``length``: its path length in
    cells, or -1 for the rule's bound from the two poses): whole, or else (when its start is what the rule refuses,
    or ``into_goal``) piece by piece from its start, each piece free by the rule, a refused piece halved (down to
    1 / 2**SPLIT_DEPTH of the step) until it passes."""
    if segment_code(tables, a[0], a[1], a[2], b[0], b[1], b[2], length) < FIRST_BLOCKED:
        return True
    if signed_length == 0.0:
        return False
    whole = step_dilation(tables, a[0], a[1], a[2], b[0], b[1], b[2], length)
    if not into_goal and pose_code(tables, a[0], a[1], a[2], whole, False) < FIRST_BLOCKED:
        return False  # refused at its end only: a step towards a wall, the usual refusal, not cut
    # Every piece is grown by at least the finest's dilation (the dilation is linear in the travel), so an end
    # that collides grown by that refuses the step at once.
    finest = whole * 0.5 ** SPLIT_DEPTH
    if (pose_code(tables, b[0], b[1], b[2], finest, False) >= FIRST_BLOCKED
            or pose_code(tables, a[0], a[1], a[2], finest, False) >= FIRST_BLOCKED):
        return False
    res, ox, oy, radius = params[P_RES], params[P_OX], params[P_OY], params[P_RADIUS]
    done, piece = 0.0, 0.5  # the step is free from its start to ``done`` (a fraction); pieces of ``piece`` next
    ua, va, ta = a[0], a[1], a[2]
    while done < 1.0:
        end = done + piece
        if end == 1.0:
            ub, vb, tb = b[0], b[1], b[2]
        else:
            x, y, yaw = drive(pose, steering, end * signed_length, radius)
            ub, vb, tb = (x - ox) / res, (y - oy) / res, yaw
        if segment_code(tables, ua, va, ta, ub, vb, tb, piece * abs(signed_length) / res) < FIRST_BLOCKED:
            done = end
            ua, va, ta = ub, vb, tb
        elif piece > 0.5 ** (SPLIT_DEPTH - 0.5):
            piece *= 0.5
        else:
            return False
    return True


@njit(cache=True)
def free_primitive(tables, params, ints, pose, index, poses, cells, lengths):
    """:func:`primitive_poses`, then :func:`free_step` on each piece: ``pieces`` when every piece is free, else
    -1."""
    pieces = primitive_poses(params, ints, pose, index, poses, cells, lengths)
    steering = PRIMITIVE_STEERING[index]
    signed = PRIMITIVE_DIRECTION[index] * (params[P_STRAIGHT_STEP] if steering == 0 else params[P_ARC_STEP])
    for i in range(pieces):
        if not free_step(tables, params, (poses[i, 0], poses[i, 1], poses[i, 2]), cells[i], cells[i + 1], steering,
                         signed, lengths[i], False):
            return -1
    return pieces


@njit(cache=True)
def reached(x, y, yaw, goal, params):
    """Whether the pose is within ``goal_tolerance`` ``(metres, radians)`` of the goal pose."""
    return (math.hypot(x - goal[0], y - goal[1]) <= params[P_TOL_M]
            and abs(_wrap(yaw - goal[2])) <= params[P_TOL_RAD])


@njit(cache=True)
def _segments_length(segments):
    length = 0.0
    for s in segments:
        length += abs(s)
    return length


@njit(cache=True)
def shortest_curve_samples(pose, goal, radius, step, reverses):
    """The shortest Reeds-Shepp (``reverses``) or Dubins curve from ``pose`` to ``goal`` at ``radius``, sampled at
    most ``step`` apart: ``(poses, directions, length)`` (:mod:`gridnav.kinematic.curves`)."""
    if reverses:
        reeds_shepp = rs_core.reeds_shepp_path(pose, goal, radius)
        poses, directions = rs_core.sample(reeds_shepp, step)
        return poses, directions, _segments_length(reeds_shepp[1])
    dubins = dubins_core.dubins_path(pose, goal, radius)
    poses, directions = dubins_core.sample(dubins, step)
    return poses, directions, _segments_length(dubins[1])


@njit(cache=True)
def curve_samples(pose, goal, params, ints):
    """The shortest curve from ``pose`` to ``goal`` (Reeds-Shepp when the vehicle reverses, else Dubins),
    sampled at most a cell apart (:mod:`gridnav.kinematic.curves`): ``(poses, directions, length)``,
    ``pose`` first; ``directions[i]`` is the direction driven into ``poses[i]`` (a cusp's pose comes twice).

    A curve of no length (the goal is the pose, but for the last bits of its yaw) is the pose twice,
    so the path ends on the goal pose all the same.
    """
    poses, directions, length = shortest_curve_samples(pose, goal, params[P_RADIUS], params[P_RES],
                                                       ints[I_REVERSES] != 0)
    if poses.shape[0] == 1:
        twice = np.empty((2, 3))
        twice[0] = poses[0]
        twice[1] = poses[0]
        poses = twice
        directions = np.full(2, directions[0], dtype=np.int8)
    return poses, directions, length


@njit(cache=True)
def curve_cost(tables, params, poses, directions, goal, parent_index):
    """``(free, cost)`` of the samples of :func:`curve_samples`: whether every step passes the footprint's
    step rule, and then (the last pose set to ``goal`` itself, which the curve's end lies within 1e-9 of)
    the steps' Nav2 cost, each step a primitive of its own (straight, or an arc of its turn), the first
    following primitive ``parent_index``."""
    n = poses.shape[0]
    res, ox, oy = params[P_RES], params[P_OX], params[P_OY]
    cells = np.empty((n, 3))
    for i in range(n):
        cells[i, 0], cells[i, 1], cells[i, 2] = (poses[i, 0] - ox) / res, (poses[i, 1] - oy) / res, poses[i, 2]
    for i in range(n - 1):
        turn = _wrap(poses[i + 1, 2] - poses[i, 2])
        chord = math.hypot(poses[i + 1, 0] - poses[i, 0], poses[i + 1, 1] - poses[i, 1])
        # Between two samples the curve is one arc at the radius or one straight (every junction is a sample).
        steering = 0 if abs(turn) < 1e-12 else (1 if turn * directions[i + 1] > 0 else -1)
        arc = chord if steering == 0 else chord * (0.5 * abs(turn)) / math.sin(0.5 * abs(turn))
        if not free_step(tables, params, (poses[i, 0], poses[i, 1], poses[i, 2]), cells[i], cells[i + 1], steering,
                         directions[i + 1] * arc, -1.0, i == n - 2):
            return False, 0.0
    poses[n - 1, 0], poses[n - 1, 1], poses[n - 1, 2] = goal
    cost = 0.0
    previous = parent_index
    for i in range(1, n):
        turn = _wrap(poses[i, 2] - poses[i - 1, 2])
        chord = math.hypot(poses[i, 0] - poses[i - 1, 0], poses[i, 1] - poses[i - 1, 1])
        if chord == 0.0 and turn == 0.0:
            continue  # a cusp's pose, twice
        steering = 0 if abs(turn) < 1e-12 else (1 if turn * directions[i] > 0 else -1)
        length = chord if steering == 0 else chord * (0.5 * abs(turn)) / math.sin(0.5 * abs(turn))
        index = (0 if steering == 0 else 1 if steering > 0 else 2) + (0 if directions[i] > 0 else 3)
        cost += step_cost(tables, params, index, previous, poses[i, 0], poses[i, 1], length)
        previous = index
    return True, cost


@njit(cache=True)
def heuristic(field, row, col, pose, goal, params, ints):
    """``max(obstacle heuristic, curve length)`` in metres for a pose in cell ``(row, col)``; ``inf`` when the
    goal's cell is out of reach from it (then no curve length is computed). ``field`` is the goal cell's
    :attr:`LazyField.arrays <gridnav._kernels.fields.LazyField.arrays>` (settled as far as this cell)."""
    obstacle = lazy_field_value(field, row, col) * params[P_RES]
    if not math.isfinite(obstacle):
        return math.inf
    if ints[I_REVERSES]:
        curve = rs_core.reeds_shepp_length(pose, goal, params[P_RADIUS])
    else:
        curve = dubins_core.dubins_length(pose, goal, params[P_RADIUS])
    return curve if curve > obstacle else obstacle


class HybridAStar:
    """The reference Hybrid A* (see the module docstring), built once per grid and options.

    The loop is plain Python (dicts of bins, ``heapq``); each step of it (a primitive's poses and its
    check, a cost, a bin, the heuristic, the analytic curve) is one of the compiled functions above,
    which the compiled engine calls too.
    """

    def __init__(self, grid: Grid, options: Any):
        self.grid = grid
        self.options = options
        self.space = PoseSpace(grid, options)  # the vehicle and the grid's resolution, checked
        self.vehicle = vehicle = options.vehicle
        self.checker = self.space.checker
        self.tables = self.checker.tables
        self.bins = options.heading_bins
        self.bin_size = _TWO_PI / self.bins
        self.res = float(grid.resolution)  # type: ignore[arg-type]
        self.origin = grid.origin if grid.origin is not None else (0.0, 0.0)
        self.radius = vehicle.min_turning_radius
        self.reverses = vehicle.reverses
        self.tolerance = options.goal_tolerance
        self.max_expansions = options.max_expansions
        self.time_limit_s = options.time_limit_s
        # Primitive lengths: the arc turns by whole heading bins, at least the angle whose chord is a
        # cell's diagonal (Nav2's HybridMotionTable), so the reference point leaves its cell.
        chord = math.sqrt(2.0) * self.res
        least = 2.0 * math.asin(min(1.0, chord / (2.0 * self.radius)))
        self.turn = math.ceil(least / self.bin_size - 1e-9) * self.bin_size
        self.arc_length = self.radius * self.turn
        self.straight_length = max(2.0 * self.radius * math.sin(min(self.turn, math.pi) / 2.0), chord)
        self.primitives = PRIMITIVES if self.reverses else PRIMITIVES[:3]
        # Each primitive is cut into pieces at most one cell long, each checked by the footprint's step rule.
        straight_pieces = max(1, math.ceil(self.straight_length / self.res - 1e-9))
        arc_pieces = max(1, math.ceil(self.arc_length / self.res - 1e-9))
        params = np.zeros(14)
        params[P_RES], (params[P_OX], params[P_OY]), params[P_RADIUS] = self.res, self.origin, self.radius
        params[P_BIN_SIZE] = self.bin_size
        params[P_NON_STRAIGHT] = vehicle.non_straight_penalty
        params[P_CHANGE] = vehicle.change_penalty
        params[P_REVERSE] = vehicle.reverse_penalty
        if self.tolerance is not None:
            params[P_TOL_M], params[P_TOL_RAD] = self.tolerance
        params[P_STRAIGHT], params[P_ARC] = self.straight_length, self.arc_length
        params[P_STRAIGHT_STEP] = self.straight_length / straight_pieces
        params[P_ARC_STEP] = self.arc_length / arc_pieces
        ints = np.zeros(9, dtype=np.int64)
        ints[I_ROWS], ints[I_COLS] = grid.shape
        ints[I_BINS], ints[I_PRIMITIVES] = self.bins, len(self.primitives)
        ints[I_STRAIGHT_PIECES], ints[I_ARC_PIECES] = straight_pieces, arc_pieces
        ints[I_REVERSES] = 1 if self.reverses else 0
        ints[I_TOLERANCE] = 0 if self.tolerance is None else 1
        ints[I_MAX_EXPANSIONS] = -1 if self.max_expansions is None else min(self.max_expansions, 2**62)
        params.setflags(write=False)
        ints.setflags(write=False)
        #: The search's numbers (``P_*`` slots) and whole numbers (``I_*``), as the compiled steps take them.
        self.params, self.ints = params, ints
        #: The most poses of one primitive, its start included.
        self.primitive_rows = max(straight_pieces, arc_pieces) + 1
        self._init_fields()

    def _init_fields(self) -> None:
        """The obstacle fields: none made yet (:meth:`obstacle_field` makes them, one per concurrent query)."""
        self._field_lock = threading.Lock()  # taken to choose an idle field and to make one
        self._fields: list[LazyField] = []  # every field made: the most queries that ran at once
        self._idle_fields: list[LazyField] = []

    # ------------------------------------------------------------------ the hooks
    def bin_of(self, pose: tuple[float, float, float]) -> tuple[int, int, int]:
        """``(row, col, heading bin)`` of a pose on the map."""
        return bin_of(pose[0], pose[1], pose[2], self.params, self.ints)

    @contextmanager
    def obstacle_field(self, goal_cell: tuple[int, int]) -> Iterator[LazyField]:
        """The field of cells (king moves between free cells, no corner cut) to ``goal_cell``, for one query.

        A lazy field (module docstring, step 6) of the planner's that no other query holds: an idle one of
        ``goal_cell`` when there is one (what it has settled is kept), else another idle one begun again
        at ``goal_cell``, else a new one. It is the caller's until the ``with`` block ends. Values are in
        cells; the heuristic multiplies them by the resolution.
        """
        field = self._take_field(goal_cell)
        try:
            yield field
        finally:
            self._idle_fields.append(field)

    def _take_field(self, goal_cell: tuple[int, int]) -> LazyField:
        with self._field_lock:
            idle = self._idle_fields
            for i in range(len(idle) - 1, -1, -1):
                if idle[i].source == goal_cell:
                    return idle.pop(i)
            if idle:
                field = idle.pop()
            else:
                field = self._fields[0].on_map() if self._fields else LazyField.for_grid(Grid(self.grid.blocked))
                self._fields.append(field)
        field.start(goal_cell)
        return field

    def heuristic(self, pose: tuple[float, float, float], cell: tuple[int, int],
                  goal: tuple[float, float, float], field: LazyField) -> float:
        """``max(obstacle heuristic, curve length)`` in metres; ``inf`` when the goal's cell is out of reach."""
        return heuristic(field.arrays, cell[0], cell[1], pose, goal, self.params, self.ints)

    def successors(self, pose: tuple[float, float, float]):
        """``(index, end pose, poses (k, 3), direction, length)`` of each free primitive from ``pose``.

        ``poses`` are the primitive's poses after ``pose``, at most one cell apart; every step between
        them has passed the footprint's step rule.
        """
        rows = self.primitive_rows
        poses, cells, lengths = np.empty((rows, 3)), np.empty((rows, 3)), np.empty(rows)
        for index, (steering, direction) in enumerate(self.primitives):
            pieces = free_primitive(self.tables, self.params, self.ints, pose, index, poses, cells, lengths)
            if pieces < 0:
                continue
            end = (float(poses[pieces, 0]), float(poses[pieces, 1]), float(poses[pieces, 2]))
            length = self.straight_length if steering == 0 else self.arc_length
            yield index, end, poses[1:pieces + 1].copy(), direction, length

    def step_cost(self, index: int, parent_index: int, end: tuple[float, float, float], length: float) -> float:
        """Nav2's traversal cost of a primitive (module docstring, step 5)."""
        return step_cost(self.tables, self.params, index, parent_index, end[0], end[1], length)

    def analytic_expansion(self, pose: tuple[float, float, float], goal: tuple[float, float, float],
                           parent_index: int):
        """The sampled curve from ``pose`` to ``goal`` when it is free: ``(poses, directions, length, cost)``.

        ``poses`` excludes ``pose`` itself and ends on the goal pose; ``directions[i]`` is the direction
        driven into ``poses[i]`` (a cusp's pose comes twice, as :mod:`gridnav.kinematic.curves` samples it).
        None when a step of the curve collides.
        """
        poses, directions, length = curve_samples(pose, goal, self.params, self.ints)
        free, cost = curve_cost(self.tables, self.params, poses, directions, goal, parent_index)
        if not free:
            return None
        return poses[1:], directions[1:], length, cost

    def reached(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> bool:
        """Whether ``pose`` is within ``goal_tolerance`` of the goal (never, without a tolerance)."""
        return self.tolerance is not None and bool(reached(pose[0], pose[1], pose[2], goal, self.params))

    # ------------------------------------------------------------------ the loop
    def search(self, start: tuple[float, float, float], goal: tuple[float, float, float], trace: bool):
        began = time.perf_counter()
        goal_bin = self.bin_of(goal)
        with self.obstacle_field(goal_bin[:2]) as field:  # this query's own: others may run meanwhile
            start_bin = self.bin_of(start)
            # 1) Bins: per bin its best pose, g, parent bin, the primitive that reached it and its poses.
            pose_of = {start_bin: start}
            g_of = {start_bin: 0.0}
            parent_of: dict[tuple[int, int, int], Any] = {start_bin: None}
            move_of: dict[tuple[int, int, int], Any] = {start_bin: (-1, None, 1, 0.0)}
            closed: set[tuple[int, int, int]] = set()
            counter = itertools.count()  # ties go to the first pushed: the heap never compares bins
            open_list = [(0.0, 0.0, next(counter), start_bin)]  # the only entry: its estimate waits for step 3
            expanded = 0
            closest = math.inf
            countdown = 0
            while open_list:
                # 2) Pick the bin of least f (then least h); skip entries left behind by a cheaper pose.
                f, h, _, node = heapq.heappop(open_list)
                if node in closed or f > g_of[node] + h + 1e-12 * max(1.0, f):
                    continue
                if self.max_expansions is not None and expanded >= self.max_expansions:
                    return outcome(PlanStatus.LIMIT_REACHED, expanded=expanded, visited=len(g_of))
                if self.time_limit_s is not None and time.perf_counter() - began > self.time_limit_s:
                    return outcome(PlanStatus.LIMIT_REACHED, expanded=expanded, visited=len(g_of))
                closed.add(node)
                expanded += 1
                pose = pose_of[node]
                index = move_of[node][0]
                if self.reached(pose, goal):
                    return self._found(node, None, pose_of, parent_of, move_of, g_of[node], expanded, len(g_of))
                # 3) Analytic expansion at an interval that shrinks with the least estimate seen. The start
                #    tries its curve first and asks for its estimate only when the curve is blocked.
                if expanded == 1:
                    shot = self.analytic_expansion(pose, goal, index)
                    if shot is not None:
                        return self._found(node, shot, pose_of, parent_of, move_of, g_of[node] + shot[3], expanded,
                                           len(g_of))
                    h = self.heuristic(start, start_bin[:2], goal, field)
                closest = min(closest, h / self.res)
                countdown -= 1
                if math.isfinite(closest) and (countdown <= 0 or node[:2] == goal_bin[:2]):
                    countdown = max(1, int(closest / ANALYTIC_EXPANSION_RATIO))
                    shot = self.analytic_expansion(pose, goal, index) if expanded > 1 else None  # the start's: blocked
                    if shot is not None:
                        return self._found(node, shot, pose_of, parent_of, move_of, g_of[node] + shot[3], expanded,
                                           len(g_of))
                # 4)-7) Successors into their bins.
                for child_index, end, poses, direction, length in self.successors(pose):
                    child = self.bin_of(end)
                    if child in closed or child == node:
                        continue
                    g = g_of[node] + self.step_cost(child_index, index, end, length)
                    if g >= g_of.get(child, math.inf):
                        continue
                    h_child = self.heuristic(end, child[:2], goal, field)
                    if not math.isfinite(h_child):
                        continue
                    pose_of[child], g_of[child], parent_of[child] = end, g, node
                    move_of[child] = (child_index, poses, direction, length)
                    heapq.heappush(open_list, (g + h_child, h_child, next(counter), child))
            return outcome(PlanStatus.NO_PATH, expanded=expanded, visited=len(g_of))

    def _found(self, node, shot, pose_of, parent_of, move_of, cost, expanded, visited):
        """The result: poses from the start through the bins' primitives (and the analytic curve)."""
        chain = []
        while node is not None:
            chain.append(node)
            node = parent_of[node]
        chain.reverse()
        pieces: list[tuple[np.ndarray, np.ndarray]] = []
        length = 0.0
        for bin_ in chain[1:]:
            _, poses, direction, step_length = move_of[bin_]
            pieces.append((poses, np.full(len(poses), direction, dtype=np.int8)))
            length += step_length
        if shot is not None and len(shot[0]):
            pieces.append((shot[0], shot[1]))
            length += shot[2]
        start = np.asarray(pose_of[chain[0]], dtype=np.float64)
        first = int(pieces[0][1][0]) if pieces else 1
        out_poses, out_dirs = [start[None, :]], [np.array([first], dtype=np.int8)]
        last = first
        for poses, dirs in pieces:
            if int(dirs[0]) != last:  # a cusp: its pose again, with the direction that leaves it
                out_poses.append(out_poses[-1][-1:].copy())
                out_dirs.append(np.array([dirs[0]], dtype=np.int8))
            out_poses.append(np.asarray(poses, dtype=np.float64))
            out_dirs.append(dirs)
            last = int(dirs[-1])
        path = np.concatenate(out_poses)
        directions = np.concatenate(out_dirs)
        path.setflags(write=False)
        directions.setflags(write=False)
        return outcome(PlanStatus.FOUND, path, cost, expanded, visited, length=length,
                       extras={"directions": directions, "heading_bins": self.bins})

