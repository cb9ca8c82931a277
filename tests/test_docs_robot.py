"""The README's and robot-maps.md's ROS-map examples print and write what the pages say."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys

from conftest import ROOT


def _section(text: str, title: str) -> str:
    start = text.index(f"## {title}")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else None]


def test_readme_ros_example_output(tmp_path, monkeypatch):
    section = _section((ROOT / "README.md").read_text(), "Plan on a ROS map in metres")
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    expected = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) == 3
    monkeypatch.chdir(tmp_path)  # from any folder: the map ships with gridnav
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        exec(compile(code, "README.md", "exec"), {})
    assert buffer.getvalue() == expected


def test_robot_maps_yaml_example_is_the_file_the_cli_writes(tmp_path):
    """The nav_msgs/Path block of robot-maps.md is, byte for byte, what its command writes."""
    text = (ROOT / "docs" / "robot-maps.md").read_text()
    command = re.search(r"^\$ (gridnav plan \S+ .*--out path\.yaml.*)$", text, re.M).group(1).split()
    shown = re.search(r"  ```yaml\n(.*?)  ```", text, re.S).group(1)
    proc = subprocess.run([sys.executable, "-m", "gridnav", *command[1:]], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    written = (tmp_path / "path.yaml").read_text()
    assert "\n".join(line[2:] for line in shown.splitlines()) + "\n" == written


def test_readme_figure_is_committed():
    assert (ROOT / "docs" / "images" / "ros-turtlebot3.png").stat().st_size > 1000
