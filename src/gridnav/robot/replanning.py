"""A robot that replans while its map changes: metres in, metres out, D* Lite underneath.

:class:`WorldReplanner` keeps the robot's map (what it knows of the world, in
cells of the map's resolution), the same map inflated by the robot's radius
(:func:`gridnav.robot.inflate`), and a :class:`gridnav.ReplanningPlanner` on
the inflated map. Sensor readings (:meth:`~WorldReplanner.sense`: obstacle
points in metres, optionally with the sensor's position to clear the cells
each ray crossed) or a new occupancy grid (:meth:`~WorldReplanner.update_map`)
change the map; the inflation is recomputed only around the changed cells
(a window of twice the inflation reach), and only the inflated cells that
changed go to the planner, so a reading costs what it touches, not the map.

:meth:`~WorldReplanner.plan` is called with the robot's position as it drives
and follows a :class:`ReplanPolicy`, as Nav2's maintainers describe replanning
for robots: plan again only when the current path became invalid (blocked, or
the robot left it) or its remaining cost rose by more than a threshold (and,
with ``on_change``, when the map changed at all, to find shortcuts: cheap with
D* Lite), and take a new path only when it is cheaper by a margin, so the robot
does not swap between near-equal paths.

>>> import numpy as np
>>> from gridnav import Grid
>>> robot = WorldReplanner(Grid(np.zeros((10, 20), dtype=bool), resolution=0.1), goal_xy=(1.85, 0.55),
...                        robot_radius_m=0.1)
>>> step = robot.plan((0.15, 0.55))
>>> step.reason, step.switched, round(step.length_m, 3)
('first plan', True, 1.7)
>>> robot.sense([(0.95, 0.55), (0.95, 0.45), (0.95, 0.65)])   # a box on the path: 3 map cells
3
>>> step = robot.plan((0.25, 0.55))
>>> step.reason, step.switched, round(step.length_m, 3)
('path blocked', True, 1.766)
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_flag, real_array, real_value
from ..errors import InvalidGridError, InvalidRequestError, InvalidTypeError, shown
from ..geometry import line_cells, path_length
from ..grid import MAX_ORIGIN_CELLS, Cell, Grid
from ..options import check_option_names
from ..replanning import ReplanningPlanner, _last_wins
from ..result import PlanResult, PlanStatus
from .costmap import DEFAULT_COST_SCALING, DEFAULT_COST_WEIGHT, check_metres, inflate
from .postprocess import path_to_world
from .world import _point

__all__ = ["ReplanPolicy", "ReplanStep", "WorldReplanner"]

# Tiles of changed cells whose inflation is recomputed together (cells per side).
TILE = 64
# Relative slack when comparing a path's cost now with its cost when it was planned.
_SAME = 1e-9


@dataclass(frozen=True)
class ReplanPolicy:
    """When a robot plans again, and when it takes the new path.

    Attributes
    ----------
    cost_rise : float
        Plan again when the remaining cost of the current path rose by more
        than this fraction of what it was planned at (0.1 = 10 %).
    margin : float
        Take a new path only when its cost is below ``(1 - margin)`` times the
        current path's remaining cost (0.05 = 5 % cheaper); a path that became
        invalid is always replaced. In ``[0, 1)``.
    on_change : bool
        Also plan again after any map change, looking for a cheaper path (a
        door that opened). With D* Lite this costs little; off, the robot only
        reacts to its own path getting blocked or dearer.

    >>> ReplanPolicy().accepts(new_cost=9.4, current_cost=10.0), ReplanPolicy().accepts(9.6, 10.0)
    (True, False)
    """

    cost_rise: float = 0.1
    margin: float = 0.05
    on_change: bool = True

    def __post_init__(self) -> None:
        for name in ("cost_rise", "margin"):
            value = real_value(getattr(self, name))
            if value is None or not (math.isfinite(value) and value >= 0):
                raise InvalidRequestError(
                    f"ReplanPolicy {name} must be a finite fraction >= 0, got {shown(getattr(self, name))}"
                )
            object.__setattr__(self, name, value)
        object.__setattr__(self, "on_change", check_flag(self.on_change, "ReplanPolicy on_change"))
        if self.margin >= 1:
            raise InvalidRequestError(f"ReplanPolicy margin must be below 1 (a fraction of the cost), got {self.margin!r}")

    def reason(self, current_cost: float, planned_cost: float, map_changed: bool) -> str | None:
        """Why to plan again for a path whose remaining cost is ``current_cost`` now and was ``planned_cost``."""
        if current_cost == math.inf:
            return "path blocked"
        if current_cost > planned_cost * (1 + self.cost_rise) * (1 + _SAME):
            return "cost rose"
        if map_changed and self.on_change:
            return "map changed"
        return None

    def accepts(self, new_cost: float, current_cost: float) -> bool:
        """Whether a new path of ``new_cost`` replaces a valid current path of ``current_cost``."""
        return new_cost < current_cost * (1 - self.margin)


@dataclass(frozen=True, eq=False)
class ReplanStep:
    """What the robot follows after :meth:`WorldReplanner.plan`. Truthy when it has a path.

    Attributes
    ----------
    status : PlanStatus
        ``FOUND`` when there is a path to follow; else why not (the new plan's status).
    cell : (row, col)
        The robot's cell.
    path : ndarray, shape (N, 2)
        The cells still to drive, from the robot's cell to the goal (empty without a path).
    waypoints : ndarray, shape (N, 2)
        The same as ``(x, y)`` metres.
    cost, length_m : float
        The path's remaining cost on the current map, and its length in metres.
    replanned : bool
        Whether a plan was computed in this step (``reason`` says why).
    switched : bool
        Whether the robot took a new path in this step.
    reason : str or None
        ``"first plan"``, ``"path blocked"``, ``"off the path"``, ``"cost rose"``,
        ``"map changed"``, ``"no path yet"``; None when the robot kept its path
        without planning.
    result : PlanResult or None
        The plan computed in this step (``expanded``, ``time_s``, ...).
    time_s : float
        Wall time of the step: the checks and the plan.
    """

    status: PlanStatus
    cell: Cell
    path: np.ndarray
    waypoints: np.ndarray
    cost: float
    length_m: float
    replanned: bool
    switched: bool
    reason: str | None
    result: PlanResult | None
    time_s: float

    def __bool__(self) -> bool:
        return self.status is PlanStatus.FOUND

    def __repr__(self) -> str:
        what = f"{self.status.value} cost={self.cost:.4f}" if self else self.status.value
        return f"<ReplanStep {what} replanned={self.replanned} switched={self.switched} reason={self.reason!r}>"


class WorldReplanner:
    """Plans for a round robot on a map that changes as it drives (metres; see the module docstring).

    Parameters
    ----------
    map : Grid or path
        The map the robot starts with: a grid with a ``resolution``, or a file
        for :func:`gridnav.load_map`. Copied; never modified.
    goal_xy : (x, y)
        The goal in metres (:meth:`set_goal` changes it).
    robot_radius_m, inflation_radius_m, cost_scaling_factor, cost_weight, unknown
        As for :class:`gridnav.WorldPlanner`.
    policy : ReplanPolicy, optional
        When to plan again and when to switch paths (default ``ReplanPolicy()``).
    **plan_options
        Options of :class:`gridnav.ReplanningPlanner` (``heuristic``,
        ``neighborhood``, ``corner_cutting``, ``backend``, limits).
    """

    def __init__(
        self,
        map: Grid | str | Path,
        goal_xy: Sequence[float],
        *,
        robot_radius_m: float,
        inflation_radius_m: float | None = None,
        cost_scaling_factor: float = DEFAULT_COST_SCALING,
        cost_weight: float = DEFAULT_COST_WEIGHT,
        unknown: str | None = None,
        policy: ReplanPolicy | None = None,
        **plan_options: Any,
    ):
        check_option_names(plan_options, "WorldReplanner")
        grid = _load(map, unknown)
        if grid.resolution is None:
            raise InvalidRequestError(
                "WorldReplanner works in metres but the map has no resolution; load a map_server map (.yaml) "
                "or create the grid with Grid(..., resolution=...)"
            )
        if policy is not None and not isinstance(policy, ReplanPolicy):
            raise InvalidTypeError(f"policy must be a gridnav.robot.ReplanPolicy, got {type(policy).__name__}")
        self.policy = policy or ReplanPolicy()
        self.robot_radius_m = check_metres("robot_radius_m", robot_radius_m)
        self._inflation = dict(inflation_radius_m=inflation_radius_m, cost_scaling_factor=cost_scaling_factor,
                               cost_weight=cost_weight)
        inflated = inflate(grid, self.robot_radius_m, **self._inflation)
        reach_m = max(self.robot_radius_m, inflation_radius_m or 0.0)
        self._reach = int(math.ceil(reach_m / grid.resolution)) + 1  # cells an obstacle's influence spans
        self._template = grid
        self._occupied = np.array(grid.blocked, dtype=bool)
        self._map: Grid | None = grid
        self.goal_xy = _point("goal_xy", goal_xy)
        goal = inflated.world_to_cell(*self.goal_xy, name="goal")
        self.planner = ReplanningPlanner(inflated, goal, **plan_options)
        self._forget_path()
        self._planned = False
        self._changed = False

    # ------------------------------------------------------------------ the map
    @property
    def map(self) -> Grid:
        """The robot's map now, before inflation (a new :class:`gridnav.Grid` after a change)."""
        if self._map is None:
            t = self._template
            self._map = Grid(self._occupied, t.cost, t.resolution, t.origin, unknown=t.unknown, source=t.source)
        return self._map

    @property
    def grid(self) -> Grid:
        """The inflated map the planner plans on now (:attr:`gridnav.ReplanningPlanner.grid`)."""
        return self.planner.grid

    @property
    def goal_cell(self) -> Cell:
        return self.planner.goal

    def set_goal(self, goal_xy: Sequence[float]) -> None:
        """Drive to ``goal_xy`` from now on (the next :meth:`plan` plans afresh)."""
        point = _point("goal_xy", goal_xy)
        self.planner.set_goal(self._template.world_to_cell(*point, name="goal"))
        self.goal_xy = point
        self._forget_path()
        self._planned = False

    def sense(self, obstacles_xy: Any = (), *, origin_xy: Sequence[float] | None = None,
              range_m: float | None = None) -> int:
        """Mark sensed obstacle points (metres) as blocked; return how many map cells changed.

        With ``origin_xy`` (the sensor's position) every cell a ray from the
        sensor's cell to a point's cell crosses before reaching it becomes free
        (ray-trace clearing, as Nav2's obstacle layer does), and with
        ``range_m`` a point farther than that is a "nothing seen up to here"
        reading: its ray clears up to ``range_m`` (that cell included) and
        marks nothing. Points off
        the map are left out (their rays still clear the cells on the map).
        Marks win over clearing: a cell that one ray clears and another marks
        ends blocked.
        """
        grid = self._template
        points = _sensed_points(grid, obstacles_xy)
        limit = check_metres("range_m", range_m, allow_none=True)
        marks: list[Cell] = []
        clears: list[Cell] = []
        if origin_xy is not None:
            origin = _point("origin_xy", origin_xy)
            o_cell = grid.world_to_cell(*origin, name="origin")
            clears.append(o_cell)
            for x, y in points.tolist():
                d = math.hypot(x - origin[0], y - origin[1])
                hit = limit is None or d <= limit
                if not hit:  # clear up to the range, mark nothing
                    x, y = origin[0] + (x - origin[0]) * limit / d, origin[1] + (y - origin[1]) * limit / d
                end = _fractional_cell(grid, x, y)
                for r, c, _ in line_cells(o_cell, end):
                    if ((r, c) == end and hit) or not (0 <= r < grid.rows and 0 <= c < grid.cols):
                        break
                    clears.append((r, c))
                if hit and 0 <= end[0] < grid.rows and 0 <= end[1] < grid.cols:
                    marks.append(end)
        else:
            for x, y in points.tolist():
                end = _fractional_cell(grid, x, y)
                if 0 <= end[0] < grid.rows and 0 <= end[1] < grid.cols:
                    marks.append(end)
        cells = np.array(clears + marks, dtype=np.int64).reshape(-1, 2)
        values = np.array([False] * len(clears) + [True] * len(marks), dtype=bool)
        return self._apply(cells, values)

    def set_cells(self, cells: Any, blocked: Any) -> int:
        """Set map cells ``(N, 2)`` of ``(row, col)`` to ``blocked`` (a bool or ``(N,)`` bools); return how many changed."""
        cells_arr = self.planner._cells(cells)
        values = self.planner._values(blocked, len(cells_arr), "blocked", bool)
        return self._apply(cells_arr, values)

    def update_map(self, occupancy: Grid | np.ndarray) -> int:
        """Take a new occupancy map (a :class:`gridnav.Grid` or bool array of the same shape); return how many cells changed."""
        blocked = occupancy.blocked if isinstance(occupancy, Grid) else np.asarray(occupancy)
        if blocked.shape != self._occupied.shape or blocked.dtype != np.bool_:
            raise InvalidGridError(
                f"the new map must be a bool array (or Grid) of the map's shape {self._occupied.shape}, "
                f"got shape {blocked.shape} of dtype {blocked.dtype}"
            )
        cells = np.argwhere(blocked != self._occupied)
        return self._apply(cells, blocked[cells[:, 0], cells[:, 1]])

    def _apply(self, cells: np.ndarray, values: np.ndarray) -> int:
        """Set map cells (the last value of a cell listed twice wins), then re-inflate around the changes."""
        if not len(cells):
            return 0
        cells, values = _last_wins(cells, values, self._occupied.shape[1])
        changed = cells[self._occupied[cells[:, 0], cells[:, 1]] != values]
        if not len(changed):
            return 0
        self._occupied[changed[:, 0], changed[:, 1]] = ~self._occupied[changed[:, 0], changed[:, 1]]
        self._map = None
        self._reinflate(changed)
        self._changed = True
        return int(len(changed))

    def _reinflate(self, changed: np.ndarray) -> None:
        """Recompute the inflation around the changed map cells, tile by tile; hand the differences to the planner."""
        if self.robot_radius_m == 0 and self._inflation["inflation_radius_m"] is None:
            # Nothing to inflate: the planner's map is the robot's map.
            self.planner.update(changed, self._occupied[changed[:, 0], changed[:, 1]])
            return
        rows, cols = self._occupied.shape
        reach = self._reach
        base = self._template
        tiles = changed // TILE
        order = np.lexsort((tiles[:, 1], tiles[:, 0]))
        changed, tiles = changed[order], tiles[order]
        starts = np.flatnonzero(np.r_[True, (np.diff(tiles, axis=0) != 0).any(axis=1)])
        ends = np.r_[starts[1:], len(changed)]
        for a, b in zip(starts, ends):
            group = changed[a:b]
            lo, hi = group.min(axis=0), group.max(axis=0) + 1
            i0, i1 = np.maximum(lo - reach, 0), np.minimum(hi + reach, (rows, cols))          # cells that may change
            w0, w1 = np.maximum(i0 - reach, 0), np.minimum(i1 + reach, (rows, cols))          # obstacles that matter
            window = (slice(w0[0], w1[0]), slice(w0[1], w1[1]))
            cost = None if base.cost is None else base.cost[window]
            local = inflate(Grid(self._occupied[window], cost, base.resolution), self.robot_radius_m, **self._inflation)
            inner = (slice(i0[0] - w0[0], i1[0] - w0[0]), slice(i0[1] - w0[1], i1[1] - w0[1]))
            new_blocked = local.blocked[inner]
            new_cost = None if local.cost is None else local.cost[inner]
            here = (slice(i0[0], i1[0]), slice(i0[1], i1[1]))
            now_cost = self.planner.cost
            now_cost = None if now_cost is None else now_cost[here]
            if new_cost is not None or now_cost is not None:
                new_c = np.ones(new_blocked.shape) if new_cost is None else new_cost
                now_c = np.ones(new_blocked.shape) if now_cost is None else now_cost
                differ = np.argwhere(new_c != now_c)
                if len(differ):
                    self.planner.update_costs(differ + i0, new_c[differ[:, 0], differ[:, 1]])
            differ = np.argwhere(new_blocked != self.planner.blocked[here])
            if len(differ):
                self.planner.update(differ + i0, new_blocked[differ[:, 0], differ[:, 1]])

    # ----------------------------------------------------------------- driving
    def _forget_path(self) -> None:
        self._path: np.ndarray | None = None
        self._prefix = np.zeros(1)
        self._at = 0

    def _adopt(self, path: np.ndarray) -> None:
        self._path = path
        self._at = 0
        self._prefix = self._prefix_costs(path)

    def _prefix_costs(self, path: np.ndarray) -> np.ndarray:
        """Cost of the path up to each of its cells, on the current map."""
        if len(path) < 2:
            return np.zeros(len(path))
        steps = np.where(np.abs(np.diff(path, axis=0)).sum(axis=1) == 2, math.sqrt(2.0), 1.0)
        cost = self.planner.cost
        entry = 1.0 if cost is None else cost[path[1:, 0], path[1:, 1]]
        return np.concatenate([[0.0], np.cumsum(steps * entry)])

    def plan(self, position_xy: Sequence[float]) -> ReplanStep:
        """The path to follow from ``position_xy`` (metres), planning again when the policy says so."""
        began = time.perf_counter()
        point = _point("position_xy", position_xy)
        cell = self._template.world_to_cell(*point, name="position")
        reason: str | None = None
        current = math.inf
        if self._path is None:
            reason = "no path yet" if self._planned else "first plan"
        else:
            hits = np.flatnonzero((self._path[self._at:] == cell).all(axis=1))
            if not len(hits):
                reason = "off the path"
            else:
                self._at += int(hits[0])
                remaining = self._path[self._at:]
                current = self.planner.path_cost(remaining)
                planned = float(self._prefix[-1] - self._prefix[self._at])
                reason = self.policy.reason(current, planned, self._changed)
        self._changed = False
        result = None
        switched = False
        if reason is not None:
            result = self.planner.plan(cell)
            self._planned = True
            if result and (current == math.inf or self.policy.accepts(result.cost, current)):
                self._adopt(result.path)
                switched = True
            elif current == math.inf:
                self._forget_path()
            elif self._path is not None:
                # Kept: what it costs now is what later changes are measured against.
                self._prefix = np.concatenate([np.zeros(self._at), self._prefix_costs(self._path[self._at:])])
        if self._path is not None:
            path = self._path[self._at:]
            status = PlanStatus.FOUND
            if switched:
                cost = float(result.cost)  # type: ignore[union-attr]
            elif current != math.inf:
                cost = current
            else:
                cost = self.planner.path_cost(path)
        else:
            path = np.zeros((0, 2), dtype=np.int64)
            status = result.status if result is not None else PlanStatus.NO_PATH
            cost = math.nan
        res = self._template.resolution
        length_m = path_length(path) * res if len(path) else math.nan  # type: ignore[operator]
        return ReplanStep(status, cell, path, path_to_world(self._template, path), cost, length_m,
                          reason is not None, switched, reason, result, time.perf_counter() - began)

    def __repr__(self) -> str:
        return (f"WorldReplanner({self._template!r}, goal_xy={self.goal_xy}, robot_radius_m={self.robot_radius_m}, "
                f"policy={self.policy})")


def _load(map: Grid | str | Path, unknown: str | None) -> Grid:
    if isinstance(map, Grid):
        if unknown is not None and map.unknown is not None:
            from ..io.image import blocked_with_unknown

            occupied = map.blocked & ~map.unknown
            return map.with_blocked(blocked_with_unknown(occupied, map.unknown, unknown, map.source or "<grid>"))
        return map
    from ..io import load_map

    return load_map(map) if unknown is None else load_map(map, unknown=unknown)


def _sensed_points(grid: Grid, value: object) -> np.ndarray:
    """Sensed points as a float ``(N, 2)`` array of finite metres within 2**32 cells of the map, or a clear error."""
    points = real_array(value, "obstacles_xy", what="an (N, 2) array of (x, y) metres")
    if points.shape == (2,):
        points = points.reshape(1, 2)
    if points.size == 0:
        return points.reshape(0, 2)
    if points.ndim != 2 or points.shape[1] != 2:
        raise InvalidRequestError(f"obstacles_xy must be an (N, 2) array of (x, y) metres, got shape {points.shape}")
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    reach = MAX_ORIGIN_CELLS * grid.resolution  # type: ignore[operator]
    with np.errstate(invalid="ignore"):
        bad = ~((np.abs(points[:, 0] - ox) <= reach) & (np.abs(points[:, 1] - oy) <= reach))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        x, y = points[i]
        raise InvalidRequestError(
            f"obstacles_xy[{i}] ({x:g}, {y:g}) must be finite metres within 2**32 cells ({reach:g} m) of the map; "
            "a sensor reading that far is not a point of this map"
        )
    return points


def _fractional_cell(grid: Grid, x: float, y: float) -> Cell:
    """The cell holding world point ``(x, y)``, also off the map (the rule of :meth:`gridnav.Grid.world_to_cell`)."""
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    col = int(math.floor((x - ox) / grid.resolution))  # type: ignore[operator]
    up = int(math.floor((y - oy) / grid.resolution))  # type: ignore[operator]
    return grid.rows - 1 - up, col
