"""The viewer's wire formats against the library's own objects, on random grids."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import gridnav
from gridnav.viewer import wire


@st.composite
def grids(draw):
    rows, cols = draw(st.integers(1, 13)), draw(st.integers(1, 13))  # sizes that are not multiples of 8 too
    blocked = draw(arrays(np.bool_, (rows, cols)))
    cost = None
    if draw(st.booleans()):
        cost = draw(arrays(np.float32, (rows, cols), elements=st.floats(1, 50, width=32))).astype(np.float64)
    resolution = draw(st.none() | st.sampled_from([0.05, 0.1, 1.0]))
    origin = None if resolution is None else (draw(st.floats(-10, 10)), draw(st.floats(-10, 10)))
    return gridnav.Grid(blocked, cost, resolution, origin)


@settings(max_examples=60)
@given(grids())
def test_a_grid_survives_the_trip(grid):
    back = wire.decode_grid(wire.encode_grid(grid))
    np.testing.assert_array_equal(back.blocked, grid.blocked)
    assert (back.cost is None) == (grid.cost is None)
    if grid.cost is not None:
        np.testing.assert_array_equal(back.cost, grid.cost)  # float32 costs travel exactly
    assert back.resolution == grid.resolution and back.origin == grid.origin
    np.testing.assert_array_equal(wire.decode_mask(wire.encode_mask(grid.blocked), grid.shape), grid.blocked)


@settings(max_examples=60)
@given(grids(), st.data())
def test_a_plan_message_carries_the_result_and_every_event(grid, data):
    free = np.argwhere(~grid.blocked)
    if len(free) == 0:
        return
    start, goal = (tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))]) for _ in range(2))
    able = [name for name, spec in gridnav.ALGORITHMS.items()
            if "cells" in spec.spaces and (grid.cost is None or spec.cell_costs)]  # plans between cells
    algorithm = data.draw(st.sampled_from(able))  # jps and jps_plus plan on uniform-cost grids only
    result = gridnav.plan(grid, start, goal, algorithm=algorithm, trace=True)
    message = wire.encode_plan(result, grid.shape, extra={"note": "x"})
    header, columns = wire.decode_plan(message)
    base = 8 + int.from_bytes(message[4:8], "little")
    assert base % 8 == 0 and all(c["offset"] % 8 == 0 for c in header["columns"])  # typed arrays need alignment
    assert header["result"]["path"] == result.path.tolist() and header["result"]["status"] == result.status.value
    assert header["note"] == "x" and header["events"] == len(result.trace)
    trace = result.trace
    rows, cols = np.divmod(columns["cell"], grid.cols)
    np.testing.assert_array_equal(np.stack([rows, cols], axis=1), trace.cell)
    has_parent = columns["parent"] >= 0
    np.testing.assert_array_equal(has_parent, trace.parent[:, 0] >= 0)
    prow, pcol = np.divmod(columns["parent"][has_parent], grid.cols)
    np.testing.assert_array_equal(np.stack([prow, pcol], axis=1), trace.parent[has_parent])
    np.testing.assert_array_equal(columns["kind"], trace.kind)
    for name in ("g", "h", "f"):
        np.testing.assert_array_equal(columns[name], getattr(trace, name).astype(np.float32))


@pytest.mark.parametrize(("field", "value"), [("origin", [10**400, 0]), ("origin", [0, float("nan")]),
                                              ("origin", [True, 0]), ("origin", ["1", 0]), ("resolution", "0.5"),
                                              ("resolution", True)])
def test_a_map_record_with_a_bad_number_names_its_field(field, value):
    """An origin of a 400-digit integer (JSON has them) raised OverflowError from math.isfinite."""
    record = wire.encode_grid(gridnav.Grid(np.zeros((2, 2), dtype=bool), resolution=0.5))
    record[field] = value
    with pytest.raises(gridnav.InvalidRequestError, match=f"map '{field}' must be"):
        wire.decode_grid(record)


# ------------------------------------------------------------------ the saved nav_msgs/Path
NODE = shutil.which("node")
WIRE_JS = Path(wire.__file__).parent / "static" / "wire.js"


@st.composite
def polylines(draw):
    """Waypoints on a lattice of a map's cell centres (repeats, turns back, every direction), or any floats."""
    if draw(st.booleans()):
        res = draw(st.sampled_from([0.05, 0.1, 1.0]))
        cells = draw(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), max_size=12))
        return [[(c + 0.5) * res, (r + 0.5) * res] for r, c in cells]
    coordinate = st.floats(-1e6, 1e6, allow_nan=False)
    return draw(st.lists(st.lists(coordinate, min_size=2, max_size=2), max_size=8))


@pytest.mark.skipif(NODE is None, reason="node is absent: the page's JavaScript is run by Node.js here")
@settings(max_examples=30, deadline=None)
@given(st.lists(polylines(), min_size=1, max_size=20))
@example([[[0.0, 0.0], [0.0, 7.034134976880066e-193]]])  # the squared length underflowed to 0: division by zero
@example([[[0.0, 0.0], [1e200, -1e200]]])  # and overflows
def test_the_page_saves_the_orientations_the_library_writes(paths):
    """wire.js pathOrientations, run by Node, gives gridnav.io.paths.path_message's quaternions to the last bit."""
    from gridnav.io.paths import path_message

    script = (f"import {{ pathOrientations }} from {json.dumps(WIRE_JS.as_uri())};\n"
              "const paths = JSON.parse(require('fs').readFileSync(0, 'utf8'));\n"
              "process.stdout.write(JSON.stringify(paths.map(pathOrientations)));\n")
    script = script.replace("require('fs')", "(await import('fs'))")
    proc = subprocess.run([NODE, "--input-type=module", "-e", script], input=json.dumps(paths), capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    page = json.loads(proc.stdout)
    library = [[list(q) for _, q in path_message(points)] for points in paths]
    assert page == library
