"""Shared test fixtures: where the external oracle data lives, and hypothesis profiles."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow], print_blob=True
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

ROOT = Path(__file__).resolve().parent.parent


def shared_data_dir() -> Path:
    """The folder of third-party oracle data: ``$GRIDNAV_DATA``, else ``../shared/data``."""
    env = os.environ.get("GRIDNAV_DATA")
    return Path(env) if env else ROOT.parent / "shared" / "data"


def require_shared_data(*parts: str) -> Path:
    """The path of a file or folder under the shared data, or skip the test saying why."""
    path = shared_data_dir().joinpath(*parts)
    if not path.exists():
        pytest.skip(
            f"oracle data {path} is absent; set GRIDNAV_DATA to the folder holding movingai/ and ros/"
        )
    return path


@pytest.fixture
def movingai_dir() -> Path:
    return require_shared_data("movingai")


@pytest.fixture
def ros_dir() -> Path:
    return require_shared_data("ros")


def run_cli(argv, capsys):
    """Run the ``gridnav`` entry point in-process; return (exit code, stdout, stderr)."""
    from gridnav.cli import main

    with pytest.raises(SystemExit) as info:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return info.value.code, out, err
