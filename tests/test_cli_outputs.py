"""The command line a new user meets: shipped maps, metres on any map, output formats by suffix, figures, warnings."""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml
from PIL import Image

import gridnav
from gridnav.registry import AlgorithmSpec, register_algorithm, unregister_algorithm

from conftest import ROOT, run_cli

ARENA = ["plan", "example:arena.map", "--start", "3,3", "--goal", "40,45"]
TB3 = ["plan", "example:turtlebot3_world/map.yaml", "--start-xy", "-2,-0.5", "--goal-xy", "1.5,0.5",
       "--robot-radius", "0.2"]


def ordinary_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


# ------------------------------------------------------------------ the shipped maps
def test_example_maps_are_read_by_name(capsys):
    code, out, err = run_cli([*ARENA, "--json"], capsys)
    assert code == 0, err
    record = json.loads(out)
    assert record["path"][0] == [3, 3] and record["path"][-1] == [40, 45]
    code, out, _ = run_cli(["info", "example:turtlebot3_world/map.yaml", "--json"], capsys)
    facts = json.loads(out)
    assert code == 0 and (facts["rows"], facts["cols"], facts["resolution"]) == (384, 384, 0.05)
    assert facts["path"] == str(gridnav.examples.path("turtlebot3_world/map.yaml"))


def test_examples_command_lists_every_example_and_prints_paths(capsys):
    code, out, _ = run_cli(["examples"], capsys)
    assert code == 0
    for name in gridnav.examples.names():
        assert f"example:{name}" in out
    code, out, _ = run_cli(["examples", "arena.map", "--path"], capsys)
    assert code == 0 and out == f"{gridnav.examples.path('arena.map')}\n"


@pytest.mark.parametrize("argv", [["plan", "example:arena", "--start", "1,1", "--goal", "2,2"],
                                  ["examples", "nope"]])
