"""The robot's view of a plan: metres in, metres out.

:class:`WorldPlanner` / :func:`plan_world` inflate the map once by the robot's
radius (:func:`gridnav.robot.inflate`; the map's distance transform,
:func:`gridnav.clearance.distance_squared`, is computed once and serves the
inflation, the any-angle planners' clearance rule, ``simplify`` and
smoothing), convert the start and goal from metres,
deal with a start inside the inflated zone and a goal off the free space the
way a robot needs, plan with :class:`gridnav.Planner`, and return a
:class:`WorldPlan` with waypoints and length in metres.

With a ``vehicle`` (a :class:`gridnav.Vehicle`: a footprint or a disc, a turning radius, forward
only or also in reverse) the planner plans poses instead: the start and goal are ``(x, y, yaw)``,
the map is not inflated (the vehicle's footprint is checked against the map's own cells by
``algorithm="hybrid_astar"``, ``docs/kinematic.md``), and the :class:`WorldPlan` carries
``poses`` (N, 3) and ``directions`` (+1 forward, -1 reverse) besides the waypoints.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_flag
from ..clearance import SegmentClearance, distance_squared, known_distances
from ..errors import InvalidRequestError, shown
from ..geometry import path_length
from ..geometry import segment_cells as _segment_cells
from ..grid import Cell, Grid, _finite_float
from ..options import check_option_names
from ..planner import Planner
from ..result import PlanResult, PlanStatus
from .connectivity import free_labels
from .costmap import DEFAULT_COST_SCALING, DEFAULT_COST_WEIGHT, check_metres, inflate
from .postprocess import path_to_world, points_to_world, shortcut_path

__all__ = ["WorldPlan", "WorldPlanner", "plan_world", "segment_cells", "world_to_grid_point"]


def world_to_grid_point(grid: Grid, xy: Sequence[float]) -> tuple[float, float]:
    """A world point ``(x, y)`` in metres as a continuous ``(row, col)`` point of :mod:`gridnav.geometry`."""
    res = grid.resolution
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    return grid.rows - (xy[1] - oy) / res - 0.5, (xy[0] - ox) / res - 0.5  # type: ignore[operator]


def segment_cells(grid: Grid, a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    """Every cell whose closed square the segment from world point ``a`` to ``b`` touches, as (K, 2) ``(row, col)``.

    :func:`gridnav.geometry.segment_cells` on the grid's geometry: exact and
    conservative (a segment through a corner touches all the cells that share it).

    >>> g = Grid(np.zeros((3, 3), dtype=bool), resolution=1.0)
    >>> segment_cells(g, (0.5, 0.5), (2.5, 2.5)).tolist()
    [[1, 0], [2, 0], [0, 1], [1, 1], [2, 1], [0, 2], [1, 2]]
    """
    return _segment_cells(world_to_grid_point(grid, a), world_to_grid_point(grid, b), grid.shape)


# How far past a distance limit a centre may lie and still count as within it: float rounding only.
WITHIN_SLACK = 1e-9


def _within(candidates: np.ndarray, grid: Grid, point: tuple[float, float], within_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate cells whose centre is at most ``within_m`` from ``point``, sorted by (distance, row, col).

    A distance equal to ``within_m`` up to rounding (``1e-9`` relative, as the inflation rule) counts as
    within: a cell 0.1 m away (``0.10000000000000009`` in floats) is within ``within_m=0.1``.
    """
    res = grid.resolution
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    x, y = point
    # Beyond the map's extent a larger distance selects nothing more (and would overflow the cell indices).
    reach = min(within_m, float(grid.rows + grid.cols + 2) * res)  # type: ignore[operator]
    # Only cells in the bounding box of the tolerance disc can qualify.
    c0 = max(0, int(math.floor((x - reach - ox) / res)) - 1)  # type: ignore[operator]
    c1 = min(grid.cols, int(math.floor((x + reach - ox) / res)) + 2)  # type: ignore[operator]
    up0 = max(0, int(math.floor((y - reach - oy) / res)) - 1)  # type: ignore[operator]
    up1 = min(grid.rows, int(math.floor((y + reach - oy) / res)) + 2)  # type: ignore[operator]
    r0, r1 = grid.rows - up1, grid.rows - up0
    empty = np.zeros(0, dtype=np.int64)
    if c0 >= c1 or r0 >= r1:
        return empty, empty, np.zeros(0)
    rows, cols = np.nonzero(candidates[r0:r1, c0:c1])
    rows = rows + r0
    cols = cols + c0
    cx, cy = grid.cell_to_world(rows, cols)
    distance = np.hypot(cx - x, cy - y)
    ok = distance <= within_m * (1 + WITHIN_SLACK)
    rows, cols, distance = rows[ok], cols[ok], distance[ok]
    order = np.lexsort((cols, rows, distance))
    return rows[order], cols[order], distance[order]


