"""The replanning robot: local re-inflation equals a full one, plans are optimal, the policy decides as documented."""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridnav
from gridnav import Grid, PlanStatus
from gridnav.robot import ReplanPolicy, WorldReplanner, inflate

from oracle import check_path, distances_to


def assert_inflation_is_current(robot: WorldReplanner) -> None:
    """The planner's map is exactly the inflation of the robot's map, computed over the whole map."""
    full = inflate(robot.map, robot.robot_radius_m, **robot._inflation)
    planned = robot.planner
    assert np.array_equal(planned.blocked, full.blocked)
    free = ~full.blocked
    want = np.ones(full.shape) if full.cost is None else full.cost
    have = np.ones(full.shape) if planned.cost is None else planned.cost
    assert np.array_equal(have[free], want[free])


@st.composite
def worlds(draw):
    rows, cols = draw(st.integers(4, 40)), draw(st.integers(4, 40))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.05, 0.15]))
    cost = None if draw(st.booleans()) else 1.0 + rng.random((rows, cols))
    radius = draw(st.sampled_from([0.0, 0.1, 0.15, 0.25, 0.35]))
    inflation = draw(st.sampled_from([None, 0.3, 0.6]))
    steps = draw(st.lists(st.tuples(st.sampled_from(["points", "rays", "cells", "map"]), st.integers(0, 2**32 - 1)),
                          min_size=1, max_size=8))
    return blocked, cost, radius, inflation, steps


@settings(max_examples=120)
@given(worlds())
def test_local_reinflation_equals_inflating_the_whole_map(world):
    blocked, cost, radius, inflation, steps = world
    rows, cols = blocked.shape
    grid = Grid(blocked, cost, resolution=0.1, origin=(-1.0, 0.5))
    robot = WorldReplanner(grid, goal_xy=(-0.95, 0.55), robot_radius_m=radius, inflation_radius_m=inflation)
    assert_inflation_is_current(robot)
    for kind, seed in steps:
        rng = np.random.default_rng(seed)
        k = int(rng.integers(1, 12))
        xs = -1.0 + rng.uniform(-0.3, cols * 0.1 + 0.3, size=k)  # some off the map
        ys = 0.5 + rng.uniform(-0.3, rows * 0.1 + 0.3, size=k)
        if kind == "points":
            robot.sense(np.column_stack([xs, ys]))
        elif kind == "rays":
            origin = (-1.0 + rng.uniform(0, cols * 0.1), 0.5 + rng.uniform(0, rows * 0.1))
            robot.sense(np.column_stack([xs, ys]), origin_xy=origin, range_m=float(rng.choice([0.5, 2.0, 10.0])))
        elif kind == "cells":
            cells = np.column_stack([rng.integers(rows, size=k), rng.integers(cols, size=k)])
            robot.set_cells(cells, rng.random(k) < 0.5)
        else:
            new = robot.map.blocked.copy()
            new ^= rng.random((rows, cols)) < 0.1
            robot.update_map(new)
        assert_inflation_is_current(robot)


@pytest.mark.parametrize("seed", range(4))
def test_local_reinflation_across_tiles_and_their_borders(seed):
    """Changes spread over several 64x64 tiles, some on a tile border, re-inflated tile by tile."""
    rng = np.random.default_rng(seed)
    rows, cols = 150, 170
    cost = None if seed % 2 else 1.0 + rng.random((rows, cols))
    grid = Grid(rng.random((rows, cols)) < 0.05, cost, resolution=0.1)
    robot = WorldReplanner(grid, goal_xy=(0.05, 0.05), robot_radius_m=0.25, inflation_radius_m=0.6)
    for _ in range(4):
        cells = np.column_stack([rng.integers(rows, size=30), rng.integers(cols, size=30)])
        border = np.column_stack([rng.choice([63, 64, 127, 128], size=10), rng.integers(cols, size=10)])
        robot.set_cells(np.concatenate([cells, border, border[:, ::-1] % [rows, cols]]), rng.random(50) < 0.6)
        assert_inflation_is_current(robot)
        xy = np.column_stack([rng.uniform(0, cols * 0.1, size=40), rng.uniform(0, rows * 0.1, size=40)])
        robot.sense(xy, origin_xy=(cols * 0.05, rows * 0.05), range_m=6.0)
        assert_inflation_is_current(robot)


