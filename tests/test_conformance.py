"""One conformance suite over every registered algorithm and backend.

Each algorithm is checked for what its :class:`gridnav.registry.AlgorithmSpec`
promises, against the independent oracle of ``tests/oracle.py`` (scipy's
Dijkstra on a move graph built from this test's own copy of the rules):

* the status (start/goal blocked, no path, found) is the oracle's;
* a cell path is a walk of legal moves from start to goal, an any-angle path a
  polyline whose segments keep line of sight; its cost, recomputed here, is the
  reported cost;
* the cost is within the promised bound of the optimum (``cost_bound``), the
  step count is the fewest for ``fewest_steps``, and never below the optimum;
* every compiled kernel gives exactly its reference's result and trace;
* options outside the capabilities are refused, naming what is supported.

A new algorithm gets all of this by being registered: ``check_conformance`` and
``check_refusals`` read only the spec. The last tests register a toy algorithm
through the registry alone and run it through the same checks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridnav
from gridnav import PlanStatus
from gridnav.backends import numba_available
from gridnav.heuristics import HEURISTICS
from gridnav.result import outcome
from gridnav.registry import ALGORITHMS, AlgorithmSpec, register_algorithm, resolve, unregister_algorithm

from conftest import oracle_path, published_tolerance
from oracle import check_corner_polyline, check_path, check_polyline, distances_from, shortest_any_angle

ALL_RULES = ("never", "one", "always")


def backends_of(spec: AlgorithmSpec) -> list[str]:
    return ["python"] + (["numba"] if spec.kernel is not None and numba_available() else [])


def cases() -> list[tuple[str, str]]:
    return [(name, backend) for name, spec in ALGORITHMS.items() for backend in backends_of(spec)]


# Checks for state spaces other than cells and grid corners: a space registered by a plug-in (or a
# test) brings its own problems and oracle here, name -> (problems strategy, check function), optionally
# followed by a problem that has a path (for the deliberate bugs), and a strategy of problems and a check
# for its kernels against their references.
SPACE_CHECKS: dict = {}


def _register_pose_checks() -> None:
    """The pose space's problems and its independent validator (shapely, tests/pose_oracle.py): Hybrid A*'s
    (tests/test_hybrid_astar.py), and a state lattice's, whose vehicle carries a control set
    (tests/test_state_lattice.py)."""
    import test_hybrid_astar as hybrid
    import test_state_lattice as lattice

    def suite(spec: AlgorithmSpec):
        return lattice if "lattice" in spec.reads else hybrid

    # A state lattice has no compiled engine yet: the kernel checks are Hybrid A*'s.
    SPACE_CHECKS["poses"] = (lambda spec: suite(spec).conformance_problems(spec),
                             lambda spec, backend, problem: suite(spec).check_pose_conformance(spec, backend, problem),
                             lambda spec: suite(spec).sample_problem(spec),
                             hybrid.kernel_problems, hybrid.check_pose_kernel_matches_reference)


_register_pose_checks()


def problems(spec: AlgorithmSpec, max_side: int = 16):
    """A random problem for ``spec``: a grid and ends in its space, and options among those it supports."""
    space = spec.spaces[0]
    if space in SPACE_CHECKS:
        return SPACE_CHECKS[space][0](spec)
    return grid_problems(spec, max_side)


@st.composite
def grid_problems(draw, spec: AlgorithmSpec, max_side: int = 16):
    """A random grid, start, goal and options among those ``spec`` supports."""
    rows, cols = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["random", "random", "corridors", "checker"]))
    if kind == "random":
        blocked = rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    elif kind == "corridors":  # one-cell corridors: every other row a wall with one gap
        blocked = np.zeros((rows, cols), dtype=bool)
        for r in range(1, rows, 2):
            blocked[r] = True
            blocked[r, rng.integers(cols)] = False
    else:  # diagonal gaps everywhere: the corner rule decides most moves
        blocked = (np.add.outer(np.arange(rows), np.arange(cols)) % 2 == 1) & (rng.random((rows, cols)) < 0.7)
    nodes = draw(st.sampled_from(spec.nodes))
    extra = 1 if nodes == "corners" else 0  # grid corners run from 0 to rows, cols
    start = (draw(st.integers(0, rows - 1 + extra)), draw(st.integers(0, cols - 1 + extra)))
    goal = draw(st.one_of(st.just(start), st.tuples(st.integers(0, rows - 1 + extra), st.integers(0, cols - 1 + extra))))
    if draw(st.integers(0, 3)) > 0:  # mostly between free cells (corners: with a free cell beside them)
        for r, c in (start, goal):
            blocked[min(r, rows - 1), min(c, cols - 1)] = False
    cost = None
    if spec.cell_costs and draw(st.booleans()):
        cost = draw(st.sampled_from([0.5, 1.0])) + rng.random((rows, cols)) * draw(st.sampled_from([1.0, 3.0]))
    options = {
        "algorithm": spec.name,
        "neighborhood": draw(st.sampled_from(spec.neighborhoods)),
        "corner_cutting": "never" if nodes == "corners" else draw(st.sampled_from(spec.corner_rules)),
    }
    if nodes != "centers":
        options["nodes"] = nodes
    if spec.uses_heuristic:
        options["heuristic"] = draw(st.sampled_from(list(HEURISTICS)))
    if spec.uses_weight:
        options["weight"] = draw(st.sampled_from([1.0, 1.0, 1.5, 3.0]))
    return blocked, cost, start, goal, options


def expected_status(blocked, start, goal, dist) -> PlanStatus:
    if blocked[start]:
        return PlanStatus.START_BLOCKED
    if blocked[goal]:
        return PlanStatus.GOAL_BLOCKED
    return PlanStatus.FOUND if math.isfinite(dist[goal]) else PlanStatus.NO_PATH


def corner_blocked(blocked) -> np.ndarray:
    """The grid corners with no free cell around them (off-map cells count as blocked), computed here."""
    rows, cols = blocked.shape
    out = np.ones((rows + 1, cols + 1), dtype=bool)
    for i in range(rows + 1):
        for j in range(cols + 1):
            for r, c in ((i - 1, j - 1), (i - 1, j), (i, j - 1), (i, j)):
                if 0 <= r < rows and 0 <= c < cols and not blocked[r, c]:
                    out[i, j] = False
    return out


def check_conformance(spec: AlgorithmSpec, backend: str, problem) -> gridnav.PlanResult:
    """Every promise of ``spec`` on one problem; returns the result for further checks."""
    space = spec.space_name(resolve(**problem[-1])[1])
    if space in SPACE_CHECKS:
        return SPACE_CHECKS[space][1](spec, backend, problem)
    blocked, cost, start, goal, options = problem
    grid = gridnav.Grid(blocked, cost)
    n, rule = options["neighborhood"], options["corner_cutting"]
    corners = options.get("nodes") == "corners"
    result = gridnav.plan(grid, start, goal, backend=backend, **options)
    assert result.algorithm == spec.name and result.backend == backend
    if corners:  # reachable where the exact any-angle shortest path is finite
        node_blocked = corner_blocked(blocked)
        dist = np.full(node_blocked.shape, np.inf)
        if not node_blocked[start] and not node_blocked[goal]:
            dist[goal] = shortest_any_angle(blocked, start, goal, "corners")
        assert result.status is expected_status(node_blocked, start, goal, dist), (options, start, goal)
    else:
        dist = distances_from(blocked, start, n, rule, cost) if not blocked[start] else np.full(blocked.shape, np.inf)
        assert result.status is expected_status(blocked, start, goal, dist), (options, start, goal)
    assert bool(result) is (result.status is PlanStatus.FOUND)
    if not result:
        assert result.path_nodes == 0 and math.isnan(result.length) and math.isnan(result.cost)
        return result
    if spec.path_kind == "cells":
        walked = check_path(blocked, result.path, start, goal, n, rule, cost)
    elif corners:
        walked = check_corner_polyline(blocked, result.path, start, goal, cost)
    else:
        walked = check_polyline(blocked, result.path, start, goal, rule, cost)
    assert walked == pytest.approx(result.cost, rel=1e-9, abs=1e-12)
    optimum = dist[goal]
    if spec.path_kind == "polyline":
        # Nothing beats the exact Euclidean shortest path (through pinch points too for "always"),
        # times the cheapest cell on a cost grid.
        shortest = dist[goal] if corners else shortest_any_angle(blocked, start, goal, "centers", rule == "always")
        assert result.length >= shortest - 1e-9 * max(1.0, shortest), (options, result.path.tolist(), shortest)
        optimum = shortest * grid.min_cost
    assert result.cost >= optimum - 1e-9 * max(1.0, optimum)  # nothing beats the optimum
    bound = spec.cost_bound(resolve(**options)[1])
    if bound is not None:
        assert result.cost <= bound * optimum + 1e-9 * max(1.0, optimum), (options, result.cost, optimum)
    if spec.optimality == "fewest_steps":
        steps = distances_from(blocked, start, n, rule, unit=True)
        assert result.path_nodes - 1 == steps[goal]
    if start == goal:
        assert result.path.tolist() == [list(start)] and result.length == 0.0
    states = int((~node_blocked).sum()) if corners else grid.free_count
    assert 1 <= result.expanded <= result.visited
    # visited counts distinct states, so at most the free ones; D* Lite counts entries into its open list
    # (contract.md, "Replanning"), and with a heuristic that is not consistent for the neighbourhood a cell
    # can leave the list and come back, so only a consistent heuristic bounds it by the free cells.
    h = resolve(**options)[1].heuristic
    if not spec.stateful or not spec.reads_option("heuristic") or HEURISTICS[h].consistent[n]:
        assert result.visited <= states, (options, start, goal)
    return result


def kernel_problems(spec: AlgorithmSpec):
    """A random problem for comparing ``spec``'s kernel with its reference (a space's own, when it brings them)."""
    checks = SPACE_CHECKS.get(spec.spaces[0], ())
    return checks[3](spec) if len(checks) > 4 else problems(spec)


def check_kernel_matches_reference(problem) -> None:
    checks = SPACE_CHECKS.get(resolve(**problem[-1])[0].space_name(resolve(**problem[-1])[1]), ())
    if len(checks) > 4:
        return checks[4](problem)
    blocked, cost, start, goal, options = problem
    grid = gridnav.Grid(blocked, cost)
    for trace in (False, True):
        fast = gridnav.plan(grid, start, goal, backend="numba", trace=trace, **options)
        slow = gridnav.plan(grid, start, goal, backend="python", trace=trace, **options)
        assert (fast.status, fast.expanded, fast.visited) == (slow.status, slow.expanded, slow.visited)
        assert fast.path.tolist() == slow.path.tolist()
        if slow:
            assert (fast.cost, fast.length) == (slow.cost, slow.length)
        if trace:
            assert fast.trace.equals(slow.trace)


def check_refusals(spec: AlgorithmSpec) -> int:
    """Every option value outside ``spec`` is refused, naming the supported ones; returns how many were tried."""
    tried = 0
    grid = gridnav.Grid(np.zeros((3, 3), dtype=bool))
    # Without the moves family its values are refused by name below; the supported-value checks are for readers.
    reads_moves = "moves" in spec.reads
    for n in set(gridnav.neighborhoods.NEIGHBORHOODS) - set(spec.neighborhoods) if reads_moves else ():
        with pytest.raises(gridnav.InvalidRequestError, match=f"supports neighborhood {spec.neighborhoods[0]}"):
            gridnav.Planner(grid, algorithm=spec.name, neighborhood=n, corner_cutting=spec.corner_rules[0])
        tried += 1
    for rule in set(ALL_RULES) - set(spec.corner_rules) if reads_moves else ():
        with pytest.raises(gridnav.InvalidRequestError, match=f"supports corner_cutting '{spec.corner_rules[0]}'"):
            gridnav.Planner(grid, algorithm=spec.name, neighborhood=spec.neighborhoods[-1], corner_cutting=rule)
        tried += 1
    # An option of a family the algorithm does not read is refused by name (the family's default included).
    for family in set(gridnav.options.FAMILIES) - {"search"} - set(spec.reads):
        for option in gridnav.options.family_options(family):
            value = gridnav.options.OPTIONS[option].default
            with pytest.raises(gridnav.InvalidRequestError, match=f"reads no {option} option"):
                gridnav.Planner(grid, algorithm=spec.name, **{option: value})
            tried += 1
    if "corners" in spec.nodes:
        for rule in set(ALL_RULES) - {"never"}:
            with pytest.raises(gridnav.InvalidRequestError, match="corner_cutting must stay 'never'"):
                gridnav.Planner(grid, algorithm=spec.name, neighborhood=spec.neighborhoods[-1], corner_cutting=rule,
                                nodes="corners")
            tried += 1
    if "corners" in spec.nodes:
        with pytest.raises(gridnav.InvalidRequestError, match="with nodes='corners' leave it at 0"):
            gridnav.Planner(grid, algorithm=spec.name, neighborhood=spec.neighborhoods[-1], nodes="corners",
                            sight_clearance=1.0)
        tried += 1
    if not spec.cell_costs:
        costly = gridnav.Grid(np.zeros((3, 3), dtype=bool), np.ones((3, 3)))
        moves = ({"neighborhood": spec.neighborhoods[-1], "corner_cutting": spec.corner_rules[0]}
                 if "moves" in spec.reads else {})
        with pytest.raises(gridnav.InvalidRequestError, match="uniform-cost grids only"):
            gridnav.Planner(costly, algorithm=spec.name, **moves)
        tried += 1
    return tried


@pytest.mark.parametrize("name, backend", cases())
def test_every_algorithm_keeps_its_promises(name, backend):
    spec = ALGORITHMS[name]

    @settings(max_examples=250)
    @given(problems(spec))
    def run(problem):
        check_conformance(spec, backend, problem)

    run()


@pytest.mark.kernel
@pytest.mark.parametrize("name", [n for n, s in ALGORITHMS.items() if s.kernel is not None])
def test_every_kernel_matches_its_reference(name):
    spec = ALGORITHMS[name]

    @settings(max_examples=150)
    @given(kernel_problems(spec))
    def run(problem):
        check_kernel_matches_reference(problem)

    run()


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_options_outside_the_capabilities_are_refused(name):
    check_refusals(ALGORITHMS[name])


def benchmark_cases() -> list[tuple[str, str]]:
    """The cases that plan under the Moving AI rules: 8 neighbours, no corner cutting."""
    return [(n, b) for n, b in cases() if 8 in ALGORITHMS[n].neighborhoods and "never" in ALGORITHMS[n].corner_rules
            and "moves" in ALGORITHMS[n].reads]


@pytest.mark.slow
@pytest.mark.parametrize("name, backend", benchmark_cases())
def test_moving_ai_sample_meets_the_published_optima(name, backend):
    """The small Moving AI maps, every 8th scenario, under the benchmark's rules: valid, never shorter, within bound."""
    from gridnav import load_map, load_scenarios

    spec = ALGORITHMS[name]
    options = {"algorithm": name} | ({"heuristic": "octile"} if spec.uses_heuristic else {})
    bound = spec.cost_bound(resolve(**options)[1])
    checked = 0
    for scen, map_name in (("arena.map.scen", "arena.map"), ("den312d.map.scen", "den312d.map"),
                           ("maze-32-32-2-random-1.scen", "maze-32-32-2.map")):
        grid = load_map(oracle_path("movingai", map_name))
        planner = gridnav.Planner(grid, backend=backend, **options)
        for s in load_scenarios(oracle_path("movingai", scen))[::8]:
            result = planner.plan(s.start, s.goal)
            assert result, (scen, s.line)
            if spec.path_kind == "cells":
                check_path(grid.blocked, result.path, s.start, s.goal, 8, "never")
                assert result.length >= s.optimal_length - published_tolerance(s), (scen, s.line)
            else:  # any-angle: the published optima are 8-neighbour lengths, which it may beat
                check_polyline(grid.blocked, result.path, s.start, s.goal, "never")
                assert result.length >= math.dist(s.start, s.goal) - 1e-9, (scen, s.line)
            tolerance = published_tolerance(s)
            if bound is not None:
                assert result.length <= bound * s.optimal_length + tolerance, (scen, s.line)
            checked += 1
    assert checked > 100


