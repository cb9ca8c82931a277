"""simplify=True: straight segments that keep the robot's clearance, checked against exact, independent geometry."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import gridnav
from gridnav.geometry import path_length
from gridnav.robot import shortcut_path, simplify_path
from gridnav.robot.postprocess import world_decimals

from oracle import check_polyline, segment_cells_exact


def min_gap2(a, b, blocked) -> Fraction:
    """Exact squared distance from the segment a-b (cell centres) to the nearest blocked cell centre."""
    (ar, ac), (br, bc) = (Fraction(int(v)) for v in a), (Fraction(int(v)) for v in b)
    dr, dc = br - ar, bc - ac
    length2 = dr * dr + dc * dc
    best = None
    for r, c in zip(*np.nonzero(blocked)):
        t = ((r - ar) * dr + (c - ac) * dc) / length2 if length2 else Fraction(0)
        t = min(max(t, Fraction(0)), Fraction(1))
        gr, gc = r - (ar + t * dr), c - (ac + t * dc)
        d2 = gr * gr + gc * gc
        best = d2 if best is None or d2 < best else best
    return best


@st.composite
def robot_problems(draw):
    rows, cols = draw(st.integers(6, 22)), draw(st.integers(6, 22))
    density = draw(st.sampled_from([0.0, 0.05, 0.12, 0.2, 0.3]))
    seed = draw(st.integers(0, 2**32 - 1))
    radius = draw(st.sampled_from([0.0, 0.5, 0.9, 1.0, 1.5, 2.2]))
    costs = draw(st.booleans())
    blocked = np.random.default_rng(seed).random((rows, cols)) < density
    return blocked, radius, costs, draw(st.integers(0, 2**32 - 1))


def world(cell, rows):
    """Cell centre in the metres of a 1 m grid with origin (0, 0)."""
    return (cell[1] + 0.5, rows - cell[0] - 0.5)


@settings(max_examples=150)
@given(robot_problems())
def test_every_segment_has_line_of_sight_and_the_clearance(problem):
    blocked, radius, costs, pick = problem
    rows, cols = blocked.shape
    robot = gridnav.WorldPlanner(gridnav.Grid(blocked, resolution=1.0), robot_radius_m=radius,
                                 inflation_radius_m=radius + 3.0 if costs else None)
    free = np.argwhere(~robot.grid.blocked)
    assume(len(free) >= 2)
    rng = np.random.default_rng(pick)
    s, g = free[rng.choice(len(free), 2, replace=False)]
    full = robot.plan(world(s, rows), world(g, rows))
    route = robot.plan(world(s, rows), world(g, rows), simplify=True)
    assert route.status is full.status
    if not route:
        return
    cells = [(rows - 1 - int(round(y - 0.5)), int(round(x - 0.5))) for x, y in route.waypoints.tolist()]
    path = [tuple(p) for p in full.result.path.tolist()]
    # the waypoints are cells of the plan's path, in its order, from its start to its goal
    index = [path.index(c) for c in cells]
    assert index == sorted(index) and index[0] == 0 and index[-1] == len(path) - 1
    # line of sight on the inflated grid, exactly (Fractions, the oracle's own geometry)
    check_polyline(robot.grid.blocked, np.array(cells), cells[0], cells[-1], "never")
    for (a, b), (i, j) in zip(zip(cells, cells[1:]), zip(index, index[1:])):
        if radius > 0 and blocked.any():  # every point of it at least the radius from every obstacle centre
            assert min_gap2(a, b, blocked) >= Fraction(radius * radius) * Fraction(1 - 1e-9), (a, b)
        if costs and robot.grid.cost is not None:  # no dearer cell than the part of the path it replaces
            entered = list(segment_cells_exact(a, b))  # the open squares it meets
            dearest = max(robot.grid.cost[r, c] for r, c in path[i:j + 1])
            assert max(robot.grid.cost[r, c] for r, c in entered) <= dearest, (a, b)
    # never longer, and the length is that of the waypoints
    assert route.length_m <= full.length_m + 1e-9
    assert route.length_m == pytest.approx(path_length(np.array(cells, dtype=float)), abs=1e-9)
    assert len(cells) <= len(simplify_path(full.result.path))


@settings(max_examples=60)
@given(st.integers(4, 30), st.integers(4, 30), st.integers(0, 2**32 - 1))
def test_on_an_open_map_a_route_is_one_segment(rows, cols, seed):
    grid = gridnav.Grid(np.zeros((rows, cols), dtype=bool), resolution=0.25)
    rng = np.random.default_rng(seed)
    s, g = rng.integers(0, [rows, cols], size=(2, 2))
    assume(tuple(s) != tuple(g))
    route = gridnav.plan_world(grid, grid.cell_to_world(*map(int, s)), grid.cell_to_world(*map(int, g)),
                               robot_radius_m=0.3, simplify=True)
    assert len(route.waypoints) == 2
    assert route.length_m == pytest.approx(0.25 * math.hypot(*(s - g)), rel=1e-12)


def test_the_turtlebot3_route_loses_its_zig_zag():
    route = gridnav.plan_world(gridnav.examples.path("turtlebot3_world/map.yaml"), (-2.0, -0.5), (1.5, 0.5),
                               robot_radius_m=0.2, simplify=True)
    assert route.waypoints.tolist() == [[-1.975, -0.475], [0.275, -0.325], [1.075, 0.525], [1.525, 0.525]]
    steps = np.diff(route.waypoints, axis=0)
    assert np.hypot(steps[:, 0], steps[:, 1]).min() > 0.4  # no 5 cm jog left


def test_a_segment_that_clips_the_robot_zone_is_not_taken():
    """With one obstacle on the straight line, the route bends around it at the radius."""
    blocked = np.zeros((5, 9), dtype=bool)
    blocked[2, 4] = True
    path = gridnav.plan(gridnav.Grid(blocked), (4, 0), (0, 8)).path
    assert shortcut_path(path, gridnav.Grid(blocked), blocked, 1.0).tolist() == [[4, 0], [0, 4], [0, 8]]
    # a point robot only has to miss the obstacle's square, so it turns later
    assert shortcut_path(path, gridnav.Grid(blocked), blocked, 0.0).tolist() == [[4, 0], [0, 5], [0, 8]]


@pytest.mark.parametrize("resolution, origin, decimals", [
    (0.05, (-10.0, -10.0), 3), (0.1, (0.0, 0.0), 2), (1.0, (0.0, 0.0), 1), (0.5, (10.0, 20.0), 2),
    (0.05, (-12.3456, 1.0), 4), (1 / 3, (0.0, 0.0), 9),
])
def test_waypoints_are_rounded_to_the_maps_precision(resolution, origin, decimals):
    grid = gridnav.Grid(np.zeros((40, 40), dtype=bool), resolution=resolution, origin=origin)
    assert world_decimals(grid) == decimals
    route = gridnav.plan_world(grid, grid.cell_to_world(39, 0), grid.cell_to_world(0, 39), robot_radius_m=0.0)
    exact = np.column_stack(grid.cell_to_world(route.result.path[:, 0], route.result.path[:, 1]))
    assert np.abs(route.waypoints - exact).max() <= 0.5 * 10.0 ** -decimals
    for x, y in route.waypoints.tolist():
        assert grid.world_to_cell(x, y) is not None  # each rounded waypoint is still in its own cell
        assert len(repr(x).split(".")[-1]) <= decimals and len(repr(y).split(".")[-1]) <= decimals
    cells = [grid.world_to_cell(x, y) for x, y in route.waypoints.tolist()]
    assert cells == [tuple(c) for c in route.result.path.tolist()]
