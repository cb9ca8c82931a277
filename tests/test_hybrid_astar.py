"""Hybrid A* (algorithm="hybrid_astar") against an independent validator (tests/pose_oracle.py, shapely) and OMPL.

Every path found is checked by the validator: footprints at every pose and between poses clear
of the blocked squares and inside the map, curvature at most 1 / R, never sideways, forward only
for Dubins, directions those of the motion, at most one cell apart, from the start pose exactly
to the goal pose exactly. Obstacle-free lengths are compared with OMPL's Reeds-Shepp and Dubins
optima. Bad input gets typed errors; an unreachable goal is NO_PATH with the search's counts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import gridnav
import gridnav.lattice
from gridnav import PlanStatus
from gridnav.errors import InvalidRequestError, InvalidTypeError, OutOfBoundsError, UnknownOptionError

from pose_oracle import blocked_squares, body, check_pose_path

RES = 0.05
CAR = gridnav.Vehicle(footprint=[(-0.1, -0.1), (0.2, -0.1), (0.2, 0.1), (-0.1, 0.1)], min_turning_radius=0.3,
                      motion="reeds_shepp")
DUBINS_CAR = gridnav.Vehicle(footprint=CAR.footprint, min_turning_radius=0.3, motion="dubins")
LIMIT = 6000  # expansions: the reference engine is slow; a search that hits it says LIMIT_REACHED


def free(grid, vehicle, pose) -> bool:
    """The validator's own answer: the footprint at ``pose`` clears every blocked square and the map's edge by
    1e-6 cells (the checker counts shapes within 1e-9 cells as touching: docs/kinematic.md)."""
    walls = blocked_squares(grid.blocked, grid.resolution, grid.origin or (0.0, 0.0))
    return walls.distance(body(vehicle, pose)) > 1e-6 * grid.resolution


def cusps(poses) -> int:
    """Changes between driving forward and in reverse, read off the poses: the sign of each step along the mean
    heading of its two poses."""
    poses = np.asarray(poses)
    step = np.diff(poses[:, :2], axis=0)
    mean = poses[:-1, 2] + np.remainder(np.diff(poses[:, 2]) + math.pi, 2 * math.pi) / 2 - math.pi / 2
    along = np.sign(step[:, 0] * np.cos(mean) + step[:, 1] * np.sin(mean))
    along = along[np.hypot(step[:, 0], step[:, 1]) > 0]
    return int(np.count_nonzero(along[1:] != along[:-1]))


def plan_checked(grid, start, goal, vehicle=CAR, **options):
    result = gridnav.plan(grid, start, goal, algorithm="hybrid_astar", vehicle=vehicle, max_expansions=LIMIT,
                          **options)
    if result:
        walked = check_pose_path(grid, vehicle, result.path, result.extras["directions"], start, goal,
                                 options.get("goal_tolerance"))
        assert result.length == pytest.approx(walked, rel=1e-9, abs=1e-12)
        assert result.turns == cusps(result.path)
        assert result.cost >= result.length * (1 - 1e-12)  # every penalty and cost factor is >= 1
        assert 1 <= result.expanded <= result.visited
    else:
        assert result.status in (PlanStatus.NO_PATH, PlanStatus.LIMIT_REACHED), result.status
        assert result.path_nodes == 0 and math.isnan(result.cost)
    return result


# ---------------------------------------------------------------- hand-made maps
def door_map():
    blocked = np.zeros((40, 60), dtype=bool)
    blocked[:, 30] = True
    blocked[16:24, 30] = False  # a 0.4 m door for a 0.2 m wide car
    return gridnav.Grid(blocked, resolution=RES, origin=(-1.0, 2.0))


def dead_end_map():
    # A corridor 0.4 m wide, closed on the right: the car drives in facing the closed end and must back out.
    blocked = np.zeros((40, 60), dtype=bool)
    blocked[12, 20:60] = True
    blocked[21, 20:60] = True
    blocked[12:22, 58:60] = True
    return gridnav.Grid(blocked, resolution=RES)


def test_through_a_narrow_door():
    grid = door_map()
    start, goal = (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0)
    result = plan_checked(grid, start, goal)
    assert result.status is PlanStatus.FOUND
    assert result.path[0].tolist() == list(start) and result.path[-1].tolist() == list(goal)


def test_out_of_a_dead_end_needs_reverse():
    grid = dead_end_map()
    start, goal = (2.5, 1.15, 0.0), (0.5, 1.15, 0.0)  # in the corridor facing its end; the goal behind
    assert free(grid, CAR, start) and free(grid, CAR, goal)
    result = plan_checked(grid, start, goal)
    assert result.status is PlanStatus.FOUND
    assert (np.asarray(result.extras["directions"]) == -1).any()
    assert result.to_dict()["turns"] == result.turns == 0  # straight out backwards: no change of direction


def test_goal_behind_the_start_dubins_drives_forward_only():
    grid = gridnav.Grid(np.zeros((40, 60), dtype=bool), resolution=RES)
    start, goal = (1.0, 1.0, 0.0), (0.6, 1.0, 0.0)
    result = plan_checked(grid, start, goal, vehicle=DUBINS_CAR)
    assert result.status is PlanStatus.FOUND and (np.asarray(result.extras["directions"]) == 1).all()
    assert result.turns == 0  # it turns round, but never changes direction
    assert result.length >= gridnav.kinematic.curves.dubins_length(start, goal, 0.3) - 1e-9


def test_goal_tolerance_ends_near_the_goal():
    grid = door_map()
    start, goal = (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0)
    result = plan_checked(grid, start, goal, goal_tolerance=(0.3, 0.5))
    assert result.status is PlanStatus.FOUND


# ---------------------------------------------------------------- hypothesis-made maps
@st.composite
def pose_problems(draw):
    rows, cols = 36, 48
    blocked = np.zeros((rows, cols), dtype=bool)
    kind = draw(st.sampled_from(["door", "dead_end", "behind"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "door":
        col = int(rng.integers(18, 30))
        blocked[:, col] = True
        low = int(rng.integers(4, rows - 14))
        blocked[low:low + int(rng.integers(7, 12)), col] = False
    elif kind == "dead_end":
        top = int(rng.integers(4, rows - 14))
        blocked[top, 16:] = True
        blocked[top + int(rng.integers(9, 12)), 16:] = True
        blocked[top:top + 12, -2:] = True
    blocked |= rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.01]))
    grid = gridnav.Grid(blocked, resolution=RES)
    w, h = cols * RES, rows * RES

    def pose():
        return (draw(st.floats(0.2, w - 0.2)), draw(st.floats(0.2, h - 0.2)), draw(st.floats(-math.pi, math.pi)))

    start = pose()
    goal = (start[0] - draw(st.floats(0.3, 0.6)) * math.cos(start[2]),
            start[1] - draw(st.floats(0.3, 0.6)) * math.sin(start[2]), start[2]) if kind == "behind" else pose()
    vehicle = draw(st.sampled_from([CAR, CAR, DUBINS_CAR]))
    return grid, vehicle, start, goal


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(pose_problems())
def test_every_path_on_made_maps_passes_the_validator(problem):
    grid, vehicle, start, goal = problem
    assume(0 <= goal[0] < 48 * RES and 0 <= goal[1] < 36 * RES)
    assume(free(grid, vehicle, start) and free(grid, vehicle, goal))
    plan_checked(grid, start, goal, vehicle=vehicle)


# ---------------------------------------------------------------- obstacle-free lengths against OMPL
@pytest.mark.parametrize("vehicle", [CAR, DUBINS_CAR], ids=["reeds_shepp", "dubins"])
def test_obstacle_free_lengths_against_the_ompl_optimum(vehicle):
    from test_curves import oracle

    kind = vehicle.motion
    grid = gridnav.Grid(np.zeros((120, 120), dtype=bool), resolution=RES)  # 6 x 6 m
    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(12):
        start = (3.0 + rng.uniform(-1, 1), 3.0 + rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi))
        goal = (3.0 + rng.uniform(-1, 1), 3.0 + rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi))
        result = plan_checked(grid, start, goal, vehicle=vehicle)
        assert result.status is PlanStatus.FOUND
        optimum = oracle(kind, vehicle.min_turning_radius).distance(start, goal)
        assert result.length >= optimum * (1 - 1e-9), (start, goal)
        ratios.append(result.length / optimum)
    assert np.mean(ratios) <= 1.03 and max(ratios) <= 1.10, ratios


# ---------------------------------------------------------------- bad input, unreachable goals
def test_bad_input_gets_typed_errors():
    grid = door_map()
    with pytest.raises(OutOfBoundsError, match="start"):
        gridnav.plan(grid, (9.0, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR)
    with pytest.raises(InvalidRequestError, match="goal yaw must be a finite"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, math.nan), algorithm="hybrid_astar", vehicle=CAR)
    with pytest.raises(InvalidRequestError, match="must be a pose"):
        gridnav.plan(grid, (-0.5, 3.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR)
    with pytest.raises(InvalidRequestError, match=r"Grid\(\.\.\., resolution=\.\.\.\)"):
        gridnav.plan(gridnav.Grid(np.zeros((5, 5), dtype=bool)), (1, 1, 0), (2, 2, 0), algorithm="hybrid_astar",
                     vehicle=CAR)
    with pytest.raises(InvalidRequestError, match="needs the robot: pass vehicle="):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar")
    with pytest.raises(InvalidTypeError, match="vehicle must be a gridnav.Vehicle"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=0.3)
    with pytest.raises(InvalidRequestError, match="heading_bins must be a whole number"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR, heading_bins=0)
    with pytest.raises(InvalidRequestError, match="goal_tolerance must be None"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR,
                     goal_tolerance=(0.1, -1))
    with pytest.raises(UnknownOptionError, match="unknown option 'vehicles'"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicles=CAR)
    with pytest.raises(InvalidRequestError, match="reads no neighborhood option"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR, neighborhood=8)
    with pytest.raises(InvalidRequestError, match="reads no vehicle option"):
        gridnav.plan(grid, (0, 0), (1, 1), vehicle=CAR)  # a grid planner refuses the kinematic family by name
    with pytest.raises(InvalidRequestError, match="cannot record a trace"):
        gridnav.plan(grid, (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR, trace=True)


def test_a_pose_inside_a_wall_is_blocked_and_says_which_part():
    grid = door_map()  # the wall is the cells of x in [0.5, 0.55) m
    start = (0.4, 3.4, 0.0)  # the nose at x = 0.6 m: inside the wall
    assert not free(grid, CAR, start)
    result = gridnav.plan(grid, start, (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR)
    assert result.status is PlanStatus.START_BLOCKED
    assert "footprint" in result.extras["blocked"] and "blocked cell" in result.extras["blocked"]
    result = gridnav.plan(grid, (-0.5, 3.0, 0.0), (-0.95, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR)
    assert result.status is PlanStatus.GOAL_BLOCKED and "map's edge" in result.extras["blocked"]


def test_an_unreachable_goal_is_no_path_with_counts():
    blocked = np.zeros((30, 40), dtype=bool)
    blocked[5:25, 25] = blocked[5:25, 38] = True
    blocked[5, 25:39] = blocked[24, 25:39] = True  # a closed box around the goal
    grid = gridnav.Grid(blocked, resolution=RES)
    result = plan_checked(grid, (0.4, 0.75, 0.0), (1.6, 0.75, 0.0))
    assert result.status is PlanStatus.NO_PATH and result.expanded >= 1 and result.visited >= 1


def test_a_dubins_car_facing_a_dead_end_cannot_turn_back():
    grid = dead_end_map()
    start, goal = (2.5, 1.15, 0.0), (0.5, 1.15, 0.0)
    result = plan_checked(grid, start, goal, vehicle=DUBINS_CAR)
    assert result.status is PlanStatus.NO_PATH and result.expanded >= 1


def test_a_planner_reuses_the_obstacle_heuristic_for_the_same_goal_cell():
    """A later query to the same goal cell gets the field its first query began, with the cells it settled; a
    query to another goal cell begins it again (a new generation of its stamps). The starts are below the
    door, so no query ends on the start's curve and every one asks the field."""
    from gridnav._kernels.fields import LF_GEN

    grid = door_map()
    planner = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=LIMIT)
    assert planner.plan((-0.5, 2.3, 0.0), (1.5, 3.0, 0.0)).expanded > 1
    (field,) = planner._impl._fields
    generation, settled = int(field._state[LF_GEN]), field.settled
    assert field.source == planner._impl.bin_of((1.5, 3.0, 0.0))[:2] and settled > 0
    assert planner.plan((-0.6, 2.2, 0.3), (1.5, 3.0, 0.2)).expanded > 1
    assert planner._impl._fields == [field] and int(field._state[LF_GEN]) == generation
    assert field.settled >= settled
    planner.plan((-0.5, 2.3, 0.0), (1.0, 3.0, 0.0))
    assert planner._impl._fields == [field] and int(field._state[LF_GEN]) == generation + 1