# ----------------------------------------------------------------------- a toy plug-in
class NaiveUniformCost:
    """A toy algorithm defined only here: Dijkstra by scanning a list, 4 neighbours, uniform cost."""

    def __init__(self, grid, options):
        self.grid = grid

    def search(self, start, goal, trace):
        blocked = self.grid.blocked
        rows, cols = blocked.shape
        g, parent, open_cells, closed, expanded = {start: 0.0}, {start: None}, [start], set(), 0
        while open_cells:
            node = min(open_cells, key=lambda c: (g[c], c))
            open_cells.remove(node)
            closed.add(node)
            expanded += 1
            if node == goal:
                path = [node]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])
                return outcome(PlanStatus.FOUND, np.array(path[::-1]), g[goal], expanded, len(g))
            for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
                nxt = (node[0] + dr, node[1] + dc)
                if 0 <= nxt[0] < rows and 0 <= nxt[1] < cols and not blocked[nxt] and nxt not in closed:
                    if nxt not in g or g[node] + 1 < g[nxt]:
                        if nxt not in g:
                            open_cells.append(nxt)
                        g[nxt], parent[nxt] = g[node] + 1, node
        return outcome(PlanStatus.NO_PATH, expanded=expanded, visited=len(g))


TOY = AlgorithmSpec(
    "toy_uniform_cost", "a list-scanning Dijkstra, 4 neighbours, uniform cost (test only)",
    reference=f"{__name__}:NaiveUniformCost", neighborhoods=(4,), corner_rules=("never",), cell_costs=False,
    reads=("moves",), trace=False,
)


