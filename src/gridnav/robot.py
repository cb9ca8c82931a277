"""The robot's body and the robot's view of a plan: metres in, metres out.

A robot engineer has a map in metres, a round robot of some radius and a start
and goal in the map frame. This module turns that into a grid search and back:

* :func:`inflate` grows the obstacles by the robot's radius (and, optionally,
  gives the cells near them Nav2-style costs so paths keep away from walls);
* :class:`WorldPlanner` / :func:`plan_world` inflate once, convert the start and
  goal from metres, deal with a start inside the inflated zone and a goal off
  the free space the way a robot needs, plan with :class:`gridnav.Planner`, and
  return waypoints and length in metres.

The definitions (also in ``docs/robot-maps.md``):

**Inflation.** Cell ``c`` of the inflated grid is blocked when ``c`` is blocked
or some blocked cell ``b`` has its centre *closer than the radius* to the
centre of ``c``: ``dr**2 + dc**2 < (radius_m / resolution)**2 * (1 - 1e-9)``,
where ``(dr, dc)`` is the cell offset from ``c`` to ``b``. The factor
``1 - 1e-9`` makes a distance equal to the radius up to rounding (0.15 m = 3
cells of 0.05 m) count as *not* closer. Unknown cells count as blocked exactly
when the grid plans them as blocked. With ``corner_cutting="never"`` (the
default), every point of a path through free cell centres then stays at least
the radius away from every blocked cell centre, on the segments between cells
too (the nearest point of a cell square to a lattice point is a corner).

**Costs.** With ``inflation_radius_m``, a free cell whose centre is at distance
``d`` (metres, centre to nearest blocked centre) with ``d <= inflation_radius_m``
gets cost ``1 + cost_weight * exp(-cost_scaling_factor * (d - radius_m))``,
Nav2's inflation-layer curve scaled to a multiplier of the step length;
other cells cost 1 (times any cost the grid already had).

>>> import numpy as np
>>> import gridnav
>>> blocked = np.zeros((5, 7), dtype=bool); blocked[2, 3] = True
>>> grid = gridnav.Grid(blocked, resolution=0.1)
>>> inflate(grid, 0.15).blocked.astype(int)
array([[0, 0, 0, 0, 0, 0, 0],
       [0, 0, 1, 1, 1, 0, 0],
       [0, 0, 1, 1, 1, 0, 0],
       [0, 0, 1, 1, 1, 0, 0],
       [0, 0, 0, 0, 0, 0, 0]])
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidRequestError
from .grid import Cell, Grid
from .planner import Planner
from .result import PlanResult, PlanStatus

__all__ = [
    "inflate", "clearance_cells_squared", "reachable_mask", "segment_cells", "simplify_path", "path_to_world",
    "WorldPlan", "WorldPlanner", "plan_world", "TIE_TOLERANCE",
]

# Relative amount by which a squared distance must undercut the squared radius to count as "closer".
TIE_TOLERANCE = 1e-9


def _metres(name: str, value: object, *, allow_none: bool = False, allow_inf: bool = False) -> float | None:
    if value is None and allow_none:
        return None
    ok = not isinstance(value, bool) and isinstance(value, numbers.Real)
    if ok:
        v = float(value)  # type: ignore[arg-type]
        ok = v >= 0 and (math.isfinite(v) or (allow_inf and v == math.inf))
    if not ok:
        extra = " or None" if allow_none else ""
        raise InvalidRequestError(f"{name} must be a number of metres >= 0{extra}, got {value!r}")
    return float(value)  # type: ignore[arg-type]


def _resolution(grid: Grid, what: str) -> float:
    if not isinstance(grid, Grid):
        raise TypeError(f"grid must be a gridnav.Grid, got {type(grid).__name__}")
    if grid.resolution is None:
        raise InvalidRequestError(
            f"{what} is in metres but the grid has no resolution; load a map_server map (.yaml) "
            "or create the grid with Grid(..., resolution=...)"
        )
    return grid.resolution


def clearance_cells_squared(blocked: np.ndarray) -> np.ndarray:
    """Per cell, the squared distance in cells (an exact integer) from its centre to the nearest blocked centre.

    0 on blocked cells; ``-1`` everywhere when nothing is blocked (no obstacle to
    be near). Computed with scipy's exact Euclidean distance transform.

    >>> clearance_cells_squared(np.array([[1, 0, 0, 0]], dtype=bool)).tolist()
    [[0, 1, 4, 9]]
    """
    from scipy import ndimage

    blocked = np.asarray(blocked, dtype=bool)
    if not blocked.any():
        return np.full(blocked.shape, -1, dtype=np.int64)
    nearest = ndimage.distance_transform_edt(~blocked, return_distances=False, return_indices=True)
    rows, cols = np.indices(blocked.shape)
    dr = nearest[0].astype(np.int64) - rows
    dc = nearest[1].astype(np.int64) - cols
    return dr * dr + dc * dc


def inflate(
    grid: Grid,
    radius_m: float,
    *,
    inflation_radius_m: float | None = None,
    cost_scaling_factor: float = 3.0,
    cost_weight: float = 4.0,
) -> Grid:
    """The grid with every cell closer than ``radius_m`` to a blocked cell blocked too.

    "Closer" compares cell centres (see the module docstring for the exact rule
    and tie handling); the grid must have a ``resolution``. With
    ``inflation_radius_m`` the free cells within that distance of a blocked
    centre get the cost ``1 + cost_weight * exp(-cost_scaling_factor * (d -
    radius_m))`` (``d`` in metres), multiplied into any cost the grid had, so
    the planners prefer paths away from walls. Geometry, the unknown mask and
    the source are kept.

    >>> import numpy as np
    >>> g = Grid(np.array([[1, 0, 0, 0, 0]], dtype=bool), resolution=1.0)
    >>> costs = inflate(g, 1.5, inflation_radius_m=3.0, cost_scaling_factor=1.0, cost_weight=2.0).cost
    >>> np.round(costs, 3).tolist()
    [[1.0, 1.0, 2.213, 1.446, 1.0]]
    """
    res = _resolution(grid, "radius_m")
    radius = _metres("radius_m", radius_m)
    inflation = _metres("inflation_radius_m", inflation_radius_m, allow_none=True)
    for name, value in (("cost_scaling_factor", cost_scaling_factor), ("cost_weight", cost_weight)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (math.isfinite(value) and value >= 0):
            raise InvalidRequestError(f"{name} must be a finite number >= 0, got {value!r}")
    d2 = clearance_cells_squared(grid.blocked)
    has_obstacles = bool(grid.blocked.any())
    limit = (radius / res) ** 2 * (1 - TIE_TOLERANCE)  # type: ignore[operator]
    blocked = grid.blocked | ((d2 < limit) if has_obstacles else False)
    cost = grid.cost
    if inflation is not None and has_obstacles:
        distance_m = np.sqrt(d2.astype(np.float64)) * res
        near = ~blocked & (distance_m <= inflation)
        factor = np.ones(grid.shape)
        factor[near] = 1.0 + float(cost_weight) * np.exp(-float(cost_scaling_factor) * (distance_m[near] - radius))
        cost = factor if cost is None else np.asarray(cost) * factor
    return Grid(blocked, cost, grid.resolution, grid.origin, unknown=grid.unknown, source=grid.source)


def _structure(neighborhood: int, corner_cutting: str) -> np.ndarray:
    # A diagonal step allowed by "never" or "one" has a free side cell, so those
    # moves connect nothing that orthogonal steps do not: 4-connectivity.
    if neighborhood == 8 and corner_cutting == "always":
        return np.ones((3, 3), dtype=bool)
    return np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def _free_labels(grid: Grid, neighborhood: int, corner_cutting: str) -> np.ndarray:
    """Connected-component labels of the free cells under the move rules (0 on blocked cells)."""
    from scipy import ndimage

    return ndimage.label(~grid.blocked, structure=_structure(neighborhood, corner_cutting))[0]


def reachable_mask(grid: Grid, cell: Cell, *, neighborhood: int = 8, corner_cutting: str = "never") -> np.ndarray:
    """Cells a plan from ``cell`` can reach (connected free cells); all False when ``cell`` is blocked.

    >>> g = Grid(np.array([[0, 1, 0], [0, 1, 0]], dtype=bool))
    >>> reachable_mask(g, (0, 0)).astype(int).tolist()
    [[1, 0, 0], [1, 0, 0]]
    """
    r, c = grid.check_cell(cell)
    if grid.blocked[r, c]:
        return np.zeros(grid.shape, dtype=bool)
    labels = _free_labels(grid, neighborhood, corner_cutting)
    return labels == labels[r, c]


def simplify_path(path: np.ndarray) -> np.ndarray:
    """The path without its collinear interior points: the ends and every turn.

    >>> simplify_path(np.array([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]])).tolist()
    [[0, 0], [0, 2], [2, 4], [3, 4]]
    """
    path = np.asarray(path)
    if len(path) < 3:
        return path.copy()
    steps = np.diff(path, axis=0)
    turn = np.any(steps[1:] != steps[:-1], axis=1)
    keep = np.concatenate(([True], turn, [True]))
    return path[keep]


def path_to_world(grid: Grid, path: np.ndarray) -> np.ndarray:
    """Cell path ``(N, 2)`` of ``(row, col)`` -> ``(N, 2)`` array of cell-centre ``(x, y)`` in metres."""
    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if not len(path):
        return np.zeros((0, 2))
    x, y = grid.cell_to_world(path[:, 0], path[:, 1])
    return np.column_stack([x, y])


def _within(candidates: np.ndarray, grid: Grid, point: tuple[float, float], within_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate cells whose centre is at most ``within_m`` from ``point``, sorted by (distance, row, col)."""
    res = grid.resolution
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    x, y = point
    reach = within_m if math.isfinite(within_m) else float(max(grid.shape)) * res  # type: ignore[operator]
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
    ok = distance <= within_m
    rows, cols, distance = rows[ok], cols[ok], distance[ok]
    order = np.lexsort((cols, rows, distance))
    return rows[order], cols[order], distance[order]


