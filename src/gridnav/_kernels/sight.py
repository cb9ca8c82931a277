"""Line of sight and segment costs for compiled searches.

:func:`segment` restates :func:`gridnav.geometry._walk` operation for operation
(the same integer walk, the same floating-point sums in the same order), so a
kernel prices a segment to the last bit as the reference does. The map is the
padded cell map of :mod:`gridnav._kernels.engine` flattened: cell ``(r, c)`` is
``(r + 1) * width + (c + 1)`` with ``width = cols + 2``, and the ring is
blocked, so no bounds checks are needed for any segment between nodes on the
map (a corner's cells are rows and columns ``-1 .. rows``, all inside the
padding).

Points are given as node coordinates: a cell centre ``(r, c)`` with
``corners = False``, a grid corner ``(i, j)`` (the top-left corner of cell
``(i, j)``) with ``corners = True``.

:func:`sees` answers whether :func:`segment` finds line of sight, reading
the cells a segment enters as runs along a row or a column, one look-up each
in the map's free runs (:func:`free_runs`, two bytes per padded cell).

:func:`walk_clear` restates :meth:`gridnav.clearance.SegmentClearance.clear`
(with line of sight, or alone) on a second padded byte map, ``bits``:
:data:`OBSTACLE` marks the obstacle cells and :data:`NEAR` the cells whose
centre is near enough an obstacle centre for a segment through them to come
too close (:attr:`gridnav.clearance.SegmentClearance.near`); :func:`keeps` is
:func:`gridnav.clearance.keeps_clearance`, the same integer and floating-point
operations, so both engines accept exactly the same segments.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

__all__ = ["segment", "sees", "free_runs", "walk_clear", "keeps", "clearance_bits", "NO_SIGHT", "RULE_NEVER",
           "RULE_ONE", "RULE_ALWAYS", "OBSTACLE", "NEAR", "RUN_CAP"]

NO_SIGHT = -1.0
# Corner rule codes, as neighborhoods.CORNER_RULES.
RULE_NEVER = 0
RULE_ONE = 1
RULE_ALWAYS = 2
# The longest free run a byte of free_runs holds; a longer run is read in pieces.
RUN_CAP = 255
# sees walks run by run when one axis has at least this many times the other's crossings, else cell by cell.
RUN_SLOPE = 4
# Bits of the clearance map.
OBSTACLE = 1
NEAR = 2


@njit(cache=True, inline="always")
def _blocked(blocked, width, r, c):
    return blocked[(r + 1) * width + (c + 1)] != 0


@njit(cache=True, inline="always")
def _cost(cost, width, r, c):
    return cost[(r + 1) * width + (c + 1)]


@njit(cache=True)
def segment(blocked, cost, width, corners, rule, has_cost, ar, ac, br, bc):
    """The cost of the segment from node ``(ar, ac)`` to ``(br, bc)``, or ``NO_SIGHT`` (-1.0).

    Without ``has_cost`` the cost is the Euclidean length. ``rule`` is the
    corner rule code for cell centres; corners follow the any-angle rule.
    """
    if corners:
        p0r = 2 * ar
        p0c = 2 * ac
        p1r = 2 * br
        p1c = 2 * bc
    else:
        p0r = 2 * ar + 1
        p0c = 2 * ac + 1
        p1r = 2 * br + 1
        p1c = 2 * bc + 1
        if _blocked(blocked, width, ar, ac):
            return NO_SIGHT
    dr = p1r - p0r
    dc = p1c - p0c
    hr = dr // 2
    hc = dc // 2
    length = math.sqrt(float(hr * hr + hc * hc))
    if dr == 0 and dc == 0:
        return 0.0
    s_r = 1 if dr > 0 else -1
    s_c = 1 if dc > 0 else -1
    n_r = abs(dr)
    n_c = abs(dc)
    if corners and (dr == 0 or dc == 0):
        # Along a grid line: every unit edge needs a free cell beside it, and no corner
        # passed through may have two blocked cells touching diagonally.
        i = p0r // 2
        j = p0c // 2
        total = 0.0
        edges = max(n_r, n_c) // 2
        for k in range(edges):
            if dr == 0:
                c = j + k * s_c + (0 if s_c > 0 else -1)
                r1 = i - 1
                c1 = c
                r2 = i
                c2 = c
            else:
                r = i + k * s_r + (0 if s_r > 0 else -1)
                r1 = r
                c1 = j - 1
                r2 = r
                c2 = j
            free1 = not _blocked(blocked, width, r1, c1)
            free2 = not _blocked(blocked, width, r2, c2)
            if not (free1 or free2):
                return NO_SIGHT
            if k > 0:
                if dr == 0:
                    vi = i
                    vj = j + k * s_c
                else:
                    vi = i + k * s_r
                    vj = j
                nw = _blocked(blocked, width, vi - 1, vj - 1)
                ne = _blocked(blocked, width, vi - 1, vj)
                sw = _blocked(blocked, width, vi, vj - 1)
                se = _blocked(blocked, width, vi, vj)
                if (nw and se) or (ne and sw):
                    return NO_SIGHT
            if has_cost:
                x1 = _cost(cost, width, r1, c1) if free1 else math.inf
                x2 = _cost(cost, width, r2, c2) if free2 else math.inf
                total += x1 if x1 <= x2 else x2
        return total if has_cost else length
    if p0r % 2 != 0:
        row = (p0r - 1) // 2
        num_r = 1
    else:
        row = p0r // 2 if s_r > 0 else p0r // 2 - 1
        num_r = 2
    if p0c % 2 != 0:
        col = (p0c - 1) // 2
        num_c = 1
    else:
        col = p0c // 2 if s_c > 0 else p0c // 2 - 1
        num_c = 2
    corner_rule = RULE_ONE if corners else rule
    t_prev = 0.0
    total = 0.0
    while True:
        if _blocked(blocked, width, row, col):
            return NO_SIGHT
        more_r = n_r > 0 and num_r < n_r
        more_c = n_c > 0 and num_c < n_c
        if not (more_r or more_c):
            if has_cost:
                total += (1.0 - t_prev) * _cost(cost, width, row, col)
            break
        if more_r and more_c and num_r * n_c == num_c * n_r:
            side_row_free = not _blocked(blocked, width, row + s_r, col)
            side_col_free = not _blocked(blocked, width, row, col + s_c)
            if corner_rule == RULE_NEVER:
                if not (side_row_free and side_col_free):
                    return NO_SIGHT
            elif corner_rule == RULE_ONE:
                if not (side_row_free or side_col_free):
                    return NO_SIGHT
            t = num_r / n_r
            if has_cost:
                total += (t - t_prev) * _cost(cost, width, row, col)
            row += s_r
            col += s_c
            num_r += 2
            num_c += 2
        elif more_r and (not more_c or num_r * n_c < num_c * n_r):
            t = num_r / n_r
            if has_cost:
                total += (t - t_prev) * _cost(cost, width, row, col)
            row += s_r
            num_r += 2
        else:
            t = num_c / n_c
            if has_cost:
                total += (t - t_prev) * _cost(cost, width, row, col)
            col += s_c
            num_c += 2
        t_prev = t
    return length * total if has_cost else length


@njit(cache=True)
def free_runs(blocked, width, along_cols, along_rows):
    """Fill the free runs of the padded, flattened cell map ``blocked`` (``width`` cells a row).

    ``along_cols[i]`` is how many free cells start at cell ``i`` going to higher
    columns, ``along_rows[i]`` the same going to higher rows, both capped at
    :data:`RUN_CAP`. The ring is blocked, so no run leaves its row or column.
    One pass per array, from the far end of each row and column.
    """
    n = blocked.shape[0]
    for i in range(n - 1, -1, -1):
        if blocked[i] != 0:
            along_cols[i] = 0
            along_rows[i] = 0
            continue
        right = along_cols[i + 1] if (i + 1) % width != 0 else 0
        down = along_rows[i + width] if i + width < n else 0
        along_cols[i] = right + 1 if right < RUN_CAP else RUN_CAP
        along_rows[i] = down + 1 if down < RUN_CAP else RUN_CAP


@njit(cache=True, inline="always")
def _run_free(runs, stride, first, cells):
    """Whether the ``cells`` cells ``first``, ``first + stride``, ... are all free (``runs`` along ``stride``)."""
    while cells > RUN_CAP:
        if runs[first] < RUN_CAP:
            return False
        first += RUN_CAP * stride
        cells -= RUN_CAP
    return runs[first] >= cells


@njit(cache=True)
def _grid_line_sees(blocked, width, ar, ac, br, bc):
    """Line of sight along a grid line between corners: :func:`segment`'s rule without its costs.

    Every unit edge needs a free cell beside it, and no corner passed through
    may have two blocked cells touching diagonally; the walk goes from the
    lower end (the rule is the same both ways).
    """
    if ar == br:  # along corner row ar: the cells beside edge (ar, e)-(ar, e + 1) are (ar - 1, e) and (ar, e)
        lo = min(ac, bc)
        edges = max(ac, bc) - lo
        along = 1
        across = width
        first = ar * width + lo + 1
    else:  # along corner column ac: the cells beside edge (e, ac)-(e + 1, ac) are (e, ac - 1) and (e, ac)
        lo = min(ar, br)
        edges = max(ar, br) - lo
        along = width
        across = 1
        first = (lo + 1) * width + ac
    before1 = False
    before2 = False
    for k in range(edges):
        side1 = blocked[first] != 0
        side2 = blocked[first + across] != 0
        if side1 and side2:
            return False
        # The corner at the start of this edge, between its cells and the last edge's.
        if k > 0 and ((before1 and side2) or (side1 and before2)):
            return False
        before1 = side1
        before2 = side2
        first += along
    return True


@njit(cache=True)
def sees(blocked, along_cols, along_rows, width, corners, rule, ar, ac, br, bc):
    """Whether :func:`segment` would find line of sight, walked run by run (no costs).

    The cells :func:`segment` walks, in order, are runs along the axis the
    segment crosses more grid lines of (a row of consecutive columns for a
    shallow segment, a column of consecutive rows for a steep one), joined by
    one step across or through a corner point. Each run is one look-up in the
    free runs of :func:`free_runs` (``along_cols`` or ``along_rows``); each
    corner point the corner rule's two side cells. A run's length comes from
    one error term ``num_r * n_c - num_c * n_r`` (the next crossing: a row
    line below 0, a column line above, a corner point at 0) kept up to date by
    additions: after the first run every run has ``k_long`` or ``k_long - 1``
    steps, the longer one exactly when the error is above ``longer``.
    Segments along a grid line (corners) are :func:`_grid_line_sees`.
    """
    if corners and (ar == br or ac == bc):
        if ar == br and ac == bc:
            return True
        return _grid_line_sees(blocked, width, ar, ac, br, bc)
    if corners:
        p0r = 2 * ar
        p0c = 2 * ac
    else:
        p0r = 2 * ar + 1
        p0c = 2 * ac + 1
    dr = 2 * (br - ar)
    dc = 2 * (bc - ac)
    s_r = 1 if dr > 0 else -1
    s_c = 1 if dc > 0 else -1
    n_r = abs(dr)
    n_c = abs(dc)
    if p0r % 2 != 0:
        row = (p0r - 1) // 2
        num_r = 1
    else:
        row = p0r // 2 if s_r > 0 else p0r // 2 - 1
        num_r = 2
    if p0c % 2 != 0:
        col = (p0c - 1) // 2
        num_c = 1
    else:
        col = p0c // 2 if s_c > 0 else p0c // 2 - 1
        num_c = 2
    count_r = (n_r - num_r + 1) // 2 if num_r < n_r else 0
    count_c = (n_c - num_c + 1) // 2 if num_c < n_c else 0
    err = num_r * n_c - num_c * n_r
    idx = (row + 1) * width + (col + 1)
    corner_rule = RULE_ONE if corners else rule
    if n_r != 0 and n_c != 0 and n_r < RUN_SLOPE * n_c and n_c < RUN_SLOPE * n_r:
        # Runs of a few cells: cell by cell (the same walk; a run's look-up would cost more than its cells).
        # The counts need no test: once one axis has no crossing left, its next one is at t >= 1, after
        # every crossing of the other, so the error's sign alone picks the step.
        step_r = s_r * width
        steps = count_r + count_c
        two_r = 2 * n_r
        two_c = 2 * n_c
        while True:
            if blocked[idx] != 0:
                return False
            if steps == 0:
                return True
            if err == 0:  # through a corner point
                if corner_rule != RULE_ALWAYS:
                    side_row_free = blocked[idx + step_r] == 0
                    side_col_free = blocked[idx + s_c] == 0
                    if corner_rule == RULE_NEVER:
                        if not (side_row_free and side_col_free):
                            return False
                    elif not (side_row_free or side_col_free):
                        return False
                idx += step_r + s_c
                err += two_c - two_r
                steps -= 2
            else:  # a row line first (err < 0) or a column line; selected without a branch
                across = np.int64(err < 0)
                idx += s_c + across * (step_r - s_c)
                err += across * (two_c + two_r) - two_r
                steps -= 1
    # Runs along a (the axis with more crossings), steps across along b; error e > 0: the next crossing is
    # a's, so the walk steps along a.
    if n_c >= n_r:
        n_a, n_b, count_a, count_b, step_a, step_b, e = n_c, n_r, count_c, count_r, s_c, s_r * width, err
        runs, stride = along_cols, 1
    else:
        n_a, n_b, count_a, count_b, step_a, step_b, e = n_r, n_c, count_r, count_c, s_r * width, s_c, -err
        runs, stride = along_rows, width
    two_a = 2 * n_a
    two_b = 2 * n_b
    if count_b == 0:
        k = count_a
        k_long = 0
        longer = 0
    else:
        # Steps along a while e > 0, each taking 2 n_b off. A run starts with e in [2 n_a - 2 n_b, 2 n_a)
        # (e in (-2 n_b, 0] before the step across adds 2 n_a), so it has ceil(e / 2 n_b) steps:
        # k_long = ceil(n_a / n_b) when e > 2 n_b (k_long - 1), else one fewer.
        k = (e + two_b - 1) // two_b if e > 0 else 0
        k_long = (n_a + n_b - 1) // n_b
        longer = two_b * (k_long - 1)
    while True:
        if k > count_a:
            k = count_a
        # The run: cells idx, idx + step_a, ..., idx + k step_a.
        if not _run_free(runs, stride, idx if step_a > 0 else idx + k * step_a, k + 1):
            return False
        idx += k * step_a
        count_a -= k
        if count_b == 0:
            return True
        e -= two_b * k
        if count_a == 0 or e < 0:
            idx += step_b
            count_b -= 1
            e += two_a
        else:  # e == 0: through a corner point
            if corner_rule != RULE_ALWAYS:
                side_b_free = blocked[idx + step_b] == 0
                side_a_free = blocked[idx + step_a] == 0
                if corner_rule == RULE_NEVER:
                    if not (side_b_free and side_a_free):
                        return False
                elif not (side_b_free or side_a_free):
                    return False
            idx += step_a + step_b
            count_a -= 1
            count_b -= 1
            e += two_a - two_b
        if count_b == 0:
            k = count_a
        else:
            k = k_long if e > longer else k_long - 1


# ------------------------------------------------------------------------------ clearance
def clearance_bits(rule) -> np.ndarray:
    """The padded, flattened byte map of a :class:`gridnav.clearance.SegmentClearance`: OBSTACLE and NEAR bits."""
    rows, cols = rule.obstacles.shape
    bits = np.zeros((rows + 2, cols + 2), dtype=np.uint8)
    bits[1:-1, 1:-1] = rule.obstacles.astype(np.uint8) * OBSTACLE | rule.near.astype(np.uint8) * NEAR
    return bits.reshape(-1)


@njit(cache=True, inline="always")
def keeps(pr, pc, ar, ac, br, bc, limit):
    """:func:`gridnav.clearance.keeps_clearance`, compiled: the same operations in the same order."""
    wr = pr - ar
    wc = pc - ac
    dr = br - ar
    dc = bc - ac
    dot = wr * dr + wc * dc
    if dot <= 0:
        return float(wr * wr + wc * wc) >= limit
    length2 = dr * dr + dc * dc
    if dot >= length2:
        er = pr - br
        ec = pc - bc
        return float(er * er + ec * ec) >= limit
    cross = float(wr * dc - wc * dr)
    return cross * cross >= limit * float(length2)


@njit(cache=True, inline="always")
def _box_clear(bits, width, limit, r0, r1, c0, c1, q_r0, q_r1, q_c0, q_c1, ar, ac, br, bc):
    """Every obstacle of rows ``r0..r1`` x columns ``c0..c1`` outside the box already scanned keeps ``limit``."""
    for pr in range(r0, r1 + 1):
        base = (pr + 1) * width + 1
        if pr < q_r0 or pr > q_r1:  # a row the scanned box does not have: all of it
            first, last, skip0, skip1 = c0, c1, 1, 0
        else:  # only the columns beside the scanned box
            first, last, skip0, skip1 = c0, c1, q_c0, q_c1
        for pc in range(first, last + 1):
            if skip0 <= pc <= skip1:
                continue
            if bits[base + pc] & OBSTACLE and not keeps(pr, pc, ar, ac, br, bc, limit):
                return False
    return True


@njit(cache=True)
def walk_clear(blocked, bits, width, rows, cols, rule, sight, reach, limit, ar, ac, br, bc):
    """The clearance rule on the segment between cell centres ``(ar, ac)`` and ``(br, bc)``; and line of sight if ``sight``.

    The cell walk of :func:`sees` (the start's cell, then every cell entered,
    as :func:`gridnav.geometry.line_cells`); at every cell marked NEAR, the
    obstacles within ``reach`` rows and columns are tested with :func:`keeps`.
    The walk moves monotonically in rows and in columns, so the box of a near
    cell adds to the boxes scanned before it only what lies outside the last
    one: that strip alone is scanned (every obstacle of every near cell's box
    is still tested once or more). With ``sight`` a blocked cell or a corner
    the rule ``rule`` forbids stops the walk first, exactly where
    :func:`sees` would.
    """
    # The last box scanned (none yet: an empty range).
    q_r0 = 1
    q_r1 = 0
    q_c0 = 1
    q_c1 = 0
    idx = (ar + 1) * width + (ac + 1)
    if sight and blocked[idx] != 0:
        return False
    if bits[idx] & NEAR:
        r0 = max(ar - reach, 0)
        r1 = min(ar + reach, rows - 1)
        c0 = max(ac - reach, 0)
        c1 = min(ac + reach, cols - 1)
        if not _box_clear(bits, width, limit, r0, r1, c0, c1, q_r0, q_r1, q_c0, q_c1, ar, ac, br, bc):
            return False
        q_r0, q_r1, q_c0, q_c1 = r0, r1, c0, c1
    if ar == br and ac == bc:
        return True
    dr = 2 * (br - ar)
    dc = 2 * (bc - ac)
    s_r = 1 if dr > 0 else -1
    s_c = 1 if dc > 0 else -1
    n_r = abs(dr)
    n_c = abs(dc)
    num_r = 1
    num_c = 1
    count_r = (n_r - num_r + 1) // 2 if num_r < n_r else 0
    count_c = (n_c - num_c + 1) // 2 if num_c < n_c else 0
    err = num_r * n_c - num_c * n_r
    step_r = s_r * width
    row = ar
    col = ac
    while True:
        if count_r == 0:
            if count_c == 0:
                return True
            idx += s_c
            col += s_c
            count_c -= 1
            err -= 2 * n_r
        elif count_c == 0 or err < 0:
            idx += step_r
            row += s_r
            count_r -= 1
            err += 2 * n_c
        elif err > 0:
            idx += s_c
            col += s_c
            count_c -= 1
            err -= 2 * n_r
        else:  # through a corner point
            if sight and rule != RULE_ALWAYS:
                side_row_free = blocked[idx + step_r] == 0
                side_col_free = blocked[idx + s_c] == 0
                if rule == RULE_NEVER:
                    if not (side_row_free and side_col_free):
                        return False
                elif not (side_row_free or side_col_free):
                    return False
            idx += step_r + s_c
            row += s_r
            col += s_c
            count_r -= 1
            count_c -= 1
            err += 2 * n_c - 2 * n_r
        if sight and blocked[idx] != 0:
            return False
        if bits[idx] & NEAR:
            r0 = max(row - reach, 0)
            r1 = min(row + reach, rows - 1)
            c0 = max(col - reach, 0)
            c1 = min(col + reach, cols - 1)
            if not _box_clear(bits, width, limit, r0, r1, c0, c1, q_r0, q_r1, q_c0, q_c1, ar, ac, br, bc):
                return False
            q_r0, q_r1, q_c0, q_c1 = r0, r1, c0, c1