@pytest.fixture
def toy():
    register_algorithm(TOY)
    yield TOY
    unregister_algorithm(TOY.name)


def test_a_toy_algorithm_registered_alone_is_validated_run_and_checked(toy):
    grid = gridnav.Grid(np.zeros((4, 4), dtype=bool))
    # Validated from its declaration: 8 neighbours, corner cutting and costs are refused.
    # neighbourhood 8, corner rules 'one' and 'always', the options it does not read (heuristic, weight,
    # nodes, sight_clearance, the kinematic family's vehicle, heading_bins, goal_tolerance, the lattice family's
    # allow_reverse), cell costs
    assert check_refusals(toy) == 12
    with pytest.raises(gridnav.InvalidRequestError, match="has no compiled kernel"):
        gridnav.Planner(grid, algorithm=toy.name, neighborhood=4, backend="numba")
    with pytest.raises(gridnav.InvalidRequestError, match="cannot record a trace"):
        gridnav.plan(grid, (0, 0), (1, 1), algorithm=toy.name, neighborhood=4, trace=True)
    # Run through the pipeline: blocked ends are the pipeline's statuses, metrics are attached.
    blocked = np.zeros((4, 4), dtype=bool)
    blocked[0, 0] = True
    assert gridnav.plan(gridnav.Grid(blocked), (0, 0), (3, 3), algorithm=toy.name, neighborhood=4).status \
        is PlanStatus.START_BLOCKED
    result = gridnav.plan(grid, (0, 0), (3, 3), algorithm=toy.name, neighborhood=4)
    assert result.backend == "python" and result.length == 6.0 and result.turns >= 1
    # "auto" runs the reference when there is no kernel; the CLI offers it.
    from gridnav.cli import main  # noqa: F401  (the choices are read from the registry at each call)
    from gridnav.cli._params import _click_type
    assert toy.name in _click_type(gridnav.options.OPTIONS["algorithm"]).choices

    # And it gets the conformance checks by being registered.
    @settings(max_examples=150)
    @given(problems(toy))
    def run(problem):
        check_conformance(toy, "python", problem)

    run()


