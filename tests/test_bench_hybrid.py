"""bench/hybrid_astar.py's core on a tiny map: queries drawn, gridnav timed and checked, the report written.

The peer (pathplanning, the bench extra) is left out of the smoke run; where it is installed, its grid
orientation check runs too, and the conversion of its paths to gridnav's direction convention is
checked on a made path either way.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import gridnav

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import hybrid_astar as bench  # noqa: E402


def door_grid():
    blocked = np.zeros((40, 60), dtype=bool)
    blocked[:, 30] = True
    blocked[10:30, 30] = False  # a 1 m door
    return gridnav.Grid(blocked, resolution=0.05, origin=(-1.0, 0.5))


def test_the_core_runs_on_a_tiny_map_with_two_queries_without_the_peer(tmp_path):
    args = bench.parse(["--queries", "2", "--min-distance", "0.8", "--max-distance", "2.0", "--no-peer",
                        "--max-expansions", "3000", "--time-limit", "30", "--backend", "python",
                        "--out", str(tmp_path)])
    records = bench.run([("door", door_grid(), "made here")], args, with_peer=False)
    assert [(r["map"], r["motion"]) for r in records] == [("door", "reeds_shepp"), ("door", "dubins")]
    for rec in records:
        assert len(rec["queries"]) == 2 and rec["backend"] == "python"
        for row in rec["queries"]:
            assert 0.8 <= row["distance_m"] <= 2.0 and row["optimum_m"] > 0
            answer = row["gridnav"]
            assert answer["time_s"] > 0 and "pathplanning" not in row
            if answer["returned_path"]:
                assert answer["valid"], answer["validator"]
                assert answer["length_over_optimum"] >= 1 - 1e-9
        summary = rec["summary"]["gridnav"]
        assert summary["queries"] == 2 and summary["validator_failures"] == 0
        assert "compared" not in rec["summary"]
    assert records[0]["summary"]["gridnav"]["returned_path"] >= 1  # Reeds-Shepp through a 1 m door: the check has paths

    meta = bench.machine()
    meta.update(command="bench/hybrid_astar.py --queries 2", peer_version=None, flip_check=None,
                backend_requested="python", queries=2, seed=1, time_limit=30, max_expansions=3000, repeats=5,
                min_distance=0.8, max_distance=2.0, load_average_end=[0.0, 0.0, 0.0])
    text = bench.markdown(meta, records)
    assert "absent: gridnav alone" in text and "| door | 40x60 | 0.05 | reeds_shepp | gridnav |" in text


def test_the_queries_are_free_by_both_judges_and_seeded():
    grid = door_grid()
    check = bench.MapCheck(grid)
    car = bench.vehicle("reeds_shepp")
    first = bench.make_queries(check, car, 3, seed=4, near=0.8, far=2.0)
    assert first == bench.make_queries(check, car, 3, seed=4, near=0.8, far=2.0)
    inside_the_wall = (0.55, 0.7, 0.0)  # the wall is x in [0.5, 0.55) m, the door y in [1, 2) m
    assert not check.free(car, inside_the_wall)
    for a, b in first:
        assert check.free(car, a) and check.free(car, b) and 0.8 <= math.dist(a[:2], b[:2]) <= 2.0


def test_the_validator_refuses_a_path_through_the_wall_and_says_why():
    grid = door_grid()
    check = bench.MapCheck(grid)
    car = bench.vehicle("reeds_shepp")
    start, goal = (-0.5, 0.8, 0.0), (1.5, 0.8, 0.0)  # y = 0.8 m: below the door, through the wall
    poses = np.array([(start[0] + 0.05 * i, 0.8, 0.0) for i in range(41)])
    failure, length = check.validate(car, poses, np.ones(41, dtype=np.int8), start, goal)
    assert length is None and "walls.intersects" in failure
    assert check.intrusion(car, poses) == pytest.approx(0.15, abs=1e-6)  # the body's half-width sinks into the wall


def test_peer_paths_are_put_in_gridnav_s_direction_convention():
    path = np.array([[0.0, 0, 0], [0.01, 0, 0], [0.02, 0, 0], [0.01, 0, 0], [0.0, 0, 0]])
    poses, directions = bench.peer_convention(path, (0, 1, 1, -1, -1))
    assert directions.tolist() == [1, 1, 1, -1, -1, -1]  # the first pose takes the first step's; the cusp twice
    assert poses[:, 0].tolist() == [0.0, 0.01, 0.02, 0.02, 0.01, 0.0]


def test_the_peer_grid_is_flipped_to_its_orientation():
    pytest.importorskip("pathplanning")
    answers = bench.flip_check()  # asserts inside: flipped, the peer sees the wall where gridnav has it
    assert answers["flipped"] == {"(1.5, 1.5)": False, "(1.5, 0.5)": True}