def test_a_query_that_ends_on_the_start_s_curve_never_asks_the_obstacle_field():
    """Through the door in a straight line: the start's curve is free, so the search ends at its first
    expansion without the field settling a cell (it used to settle the map out to the start first), with the
    answer of the search that asks first (the whole map's field)."""
    grid = door_map()
    start, goal = (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0)
    for backend in ("python", "numba"):
        planner = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=LIMIT, backend=backend)
        result = planner.plan(start, goal)
        assert result.found and (result.expanded, result.visited) == (1, 1)
        assert [f.settled for f in planner._impl._fields] == [0]
        whole = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=LIMIT, backend=backend)
        whole._impl._take_field = lambda goal_cell, impl=whole._impl: whole_map_field(impl, goal_cell)
        assert same_result(result, whole.plan(start, goal))


# ---------------------------------------------------------------- the conformance suite's pose checks
@st.composite
def conformance_problems(draw, spec):
    grid, vehicle, start, goal = draw(pose_problems())
    return grid, start, goal, {"algorithm": spec.name, "vehicle": vehicle, "max_expansions": LIMIT}


def check_pose_conformance(spec, backend, problem):
    grid, start, goal, options = problem
    vehicle = options["vehicle"]
    ox, oy = grid.origin or (0.0, 0.0)
    off = not (ox <= goal[0] < ox + grid.cols * RES and oy <= goal[1] < oy + grid.rows * RES)
    if off:
        with pytest.raises(OutOfBoundsError):
            gridnav.plan(grid, start, goal, backend=backend, **options)
        return None
    result = gridnav.plan(grid, start, goal, backend=backend, **options)
    assert result.algorithm == spec.name and result.backend == backend
    if not free(grid, vehicle, start) or not free(grid, vehicle, goal):
        return result  # touching within 1e-9 cells may go either way; clearly free ends are checked below
    if result:
        walked = check_pose_path(grid, vehicle, result.path, result.extras["directions"], start, goal)
        assert result.length == pytest.approx(walked, rel=1e-9, abs=1e-12)
        assert 1 <= result.expanded <= result.visited
        if vehicle.change_penalty == 0 and grid.cost is None:
            assert result.cost == pytest.approx(nav2_cost(vehicle, result.path, result.extras["directions"]),
                                                rel=1e-9)
    else:
        assert result.status in (PlanStatus.NO_PATH, PlanStatus.LIMIT_REACHED)
        assert result.expanded >= 1 and result.visited >= 1
        # The first expansion tries the obstacle-free curve to the goal: when the validator finds it free, a
        # path exists and the search must have found one.
        assert not curve_is_free(grid, vehicle, start, goal), "a free curve to the goal was missed"
    return result


