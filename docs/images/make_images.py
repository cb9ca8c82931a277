"""Draw the README's ROS-map figure: ``python docs/images/make_images.py``.

Reads the TurtleBot3 map from the shared oracle data (``$GRIDNAV_DATA``, else
``../shared/data`` beside the project) and writes ``docs/images/ros-turtlebot3.png``
with the same call the README shows.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import gridnav
from gridnav.viz import plot_world_plan, save_figure

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def main() -> int:
    data = Path(os.environ.get("GRIDNAV_DATA", ROOT.parent / "shared" / "data"))
    map_yaml = data / "ros" / "turtlebot3_world" / "map.yaml"
    if not map_yaml.exists():
        print(f"{map_yaml} is absent; set GRIDNAV_DATA to the folder holding ros/", file=sys.stderr)
        return 2
    route = gridnav.plan_world(map_yaml, start_xy=(-2.0, -0.5), goal_xy=(1.5, 0.5), robot_radius_m=0.2, simplify=True)
    title = f"TurtleBot3 world, robot radius 0.2 m: {route.status.value}, {route.length_m:.2f} m"
    save_figure(plot_world_plan(route, title=title, crop_to_known=True), HERE / "ros-turtlebot3.png", dpi=90)
    print(f"wrote {HERE / 'ros-turtlebot3.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