def _nearest(candidates: np.ndarray, grid: Grid, point: tuple[float, float], within_m: float) -> tuple[Cell, float] | None:
    """The candidate cell whose centre is nearest ``point`` and at most ``within_m`` away (ties: lower row, col)."""
    rows, cols, distance = _within(candidates, grid, point, within_m)
    if not len(rows):
        return None
    return (int(rows[0]), int(cols[0])), float(distance[0])


def segment_cells(grid: Grid, a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    """Every cell whose closed square the segment from world point ``a`` to ``b`` touches, as (K, 2) ``(row, col)``.

    Exact (column strip by column strip, no sampling) and conservative: a
    segment through a corner touches all the cells that share it.

    >>> g = Grid(np.zeros((3, 3), dtype=bool), resolution=1.0)
    >>> segment_cells(g, (0.5, 0.5), (2.5, 2.5)).tolist()
    [[2, 0], [1, 0], [2, 1], [1, 1], [0, 1], [1, 2], [0, 2]]
    """
    res = grid.resolution
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    u0, v0 = (a[0] - ox) / res, (a[1] - oy) / res  # type: ignore[operator]
    u1, v1 = (b[0] - ox) / res, (b[1] - oy) / res  # type: ignore[operator]
    if u1 < u0:
        u0, v0, u1, v1 = u1, v1, u0, v0
    cells = []
    for k in range(max(math.ceil(u0) - 1, 0), min(math.floor(u1), grid.cols - 1) + 1):
        lo, hi = max(u0, k), min(u1, k + 1)
        if lo > hi:
            continue
        if u1 == u0:
            va, vb = v0, v1
        else:
            va = v0 + (v1 - v0) * (lo - u0) / (u1 - u0)
            vb = v0 + (v1 - v0) * (hi - u0) / (u1 - u0)
        vlo, vhi = min(va, vb), max(va, vb)
        for up in range(max(math.ceil(vlo) - 1, 0), min(math.floor(vhi), grid.rows - 1) + 1):
            if up + 1 >= vlo and up <= vhi:
                cells.append((grid.rows - 1 - up, k))
    return np.array(cells, dtype=np.int64).reshape(-1, 2)


@dataclass(frozen=True, eq=False)
class WorldPlan:
    """A plan in metres. Truthy only when a path was found.

    Attributes
    ----------
    result : PlanResult
        The grid plan; ``result.info`` says what happened to the start and goal
        (keys ``start_xy``, ``goal_xy``, ``start_cell``, ``goal_cell``,
        ``start_escaped``, ``start_moved_m``, ``goal_adjusted``, ``goal_offset_m``,
        ``robot_radius_m`` and, when something was refused, ``reason``).
    waypoints : ndarray, shape (N, 2)
        ``(x, y)`` in metres of the path's cell centres, start first (only the
        turns and the ends with ``simplify=True``); empty without a path.
    length_m : float
        Path length in metres (``nan`` without a path); the same with or without
        simplification, since only collinear points are dropped.
    grid : Grid
        The inflated grid the plan was made on. ``map`` is the grid before inflation.
    """

    result: PlanResult
    waypoints: np.ndarray
    length_m: float
    grid: Grid
    map: Grid

    def __bool__(self) -> bool:
        return bool(self.result)

    @property
    def status(self) -> PlanStatus:
        return self.result.status

    @property
    def info(self) -> dict[str, Any]:
        return self.result.info

    def to_dict(self) -> dict[str, Any]:
        """The CLI's ``--json`` record: the core keys, ``info``, ``waypoints`` and ``length_m``."""
        record = self.result.to_dict()
        record["waypoints"] = self.waypoints.tolist()
        record["length_m"] = None if not self.result.found else float(self.length_m)
        return record

    def __repr__(self) -> str:
        if self:
            return f"<WorldPlan FOUND length_m={self.length_m:.3f} waypoints={len(self.waypoints)}>"
        return f"<WorldPlan {self.status.value}>"


def _point(name: str, value: object) -> tuple[float, float]:
    try:
        x, y = value  # type: ignore[misc]
        if any(isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) for v in (x, y)):
            raise ValueError
    except (TypeError, ValueError):
        raise InvalidRequestError(f"{name} must be an (x, y) pair of finite metres, got {value!r}") from None
    return float(x), float(y)