def _nearest(candidates: np.ndarray, grid: Grid, point: tuple[float, float], within_m: float) -> tuple[Cell, float] | None:
    """The candidate cell whose centre is nearest ``point`` and at most ``within_m`` away (ties: lower row, col)."""
    rows, cols, distance = _within(candidates, grid, point, within_m)
    if not len(rows):
        return None
    return (int(rows[0]), int(cols[0])), float(distance[0])


@dataclass(frozen=True, eq=False)
class WorldPlan:
    """A plan in metres. Truthy only when a path was found.

    Attributes
    ----------
    result : PlanResult
        The grid plan on the inflated grid.
    waypoints : ndarray, shape (N, 2)
        ``(x, y)`` in metres of the path's cell centres, start first, rounded to
        the decimals the map's origin and resolution need; with
        ``simplify=True`` only the corners of straight segments that keep the
        robot's clearance (:func:`gridnav.robot.shortcut_path`); with
        ``smooth=True`` the smoothed points (not rounded). Empty without a path.
    length_m : float
        Length in metres of the polyline through the waypoints (``nan`` without
        a path): ``result.length * resolution``, or less with ``simplify=True``
        or ``smooth=True`` (the smoothed path is never longer than the plan's).
    grid, map : Grid
        The inflated grid the plan was made on, and the grid before inflation.
    start_xy, goal_xy : (x, y)
        The points asked for, in metres.
    start_cell, goal_cell : (row, col)
        The cells planned from and to (after any start escape or goal adjustment).
    start_escaped : bool
        Whether the start was moved out of the inflated zone (``start_escape_m``),
        by ``start_moved_m`` metres.
    goal_adjusted : bool
        Whether the goal was moved to a reachable free cell (``goal_tolerance_m``);
        ``goal_offset_m`` is the distance from the goal point to the goal cell's centre.
    robot_radius_m : float or None
        The round robot's radius; None for a plan with a ``vehicle``.
    vehicle : gridnav.Vehicle or None
        The vehicle of a pose plan (``WorldPlanner(..., vehicle=...)``), else None.
    start_pose, goal_pose : (x, y, yaw) or None
        The poses asked for, with a vehicle (``start_xy``, ``goal_xy`` are their positions).
    poses : ndarray, shape (N, 3), or None
        With a vehicle: the path's poses ``(x, y, yaw)`` (metres, radians counter-clockwise from
        +x; the heading the robot faces, also on a reverse segment), at most one cell apart,
        from the start pose to the goal pose; ``waypoints`` are their ``(x, y)``. Empty without
        a path; None for a round robot's plan.
    directions : ndarray, shape (N,), or None
        With a vehicle: +1 where the robot drives forward into the pose, -1 in reverse.
    smoothed : bool
        Whether the waypoints are the shortcut and smoothed path (``smooth=True``).
    clearance_m : float or None
        With ``smoothed``: the clearance every new segment keeps from the map's
        blocked and unknown cells, in metres.
    reason : str or None
        One line for a start or goal that blocks the plan: what blocks it (a
        blocked or unknown map cell, or the robot's radius from one), how far
        the nearest way out is, and the option that takes it
        (``start_escape_m`` / ``--start-escape``, ``goal_tolerance_m`` /
        ``--goal-tolerance``); also why a start or goal could not be moved as
        asked. None otherwise.
    """

    result: PlanResult
    waypoints: np.ndarray
    length_m: float
    grid: Grid
    map: Grid
    start_xy: tuple[float, float]
    goal_xy: tuple[float, float]
    start_cell: Cell
    goal_cell: Cell
    robot_radius_m: float | None
    start_escaped: bool = False
    start_moved_m: float = 0.0
    goal_adjusted: bool = False
    goal_offset_m: float = 0.0
    reason: str | None = None
    smoothed: bool = False
    clearance_m: float | None = None
    vehicle: Any = None
    start_pose: tuple[float, float, float] | None = None
    goal_pose: tuple[float, float, float] | None = None
    poses: np.ndarray | None = None
    directions: np.ndarray | None = None

    def __bool__(self) -> bool:
        return bool(self.result)

    @property
    def status(self) -> PlanStatus:
        return self.result.status

    def to_dict(self) -> dict[str, Any]:
        """The CLI's ``--json`` record: the core keys, where the ends went, ``waypoints`` and ``length_m``.

        A pose plan's record has ``start_pose``, ``goal_pose``, ``vehicle`` (its shape, turning
        radius and motion), ``poses`` (``[[x, y, yaw], ...]``) and ``directions`` instead of the
        round robot's radius and the start and goal adjustments.
        """
        record = self.result.to_dict()
        if self.vehicle is not None:
            record.update({
                "start_pose": list(self.start_pose),  # type: ignore[arg-type]
                "goal_pose": list(self.goal_pose),  # type: ignore[arg-type]
                "vehicle": _vehicle_record(self.vehicle),
                "start_cell": list(self.start_cell), "goal_cell": list(self.goal_cell),
            })
        else:
            record.update({
                "start_xy": list(self.start_xy), "goal_xy": list(self.goal_xy),
                "robot_radius_m": self.robot_radius_m,
                "start_escaped": self.start_escaped, "start_moved_m": self.start_moved_m,
                "goal_adjusted": self.goal_adjusted, "goal_offset_m": self.goal_offset_m,
                "start_cell": list(self.start_cell), "goal_cell": list(self.goal_cell),
            })
        if self.reason is not None:
            record["reason"] = self.reason
        if self.smoothed:
            record["smoothed"] = True
            record["clearance_m"] = self.clearance_m
        record["waypoints"] = self.waypoints.tolist()
        if self.poses is not None:
            record["poses"] = self.poses.tolist()
            record["directions"] = self.directions.tolist()  # type: ignore[union-attr]
        record["length_m"] = None if not self.result.found else float(self.length_m)
        return record

    def path_points(self) -> np.ndarray:
        """The path as continuous ``(row, col)`` points of the grid (cell centres at integers), for figures."""
        if self.poses is None:
            return np.asarray(self.result.path, dtype=np.float64).reshape(-1, 2)
        rows, cols = world_to_grid_point(self.grid, (self.poses[:, 0], self.poses[:, 1]))
        return np.column_stack([rows, cols]).reshape(-1, 2)

    def to_text(self, suffix: str) -> str:
        """The plan as the text of a ``.json``, ``.csv`` or ``.yaml`` file (a ``nav_msgs/Path``), by ``suffix``.

        :func:`gridnav.io.paths.format_path` of :meth:`to_dict`; the YAML's
        orientations follow its heading rule (each waypoint faces the next; the poses of a
        plan with a vehicle keep their own heading), and a pose plan's CSV and YAML carry
        each pose's yaw and direction.
        """
        from ..io.paths import format_path

        return format_path(self.to_dict(), suffix)

    def to_bag(self, path: str | Path, *, inflated: bool = False, search: bool = False,
               stamp_ns: int | None = None) -> Path:
        """Write the map (``/map``), the path (``/plan``) and optionally the search (``/search``) to a ROS bag.

        The format follows the suffix: ``.mcap`` (opens in Foxglove), ``.db3``
        (rosbag2 sqlite3) or ``.bag`` (ROS 1); needs the ``gridnav[ros]``
        extra. ``inflated=True`` writes the inflated grid as the map;
        ``search=True`` needs a plan made with ``trace=True``. See
        :func:`gridnav.io.rosbag.write_plan_bag`.
        """
        from ..io.rosbag import write_plan_bag

        inflated, search = check_flag(inflated, "inflated"), check_flag(search, "search")
        trace = self.result.trace
        if search and trace is None:
            raise InvalidRequestError("search=True needs a plan made with trace=True (WorldPlanner.plan(..., trace=True))")
        path_poses = self.poses if self.poses is not None else self.waypoints
        return write_plan_bag(self.grid if inflated else self.map, path_poses, path,
                              trace=trace if search else None, stamp_ns=stamp_ns)

    def __repr__(self) -> str:
        if self and self.poses is not None:
            return f"<WorldPlan FOUND length_m={self.length_m:.3f} poses={len(self.poses)}>"
        if self:
            return f"<WorldPlan FOUND length_m={self.length_m:.3f} waypoints={len(self.waypoints)}>"
        return f"<WorldPlan {self.status.value}>"


