"""State-lattice search: a best-first search over lattice poses along a Nav2 control set's primitives.

The reference implementation of ``algorithm="state_lattice"`` (``backend="python"``), after
Pivtoraiko, Knepper and Kelly, "Differentially constrained mobile robot motion planning in state
lattices" (J. Field Robotics 26(3), 2009), with the control sets and knobs of Nav2's Smac State
Lattice planner (``nav2_smac_planner``: ``NodeLattice``, ``LatticeMotionTable``). It is the loop of
:class:`gridnav.kinematic.hybrid_astar.HybridAStar` (bins, open list, close list, analytic expansion,
heuristic, the footprint's step rule) with the lattice's own motion:

1. States. A *lattice pose* is the start's position moved by whole cells, at one of the control set's
   ``heading_angles`` (Nav2 spaces them unevenly). The start's yaw is snapped to the nearest of them
   (``result.extras["start_yaw"]`` holds the yaw the path starts with; the position is kept), so every
   primitive ends on a lattice pose again. A bin is ``(cell, heading index)``; each holds one pose.
2. Successors: the primitives of the pose's heading (``ControlSet.primitives[k]``), their poses moved to
   the pose's position. With ``allow_reverse=True`` (Nav2's ``allow_reverse_expansion``) each pose also
   drives, backwards, the primitives of the opposite heading: the body faces the other way (yaw minus
   pi) and ``directions`` is -1. Every step between consecutive poses of a primitive, the start pose
   included, passes the footprint's step rule (``docs/contract.md``), so turns in place sweep the body.
3. Cost (Nav2's ``NodeLattice::getTraversalCost``, in metres like Hybrid A*'s): a primitive that moves
   costs its ``trajectory_length`` times the cell-cost factor at its end (``1 + cost_penalty * (c / c_min
   - 1)``), times ``non_straight_penalty`` when it has an arc (plus ``change_penalty`` when it turns the
   other way than the primitive before it, by Nav2's ``left_turn``), times ``reverse_penalty`` backwards;
   a turn in place costs ``rotation_penalty`` cells of travel (``rotation_penalty * grid_resolution``
   metres) times the factor.
4. Heuristic: the larger of the obstacle heuristic (as Hybrid A*'s) and the obstacle-free length of the
   analytic curve's motion model: Dubins (Reeds-Shepp with ``allow_reverse``) at the set's
   ``turning_radius`` for ``ackermann``; the straight-line distance for ``diff`` and ``omni``.
5. Analytic expansion, at Hybrid A*'s intervals, by a curve the motion model can drive: for
   ``ackermann`` the Dubins (Reeds-Shepp) curve at the set's turning radius; for ``diff`` and ``omni``
   turn in place to face the goal, drive straight to it, turn in place to the goal's yaw (backwards
   instead, with ``allow_reverse``, when that turns less). The path ends exactly at the goal pose.

The grid's resolution must be the control set's ``grid_resolution`` (primitives end on whole cells).
"""

from __future__ import annotations

import bisect
import math
from typing import Any

import numpy as np

from .._kernels.fields import LazyField
from ..errors import InvalidRequestError
from ..grid import Grid
from ..result import PlanResult, PlanStatus, outcome
from ..spaces import PoseSpace
from .footprint import cost_factor, path_first_collision
from .hybrid_astar import HybridAStar, _wrap, shortest_curve_samples

__all__ = ["StateLattice", "RESOLUTION_TOLERANCE"]

_TWO_PI = 2.0 * math.pi

# Relative difference under which the map's resolution and the control set's count as one (Nav2 writes
# grid_resolution with 5 decimals; maps write theirs in full).
RESOLUTION_TOLERANCE = 1e-6


class _Move:
    """One primitive as the search drives it: from the origin pose at a heading, forwards or backwards."""

    __slots__ = ("primitive", "poses", "end_heading", "direction", "length", "turns_in_place", "arc", "left_turn")

    def __init__(self, primitive: Any, start_yaw: float, end_heading: int, direction: int):
        poses = np.array(primitive.poses, dtype=np.float64)
        if direction < 0:  # driven backwards: the same positions, the body facing the other way
            poses[:, 2] = np.mod(poses[:, 2] - math.pi, _TWO_PI)
        # Nav2 lists the start pose only in a turn in place: drop it, the search has it already.
        while len(poses) > 1 and poses[0, 0] == 0.0 and poses[0, 1] == 0.0 and \
                abs(_wrap(poses[0, 2] - start_yaw)) < 1e-9:
            poses = poses[1:]
        poses.setflags(write=False)
        self.primitive = primitive
        self.poses = poses
        self.end_heading = end_heading
        self.direction = direction
        self.length = float(primitive.trajectory_length)
        self.turns_in_place = primitive.kind == "turn_in_place"
        self.arc = primitive.arc_length >= 0.001  # Nav2: "arc_length < 0.001" is a straight move
        self.left_turn = bool(primitive.left_turn)