def nav2_cost(vehicle, poses, directions) -> float:
    """Nav2's traversal cost restated on a grid without costs and without a change penalty: each step's arc
    length, times non_straight_penalty when it turns, times reverse_penalty backwards."""
    cost = 0.0
    for i in range(len(poses) - 1):
        a, b = poses[i], poses[i + 1]
        turn = math.remainder(b[2] - a[2], 2 * math.pi)
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        arc = chord if abs(turn) < 1e-12 else chord * (abs(turn) / 2) / math.sin(abs(turn) / 2)
        cost += arc * (vehicle.non_straight_penalty if abs(turn) >= 1e-12 else 1.0) * (
            vehicle.reverse_penalty if directions[i + 1] < 0 else 1.0)
    return cost


def curve_is_free(grid, vehicle, start, goal) -> bool:
    """Whether the shortest obstacle-free curve (gridnav's curves, tested against OMPL) clears every wall by
    the step rule's margin at poses a tenth of a cell apart, by the validator's shapely geometry. The search
    samples the curve a cell apart and grows each step's ends by half what a body point travels in it,
    ``(s + rho * |dtheta|) / 2`` with ``s <= res`` and ``|dtheta| <= res / R``: the margin bounds that."""
    res = grid.resolution
    margin = (res + vehicle.circumscribed_radius * res / vehicle.min_turning_radius) / 2 + 1e-6 * res
    from gridnav.kinematic import curves

    make = curves.reeds_shepp_path if vehicle.reverses else curves.dubins_path
    poses, _ = make(start, goal, vehicle.min_turning_radius).sample(grid.resolution / 10)
    walls = blocked_squares(grid.blocked, grid.resolution, grid.origin or (0.0, 0.0))
    return all(walls.distance(body(vehicle, p)) > margin for p in poses)


