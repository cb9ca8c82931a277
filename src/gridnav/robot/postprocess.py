"""A planned path after the search: fewer waypoints, and cells turned into metres."""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np

from ..geometry import line_cells, line_of_sight, segment_cells
from ..grid import Grid

__all__ = ["simplify_path", "shortcut_path", "path_to_world", "world_decimals", "MAX_WORLD_DECIMALS"]

# Waypoints in metres are rounded to the decimals the map's own numbers need, at most this many.
MAX_WORLD_DECIMALS = 9
# Relative amount by which a squared distance may undercut the squared radius and still count as clear
# (the tie rule of gridnav.robot.costmap: a distance equal to the radius up to rounding is clear).
_TIE = 1e-9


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


def _clear_of_obstacles(a: np.ndarray, b: np.ndarray, obstacles: np.ndarray, clearance_d2: np.ndarray,
                        radius_cells: float) -> bool:
    """Whether every point of the segment a-b (cell centres) is at least ``radius_cells`` from every obstacle centre."""
    if radius_cells <= 0 or not obstacles.any():
        return True
    touched = segment_cells(a, b, obstacles.shape)
    # Only near a cell whose centre is within radius + half a diagonal of an obstacle can the segment come closer.
    reach2 = (radius_cells + math.sqrt(0.5)) ** 2
    near = touched[clearance_d2[touched[:, 0], touched[:, 1]] <= reach2]
    if not len(near):
        return True
    k = int(math.ceil(radius_cells)) + 1
    r0, r1 = max(int(near[:, 0].min()) - k, 0), min(int(near[:, 0].max()) + k + 1, obstacles.shape[0])
    c0, c1 = max(int(near[:, 1].min()) - k, 0), min(int(near[:, 1].max()) + k + 1, obstacles.shape[1])
    rows, cols = np.nonzero(obstacles[r0:r1, c0:c1])
    if not len(rows):
        return True
    p = np.column_stack([rows + r0, cols + c0]).astype(np.float64)
    a = a.astype(np.float64)
    d = b.astype(np.float64) - a
    t = np.clip(((p - a) @ d) / float(d @ d), 0.0, 1.0)
    gap = p - (a + t[:, None] * d)
    d2 = np.einsum("ij,ij->i", gap, gap)
    return bool(d2.min() >= radius_cells * radius_cells * (1 - _TIE))


def shortcut_path(
    path: np.ndarray,
    free_space: Grid,
    obstacles: np.ndarray,
    radius_cells: float,
    *,
    corner_cutting: str = "never",
    clearance_d2: np.ndarray | None = None,
) -> np.ndarray:
    """The path as the fewest straight segments a greedy walk finds that keep the robot's clearance.

    From each waypoint the walk goes along the cell path as far as a straight
    segment to a path cell stays valid, and makes the last valid cell the next
    waypoint. A segment between two path cells is valid when

    * it has line of sight on ``free_space`` (:func:`gridnav.geometry.line_of_sight`
      with ``corner_cutting``: every cell it enters is free there);
    * every point of it is at least ``radius_cells`` (cell widths) from the centre
      of every ``obstacles`` cell (the map before inflation), ties up to rounding
      counting as clear, as :func:`gridnav.robot.inflate` counts them;
    * with a cost array on ``free_space``, no cell it passes through costs more
      than the dearest cell of the part of the path it replaces (so it keeps as
      far from walls as that part did).

    So the clearance rule that inflation gives the cell path holds on every
    segment of the result, and the result is never longer than the path. Every
    straight run of the path is itself a valid segment, so the walk reaches at
    least each turn of the path in order: the result has no more waypoints than
    the path's ends and turns (:func:`simplify_path`). The ends are kept; ``clearance_d2`` (:func:`gridnav.robot.costmap.clearance_cells_squared`
    of ``obstacles``) may be passed to save computing it.

    >>> blocked = np.zeros((5, 9), dtype=bool); blocked[2, 4] = True   # one obstacle on the straight line
    >>> from gridnav import Grid, plan
    >>> path = plan(Grid(blocked), (4, 0), (0, 8)).path
    >>> len(path), shortcut_path(path, Grid(blocked), blocked, 1.0).tolist()
    (9, [[4, 0], [0, 4], [0, 8]])
    """
    from .costmap import clearance_cells_squared

    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(path) < 3:
        return path.copy()
    if clearance_d2 is None:
        clearance_d2 = clearance_cells_squared(obstacles)
    blocked = free_space.blocked
    cost = free_space.cost

    def valid(i: int, j: int) -> bool:
        a, b = path[i], path[j]
        if not line_of_sight(blocked, a, b, corner_cutting):
            return False
        if not _clear_of_obstacles(a, b, obstacles, clearance_d2, radius_cells):
            return False
        if cost is not None:  # the cells the segment passes through (a corner point touches, it does not enter)
            entered = np.array([(int(a[0]), int(a[1]))] + [(r, c) for r, c, _ in line_cells(a, b)])
            if cost[entered[:, 0], entered[:, 1]].max() > cost[path[i:j + 1, 0], path[i:j + 1, 1]].max():
                return False
        return True

    keep = [0]
    anchor, j = 0, 2
    while j < len(path):
        if valid(anchor, j):
            j += 1
            continue
        anchor = j - 1  # the last cell a straight segment from the anchor reached
        keep.append(anchor)
        j = anchor + 2
    keep.append(len(path) - 1)
    return simplify_path(path[keep])


def world_decimals(grid: Grid) -> int:
    """Decimals that write every cell centre of ``grid`` exactly: those of the origin and of half a cell.

    A map with 0.05 m cells and origin (-10, -10) has centres such as -1.975:
    3 decimals. At most :data:`MAX_WORLD_DECIMALS`.

    >>> world_decimals(Grid(np.zeros((2, 2), dtype=bool), resolution=0.05, origin=(-10.0, -10.0)))
    3
    """
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    values = (ox, oy, (grid.resolution or 1.0) / 2)
    exponents = [Decimal(repr(float(v))).normalize().as_tuple().exponent for v in values]
    return min(MAX_WORLD_DECIMALS, max(0, *(-int(e) for e in exponents)))


def path_to_world(grid: Grid, path: np.ndarray) -> np.ndarray:
    """Cell path ``(N, 2)`` of ``(row, col)`` -> ``(N, 2)`` array of cell-centre ``(x, y)`` in metres.

    Rounded to :func:`world_decimals`, so a centre at -1.975 m is -1.975 and not
    -1.9750000000000001 (the float arithmetic of ``origin + (col + 0.5) * res``).

    >>> g = Grid(np.zeros((2, 3), dtype=bool), resolution=0.05, origin=(-10.0, -10.0))
    >>> path_to_world(g, np.array([[0, 2], [1, 0]])).tolist()
    [[-9.875, -9.925], [-9.975, -9.975]]
    """
    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if not len(path):
        return np.zeros((0, 2))
    x, y = grid.cell_to_world(path[:, 0], path[:, 1])
    return np.column_stack([x, y]).round(world_decimals(grid))
