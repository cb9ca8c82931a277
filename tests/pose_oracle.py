"""An independent check of a pose path: drivable, collision-free between its poses, as the contract says.

Nothing of gridnav's geometry or collision code is used: the footprint is a shapely polygon (or
disc) placed at every returned pose and at poses interpolated densely along the circular arc (or
straight) through each two consecutive ones, against the squares of the blocked cells and the
outside of the map, built here from the raw array, the resolution and the origin (map_server's
convention: the origin is the lower-left corner, row 0 is the top). The motion is checked from
consecutive poses alone: curvature at most 1 / R, never sideways, forward only for Dubins, the
``directions`` those of the motion, at most one cell apart.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box

INTERPOLATED = 10  # poses checked inside each step, besides its two ends
# How far a curve's end may turn from its goal (docs/kinematic.md, "Curves": segments under 1e-10 radii count
# as none, five of them at most). A goal pose within that of the last pose searched, the start turned by 1e-10
# rad say, is reached by a curve of no length: the path ends on that pose, then the goal, the same point and
# headings this close. Allowed at the path's end only; anywhere else a car's path never turns in place.
END_TURN = 5e-10
# The end of a curve lies within 5e-10 of (the radius plus its length) of its goal (docs/kinematic.md), where the
# path's last pose is the goal itself: the last step's end is known to that much, and its heading to END_TURN.
END_PRECISION = 5e-10


def blocked_squares(blocked: np.ndarray, resolution: float, origin) -> shapely.Geometry:
    """The union of the blocked cells' closed squares and everything outside the map, in metres (one
    rectangle per run of blocked cells along a row: the same union, far fewer shapes; kept per map)."""
    blocked = np.asarray(blocked, dtype=bool)
    return _walls(blocked.tobytes(), blocked.shape, float(resolution), tuple(float(v) for v in origin))


@functools.lru_cache(maxsize=8)
def _walls(data: bytes, shape: tuple[int, int], resolution: float, origin: tuple[float, float]) -> shapely.Geometry:
    blocked = np.frombuffer(data, dtype=bool).reshape(shape)
    rows, cols = shape
    ox, oy = origin
    pieces = []
    for r in range(rows):
        line = np.concatenate([[False], blocked[r], [False]])
        edges = np.flatnonzero(line[1:] != line[:-1])  # run c0..c1-1 from each rising edge c0 to its falling c1
        for c0, c1 in zip(edges[::2], edges[1::2]):
            pieces.append(box(ox + c0 * resolution, oy + (rows - 1 - r) * resolution,
                              ox + c1 * resolution, oy + (rows - r) * resolution))
    far = 1e3 * (rows + cols) * resolution
    outside = box(ox - far, oy - far, ox + cols * resolution + far, oy + rows * resolution + far).difference(
        box(ox, oy, ox + cols * resolution, oy + rows * resolution))
    walls = shapely.union_all([outside, *pieces])
    shapely.prepare(walls)
    return walls


def body(vehicle, pose) -> shapely.Geometry:
    x, y, yaw = pose
    if vehicle.footprint is None:
        return Point(x, y).buffer(vehicle.radius, quad_segs=64)
    shape = Polygon(vehicle.footprint)
    return affinity.translate(affinity.rotate(shape, yaw, origin=(0, 0), use_radians=True), x, y)


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


def between(a, b, t: float):
    """The pose a fraction ``t`` along the circular arc (or straight) from pose ``a`` to pose ``b``."""
    turn = wrap(b[2] - a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    if abs(turn) < 1e-12:
        return (a[0] + t * dx, a[1] + t * dy, a[2])
    chord = math.hypot(dx, dy)
    # The centre lies on the normal of a's heading, at the radius that rotates a onto b by the turn.
    radius = chord / (2 * math.sin(abs(turn) / 2))
    c, s = math.cos(turn), math.sin(turn)
    best = None
    for rho in (radius, -radius):
        cx, cy = a[0] - rho * math.sin(a[2]), a[1] + rho * math.cos(a[2])
        rx, ry = a[0] - cx, a[1] - cy
        miss = math.hypot(cx + c * rx - s * ry - b[0], cy + s * rx + c * ry - b[1])
        if best is None or miss < best[0]:
            best = (miss, cx, cy)
    _, cx, cy = best
    phi = t * turn
    c, s = math.cos(phi), math.sin(phi)
    rx, ry = a[0] - cx, a[1] - cy
    return (cx + c * rx - s * ry, cy + s * rx + c * ry, a[2] + phi)


def check_pose_path(grid, vehicle, poses, directions, start, goal, tolerance=None, walls=None, *, radius="vehicle",
                    reverses=None, turn_in_place=False, sideways=False, max_step=None, curvature_slack=1e-6,
                    junctions=False) -> float:
    """Assert every rule of a pose path; return its length in metres (the sum of its steps' arcs).

    ``walls``: the map's :func:`blocked_squares`, prepared, when the caller checks many paths on one map
    (built here otherwise). By default the rules of a car (Hybrid A*): curvature at most 1 / the vehicle's
    turning radius, reverse only for a reversing vehicle, no turn in place, never sideways, steps at most a
    cell. A state lattice's path passes its motion model's: ``radius`` (None: no curvature bound),
    ``reverses``, ``turn_in_place`` (diff, omni), ``sideways`` (omni), ``max_step`` (metres; its
    primitives' poses lie up to a cell's diagonal apart), ``curvature_slack`` (relative; Nav2 rounds its
    poses to 1e-5 m) and ``junctions`` (a step may hold the junction of an arc and a straight, as a Nav2
    primitive's does: its chord then runs between the two headings, not along their mean).
    """
    poses = np.asarray(poses, dtype=np.float64)
    directions = np.asarray(directions)
    res = grid.resolution
    origin = grid.origin if grid.origin is not None else (0.0, 0.0)
    assert poses.ndim == 2 and poses.shape[1] == 3 and len(poses) >= 1
    assert directions.shape == (len(poses),) and set(np.unique(directions)) <= {-1, 1}
    assert tuple(poses[0]) == tuple(float(v) for v in start)
    if tolerance is None:
        assert tuple(poses[-1]) == tuple(float(v) for v in goal)
    else:
        assert math.dist(poses[-1][:2], goal[:2]) <= tolerance[0] + 1e-12
        assert abs(wrap(poses[-1][2] - goal[2])) <= tolerance[1] + 1e-12
    if not (vehicle.reverses if reverses is None else reverses):
        assert (directions == 1).all()
    R = vehicle.min_turning_radius if radius == "vehicle" else radius
    step_bound = res if max_step is None else max_step
    if walls is None:
        walls = blocked_squares(grid.blocked, res, origin)
        shapely.prepare(walls)
    length = 0.0
    for i, pose in enumerate(poses):
        assert not walls.intersects(body(vehicle, pose)), ("pose", i, pose)
    # What two poses say of the motion between them is known only to the rounding of their coordinates (a few
    # units in the last place of the largest): a step of 1e-10 m at x = 1 m has its direction to 4e-6 rad. The
    # motion checks below allow that much (and the curve's end precision at the last step), nothing more; the
    # footprints are checked exactly all the same.
    position_noise = 4 * float(np.spacing(max(1.0, float(np.abs(poses[:, :2]).max()))))
    heading_noise = 4 * float(np.spacing(math.pi))
    total = float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))) if len(poses) > 1 else 0.0
    for i in range(len(poses) - 1):
        a, b = poses[i], poses[i + 1]
        turn = wrap(b[2] - a[2])
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        last = i == len(poses) - 2
        noise = position_noise + (END_PRECISION * ((R or 0.0) + total) if last else 0.0)
        turn_noise = heading_noise + (END_TURN if last else 0.0)
        if chord == 0.0:
            if not turn_in_place:
                limit = END_TURN if last else 1e-12  # a cusp's pose, twice; or the goal (END_TURN)
                assert abs(turn) < limit, ("a turn in place", i)
            for k in range(1, INTERPOLATED + 1):  # the body swept about the reference point
                q = between(a, b, k / (INTERPOLATED + 1))
                assert not walls.intersects(body(vehicle, q)), ("turning in place", i, q)
            continue
        assert directions[i] == directions[i + 1] or chord == 0.0
        arc = chord if abs(turn) < 1e-12 else chord * (abs(turn) / 2) / math.sin(abs(turn) / 2)
        assert arc <= step_bound * (1 + 1e-9), ("too far apart", i, arc, step_bound)
        offset = wrap(math.atan2(b[1] - a[1], b[0] - a[0]) - (a[2] + turn / 2))
        expected = 0.0 if directions[i + 1] > 0 else math.pi
        if sideways and abs(turn) < 1e-12 and abs(abs(offset) - math.pi / 2) <= 1e-3:
            pass  # an omnidirectional slide: across the heading, which stays
        else:
            # Curvature from the two poses: the circle through them tangent to both headings.
            # (The heading can turn by no more than the longest chord the rounded poses allow, over R.)
            curvature = 2 * math.sin(abs(turn) / 2) / chord
            if R is not None:
                assert 2 * math.sin(max(0.0, abs(turn) - turn_noise) / 2) <= (chord + noise) * (1 + curvature_slack) / R, \
                    ("curvature", i, 1 / max(curvature, 1e-300), R)
            # Never sideways: the chord runs along the mean heading, ahead forward and behind in reverse (its
            # direction known to noise / chord).
            slack = max(1e-6, curvature_slack) + (abs(turn) / 2 if junctions else 0.0) + noise / chord + turn_noise
            assert abs(abs(offset) - expected) <= slack, ("sideways or the wrong direction", i, offset)
        for k in range(1, INTERPOLATED + 1):
            q = between(a, b, k / (INTERPOLATED + 1))
            assert not walls.intersects(body(vehicle, q)), ("between poses", i, q)
        length += arc
    return length
