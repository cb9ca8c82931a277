"""What an installed gridnav holds: the example maps with their sources and licences, the type marker."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile

import pytest

from conftest import EXAMPLES, ROOT


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """A wheel built from a copy of the project (so the checkout gets no build folders)."""
    folder = tmp_path_factory.mktemp("build")
    project = folder / "project"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "src", project / "src", ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, project / name)
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
         "-w", str(folder / "dist"), str(project)],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (built,) = (folder / "dist").glob("gridnav-*.whl")
    return built


def test_the_wheel_holds_every_example_file_its_sources_and_licences(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {f"gridnav/examples/{p.relative_to(EXAMPLES).as_posix()}" for p in EXAMPLES.rglob("*")
               if p.is_file() and "__pycache__" not in p.parts}
    assert shipped and shipped <= names, sorted(shipped - names)
    for needed in ("gridnav/examples/SOURCES.md", "gridnav/examples/LICENSE-hog2.txt",
                   "gridnav/examples/turtlebot3_world/SOURCES.md", "gridnav/examples/turtlebot3_world/LICENSE",
                   "gridnav/examples/turtlebot3_world/map.pgm", "gridnav/py.typed", "gridnav/__main__.py"):
        assert needed in names, needed


def test_the_installed_examples_load_from_the_wheel(wheel, tmp_path):
    """Unpacked elsewhere (as pip would install it), the examples are found by name."""
    zipfile.ZipFile(wheel).extractall(tmp_path / "site")
    code = ("import gridnav, sys; assert gridnav.__file__.startswith(sys.argv[1]); "
            "g = gridnav.load_map(gridnav.examples.path('turtlebot3_world/map.yaml')); print(g.shape, g.resolution)")
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path / "site")], capture_output=True, text=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(tmp_path / "site"), "PATH": ""}, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "(384, 384) 0.05"