def test_the_conformance_checks_catch_a_wrong_algorithm(toy):
    """A deliberate bug (the toy returns a longer detour) is caught: the suite can fail."""
    original = NaiveUniformCost.search

    def detour(self, start, goal, trace):
        result = original(self, start, goal, trace)
        if result.status is PlanStatus.FOUND and len(result.path) >= 2:
            path = result.path
            back = np.array([path[1], path[0]])  # step forward and back: still legal, but longer
            return changed(result, path=np.concatenate([path[:1], back, path[1:]]), cost=result.cost + 2.0)
        return result

    NaiveUniformCost.search = detour
    try:
        grid = gridnav.Grid(np.zeros((3, 3), dtype=bool))
        with pytest.raises(AssertionError):
            check_conformance(toy, "python", (grid.blocked.copy(), None, (0, 0), (2, 2),
                                              {"algorithm": toy.name, "neighborhood": 4, "corner_cutting": "never"}))
    finally:
        NaiveUniformCost.search = original


# ------------------------------------------------ the checks catch a deliberate bug in every algorithm
def changed(result, **fields):
    """An engine's result with some of its fields replaced (the length is measured again from a new path)."""
    values = {"path": result.path, "cost": result.cost, "expanded": result.expanded, "visited": result.visited,
              "trace": result.trace, "extras": result.extras} | fields
    length = None if "path" in fields else result.length  # a pose path's length is along its arcs
    return outcome(fields.get("status", result.status), values["path"], values["cost"], values["expanded"],
                   values["visited"], values["trace"], length, values["extras"])


