"""Draw the README's ROS-map figure: ``python docs/images/make_images.py``.

Plans on the TurtleBot3 world map that ships with gridnav (``gridnav.examples``)
with the call the README shows, and writes ``docs/images/ros-turtlebot3.png``
cropped to the known part of the map.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gridnav
from gridnav.viz import plot_world_plan, save_figure

HERE = Path(__file__).resolve().parent


def main() -> int:
    map_yaml = gridnav.examples.path("turtlebot3_world/map.yaml")
    route = gridnav.plan_world(map_yaml, start_xy=(-2.0, -0.5), goal_xy=(1.5, 0.5), robot_radius_m=0.2, simplify=True)
    save_figure(plot_world_plan(route, crop="known"), HERE / "ros-turtlebot3.png", dpi=90)
    print(f"wrote {HERE / 'ros-turtlebot3.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
