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

__all__ = ["plot_plan", "save_figure", "COLORS"]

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
