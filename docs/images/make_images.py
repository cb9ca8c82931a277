"""Draw the README's ROS-map figures: ``python docs/images/make_images.py``.

Reads the TurtleBot3 map from the shared oracle data (``$GRIDNAV_DATA``, else
``../shared/data`` beside the project) and writes ``docs/images/ros-turtlebot3.png``
with the same call the README shows, and ``docs/images/ros-bag-mcap.png``: the
README's bag example run in a temporary folder, its ``plan.mcap`` read back
and drawn by :func:`gridnav.viz.plot_bag` (needs ``gridnav[ros]``).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import gridnav
from gridnav.viz import plot_bag, plot_world_plan, save_figure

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

    with tempfile.TemporaryDirectory() as folder:
        run, plan = Path(folder) / "run.mcap", Path(folder) / "plan.mcap"
        gridnav.io.rosbag.write_map_bag(gridnav.load_map(map_yaml), run)
        robot = gridnav.WorldPlanner(gridnav.load_map(run, topic="/map"), robot_radius_m=0.2)
        route = robot.plan((-2.0, -0.5), (1.5, 0.5), simplify=True, trace=True)
        route.to_bag(plan, search=True)
        title = "plan.mcap read back: /map, /search (expanded, reached), /plan"
        save_figure(plot_bag(plan, title=title, crop_to_known=True), HERE / "ros-bag-mcap.png", dpi=90)
    print(f"wrote {HERE / 'ros-bag-mcap.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