def _vehicle_record(vehicle: Any) -> dict[str, Any]:
    """A vehicle's shape, turning radius and motion as plain data (a pose plan's record)."""
    shape: dict[str, Any] = ({"radius_m": vehicle.radius} if vehicle.is_disc
                             else {"footprint": [list(corner) for corner in vehicle.footprint]})
    cs = vehicle.control_set
    if cs is None:
        return {**shape, "min_turning_radius_m": vehicle.min_turning_radius, "motion": vehicle.motion}
    return {**shape, "min_turning_radius_m": cs.turning_radius, "motion": cs.motion_model,
            "control_set": {"motion_model": cs.motion_model, "num_of_headings": cs.num_of_headings,
                            "grid_resolution_m": cs.grid_resolution, "primitives": cs.number_of_trajectories}}


def _point(name: str, value: object) -> tuple[float, float]:
    pair = None
    if isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, (str, bytes, bytearray)) and len(value) == 2:
        pair = tuple(_finite_float(v) for v in value)
    if pair is None or None in pair:
        raise InvalidRequestError(f"{name} must be an (x, y) pair of finite metres, got {shown(value)}")
    return pair  # type: ignore[return-value]


class WorldPlanner:
    """Plans for a round robot, or for a vehicle's poses, on a map in metres; answers many queries.

    Parameters
    ----------
    map : Grid or path
        A grid with a ``resolution``, or a file for :func:`gridnav.load_map`
        (a map_server ``.yaml``, an image, ...).
    robot_radius_m : float
        The robot's radius; cells closer than this to a blocked cell are
        blocked (:func:`gridnav.robot.inflate`). Give this or ``vehicle``.
    vehicle : gridnav.Vehicle, optional
        Plan poses ``(x, y, yaw)`` for this vehicle instead (its footprint or disc, turning
        radius, motion and penalties), with ``algorithm="hybrid_astar"`` (the default then; a vehicle
        with a ``control_set`` plans on ``algorithm="state_lattice"`` by default).
        The map is not inflated: the footprint is checked against the map's own blocked (and,
        by ``unknown``, unknown) cells, exactly (``docs/contract.md``). ``inflation_radius_m``
        still gives the cells near walls costs, which the vehicle's ``cost_penalty`` weighs;
        ``heading_bins`` and ``goal_tolerance=(metres, radians)`` are planning options.
    inflation_radius_m, cost_scaling_factor, cost_weight : optional
        Nav2-style cost inflation (:func:`gridnav.robot.inflate`); off when
        ``inflation_radius_m`` is None.
    unknown : {"blocked", "free"}, optional
        How unknown cells plan. For a file: passed to the loader (default
        ``"blocked"``). For a grid with an ``unknown`` mask: re-derives its
        blocked cells; ``None`` keeps the grid as it is.
    **plan_options
        Options of :class:`gridnav.Planner` (``algorithm``, ``heuristic``,
        ``neighborhood``, ``corner_cutting``, ``backend``, limits). Only
        ``corner_cutting="never"`` (the default) keeps the robot's radius clear
        on the diagonal steps. An any-angle planner (``theta_star``,
        ``lazy_theta_star``) gets ``sight_clearance`` set to the radius in
        cells, so each of its segments keeps the radius from every blocked
        cell centre of the map (``docs/robot-maps.md``, section 3); the
        option is the robot layer's to set.

    >>> blocked = np.zeros((10, 20), dtype=bool); blocked[3:, 10] = True
    >>> robot = WorldPlanner(Grid(blocked, resolution=0.1), robot_radius_m=0.15)
    >>> route = robot.plan((0.25, 0.25), (1.75, 0.25), simplify=True)
    >>> bool(route), round(route.length_m, 3), route.waypoints.round(2).tolist()
    (True, 2.003, [[0.25, 0.25], [0.95, 0.85], [1.25, 0.85], [1.75, 0.25]])

    A car 0.3 m long that turns no tighter than 0.5 m (forward only), through a 0.4 m door
    (poses: x, y, yaw):

    >>> from gridnav import Vehicle
    >>> walls = np.zeros((20, 30), dtype=bool); walls[:, 15] = True; walls[8:12, 15] = False
    >>> car = Vehicle(footprint=[(-0.1, -0.08), (0.2, -0.08), (0.2, 0.08), (-0.1, 0.08)], min_turning_radius=0.5)
    >>> drive = WorldPlanner(Grid(walls, resolution=0.1), vehicle=car).plan((0.5, 0.5, 0.0), (2.5, 1.5, 0.0))
    >>> bool(drive), drive.poses.shape, drive.poses[0].tolist(), drive.poses[-1].tolist(), set(drive.directions.tolist())
    (True, (28, 3), [0.5, 0.5, 0.0], [2.5, 1.5, 0.0], {1})
    """

    def __init__(
        self,
        map: Grid | str | Path,
        *,
        robot_radius_m: float | None = None,
        vehicle: Any = None,
        inflation_radius_m: float | None = None,
        cost_scaling_factor: float = DEFAULT_COST_SCALING,
        cost_weight: float = DEFAULT_COST_WEIGHT,
        unknown: str | None = None,
        **plan_options: Any,
    ):
        check_option_names(plan_options, "WorldPlanner")
        if isinstance(map, Grid):
            grid = map
            if unknown is not None and grid.unknown is not None:
                from ..io.image import blocked_with_unknown

                occupied = grid.blocked & ~grid.unknown
                grid = grid.with_blocked(blocked_with_unknown(occupied, grid.unknown, unknown, grid.source or "<grid>"))
        else:
            from ..io import load_map

            grid = load_map(map) if unknown is None else load_map(map, unknown=unknown)
        if grid.resolution is None:
            raise InvalidRequestError(
                f"{grid.source or 'the grid'} has no resolution, so a plan in metres cannot be placed on it "
                "(Moving AI maps and ASCII grids are in cells); give it one with load_map(path, resolution=...) "
                "or Grid(..., resolution=...), or plan in cells with gridnav.Planner"
            )
        self.map = grid
        self.vehicle = vehicle
        self._labels: np.ndarray | None = None
        if vehicle is not None:
            self._init_poses(robot_radius_m, inflation_radius_m, cost_scaling_factor, cost_weight, plan_options)
            return
        if robot_radius_m is None:
            raise InvalidRequestError(
                "a plan in metres needs the robot's shape: robot_radius_m=r (metres, 0 for a point) for a round "
                "robot, or vehicle=gridnav.Vehicle(footprint=... or radius=..., min_turning_radius=...) for poses"
            )
        self.robot_radius_m = check_metres("robot_radius_m", robot_radius_m)
        #: The robot's radius in cells: what every straight segment keeps from the map's blocked centres.
        self.radius_cells = self.robot_radius_m / grid.resolution  # type: ignore[operator]
        # The map's distance transform, once: the inflation, the any-angle planner's clearance rule (handed on
        # while the planner is built) and the rule of simplify and smoothing all read it. Not kept afterwards.
        wanted = grid.blocked.any() and (self.robot_radius_m > 0 or inflation_radius_m is not None)
        squared = distance_squared(grid.blocked) if wanted else None
        self.grid = inflate(grid, robot_radius_m, inflation_radius_m=inflation_radius_m,
                            cost_scaling_factor=cost_scaling_factor, cost_weight=cost_weight, squared=squared)
        options = _with_clearance(plan_options, self.radius_cells)
        if squared is None:
            self.planner = Planner(self.grid, **options)
        else:
            with known_distances(self.grid.obstacle_cells, squared):
                self.planner = Planner(self.grid, **options)
        # The clearance rule of the robot's radius on the map, for simplify and smoothing.
        self._segment_rule = SegmentClearance(self.map.blocked, self.radius_cells, squared)
        if self.planner.options.nodes != "centers":
            raise InvalidRequestError(
                f"a robot plans between cell centres (the map frame's cells); nodes={self.planner.options.nodes!r} "
                "is for grid-corner benchmarks: leave nodes at 'centers'"
            )

    def _init_poses(self, robot_radius_m: Any, inflation_radius_m: Any, cost_scaling_factor: Any, cost_weight: Any,
                    plan_options: dict[str, Any]) -> None:
        """The planner of a vehicle's poses: the map itself (inflation costs only) and a pose search."""
        if robot_radius_m is not None:
            raise InvalidRequestError(
                f"robot_radius_m={shown(robot_radius_m)} with a vehicle: the vehicle carries the robot's shape "
                "(Vehicle(footprint=...) or Vehicle(radius=...)); leave robot_radius_m out"
            )
        self.robot_radius_m = None
        grid = self.map
        # The footprint is checked on the map's own cells; inflation only adds costs (a 0 m radius blocks nothing).
        self.grid = grid if inflation_radius_m is None else inflate(
            grid, 0.0, inflation_radius_m=inflation_radius_m, cost_scaling_factor=cost_scaling_factor,
            cost_weight=cost_weight)
        default = "hybrid_astar" if self.vehicle.control_set is None else "state_lattice"
        self.planner = Planner(self.grid, **{"algorithm": default, **plan_options, "vehicle": self.vehicle})

    def _reachable(self, cell: Cell) -> np.ndarray:
        """The free cells of the inflated grid a plan from ``cell`` can reach (labels computed once)."""
        if self._labels is None:
            o = self.planner.options
            self._labels = free_labels(self.grid, o.neighborhood, o.corner_cutting)
        if self.grid.blocked[cell]:
            return np.zeros(self.grid.shape, dtype=bool)
        return self._labels == self._labels[cell]

    def _shortcut(self, path: np.ndarray) -> np.ndarray:
        """The path as straight segments that keep the robot's clearance (:func:`shortcut_path`)."""
        return shortcut_path(path, self.grid, self.map.blocked, self.radius_cells,
                             corner_cutting=self.planner.options.corner_cutting, rule=self._segment_rule)

    def _why_blocked(self, status: PlanStatus, start: Cell, start_pt: tuple[float, float], goal: Cell,
                     goal_pt: tuple[float, float]) -> str:
        """One line for a blocked end: what blocks it, how far the nearest way out is, and the option that takes it."""
        end, cell, point = ("start", start, start_pt) if status is PlanStatus.START_BLOCKED else ("goal", goal, goal_pt)
        where = f"the {end} ({point[0]:g}, {point[1]:g})"
        unknown = self.map.unknown
        if self.map.blocked[cell]:
            what = "unknown space (planned as blocked)" if unknown is not None and unknown[cell] else "a blocked map cell"
            why = f"{where} is on {what}"
        else:
            near = _nearest(self.map.blocked, self.grid, self.grid.cell_to_world(*cell), self.robot_radius_m)
            (r, c), d = near if near is not None else ((None, None), float("nan"))
            what = "an unknown cell" if unknown is not None and r is not None and unknown[r, c] else "a blocked cell"
            why = (f"{where} is within the robot's radius ({self.robot_radius_m:g} m) of {what}: its cell's centre is "
                   f"{d:.3f} m from that cell's")
        if end == "goal":
            return why + self._tolerance_hint(self._reachable(start), point)
        if self.map.blocked[cell]:
            found = _expanding(lambda m: _nearest(~self.grid.blocked, self.grid, point, m), self.grid)
            hint = "" if found is None else (f"; the nearest safe cell is {found[1]:.3f} m away at "
                                             f"({_xy(self.grid, found[0])})")
            return (why + "; start_escape_m (--start-escape) moves a start only out of the robot's radius, not off "
                    "the map's own obstacles: start from free space" + hint)
        return why + self._escape_hint(point)

    def _escape_hint(self, point: tuple[float, float]) -> str:
        """How far ``start_escape_m`` must reach for this start: '; pass start_escape_m=D (--start-escape D) ...'."""
        found = _expanding(lambda m: self._escape(point, m), self.grid)
        if found is None:
            return "; no safe cell can be reached in a straight line from it: start elsewhere"
        return (f"; the nearest safe cell reachable in a straight line is {found[1]:.3f} m away: pass "
                f"start_escape_m={_up(found[1]):g} (--start-escape {_up(found[1]):g}) to start there")

    def _tolerance_hint(self, reachable: np.ndarray, point: tuple[float, float]) -> str:
        """How far ``goal_tolerance_m`` must reach for this goal: '; pass goal_tolerance_m=D (--goal-tolerance D) ...'."""
        found = _expanding(lambda m: _nearest(reachable, self.grid, point, m), self.grid)
        if found is None:
            return "; no free cell can be reached from the start"
        return (f"; the nearest reachable free cell is {found[1]:.3f} m away: pass goal_tolerance_m={_up(found[1]):g} "
                f"(--goal-tolerance {_up(found[1]):g}) to plan to it")

    def _escape(self, point: tuple[float, float], within_m: float) -> tuple[Cell, float] | None:
        """The nearest inflated-free cell within ``within_m`` that a straight move from ``point`` reaches over free map cells."""
        rows, cols, distance = _within(~self.grid.blocked, self.grid, point, within_m)
        for r, c, d in zip(rows.tolist(), cols.tolist(), distance.tolist()):
            touched = segment_cells(self.map, point, self.grid.cell_to_world(r, c))
            if not self.map.blocked[touched[:, 0], touched[:, 1]].any():
                return (r, c), d
        return None

    def plan(
        self,
        start_xy: Sequence[float],
        goal_xy: Sequence[float],
        *,
        goal_tolerance_m: float | None = None,
        start_escape_m: float | None = None,
        simplify: bool = False,
        smooth: bool = False,
        clearance_m: float | None = None,
        trace: bool = False,
    ) -> WorldPlan:
        """Plan from ``start_xy`` to ``goal_xy`` (map-frame metres).

        Points off the map raise :class:`gridnav.OutOfBoundsError`. By default a
        start or goal in a blocked cell of the inflated grid ends with status
        ``START_BLOCKED`` / ``GOAL_BLOCKED``.

        ``start_escape_m``: when the start cell is blocked only by the inflation
        (free on the map itself), plan from the nearest inflated-free cell
        whose centre is at most this far from the start point (up to rounding:
        ``1e-9`` relative) and which a
        straight move from the start point reaches without touching a blocked
        map cell (:func:`segment_cells`); ties go to the lower row, then
        column. The result then has ``start_escaped`` True and
        ``start_moved_m``, and the waypoints begin at that cell. A start on a
        blocked map cell is never moved.

        ``goal_tolerance_m``: when the goal cell is blocked or cannot be
        reached, plan to the reachable free cell whose centre is nearest the
        goal point and at most this far from it (up to rounding, as for
        ``start_escape_m``; ties: lower row, then lower
        column); the result then has ``goal_adjusted`` True and ``goal_offset_m``.

        ``simplify=True`` replaces the cell path by the straight segments of
        :func:`gridnav.robot.shortcut_path`: each in line of sight on the
        inflated grid, at least the robot's radius from every blocked cell
        centre of the map, and no nearer the walls than the cells it replaces
        where there are inflation costs; ``length_m`` is then their length.

        ``smooth=True`` post-processes the plan (:mod:`gridnav.smoothing`):
        string pulling with line of sight on the inflated grid whose new
        segments keep the robot's radius from every blocked cell centre of the
        map (:func:`gridnav.smoothing.shortcut` with ``clearance``), then
        Chaikin corner cutting (:func:`gridnav.smoothing.smooth_path`) in
        which every new segment keeps ``clearance_m`` metres (default: the
        robot's radius) from the map's own blocked and unknown cells' squares,
        exactly measured, so at least ``clearance_m`` plus half a cell from
        their centres. Neither step lengthens the path or enters a blocked or
        unknown cell; with ``clearance_m`` at least the radius minus half a
        cell (the default is the radius), every point of the result keeps the
        radius from every blocked centre.
        ``trace=True`` records the search (``result.trace``), for figures and
        :meth:`WorldPlan.to_bag` ``(search=True)``.

        With a ``vehicle``, ``start_xy`` and ``goal_xy`` are poses ``(x, y, yaw)`` (metres, radians
        counter-clockwise from +x); a start or goal pose whose footprint collides ends with
        ``START_BLOCKED`` / ``GOAL_BLOCKED`` and ``reason`` says which part of the footprint
        touches what. ``goal_tolerance_m``, ``start_escape_m``, ``simplify``, ``smooth`` and
        ``clearance_m`` are a round robot's and are refused (the pose path is the drivable one;
        the planner's ``goal_tolerance=(metres, radians)`` lets it end near the goal pose).
        """
        if self.vehicle is not None:
            given = [name for name, value in (("goal_tolerance_m", goal_tolerance_m), ("start_escape_m", start_escape_m),
                                              ("simplify", simplify or None), ("smooth", smooth or None),
                                              ("clearance_m", clearance_m)) if value is not None]
            if given:
                raise InvalidRequestError(
                    f"{', '.join(given)} {'applies' if len(given) == 1 else 'apply'} to a round robot's plan, not to "
                    "a vehicle's poses; leave it out (WorldPlanner(..., goal_tolerance=(metres, radians)) lets a pose "
                    "path end near the goal pose)"
                )
            return self._plan_poses(start_xy, goal_xy, check_flag(trace, "trace"))
        start_pt = _point("start_xy", start_xy)
        simplify, smooth, trace = (check_flag(v, n) for v, n in ((simplify, "simplify"), (smooth, "smooth"),
                                                                  (trace, "trace")))
        clearance = check_metres("clearance_m", clearance_m, allow_none=True)
        if clearance is not None and not smooth:
            raise InvalidRequestError("clearance_m applies to smoothing: pass smooth=True with it")
        goal_pt = _point("goal_xy", goal_xy)
        tolerance = check_metres("goal_tolerance_m", goal_tolerance_m, allow_none=True, allow_inf=True)
        escape = check_metres("start_escape_m", start_escape_m, allow_none=True, allow_inf=True)
        grid = self.grid
        start = grid.world_to_cell(*start_pt, name="start")
        goal = grid.world_to_cell(*goal_pt, name="goal")
        escaped, moved, adjusted, offset = False, 0.0, False, _offset(grid, goal, goal_pt)
        reasons = []

        # 1) A start inside the inflated zone: move it out when allowed and possible.
        if grid.blocked[start] and escape is not None:
            if self.map.blocked[start]:
                reasons.append("the start cell is blocked on the map itself, not only by the robot's radius; it was not moved")
            else:
                found = self._escape(start_pt, escape)
                if found is None:
                    reasons.append(
                        f"no safe cell within start_escape_m={escape:g} m of the start can be reached in a straight "
                        "line over free map cells" + self._escape_hint(start_pt)
                    )
                else:
                    (start, moved), escaped = found, True

        # 2) A goal in the inflated zone, off the free space or out of reach: the nearest reachable free cell.
        if tolerance is not None and not grid.blocked[start]:
            reachable = self._reachable(start)
            if not reachable[goal]:
                found = _nearest(reachable, grid, goal_pt, tolerance)
                if found is None:
                    reasons.append(f"no reachable free cell within goal_tolerance_m={tolerance:g} m of the goal"
                                   + self._tolerance_hint(reachable, goal_pt))
                else:
                    (goal, offset), adjusted = found, True

        # 3) Plan on the inflated grid with the core planner.
        result = self.planner.plan(start, goal, trace=trace)
        if not reasons and result.status in (PlanStatus.START_BLOCKED, PlanStatus.GOAL_BLOCKED):
            reasons.append(self._why_blocked(result.status, start, start_pt, goal, goal_pt))
        if smooth and result.found:
            from ..smoothing import shortcut, smooth_path

            clearance = self.robot_radius_m if clearance is None else clearance
            pulled = shortcut(grid, result.path, corner_cutting=self.planner.options.corner_cutting,
                              clearance=self._segment_rule)
            points = smooth_path(self.map, pulled, clearance=clearance / grid.resolution)  # type: ignore[operator]
            waypoints = points_to_world(grid, points)
            length_m = path_length(points) * grid.resolution  # type: ignore[operator]
        else:
            path = self._shortcut(result.path) if simplify and result.found else result.path
            waypoints = path_to_world(grid, path)
            length = float(result.length) if path is result.path else path_length(path)
            length_m = length * grid.resolution if result.found else float("nan")  # type: ignore[operator]
        return WorldPlan(
            result, waypoints, length_m, grid, self.map, start_xy=start_pt, goal_xy=goal_pt,
            start_cell=start, goal_cell=goal, robot_radius_m=self.robot_radius_m,
            start_escaped=escaped, start_moved_m=moved, goal_adjusted=adjusted, goal_offset_m=offset,
            reason="; ".join(reasons) if reasons else None,
            smoothed=bool(smooth and result.found), clearance_m=clearance if smooth and result.found else None,
        )


    def _plan_poses(self, start_pose: Any, goal_pose: Any, trace: bool) -> WorldPlan:
        """A vehicle's plan: the pose search on the map, its poses and directions."""
        space = self.planner.space
        start, goal = space.read(start_pose, "start pose"), space.read(goal_pose, "goal pose")
        result = self.planner.plan(start, goal, trace=trace)
        if result.found:
            poses = np.array(result.path, dtype=np.float64)
            directions = np.array(result.extras["directions"], dtype=np.int8)
        else:
            poses, directions = np.zeros((0, 3)), np.zeros(0, dtype=np.int8)
        for array in (poses, directions):
            array.setflags(write=False)
        grid = self.grid
        return WorldPlan(
            result, poses[:, :2], float(result.length) if result.found else float("nan"), grid, self.map,
            start_xy=start[:2], goal_xy=goal[:2], start_cell=grid.world_to_cell(*start[:2], name="start"),
            goal_cell=grid.world_to_cell(*goal[:2], name="goal"), robot_radius_m=None,
            reason=None if result.found else result.extras.get("blocked"), vehicle=self.vehicle, start_pose=start,
            goal_pose=goal, poses=poses, directions=directions,
        )


