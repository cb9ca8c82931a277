"""Draw the README's ROS-map figures: ``python docs/images/make_images.py [FOLDER]``.

Plans on the TurtleBot3 world map that ships with gridnav (``gridnav.examples``)
with the call the README shows, and writes ``docs/images/ros-turtlebot3.png``
cropped to the known part of the map; and ``docs/images/ros-bag-mcap.png``: the
README's bag example run in a temporary folder, its ``plan.mcap`` read back
and drawn by :func:`gridnav.viz.plot_bag` (needs ``gridnav[ros]``). ``FOLDER``
writes them there instead of beside this script.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import gridnav
from gridnav.io.rosbag import write_map_bag  # a module of its own, loaded on first use: not an attribute of gridnav.io
from gridnav.viz import plot_bag, plot_world_plan, save_figure

HERE = Path(__file__).resolve().parent


def main(out: Path = HERE) -> int:
    map_yaml = gridnav.examples.path("turtlebot3_world/map.yaml")
    route = gridnav.plan_world(map_yaml, start_xy=(-2.0, -0.5), goal_xy=(1.5, 0.5), robot_radius_m=0.2, simplify=True)
    save_figure(plot_world_plan(route, crop="known"), out / "ros-turtlebot3.png", dpi=90)
    print(f"wrote {out / 'ros-turtlebot3.png'}")

    with tempfile.TemporaryDirectory() as folder:
        run, plan = Path(folder) / "run.mcap", Path(folder) / "plan.mcap"
        write_map_bag(gridnav.load_map(map_yaml), run)
        robot = gridnav.WorldPlanner(gridnav.load_map(run, topic="/map"), robot_radius_m=0.2)
        route = robot.plan((-2.0, -0.5), (1.5, 0.5), simplify=True, trace=True)
        route.to_bag(plan, search=True)
        title = "plan.mcap read back: /map, /search (expanded, reached), /plan"
        save_figure(plot_bag(plan, title=title, crop="known"), out / "ros-bag-mcap.png", dpi=90)
    print(f"wrote {out / 'ros-bag-mcap.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE))
