"""``gridnav field`` and several ``--goal`` on ``gridnav plan``: files, output, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gridnav
from conftest import run_cli

MAP = "type octile\nheight 4\nwidth 6\nmap\n......\n.@@@@.\n.@....\n.@@@@@\n"


@pytest.fixture
def map_file(tmp_path):
    path = tmp_path / "room.map"
    path.write_text(MAP)
    return path


def test_field_npy_is_the_library_field(map_file, tmp_path, capsys):
    out = tmp_path / "field.npy"
    code, stdout, _ = run_cli(["field", map_file, "--source", "0,0", "--source", "2,5", "--out", out,
                               "--neighborhood", "4"], capsys)
    assert code == 0 and "reached     14 of 14 free cells" in stdout
    grid = gridnav.load_map(map_file)
    expected = gridnav.distance_field(grid, [(0, 0), (2, 5)], neighborhood=4)
    saved = np.load(out)
    assert np.array_equal(saved, expected) and saved.dtype == np.float64


def test_field_json_png_and_options(map_file, tmp_path, capsys):
    out = tmp_path / "field.png"
    code, stdout, _ = run_cli(["field", map_file, "--source", "2,2", "--out", out, "--max-cost", "2",
                               "--direction", "from_sources", "--json"], capsys)
    summary = json.loads(stdout)
    assert code == 0 and summary["reached"] == 3 and summary["max_cost"] == 2.0  # (2,2), (2,3), (2,4)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, fragment", [
    (["--source", "0,0", "--out", "field.txt"], "must end in .npy or .png"),
    (["--source", "1,1", "--out", "field.npy"], "every source is on a blocked cell ((1, 1))"),
    (["--source", "9,9", "--out", "field.npy"], "source (9, 9) is outside the 4x6 grid"),
    (["--source", "a,b", "--out", "field.npy"], "'a,b' is not a cell"),
    (["--out", "field.npy"], "Missing option '--source'"),
    (["--source", "0,0", "--out", "field.npy", "--direction", "up"], "'up' is not one of"),
])
def test_field_bad_input_is_one_line_exit_2_and_no_file(map_file, tmp_path, capsys, args, fragment):
    args = [str(tmp_path / a) if a.startswith("field.") else a for a in args]
    code, stdout, stderr = run_cli(["field", map_file, *args], capsys)
    assert code == 2 and fragment in stderr and len(stderr.strip().splitlines()) == 1, stderr
    assert not list(tmp_path.glob("field.*"))


def test_plan_with_several_goals_reaches_the_cheapest(map_file, capsys):
    code, stdout, _ = run_cli(["plan", map_file, "--start", "0,0", "--goal", "2,5", "--goal", "0,3", "--json"],
                              capsys)
    record = json.loads(stdout)
    assert code == 0 and record["goal_index"] == 1 and record["path"][-1] == [0, 3] and record["length"] == 3.0
    code, stdout, _ = run_cli(["plan", map_file, "--start", "0,0", "--goal", "2,5", "--goal", "0,3"], capsys)
    assert code == 0 and "goal        0,3 (--goal number 2)" in stdout
    code, stdout, _ = run_cli(["plan", map_file, "--start", "0,0", "--goal", "1,1", "--goal", "1,2", "--json"], capsys)
    assert code == 3 and json.loads(stdout)["status"] == "GOAL_BLOCKED"