# A problem with a path (the door), for the conformance suite's deliberate bugs.
SAMPLE_PROBLEM = (door_map(), (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), {"algorithm": "hybrid_astar", "vehicle": CAR})


def sample_problem(spec):
    """A problem with a path (the conformance suite's deliberate-bug test)."""
    return SAMPLE_PROBLEM


@pytest.mark.parametrize("motion", ["reeds_shepp", "dubins"])
@pytest.mark.parametrize("yaw", [1.818492177152924e-155, 1e-10, -1e-10])
def test_a_goal_that_is_the_start_but_for_the_last_bits_of_its_yaw_is_still_the_path_s_end(motion, yaw):
    """A conformance example: yaw 1.8e-155 against 0 is a curve of no length; the path was the start alone,
    so it did not end on the goal pose. It is the start, then the goal: the same pose to the curves'
    precision (docs/kinematic.md), which the validator takes at the path's end and nowhere else."""
    vehicle = gridnav.Vehicle(footprint=[(-0.1, -0.1), (0.2, -0.1), (0.2, 0.1), (-0.1, 0.1)], min_turning_radius=0.3,
                              motion=motion)
    grid = gridnav.Grid(np.zeros((36, 48), dtype=bool), resolution=0.05)
    start, goal = (1.0, 1.0, yaw), (1.0, 1.0, 0.0)
    result = gridnav.plan(grid, start, goal, algorithm="hybrid_astar", vehicle=vehicle)
    assert result.found and result.path.tolist() == [list(start), list(goal)]
    check_pose_path(grid, vehicle, result.path, result.extras["directions"], start, goal)


@pytest.mark.parametrize("motion", ["reeds_shepp", "dubins"])
def test_goals_a_few_ulps_and_nanoradians_from_the_start_give_paths_the_validator_passes(motion):
    """Conformance draws: goals within units in the last place of the start's position and 2e-10 to 1e-8 rad of its
    heading. Their curves are tiny manoeuvres (Reeds-Shepp) or a loop (Dubins) whose steps of 1e-10 m the poses
    give only to their rounding, and whose end is snapped to the goal; the validator allows exactly that (once it
    read a rounding of 4e-6 rad in a 6e-11 m step as driving sideways). Every path found passes it."""
    vehicle = gridnav.Vehicle(footprint=CAR.footprint, min_turning_radius=0.3, motion=motion)
    grid = gridnav.Grid(np.zeros((36, 48), dtype=bool), resolution=RES)
    found = 0
    for x, y in [(0.3, 0.3), (1.0, 1.0), (0.6, 0.45)]:
        for turn in [1e-9, -1e-9, 2e-10, 1e-8]:
            for ulps in [0, 1, 2, -1]:
                for yaw in [0.0, 1.0, -2.5]:
                    gx = x
                    for _ in range(abs(ulps)):
                        gx = float(np.nextafter(gx, math.inf if ulps > 0 else -math.inf))
                    start, goal = (x, y, yaw), (gx, y, yaw + turn)
                    result = gridnav.plan(grid, start, goal, algorithm="hybrid_astar", vehicle=vehicle,
                                          max_expansions=3000)
                    if result:
                        found += 1
                        check_pose_path(grid, vehicle, result.path, result.extras["directions"], start, goal)
    assert found >= 48


# ---------------------------------------------------------------- the compiled engine against the reference
DISC = gridnav.Vehicle(radius=0.09, min_turning_radius=0.3, motion="reeds_shepp")
DUBINS_DISC = gridnav.Vehicle(radius=0.09, min_turning_radius=0.3, motion="dubins")


def jit_disabled() -> bool:
    from numba import config

    return bool(config.DISABLE_JIT)