def _with_clearance(plan_options: dict[str, Any], radius_cells: float) -> dict[str, Any]:
    """``plan_options`` with ``sight_clearance`` set to the robot's radius (cells) for an any-angle planner."""
    from ..options import DEFAULTS
    from ..registry import ALGORITHMS

    given = plan_options.get("sight_clearance", DEFAULTS.sight_clearance)
    if isinstance(given, (bool, np.bool_)) or not isinstance(given, numbers.Real) or given != 0:
        raise InvalidRequestError(
            f"sight_clearance is set by the robot layer from robot_radius_m (every segment keeps the radius), got "
            f"{shown(given)}; leave it out, and give a larger robot_radius_m for a wider berth"
        )
    algorithm = plan_options.get("algorithm", DEFAULTS.algorithm)
    spec = ALGORITHMS.get(algorithm) if isinstance(algorithm, str) else None
    options = {k: v for k, v in plan_options.items() if k != "sight_clearance"}
    if spec is not None and spec.reads_option("sight_clearance") and plan_options.get("nodes", DEFAULTS.nodes) == "centers":
        options["sight_clearance"] = radius_cells
    return options


def _expanding(search, grid: Grid):
    """``search(m)`` for growing distances ``m`` (from 8 cells, doubling) until it finds something or covers the map."""
    whole = float(grid.rows + grid.cols + 2) * grid.resolution  # type: ignore[operator]
    within = 8 * grid.resolution  # type: ignore[operator]
    while True:
        found = search(min(within, whole))
        if found is not None or within >= whole:
            return found
        within *= 2