def test_ray_clearing_and_marking():
    robot = WorldReplanner(Grid(np.ones((5, 10), dtype=bool), resolution=1.0), goal_xy=(9.5, 2.5), robot_radius_m=0.0)
    changed = robot.sense([(7.5, 2.5)], origin_xy=(0.5, 2.5))
    row = robot.map.blocked[2]
    assert changed == 7 and row[:7].tolist() == [False] * 7 and row[7:].tolist() == [True] * 3
    # Beyond the range: clears up to the range, marks nothing.
    robot.sense([(9.5, 4.5)], origin_xy=(0.5, 4.5), range_m=3.0)
    assert robot.map.blocked[0].tolist() == [False] * 4 + [True] * 6
    # A mark wins over a clearing of the same reading; a point off the map marks nothing, its ray clears.
    assert robot.sense([(3.5, 2.5), (40.0, 2.5)], origin_xy=(0.5, 2.5)) == 4
    assert robot.map.blocked[2].tolist() == [False] * 3 + [True] + [False] * 6
    with pytest.raises(gridnav.OutOfBoundsError, match="origin"):
        robot.sense([(1.0, 1.0)], origin_xy=(-5.0, 0.0))
    with pytest.raises(gridnav.InvalidRequestError, match="finite"):
        robot.sense([(np.nan, 1.0)])


def test_the_robot_replans_when_its_path_is_blocked_and_keeps_the_optimum():
    rng = np.random.default_rng(4)
    blocked = rng.random((30, 40)) < 0.1
    blocked[15, :2] = blocked[15, -2:] = False
    grid = Grid(blocked, resolution=0.05)
    robot = WorldReplanner(grid, goal_xy=(39.5 * 0.05, (29 - 15 + 0.5) * 0.05), robot_radius_m=0.05,
                           policy=ReplanPolicy(margin=0.0))
    position = (0.5 * 0.05, (29 - 15 + 0.5) * 0.05)
    step = robot.plan(position)
    assert step.reason == "first plan" and step.switched and step
    for _ in range(25):
        if len(step.path) < 6:
            break
        ahead = step.path[4]
        robot.set_cells([ahead], True)
        moved = step.path[1]
        position = robot.grid.cell_to_world(*moved)
        step = robot.plan(position)
        assert step.reason == "path blocked" and step.replanned
        if not step:
            assert step.status is PlanStatus.NO_PATH
            break
        inflated = robot.grid
        check_path(inflated.blocked, step.path, tuple(moved), robot.goal_cell, 8, "never")
        optimum = distances_to(inflated.blocked, robot.goal_cell, 8, "never")[tuple(moved)]
        assert step.cost == pytest.approx(optimum, rel=1e-9)
        assert np.allclose(step.waypoints[0], position)


def _corridor_world(policy):
    """Two routes from west to east: a short one through a door at column 10, a long one around."""
    blocked = np.zeros((21, 21), dtype=bool)
    blocked[:, 10] = True
    blocked[20, 10] = False  # the long way round, at the bottom
    grid = Grid(blocked, resolution=1.0)
    robot = WorldReplanner(grid, goal_xy=(20.5, 10.5), robot_radius_m=0.0, policy=policy)
    return robot, (0.5, 10.5)


def test_hysteresis_a_new_path_must_be_better_by_the_margin():
    robot, start = _corridor_world(ReplanPolicy(margin=0.3))
    first = robot.plan(start)
    assert first.switched
    robot.set_cells([(10, 10)], False)  # a door opens: the path through it is 35 % shorter than the long way
    step = robot.plan(start)
    assert step.reason == "map changed" and step.replanned and step.switched
    assert step.cost < 0.7 * first.cost
    robot2, start2 = _corridor_world(ReplanPolicy(margin=0.5))
    before = robot2.plan(start2)
    robot2.set_cells([(10, 10)], False)
    kept = robot2.plan(start2)
    assert kept.replanned and not kept.switched and kept.path.tolist() == before.path.tolist()
    assert robot2.plan(start2).reason is None  # nothing changed since: no plan at all