@st.composite
def kernel_problems(draw, spec):
    """The conformance suite's problems with any vehicle (polygon or disc, Reeds-Shepp or Dubins), a goal
    tolerance or none, and a limit on expansions from none to one (interpreted kernels: a few hundred)."""
    grid, _, start, goal = draw(pose_problems())
    vehicle = draw(st.sampled_from([CAR, DUBINS_CAR, DISC, DUBINS_DISC]))
    options = {"algorithm": spec.name, "vehicle": vehicle,
               "max_expansions": draw(st.sampled_from([300 if jit_disabled() else LIMIT, 40, 1, 0]))}
    tolerance = draw(st.sampled_from([None, None, (0.1, 0.3), (0.5, math.pi)]))
    if tolerance is not None:
        options["goal_tolerance"] = tolerance
    if draw(st.booleans()):
        options["heading_bins"] = draw(st.sampled_from([16, 72]))
    return grid, start, goal, options


def check_pose_kernel_matches_reference(problem) -> None:
    """The compiled engine's result is the reference's: status, counts, every pose and direction to the
    last bit, cost and length; and its path passes the validator."""
    grid, start, goal, options = problem
    ox, oy = grid.origin or (0.0, 0.0)
    if not (ox <= goal[0] < ox + grid.cols * grid.resolution and oy <= goal[1] < oy + grid.rows * grid.resolution):
        return
    fast = gridnav.plan(grid, start, goal, backend="numba", **options)
    slow = gridnav.plan(grid, start, goal, backend="python", **options)
    assert (fast.backend, slow.backend) == ("numba", "python")
    assert (fast.status, fast.expanded, fast.visited) == (slow.status, slow.expanded, slow.visited)
    assert fast.path.tolist() == slow.path.tolist()
    if slow:
        assert (fast.cost, fast.length) == (slow.cost, slow.length)
        assert fast.extras["directions"].tolist() == slow.extras["directions"].tolist()
        assert fast.extras["heading_bins"] == slow.extras["heading_bins"]
        if free(grid, options["vehicle"], start) and free(grid, options["vehicle"], goal):
            check_pose_path(grid, options["vehicle"], fast.path, fast.extras["directions"], start, goal,
                            options.get("goal_tolerance"))


# The benchmark's robot (bench/hybrid_astar.py): 0.5 x 0.3 m, base_link at the centre.
TURTLEBOT_CAR = gridnav.Vehicle(footprint=[(-0.25, -0.15), (0.25, -0.15), (0.25, 0.15), (-0.25, 0.15)],
                                min_turning_radius=0.5, motion="reeds_shepp")


def free_pose_pairs(grid, vehicle, count, seed, least=2.0, most=10.0):
    """Random pose pairs ``least``..``most`` metres apart whose footprints the validator finds free."""
    rng = np.random.default_rng(seed)
    ox, oy = grid.origin
    width, height = grid.cols * grid.resolution, grid.rows * grid.resolution
    pairs = []
    while len(pairs) < count:
        a = (ox + rng.uniform(0, width), oy + rng.uniform(0, height), rng.uniform(-math.pi, math.pi))
        b = (ox + rng.uniform(0, width), oy + rng.uniform(0, height), rng.uniform(-math.pi, math.pi))
        if least <= math.dist(a[:2], b[:2]) <= most and free(grid, vehicle, a) and free(grid, vehicle, b):
            pairs.append((a, b))
    return pairs


@pytest.mark.slow
def test_the_nav2_depot_map_every_path_passes_the_validator():
    from conftest import ros_map

    grid = gridnav.load_map(ros_map("nav2_depot/depot.yaml"))
    found = 0
    for start, goal in free_pose_pairs(grid, TURTLEBOT_CAR, 10, seed=11, least=1.0, most=4.0):
        result = plan_checked(grid, start, goal, vehicle=TURTLEBOT_CAR)
        found += bool(result)
    assert found >= 7, found  # most of these short queries are solved within LIMIT expansions: the check is not vacuous


def blind_corridor():
    """A corridor 0.4 m wide (y 0.95-1.35 m) from x = 1.0 m to its closed end at x = 2.9 m, open space to its left."""
    blocked = np.zeros((40, 60), dtype=bool)
    blocked[12, 20:60] = True
    blocked[21, 20:60] = True
    blocked[12:22, 58:60] = True
    return gridnav.Grid(blocked, resolution=RES)


def test_a_dubins_car_cannot_park_nose_out_in_a_dead_end_and_reeds_shepp_backs_in():
    """The goal lies deep in the dead end with its back to the closed end's wall, facing the way out. A car that
    only drives forward enters nose first and cannot turn in 0.4 m: a clear status, never a path through a wall.
    Reeds-Shepp reverses in."""
    grid = blind_corridor()
    start, goal = (0.4, 1.15, 0.0), (2.5, 1.15, math.pi)
    assert free(grid, CAR, start) and free(grid, CAR, goal)
    # Driving forward into the goal at heading pi, the car comes from the closed end: it must have turned from
    # heading 0 (the way in) to pi inside the corridor. A curve of curvature at most 1 / R that turns by pi spans
    # 2 R = 0.6 m across its initial heading, and in the corridor the reference point keeps to a band at most 0.2 m
    # wide (the body is at least 0.2 m across in every direction).
    result = plan_checked(grid, start, goal, vehicle=DUBINS_CAR)
    assert result.status in (PlanStatus.NO_PATH, PlanStatus.LIMIT_REACHED), result.status
    assert result.path_nodes == 0 and result.expanded >= 1 and result.visited >= 1
    backed = plan_checked(grid, start, goal, vehicle=CAR)
    assert backed.status is PlanStatus.FOUND
    assert np.asarray(backed.extras["directions"])[-1] == -1  # it arrives in reverse
    assert backed.extras["directions"][0] == 1 and backed.turns >= 1  # after driving in: a cusp at least