def _up(distance_m: float) -> float:
    """``distance_m`` rounded up to the millimetre: a tolerance that, passed back, covers that distance."""
    value = math.ceil(distance_m * 1000 * (1 - WITHIN_SLACK)) / 1000
    return value if value * (1 + WITHIN_SLACK) >= distance_m else value + 0.001


def _xy(grid: Grid, cell: Cell) -> str:
    x, y = grid.cell_to_world(*cell)
    return f"{float(x):g}, {float(y):g}"


def _offset(grid: Grid, cell: Cell, point: tuple[float, float]) -> float:
    cx, cy = grid.cell_to_world(*cell)
    return float(math.hypot(cx - point[0], cy - point[1]))


def plan_world(
    map: Grid | str | Path,
    start_xy: Sequence[float],
    goal_xy: Sequence[float],
    *,
    robot_radius_m: float | None = None,
    vehicle: Any = None,
    goal_tolerance_m: float | None = None,
    start_escape_m: float | None = None,
    simplify: bool = False,
    smooth: bool = False,
    clearance_m: float | None = None,
    inflation_radius_m: float | None = None,
    cost_scaling_factor: float = DEFAULT_COST_SCALING,
    cost_weight: float = DEFAULT_COST_WEIGHT,
    unknown: str | None = None,
    trace: bool = False,
    **plan_options: Any,
) -> WorldPlan:
    """Plan for a round robot from ``start_xy`` to ``goal_xy`` (metres) on a map, or a vehicle's poses; one call.

    ``WorldPlanner(map, ...).plan(start_xy, goal_xy, ...)``: see
    :class:`WorldPlanner` for every parameter. Use a :class:`WorldPlanner` to
    answer many queries on one map (it inflates once). With ``vehicle=``, the
    start and goal are poses ``(x, y, yaw)`` and the plan has ``poses`` and
    ``directions``.
    """
    planner = WorldPlanner(map, robot_radius_m=robot_radius_m, vehicle=vehicle, inflation_radius_m=inflation_radius_m,
                           cost_scaling_factor=cost_scaling_factor, cost_weight=cost_weight, unknown=unknown,
                           **plan_options)
    return planner.plan(start_xy, goal_xy, goal_tolerance_m=goal_tolerance_m, start_escape_m=start_escape_m,
                        simplify=simplify, smooth=smooth, clearance_m=clearance_m, trace=trace)