class WorldPlanner:
    """Plans for a round robot on a map in metres; inflates once, answers many queries.

    Parameters
    ----------
    map : Grid or path
        A grid with a ``resolution``, or a file for :func:`gridnav.load_map`
        (a map_server ``.yaml``, an image, ...).
    robot_radius_m : float
        The robot's radius; cells closer than this to a blocked cell are
        blocked (:func:`inflate`).
    inflation_radius_m, cost_scaling_factor, cost_weight : optional
        Nav2-style cost inflation (:func:`inflate`); off when
        ``inflation_radius_m`` is None.
    unknown : {"blocked", "free"}, optional
        How unknown cells plan. For a file: passed to the loader (default
        ``"blocked"``). For a grid with an ``unknown`` mask: re-derives its
        blocked cells; ``None`` keeps the grid as it is.
    **plan_options
        Options of :class:`gridnav.Planner` (``algorithm``, ``heuristic``,
        ``neighborhood``, ``corner_cutting``, ``backend``, limits). Only
        ``corner_cutting="never"`` (the default) keeps the robot's radius clear
        on the diagonal segments.

    >>> import numpy as np
    >>> blocked = np.zeros((10, 20), dtype=bool); blocked[3:, 10] = True
    >>> robot = WorldPlanner(Grid(blocked, resolution=0.1), robot_radius_m=0.15)
    >>> route = robot.plan((0.25, 0.25), (1.75, 0.25), simplify=True)
    >>> bool(route), round(route.length_m, 3), route.waypoints.round(2).tolist()
    (True, 2.056, [[0.25, 0.25], [0.85, 0.85], [1.25, 0.85], [1.75, 0.35], [1.75, 0.25]])
    """

    def __init__(
        self,
        map: Grid | str | Path,
        *,
        robot_radius_m: float,
        inflation_radius_m: float | None = None,
        cost_scaling_factor: float = 3.0,
        cost_weight: float = 4.0,
        unknown: str | None = None,
        **plan_options: Any,
    ):
        if isinstance(map, Grid):
            grid = map
            if unknown is not None and grid.unknown is not None:
                from .io.image import blocked_with_unknown

                occupied = grid.blocked & ~grid.unknown
                grid = grid.with_blocked(blocked_with_unknown(occupied, grid.unknown, unknown, grid.source or "<grid>"))
        else:
            from .io import load_map

            grid = load_map(map, unknown="blocked" if unknown is None else unknown)
        self.map = grid
        self.robot_radius_m = _metres("robot_radius_m", robot_radius_m)
        self.grid = inflate(grid, robot_radius_m, inflation_radius_m=inflation_radius_m,
                            cost_scaling_factor=cost_scaling_factor, cost_weight=cost_weight)
        self.planner = Planner(self.grid, **plan_options)
        self._labels: np.ndarray | None = None

    def _reachable(self, cell: Cell) -> np.ndarray:
        """The free cells of the inflated grid a plan from ``cell`` can reach (labels computed once)."""
        if self._labels is None:
            o = self.planner.options
            self._labels = _free_labels(self.grid, o.neighborhood, o.corner_cutting)
        if self.grid.blocked[cell]:
            return np.zeros(self.grid.shape, dtype=bool)
        return self._labels == self._labels[cell]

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
    ) -> WorldPlan:
        """Plan from ``start_xy`` to ``goal_xy`` (map-frame metres).

        Points off the map raise :class:`gridnav.OutOfBoundsError`. By default a
        start or goal in a blocked cell of the inflated grid ends with status
        ``START_BLOCKED`` / ``GOAL_BLOCKED``.

        ``start_escape_m``: when the start cell is blocked only by the inflation
        (free on the map itself), plan from the nearest inflated-free cell
        whose centre is at most this far from the start point and which a
        straight move from the start point reaches without touching a blocked
        map cell (:func:`segment_cells`); ties go to the lower row, then
        column. ``info`` then has ``start_escaped: True`` and
        ``start_moved_m``, and the waypoints begin at that cell. A start on a
        blocked map cell is never moved.

        ``goal_tolerance_m``: when the goal cell is blocked or cannot be
        reached, plan to the reachable free cell whose centre is nearest the
        goal point and at most this far from it (ties: lower row, then lower
        column); ``info`` then has ``goal_adjusted: True`` and ``goal_offset_m``.

        ``simplify=True`` keeps only the turns and the ends as waypoints.
        """
        start_pt = _point("start_xy", start_xy)
        goal_pt = _point("goal_xy", goal_xy)
        tolerance = _metres("goal_tolerance_m", goal_tolerance_m, allow_none=True, allow_inf=True)
        escape = _metres("start_escape_m", start_escape_m, allow_none=True, allow_inf=True)
        grid = self.grid
        start = grid.world_to_cell(*start_pt, name="start")
        goal = grid.world_to_cell(*goal_pt, name="goal")
        info: dict[str, Any] = {
            "start_xy": list(start_pt), "goal_xy": list(goal_pt),
            "robot_radius_m": self.robot_radius_m,
            "start_escaped": False, "start_moved_m": 0.0,
            "goal_adjusted": False, "goal_offset_m": _offset(grid, goal, goal_pt),
        }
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
                        "line over free map cells"
                    )
                else:
                    start, moved = found
                    info.update(start_escaped=True, start_moved_m=moved)

        # 2) A goal in the inflated zone, off the free space or out of reach: the nearest reachable free cell.
        if tolerance is not None and not grid.blocked[start]:
            reachable = self._reachable(start)
            if not reachable[goal]:
                found = _nearest(reachable, grid, goal_pt, tolerance)
                if found is None:
                    reasons.append(f"no reachable free cell within goal_tolerance_m={tolerance:g} m of the goal")
                else:
                    goal, offset = found
                    info.update(goal_adjusted=True, goal_offset_m=offset)

        # 3) Plan on the inflated grid with the core planner.
        result = self.planner.plan(start, goal)
        info["start_cell"] = list(start)
        info["goal_cell"] = list(goal)
        if reasons:
            info["reason"] = "; ".join(reasons)
        result = dataclasses.replace(result, info={**result.info, **info})
        path = simplify_path(result.path) if simplify else result.path
        waypoints = path_to_world(grid, path)
        length_m = float(result.length) * grid.resolution if result.found else float("nan")  # type: ignore[operator]
        return WorldPlan(result, waypoints, length_m, grid, self.map)