def test_driving_straight_along_a_wall_one_centimetre_away_is_found():
    """The car 1 cm from a wall (y >= 1 m blocked), the goal 2.5 m straight ahead: the straight keeps the 1 cm all
    along (the validator passes it sampled every centimetre, and at that spacing the contract's step rule grows each
    end by 5 mm only). The search cut its primitives into one-cell steps, each grown by 2.5 cm, found no successor
    of the start and answered NO_PATH after one expansion (found with bench/hybrid_astar.py: a start 1.5 cm from a
    wall on AR0011SR that pathplanning solved); a step refused at its start is now checked in pieces."""
    blocked = np.zeros((40, 80), dtype=bool)
    blocked[:20] = True
    grid = gridnav.Grid(blocked, resolution=RES)
    y = 1.0 - 0.15 - 0.01
    start, goal = (0.5, y, 0.0), (3.0, y, 0.0)
    straight = np.array([(0.5 + 0.01 * i, y, 0.0) for i in range(251)])
    check_pose_path(grid, TURTLEBOT_CAR, straight, np.ones(251, dtype=np.int8), start, goal)
    result = plan_checked(grid, start, goal, vehicle=TURTLEBOT_CAR)
    assert result.status is PlanStatus.FOUND, (result.status, result.expanded)


@pytest.mark.parametrize("motion", ["reeds_shepp", "dubins"])
def test_parking_nose_first_five_millimetres_from_a_wall_is_found(motion):
    """The goal faces a wall (y >= 3 m blocked) with the car's nose 5 mm from it, the start 1.5 m back facing it:
    the straight in is free (the validator passes it sampled every centimetre), but its last one-cell step grown
    by 2.5 cm at the goal touches the wall, so the curve was refused (but by the luck of a last step under 1 cm) and
    no primitive can end there exactly: the curve's last step is cut in pieces when refused."""
    blocked = np.zeros((80, 80), dtype=bool)
    blocked[:20] = True
    grid = gridnav.Grid(blocked, resolution=RES)
    vehicle = gridnav.Vehicle(footprint=TURTLEBOT_CAR.footprint, min_turning_radius=0.5, motion=motion)
    goal = (2.0, 3.0 - 0.25 - 0.005, math.pi / 2)
    start = (2.0, goal[1] - 1.5, math.pi / 2)
    result = plan_checked(grid, start, goal, vehicle=vehicle)
    assert result.status is PlanStatus.FOUND, (result.status, result.expanded)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cells=st.lists(st.tuples(st.integers(0, 11), st.integers(0, 11)), min_size=1, max_size=10),
       x=st.floats(0.1, 0.5), y=st.floats(0.1, 0.5), yaw=st.floats(-math.pi, math.pi),
       motion=st.sampled_from(["reeds_shepp", "dubins"]),
       footprint=st.sampled_from([[(-0.06, -0.04), (0.08, -0.04), (0.08, 0.04), (-0.06, 0.04)],
                                  [(-0.16, -0.01), (0.16, -0.01), (0.16, 0.01), (-0.16, 0.01)]]))
def test_every_successor_near_walls_is_free_by_the_validator(cells, x, y, yaw, motion, footprint):
    """Poses among scattered blocked cells, many within a step's margin of one: every primitive the search takes
    from them (cut in halves where the step rule refuses it whole) keeps the body clear of every blocked square,
    checked by the validator, not the library's geometry."""
    from gridnav.kinematic.hybrid_astar import HybridAStar
    from gridnav.registry import resolve

    blocked = np.zeros((12, 12), dtype=bool)
    for r, c in cells:
        blocked[r, c] = True
    grid = gridnav.Grid(blocked, resolution=RES)
    vehicle = gridnav.Vehicle(footprint=footprint, min_turning_radius=0.2, motion=motion)  # a bar sweeps far
    pose = (x, y, yaw)
    walls = blocked_squares(blocked, RES, (0.0, 0.0))
    assume(not walls.intersects(body(vehicle, pose)))
    _, options = resolve(algorithm="hybrid_astar", vehicle=vehicle)
    for _, end, poses, direction, _ in HybridAStar(grid, options).successors(pose):
        path = np.vstack([pose, poses])
        check_pose_path(grid, vehicle, path, np.full(len(path), direction), pose, tuple(path[-1]), walls=walls)


@pytest.mark.kernel
@pytest.mark.parametrize("vehicle", [
    TURTLEBOT_CAR,
    gridnav.Vehicle(footprint=TURTLEBOT_CAR.footprint, min_turning_radius=0.5, motion="dubins"),
    gridnav.Vehicle(radius=0.2, min_turning_radius=0.5, motion="reeds_shepp"),
], ids=["reeds_shepp", "dubins", "disc"])
def test_the_kernel_is_the_reference_on_the_turtlebot3_world_map(vehicle):
    """The shipped ROS map (its unknown cells blocked), pose pairs 2 to 10 m apart: the same search to the
    last bit, with and without a goal tolerance; every path the kernel finds passes the validator."""
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    count, limit = (2, 200) if jit_disabled() else (5, 4000)
    found = 0
    for i, (start, goal) in enumerate(free_pose_pairs(grid, vehicle, count, seed=3)):
        options = {"algorithm": "hybrid_astar", "vehicle": vehicle, "max_expansions": limit}
        if i % 2:
            options["goal_tolerance"] = (0.2, 0.4)
        check_pose_kernel_matches_reference((grid, start, goal, options))
        found += gridnav.plan(grid, start, goal, **options).found
    assert found >= 1 or jit_disabled()  # the searches reach the goal, not just agree on failing