def test_an_unknown_example_is_one_line_naming_the_choices(argv, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "unknown example map" in err and "arena.map" in err and "gridnav examples" in err


@pytest.mark.parametrize("argv, said", [
    (["plan", "example:turtlebot3_world/map.yaml", "--start", "0,0", "--goal", "1,1", "--resolution", "2"],
     "example:turtlebot3_world/map.yaml sets its own resolution"),
    (["info", "example:turtlebot3_world/map.yaml", "--topic", "/map"], "example:turtlebot3_world/map.yaml: options"),
    (["plan", "example:arena.map", "--start", "3,3", "--goal", "4,4", "--unknown", "free"], "example:arena.map: unknown="),
    (["plan", "example:arena.map", "--scen", "example:turtlebot3_world/map.yaml", "--index", "0"],
     "example:turtlebot3_world/map.yaml:1: expected 'version 1'"),
    (["plan", "example:arena.map", "--start", "3,3", "--goal", "4,4", "--out", "EXAMPLE"],
     "--out 'example:arena.map' is the input 'example:arena.map'"),
])
def test_errors_about_a_shipped_example_name_it_as_typed(argv, said, capsys):
    """The library's messages name the example's file; the command line says example:NAME, as the user typed."""
    folder = str(gridnav.examples.path("arena.map").parent)
    argv = [gridnav.examples.path("arena.map") if part == "EXAMPLE" else part for part in argv]
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert said in err and folder not in err, err


# ------------------------------------------------------------------ metres on any map
def test_metres_on_a_moving_ai_map_say_what_is_missing(capsys):
    code, out, err = run_cli(["plan", "example:arena.map", "--start-xy", "1,1", "--goal-xy", "2,2",
                              "--robot-radius", "0.2"], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "has no resolution" in err and "--resolution" in err
    assert "unknown" not in err  # the old message blamed an option never given


@pytest.mark.parametrize("command", [
    ["info", "MAP", "--unknown", "free"],
    ["info", "MAP", "--unknown", "blocked", "--json"],
    ["plan", "MAP", "--start", "0,0", "--goal", "1,1", "--unknown", "free"],
    ["field", "MAP", "--source", "0,0", "--out", "field.npy", "--unknown", "free"],
])
@pytest.mark.parametrize("text", ["..#\n...\n", "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n"])
def test_unknown_on_a_map_that_has_no_unknown_cells_is_refused(tmp_path, capsys, monkeypatch, command, text):
    """An ASCII grid or a Moving AI map has no unknown cells: --unknown could change nothing, so it is refused."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.txt").write_text(text)
    code, out, err = run_cli([("a.txt" if part == "MAP" else part) for part in command], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert "(--unknown)" in err and "has none (every cell is free or blocked); leave it out" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # nothing written


def test_unknown_where_no_map_is_read_is_refused(capsys):
    code, out, err = run_cli(["info", "--engine", "--unknown", "free"], capsys)
    assert code == 2 and out == "" and "--engine reads none" in err


def test_resolution_and_origin_give_any_map_metres(tmp_path, capsys):
    code, out, err = run_cli(["info", "example:arena.map", "--resolution", "0.5", "--origin", "10,20", "--json"],
                             capsys)
    facts = json.loads(out)
    assert code == 0 and (facts["resolution"], facts["origin"], facts["width_m"]) == (0.5, [10.0, 20.0], 24.5)
    # (12, 42) m is column (12 - 10) / 0.5 = 4, row 48 - (42 - 20) / 0.5 = 4; (30, 22) m is cell (44, 40)
    code, out, err = run_cli(["plan", "example:arena.map", "--resolution", "0.5", "--origin", "10,20",
                              "--start-xy", "12,42", "--goal-xy", "30,22", "--robot-radius", "0", "--json"], capsys)
    record = json.loads(out)
    assert code == 0, err
    assert record["start_cell"] == [4, 4] and record["goal_cell"] == [44, 40]
    grid = gridnav.load_map(gridnav.examples.path("arena.map"))
    cells = gridnav.plan(grid, (4, 4), (44, 40))
    assert record["length_m"] == pytest.approx(cells.length * 0.5)
    # a plain image too, and an ASCII grid
    Image.fromarray(np.full((4, 6), 255, dtype=np.uint8)).save(tmp_path / "open.png")
    (tmp_path / "open.txt").write_text("......\n" * 4)
    for name in ("open.png", "open.txt"):
        code, out, err = run_cli(["plan", tmp_path / name, "--resolution", "0.1", "--start-xy", "0.05,0.05",
                                  "--goal-xy", "0.55,0.35", "--robot-radius", "0", "--json"], capsys)
        record = json.loads(out)
        assert code == 0, err
        assert record["waypoints"][0] == [0.05, 0.05] and record["waypoints"][-1] == [0.55, 0.35]


@pytest.mark.parametrize("argv, fragment", [
    (["info", "example:arena.map", "--origin", "1,2"], "--origin needs --resolution"),
    (["info", "example:turtlebot3_world/map.yaml", "--resolution", "0.1"], "sets its own resolution (0.05 m"),
    (["info", "example:arena.map", "--resolution", "0"], "--resolution"),
    (["info", "example:arena.map", "--resolution", "-1"], "--resolution"),
])
def test_bad_geometry_is_one_line(argv, fragment, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and fragment in err


# ------------------------------------------------------------------ --out by suffix
@pytest.mark.parametrize("suffix", [".json", ".csv", ".yaml", ".yml"])
def test_cell_plans_are_written_in_the_format_of_the_suffix(tmp_path, capsys, suffix):
    out_path = tmp_path / f"plan{suffix}"
    code, out, err = run_cli([*ARENA, "--json", "--out", out_path], capsys)
    assert code == 0, err
    record = json.loads(out)
    text = out_path.read_text()
    if suffix == ".json":
        written = json.loads(text)
        assert written["path"] == record["path"] and written["length"] == record["length"]
    elif suffix == ".csv":
        rows = list(csv.reader(text.splitlines()))
        assert rows[0] == ["row", "col"] and [[int(r), int(c)] for r, c in rows[1:]] == record["path"]
    else:
        doc = yaml.safe_load(text)
        assert text.startswith("status: FOUND\npath:\n- [3, 3]\n")  # block style, one cell per line
        assert doc["path"] == record["path"] and doc["length"] == record["length"]
    assert out_path.stat().st_mode & 0o777 == ordinary_mode()


def test_a_plan_without_a_path_writes_no_cells(tmp_path, capsys):
    out_path = tmp_path / "none.csv"
    code, _, _ = run_cli(["plan", "example:arena.map", "--start", "0,0", "--goal", "3,3", "--out", out_path], capsys)
    assert code == 3 and out_path.read_text() == "row,col\n"


@pytest.mark.parametrize("argv", [ARENA, TB3])
@pytest.mark.parametrize("name", ["plan.txt", "plan", "plan.xml"])
def test_an_unknown_out_suffix_is_refused_before_planning(tmp_path, capsys, argv, name):
    out_path = tmp_path / name
    code, out, err = run_cli([*argv, "--out", out_path], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "--out" in err and "must end in .json, .csv, .yaml, .yml" in err
    assert list(tmp_path.iterdir()) == []


def test_world_waypoints_carry_no_float_noise(tmp_path, capsys):
    out_path = tmp_path / "path.csv"
    code, _, err = run_cli([*TB3, "--out", out_path], capsys)
    assert code == 0, err
    lines = out_path.read_text().splitlines()[1:]
    assert len(lines) > 50
    for line in lines:  # centres of 0.05 m cells from origin -10: three decimals at most
        for value in line.split(","):
            assert len(value.split(".")[1]) <= 3, line


# ------------------------------------------------------------------ figures
FORMATS = {".png": b"\x89PNG\r\n\x1a\n", ".svg": b"<?xml", ".pdf": b"%PDF-", ".jpg": b"\xff\xd8\xff",
           ".jpeg": b"\xff\xd8\xff", ".gif": b"GIF89a"}


@pytest.mark.parametrize("suffix", sorted(FORMATS))
def test_plot_writes_the_format_of_the_suffix_with_ordinary_permissions(tmp_path, capsys, suffix):
    plot = tmp_path / f"plan{suffix}"
    code, _, err = run_cli([*ARENA, "--plot", plot], capsys)
    assert code == 0, err
    assert plot.read_bytes().startswith(FORMATS[suffix])
    assert plot.stat().st_mode & 0o777 == ordinary_mode()
    assert [p.name for p in tmp_path.iterdir()] == [plot.name]  # no temporary file left
    if suffix == ".svg":
        assert "<svg" in plot.read_text()[:2000]


@pytest.mark.parametrize("argv, name, fragment", [
    (ARENA, "plan.bmp", "must end in .png, .svg, .pdf, .jpg, .jpeg, .gif"),
    (ARENA, "plan", "must end in"),
    (TB3, "plan.gif", "an animation (.gif) shows a search in cells"),
])
def test_an_unknown_plot_suffix_is_one_line(tmp_path, capsys, argv, name, fragment):
    plot = tmp_path / name
    code, out, err = run_cli([*argv, "--plot", plot], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and fragment in err
    assert list(tmp_path.iterdir()) == []


def test_crop_needs_a_plot_and_names_its_choices(capsys):
    code, _, err = run_cli([*TB3, "--crop"], capsys)
    assert code == 2 and "--crop shapes the figure of --plot" in err
    code, _, err = run_cli([*TB3, "--plot", "x.png", "--crop", "middle"], capsys)
    assert code == 2 and "'middle' is not one of 'known', 'path'" in err


def test_crop_path_zooms_to_the_path_from_the_cli(tmp_path, capsys):
    """The path runs 3.5 m east and 1 m north on a 19.2 m square map: cropped to it, the figure is wide."""
    sizes = {}
    for crop in ([], ["--crop", "path"], ["--crop"]):
        plot = tmp_path / f"plan{len(crop)}.png"
        code, _, err = run_cli([*TB3, "--plot", plot, *crop], capsys)
        assert code == 0, err
        with Image.open(plot) as image:
            sizes[" ".join(crop)] = image.size
    ratio = {name: w / h for name, (w, h) in sizes.items()}
    assert ratio["--crop path"] > 1.6 > ratio[""]
    assert ratio["--crop"] < 1.6  # the known part of the map is about square too


# ------------------------------------------------------------------ what the summary says
def test_summary_says_what_time_is_and_prints_the_setup_apart(capsys):
    code, out, _ = run_cli([*ARENA], capsys)
    assert code == 0
    time_line = next(line for line in out.splitlines() if line.startswith("time "))
    assert "(the search, numba engine)" in time_line
    setup = [line for line in out.splitlines() if line.startswith("setup ")]
    # this process has loaded the kernel already (other tests), so no setup line; a fresh one prints it
    assert setup == [] or "not part of time" in setup[0]
    proc = subprocess.run([sys.executable, "-m", "gridnav", *ARENA], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    setup = [line for line in lines if line.startswith("setup ")]
    assert len(setup) == 1 and "once per process" in setup[0] and "not part of time" in setup[0]
    assert "numba" in setup[0]


def test_info_shows_occupied_and_unknown_apart_from_blocked(capsys):
    code, out, _ = run_cli(["info", "example:turtlebot3_world/map.yaml"], capsys)
    assert code == 0
    lines = {line[:11].strip(): line[12:] for line in out.splitlines()}
    assert lines["occupied"] == "795" and lines["unknown"] == "138722 (planned as blocked)"
    assert lines["blocked"] == "139517 (as planned: occupied + unknown)"
    code, out, _ = run_cli(["info", "example:turtlebot3_world/map.yaml", "--unknown", "free", "--json"], capsys)
    facts = json.loads(out)
    assert (facts["occupied"], facts["unknown"], facts["blocked"], facts["unknown_plans_as"]) == (795, 138722, 795, "free")
    assert facts["free"] == 7939 + 138722


def test_info_engine_reports_every_algorithm(capsys):
    code, out, _ = run_cli(["info", "--engine", "--json"], capsys)
    facts = json.loads(out)
    assert code == 0 and facts["backends"] == "python, numba"
    assert set(facts["load"]) == set(gridnav.ALGORITHMS)
    for name, line in facts["load"].items():
        if gridnav.ALGORITHMS[name].kernel is None:  # a reference-only algorithm says so
            assert line == "no compiled kernel (runs on the python reference engine)", (name, line)
        else:
            assert line.endswith(")") and " ms (" in line, (name, line)
    code, _, err = run_cli(["info", "--engine", "example:arena.map"], capsys)
    assert code == 2 and "either MAP or --engine" in err
    code, _, err = run_cli(["info"], capsys)
    assert code == 2 and "Missing argument 'MAP' (or --engine)" in err


# ------------------------------------------------------------------ warnings, python -m
@pytest.fixture
def untraceable_kernel():
    """An algorithm whose kernel is declared unable to trace: a traced query must fall back, and say so."""
    spec = AlgorithmSpec("astar_untraced", "A* whose kernel is declared unable to trace",
                         reference="gridnav.search.best_first:AStar", kernel="gridnav._kernels.best_first:AStarKernel",
                         reads=("moves", "heuristic", "weight"), optimality="weighted", kernel_trace=False)
    register_algorithm(spec)
    yield spec
    unregister_algorithm(spec.name)


def test_a_fallback_warning_is_one_line_on_stderr(untraceable_kernel, tmp_path, capsys):
    plot = tmp_path / "plan.png"
    code, out, err = run_cli([*ARENA, "--algorithm", untraceable_kernel.name, "--plot", plot], capsys)
    assert code == 0
    assert err.count("\n") == 1 and err.startswith("gridnav: warning: the numba kernel of 'astar_untraced' does not "
                                                   "trace; traced queries run on the python reference engine")
    assert "(the search, python engine)" in out and plot.exists()
    code, out, err = run_cli([*ARENA, "--algorithm", untraceable_kernel.name], capsys)  # no trace, no warning
    assert code == 0 and err == ""


def test_python_dash_m_gridnav_runs_the_command_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "gridnav", "--help"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=120)
    assert proc.returncode == 0 and "Usage: gridnav" in proc.stdout and "examples" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "gridnav", "plan", "example:arena.map", "--start", "9,9,9",
                           "--goal", "1,1"], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


def test_the_readme_promises_no_shared_data():
    """The examples a reader runs (console lines, Python) read shipped maps; the full benchmark set is only named."""
    for page in ("README.md", "docs/cli.md", "docs/robot-maps.md"):
        text = (ROOT / page).read_text()
        runnable = [line for line in text.splitlines() if line.startswith(("$ gridnav", ">>>", "..."))]
        runnable += re.findall(r"```python\n(.*?)```", text, re.S)
        for line in runnable:
            assert "../shared/data/movingai/" not in line and "../shared/data/ros/" not in line, (page, line)


@pytest.mark.parametrize("world", [False, True])
def test_a_json_out_keeps_one_point_per_line(world, tmp_path, capsys):
    """It put every coordinate on its own line: 260 lines for a path of 43 cells."""
    ends = (["example:turtlebot3_world/map.yaml", "--start-xy", "-2,-0.5", "--goal-xy", "1.5,0.5", "--robot-radius",
             "0.2"] if world else ["example:arena.map", "--start", "3,3", "--goal", "40,45"])
    code, out, _ = run_cli(["plan", *ends, "--out", "-"], capsys)
    assert code == 0
    record = json.loads(out)
    points = record["waypoints"] if world else record["path"]
    lines = out.splitlines()
    assert [line.strip().rstrip(",") for line in lines].count(json.dumps(points[1], separators=(", ", ": "))) >= 1
    nested = [value for value in record.values() if isinstance(value, list) and value and isinstance(value[0], list)]
    assert len(nested) == 1 + world  # path (and waypoints): a point per line and the closing bracket
    assert len(lines) == 2 + len(record) + sum(len(value) + 1 for value in nested)
    code, text, _ = run_cli(["plan", *ends, "--json"], capsys)
    clocks = ("time_s", "setup_s")
    assert {k: v for k, v in json.loads(text).items() if k not in clocks} == {k: v for k, v in record.items()
                                                                             if k not in clocks}


@pytest.mark.parametrize("world", [False, True])
def test_plan_says_what_it_wrote_unless_standard_output_carries_data(world, tmp_path, capsys):
    """As gridnav field does; --out and --plot wrote in silence."""
    ends = (["example:turtlebot3_world/map.yaml", "--start-xy", "-2,-0.5", "--goal-xy", "1.5,0.5", "--robot-radius",
             "0.2"] if world else ["example:arena.map", "--start", "3,3", "--goal", "40,45"])
    out, plot = tmp_path / "plan.csv", tmp_path / "plan.png"
    code, text, _ = run_cli(["plan", *ends, "--out", out, "--plot", plot], capsys)
    assert code == 0 and text.splitlines()[-2:] == [f"wrote       {out}", f"wrote       {plot}"]
    for quiet in (["--json"], ["--out", "-"]):
        code, text, _ = run_cli(["plan", *ends, "--plot", plot, *quiet], capsys)
        assert code == 0 and "wrote" not in text and json.loads(text)["status"] == "FOUND"


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_smooth_puts_the_smoothed_path_in_out_as_in_json(suffix, tmp_path, capsys):
    """--smooth added the smoothed path to --json but not to --out."""
    query = ["plan", "example:arena.map", "--start", "3,3", "--goal", "40,45", "--algorithm", "theta_star", "--smooth",
             "--clearance", "0.5"]
    code, text, _ = run_cli([*query, "--json"], capsys)
    smoothed = json.loads(text)["smoothed"]
    out = tmp_path / f"plan{suffix}"
    code, _, _ = run_cli([*query, "--out", out], capsys)
    written = json.loads(out.read_text()) if suffix == ".json" else yaml.safe_load(out.read_text())
    assert code == 0 and written["smoothed"] == smoothed and len(smoothed["path"]) > 2


def test_errors_name_an_example_as_it_was_given(capsys):
    """The messages printed the example's absolute path in the installed package instead of example:NAME."""
    folder = str(gridnav.examples.path("arena.map").parent)
    for argv, said in ((["--scen", "example:arena.map.scen", "--index", "900"], "'example:arena.map.scen' has 160"),
                       (["--start-xy", "1,1", "--goal-xy", "2,2", "--robot-radius", "0"], "example:arena.map has no")):
        code, _, err = run_cli(["plan", "example:arena.map", *argv], capsys)
        assert code == 2 and said in err and folder not in err, err
