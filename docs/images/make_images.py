"""Draw the README's ROS-map figures: ``python docs/images/make_images.py``.

Plans on the TurtleBot3 world map that ships with gridnav (``gridnav.examples``)
with the call the README shows, and writes ``docs/images/ros-turtlebot3.png``
cropped to the known part of the map; and ``docs/images/ros-bag-mcap.png``: the
README's bag example run in a temporary folder, its ``plan.mcap`` read back
and drawn by :func:`gridnav.viz.plot_bag` (needs ``gridnav[ros]``).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import gridnav
from gridnav.viz import plot_bag, plot_world_plan, save_figure

HERE = Path(__file__).resolve().parent


def main() -> int:
    map_yaml = gridnav.examples.path("turtlebot3_world/map.yaml")
    route = gridnav.plan_world(map_yaml, start_xy=(-2.0, -0.5), goal_xy=(1.5, 0.5), robot_radius_m=0.2, simplify=True)
    save_figure(plot_world_plan(route, crop="known"), HERE / "ros-turtlebot3.png", dpi=90)
    print(f"wrote {HERE / 'ros-turtlebot3.png'}")

    with tempfile.TemporaryDirectory() as folder:
        run, plan = Path(folder) / "run.mcap", Path(folder) / "plan.mcap"
        gridnav.io.rosbag.write_map_bag(gridnav.load_map(map_yaml), run)
        robot = gridnav.WorldPlanner(gridnav.load_map(run, topic="/map"), robot_radius_m=0.2)
        route = robot.plan((-2.0, -0.5), (1.5, 0.5), simplify=True, trace=True)
        route.to_bag(plan, search=True)
        title = "plan.mcap read back: /map, /search (expanded, reached), /plan"
        save_figure(plot_bag(plan, title=title, crop="known"), HERE / "ros-bag-mcap.png", dpi=90)
    print(f"wrote {HERE / 'ros-bag-mcap.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
