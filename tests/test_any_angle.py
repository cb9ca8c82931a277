"""Any-angle planning (Theta*, Lazy Theta*) and its geometry against the exact oracles of ``oracle.py``.

* maps built to break line of sight (thin walls with gaps, diagonal gaps, one-cell
  corridors, obstacles on the map border): every path is a valid polyline under the
  rule of its node convention, never shorter than the exact Euclidean shortest path;
* the length ratio to that exact shortest path, over many seeded random maps;
* the geometry module (corner line of sight, segment costs) against the oracle's
  separating-axis test and exact rational integrals; the compiled walk against it.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridnav
from gridnav.backends import numba_available
from gridnav.geometry import segment_cost, vertex_line_of_sight

from oracle import (
    check_corner_polyline, check_polyline, doubled, distances_from, segment_cells_exact, sees, shortest_any_angle,
)

ANY_ANGLE = ("theta_star", "lazy_theta_star")
BACKENDS = ["python"] + (["numba"] if numba_available() else [])


@st.composite
def hostile_maps(draw, max_side: int = 14):
    """Maps that try to make a straight line cut a corner or slip through a wall."""
    rows, cols = draw(st.integers(2, max_side)), draw(st.integers(2, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["thin_walls", "diagonal_gaps", "corridors", "border"]))
    blocked = np.zeros((rows, cols), dtype=bool)
    if kind == "thin_walls":  # one-cell walls, each with a gap or two
        for _ in range(draw(st.integers(1, 4))):
            if rng.random() < 0.5:
                r = int(rng.integers(rows))
                blocked[r, :] = True
                blocked[r, rng.integers(cols, size=int(rng.integers(1, 3)))] = False
            else:
                c = int(rng.integers(cols))
                blocked[:, c] = True
                blocked[rng.integers(rows, size=int(rng.integers(1, 3))), c] = False
    elif kind == "diagonal_gaps":  # blocked cells touching only at corners
        blocked = (np.add.outer(np.arange(rows), np.arange(cols)) % 2 == 0) & (rng.random((rows, cols)) < 0.8)
    elif kind == "corridors":  # one-cell corridors between walls
        for r in range(1, rows, 2):
            blocked[r] = True
            blocked[r, rng.integers(cols)] = False
    else:  # obstacles on the border, a few inside
        blocked[0, :] = rng.random(cols) < 0.6
        blocked[-1, :] = rng.random(cols) < 0.6
        blocked[:, 0] |= rng.random(rows) < 0.6
        blocked[:, -1] |= rng.random(rows) < 0.6
        blocked |= rng.random((rows, cols)) < 0.15
    nodes = draw(st.sampled_from(["centers", "corners"]))
    extra = 1 if nodes == "corners" else 0
    start = (draw(st.integers(0, rows - 1 + extra)), draw(st.integers(0, cols - 1 + extra)))
    goal = (draw(st.integers(0, rows - 1 + extra)), draw(st.integers(0, cols - 1 + extra)))
    for r, c in (start, goal):
        blocked[min(r, rows - 1), min(c, cols - 1)] = False
    cost = None
    if draw(st.booleans()):
        cost = 0.5 + rng.random((rows, cols)) * 4.0
    rule = "never" if nodes == "corners" else draw(st.sampled_from(["never", "one", "always"]))
    return blocked, cost, start, goal, nodes, rule


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("algorithm", ANY_ANGLE)
def test_no_path_ever_crosses_a_blocked_cell(algorithm, backend):
    @settings(max_examples=80)
    @given(hostile_maps())
    def run(problem):
        blocked, cost, start, goal, nodes, rule = problem
        grid = gridnav.Grid(blocked, cost)
        result = gridnav.plan(grid, start, goal, algorithm=algorithm, nodes=nodes, corner_cutting=rule,
                              backend=backend)
        if nodes == "corners":
            shortest = shortest_any_angle(blocked, start, goal, "corners")
            assert bool(result) == math.isfinite(shortest), (result, shortest)
        else:
            reachable = distances_from(blocked, start, 8, rule)[goal]
            assert bool(result) == math.isfinite(reachable), result
            shortest = shortest_any_angle(blocked, start, goal, "centers", rule == "always") if result else math.inf
        if not result:
            return
        if nodes == "corners":
            walked = check_corner_polyline(blocked, result.path, start, goal, cost)
        else:
            walked = check_polyline(blocked, result.path, start, goal, rule, cost)
        assert walked == pytest.approx(result.cost, rel=1e-9, abs=1e-12)
        assert result.length >= shortest - 1e-9
        assert result.cost >= shortest * grid.min_cost - 1e-9
        assert result.turns <= result.path_nodes - 2 or result.path_nodes < 3

    run()


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba cannot be imported here")
@pytest.mark.parametrize("algorithm", ANY_ANGLE)
def test_the_kernel_is_the_reference_on_hostile_maps(algorithm):
    """Same path, cost (to the last bit), counts and trace, with costs, corners and every corner rule."""
    @settings(max_examples=60)
    @given(hostile_maps())
    def run(problem):
        blocked, cost, start, goal, nodes, rule = problem
        grid = gridnav.Grid(blocked, cost)
        fast, slow = (gridnav.plan(grid, start, goal, algorithm=algorithm, nodes=nodes, corner_cutting=rule,
                                   backend=backend, trace=True) for backend in ("numba", "python"))
        assert (fast.status, fast.path.tolist(), fast.expanded, fast.visited) == (
            slow.status, slow.path.tolist(), slow.expanded, slow.visited)
        assert fast.cost == slow.cost or (math.isnan(fast.cost) and math.isnan(slow.cost))
        assert fast.trace.equals(slow.trace)

    run()


def random_problems(n: int, seed: int, nodes: str):
    rng = np.random.default_rng(seed)
    made = 0
    while made < n:
        rows, cols = (int(v) for v in rng.integers(8, 25, 2))
        blocked = rng.random((rows, cols)) < rng.choice([0.1, 0.2, 0.3])
        extra = 1 if nodes == "corners" else 0
        start = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
        goal = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
        shortest = shortest_any_angle(blocked, start, goal, nodes) if nodes == "corners" else None
        if shortest is not None and not (math.isfinite(shortest) and shortest > 4):
            continue
        yield blocked, start, goal, shortest
        made += 1


@pytest.mark.parametrize("algorithm, mean_bound", [("theta_star", 1.01), ("lazy_theta_star", 1.015)])
def test_corner_paths_are_close_to_the_exact_shortest_path(algorithm, mean_bound):
    """Never shorter than the exact optimum, and on average within about a percent of it on random maps."""
    ratios = []
    for blocked, start, goal, shortest in random_problems(100, seed=11, nodes="corners"):
        result = gridnav.plan(gridnav.Grid(blocked), start, goal, algorithm=algorithm, nodes="corners")
        assert result, (start, goal)
        assert result.length >= shortest - 1e-9
        ratios.append(result.length / shortest)
    ratios = np.array(ratios)
    assert ratios.mean() <= mean_bound and ratios.max() < 1.2, (ratios.mean(), ratios.max())
    # And clearly shorter than the best 8-neighbour path on the same maps (which is ~4-8 % longer).
    assert ratios.mean() < 1.03


def test_theta_star_beats_the_eight_neighbour_optimum_on_an_open_map():
    grid = gridnav.Grid(np.zeros((20, 30), dtype=bool))
    for nodes in ("centers", "corners"):
        result = gridnav.plan(grid, (0, 0), (13, 29), algorithm="theta_star", nodes=nodes)
        assert result.path.tolist() == [[0, 0], [13, 29]] and result.length == math.hypot(13, 29)
        assert result.turns == 0
    assert gridnav.plan(grid, (0, 0), (13, 29)).length > math.hypot(13, 29) + 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_corner_paths_run_along_walls_but_never_through_a_diagonal_pinch(backend):
    blocked = np.zeros((4, 4), dtype=bool)
    blocked[1, 1] = blocked[2, 2] = True  # touching only at corner (2, 2)
    grid = gridnav.Grid(blocked)
    assert not vertex_line_of_sight(blocked, (1, 3), (3, 1)) and not vertex_line_of_sight(blocked, (0, 4), (4, 0))
    assert vertex_line_of_sight(blocked, (2, 2), (0, 4))  # leaving the pinch point into a free cell
    result = gridnav.plan(grid, (1, 3), (3, 1), algorithm="theta_star", nodes="corners", backend=backend)
    assert result and [2, 2] not in result.path.tolist()[1:-1]
    check_corner_polyline(blocked, result.path, (1, 3), (3, 1))
    assert result.length > math.dist((1, 3), (3, 1))  # the straight line through (2, 2) is refused
    # Starting at the pinch point itself is allowed: the path leaves into a free cell.
    assert gridnav.plan(grid, (2, 2), (0, 4), algorithm="theta_star", nodes="corners").length == math.dist((2, 2), (0, 4))
    # Along an obstacle edge: allowed when one side is free, refused between two blocked cells.
    wall = np.zeros((3, 3), dtype=bool)
    wall[1, :] = True
    assert vertex_line_of_sight(wall, (1, 0), (1, 3)) and vertex_line_of_sight(wall, (2, 0), (2, 3))
    wall[0, :] = True
    assert not vertex_line_of_sight(wall, (1, 0), (1, 3))
    # Along the map border: the off-map side counts as blocked.
    border = np.zeros((2, 2), dtype=bool)
    assert vertex_line_of_sight(border, (0, 0), (0, 2))
    border[0, 1] = True
    assert not vertex_line_of_sight(border, (0, 0), (0, 2))


def test_corner_start_and_goal_statuses_and_bounds():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[:2, :2] = True
    grid = gridnav.Grid(blocked)
    assert gridnav.plan(grid, (1, 1), (3, 3), algorithm="theta_star", nodes="corners").status.value == "START_BLOCKED"
    assert gridnav.plan(grid, (3, 3), (0, 0), algorithm="theta_star", nodes="corners").status.value == "GOAL_BLOCKED"
    assert gridnav.plan(grid, (0, 2), (3, 3), algorithm="theta_star", nodes="corners")  # a free cell beside it
    with pytest.raises(gridnav.OutOfBoundsError, match=r"goal corner \(4, 0\) is outside the 3x3 grid's corners"):
        gridnav.plan(grid, (0, 3), (4, 0), algorithm="theta_star", nodes="corners")
    with pytest.raises(gridnav.InvalidRequestError, match="start must be an"):
        gridnav.plan(grid, (0.5, 3), (3, 0), algorithm="theta_star", nodes="corners")
    with pytest.raises(gridnav.InvalidRequestError, match="'astar' reads no nodes option.*theta_star, lazy_theta_star read it"):
        gridnav.plan(grid, (0, 3), (3, 0), nodes="corners")
    with pytest.raises(gridnav.UnknownOptionError, match="nodes"):
        gridnav.plan(grid, (0, 3), (3, 0), algorithm="theta_star", nodes="vertices")


def test_costs_are_charged_per_metre_so_diagonals_are_not_under_charged():
    """A segment pays its length inside every cell it crosses, diagonal or not."""
    blocked = np.zeros((1, 4), dtype=bool)
    cost = np.array([[1.0, 2.0, 3.0, 4.0]])
    assert segment_cost(blocked, (0, 0), (0, 3), "centers", "never", cost=cost) == pytest.approx(0.5 + 2 + 3 + 2)
    square = np.zeros((3, 3), dtype=bool)
    expensive = np.full((3, 3), 5.0)
    assert segment_cost(square, (0, 0), (2, 2), "centers", "never", cost=expensive) == pytest.approx(5 * 2 * math.sqrt(2))
    assert segment_cost(square, (0, 0), (3, 3), "corners", "never", cost=expensive) == pytest.approx(5 * 3 * math.sqrt(2))
    # Along an edge a corner path pays the cheaper free cell beside it.
    cheap_row = expensive.copy()
    cheap_row[0] = 1.0
    assert segment_cost(square, (1, 0), (1, 3), "corners", "never", cost=cheap_row) == 3.0
    # A detour through cheap cells beats a straight line through expensive ones.
    field = np.full((9, 9), 10.0)
    field[:, 0] = field[8, :] = 1.0
    result = gridnav.plan(gridnav.Grid(np.zeros((9, 9), dtype=bool), field), (0, 0), (8, 8), algorithm="theta_star")
    assert result.cost < 10 * 8 * math.sqrt(2) and result.length > 8 * math.sqrt(2)
    # Blocked cells are refused whatever their cost.
    wall = np.zeros((3, 3), dtype=bool)
    wall[1, 1] = True
    assert segment_cost(wall, (0, 0), (2, 2), "centers", "always", cost=np.full((3, 3), 1e-3)) == math.inf


def segment_oracle_cost(blocked, a, b, nodes, cost):
    """The integral of the cost along a -> b, from the oracle's rational cell lengths."""
    half = Fraction(1, 2)
    if nodes == "corners":
        pa, pb = (Fraction(a[0]) - half, Fraction(a[1]) - half), (Fraction(b[0]) - half, Fraction(b[1]) - half)
    else:
        pa, pb = a, b
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    return sum(float(share) * length * float(cost[r, c]) for (r, c), share in segment_cells_exact(pa, pb).items())