def test_without_on_change_only_the_robots_own_path_matters():
    robot, start = _corridor_world(ReplanPolicy(on_change=False, cost_rise=0.2))
    first = robot.plan(start)
    robot.set_cells([(10, 10)], False)  # a shortcut opens: not looked for
    step = robot.plan(start)
    assert step.reason is None and not step.replanned and step.path.tolist() == first.path.tolist()
    # A cost rise below the threshold is tolerated, above it the robot plans again.
    cheap = robot.planner
    path = step.path
    cheap.update_costs(path[len(path) // 2][None], 2.0)  # one cell costs double: +1 step of ~40
    assert robot.plan(start).reason is None
    cheap.update_costs(path[1:len(path) // 2], 3.0)
    robot._changed = False
    step = robot.plan(start)
    assert step.reason == "cost rose" and step.replanned and step.switched  # through the opened door


def test_the_robot_off_its_path_plans_from_where_it_is():
    robot, start = _corridor_world(ReplanPolicy())
    robot.plan(start)
    step = robot.plan((5.5, 3.5))
    assert step.reason == "off the path" and step.switched and tuple(step.path[0]) == (17, 5)


def test_a_goal_that_cannot_be_reached_and_then_can():
    robot, start = _corridor_world(ReplanPolicy())
    robot.plan(start)
    robot.set_cells([(20, 10)], True)  # the only way is closed
    step = robot.plan(start)
    assert not step and step.status is PlanStatus.NO_PATH and step.reason == "path blocked" and not len(step.path)
    assert robot.plan(start).reason == "no path yet"
    robot.update_map(np.zeros((21, 21), dtype=bool))  # every wall gone
    step = robot.plan(start)
    assert step and step.switched and step.cost == 20.0


def test_new_goal_and_bad_input():
    robot, start = _corridor_world(ReplanPolicy())
    robot.plan(start)
    robot.set_goal((0.5, 0.5))
    step = robot.plan(start)
    assert step.reason == "first plan" and step.cost == 10.0
    with pytest.raises(gridnav.OutOfBoundsError, match="goal"):
        robot.set_goal((99.0, 0.5))
    with pytest.raises(gridnav.OutOfBoundsError, match="position"):
        robot.plan((-1.0, 0.5))
    with pytest.raises(gridnav.InvalidGridError, match="map's shape"):
        robot.update_map(np.zeros((3, 3), dtype=bool))
    with pytest.raises(gridnav.InvalidRequestError, match="no resolution"):
        WorldReplanner(Grid(np.zeros((3, 3), dtype=bool)), goal_xy=(0, 0), robot_radius_m=0.1)
    with pytest.raises(gridnav.InvalidRequestError, match="margin must be below 1"):
        ReplanPolicy(margin=1.0)
    with pytest.raises(gridnav.InvalidRequestError, match="cost_rise must be a finite fraction"):
        ReplanPolicy(cost_rise=-0.1)
    with pytest.raises(TypeError, match="ReplanPolicy"):
        WorldReplanner(Grid(np.zeros((3, 3), dtype=bool), resolution=1.0), goal_xy=(0.5, 0.5), robot_radius_m=0.0,
                       policy={"margin": 0.1})


def test_a_ros_map_drive(ros_dir):
    """The TurtleBot3 world: obstacles sensed on the way are inflated locally and the plans stay optimal."""
    robot = WorldReplanner(ros_dir / "turtlebot3_world" / "map.yaml", goal_xy=(1.5, 0.5), robot_radius_m=0.15,
                           inflation_radius_m=0.4)
    step = robot.plan((-2.0, -0.5))
    assert step
    rng = np.random.default_rng(2)
    for _ in range(6):
        ahead = step.waypoints[min(8, len(step.waypoints) - 1)]
        robot.sense(ahead + rng.normal(0, 0.03, size=(3, 2)))
        assert_inflation_is_current(robot)
        step = robot.plan(tuple(step.waypoints[min(2, len(step.waypoints) - 1)]))
        if not step:
            break
        fresh = gridnav.plan(robot.grid, tuple(step.path[0]), robot.goal_cell)
        assert step.cost == pytest.approx(fresh.cost, rel=1e-9) or not step.switched
