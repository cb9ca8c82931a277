"""Writing a plan: JSON, CSV or YAML, chosen by the file's suffix.

A plan in metres (:func:`format_path`, a :class:`gridnav.WorldPlan`):

* ``.json``: the record of ``gridnav plan --json`` (core keys, ``info``,
  ``waypoints`` as ``[[x, y], ...]`` metres, ``length_m``).
* ``.csv``: a header ``x,y`` and one waypoint per line, in metres.
* ``.yaml`` / ``.yml``: shaped like a ROS ``nav_msgs/Path``: ``header.frame_id:
  map`` and ``poses``, each a ``geometry_msgs/PoseStamped`` with the waypoint
  as ``pose.position`` (z = 0) and the identity orientation; plus the plan's
  ``status`` and ``length_m`` beside them.

A plan in cells (:func:`format_plan`, a :class:`gridnav.PlanResult`):

* ``.json``: the record of ``gridnav plan --json``, indented.
* ``.csv``: a header ``row,col`` and one cell per line.
* ``.yaml`` / ``.yml``: the same record as the JSON, one ``[row, col]`` per line.

A plan without a path writes no waypoints or cells (an empty CSV body,
``poses: []``, ``path: []``).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from ..errors import InvalidRequestError

if TYPE_CHECKING:
    from ..result import PlanResult
    from ..robot import WorldPlan

__all__ = ["PATH_FORMATS", "format_path", "format_plan"]

PATH_FORMATS = {".json": "JSON record", ".csv": "x,y waypoints", ".yaml": "nav_msgs/Path", ".yml": "nav_msgs/Path"}
PLAN_FORMATS = {".json": "JSON record", ".csv": "row,col cells", ".yaml": "YAML record", ".yml": "YAML record"}


def _yaml(document: object) -> str:
    import yaml

    # Block style, with the innermost lists and mappings ([row, col], {x: .., y: ..}) on one line each.
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)


def format_plan(result: "PlanResult", suffix: str) -> str:
    """The text of a cell plan in the format named by a file ``suffix`` (see the module docstring).

    >>> import numpy as np, gridnav
    >>> result = gridnav.plan(gridnav.Grid(np.zeros((2, 3), dtype=bool)), (0, 0), (1, 2))
    >>> print(format_plan(result, ".csv"), end="")
    row,col
    0,0
    1,1
    1,2
    >>> print(format_plan(result, ".yaml").split("expanded")[0], end="")
    status: FOUND
    path:
    - [0, 0]
    - [1, 1]
    - [1, 2]
    length: 2.414213562373095
    cost: 2.414213562373095
    """
    suffix = suffix.lower()
    if suffix == ".json":
        return json.dumps(result.to_dict(), indent=2) + "\n"
    if suffix == ".csv":
        return "row,col\n" + "".join(f"{r},{c}\n" for r, c in result.path.tolist())
    if suffix in (".yaml", ".yml"):
        return _yaml(result.to_dict())
    raise InvalidRequestError(f"cannot write a plan as {suffix!r}; use one of {', '.join(PLAN_FORMATS)}")


def format_path(route: "WorldPlan", suffix: str) -> str:
    """The text of ``route`` in the format named by a file ``suffix`` (see the module docstring).

    >>> import numpy as np, gridnav
    >>> route = gridnav.plan_world(gridnav.Grid(np.zeros((2, 3), dtype=bool), resolution=0.5),
    ...                            (0.25, 0.25), (1.25, 0.25), robot_radius_m=0.0)
    >>> print(format_path(route, ".csv"), end="")
    x,y
    0.25,0.25
    0.75,0.25
    1.25,0.25
    """
    suffix = suffix.lower()
    if suffix == ".json":
        return json.dumps(route.to_dict(), indent=2) + "\n"
    if suffix == ".csv":
        return "x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in route.waypoints.tolist())
    if suffix in (".yaml", ".yml"):
        poses = [
            {
                "header": {"frame_id": "map"},
                "pose": {
                    "position": {"x": x, "y": y, "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                },
            }
            for x, y in route.waypoints.tolist()
        ]
        document = {
            "header": {"frame_id": "map"},
            "poses": poses,
            "status": route.status.value,
            "length_m": None if not route else float(route.length_m),
        }
        return _yaml(document)
    raise InvalidRequestError(f"cannot write a path as {suffix!r}; use one of {', '.join(PATH_FORMATS)}")
