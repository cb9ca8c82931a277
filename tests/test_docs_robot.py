"""The README's ROS-map example prints what the README says it prints."""

from __future__ import annotations

import contextlib
import io
import os
import re

from conftest import ROOT


def _section(text: str, title: str) -> str:
    start = text.index(f"## {title}")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else None]


def test_readme_ros_example_output(ros_dir):
    section = _section((ROOT / "README.md").read_text(), "Plan on a ROS map in metres")
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    expected = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) == 3
    here = os.getcwd()
    buffer = io.StringIO()
    try:
        os.chdir(ros_dir)
        with contextlib.redirect_stdout(buffer):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(here)
    assert buffer.getvalue() == expected


def test_readme_figure_is_committed():
    assert (ROOT / "docs" / "images" / "ros-turtlebot3.png").stat().st_size > 1000
