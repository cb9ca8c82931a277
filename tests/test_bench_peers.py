"""bench/peers.py's core on a tiny map: the Moving AI graph it gives pathplanning, its timing rule, a run.

The graph of the Moving AI rule is checked against the oracle's move graph (no pathplanning
needed); where pathplanning is installed (the bench extra), its planners run on a tiny map, their
lengths checked against the oracle's distances before timing, and the report is written.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix

import gridnav

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import pathplanning_peer as pp  # noqa: E402
import peers as bench  # noqa: E402

from oracle import distances_from, move_graph  # noqa: E402


def tiny_grid(seed=7, shape=(9, 12)):
    blocked = np.random.default_rng(seed).random(shape) < 0.3
    blocked[0, 0] = blocked[-1, -1] = False
    blocked[3, 4] = blocked[4, 5] = True  # two blocked cells touching at a corner
    blocked[3, 5] = blocked[4, 4] = False
    return blocked


@pytest.mark.parametrize("seed", [1, 7, 11])
def test_the_moving_ai_graph_is_the_oracle_s_move_graph(seed):
    blocked = tiny_grid(seed)
    indptr, indices, weights = pp.moving_ai_csr(blocked)
    ours = csr_matrix((weights, indices, indptr), shape=(blocked.size, blocked.size))
    oracle = move_graph(blocked, 8, "never")
    assert (ours != oracle).nnz == 0
    assert ours.nnz == oracle.nnz and np.all(np.diff(indptr) >= 0)


def test_king_cells_fill_the_legs_between_turning_points_and_refuse_a_knight_leg():
    assert pp.king_cells([[0, 0], [0, 2], [2, 4]]).tolist() == [[0, 0], [0, 1], [0, 2], [1, 3], [2, 4]]
    with pytest.raises(AssertionError, match="neither straight nor diagonal"):
        pp.king_cells([[0, 0], [1, 2]])


def test_a_query_runs_twice_even_when_its_first_run_is_long():
    calls = []

    def slow():
        calls.append(1)
        time.sleep(2 * bench.REPEAT_BELOW_S)  # longer than the repeat threshold, whatever the clock
        return len(calls)

    best, answer = bench.timed(slow, repeats=5)
    assert len(calls) == 2 and answer in (1, 2) and best >= 2 * bench.REPEAT_BELOW_S  # the faster run's answer


def test_the_core_runs_on_a_tiny_map_without_peers():
    grid = gridnav.Grid(tiny_grid())
    queries = [((0, 0), (8, 11)), ((0, 0), (5, 6))]
    records = bench.run([("tiny", grid, queries)], [], repeats=1)
    entry = records[0]["peers"]
    assert set(entry) == {"gridnav 4", "gridnav 8-never", "gridnav 8-always"}
    assert all(v["queries"] == 2 and v["median_s"] > 0 for v in entry.values())


def test_pathplanning_knows_its_cells_and_corner_rules():
    pytest.importorskip("pathplanning")
    if pp.peer_version() is None:
        pytest.skip("pathplanning older than 0.2")
    answers = pp.cell_check()  # asserts inside
    assert answers["astar (its grid graph)"] == [[0, 0], [1, 1], [0, 2]]  # cuts the corner of (0, 1)


def test_pathplanning_peers_on_a_tiny_map_match_the_oracle_and_are_reported():
    pytest.importorskip("pathplanning")
    if pp.peer_version() is None:
        pytest.skip("pathplanning older than 0.2")
    blocked = tiny_grid()
    grid = gridnav.Grid(blocked)
    field = distances_from(blocked, (0, 0), 8, "never")
    goals = [(8, 11), (5, 6), (2, 9)]
    queries = [((0, 0), g) for g in goals if np.isfinite(field[g])]
    assert len(queries) >= 2
    optima = {"tiny": [(float(field[g]), 1e-9) for _, g in queries]}
    pathplanning = [p for p in bench.PEERS if p.package == "pathplanning"]
    records = bench.run([("tiny", grid, queries)], pathplanning, repeats=1, optima=optima)
    entry = records[0]["peers"]
    for p in pathplanning:
        v = entry[p.name]
        assert v["queries"] == len(queries) and v["against"] == "gridnav " + p.gridnav
        assert v["published_optima_checked"] == len(queries) if p.check_optima else "published_optima_checked" not in v
        assert set(v["corner_rules_seen"]) <= ({"never", "one", "always"} if p.semantics == "8-always" else {"never"})
    for key in ("8-never bidirectional", "8-never jps", "theta* centres"):
        assert "gridnav " + key in entry
    calls = bench.per_call(pathplanning, sizes=(4,), laps=1)
    meta = bench.machine()
    meta.update(repeats=1, load_average_end=[0.0, 0.0, 0.0])
    text = bench.markdown(meta, records, calls)
    assert f"## pathplanning {pp.peer_version()}, algorithm by algorithm" in text
    assert "| open 4x4 |" in text and "pathplanning JPS" in text


def test_a_wrong_length_is_refused_before_timing():
    pytest.importorskip("pathplanning")
    if pp.peer_version() is None:
        pytest.skip("pathplanning older than 0.2")
    grid = gridnav.Grid(tiny_grid())
    queries = [((0, 0), (8, 11))]
    with pytest.raises(AssertionError, match="published optimum"):
        bench.run([("tiny", grid, queries)], [bench.PathplanningAStar()], repeats=1, optima={"tiny": [(1.0, 1e-9)]})
