"""Pose plans in the robot layer and on the command line: `gridnav plan MAP --start-pose ... --goal-pose ...`.

Every path is read back from the files the command wrote (JSON, CSV, YAML by their own parsers, bags by
rosbags' reader as in tests/test_rosbag.py) and checked by the independent validator of
tests/pose_oracle.py (shapely footprints at and between the poses against the map's blocked squares,
curvature, direction, spacing), never by gridnav's collision code.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import yaml

import gridnav
import gridnav.lattice
from gridnav import PlanStatus, Vehicle
from gridnav.errors import InvalidRequestError, OutOfBoundsError

from conftest import run_cli
from pose_oracle import body, check_pose_path

MAP = "example:turtlebot3_world/map.yaml"
FOOTPRINT = [(-0.1, -0.1), (0.15, -0.1), (0.15, 0.1), (-0.1, 0.1)]
FOOTPRINT_TEXT = ";".join(f"{x},{y}" for x, y in FOOTPRINT)
CAR = Vehicle(footprint=FOOTPRINT, min_turning_radius=0.3, motion="reeds_shepp")
DISC = Vehicle(radius=0.1, min_turning_radius=0.3, motion="dubins")
# On the TurtleBot3 world: a start facing +x, the goal facing back the way it came (the car backs into it);
# and a short forward drive between the pillars.
START, GOAL = (-2.0, -0.5, 0.0), (2.0, 0.5, 3.14)
FORWARD = ((-1.5, -0.5, 1.57), (0.5, 1.8, 0.0))


@pytest.fixture(scope="module")
def tb3():
    return gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))


def pose_args(start, goal, *shape, reverse=True):
    args = ["plan", MAP, "--start-pose", ",".join(map(repr, start)), "--goal-pose", ",".join(map(repr, goal)),
            *shape, "--turning-radius", "0.3"]
    return args + (["--reverse"] if reverse else [])


def _yaw(q) -> float:
    return math.atan2(2 * q[2] * q[3], q[3] ** 2 - q[2] ** 2)


def _same_angles(a, b):
    difference = (np.asarray(a, dtype=float) - np.asarray(b, dtype=float) + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(difference, 0.0, atol=1e-12)


def check_headings(xy, yaws, poses, directions):
    """A written path: the poses' positions, each pose's own heading, and on a reverse step the heading faces back."""
    poses = np.asarray(poses)
    np.testing.assert_array_equal(np.asarray(xy), poses[:, :2])
    _same_angles(yaws, poses[:, 2])
    facing = np.column_stack([np.cos(yaws), np.sin(yaws)])
    step = np.diff(poses[:, :2], axis=0)
    along = np.sum(facing[1:] * step, axis=1)  # the heading at the pose driven into, against the step
    moving = np.linalg.norm(step, axis=1) > 0
    d = np.asarray(directions)[1:]
    assert (along[moving & (d > 0)] > 0).all() and (along[moving & (d < 0)] < 0).all()


def test_the_cli_plans_poses_and_every_output_reads_back_drivable_and_collision_free(tb3, tmp_path, capsys):
    out = {suffix: tmp_path / f"plan{suffix}" for suffix in (".json", ".csv", ".yaml")}
    for suffix, path in out.items():
        args = pose_args(START, GOAL, "--footprint", FOOTPRINT_TEXT) + ["--out", path]
        if suffix == ".json":
            args += ["--plot", tmp_path / "plan.png"]
        code, printed, err = run_cli(args, capsys)
        assert (code, err) == (0, ""), err
    assert "status      FOUND" in printed and "in reverse" in printed
    record = json.loads(out[".json"].read_text())
    poses, directions = np.array(record["poses"]), np.array(record["directions"])
    assert record["status"] == "FOUND" and record["vehicle"]["motion"] == "reeds_shepp"
    assert record["start_pose"] == list(START) and record["goal_pose"] == list(GOAL)
    length = check_pose_path(tb3, CAR, poses, directions, START, GOAL)
    assert record["length_m"] == pytest.approx(length, rel=1e-9)
    assert (directions == -1).any() and (directions == 1).any()  # it backs into the goal
    np.testing.assert_array_equal(np.array(record["waypoints"]), poses[:, :2])
    # CSV: x, y, yaw, direction per pose, the numbers exactly the JSON's.
    with open(out[".csv"], newline="") as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == ["x", "y", "yaw", "direction"]
    np.testing.assert_array_equal(np.array([[float(v) for v in r[:3]] for r in rows[1:]]), poses)
    assert [int(r[3]) for r in rows[1:]] == directions.tolist()
    # YAML: a nav_msgs/Path whose orientations are the poses' own headings, and the directions beside them.
    doc = yaml.safe_load(out[".yaml"].read_text())
    xy = [(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in doc["poses"]]
    yaws = [_yaw([p["pose"]["orientation"][k] for k in "xyzw"]) for p in doc["poses"]]
    check_headings(xy, yaws, poses, directions)
    assert doc["directions"] == directions.tolist() and doc["status"] == "FOUND"
    assert (tmp_path / "plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("suffix", [".mcap", ".db3", ".bag"])
def test_a_pose_plan_in_a_bag_has_each_poses_own_heading(tb3, tmp_path, capsys, suffix):
    pytest.importorskip("rosbags", reason="the ros extra is part of the test extra: pip install -e '.[test]'")
    from test_rosbag import _bag_orientations

    bag = tmp_path / f"plan{suffix}"
    code, _, err = run_cli(pose_args(START, GOAL, "--footprint", FOOTPRINT_TEXT) + ["--out", bag, "--json"], capsys)
    assert (code, err) == (0, "")
    route = gridnav.WorldPlanner(tb3, vehicle=CAR).plan(START, GOAL)
    check_pose_path(tb3, CAR, route.poses, route.directions, START, GOAL)
    read = _bag_orientations(bag)
    check_headings([p for p, _ in read], [_yaw(q) for _, q in read], route.poses, route.directions)


def test_a_round_forward_only_vehicle_from_the_cli(tb3, tmp_path, capsys):
    path = tmp_path / "disc.json"
    start, goal = FORWARD
    code, printed, err = run_cli(pose_args(start, goal, "--robot-radius", "0.1", reverse=False)
                                 + ["--heading-bins", "36", "--out", path], capsys)
    assert (code, err) == (0, ""), err
    record = json.loads(path.read_text())
    assert record["vehicle"] == {"radius_m": 0.1, "min_turning_radius_m": 0.3, "motion": "dubins"}
    check_pose_path(tb3, DISC, record["poses"], record["directions"], start, goal)
    assert set(record["directions"]) == {1}
    # 36 bins reached the planner: the same plan as the API's with heading_bins=36, not the default 72's.
    api = gridnav.plan_world(tb3, start, goal, vehicle=DISC, heading_bins=36)
    assert record["poses"] == api.poses.tolist() and record["expanded"] == api.result.expanded


def test_a_start_pose_in_a_wall_says_which_part_touches(tmp_path, capsys):
    out = tmp_path / "plan.json"
    code, printed, err = run_cli(pose_args((-1.1, -1.1, 0.0), GOAL, "--footprint", FOOTPRINT_TEXT) + ["--out", out],
                                 capsys)
    assert code == 3 and err == ""
    assert "START_BLOCKED" in printed and "reason      the footprint's" in printed and "blocked cell" in printed
    record = json.loads(out.read_text())
    assert record["status"] == "START_BLOCKED" and record["poses"] == [] and "blocked cell" in record["reason"]


BAD = {
    "a pose of two numbers": (["--start-pose", "1,2"], "is not a pose"),
    "a yaw that is not a number": (["--goal-pose", "1,2,north"], "is not a pose"),
    "a crossing footprint": (["--footprint", "0,0;1,1;1,0;0,1"], "cross"),
    "a footprint of two corners": (["--footprint", "0,0;1,0"], "at least 3"),
    "a corner that is not a point": (["--footprint", "0,0;1,x;1,1"], "is not a corner"),
    "a zero turning radius": (["--turning-radius", "0"], "--turning-radius"),
    "no heading bins": (["--heading-bins", "0"], "--heading-bins"),
    "too many heading bins": (["--heading-bins", "100000"], "heading_bins must be a whole number"),
    "a footprint and a radius": (["--robot-radius", "0.2"], "one of them"),
    "a simplified pose path": (["--simplify"], "--simplify applies to cells"),
    "an unknown algorithm for poses": (["--algorithm", "astar"], "reads no vehicle option"),
    "a start off the map": (["--start-pose", "50,0,0"], "start"),
    "a tolerance of one number": (["--pose-tolerance", "0.2"], "is not a pose tolerance"),
    "a negative tolerance": (["--pose-tolerance", "0.2,-0.1"], "goal_tolerance must be"),
    "a round robot's goal tolerance": (["--goal-tolerance", "0.2"], "--pose-tolerance M,RAD"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_pose_options_one_line_exit_2_no_file(tmp_path, capsys, case):
    extra, words = BAD[case]
    args = pose_args(START, GOAL, "--footprint", FOOTPRINT_TEXT)
    # A later value of an option overrides the one pose_args gave.
    args += extra + ["--out", tmp_path / "plan.json", "--plot", tmp_path / "plan.png"]
    code, printed, err = run_cli(args, capsys)
    assert code == 2 and printed == "", (code, printed, err)
    assert err.startswith("gridnav: error: ") and err.count("\n") == 1 and words in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, words", [
    (["--start-pose", "0,0,0", "--goal-pose", "1,0,0", "--footprint", FOOTPRINT_TEXT], "--turning-radius"),
    (["--start-pose", "0,0,0", "--goal-pose", "1,0,0", "--turning-radius", "0.3"], "--footprint"),
    (["--start-pose", "0,0,0", "--turning-radius", "0.3", "--robot-radius", "0.1"], "--goal-pose"),
    (["--start-xy", "0,0", "--goal-xy", "1,0", "--robot-radius", "0.1", "--reverse"], "--reverse applies to"),
    (["--start", "1,1", "--goal", "2,2", "--turning-radius", "0.3"], "--turning-radius applies to"),
    (["--start-xy", "0,0", "--goal-pose", "1,0,0"], "not several"),
    (["--start-xy", "0,0", "--goal-xy", "1,0", "--robot-radius", "0.1", "--pose-tolerance", "0.1,0.1"],
     "--pose-tolerance applies to"),
])
def test_pose_options_go_together(capsys, args, words):
    code, _, err = run_cli(["plan", MAP, *args], capsys)
    assert code == 2 and words in err and err.count("\n") == 1, err


@pytest.mark.parametrize("control_set", [False, True], ids=["hybrid_astar", "state_lattice"])
def test_a_pose_tolerance_is_the_search_s_goal_tolerance(tb3, capsys, control_set):
    """--pose-tolerance M,RAD is the search's goal_tolerance: the CLI's path is the API's with goal_tolerance=(M,
    RAD), pose for pose, and it ends within the tolerance (the validator checks). A forward-only car cannot turn
    round between the pillars to face back exactly (NO_PATH) but can end within 0.25 m and 0.4 rad of it."""
    tolerance = (0.25, 0.4)
    if control_set:
        start, goal = FORWARD
        vehicle = Vehicle(footprint=FOOTPRINT, control_set=gridnav.lattice.load_control_set(
            gridnav.examples.path("nav2_lattice/diff_0.5m_5cm.json")))
        args = ["plan", MAP, "--start-pose", ",".join(map(repr, start)), "--goal-pose", ",".join(map(repr, goal)),
                "--footprint", FOOTPRINT_TEXT, "--control-set", "example:nav2_lattice/diff_0.5m_5cm.json"]
        options = {"algorithm": "state_lattice"}
        rules = dict(radius=None, turn_in_place=True, max_step=0.05 * math.sqrt(2), curvature_slack=2e-3,
                     junctions=True)
    else:
        start, goal = START, GOAL
        vehicle = Vehicle(footprint=FOOTPRINT, min_turning_radius=0.3, motion="dubins")
        args = pose_args(start, goal, "--footprint", FOOTPRINT_TEXT, reverse=False)
        options, rules = {"algorithm": "hybrid_astar"}, {}
    code, printed, err = run_cli(args + ["--pose-tolerance", "0.25,0.4", "--json"], capsys)
    assert code == 0, err
    record = json.loads(printed)
    expected = gridnav.plan(tb3, start, goal, vehicle=vehicle, goal_tolerance=tolerance, **options)
    assert expected.found and np.asarray(record["poses"]).tolist() == expected.path.tolist()
    check_pose_path(tb3, vehicle, record["poses"], record["directions"], tuple(record["poses"][0]), goal, tolerance,
                    **rules)
    if not control_set:
        assert gridnav.plan(tb3, start, goal, vehicle=vehicle, **options).status is PlanStatus.NO_PATH


def test_a_map_without_resolution_is_refused_for_poses_with_the_fix(capsys):
    code, _, err = run_cli(["plan", "example:arena.map", "--start-pose", "1,1,0", "--goal-pose", "2,2,0",
                            "--robot-radius", "0.3", "--turning-radius", "1"], capsys)
    assert code == 2 and "no resolution" in err and "--resolution" in err


# ---------------------------------------------------------------- the robot layer
def test_plan_world_with_a_vehicle_returns_poses_and_directions(tb3):
    route = gridnav.plan_world(tb3, START, GOAL, vehicle=CAR)
    assert route and route.vehicle is CAR and route.robot_radius_m is None
    assert route.start_pose == START and route.goal_pose == GOAL and route.start_xy == START[:2]
    length = check_pose_path(tb3, CAR, route.poses, route.directions, START, GOAL)
    assert route.length_m == pytest.approx(length, rel=1e-9)
    np.testing.assert_array_equal(route.waypoints, route.poses[:, :2])
    assert route.start_cell == tb3.world_to_cell(*START[:2]) and route.goal_cell == tb3.world_to_cell(*GOAL[:2])
    assert not route.poses.flags.writeable and not route.directions.flags.writeable
    assert repr(route).startswith("<WorldPlan FOUND length_m=") and f"poses={len(route.poses)}" in repr(route)


def test_a_vehicle_plans_on_the_map_itself_and_inflation_only_adds_costs(tb3):
    planner = gridnav.WorldPlanner(tb3, vehicle=CAR, inflation_radius_m=0.3)
    np.testing.assert_array_equal(planner.grid.blocked, tb3.blocked)
    assert planner.grid.cost is not None and planner.grid.cost.max() > planner.grid.cost.min()
    start, goal = FORWARD
    route = planner.plan(start, goal)
    check_pose_path(tb3, CAR, route.poses, route.directions, start, goal)
    plain = gridnav.WorldPlanner(tb3, vehicle=CAR).plan(start, goal)
    assert route.result.cost > plain.result.cost * (1 - 1e-12)  # the same penalties, plus the cells' costs


def test_the_robot_layer_refuses_what_a_pose_plan_does_not_take(tb3):
    with pytest.raises(InvalidRequestError, match="leave robot_radius_m out"):
        gridnav.WorldPlanner(tb3, vehicle=CAR, robot_radius_m=0.2)
    with pytest.raises(InvalidRequestError, match="robot_radius_m=r .* or vehicle=gridnav.Vehicle"):
        gridnav.WorldPlanner(tb3)
    planner = gridnav.WorldPlanner(tb3, vehicle=CAR)
    for option in ({"simplify": True}, {"smooth": True}, {"goal_tolerance_m": 0.1}, {"start_escape_m": 0.1}):
        with pytest.raises(InvalidRequestError, match=f"{next(iter(option))} applies to a round robot"):
            planner.plan(START, GOAL, **option)
    with pytest.raises(InvalidRequestError, match="start pose must be a pose"):
        planner.plan(START[:2], GOAL)
    with pytest.raises(OutOfBoundsError):
        planner.plan((40.0, 0.0, 0.0), GOAL)
    with pytest.raises(InvalidRequestError, match="cannot record a trace|trace"):
        planner.plan(START, GOAL, trace=True)
    with pytest.raises(InvalidRequestError, match="reads no vehicle option"):
        gridnav.WorldPlanner(tb3, vehicle=CAR, algorithm="astar")
    blocked = planner.plan((-1.1, -1.1, 0.0), GOAL)
    assert blocked.status is PlanStatus.START_BLOCKED and "footprint" in blocked.reason
    assert blocked.poses.shape == (0, 3) and blocked.directions.shape == (0,) and math.isnan(blocked.length_m)


def test_the_plot_draws_the_footprint_at_poses_along_the_path(tb3):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from shapely.geometry import Polygon

    from gridnav.viz import COLORS, footprint_outlines, plot_world_plan

    route = gridnav.plan_world(tb3, START, GOAL, vehicle=CAR)
    outlines = footprint_outlines(CAR, route.poses, route.directions)
    drawn = [np.column_stack(line.get_data()) for line in plot_world_plan(route).lines
             if line.get_color() == COLORS["footprint"]]
    assert len(drawn) == len(outlines) >= 4
    # Each outline is the footprint at one of the path's poses (shapely places it, not gridnav): the first,
    # the last, every change of direction, and no two a body length apart along the path without one between.
    chosen = []
    for outline in drawn:
        shape = Polygon(outline)
        matches = [i for i, pose in enumerate(route.poses) if shape.symmetric_difference(body(CAR, pose)).area < 1e-12]
        assert matches, "an outline at no pose of the path"
        chosen.append(matches[0])
    assert chosen[0] == 0 and chosen[-1] == len(route.poses) - 1 and chosen == sorted(chosen)
    cusps = [i for i in range(1, len(route.poses)) if route.directions[i] != route.directions[i - 1]]
    assert cusps and all(any((route.poses[j] == route.poses[i]).all() for j in chosen) for i in cusps)
    steps = np.r_[0.0, np.cumsum(np.hypot(*np.diff(route.poses[:, :2], axis=0).T))]
    assert max(np.diff(steps[chosen])) <= 0.25 + 0.05 + 1e-9  # the body's length, plus at most one step
