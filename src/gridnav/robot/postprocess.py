"""A planned path after the search: fewer waypoints, and cells turned into metres."""

from __future__ import annotations

import numpy as np

from ..grid import Grid

__all__ = ["simplify_path", "path_to_world", "points_to_world"]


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




def points_to_world(grid: Grid, points: np.ndarray) -> np.ndarray:
    """Continuous ``(row, col)`` points (cell centres at integers, e.g. a smoothed path) -> ``(x, y)`` metres."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    res = grid.resolution
    if res is None:
        grid.cell_to_world(0, 0)  # raises, naming the fix
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    return np.column_stack([ox + (points[:, 1] + 0.5) * res, oy + (grid.rows - points[:, 0] - 0.5) * res])