class StateLattice(HybridAStar):
    """The reference state-lattice search (see the module docstring), built once per grid and options."""

    def __init__(self, grid: Grid, options: Any):
        self.grid = grid
        self.options = options
        self.space = PoseSpace(grid, options)  # the vehicle and the grid's resolution, checked
        self.vehicle = vehicle = options.vehicle
        cs = vehicle.control_set
        if cs is None:
            raise InvalidRequestError(
                "algorithm='state_lattice' drives a control set's primitives: give the vehicle one, "
                "Vehicle(footprint=..., control_set=gridnav.lattice.load_control_set(FILE)) or "
                "gridnav.lattice.generate(...) (--control-set FILE on the command line)")
        if vehicle.motion != "dubins":
            raise InvalidRequestError(
                f"a state lattice drives its control set ({cs.motion_model}); Vehicle(motion={vehicle.motion!r}) is "
                "Hybrid A*'s: leave motion at its default and pass allow_reverse=True to reverse along the primitives")
        if "heading_bins" in options.given:
            raise InvalidRequestError(
                f"a state lattice's headings are its control set's {cs.num_of_headings} heading_angles; heading_bins is "
                "Hybrid A*'s: leave it out")
        self.res = float(grid.resolution)  # type: ignore[arg-type]
        if abs(self.res - cs.grid_resolution) > RESOLUTION_TOLERANCE * cs.grid_resolution:
            raise InvalidRequestError(
                f"the control set is for {cs.grid_resolution:g} m cells but the map has {self.res:g} m cells: load the "
                f"map at {cs.grid_resolution:g} m, resample it (grid.resampled({cs.grid_resolution:g}); --resample on "
                f"the command line), or make a set for this map with gridnav.lattice.generate("
                f"motion={cs.motion_model!r}, turning_radius={cs.turning_radius:g}, grid_resolution={self.res:g})")
        self.control_set = cs
        self.checker = self.space.checker
        self.tables = self.checker.tables
        self.headings = cs.heading_angles
        self.bins = cs.num_of_headings
        self.bin_size = _TWO_PI / self.bins
        self.origin = grid.origin if grid.origin is not None else (0.0, 0.0)
        self.radius = cs.turning_radius
        self.reverses = bool(options.allow_reverse)
        self.tolerance = options.goal_tolerance
        self.max_expansions = options.max_expansions
        self.time_limit_s = options.time_limit_s
        self.primitives = ()  # the base's steering table: not a lattice's (its moves are self.moves)
        self.moves = self._moves(cs)
        self._init_fields()  # Hybrid A*'s obstacle fields

    def _moves(self, cs: Any) -> list[list[_Move]]:
        """Per heading, the moves a pose at it may make: the forward primitives, then the reversed ones."""
        n = cs.num_of_headings
        moves: list[list[_Move]] = [[_Move(p, self.headings[k], p.end_heading, 1) for p in cs.primitives[k]]
                                    for k in range(n)]
        if not self.reverses:
            return moves
        for k in range(n):
            opposite = self.heading_index(self.headings[k] + math.pi)
            if abs(_wrap(self.headings[opposite] - self.headings[k] - math.pi)) > 1e-6:
                raise InvalidRequestError(
                    f"allow_reverse needs every heading's opposite among the control set's heading_angles; "
                    f"{self.headings[k]:.6g} rad has none: use a set with an even number of symmetric headings")
            for p in cs.primitives[opposite]:
                end = self.heading_index(self.headings[p.end_heading] - math.pi)
                moves[k].append(_Move(p, self.headings[k], end, -1))
        return moves

    # ------------------------------------------------------------------ lattice headings
    def heading_index(self, yaw: float) -> int:
        """The index of the lattice heading nearest ``yaw`` (radians, any turn)."""
        a = yaw % _TWO_PI
        headings = self.headings
        i = bisect.bisect_left(headings, a)
        below, above = headings[i - 1] if i > 0 else headings[-1] - _TWO_PI, \
            headings[i] if i < len(headings) else headings[0] + _TWO_PI
        return (i - 1) % len(headings) if a - below <= above - a else i % len(headings)

    def bin_of(self, pose: tuple[float, float, float]) -> tuple[int, int, int]:
        """``(row, col, heading index)`` of a pose on the map."""
        u = math.floor((pose[0] - self.origin[0]) / self.res)
        up = math.floor((pose[1] - self.origin[1]) / self.res)
        return (self.grid.rows - 1 - up, u, self.heading_index(pose[2]))

    def to_cells(self, poses: np.ndarray) -> np.ndarray:
        """``(N, 3)`` metres and radians as the checker's cells (from the map's lower-left corner, v up)."""
        out = np.empty_like(poses)
        out[:, 0] = (poses[:, 0] - self.origin[0]) / self.res
        out[:, 1] = (poses[:, 1] - self.origin[1]) / self.res
        out[:, 2] = poses[:, 2]
        return out

    def factor(self, pose: tuple[float, float, float]) -> float:
        """The cell-cost factor of a step ending at ``pose`` (the checker's rule)."""
        return float(cost_factor(self.tables, (pose[0] - self.origin[0]) / self.res,
                                 (pose[1] - self.origin[1]) / self.res))

    # ------------------------------------------------------------------ the hooks
    def curve_length(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> float:
        """The obstacle-free length of the analytic expansion's motion model (module docstring, step 4)."""
        if self.control_set.motion_model != "ackermann":
            return math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        from .curves import dubins as dubins_core
        from .curves import reeds_shepp as rs_core

        if self.reverses:
            return float(rs_core.reeds_shepp_length(pose, goal, self.radius))
        return float(dubins_core.dubins_length(pose, goal, self.radius))

    def heuristic(self, pose: tuple[float, float, float], cell: tuple[int, int],
                  goal: tuple[float, float, float], field: LazyField) -> float:
        """``max(obstacle heuristic, curve length)`` in metres; ``inf`` when the goal's cell is out of reach."""
        obstacle = field.value(*cell) * self.res
        if not math.isfinite(obstacle):
            return math.inf
        return max(obstacle, self.curve_length(pose, goal))

    def reached(self, pose: tuple[float, float, float], goal: tuple[float, float, float]) -> bool:
        """Whether ``pose`` is within ``goal_tolerance`` of the goal (never, without a tolerance)."""
        if self.tolerance is None:
            return False
        metres, radians = self.tolerance
        return math.hypot(pose[0] - goal[0], pose[1] - goal[1]) <= metres and abs(_wrap(pose[2] - goal[2])) <= radians

    def successors(self, pose: tuple[float, float, float]):
        """``(move, end pose, poses (k, 3), direction, length)`` of each free primitive from ``pose``."""
        k = self.heading_index(pose[2])
        x, y = pose[0], pose[1]
        for move in self.moves[k]:
            poses = np.empty((len(move.poses) + 1, 3))
            poses[0] = pose
            poses[1:, 0] = move.poses[:, 0] + x
            poses[1:, 1] = move.poses[:, 1] + y
            poses[1:, 2] = move.poses[:, 2]
            if path_first_collision(self.tables, self.to_cells(poses), np.zeros(0)) >= 0:
                continue
            end = (float(poses[-1, 0]), float(poses[-1, 1]), float(poses[-1, 2]))
            yield move, end, poses[1:], move.direction, move.length

    def step_cost(self, index: Any, parent_index: Any, end: tuple[float, float, float], length: float) -> float:
        """Nav2's lattice traversal cost of a move (module docstring, step 3), in metres."""
        move: _Move = index
        vehicle = self.vehicle
        factor = self.factor(end)
        if move.turns_in_place:
            return vehicle.rotation_penalty * self.res * factor
        cost = move.length * factor
        if move.arc:
            change = isinstance(parent_index, _Move) and parent_index.left_turn != move.left_turn
            cost *= vehicle.non_straight_penalty + (vehicle.change_penalty if change else 0.0)
        if move.direction < 0:
            cost *= vehicle.reverse_penalty
        return cost

    def analytic_expansion(self, pose: tuple[float, float, float], goal: tuple[float, float, float],
                           parent_index: Any):
        """The sampled curve from ``pose`` to ``goal`` when it is free: ``(poses, directions, length, cost)``."""
        if self.control_set.motion_model == "ackermann":
            return self._curve_expansion(pose, goal)
        return self._turn_drive_turn(pose, goal)

    def _curve_expansion(self, pose, goal):
        """Hybrid A*'s sampled Reeds-Shepp (Dubins) curve at the set's radius, priced as a lattice's."""
        poses, directions, length = shortest_curve_samples(tuple(pose), tuple(goal), self.radius, self.res,
                                                           self.reverses)
        return self._shot(poses, directions, goal, length)

    def _turn_drive_turn(self, pose, goal):
        """Turn in place to face the goal (or away from it, backwards), drive straight, turn to its yaw."""
        dx, dy = goal[0] - pose[0], goal[1] - pose[1]
        distance = math.hypot(dx, dy)
        yaw = pose[2]
        direction = 1
        if distance > 0.0:
            bearing = math.atan2(dy, dx)
            turns = abs(_wrap(bearing - yaw)) + abs(_wrap(goal[2] - bearing))
            back = bearing + math.pi
            if self.reverses and abs(_wrap(back - yaw)) + abs(_wrap(goal[2] - back)) < turns:
                bearing, direction = back, -1
            facing = yaw + _wrap(bearing - yaw)
        else:
            facing = yaw
        pieces = [np.asarray([pose], dtype=np.float64)]
        pieces.append(self._turn(pose[0], pose[1], yaw, facing))
        steps = max(1, math.ceil(distance / self.res - 1e-9)) if distance > 0.0 else 0
        if steps:
            t = np.arange(1, steps + 1) / steps
            line = np.column_stack([pose[0] + t * dx, pose[1] + t * dy, np.full(steps, facing)])
            line[-1, :2] = goal[:2]  # exactly where the last turn happens, not an ulp beside it
            pieces.append(line)
        last = pieces[-1][-1] if len(pieces[-1]) else pose
        pieces.append(self._turn(goal[0], goal[1], float(last[2]), facing + _wrap(goal[2] - facing)))
        poses = np.concatenate([p for p in pieces if len(p)])
        directions = np.full(len(poses), direction, dtype=np.int8)
        return self._shot(poses, directions, goal, distance)

    def _turn(self, x: float, y: float, frm: float, to: float) -> np.ndarray:
        """Poses turning in place at ``(x, y)`` from yaw ``frm`` to ``to``, at most a heading bin apart."""
        turn = to - frm
        steps = math.ceil(abs(turn) / self.bin_size - 1e-9) if abs(turn) > 1e-12 else 0
        if not steps:
            return np.zeros((0, 3))
        t = np.arange(1, steps + 1) / steps
        return np.column_stack([np.full(steps, x), np.full(steps, y), frm + t * turn])

    def _shot(self, poses: np.ndarray, directions: np.ndarray, goal, length: float):
        """Check a sampled curve by the step rule and price it; None when a step collides."""
        if len(poses) == 1:
            poses, directions = np.vstack([poses, poses]), np.concatenate([directions, directions])
        if path_first_collision(self.tables, self.to_cells(poses), np.zeros(0)) >= 0:
            return None
        poses[-1] = goal
        vehicle = self.vehicle
        cost = 0.0
        for i in range(1, len(poses)):
            a, b = poses[i - 1], poses[i]
            turn = abs(_wrap(b[2] - a[2]))
            chord = math.hypot(b[0] - a[0], b[1] - a[1])
            factor = self.factor((float(b[0]), float(b[1]), float(b[2])))
            if chord == 0.0:
                # A turn in place: rotation_penalty cells of travel per heading bin turned. A car's curve has
                # none: its pose twice is a cusp, or the goal within the curves' precision of the pose (5e-10
                # rad: docs/kinematic.md), which costs nothing, as its curve has no length.
                if self.control_set.motion_model != "ackermann":
                    cost += vehicle.rotation_penalty * self.res * factor * turn / self.bin_size
                continue
            step = chord if turn < 1e-12 else chord * (0.5 * turn) / math.sin(0.5 * turn)
            step *= factor
            if turn >= 1e-12:
                step *= vehicle.non_straight_penalty
            if directions[i] < 0:
                step *= vehicle.reverse_penalty
            cost += step
        return poses[1:], np.asarray(directions[1:], dtype=np.int8), length, cost

    # ------------------------------------------------------------------ the loop
    def search(self, start: tuple[float, float, float], goal: tuple[float, float, float], trace: bool) -> PlanResult:
        snapped = (start[0], start[1], self.headings[self.heading_index(start[2])])
        if not self.checker.pose_free(*snapped):  # free at its own yaw (the pipeline checked), not at the lattice's
            reason = (f"{self.checker.collision_part(*snapped)} at the lattice heading nearest the start's yaw "
                      f"({snapped[2]:.6g} rad)")
            return outcome(PlanStatus.START_BLOCKED, extras={"blocked": reason})
        result = super().search(snapped, goal, trace)
        if result.found:
            result._extras = {**result._extras, "start_yaw": snapped[2], "lattice_headings": self.bins}
        return result