def _detour(result, grid):
    """Step forward and back at the start: a legal path, but two moves longer and costlier."""
    path = result.path
    back = np.array([path[1], path[0]])
    first_step = (math.sqrt(2.0) if np.all(path[1] != path[0]) else 1.0)
    extra = first_step * ((1.0 if grid.cost is None else grid.cost[tuple(path[1])])
                          + (1.0 if grid.cost is None else grid.cost[tuple(path[0])]))
    return changed(result, path=np.concatenate([path[:1], back, path[1:]]), cost=result.cost + extra)


def _skip_a_cell(result, grid):
    return changed(result, path=np.delete(result.path, 1, axis=0))  # a jump of two cells: an illegal move


def _cost_off(result, grid):
    return changed(result, cost=result.cost + 0.5)  # the reported cost is not the path's


def _no_path(result, grid):
    return outcome(PlanStatus.NO_PATH, expanded=result.expanded, visited=result.visited)  # a path exists


def _nothing_visited(result, grid):
    return changed(result, visited=0)  # the start is always visited


DELIBERATE_BUGS = {"detour": _detour, "skip_a_cell": _skip_a_cell, "cost_off": _cost_off, "no_path": _no_path,
                   "nothing_visited": _nothing_visited}


def bugs_the_spec_must_catch(spec: AlgorithmSpec) -> list[str]:
    """Every spec's checks catch a wrong cost, status or count; a cell path also a skipped cell; and an
    algorithm that promises a bound or a step count also a legal but longer detour."""
    bugs = ["cost_off", "no_path", "nothing_visited"]
    if spec.path_kind == "cells":
        bugs.append("skip_a_cell")
    moves = {"neighborhood": spec.neighborhoods[-1], "corner_cutting": spec.corner_rules[0]} if "moves" in spec.reads \
        else {}
    _, options = resolve(algorithm=spec.name, **moves)
    if spec.path_kind == "cells" and (spec.cost_bound(options) is not None or spec.optimality == "fewest_steps"):
        bugs.append("detour")
    return bugs