def whole_map_field(impl, goal_cell):
    """The obstacle field as planners computed it before it was lazy: :func:`gridnav.distance_field` over the
    whole map (its blocked cells, 8 neighbours, no corner cut) from ``goal_cell``, held in a lazy field's
    arrays with every cell settled, so the heuristic only reads it."""
    from gridnav._kernels.fields import LF_EXHAUSTED, LF_GEN, LazyField

    blocked = gridnav.Grid(impl.grid.blocked)
    whole = gridnav.distance_field(blocked, goal_cell, neighborhood=8, corner_cutting="never")
    field = LazyField.for_grid(blocked)
    field.start(goal_cell)
    rows, cols = whole.shape
    field._stamp.reshape(rows + 2, cols + 2)[1:-1, 1:-1] = 2 * field._state[LF_GEN] + 1
    field._dist.reshape(rows + 2, cols + 2)[1:-1, 1:-1] = whole
    field._state[LF_EXHAUSTED] = 1
    return field


def same_result(a, b) -> bool:
    return ((a.status, a.expanded, a.visited, a.path.tolist()) == (b.status, b.expanded, b.visited, b.path.tolist())
            and (not a.found or (a.cost, a.length, a.extras["directions"].tolist())
                 == (b.cost, b.length, b.extras["directions"].tolist())))


@pytest.mark.kernel
@pytest.mark.parametrize("backend", ["numba", "python"])
@pytest.mark.parametrize("motion", ["reeds_shepp", "dubins"])
def test_the_lazy_obstacle_field_leaves_every_answer_as_the_whole_map_field_gave_it(backend, motion):
    """On the TurtleBot3 world, queries one after another on one planner (goal cells repeated, so fields are
    reused): status, counts, poses, cost and length are those of the search with the whole map's field."""
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    vehicle = gridnav.Vehicle(footprint=TURTLEBOT_CAR.footprint, min_turning_radius=0.5, motion=motion)
    count, limit = (2, 150) if jit_disabled() else (6, 3000)
    pairs = free_pose_pairs(grid, vehicle, count, seed=21)
    pairs += [(pairs[1][1], pairs[0][1]), (pairs[0][0], (pairs[0][1][0] + 0.01, pairs[0][1][1], 1.0))]
    options = {"algorithm": "hybrid_astar", "vehicle": vehicle, "max_expansions": limit, "backend": backend}
    lazy, whole = gridnav.Planner(grid, **options), gridnav.Planner(grid, **options)
    whole._impl._take_field = lambda goal_cell: whole_map_field(whole._impl, goal_cell)
    found = 0
    for start, goal in pairs:
        a, b = lazy.plan(start, goal), whole.plan(start, goal)
        assert same_result(a, b), (start, goal)
        found += a.found
    assert found >= 1
    assert len(lazy._impl._fields) == 1 and lazy._impl._fields[0].settled < grid.free_count


@pytest.mark.kernel
def test_the_lazy_obstacle_field_leaves_every_lattice_answer_as_the_whole_map_field_gave_it():
    """The state lattice (Nav2's diff set, reversing) on the TurtleBot3 world, as the test above."""
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    cs = gridnav.lattice.load_control_set(gridnav.examples.path("nav2_lattice/diff_0.5m_5cm.json"))
    vehicle = gridnav.Vehicle(footprint=TURTLEBOT_CAR.footprint, control_set=cs)
    count, limit = (1, 100) if jit_disabled() else (4, 1500)
    pairs = free_pose_pairs(grid, vehicle, count, seed=22)
    options = {"algorithm": "state_lattice", "vehicle": vehicle, "max_expansions": limit, "allow_reverse": True}
    lazy, whole = gridnav.Planner(grid, **options), gridnav.Planner(grid, **options)
    whole._impl._take_field = lambda goal_cell: whole_map_field(whole._impl, goal_cell)
    found = 0
    for start, goal in pairs + pairs[:1]:
        a, b = lazy.plan(start, goal), whole.plan(start, goal)
        assert same_result(a, b), (start, goal)
        found += a.found
    assert found >= 1 or jit_disabled()


@pytest.mark.kernel
def test_a_planner_on_the_kernel_reuses_its_workspace_and_field_and_agrees_query_after_query():
    """Queries on one Planner share a workspace (nodes of the last query left behind in it) and the
    obstacle field of a goal cell: each answer is still the reference's, and a fresh planner's."""
    grid = door_map()
    fast = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=2000, backend="numba")
    slow = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=2000, backend="python")
    queries = [((-0.5, 3.0, 0.0), (1.5, 3.0, 0.0)), ((-0.5, 3.0, 0.0), (1.5, 3.0, 0.0)),
               ((-0.6, 2.9, 2.0), (1.6, 3.1, -2.5)), ((1.5, 2.5, math.pi), (-0.5, 3.0, 0.0)),
               ((-0.5, 3.0, 0.0), (1.5, 3.0, 0.0))]
    for start, goal in queries:
        a, b = fast.plan(start, goal), slow.plan(start, goal)
        assert (a.status, a.expanded, a.visited, a.cost) == (b.status, b.expanded, b.visited, b.cost)
        assert a.path.tolist() == b.path.tolist() and a.found
    assert fast._impl.workspace_count == 1


