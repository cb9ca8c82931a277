"""The state lattice (algorithm="state_lattice") against the independent validator (tests/pose_oracle.py).

Every path found is checked by shapely footprints at and between its poses (swept through turns in
place), with its motion model's rules: curvature only for ackermann, turns in place only for diff and
omni, slides only for omni, reverse only with allow_reverse. Nav2's own sample control sets (the shipped
diff set, and the ackermann, diff and omni sets of ../shared/data/nav2_lattice) plan on the shipped ROS
map; hypothesis makes corridors just wider than the body that end in a dead end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gridnav
import gridnav.lattice
from gridnav import PlanStatus
from gridnav.errors import InvalidRequestError, InvalidTypeError

from conftest import require_shared_data
from pose_oracle import blocked_squares, body, check_pose_path

RES = 0.05
BODY = [(-0.1, -0.06), (0.1, -0.06), (0.1, 0.06), (-0.1, 0.06)]  # circumscribed radius 0.117 m
LIMIT = 4000  # expansions: the reference engine is slow; a search that hits it says LIMIT_REACHED
DIFF = gridnav.lattice.load_control_set(gridnav.examples.path("nav2_lattice/diff_0.5m_5cm.json"))


def shared_set(model: str):
    return gridnav.lattice.load_control_set(
        require_shared_data("nav2_lattice", "0.5m_turning_radius", model, "output.json"))


def rules(cs, allow_reverse: bool) -> dict:
    """The validator's rules for a control set's motion model."""
    model = cs.motion_model
    return dict(radius=cs.turning_radius if model == "ackermann" else None, reverses=allow_reverse,
                turn_in_place=model != "ackermann", sideways=model == "omni", max_step=math.sqrt(2) * RES,
                curvature_slack=2e-3, junctions=True)


def snapped(cs, yaw: float) -> float:
    """The lattice heading nearest ``yaw``, found here by brute force."""
    return min(cs.heading_angles, key=lambda h: abs(math.remainder(h - yaw, 2 * math.pi)))


def free(grid, vehicle, pose) -> bool:
    """The validator's own answer: the footprint at ``pose`` clears every blocked square and the map's edge by
    1e-6 cells (the checker counts shapes within 1e-9 cells as touching: docs/kinematic.md)."""
    walls = blocked_squares(grid.blocked, grid.resolution, grid.origin or (0.0, 0.0))
    return walls.distance(body(vehicle, pose)) > 1e-6 * grid.resolution


def plan_checked(grid, start, goal, cs, allow_reverse=False, footprint=BODY, **options):
    vehicle = gridnav.Vehicle(footprint=footprint, control_set=cs)
    result = gridnav.plan(grid, start, goal, algorithm="state_lattice", vehicle=vehicle, allow_reverse=allow_reverse,
                          max_expansions=LIMIT, backend="python", **options)
    if result:
        first = (start[0], start[1], snapped(cs, start[2]))
        assert result.extras["start_yaw"] == first[2]
        walked = check_pose_path(grid, vehicle, result.path, result.extras["directions"], first, goal,
                                 options.get("goal_tolerance"), **rules(cs, allow_reverse))
        assert walked > 0 or math.dist(start[:2], goal[:2]) == 0
        assert result.cost >= result.length * (1 - 1e-12)
        assert 1 <= result.expanded <= result.visited
    else:
        assert result.status in (PlanStatus.NO_PATH, PlanStatus.LIMIT_REACHED), result.status
        assert result.path_nodes == 0 and math.isnan(result.cost)
    return result


def turns_in_place(poses) -> int:
    poses = np.asarray(poses)
    same = (np.diff(poses[:, :2], axis=0) == 0).all(axis=1)
    turned = np.abs(np.remainder(np.diff(poses[:, 2]) + math.pi, 2 * math.pi) - math.pi) > 1e-9
    return int((same & turned).sum())


# ---------------------------------------------------------------- a corridor with a dead end
def corridor(width_cells: int, length_cells: int = 40, margin: int = 12):
    """A corridor ``width_cells`` wide, open to a room on the left, closed on the right."""
    rows, cols = 2 * margin + width_cells, margin + length_cells + 2
    blocked = np.ones((rows, cols), dtype=bool)
    blocked[1:-1, 1:margin] = False  # the room
    blocked[margin:margin + width_cells, 1:margin + length_cells] = False  # the corridor
    return gridnav.Grid(blocked, resolution=RES)


def test_diff_turns_in_place_in_a_dead_end():
    # A 0.3 m wide corridor for a 0.2 x 0.12 m body (it can turn in place), far too narrow for a U-turn of
    # radius 0.5 m. Start facing the dead end, goal facing out of it.
    grid = corridor(6)
    y = (grid.rows - 12 - 3) * RES
    start, goal = (1.9, y, 0.0), (1.3, y, math.pi)
    result = plan_checked(grid, start, goal, DIFF)
    assert result.found
    assert turns_in_place(result.path) >= 1
    # Ackermann cannot turn round in it, forward only: no path (the set's own curvature forbids it).
    car = plan_checked(grid, start, goal, shared_set("ackermann"))
    assert not car.found


def test_diff_reverses_out_of_a_dead_end_when_allowed():
    grid = corridor(6)
    y = (grid.rows - 12 - 3) * RES
    start, goal = (2.0, y, 0.0), (1.0, y, 0.0)  # back out, still facing the dead end
    result = plan_checked(grid, start, goal, DIFF, allow_reverse=True)
    assert result.found
    assert (result.extras["directions"] < 0).any()


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(width=st.integers(6, 9), depth=st.integers(0, 20), yaw=st.floats(-math.pi, math.pi))
def test_corridors_made_by_hypothesis(width, depth, yaw):
    grid = corridor(width)
    y = (grid.rows - 12 - width / 2) * RES
    start = (1.3 + depth * RES, y, yaw)
    goal = (0.3, 0.3 + 0.4 * (width % 2), math.pi / 2)
    vehicle = gridnav.Vehicle(footprint=BODY, control_set=DIFF)
    if not free(grid, vehicle, (start[0], start[1], snapped(DIFF, yaw))) or not free(grid, vehicle, goal):
        result = gridnav.plan(grid, start, goal, algorithm="state_lattice", vehicle=vehicle, max_expansions=LIMIT)
        assert not result.found
        return
    plan_checked(grid, start, goal, DIFF)


# ---------------------------------------------------------------- Nav2's sample sets on a ROS map
@pytest.fixture(scope="module")
def tb3():
    return gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))


def random_free_poses(grid, vehicle, n, seed):
    rng = np.random.default_rng(seed)
    ox, oy = grid.origin
    poses = []
    while len(poses) < n:
        pose = (ox + rng.uniform(0, grid.cols * RES), oy + rng.uniform(0, grid.rows * RES), rng.uniform(-3, 3))
        if free(grid, vehicle, pose):
            poses.append(pose)
    return poses


@pytest.mark.parametrize("model", ["ackermann", "diff", "omni"])
def test_nav2_sample_sets_on_the_turtlebot3_world(tb3, model):
    cs = shared_set(model)
    vehicle = gridnav.Vehicle(footprint=BODY, control_set=cs)
    poses = random_free_poses(tb3, vehicle, 8, seed=len(model))
    found = 0
    for start, goal in zip(poses[::2], poses[1::2]):
        start = (start[0], start[1], snapped(cs, start[2]))
        found += bool(plan_checked(tb3, start, goal, cs, allow_reverse=model != "ackermann"))
    assert found >= 2  # the turtlebot3 world is open: most queries are answered within the limit


def test_obstacle_free_lengths_are_never_below_the_analytic_optimum():
    from ompl import base as ob

    grid = gridnav.Grid(np.zeros((80, 80), dtype=bool), resolution=RES)
    cs = shared_set("ackermann")
    space = ob.DubinsStateSpace(cs.turning_radius)
    rng = np.random.default_rng(3)
    for _ in range(4):
        start = (1.0 + rng.uniform(0, 0.5), 1.0 + rng.uniform(0, 0.5), snapped(cs, rng.uniform(-3, 3)))
        goal = (2.5 + rng.uniform(0, 0.5), 2.5 + rng.uniform(0, 0.5), rng.uniform(-3, 3))
        result = plan_checked(grid, start, goal, cs, footprint=[(-0.05, -0.05), (0.05, -0.05), (0.05, 0.05),
                                                                (-0.05, 0.05)])
        assert result.found
        a, b = space.allocState(), space.allocState()
        for state, pose in ((a, start), (b, goal)):
            state.setX(pose[0]), state.setY(pose[1]), state.setYaw(pose[2])
        assert result.length >= space.distance(a, b) * (1 - 1e-6)


# ---------------------------------------------------------------- bad input
def test_refusals_name_the_value_and_the_fix():
    grid = corridor(6)
    start, goal = (1.0, 1.0, 0.0), (1.2, 1.0, 0.0)
    with pytest.raises(InvalidRequestError, match="control set"):
        gridnav.plan(grid, start, goal, algorithm="state_lattice", vehicle=gridnav.Vehicle(footprint=BODY))
    vehicle = gridnav.Vehicle(footprint=BODY, control_set=DIFF)
    with pytest.raises(InvalidRequestError, match=r"0\.05 m cells but the map has 0\.1 m.*generate"):
        gridnav.plan(gridnav.Grid(grid.blocked, resolution=0.1), start, goal, algorithm="state_lattice",
                     vehicle=vehicle)
    with pytest.raises(InvalidRequestError, match="heading_bins is Hybrid A"):
        gridnav.plan(grid, start, goal, algorithm="state_lattice", vehicle=vehicle, heading_bins=16)
    with pytest.raises(InvalidRequestError, match="allow_reverse=True"):
        gridnav.plan(grid, start, goal, algorithm="state_lattice",
                     vehicle=gridnav.Vehicle(footprint=BODY, control_set=DIFF, motion="reeds_shepp"))
    with pytest.raises(InvalidTypeError, match="allow_reverse must be True or False"):
        gridnav.plan(grid, start, goal, algorithm="state_lattice", vehicle=vehicle, allow_reverse="yes")
    with pytest.raises(InvalidRequestError, match="allow_reverse"):
        gridnav.plan(grid, (1, 1), (2, 2), allow_reverse=True)  # a cell search does not read it


def test_a_start_that_collides_only_at_the_lattice_heading_is_start_blocked():
    # A 0.35 x 0.2 m pocket holds a 0.3 x 0.08 m body at yaw 0 and at 0.25 rad, not at the lattice's 0.4636 rad,
    # the heading nearest 0.25 rad.
    blocked = np.ones((20, 20), dtype=bool)
    blocked[8:12, 4:11] = False
    grid = gridnav.Grid(blocked, resolution=RES)
    vehicle = gridnav.Vehicle(footprint=[(-0.1, -0.04), (0.2, -0.04), (0.2, 0.04), (-0.1, 0.04)], control_set=DIFF)
    tilted = (0.32, 0.5, 0.25)
    assert snapped(DIFF, tilted[2]) == DIFF.heading_angles[1]
    assert free(grid, vehicle, tilted) and not free(grid, vehicle, (0.32, 0.5, DIFF.heading_angles[1]))
    result = gridnav.plan(grid, tilted, (0.33, 0.5, 0.0), algorithm="state_lattice", vehicle=vehicle)
    assert result.status is PlanStatus.START_BLOCKED
    assert "lattice heading" in result.extras["blocked"]
    assert result.expanded == 0


# ---------------------------------------------------------------- the command line and the robot layer
def test_the_cli_plans_on_a_control_set_and_its_file_reads_back_valid(tb3, tmp_path, capsys):
    import json

    from conftest import run_cli

    start, goal = (-2.0, -0.5, 0.0), (-0.5, 1.8, 1.57)
    out = tmp_path / "plan.json"
    args = ["plan", "example:turtlebot3_world/map.yaml", "--start-pose", "-2,-0.5,0", "--goal-pose", "-0.5,1.8,1.57",
            "--footprint", ";".join(f"{x},{y}" for x, y in BODY), "--control-set",
            "example:nav2_lattice/diff_0.5m_5cm.json", "--out", out]
    code, printed, err = run_cli(args, capsys)
    assert (code, err) == (0, ""), err
    assert "status      FOUND" in printed
    record = json.loads(out.read_text())
    assert record["algorithm"] == "state_lattice"
    assert record["vehicle"]["motion"] == "diff" and record["vehicle"]["control_set"]["num_of_headings"] == 16
    vehicle = gridnav.Vehicle(footprint=BODY, control_set=DIFF)
    check_pose_path(tb3, vehicle, record["poses"], record["directions"], start, goal, **rules(DIFF, False))
    # The set's radius and headings are its own; the map's resolution must be the set's.
    code, _, err = run_cli(args[:-2] + ["--turning-radius", "0.3"], capsys)
    assert code == 2 and "control set carries the lattice's turning radius" in err and "Traceback" not in err
    code, _, err = run_cli(args[:-2] + ["--resolution", "0.1"], capsys)
    coarse = gridnav.Grid(tb3.blocked, resolution=0.1)
    assert code != 0 and "Traceback" not in err
    with pytest.raises(InvalidRequestError, match="0.05 m cells but the map has 0.1 m cells"):
        gridnav.plan(coarse, (1.0, 1.0, 0.0), (2.0, 2.0, 0.0), algorithm="state_lattice", vehicle=vehicle)


def test_a_finer_map_is_planned_on_when_resampled_to_the_set_and_the_path_clears_the_fine_map(tb3, tmp_path, capsys):
    """The TurtleBot3 world at 0.025 m (each cell split in four, written as a map_server map here): refused with the
    fix named; resampled to the diff set's 0.05 m (the API's Grid.resampled, the CLI's --resample) it plans, and the
    path clears the fine map's own walls (the validator)."""
    import json

    from PIL import Image

    from conftest import run_cli

    blocked = np.repeat(np.repeat(tb3.blocked, 2, axis=0), 2, axis=1)
    fine = gridnav.Grid(blocked, resolution=0.025, origin=tb3.origin)
    start, goal = (-2.0, -0.5, 0.0), (-0.5, 1.8, 1.57)
    vehicle = gridnav.Vehicle(footprint=BODY, control_set=DIFF)
    with pytest.raises(InvalidRequestError, match=r"resample it \(grid.resampled\(0.05\)"):
        gridnav.plan(fine, start, goal, algorithm="state_lattice", vehicle=vehicle)
    result = gridnav.plan(fine.resampled(0.05), start, goal, algorithm="state_lattice", vehicle=vehicle)
    assert result.found
    check_pose_path(fine, vehicle, result.path, result.extras["directions"], start, goal, **rules(DIFF, False))

    Image.fromarray(np.where(blocked, 0, 254).astype(np.uint8)).save(tmp_path / "fine.pgm")
    (tmp_path / "fine.yaml").write_text(f"image: fine.pgm\nresolution: 0.025\norigin: [{tb3.origin[0]!r}, "
                                        f"{tb3.origin[1]!r}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                                        "free_thresh: 0.196\n")
    args = ["plan", str(tmp_path / "fine.yaml"), "--start-pose", "-2,-0.5,0", "--goal-pose", "-0.5,1.8,1.57",
            "--footprint", ";".join(f"{x},{y}" for x, y in BODY), "--control-set",
            "example:nav2_lattice/diff_0.5m_5cm.json", "--json"]
    code, _, err = run_cli(args, capsys)
    assert code == 2 and "--resample on the command line" in err and err.count("\n") == 1, err
    code, printed, err = run_cli(args + ["--resample"], capsys)
    assert code == 0, err
    record = json.loads(printed)
    assert record["poses"] == result.path.tolist()
    code, _, err = run_cli(["plan", str(tmp_path / "fine.yaml"), "--start-pose", "-2,-0.5,0", "--goal-pose",
                            "-0.5,1.8,1.57", "--robot-radius", "0.1", "--turning-radius", "0.3", "--resample"], capsys)
    assert code == 2 and "give --control-set FILE" in err, err


def test_plan_world_takes_the_lattice_for_a_vehicle_with_a_control_set():
    route = gridnav.plan_world(gridnav.examples.path("turtlebot3_world/map.yaml"), (-2.0, -0.5, 0.0),
                               (-0.5, 1.8, 1.57), vehicle=gridnav.Vehicle(footprint=BODY, control_set=DIFF))
    assert route and route.result.algorithm == "state_lattice"
    assert route.poses[0].tolist() == [-2.0, -0.5, 0.0] and route.poses[-1].tolist() == [-0.5, 1.8, 1.57]


# ---------------------------------------------------------------- the conformance suite's pose problems
_GENERATED: dict = {}


def conformance_set(model: str):
    """Nav2's shipped diff sample, or a set gridnav generates with Nav2's parameters (no data folder needed)."""
    if model == "diff":
        return DIFF
    if model not in _GENERATED:
        _GENERATED[model] = gridnav.lattice.generate(model, turning_radius=0.5, grid_resolution=RES)
    return _GENERATED[model]


@st.composite
def conformance_problems(draw, spec):
    """The Hybrid A* suite's maps and ends (tests/test_hybrid_astar.py), the vehicle given a control set."""
    import test_hybrid_astar as hybrid

    grid, car, start, goal = draw(hybrid.pose_problems())
    vehicle = gridnav.Vehicle(footprint=car.footprint, control_set=conformance_set(
        draw(st.sampled_from(["diff", "ackermann", "omni"]))))
    options = {"algorithm": spec.name, "vehicle": vehicle, "max_expansions": LIMIT}
    if draw(st.booleans()):
        options["allow_reverse"] = True
    return grid, start, goal, options


def check_pose_conformance(spec, backend, problem):
    from gridnav.errors import OutOfBoundsError

    grid, start, goal, options = problem
    vehicle = options["vehicle"]
    cs = vehicle.control_set
    ox, oy = grid.origin or (0.0, 0.0)
    if not (ox <= goal[0] < ox + grid.cols * RES and oy <= goal[1] < oy + grid.rows * RES):
        with pytest.raises(OutOfBoundsError):
            gridnav.plan(grid, start, goal, backend=backend, **options)
        return None
    result = gridnav.plan(grid, start, goal, backend=backend, **options)
    assert result.algorithm == spec.name and result.backend == backend
    first = (start[0], start[1], snapped(cs, start[2]))
    if not all(free(grid, vehicle, pose) for pose in (start, first, goal)):
        return result  # touching within 1e-9 cells may go either way; clearly free ends are checked below
    if result:
        assert result.extras["start_yaw"] == first[2]
        check_pose_path(grid, vehicle, result.path, result.extras["directions"], first, goal,
                        **rules(cs, options.get("allow_reverse", False)))
        assert 1 <= result.expanded <= result.visited
        if grid.cost is None:
            readings = lattice_costs(vehicle, result.path, result.extras["directions"],
                                     options.get("allow_reverse", False))
            assert any(result.cost == pytest.approx(c, rel=1e-9) for c in readings), (result.cost, readings)
    else:
        assert result.status in (PlanStatus.NO_PATH, PlanStatus.LIMIT_REACHED), result.status
        assert result.expanded >= 1 and result.visited >= 1
        # The first expansion tries the analytic curve to the goal: when the validator finds it free, a path
        # exists and the search must have found one.
        assert not analytic_is_free(grid, vehicle, first, goal, options.get("allow_reverse", False)), \
            "a free analytic curve to the goal was missed"
    return result


def analytic_is_free(grid, vehicle, start, goal, allow_reverse) -> bool:
    """Whether the analytic curve of the set's motion model (docs/lattice.md) clears every wall, by the
    validator's shapely geometry at poses a tenth of a step apart, by the step rule's margin: half of what a
    body point travels in one step (a cell of arc or straight, or a turn in place of 2 pi / headings)."""
    cs = vehicle.control_set
    res, rho = grid.resolution, vehicle.circumscribed_radius
    if cs.motion_model == "ackermann":
        from gridnav.kinematic import curves

        make = curves.reeds_shepp_path if allow_reverse else curves.dubins_path
        poses, _ = make(start, goal, cs.turning_radius).sample(res / 10)
        margin = (res + rho * res / cs.turning_radius) / 2
    else:  # turn in place to face the goal (backwards when allowed and it turns less), drive, turn to its yaw
        bearing = math.atan2(goal[1] - start[1], goal[0] - start[0])

        def turning(b):
            return abs(math.remainder(b - start[2], 2 * math.pi)) + abs(math.remainder(goal[2] - b, 2 * math.pi))

        if allow_reverse and turning(bearing + math.pi) < turning(bearing):
            bearing += math.pi
        poses = []
        for (x, y), a, b in (((start[0], start[1]), start[2], bearing), ((goal[0], goal[1]), bearing, goal[2])):
            turn = math.remainder(b - a, 2 * math.pi)
            poses += [(x, y, a + t * turn) for t in np.linspace(0, 1, 40)]
        poses += [(start[0] + t * (goal[0] - start[0]), start[1] + t * (goal[1] - start[1]), bearing)
                  for t in np.linspace(0, 1, max(2, int(10 * math.dist(start[:2], goal[:2]) / res) + 2))]
        margin = max(res, rho * 2 * math.pi / cs.num_of_headings) / 2
    walls = blocked_squares(grid.blocked, grid.resolution, grid.origin or (0.0, 0.0))
    return all(walls.distance(body(vehicle, p)) > margin + 1e-6 * res for p in poses)


def sample_problem(spec):
    """A problem with a path for the conformance suite: through the Hybrid A* suite's door, diff set."""
    import test_hybrid_astar as hybrid

    return (hybrid.door_map(), (-0.5, 3.0, 0.0), (1.5, 3.0, 0.0),
            {"algorithm": spec.name, "vehicle": gridnav.Vehicle(footprint=BODY, control_set=DIFF)})


def lattice_costs(vehicle, poses, directions, allow_reverse) -> list[float]:
    """Nav2's lattice cost restated from the path alone, on a grid without costs, for every way of reading
    the path: a run of the control set's primitives (each matched pose by pose, forwards, or backwards from
    the opposite heading), priced as Nav2's NodeLattice::getTraversalCost does, then a tail (the analytic
    curve) priced step by step: its arc length, times non_straight_penalty where it turns, times
    reverse_penalty backwards; a turn in place rotation_penalty cells per 2 pi / headings turned (none for a car,
    whose pose twice is a cusp or the goal within the curves' precision). (A curve's
    first steps may be a primitive's poses too: both readings are listed.)"""
    cs = vehicle.control_set
    res, n = cs.grid_resolution, cs.num_of_headings
    poses = np.asarray(poses)

    def heading(yaw):
        return min(range(n), key=lambda k: abs(math.remainder(cs.heading_angles[k] - yaw, 2 * math.pi)))

    def candidates(k):
        for p in cs.primitives[k]:
            yield p, p.poses, 1
        if allow_reverse:
            for p in cs.primitives[heading(cs.heading_angles[k] + math.pi)]:
                flipped = p.poses.copy()
                flipped[:, 2] -= math.pi
                yield p, flipped, -1

    def tail(i):
        cost = 0.0
        for j in range(i, len(poses) - 1):
            a, b = poses[j], poses[j + 1]
            turn = abs(math.remainder(b[2] - a[2], 2 * math.pi))
            chord = math.hypot(b[0] - a[0], b[1] - a[1])
            if chord == 0.0:  # a car's is a cusp or the goal within the curves' precision: no motion
                if cs.motion_model != "ackermann":
                    cost += vehicle.rotation_penalty * res * turn / (2 * math.pi / n)
                continue
            arc = chord if turn < 1e-12 else chord * (turn / 2) / math.sin(turn / 2)
            cost += arc * (vehicle.non_straight_penalty if turn >= 1e-12 else 1.0) * (
                vehicle.reverse_penalty if directions[j + 1] < 0 else 1.0)
        return cost

    def readings(i, previous):
        while i + 1 < len(poses) and (poses[i + 1] == poses[i]).all():
            i += 1  # a cusp's pose, listed again with the direction that leaves it
        totals = [tail(i)]
        here = poses[i]
        for p, rel, direction in candidates(heading(here[2])):
            if p.kind == "turn_in_place" and not rel[0, :2].any() and \
                    abs(math.remainder(rel[0, 2] - here[2], 2 * math.pi)) < 1e-9:
                rel = rel[1:]
            end = i + len(rel)
            if end >= len(poses):
                continue
            ahead = poses[i + 1:end + 1]
            if not (np.allclose(ahead[:, :2], here[:2] + rel[:, :2], rtol=0, atol=1e-9) and np.allclose(
                    np.remainder(ahead[:, 2] - rel[:, 2] + math.pi, 2 * math.pi) - math.pi, 0, atol=1e-9)):
                continue
            if p.kind == "turn_in_place":
                c = vehicle.rotation_penalty * res
            else:
                c = p.trajectory_length
                if p.arc_length >= 0.001:
                    change = previous is not None and previous.left_turn != p.left_turn
                    c *= vehicle.non_straight_penalty + (vehicle.change_penalty if change else 0.0)
                c *= vehicle.reverse_penalty if direction < 0 else 1.0
            totals += [c + rest for rest in readings(end, p)]
        return totals

    return readings(0, None)


@pytest.mark.parametrize("yaw", [1e-10, -1e-10, 0.0])
def test_a_goal_that_is_the_start_but_for_the_last_bits_of_its_yaw_ends_the_path_on_the_goal(yaw):
    """A conformance example: an ackermann lattice from (1, 1, 0) to the same point at yaw 1e-10 has a curve of
    no length (the curves' precision), so the path is the start, then the goal pose: no motion, no cost."""
    cs = gridnav.lattice.generate("ackermann", turning_radius=0.5, grid_resolution=RES)
    grid = gridnav.Grid(np.zeros((40, 40), dtype=bool), resolution=RES)
    start, goal = (1.0, 1.0, 0.0), (1.0, 1.0, yaw)
    result = plan_checked(grid, start, goal, cs)
    assert result.found and result.path.tolist()[0] == list(start) and result.path.tolist()[-1] == list(goal)
    assert result.length == 0.0 and result.cost == 0.0