def deliberate_bug_cases():
    return [(name, backend, bug) for name, backend in cases() for bug in bugs_the_spec_must_catch(ALGORITHMS[name])]


@pytest.mark.parametrize("name, backend, bug", deliberate_bug_cases())
def test_the_conformance_checks_catch_a_deliberate_bug_in_each_algorithm(name, backend, bug, monkeypatch):
    """The implementation that runs is wrapped to return a wrong outcome; check_conformance must fail.

    Without the bug the same problem passes, so the failure is the bug's, not the problem's.
    """
    spec = ALGORITHMS[name]
    cls = spec.implementation("kernel" if backend == "numba" else "reference")
    blocked = np.zeros((4, 4), dtype=bool)
    problem = (blocked, None, (0, 0), (3, 3), {"algorithm": name, "neighborhood": spec.neighborhoods[-1],
                                               "corner_cutting": spec.corner_rules[0]})
    checks = SPACE_CHECKS.get(spec.spaces[0], ())
    if len(checks) > 2:  # a space with its own problems brings one that has a path, for the algorithm
        problem = checks[2](spec)
    check_conformance(spec, backend, problem)  # the honest implementation passes
    honest = cls.search
    grid = gridnav.Grid(blocked)

    def buggy(self, start, goal, trace=False):
        return DELIBERATE_BUGS[bug](honest(self, start, goal, trace), grid)

    monkeypatch.setattr(cls, "search", buggy)
    with pytest.raises(AssertionError):
        check_conformance(spec, backend, problem)


