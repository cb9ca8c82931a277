"""Writing a plan: JSON, CSV or YAML, chosen by the file's suffix; the nav_msgs/Path poses of a path.

A plan in metres (:func:`format_path`, given the record of
:meth:`gridnav.WorldPlan.to_dict`, which :meth:`gridnav.WorldPlan.to_text` passes):

* ``.json``: the record of ``gridnav plan --json`` (core keys, where the ends
  went, ``waypoints`` as ``[[x, y], ...]`` metres, ``length_m``), indented, one
  waypoint per line.
* ``.csv``: a header ``x,y`` and one waypoint per line, in metres (``x,y,yaw``
  for poses that carry a heading; ``x,y,yaw,direction`` for a pose plan, whose
  ``direction`` is 1 forward and -1 reverse).
* ``.yaml`` / ``.yml``: shaped like a ROS ``nav_msgs/Path``: ``header.frame_id:
  map`` and ``poses``, each a ``geometry_msgs/PoseStamped`` with the waypoint
  as ``pose.position`` (z = 0) and the heading of :func:`path_poses` as
  ``pose.orientation``; plus the plan's ``status`` and ``length_m`` beside them
  (and a pose plan's ``directions``, one per pose).

A plan in cells (:func:`format_plan`, a :class:`gridnav.PlanResult`):

* ``.json``: the record of ``gridnav plan --json``, indented, one ``[row, col]`` per line.
* ``.csv``: a header ``row,col`` and one cell per line.
* ``.yaml`` / ``.yml``: the same record as the JSON, one ``[row, col]`` per line.

A plan without a path writes no waypoints or cells (an empty CSV body,
``poses: []``, ``path: []``).

**The heading rule** of every ``nav_msgs/Path`` gridnav writes (this module's
YAML and the ``/plan`` topic of :mod:`gridnav.io.rosbag`, both through
:func:`path_poses` and :func:`path_message`):

* Poses that carry a heading, ``(N, 3)`` rows of ``x, y, yaw`` (radians, the
  robot's heading; on a reverse segment it faces against the way the robot
  moves), keep their own.
* A polyline of ``(N, 2)`` waypoints has none: each pose faces along the
  segment to the next waypoint that differs from it; the last pose (and any
  after which the path does not move again) keeps the heading of the pose
  before it; a path that never moves (one point) has the identity orientation.
* An orientation is a quaternion about z: ``(0, 0, sin(yaw / 2), cos(yaw / 2))``,
  ``w >= 0``. For a polyline it is computed from the segment's direction by the
  half-angle formulas (square roots and divisions only, so the web viewer's
  JavaScript writes the same bits): heading ``0`` is exactly the identity and
  ``pi`` exactly ``(0, 0, 1, 0)``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidRequestError, shown

if TYPE_CHECKING:
    from ..result import PlanResult

__all__ = ["PATH_FORMATS", "PLAN_FORMATS", "FRAME_ID", "format_path", "format_plan", "path_poses", "yaw_quaternion",
           "path_message"]

#: The frame of every pose gridnav writes: the map's.
FRAME_ID = "map"

PATH_FORMATS = {".json": "JSON record", ".csv": "x,y waypoints", ".yaml": "nav_msgs/Path", ".yml": "nav_msgs/Path"}
PLAN_FORMATS = {".json": "JSON record", ".csv": "row,col cells", ".yaml": "YAML record", ".yml": "YAML record"}


def _yaml(document: object) -> str:
    import yaml

    # Block style, with the innermost lists and mappings ([row, col], {x: .., y: ..}) on one line each.
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)


def _json(document: object) -> str:
    """Indented JSON with the innermost lists (``[row, col]``, ``[x, y]``) on one line each, as the YAML has them.

    >>> print(_json({"status": "FOUND", "path": [[0, 0], [1, 1]], "start_xy": [0.5, 0.5]}), end="")
    {
      "status": "FOUND",
      "path": [
        [0, 0],
        [1, 1]
      ],
      "start_xy": [0.5, 0.5]
    }
    """
    def dump(value: object, depth: int) -> str:
        pad, end = "  " * (depth + 1), "  " * depth
        if isinstance(value, Mapping) and value:
            items = [f"{pad}{json.dumps(str(k))}: {dump(v, depth + 1)}" for k, v in value.items()]
            return "{\n" + ",\n".join(items) + "\n" + end + "}"
        if isinstance(value, (list, tuple)) and any(isinstance(v, (list, tuple, Mapping)) for v in value):
            return "[\n" + ",\n".join(pad + dump(v, depth + 1) for v in value) + "\n" + end + "]"
        return json.dumps(value, separators=(", ", ": "))

    return dump(document, 0) + "\n"


def format_plan(result: "PlanResult", suffix: str, record: Mapping[str, Any] | None = None) -> str:
    """The text of a cell plan in the format named by a file ``suffix`` (see the module docstring).

    ``record`` is the JSON and YAML's record when it holds more than ``result.to_dict()`` (the
    CLI's ``--json`` object with ``smoothed``); the CSV is the path's cells either way.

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
    document = result.to_dict() if record is None else dict(record)
    if suffix == ".json":
        return _json(document)
    if suffix == ".csv":
        return "row,col\n" + "".join(f"{r},{c}\n" for r, c in result.path.tolist())
    if suffix in (".yaml", ".yml"):
        return _yaml(document)
    raise InvalidRequestError(f"cannot write a plan as {suffix!r}; use one of {', '.join(PLAN_FORMATS)}")


