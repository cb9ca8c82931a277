"""Plain ASCII grids: one text row per grid row, ``.`` free and ``#`` blocked.

Also accepted: ``@`` ``O`` ``T`` ``W`` (blocked) and ``G`` ``S`` (free), as in
Moving AI maps; blank lines and lines starting with ``;`` are skipped.

>>> parse_ascii_grid(b"..#\\n#..\\n").blocked.astype(int).tolist()
[[0, 0, 1], [1, 0, 0]]
"""

from __future__ import annotations

import numpy as np

from ..errors import MapFormatError
from ..grid import Grid
from .movingai import IMPASSABLE, MAX_CELLS, PASSABLE, _decode

__all__ = ["parse_ascii_grid", "format_ascii_grid", "FREE_CHARS", "BLOCKED_CHARS"]

FREE_CHARS = PASSABLE
BLOCKED_CHARS = IMPASSABLE | {"#"}


def parse_ascii_grid(data: bytes, path: str = "<grid>") -> Grid:
    """Parse ``.``/``#`` text into a :class:`Grid`; every row must have the same width."""
    rows: list[tuple[int, str]] = []
    for number, line in enumerate(_decode(data, path), start=1):
        line = line.rstrip()
        if line and not line.startswith(";"):
            rows.append((number, line))
    if not rows:
        raise MapFormatError("no grid rows found; expected lines of '.' (free) and '#' (blocked)", path=path, line=1)
    width = len(rows[0][1])
    if len(rows) * width > MAX_CELLS:
        raise MapFormatError(f"grid of {len(rows)}x{width} cells is larger than the {MAX_CELLS} accepted", path=path)
    blocked = np.zeros((len(rows), width), dtype=bool)
    for i, (number, line) in enumerate(rows):
        if len(line) != width:
            raise MapFormatError(f"row has {len(line)} characters but the first row has {width}", path=path, line=number)
        for j, ch in enumerate(line):
            if ch in BLOCKED_CHARS:
                blocked[i, j] = True
            elif ch not in FREE_CHARS:
                raise MapFormatError(
                    f"unknown character {ch!r} at column {j}; use '.' for free and '#' for blocked", path=path, line=number
                )
    return Grid(blocked, source=path)


def format_ascii_grid(grid: Grid) -> str:
    """The grid as ``.``/``#`` text, one line per row."""
    return "".join("".join("#" if b else "." for b in row) + "\n" for row in grid.blocked)