def test_every_registered_algorithm_has_deliberate_bugs_its_checks_catch():
    for name, spec in ALGORITHMS.items():
        assert len(bugs_the_spec_must_catch(spec)) >= 3, name
    assert {name for name, _, _ in deliberate_bug_cases()} == set(ALGORITHMS)


@pytest.mark.kernel
@pytest.mark.parametrize("name", [n for n, s in ALGORITHMS.items() if s.kernel is not None])
def test_the_kernel_check_catches_a_kernel_that_differs_from_its_reference(name, monkeypatch):
    """A kernel that reports one expansion fewer still keeps every promise; only the comparison with
    its reference can tell, and it does."""
    if not numba_available():
        pytest.skip("numba cannot be imported here")
    spec = ALGORITHMS[name]
    cls = spec.implementation("kernel")
    blocked = np.zeros((5, 5), dtype=bool)
    problem = (blocked, None, (0, 0), (4, 4), {"algorithm": name, "neighborhood": spec.neighborhoods[-1],
                                               "corner_cutting": spec.corner_rules[0]})
    checks = SPACE_CHECKS.get(spec.spaces[0], ())
    if len(checks) > 2:  # a space with its own problems brings one that has a path
        problem = checks[2](spec)
    check_kernel_matches_reference(problem)
    honest = cls.search

    def buggy(self, start, goal, trace=False):
        result = honest(self, start, goal, trace)
        if result.expanded > 1:
            return changed(result, expanded=result.expanded - 1)
        return changed(result, visited=result.visited + 1)  # one expansion: one bin more than it reached

    monkeypatch.setattr(cls, "search", buggy)
    check_conformance(spec, "numba", problem)  # still within its promises ...
    with pytest.raises(AssertionError):
        check_kernel_matches_reference(problem)  # ... but not its reference's result
