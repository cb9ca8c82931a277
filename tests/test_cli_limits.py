"""The command lines that once ended in a traceback (exit 1): one line and exit 2, or an answer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import run_cli

YAML = "image: m.pgm\nresolution: {resolution}\norigin: {origin}\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


@pytest.fixture
def ros_map(tmp_path: Path) -> Path:
    from PIL import Image

    Image.fromarray(np.full((20, 30), 254, dtype=np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(YAML.format(resolution=0.05, origin="[0, 0, 0]"))
    return tmp_path / "m.yaml"


def one_line(err: str) -> bool:
    return err.startswith("gridnav: error: ") and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("extra", [
    ["--start-xy", "1e308,0", "--goal-xy", "0.5,0.5", "--robot-radius", "0"],
    ["--start-xy", "0.5,0.5", "--goal-xy", "-1e308,1e308", "--robot-radius", "0"],
])
def test_points_far_off_the_map(ros_map, capsys, extra):
    code, out, err = run_cli(["plan", ros_map, *extra], capsys)
    assert code == 2 and one_line(err) and "outside the map" in err


def test_a_huge_robot_radius_is_an_answer(ros_map, capsys):
    code, out, err = run_cli(["plan", ros_map, "--start-xy", "0.5,0.5", "--goal-xy", "1,0.5",
                              "--robot-radius", "1e154", "--goal-tolerance", "1e308"], capsys)
    assert (code, err) == (0, "")  # nothing is blocked on this map: the radius blocks no cell ...
    blocked = np.full((20, 30), 254, dtype=np.uint8)
    blocked[0, 0] = 0
    from PIL import Image

    Image.fromarray(blocked).save(ros_map.parent / "m.pgm")
    code, out, err = run_cli(["plan", ros_map, "--start-xy", "0.5,0.5", "--goal-xy", "1,0.5",
                              "--robot-radius", "1e154"], capsys)
    assert code == 3 and "START_BLOCKED" in out and err == ""  # ... one wall cell blocks everything


def test_max_expansions_beyond_int64(ros_map, capsys):
    code, out, err = run_cli(["plan", ros_map, "--start", "0,0", "--goal", "5,5",
                              "--max-expansions", "9223372036854775808"], capsys)
    assert code == 0 and "FOUND" in out and err == ""


@pytest.mark.parametrize(("resolution", "origin", "message"), [
    ("5e-324", "[0, 0, 0]", "key 'resolution'"),
    ("0.05", "[1e308, 1e308, 0]", "key 'origin'"),
])
def test_yaml_geometry_the_loader_once_accepted(ros_map, capsys, resolution, origin, message):
    ros_map.write_text(YAML.format(resolution=resolution, origin=origin))
    for argv in (["plan", ros_map, "--start-xy", "0.5,0.5", "--goal-xy", "1,0.5", "--robot-radius", "0"],
                 ["info", ros_map]):
        code, out, err = run_cli(argv, capsys)
        assert code == 2 and one_line(err) and message in err


def test_a_null_byte_in_the_image_name(ros_map, capsys):
    ros_map.write_text(YAML.format(resolution=0.05, origin="[0, 0, 0]").replace("m.pgm", '"m.pgm\\0.png"'))
    code, _, err = run_cli(["info", ros_map], capsys)
    assert code == 2 and one_line(err) and "null byte" in err


def test_a_yaml_nested_5000_deep(ros_map, capsys):
    ros_map.write_text(YAML.format(resolution=0.05, origin="[" * 5000 + "]" * 5000))
    code, _, err = run_cli(["info", ros_map], capsys)
    assert code == 2 and one_line(err) and "nested more than 32 levels" in err


def test_a_billion_laughs_yaml_is_refused_in_a_short_line(ros_map, capsys):
    """384 bytes that once made a 312 MB error line (the alias structure went through repr)."""
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i, name in enumerate("bcdefgh"):
        previous = "abcdefg"[i]
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{previous}"] * 9) + "]")
    text = "\n".join(lines) + "\n" + YAML.format(resolution=0.05, origin="*h")
    ros_map.write_text(text)
    code, _, err = run_cli(["info", ros_map], capsys)
    assert code == 2 and one_line(err) and len(err) < 300 and "through aliases" in err


@pytest.mark.parametrize("special", ["/dev/zero", "fifo"])
def test_non_regular_maps_are_refused_without_reading(tmp_path, capsys, special):
    import os

    path = special
    if special == "fifo":
        path = tmp_path / "m.map"
        os.mkfifo(path)
    code, _, err = run_cli(["info", path], capsys)
    assert code == 2 and one_line(err) and "not a regular file" in err
    (tmp_path / "m.yaml").write_text(YAML.format(resolution=0.05, origin="[0, 0, 0]").replace("m.pgm", str(path)))
    code, _, err = run_cli(["info", tmp_path / "m.yaml"], capsys)
    assert code == 2 and one_line(err) and "not a regular file" in err
