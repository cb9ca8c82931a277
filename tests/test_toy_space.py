"""A new kind of state, added without touching a core file: a grid whose states carry a heading bit.

The space ``heading_cells`` has states ``(row, col, heading)``: heading 0 faces along the
columns, 1 along the rows. A robot may drive one cell forward or backward along its heading (cost
1) or turn in place (cost ``TURN``). This module registers the space (:func:`gridnav.spaces.register_space`)
and a toy algorithm over it (:func:`gridnav.register_algorithm`), and plugs the space's own oracle
into the conformance suite (``test_conformance.SPACE_CHECKS``): the pipeline, the planner, the
blocked-end statuses, limits, refusals and the conformance checks then run it like any other
algorithm.
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridnav
from gridnav import PlanStatus
from gridnav.errors import InvalidRequestError, OutOfBoundsError
from gridnav.registry import AlgorithmSpec, register_algorithm, unregister_algorithm
from gridnav.result import outcome
from gridnav.spaces import Space, register_space, unregister_space

import test_conformance
from test_conformance import check_conformance, check_refusals

TURN = 0.5


class HeadingCellSpace(Space):
    """Cells with a heading bit: ``(row, col, heading)``, heading 0 (along columns) or 1 (along rows)."""

    name = "heading_cells"
    columns = 3

    def __init__(self, grid, options=None):  # a space is built for a grid and the query's options
        super().__init__(grid, options)
        self.shape = (*grid.shape, 2)

    def read(self, value, name):
        try:
            r, c, h = value
            if not all(isinstance(v, int) and not isinstance(v, bool) for v in (r, c, h)):
                raise TypeError
        except (TypeError, ValueError):
            raise InvalidRequestError(f"{name} must be (row, col, heading), got {value!r}") from None
        if not (0 <= r < self.grid.rows and 0 <= c < self.grid.cols and h in (0, 1)):
            raise OutOfBoundsError(f"{name} {value!r} is outside the grid or its headings 0 and 1")
        return (r, c, h)

    def blocked(self, state):
        return bool(self.grid.blocked[state[0], state[1]])


def moves(blocked, state):
    """(next state, cost) of every legal move, in a fixed order: forward, backward, turn."""
    r, c, h = state
    dr, dc = (0, 1) if h == 0 else (1, 0)
    rows, cols = blocked.shape
    for sign in (1, -1):
        nr, nc = r + sign * dr, c + sign * dc
        if 0 <= nr < rows and 0 <= nc < cols and not blocked[nr, nc]:
            yield (nr, nc, h), 1.0
    yield (r, c, 1 - h), TURN


class HeadingDijkstra:
    """The toy algorithm: Dijkstra over (row, col, heading), the gridnav tie-break (g, then first in)."""

    def __init__(self, grid, options):
        self.grid = grid
        self.max_expansions = options.max_expansions

    def search(self, start, goal, trace):
        blocked = self.grid.blocked
        g, parent, closed, counter = {start: 0.0}, {start: None}, set(), itertools.count()
        heap = [(0.0, next(counter), start)]
        expanded = 0
        while heap:
            _, _, node = heapq.heappop(heap)
            if node in closed:
                continue
            if self.max_expansions is not None and expanded >= self.max_expansions:
                return outcome(PlanStatus.LIMIT_REACHED, expanded=expanded, visited=len(g))
            closed.add(node)
            expanded += 1
            if node == goal:
                path = [node]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])
                return outcome(PlanStatus.FOUND, np.array(path[::-1], dtype=np.int64), g[node], expanded, len(g),
                               length=float(sum(1 for a, b in zip(path, path[1:]) if a[:2] != b[:2])))
            for nxt, step in moves(blocked, node):
                if nxt in closed or g[node] + step >= g.get(nxt, math.inf):
                    continue
                g[nxt], parent[nxt] = g[node] + step, node
                heapq.heappush(heap, (g[nxt], next(counter), nxt))
        return outcome(PlanStatus.NO_PATH, expanded=expanded, visited=len(g))


SPEC = AlgorithmSpec(
    "toy_heading_dijkstra", "Dijkstra over cells with a heading bit (test only)",
    reference=f"{__name__}:HeadingDijkstra", spaces=("heading_cells",), reads=(), cell_costs=False, trace=False,
)


# ----------------------------------------------------------------- the space's own oracle
def oracle_costs(blocked, start):
    """The least cost of every state from ``start``, by a plain Bellman-Ford relaxation over all states."""
    rows, cols = blocked.shape
    best = {(r, c, h): math.inf for r in range(rows) for c in range(cols) for h in (0, 1)}
    best[start] = 0.0
    for _ in range(len(best)):
        changed = False
        for state, d in list(best.items()):
            if d == math.inf or blocked[state[0], state[1]]:
                continue
            for nxt, step in moves(blocked, state):
                if d + step < best[nxt]:
                    best[nxt], changed = d + step, True
        if not changed:
            break
    return best


@st.composite
def heading_problems(draw, spec):
    rows, cols = draw(st.integers(1, 7)), draw(st.integers(1, 7))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.2, 0.4]))
    state = st.tuples(st.integers(0, rows - 1), st.integers(0, cols - 1), st.integers(0, 1))
    start, goal = draw(state), draw(state)
    return blocked, None, start, goal, {"algorithm": spec.name}


def check_heading_conformance(spec, backend, problem):
    blocked, _, start, goal, options = problem
    result = gridnav.plan(gridnav.Grid(blocked), start, goal, backend=backend, **options)
    assert result.algorithm == spec.name
    if blocked[start[:2]]:
        assert result.status is PlanStatus.START_BLOCKED
        return result
    if blocked[goal[:2]]:
        assert result.status is PlanStatus.GOAL_BLOCKED
        return result
    best = oracle_costs(blocked, start)[goal]
    assert result.status is (PlanStatus.FOUND if math.isfinite(best) else PlanStatus.NO_PATH)
    if not result:
        assert result.path_nodes == 0 and math.isnan(result.cost)
        return result
    path = [tuple(int(v) for v in s) for s in result.path]
    assert result.path.shape == (len(path), 3) and path[0] == start and path[-1] == goal
    walked = 0.0
    for a, b in zip(path, path[1:]):
        steps = dict(moves(blocked, a))
        assert b in steps, (a, b)  # every step a legal move of the space
        walked += steps[b]
    assert walked == result.cost == best  # the reported cost is the path's, and the least
    assert 1 <= result.expanded <= result.visited <= 2 * int((~blocked).sum())
    return result


@pytest.fixture
def toy_space():
    register_space(HeadingCellSpace)
    register_algorithm(SPEC)
    test_conformance.SPACE_CHECKS["heading_cells"] = (heading_problems, check_heading_conformance)
    yield SPEC
    del test_conformance.SPACE_CHECKS["heading_cells"]
    unregister_algorithm(SPEC.name)
    unregister_space("heading_cells")


def test_a_toy_space_runs_through_the_planner_and_the_pipeline(toy_space):
    grid = gridnav.Grid(np.zeros((3, 4), dtype=bool))
    planner = gridnav.Planner(grid, algorithm=SPEC.name)
    assert isinstance(planner.space, HeadingCellSpace)
    result = planner.plan((0, 0, 1), (2, 3, 1))  # down two rows, turn, along three columns, turn back
    assert result and result.cost == 2 + 3 + 2 * TURN and result.path.shape[1] == 3
    assert result.backend == "python" and result.time_s > 0 and result.setup_s >= 0
    blocked = np.zeros((3, 4), dtype=bool)
    blocked[2, 3] = True
    assert gridnav.plan(gridnav.Grid(blocked), (0, 0, 0), (2, 3, 0), algorithm=SPEC.name).status \
        is PlanStatus.GOAL_BLOCKED
    assert planner.plan_many([((0, 0, 0), (0, 3, 0)), ((0, 0, 0), (0, 0, 1))])[1].cost == TURN
    with pytest.raises(OutOfBoundsError, match="headings 0 and 1"):
        planner.plan((0, 0, 2), (1, 1, 0))
    with pytest.raises(InvalidRequestError, match=r"start must be \(row, col, heading\)"):
        planner.plan((0, 0), (1, 1, 0))
    limited = gridnav.plan(grid, (0, 0, 0), (2, 3, 0), algorithm=SPEC.name, max_expansions=2)
    assert limited.status is PlanStatus.LIMIT_REACHED and limited.expanded == 2
    with pytest.raises(InvalidRequestError, match=r"start must be \(row, col, heading\)"):
        planner.plan([(0, 0, 0), (1, 1, 0)], (2, 2, 0))  # one start at a time in a space without several ends


def test_a_toy_space_gets_the_refusals_and_the_conformance_checks(toy_space):
    # Refused from its declaration: the options it does not read (it has its own moves: no
    # neighborhood, corner_cutting, heuristic, weight, nodes, sight_clearance, vehicle, heading_bins,
    # goal_tolerance or allow_reverse), and cell costs.
    assert check_refusals(toy_space) == 11

    @settings(max_examples=150)
    @given(test_conformance.problems(toy_space))
    def run(problem):
        check_conformance(toy_space, "python", problem)

    run()


def test_the_toy_space_checks_catch_a_wrong_cost(toy_space, monkeypatch):
    problem = (np.zeros((2, 3), dtype=bool), None, (0, 0, 0), (1, 2, 0), {"algorithm": SPEC.name})
    check_conformance(toy_space, "python", problem)
    honest = HeadingDijkstra.search

    def cheaper(self, start, goal, trace):
        r = honest(self, start, goal, trace)
        return outcome(r.status, r.path, r.cost - TURN, r.expanded, r.visited)

    monkeypatch.setattr(HeadingDijkstra, "search", cheaper)
    with pytest.raises(AssertionError):
        check_conformance(toy_space, "python", problem)
