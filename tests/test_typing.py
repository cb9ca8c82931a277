"""The package is typed (py.typed) and its public API is clean under mypy --strict in a user's script."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

from conftest import ROOT, TEST_DATA

SCRIPT = TEST_DATA / "typing" / "user_script.py"


def test_the_package_ships_its_type_marker():
    import gridnav

    marker = ROOT / "src" / "gridnav" / "py.typed"
    assert marker.is_file() and marker.parent == ROOT / "src" / "gridnav"
    assert gridnav.__file__.startswith(str(marker.parent))


def test_a_user_script_passes_mypy_strict(tmp_path):
    script = tmp_path / "user_script.py"
    shutil.copy(SCRIPT, script)
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(ROOT / ".mypy_cache"), str(script)],
        capture_output=True, text=True, cwd=tmp_path, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Success: no issues found in 1 source file" in proc.stdout


def test_the_user_script_runs(tmp_path):
    shutil.copy(SCRIPT, tmp_path / "user_script.py")
    proc = subprocess.run([sys.executable, "user_script.py"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    assert {"plan.svg", "search.gif", "route.png"} <= {p.name for p in tmp_path.iterdir()}