@pytest.mark.kernel
def test_the_kernel_grows_its_node_arrays_and_heap_and_resumes_on_a_time_limit(monkeypatch):
    """Arrays far too small to start with, and the clock read after every expansion: the same answer."""
    from gridnav.kinematic import hybrid_astar_kernel as kernel

    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    (start, goal), = free_pose_pairs(grid, TURTLEBOT_CAR, 1, seed=11, least=3.0)
    limit = 150 if jit_disabled() else 3000
    options = {"algorithm": "hybrid_astar", "vehicle": TURTLEBOT_CAR, "max_expansions": limit}
    expected = gridnav.plan(grid, start, goal, backend="python", **options)
    assert expected.expanded > 20
    monkeypatch.setattr(kernel, "INITIAL_NODES", 8)
    monkeypatch.setattr(kernel, "CHUNK_EXPANSIONS", 1)
    result = gridnav.plan(grid, start, goal, backend="numba", time_limit_s=1e9, **options)
    assert (result.status, result.expanded, result.visited) == (expected.status, expected.expanded, expected.visited)
    assert result.path.tolist() == expected.path.tolist()
    assert result.visited > 8 and (not expected or result.cost == expected.cost)  # the nodes grew
    stopped = gridnav.plan(grid, start, goal, backend="numba", time_limit_s=0.0, **options)
    assert stopped.status is PlanStatus.LIMIT_REACHED and stopped.expanded == 0 and stopped.visited == 1


def test_backend_auto_runs_the_kernel_where_numba_imports():
    result = gridnav.plan(door_map(), (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0), algorithm="hybrid_astar", vehicle=CAR)
    assert result.backend == "numba" and result.found


@pytest.mark.kernel
def test_threads_sharing_a_kernel_planner_answer_as_the_reference_alone():
    """plan_many on two threads: each query gets a workspace of its own; every answer is the reference's."""
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    pairs = free_pose_pairs(grid, TURTLEBOT_CAR, 4 if jit_disabled() else 8, seed=5)
    options = {"algorithm": "hybrid_astar", "vehicle": TURTLEBOT_CAR, "max_expansions": 100 if jit_disabled() else 1500}
    shared = gridnav.Planner(grid, backend="numba", **options)
    alone = gridnav.Planner(grid, backend="python", **options)
    for result, (start, goal) in zip(shared.plan_many(pairs, threads=2), pairs):
        expected = alone.plan(start, goal)
        assert (result.status, result.expanded, result.visited) == (expected.status, expected.expanded,
                                                                    expected.visited)
        assert result.path.tolist() == expected.path.tolist()


def test_a_query_never_takes_the_obstacle_field_of_another_goal_cell_when_queries_interleave():
    """Threads share a planner's obstacle fields, which every query's heuristic settles further. One query
    takes the field of its goal cell and, before it reads it, another plans to another goal cell: each must
    still search with its own goal's field (a planner once cached one field and its goal cell in two
    attributes, so the first query took the second's field; a lazy field shared by both would be begun
    again at the other goal under the first query), and a later query of the first goal cell must get
    that goal's field again."""
    from gridnav.kinematic.hybrid_astar import HybridAStar
    from gridnav.registry import resolve

    grid = door_map()
    _, options = resolve(algorithm="hybrid_astar", vehicle=CAR, max_expansions=3000)
    start, goal, other = (1.5, 2.4, math.pi / 2), (-0.5, 3.0, math.pi), (1.2, 3.5, 0.0)

    class Interleaved(HybridAStar):
        armed = False

        def _take_field(self, goal_cell):
            field = super()._take_field(goal_cell)
            if type(self).armed:
                type(self).armed = False  # once: the other query runs between the taking and the reading
                self.search(start, other, False)
            return field

    expected = HybridAStar(grid, options).search(start, goal, False)
    assert expected.found and expected.expanded > 1
    planner = Interleaved(grid, options)
    Interleaved.armed = True
    for _ in range(2):  # the query that was interleaved, then one that takes a field the two left idle
        result = planner.search(start, goal, False)
        assert (result.status, result.expanded, result.visited) == (expected.status, expected.expanded,
                                                                    expected.visited)
        assert result.path.tolist() == expected.path.tolist()
    assert not Interleaved.armed
    assert sorted(f.source for f in planner._fields) == sorted([planner.bin_of(goal)[:2], planner.bin_of(other)[:2]])


@pytest.mark.kernel
def test_an_int64_bin_index_gives_the_same_answers(monkeypatch):
    """Maps of more than 2**31 - 1 bins (cells times heading bins) index their nodes with int64; forced here."""
    from gridnav.kinematic import hybrid_astar_kernel as kernel

    monkeypatch.setattr(kernel, "INT32_BINS", 0)
    grid = door_map()
    fast = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=2000, backend="numba")
    slow = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=CAR, max_expansions=2000, backend="python")
    assert fast._impl.workspace.index.dtype == np.int64
    for start, goal in [((1.5, 2.4, math.pi / 2), (-0.5, 3.0, math.pi)), ((-0.5, 3.0, 0.0), (1.5, 3.0, 0.0))]:
        a, b = fast.plan(start, goal), slow.plan(start, goal)
        assert (a.status, a.expanded, a.visited, a.path.tolist()) == (b.status, b.expanded, b.visited,
                                                                      b.path.tolist())
        assert a.found and a.cost == b.cost
