"""Draw the README's any-angle figure: ``python docs/images/make_any_angle.py``.

One query on the Moving AI map ``den312d`` (shared oracle data: ``$GRIDNAV_DATA``, else
``../shared/data`` beside the project), three ways: A* with 8 neighbours, Theta*, and the
path a robot would follow: Theta* on the map grown by 1.5 cells (:func:`gridnav.inflate`), shortcut
and smoothed so that every new segment keeps 1 cell from the walls. Writes
``docs/images/any-angle.png``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import gridnav
from gridnav.geometry import path_length
from gridnav.smoothing import path_clearance
from gridnav.viz import _pyplot, plot_plan, save_figure

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
START, GOAL = (6, 5), (66, 55)


def main() -> int:
    data = Path(os.environ.get("GRIDNAV_DATA", ROOT.parent / "shared" / "data"))
    map_path = data / "movingai" / "den312d.map"
    if not map_path.exists():
        print(f"{map_path} is absent; set GRIDNAV_DATA to the folder holding movingai/", file=sys.stderr)
        return 2
    grid = gridnav.load_map(map_path)
    astar = gridnav.plan(grid, START, GOAL, algorithm="astar", trace=True)
    theta = gridnav.plan(grid, START, GOAL, algorithm="theta_star", trace=True)
    grown = gridnav.inflate(gridnav.Grid(grid.blocked, resolution=1.0), 1.5)
    margin = gridnav.plan(grown, START, GOAL, algorithm="theta_star")
    smooth = gridnav.smooth_path(grid, gridnav.shortcut(grown, margin.path), clearance=1.0)
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 5.6))
    plot_plan(grid, astar, axes[0], grid_lines=False,
              title=f"A*, 8 neighbours: {astar.length:.2f} cells, {astar.turns} turns")
    plot_plan(grid, theta, axes[1], grid_lines=False,
              title=f"Theta*: {theta.length:.2f} cells, {theta.turns} turns")
    plot_plan(grid, margin, axes[2], grid_lines=False, show_search=False, smoothed=smooth,
              title=f"1.5-cell margin, smoothed: {path_length(smooth):.2f} cells, clearance {path_clearance(grid, smooth):.2f}")
    fig.suptitle(f"den312d, {START} -> {GOAL}: the same query", fontsize=12, y=1.0)
    fig.tight_layout()
    save_figure(axes[0], HERE / "any-angle.png", dpi=80)
    print(f"wrote {HERE / 'any-angle.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