def format_path(record: Mapping[str, Any], suffix: str) -> str:
    """The text of a plan in metres in the format named by a file ``suffix`` (see the module docstring).

    ``record`` is plain data, the record of :meth:`gridnav.WorldPlan.to_dict`:
    its ``waypoints`` (``[[x, y], ...]`` metres, or ``[[x, y, yaw], ...]``
    poses), ``status`` and ``length_m`` make the CSV and YAML; the JSON is the
    whole record. A pose plan's record has ``poses`` (``[[x, y, yaw], ...]``,
    which then make the path: each pose keeps its own heading) and
    ``directions`` (``[1, -1, ...]``, one per pose), written beside them.

    >>> record = {"status": "FOUND", "waypoints": [[0.25, 0.25], [0.25, 1.25], [1.25, 1.25]], "length_m": 2.0}
    >>> print(format_path(record, ".csv"), end="")
    x,y
    0.25,0.25
    0.25,1.25
    1.25,1.25
    >>> print(format_path(record, ".yaml"), end="")   # up (yaw pi/2), then along x (yaw 0), kept at the end
    header: {frame_id: map}
    poses:
    - header: {frame_id: map}
      pose:
        position: {x: 0.25, y: 0.25, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.7071067811865475, w: 0.7071067811865476}
    - header: {frame_id: map}
      pose:
        position: {x: 0.25, y: 1.25, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    - header: {frame_id: map}
      pose:
        position: {x: 1.25, y: 1.25, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    status: FOUND
    length_m: 2.0

    A pose plan that backs up: its poses keep their heading (facing +x while reversing).

    >>> record = {"status": "FOUND", "waypoints": [[1.0, 0.5], [0.95, 0.5]], "length_m": 0.05,
    ...           "poses": [[1.0, 0.5, 0.0], [0.95, 0.5, 0.0]], "directions": [-1, -1]}
    >>> print(format_path(record, ".csv"), end="")
    x,y,yaw,direction
    1.0,0.5,0.0,-1
    0.95,0.5,0.0,-1
    """
    suffix = suffix.lower()
    if suffix == ".json":
        return _json(dict(record))
    points = _points(record["poses"] if "poses" in record else record["waypoints"])
    directions = _directions(record.get("directions"), len(points))
    if suffix == ".csv":
        if directions is not None:
            return "x,y,yaw,direction\n" + "".join(
                ",".join(repr(v) for v in row) + f",{d}\n" for row, d in zip(points.tolist(), directions))
        header = "x,y,yaw\n" if points.shape[1] == 3 else "x,y\n"
        return header + "".join(",".join(repr(v) for v in row) + "\n" for row in points.tolist())
    if suffix in (".yaml", ".yml"):
        document = {
            "header": {"frame_id": FRAME_ID},
            "poses": [{"header": {"frame_id": FRAME_ID},
                       "pose": {"position": {"x": x, "y": y, "z": 0.0},
                                "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}}
                      for (x, y), (qx, qy, qz, qw) in path_message(points)],
            "status": record["status"],
            "length_m": record["length_m"],
        }
        if directions is not None:
            document["directions"] = directions
        return _yaml(document)
    raise InvalidRequestError(f"cannot write a path as {suffix!r}; use one of {', '.join(PATH_FORMATS)}")


def _points(waypoints: object) -> np.ndarray:
    """``waypoints`` as an (N, 2) or (N, 3) float array of finite values, or an InvalidRequestError naming them."""
    try:
        points = np.array(waypoints, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        points = None
    if points is not None and points.size == 0:
        return points.reshape(0, 2)
    if points is None or points.ndim != 2 or points.shape[1] not in (2, 3) or not np.isfinite(points).all():
        raise InvalidRequestError(
            f"a path is (N, 2) waypoints x, y or (N, 3) poses x, y, yaw of finite metres and radians, "
            f"got {shown(waypoints)}")
    return points


def _directions(directions: object, count: int) -> list[int] | None:
    """A pose plan's ``directions``: one +1 or -1 per pose, or an InvalidRequestError naming them."""
    if directions is None:
        return None
    values = list(directions) if isinstance(directions, (list, tuple, np.ndarray)) else None
    if values is None or len(values) != count or any(v not in (1, -1) or isinstance(v, bool) for v in values):
        raise InvalidRequestError(
            f"a pose plan's directions are {count} values, each 1 (forward) or -1 (reverse), got {shown(directions)}")
    return [int(v) for v in values]


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion ``(x, y, z, w)`` of a heading ``yaw`` (radians) about z, with ``w >= 0``.

    >>> yaw_quaternion(0.0), yaw_quaternion(math.pi / 2)
    ((0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.7071067811865475, 0.7071067811865476))
    """
    qz, qw = math.sin(yaw / 2), math.cos(yaw / 2)
    return (0.0, 0.0, -qz, -qw) if qw < 0 else (0.0, 0.0, qz, qw)


def _facing(dx: float, dy: float) -> tuple[float, float, float, float]:
    """The quaternion of the heading of a direction ``(dx, dy)`` != 0, by the half-angle formulas.

    ``cos(yaw / 2) = sqrt((1 + cos yaw) / 2)`` where ``cos yaw >= 0``, else
    ``sin(yaw / 2) = sqrt((1 - cos yaw) / 2)`` (with the sign of ``dy``), the
    other from ``sin yaw = 2 sin(yaw / 2) cos(yaw / 2)``: each root taken where it
    is far from 0, so both parts keep their precision. The web viewer's
    ``facing`` (``viewer/static/wire.js``) does the same operations.
    """
    length = math.sqrt(dx * dx + dy * dy)
    if length == 0.0 or length == math.inf:  # the squares under- or overflowed: scale the direction first
        m = max(abs(dx), abs(dy))
        dx, dy = dx / m, dy / m
        length = math.sqrt(dx * dx + dy * dy)
    c, s = dx / length, dy / length
    if c >= 0:
        qw = math.sqrt((1 + c) / 2)
        qz = s / (2 * qw)
    else:
        qz = math.sqrt((1 - c) / 2)
        qz = -qz if s < 0 else qz
        qw = s / (2 * qz)
    return 0.0, 0.0, qz, qw


def _orientations(points: np.ndarray) -> list[tuple[float, float, float, float]]:
    """The orientations of the module docstring's heading rule for (N, 2) or (N, 3) ``points``."""
    if points.shape[1] == 3:
        return [yaw_quaternion(yaw) for yaw in points[:, 2].tolist()]
    xy = points.tolist()
    found: list[tuple[float, float, float, float]] = []
    facing = (0.0, 0.0, 0.0, 1.0)  # a path that never moves: the identity
    ahead = 0  # the next waypoint that differs from the current one
    for i, (x, y) in enumerate(xy):
        ahead = max(ahead, i + 1)
        while ahead < len(xy) and xy[ahead] == [x, y]:
            ahead += 1
        if ahead < len(xy):
            facing = _facing(xy[ahead][0] - x, xy[ahead][1] - y)
        found.append(facing)  # past the last move: the heading of the pose before
    return found


def path_poses(waypoints: object) -> np.ndarray:
    """The (N, 3) ``x, y, yaw`` poses of a path by the heading rule of the module docstring.

    ``waypoints``: (N, 2) ``x, y`` metres (a polyline; each pose faces along
    its segment to the next waypoint that differs, the last keeps the heading
    before it, a single point has yaw 0), or (N, 3) poses, which keep their
    ``yaw``. The yaw of a polyline's pose is ``2 atan2(qz, qw)`` of its
    :func:`path_message` quaternion, in ``(-pi, pi]``.

    >>> path_poses([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 2.0]])[:, 2].round(4).tolist()
    [0.0, 1.5708, 1.5708, 1.5708]
    >>> path_poses([[0.0, 0.0, 3.0], [-1.0, 0.0, 0.0]])[:, 2].tolist()   # poses keep their own: reversing
    [3.0, 0.0]
    """
    points = _points(waypoints)
    if points.shape[1] == 3:
        return points.copy()
    poses = np.zeros((len(points), 3))
    poses[:, :2] = points
    poses[:, 2] = [2 * math.atan2(qz, qw) for _, _, qz, qw in _orientations(points)]
    return poses


def path_message(waypoints: object) -> list[tuple[tuple[float, float], tuple[float, float, float, float]]]:
    """The poses of a ``nav_msgs/Path``: per waypoint its position ``(x, y)`` and orientation ``(x, y, z, w)``.

    The one writer of path poses: :func:`format_path`'s YAML and
    :mod:`gridnav.io.rosbag`'s ``/plan`` topic both take these (positions at
    z = 0 in the frame :data:`FRAME_ID`), by the heading rule of the module docstring.

    >>> [q for _, q in path_message([[0.0, 0.0], [-1.0, 0.0]])]
    [(0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 1.0, 0.0)]
    >>> path_message([[2.5, 1.0]])
    [((2.5, 1.0), (0.0, 0.0, 0.0, 1.0))]
    """
    points = _points(waypoints)
    return [((x, y), q) for (x, y), q in zip(points[:, :2].tolist(), _orientations(points))]