@settings(max_examples=400)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["centers", "corners"]), st.sampled_from(["never", "one", "always"]))
def test_segment_cost_and_sight_agree_with_the_oracle(seed, nodes, rule):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(1, 9, 2))
    blocked = rng.random((rows, cols)) < 0.3
    cost = 0.5 + rng.random((rows, cols)) * 3
    extra = 1 if nodes == "corners" else 0
    a = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
    b = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
    if nodes == "corners":
        rule = "never"
        visible = sees(blocked, doubled(a, nodes), doubled(b, nodes))
    else:
        blocked[a] = False
        visible = check_polyline_ok(blocked, a, b, rule)
    found = segment_cost(blocked, a, b, nodes, rule, cost)
    assert math.isfinite(found) == visible, (blocked.astype(int), a, b, nodes, rule)
    if visible and (nodes == "centers" or (a[0] != b[0] and a[1] != b[1])):
        assert found == pytest.approx(segment_oracle_cost(blocked, a, b, nodes, cost), rel=1e-12)
    if visible:
        assert segment_cost(blocked, a, b, nodes, rule) == math.hypot(b[0] - a[0], b[1] - a[1])
    if numba_available():
        from gridnav._kernels.sight import NO_SIGHT, sees as compiled_sees, segment
        from gridnav.neighborhoods import CORNER_RULES

        padded = np.ones((rows + 2, cols + 2), dtype=np.uint8)
        padded[1:-1, 1:-1] = blocked
        runs = padded_runs(padded)
        padded_cost = np.ones((rows + 2, cols + 2))
        padded_cost[1:-1, 1:-1] = cost
        compiled = segment(padded.ravel(), padded_cost.ravel(), cols + 2, nodes == "corners", CORNER_RULES[rule], True,
                           a[0], a[1], b[0], b[1])
        assert compiled == (found if visible else NO_SIGHT)  # to the last bit
        assert compiled_sees(padded.ravel(), *runs, cols + 2, nodes == "corners", CORNER_RULES[rule], a[0], a[1], b[0],
                             b[1]) == visible


