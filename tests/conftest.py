"""Shared test fixtures: where the external oracle data lives, and hypothesis profiles."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow], print_blob=True
)
# make mutate: the same examples for every mutant, and no example database written into the copy
settings.register_profile("mutation", parent=settings.get_profile("default"), derandomize=True, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

ROOT = Path(__file__).resolve().parent.parent


def shared_data_dir() -> Path:
    """The folder of third-party oracle data: ``$GRIDNAV_DATA``, else ``../shared/data``."""
    env = os.environ.get("GRIDNAV_DATA")
    return Path(env) if env else ROOT.parent / "shared" / "data"


def data_required() -> bool:
    """``GRIDNAV_REQUIRE_DATA=1`` (set by ``.ci/run``): absent oracle data fails the tests instead of skipping them."""
    return os.environ.get("GRIDNAV_REQUIRE_DATA", "0") not in ("", "0")


def require_shared_data(*parts: str) -> Path:
    """The path of a file or folder under the shared data, or skip the test saying why.

    With ``GRIDNAV_REQUIRE_DATA=1`` a missing path fails the test: CI must not pass by skipping
    every oracle test.
    """
    path = shared_data_dir().joinpath(*parts)
    if not path.exists():
        reason = f"oracle data {path} is absent; set GRIDNAV_DATA to the folder holding movingai/ and ros/"
        if data_required():
            pytest.fail(reason + " (GRIDNAV_REQUIRE_DATA is set)", pytrace=False)
        pytest.skip(reason)
    return path


# The full Moving AI set in the suite: every MOVINGAI_STRIDE-th scenario of each file and its last
# (longest) one; GRIDNAV_MOVINGAI=all (`make test-movingai`) checks all 22,294.
MOVINGAI_ALL = os.environ.get("GRIDNAV_MOVINGAI", "") == "all"
MOVINGAI_STRIDE = 10


def movingai_sample(scenarios: list) -> list:
    """The scenarios of one file that the suite checks (all of them with ``GRIDNAV_MOVINGAI=all``)."""
    if MOVINGAI_ALL or not scenarios:
        return list(scenarios)
    n = len(scenarios)
    return [scenarios[i] for i in sorted(set(range(0, n, MOVINGAI_STRIDE)) | {n - 1})]


def published_tolerance(scenario) -> float:
    """How far a correct length may lie from a Moving AI scenario's published optimum.

    An optimal length is ``a + b * sqrt(2)`` for integers ``a`` (straight steps) and ``b``
    (diagonals), an integer only when ``b = 0``; the files print non-integers with at least 6
    significant digits, which on these maps never rounds one to an integer. So an optimum
    printed as an integer is exact, up to the float sum of its steps; any other is as precise as
    its printed digits (:attr:`gridnav.Scenario.length_tolerance`).
    """
    if printed_as_integer(scenario):
        return 1e-9 * max(1.0, scenario.optimal_length)
    return scenario.length_tolerance


def printed_as_integer(scenario) -> bool:
    """Whether the scenario file printed the optimal length without decimals (gridnav reads that as +-0.5)."""
    return scenario.length_tolerance == 0.5 and scenario.optimal_length == int(scenario.optimal_length)


# The oracle subset that ships with the tests (three Moving AI maps with their scenarios, the Nav2
# depot map), and the example maps that ship in the package (arena, a maze, the TurtleBot3 world).
TEST_DATA = ROOT / "tests" / "data"
EXAMPLES = ROOT / "src" / "gridnav" / "examples"


def oracle_path(category: str, *parts: str) -> Path:
    """An oracle file that is always here, else one of the full shared set (skipping where it is absent).

    ``oracle_path("movingai", "arena.map")``, ``oracle_path("ros", "nav2_depot", "depot.yaml")``: the
    copy in ``tests/data/<category>/``, else the package's example of the same name (the examples
    keep the shared data's layout without the category folder), else ``<shared data>/<category>/``.
    All three hold byte-for-byte copies of the same third-party files.
    """
    for candidate in (TEST_DATA.joinpath(category, *parts), EXAMPLES.joinpath(*parts)):
        if candidate.exists():
            return candidate
    return require_shared_data(category, *parts)


def ros_map(name: str) -> Path:
    """``ros_map("nav2_depot/depot.yaml")``: :func:`oracle_path` of a map_server map."""
    return oracle_path("ros", *name.split("/"))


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
