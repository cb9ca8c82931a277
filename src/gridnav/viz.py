"""Figures in the paper's visual language (matplotlib, imported on first use).

Obstacles are black, searched cells light green (expanded cells a darker
green), the path red dots joined by a line, the start a red star and the goal a
green star.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .grid import Grid
from .result import PlanResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_plan", "plot_world_plan", "save_figure", "COLORS"]

COLORS = {
    "free": "#ffffff",
    "blocked": "#000000",
    "visited": "#c8f0c0",
    "expanded": "#8fd18a",
    "unknown": "#9e9e9e",
    "path": "#e00000",
    "start": "#e00000",
    "goal": "#00a000",
    "grid_line": "#b0b0b0",
    "map_unknown": "#cdcdcd",  # map_saver's grey 205
    "inflated": "#f0a030",
}


def _pyplot():
    # matplotlib picks a non-interactive backend by itself where there is no display.
    import matplotlib.pyplot as plt

    return plt


def _cell_image(grid: Grid, result: PlanResult | None, show_search: bool) -> np.ndarray:
    from matplotlib.colors import to_rgb

    image = np.ones(grid.shape + (3,))
    if grid.unknown is not None:
        image[grid.unknown] = to_rgb(COLORS["unknown"])
    if result is not None and show_search and result.trace is not None:
        seen = ~np.isnan(result.trace.g)
        image[seen] = to_rgb(COLORS["visited"])
        if len(result.trace.order):
            image[result.trace.order[:, 0], result.trace.order[:, 1]] = to_rgb(COLORS["expanded"])
    known_blocked = grid.blocked if grid.unknown is None else grid.blocked & ~grid.unknown
    image[known_blocked] = to_rgb(COLORS["blocked"])
    return image


def plot_plan(
    grid: Grid,
    result: PlanResult | None = None,
    ax: "Axes | None" = None,
    *,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    show_search: bool = True,
    grid_lines: bool | None = None,
    title: str | None = None,
) -> "Axes":
    """Draw the map, the searched cells (when the result has a trace) and the path.

    ``start`` and ``goal`` default to the ends of the path. Grid lines are drawn
    on maps up to 64 cells across unless ``grid_lines`` says otherwise.
    Returns the Axes.
    """
    plt = _pyplot()
    if ax is None:
        size = 6 if max(grid.shape) > 20 else 4.5
        _, ax = plt.subplots(figsize=(size * grid.cols / max(grid.shape) + 0.5, size * grid.rows / max(grid.shape) + 0.5))
    ax.imshow(_cell_image(grid, result, show_search), interpolation="nearest", origin="upper")
    if grid_lines is None:
        grid_lines = max(grid.shape) <= 64
    if grid_lines:
        ax.set_xticks(np.arange(-0.5, grid.cols, 1), minor=True)
        ax.set_yticks(np.arange(-0.5, grid.rows, 1), minor=True)
        ax.grid(which="minor", color=COLORS["grid_line"], linewidth=0.5)
        ax.tick_params(which="minor", length=0)
    path = result.path if result is not None else np.zeros((0, 2))
    if len(path):
        marker = "o" if len(path) <= 200 else None
        ax.plot(path[:, 1], path[:, 0], color=COLORS["path"], marker=marker, markersize=4, linewidth=1.5)
        start = start if start is not None else tuple(path[0])
        goal = goal if goal is not None else tuple(path[-1])
    star = max(6.0, min(16.0, 160.0 / max(grid.shape) ** 0.5))
    if start is not None:
        ax.plot(start[1], start[0], marker="*", color=COLORS["start"], markersize=star, markeredgecolor="black", linestyle="none")
    if goal is not None:
        ax.plot(goal[1], goal[0], marker="*", color=COLORS["goal"], markersize=star, markeredgecolor="black", linestyle="none")
    ax.set_xlim(-0.5, grid.cols - 0.5)
    ax.set_ylim(grid.rows - 0.5, -0.5)
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)
    return ax


def plot_world_plan(
    route: Any,
    ax: "Axes | None" = None,
    *,
    title: str | None = None,
    inflated_alpha: float = 0.45,
    crop_to_known: bool = False,
) -> "Axes":
    """Draw a :class:`gridnav.WorldPlan` in metres: the map as its image looks, the robot's zone, the path.

    Free cells are white, occupied black and unknown grey, as map_saver writes
    them; the cells blocked only by the robot's radius are shaded orange
    (``inflated_alpha`` is the shade's opacity); the path is a red line from the
    start (red star) to the goal (green star). Axes are map-frame x, y in metres.
    ``crop_to_known=True`` shows only the part of the map that is not unknown
    (a SLAM map is often mostly unknown), with a margin of 10 cells.
    """
    from matplotlib.colors import to_rgb

    plt = _pyplot()
    grid, base = route.grid, route.map
    res = grid.resolution
    ox, oy = grid.origin if grid.origin is not None else (0.0, 0.0)
    if ax is None:
        longest = max(grid.shape)
        _, ax = plt.subplots(figsize=(7 * grid.cols / longest + 0.8, 7 * grid.rows / longest + 0.6))
    image = np.ones(grid.shape + (3,))
    unknown = base.unknown if base.unknown is not None else np.zeros(grid.shape, dtype=bool)
    image[unknown] = to_rgb(COLORS["map_unknown"])
    image[base.blocked & ~unknown] = to_rgb(COLORS["blocked"])
    zone = grid.blocked & ~base.blocked
    image[zone] = (1 - inflated_alpha) * image[zone] + inflated_alpha * np.array(to_rgb(COLORS["inflated"]))
    extent = (ox, ox + grid.cols * res, oy, oy + grid.rows * res)
    ax.imshow(image, interpolation="nearest", origin="upper", extent=extent)
    points = route.waypoints
    if len(points):
        ax.plot(points[:, 0], points[:, 1], color=COLORS["path"], linewidth=1.8)
    star = 14
    start, goal = route.info.get("start_xy"), route.info.get("goal_xy")
    if start is not None:
        ax.plot(*start, marker="*", color=COLORS["start"], markersize=star, markeredgecolor="black", linestyle="none")
    if goal is not None:
        ax.plot(*goal, marker="*", color=COLORS["goal"], markersize=star, markeredgecolor="black", linestyle="none")
    xlim, ylim = (extent[0], extent[1]), (extent[2], extent[3])
    if crop_to_known and (~unknown).any():
        rows, cols = np.nonzero(~unknown)
        margin = 10
        c0, c1 = max(cols.min() - margin, 0), min(cols.max() + 1 + margin, grid.cols)
        r0, r1 = max(rows.min() - margin, 0), min(rows.max() + 1 + margin, grid.rows)
        xlim = (ox + c0 * res, ox + c1 * res)
        ylim = (oy + (grid.rows - r1) * res, oy + (grid.rows - r0) * res)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)
    return ax


def save_figure(ax: "Axes", path: Any, dpi: int = 120) -> None:
    """Save the Axes' figure as PNG atomically and close it."""
    import io

    from .io.atomic import atomic_write_bytes

    plt = _pyplot()
    fig = ax.figure
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    atomic_write_bytes(path, buffer.getvalue())