def _offset(grid: Grid, cell: Cell, point: tuple[float, float]) -> float:
    cx, cy = grid.cell_to_world(*cell)
    return float(math.hypot(cx - point[0], cy - point[1]))


def plan_world(
    map: Grid | str | Path,
    start_xy: Sequence[float],
    goal_xy: Sequence[float],
    *,
    robot_radius_m: float,
    goal_tolerance_m: float | None = None,
    start_escape_m: float | None = None,
    simplify: bool = False,
    inflation_radius_m: float | None = None,
    cost_scaling_factor: float = 3.0,
    cost_weight: float = 4.0,
    unknown: str | None = None,
    **plan_options: Any,
) -> WorldPlan:
    """Plan for a round robot from ``start_xy`` to ``goal_xy`` (metres) on a map; one call.

    ``WorldPlanner(map, ...).plan(start_xy, goal_xy, ...)``: see
    :class:`WorldPlanner` for every parameter. Use a :class:`WorldPlanner` to
    answer many queries on one map (it inflates once).
    """
    planner = WorldPlanner(map, robot_radius_m=robot_radius_m, inflation_radius_m=inflation_radius_m,
                           cost_scaling_factor=cost_scaling_factor, cost_weight=cost_weight, unknown=unknown,
                           **plan_options)
    return planner.plan(start_xy, goal_xy, goal_tolerance_m=goal_tolerance_m, start_escape_m=start_escape_m,
                        simplify=simplify)
