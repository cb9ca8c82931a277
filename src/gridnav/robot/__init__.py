"""The robot's body and the robot's view of a plan: metres in, metres out.

A robot engineer has a map in metres, a round robot of some radius and a start
and goal in the map frame. This package turns that into a grid search and back,
one concern per module:

* :mod:`~gridnav.robot.costmap`: :func:`inflate` grows the obstacles by the
  robot's radius and, optionally, gives the cells near them Nav2-style costs;
* :mod:`~gridnav.robot.connectivity`: which free cells a plan can reach;
* :mod:`~gridnav.robot.postprocess`: fewer waypoints (straight segments that
  keep the clearance), cells to metres;
* :mod:`~gridnav.robot.world`: :class:`WorldPlanner` / :func:`plan_world` and
  their typed result :class:`WorldPlan`.

The exact rules are in ``docs/robot-maps.md``.
"""

from .connectivity import free_labels, reachable_mask
from .costmap import TIE_TOLERANCE, clearance_cells_squared, inflate
from .postprocess import path_to_world, shortcut_path, simplify_path
from .world import WorldPlan, WorldPlanner, plan_world, segment_cells

__all__ = [
    "inflate", "clearance_cells_squared", "reachable_mask", "free_labels", "segment_cells", "simplify_path",
    "shortcut_path", "path_to_world", "WorldPlan", "WorldPlanner", "plan_world", "TIE_TOLERANCE",
]