def padded_runs(padded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The free runs of a padded cell map by :func:`gridnav._kernels.sight.free_runs`, flat as the kernel has them."""
    from gridnav._kernels.sight import free_runs

    flat = padded.ravel()
    along_cols, along_rows = np.zeros_like(flat), np.zeros_like(flat)
    free_runs(flat, padded.shape[1], along_cols, along_rows)
    return along_cols, along_rows


def walk_cell_by_cell(padded: np.ndarray, corners: bool, rule: int, a, b) -> bool:
    """Line of sight by the compiled walk as it was before runs: one cell at a time (the oracle of the test below).

    Every cell entered, in doubled coordinates, with the corner rule (0 never, 1 one, 2 always; corners: one)
    at every corner point passed through; along a grid line (corners) every unit edge needs a free cell
    beside it and no corner passed may be pinched.
    """
    width = padded.shape[1]
    flat = padded.ravel()

    def blocked(r, c):
        return flat[(r + 1) * width + (c + 1)] != 0

    if corners and (a[0] == b[0] or a[1] == b[1]):
        if a == b:
            return True
        i, j = a
        n = abs(b[0] - a[0]) + abs(b[1] - a[1])
        s = 1 if (b[0] - a[0]) + (b[1] - a[1]) > 0 else -1
        for k in range(n):
            if a[0] == b[0]:
                c = j + k * s + (0 if s > 0 else -1)
                side1, side2 = (i - 1, c), (i, c)
            else:
                r = i + k * s + (0 if s > 0 else -1)
                side1, side2 = (r, j - 1), (r, j)
            if blocked(*side1) and blocked(*side2):
                return False
            if k > 0:
                vi, vj = (i, j + k * s) if a[0] == b[0] else (i + k * s, j)
                if (blocked(vi - 1, vj - 1) and blocked(vi, vj)) or (blocked(vi - 1, vj) and blocked(vi, vj - 1)):
                    return False
        return True
    p0 = (2 * a[0], 2 * a[1]) if corners else (2 * a[0] + 1, 2 * a[1] + 1)
    dr, dc = 2 * (b[0] - a[0]), 2 * (b[1] - a[1])
    s_r, s_c = (1 if dr > 0 else -1), (1 if dc > 0 else -1)
    n_r, n_c = abs(dr), abs(dc)
    row = (p0[0] - 1) // 2 if p0[0] % 2 else (p0[0] // 2 if s_r > 0 else p0[0] // 2 - 1)
    col = (p0[1] - 1) // 2 if p0[1] % 2 else (p0[1] // 2 if s_c > 0 else p0[1] // 2 - 1)
    num_r = 1 if p0[0] % 2 else 2
    num_c = 1 if p0[1] % 2 else 2
    rule = 1 if corners else rule
    while True:
        if blocked(row, col):
            return False
        more_r, more_c = num_r < n_r, num_c < n_c
        if not (more_r or more_c):
            return True
        if more_r and more_c and num_r * n_c == num_c * n_r:
            side_row, side_col = not blocked(row + s_r, col), not blocked(row, col + s_c)
            if (rule == 0 and not (side_row and side_col)) or (rule == 1 and not (side_row or side_col)):
                return False
            row, col, num_r, num_c = row + s_r, col + s_c, num_r + 2, num_c + 2
        elif more_r and (not more_c or num_r * n_c < num_c * n_r):
            row, num_r = row + s_r, num_r + 2
        else:
            col, num_c = col + s_c, num_c + 2


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba cannot be imported here")
@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["centers", "corners"]), st.sampled_from([0, 1, 2]),
       st.sampled_from(["small", "wide", "tall", "long runs"]))
def test_the_run_by_run_sight_is_the_cell_by_cell_walk(seed, nodes, rule, shape):
    """The compiled sight (free runs, a run per look-up) answers exactly as the walk one cell at a time and
    as the reference (:func:`gridnav.geometry._walk`), on every slope: shallow and steep segments whose runs
    are longer than a byte holds (``long runs``: 300 cells and more), corner points, grid lines, map borders."""
    from gridnav._kernels.sight import RUN_CAP, sees as compiled_sees
    from gridnav.geometry import _walk
    from gridnav.neighborhoods import CORNER_RULES

    rng = np.random.default_rng(seed)
    few = int(rng.integers(1, 6))
    rows, cols = {"small": (int(rng.integers(1, 12)), int(rng.integers(1, 12))), "wide": (few, 90), "tall": (90, few),
                  "long runs": (few + 1, 2 * RUN_CAP + 40)}[shape]
    if shape == "long runs" and rng.random() < 0.5:
        rows, cols = cols, rows
    blocked = rng.random((rows, cols)) < rng.choice([0.0, 0.005, 0.05, 0.3])
    padded = np.ones((rows + 2, cols + 2), dtype=np.uint8)
    padded[1:-1, 1:-1] = blocked
    runs = padded_runs(padded)
    corners = nodes == "corners"
    rule = 1 if corners else rule
    names = {v: k for k, v in CORNER_RULES.items()}
    extra = 1 if corners else 0
    for _ in range(40):
        a = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
        b = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
        if not corners and blocked[a]:
            continue
        expected = walk_cell_by_cell(padded, corners, rule, a, b)
        assert (_walk(blocked, a, b, nodes, names[rule], None) is not None) == expected
        assert compiled_sees(padded.ravel(), *runs, cols + 2, corners, rule, a[0], a[1], b[0], b[1]) == expected, \
            (blocked.astype(int), a, b, nodes, rule)
        assert compiled_sees(padded.ravel(), *runs, cols + 2, corners, rule, b[0], b[1], a[0], a[1]) == expected \
            or (not corners and blocked[b])


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba cannot be imported here")
@given(st.integers(0, 2**32 - 1))
def test_free_runs_count_the_free_cells_ahead(seed):
    from gridnav._kernels.sight import RUN_CAP

    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(1, 8)), int(rng.integers(1, 2 * RUN_CAP + 20))
    if rng.random() < 0.5:
        rows, cols = cols, rows
    padded = np.ones((rows + 2, cols + 2), dtype=np.uint8)
    padded[1:-1, 1:-1] = rng.random((rows, cols)) < rng.choice([0.0, 0.01, 0.3])
    along_cols, along_rows = (r.reshape(padded.shape) for r in padded_runs(padded))
    for r in range(rows + 2):
        for c in range(cols + 2):
            right = next((k for k in range(cols + 2 - c) if padded[r, c + k]), cols + 2 - c)
            down = next((k for k in range(rows + 2 - r) if padded[r + k, c]), rows + 2 - r)
            assert (along_cols[r, c], along_rows[r, c]) == (min(right, RUN_CAP), min(down, RUN_CAP))


def check_polyline_ok(blocked, a, b, rule) -> bool:
    try:
        check_polyline(blocked, np.array([a, b]), a, b, rule)
    except AssertionError:
        return False
    return True


@pytest.mark.kernel
@pytest.mark.parametrize("nodes", ["centers", "corners"])
def test_a_planner_answers_many_queries_with_one_workspace(nodes):
    rng = np.random.default_rng(5)
    blocked = rng.random((30, 30)) < 0.25
    grid = gridnav.Grid(blocked)
    fast = gridnav.Planner(grid, algorithm="theta_star", nodes=nodes)
    for _ in range(20):
        start, goal = tuple(int(v) for v in rng.integers(0, 30, 2)), tuple(int(v) for v in rng.integers(0, 30, 2))
        one = gridnav.plan(grid, start, goal, algorithm="theta_star", nodes=nodes, backend="python")
        again = fast.plan(start, goal)
        assert (one.status, one.path.tolist(), one.expanded) == (again.status, again.path.tolist(), again.expanded)


@settings(max_examples=60)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["centers", "corners"]))
def test_the_experiments_exact_length_agrees_with_the_independent_oracle(seed, nodes):
    from gridnav.experiments.paper.any_angle import ExactAnyAngle

    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(2, 13, 2))
    blocked = rng.random((rows, cols)) < rng.choice([0.1, 0.25, 0.4])
    extra = 1 if nodes == "corners" else 0
    start = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
    goal = (int(rng.integers(rows + extra)), int(rng.integers(cols + extra)))
    if nodes == "centers":
        blocked[start] = blocked[goal] = False
    expected = shortest_any_angle(blocked, start, goal, nodes)
    found = ExactAnyAngle(blocked).length(start, goal, nodes=nodes)
    assert found == pytest.approx(expected, rel=1e-12) or (math.isinf(found) and math.isinf(expected))


@pytest.mark.kernel
@pytest.mark.parametrize("nodes", ["centers", "corners"])
@pytest.mark.parametrize("algorithm", ANY_ANGLE)
def test_limits_stop_both_engines_at_the_same_place(algorithm, nodes):
    rng = np.random.default_rng(3)
    blocked = rng.random((40, 40)) < 0.2
    blocked[0, 0] = blocked[39, 39] = False
    grid = gridnav.Grid(blocked)
    for limit in (0, 1, 7, 50):
        runs = [gridnav.plan(grid, (0, 0), (39, 39), algorithm=algorithm, nodes=nodes, max_expansions=limit,
                             backend=b, trace=True) for b in BACKENDS]
        assert all(r.status.value == "LIMIT_REACHED" and r.expanded == limit for r in runs)
        assert all(r.trace.equals(runs[0].trace) and r.visited == runs[0].visited for r in runs)
    assert gridnav.plan(grid, (0, 0), (39, 39), algorithm=algorithm, nodes=nodes, time_limit_s=0).status.value \
        == "LIMIT_REACHED"
    if numba_available():
        from gridnav._kernels import driver

        whole = gridnav.plan(grid, (0, 0), (39, 39), algorithm=algorithm, nodes=nodes, backend="numba")
        saved = driver.CHUNK_EXPANSIONS
        try:  # resume the compiled search many times: a time limit runs it in chunks (the driver)
            driver.CHUNK_EXPANSIONS = 3
            chunked = gridnav.plan(grid, (0, 0), (39, 39), algorithm=algorithm, nodes=nodes, backend="numba",
                                   time_limit_s=1e9)
        finally:
            driver.CHUNK_EXPANSIONS = saved
        assert (chunked.path.tolist(), chunked.expanded, chunked.cost) == (whole.path.tolist(), whole.expanded, whole.cost)
    assert gridnav.plan(grid, (0, 0), (39, 39), algorithm=algorithm, nodes=nodes).to_dict()["nodes"] == nodes
