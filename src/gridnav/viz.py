"""Figures in the paper's visual language (matplotlib, imported on first use).

Obstacles are black, searched cells light green (expanded cells a darker
green), the path red dots joined by a line, the start a red star and the goal a
green star.

>>> import matplotlib; matplotlib.use("Agg")
>>> import numpy as np, gridnav
>>> grid = gridnav.Grid(np.zeros((4, 5), dtype=bool))
>>> result = gridnav.plan(grid, (0, 0), (3, 4), neighborhood=4, heuristic="manhattan", trace=True)
>>> ax = plot_values(grid, result)               # F, G, H per visited cell, side = 10
>>> sorted({t.get_text() for t in ax.texts})[:3]
['0', '10', '20']
>>> type(plot_plan(grid, result)).__name__
'Axes'
>>> import matplotlib.pyplot as plt; plt.close("all")
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .grid import Grid
from .result import PlanResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_plan", "plot_world_plan", "plot_values", "plot_field", "animate_search", "save_figure", "COLORS"]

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

# Border colours of the cells in :func:`plot_values`, by the expansion that last
# set their values: the paper's red, blue, yellow, brown, gray, green squares.
UPDATE_COLORS = ("#e00000", "#1f4fd0", "#e0c000", "#8b4513", "#808080", "#00a000")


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
        seen = result.trace.reached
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
    start, goal = route.start_xy, route.goal_xy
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


def plot_bag(
    path: Any,
    ax: "Axes | None" = None,
    *,
    topic: str | None = None,
    search_topic: str = "/search",
    title: str | None = None,
    crop_to_known: bool = False,
) -> "Axes":
    """Draw what a ROS bag holds, read back from the file: its map, searched cells and paths, in metres.

    The map is the last message of ``topic`` (default ``/map`` when the bag has
    it, else its only map topic), drawn as :func:`plot_world_plan` draws maps;
    the last ``search_topic`` grid, when the bag has one (as
    :meth:`gridnav.WorldPlan.to_bag` writes it with ``search=True``), shades
    the expanded and reached cells; every ``nav_msgs/Path`` topic is a red line
    from a red star (first pose) to a green star (last pose). Needs the
    ``gridnav[ros]`` extra.
    """
    from matplotlib.colors import to_rgb

    from .io.rosbag import SEARCH_EXPANDED, SEARCH_REACHED, bag_topics, load_bag_map, load_bag_values, read_bag_paths

    topics = bag_topics(path)
    grids = [t.topic for t in topics if t.is_grid]
    if topic is None and "/map" in grids:
        topic = "/map"
    grid = load_bag_map(path, topic=topic)
    plt = _pyplot()
    res, (ox, oy) = grid.resolution, grid.origin
    if ax is None:
        longest = max(grid.shape)
        _, ax = plt.subplots(figsize=(7 * grid.cols / longest + 0.8, 7 * grid.rows / longest + 0.6))
    image = np.ones(grid.shape + (3,))
    if search_topic in grids and search_topic != topic:
        search = load_bag_values(path, topic=search_topic)
        if search.shape == grid.shape:
            image[search >= SEARCH_REACHED] = to_rgb(COLORS["visited"])
            image[search >= SEARCH_EXPANDED] = to_rgb(COLORS["expanded"])
    unknown = grid.unknown if grid.unknown is not None else np.zeros(grid.shape, dtype=bool)
    image[unknown] = to_rgb(COLORS["map_unknown"])
    image[grid.blocked & ~unknown] = to_rgb(COLORS["blocked"])
    extent = (ox, ox + grid.cols * res, oy, oy + grid.rows * res)
    ax.imshow(image, interpolation="nearest", origin="upper", extent=extent)
    for _, (_, points) in sorted(read_bag_paths(path).items()):
        if len(points):
            ax.plot(points[:, 0], points[:, 1], color=COLORS["path"], linewidth=1.8)
            for point, colour in ((points[0], COLORS["start"]), (points[-1], COLORS["goal"])):
                ax.plot(*point, marker="*", color=colour, markersize=14, markeredgecolor="black", linestyle="none")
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
    from pathlib import Path

    ax.set_title(title if title is not None else f"{Path(str(path)).name}: {', '.join(t.topic for t in topics)}")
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


def _trace_of(result: PlanResult, what: str):
    if result.trace is None:
        raise ValueError(f"{what} needs a traced result; plan with trace=True")
    return result.trace


def plot_values(
    grid: Grid,
    result: PlanResult,
    ax: "Axes | None" = None,
    *,
    unit: float | None = 10.0,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    color_updates: bool = True,
    title: str | None = None,
) -> "Axes":
    """Draw :func:`plot_plan` and write F (top), G (bottom left), H (bottom right) in each visited cell.

    ``unit`` scales the values as in the paper's Fig. 2, where a side is 10
    (a diagonal then counts 10 * sqrt(2), printed rounded as 14); the numbers
    are rounded to integers. ``unit=None`` prints the exact values with two
    decimals. The values are the final ones of the search (a later update
    overwrites an earlier one); with ``color_updates`` each cell's border
    takes the colour of the expansion that last set them (red = the start's
    neighbours, then blue, yellow, brown, gray, green, then gray again).
    Needs a traced result (``plan(..., trace=True)``). Returns the Axes.
    """
    from matplotlib.patches import Rectangle

    trace = _trace_of(result, "plot_values")
    ax = plot_plan(grid, result, ax, start=start, goal=goal, title=title)
    last_update: dict[tuple[int, int], int] = {}
    for expansion, r, c, *_ in trace.updates:
        last_update[(r, c)] = expansion
    cell_inches = ax.figure.get_size_inches()[0] / max(grid.shape)
    fontsize = max(4.0, min(9.0, 9.0 * cell_inches / 0.6))
    scale = 1.0 if unit is None else float(unit)

    def text(value: float) -> str:
        return f"{value * scale:.0f}" if unit is not None else f"{value:.2f}"

    for (r, c), expansion in last_update.items():
        f, g, h = trace.f_map[r, c], trace.g_map[r, c], trace.h_map[r, c]
        ax.text(c, r - 0.22, text(f), ha="center", va="center", fontsize=fontsize, fontweight="bold")
        ax.text(c - 0.25, r + 0.28, text(g), ha="center", va="center", fontsize=fontsize * 0.85)
        ax.text(c + 0.25, r + 0.28, text(h), ha="center", va="center", fontsize=fontsize * 0.85)
        if color_updates and expansion > 0:
            color = UPDATE_COLORS[(expansion - 1) % len(UPDATE_COLORS)]
            ax.add_patch(Rectangle((c - 0.46, r - 0.46), 0.92, 0.92, fill=False, edgecolor=color, linewidth=1.6))
    return ax


def animate_search(
    grid: Grid,
    result: PlanResult,
    path: Any,
    *,
    fps: int = 8,
    max_frames: int = 120,
    title: str | None = None,
    dpi: int = 80,
) -> int:
    """Write the search as an animated GIF at ``path``: one frame per expansion step.

    Cells turn light green when they enter the open list and darker green
    when they are expanded, in the order of the search; the last frame adds
    the path. Long searches are shown in at most ``max_frames`` frames (several
    expansions per frame). Needs a traced result. The file is written
    atomically with matplotlib's Pillow writer. Returns the number of frames.
    """
    import os
    import tempfile
    from pathlib import Path

    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.colors import to_rgb

    trace = _trace_of(result, "animate_search")
    plt = _pyplot()
    order = trace.order
    steps = max(1, -(-len(order) // max(1, max_frames - 1)))
    cuts = list(range(0, len(order) + 1, steps))
    if cuts[-1] != len(order):
        cuts.append(len(order))
    entered = np.full(grid.shape, np.iinfo(np.int64).max, dtype=np.int64)
    for expansion, r, c, *_ in trace.updates:
        entered[r, c] = min(entered[r, c], expansion)
    expanded_at = np.full(grid.shape, np.iinfo(np.int64).max, dtype=np.int64)
    if len(order):
        expanded_at[order[:, 0], order[:, 1]] = np.arange(1, len(order) + 1)
    base = _cell_image(grid, None, False)

    size = 6 if max(grid.shape) > 20 else 4.5
    fig, ax = plt.subplots(figsize=(size, size))
    start = tuple(result.path[0]) if len(result.path) else (tuple(order[0]) if len(order) else None)
    goal = tuple(result.path[-1]) if len(result.path) else None
    plot_plan(grid, None, ax, start=start, goal=goal, show_search=False, title=title)
    picture = ax.get_images()[0]  # the map image that plot_plan drew; each frame repaints it
    line, = ax.plot([], [], color=COLORS["path"], marker="o", markersize=4, linewidth=1.5)
    free = ~grid.blocked

    def draw(frame: int):
        k = cuts[frame]
        image = base.copy()
        image[(entered <= k) & free] = to_rgb(COLORS["visited"])
        image[(expanded_at <= k) & free] = to_rgb(COLORS["expanded"])
        picture.set_data(image)
        if frame == len(cuts) - 1 and len(result.path):
            line.set_data(result.path[:, 1], result.path[:, 0])
        return picture, line

    animation = FuncAnimation(fig, draw, frames=len(cuts), blit=False)
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".gif", dir=directory)
    os.close(fd)
    try:
        animation.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        plt.close(fig)
    return len(cuts)


def plot_field(
    grid: Grid,
    field: np.ndarray,
    ax: "Axes | None" = None,
    *,
    sources: Any = None,
    path: np.ndarray | None = None,
    title: str | None = None,
    cmap: str = "viridis",
) -> "Axes":
    """Draw a distance field (:func:`gridnav.distance_field`) as a heat map with a colour bar.

    Blocked cells are black, free cells out of reach (``inf``) grey; ``sources``
    (cells, as given to the field) are marked with green stars and ``path``
    (e.g. :func:`gridnav.descend`) is drawn in red. Returns the Axes.

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import numpy as np, gridnav
    >>> grid = gridnav.Grid(np.zeros((5, 5), dtype=bool))
    >>> ax = plot_field(grid, gridnav.distance_field(grid, (0, 0)), sources=[(0, 0)])
    >>> ax.get_title(), len(ax.figure.axes)              # the heat map and its colour bar
    ('', 2)
    >>> import matplotlib.pyplot as plt; plt.close("all")
    """
    from matplotlib.colors import to_rgb

    plt = _pyplot()
    if ax is None:
        side = 6.0
        rows, cols = grid.shape
        _, ax = plt.subplots(figsize=(side * min(1.0, cols / rows) + 1.2, side * min(1.0, rows / cols)))
    values = np.asarray(field, dtype=np.float64)
    finite = np.isfinite(values)
    background = np.ones(grid.shape + (3,))
    background[~finite] = to_rgb(COLORS["map_unknown"])
    background[grid.blocked] = to_rgb(COLORS["blocked"])
    ax.imshow(background, interpolation="nearest")
    shown = np.ma.masked_where(~finite, values)
    image = ax.imshow(shown, cmap=cmap, interpolation="nearest")
    ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04, label="cost")
    if sources is not None:
        cells = np.asarray([tuple(c) for c in sources], dtype=np.int64).reshape(-1, 2)
        ax.plot(cells[:, 1], cells[:, 0], "*", color=COLORS["goal"], markersize=12, markeredgecolor="white")
    if path is not None and len(path):
        ax.plot(path[:, 1], path[:, 0], "-", color=COLORS["path"], linewidth=1.5)
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)
    return ax
