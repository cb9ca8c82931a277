"""The README's bag example prints what the README says, and its figure is committed."""

from __future__ import annotations

import contextlib
import io
import os
import re

import pytest

from conftest import ROOT

pytest.importorskip("rosbags", reason="the ros extra is part of the test extra: pip install -e '.[test]'")

TITLE = "ROS bags and MCAP: recorded maps in, plans out for Foxglove and RViz"


def _section(text: str, title: str) -> str:
    start = text.index(f"## {title}")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else None]


def test_readme_bag_example_output(tmp_path):
    section = _section((ROOT / "README.md").read_text(), TITLE)
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    expected = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    here = os.getcwd()
    buffer = io.StringIO()
    try:
        os.chdir(tmp_path)
        with contextlib.redirect_stdout(buffer):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(here)
    assert buffer.getvalue() == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.mcap", "run.mcap"]


def test_readme_bag_figure_is_committed():
    assert (ROOT / "docs" / "images" / "ros-bag-mcap.png").stat().st_size > 1000


def test_the_script_that_draws_the_figures_runs_in_a_fresh_interpreter(tmp_path):
    """docs/images/make_images.py imports what it uses (gridnav.io.rosbag loads on first use), and draws both."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "images" / "make_images.py"), str(tmp_path)],
                          capture_output=True, text=True, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    for name in ("ros-turtlebot3.png", "ros-bag-mcap.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert proc.stdout.splitlines() == [f"wrote {tmp_path / name}" for name in ("ros-turtlebot3.png", "ros-bag-mcap.png")]
