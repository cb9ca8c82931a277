"""The geometry module against obvious, independent computations."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gridnav.geometry import count_turns, king_length, line_cells, line_of_sight, path_length, segment_cells

from oracle import moves, segment_cells_exact

KING = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)]


def test_path_length_measures_any_step():
    assert path_length(np.array([[0, 0], [2, 1]])) == math.sqrt(5)  # not 1 (a king-move count would say)
    assert path_length(np.array([[0, 0], [0, 3], [4, 3]])) == 7.0
    assert path_length(np.array([[0.5, 0.5], [3.5, 4.5]])) == 5.0
    assert path_length(np.zeros((1, 2))) == 0.0 and path_length(np.zeros((0, 2))) == 0.0


@given(st.lists(st.sampled_from(KING), min_size=1, max_size=60), st.permutations(range(8)))
def test_king_paths_are_measured_by_the_one_order_free_formula(steps, _):
    path = np.cumsum(np.array([(0, 0), *steps]), axis=0)
    diagonal = sum(1 for dr, dc in steps if dr and dc)
    assert path_length(path) == king_length(len(steps) - diagonal, diagonal)  # exactly, not approximately
    assert path_length(path) == pytest.approx(sum(math.hypot(*s) for s in steps))


@given(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=0, max_size=12))
def test_turns_are_changes_of_direction(points):
    path = np.array(points, dtype=np.int64).reshape(-1, 2)
    directions = []
    for a, b in zip(points, points[1:]):
        d = (b[0] - a[0], b[1] - a[1])
        if d != (0, 0):
            g = math.gcd(*d)
            directions.append((d[0] // g, d[1] // g))  # the unit lattice direction of the segment
    assert count_turns(path) == sum(1 for a, b in zip(directions, directions[1:]) if a != b)


def test_count_turns_of_king_paths_is_unchanged():
    path = np.array([[0, 0], [0, 1], [0, 2], [1, 2], [2, 3], [3, 4]])
    assert count_turns(path) == 2


def test_line_cells_walks_to_the_end_exactly():
    for b in [(0, 0), (3, 0), (0, -5), (2, 7), (-6, 4), (5, 5), (-3, 6)]:
        cells = list(line_cells((0, 0), b))
        assert (cells[-1][:2] if cells else (0, 0)) == b
        for (r1, c1, _), (r2, c2, d) in zip([(0, 0, False), *cells], cells):
            assert max(abs(r2 - r1), abs(c2 - c1)) == 1 and d == (r2 != r1 and c2 != c1)


@settings(max_examples=300)
@given(st.integers(2, 7), st.integers(2, 7), st.integers(0, 2**32 - 1), st.sampled_from(["never", "one", "always"]))
def test_line_of_sight_of_one_step_is_the_legality_of_the_move(rows, cols, seed, rule):
    blocked = np.random.default_rng(seed).random((rows, cols)) < 0.35
    legal = {(r, c, r2, c2) for r, c, r2, c2, _ in moves(blocked, 8, rule)}
    for r in range(rows):
        for c in range(cols):
            for dr, dc in KING:
                r2, c2 = r + dr, c + dc
                expected = (r, c, r2, c2) in legal
                assert line_of_sight(blocked, (r, c), (r2, c2), rule) == expected, (r, c, r2, c2)


def _visible(blocked, a, b, rule):
    """Independent: every open square the segment meets is on the map and free; corner points obey the rule."""
    rows, cols = blocked.shape
    if not (0 <= a[0] < rows and 0 <= a[1] < cols) or blocked[a]:
        return False
    inside = segment_cells_exact(a, b)
    for r, c in inside:
        if not (0 <= r < rows and 0 <= c < cols) or blocked[r, c]:
            return False
    steps = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
    for k in range(1, 2 * steps):
        t = Fraction(k, 2 * steps)
        pr, pc = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        if pr.denominator == 2 and pc.denominator == 2:
            around = [(int(pr - Fraction(1, 2)) + i, int(pc - Fraction(1, 2)) + j) for i in (0, 1) for j in (0, 1)]
            sides = [x for x in around if x not in inside]
            free = sum(0 <= r < rows and 0 <= c < cols and not blocked[r, c] for r, c in sides)
            if free < {"never": 2, "one": 1, "always": 0}[rule]:
                return False
    return True


@settings(max_examples=400)
@given(st.integers(1, 12), st.integers(1, 12), st.integers(0, 2**32 - 1), st.sampled_from(["never", "one", "always"]),
       st.sampled_from([0.1, 0.25, 0.4]))
def test_line_of_sight_agrees_with_exact_rational_geometry(rows, cols, seed, rule, density):
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < density
    for i in range(12):
        off = 1 if i % 4 == 3 else 0  # now and then an end just off the map: never in sight
        a = (int(rng.integers(-off, rows + off)), int(rng.integers(-off, cols + off)))
        b = (int(rng.integers(-off, rows + off)), int(rng.integers(-off, cols + off)))
        assert line_of_sight(blocked, a, b, rule) == _visible(blocked, a, b, rule), (a, b)
        assert line_of_sight(blocked, a, b, rule) == line_of_sight(blocked, b, a, rule)  # symmetric


def _touches(a, b, r, c):
    """Whether the segment meets the closed square of cell (r, c): exact, with Fractions."""
    a0, a1, b0, b1 = (Fraction(v) for v in (*a, *b))
    lo, hi = Fraction(0), Fraction(1)
    for p0, d, low, high in ((a0, b0 - a0, r - Fraction(1, 2), r + Fraction(1, 2)),
                             (a1, b1 - a1, c - Fraction(1, 2), c + Fraction(1, 2))):
        if d == 0:
            if not low <= p0 <= high:
                return False
            continue
        t1, t2 = sorted(((low - p0) / d, (high - p0) / d))
        lo, hi = max(lo, t1), min(hi, t2)
    return lo <= hi


@settings(max_examples=300)
@given(st.tuples(*[st.integers(-6, 34).map(lambda v: v / 4) for _ in range(4)]), st.integers(1, 7), st.integers(1, 7))
def test_segment_cells_are_exactly_the_touched_closed_squares(coords, rows, cols):
    """On grids of any shape (not only square: rows and columns are clipped apart), ends off the grid too."""
    a, b = coords[:2], coords[2:]
    got = {tuple(c) for c in segment_cells(a, b, (rows, cols)).tolist()}
    expected = {(r, c) for r in range(rows) for c in range(cols) if _touches(a, b, r, c)}
    assert got == expected
