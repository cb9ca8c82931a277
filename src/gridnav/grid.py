"""The occupancy grid that every planner searches.

A :class:`Grid` is a boolean ``blocked`` array (True = blocked) indexed by
``(row, col)``, row 0 first, with an optional per-cell ``cost`` (> 0) that
multiplies the step length of every move *into* that cell, and optional
``resolution`` (metres per cell) and ``origin`` (world x, y in metres of the
outer corner of the map, as the map's own convention draws it).

>>> import numpy as np
>>> g = Grid(np.array([[0, 1], [0, 0]], dtype=bool))
>>> g.shape, g.is_free((1, 1)), g.is_free((0, 1))
((2, 2), True, False)
>>> g.check_cell((2, 0), "start")
Traceback (most recent call last):
...
gridnav.errors.OutOfBoundsError: start (2, 0) is outside the 2x2 grid (rows 0..1, cols 0..1)
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any, overload

import numpy as np

from .errors import InvalidGridError, InvalidRequestError, OutOfBoundsError

__all__ = ["Grid", "Cell"]

Cell = tuple[int, int]


def _readonly(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


class Grid:
    """An occupancy grid: ``blocked`` cells, optional cell ``cost``, map geometry.

    Parameters
    ----------
    blocked : array_like of bool, shape (rows, cols)
        True where a cell is blocked. Copied; the grid never changes after creation.
    cost : array_like of float, optional
        Cost multiplier of entering each cell; finite and > 0 on every free cell
        (blocked cells are never entered, so their value is ignored). ``None``
        means every cell costs 1.
    resolution : float, optional
        Metres per cell, > 0.
    origin : (float, float), optional
        World ``(x, y)`` in metres of the map's outer corner (for map_server maps
        the lower-left corner of the bottom-left pixel).
    unknown : array_like of bool, optional
        Cells whose state the map did not know (kept as metadata; ``blocked``
        already says how they plan).
    source : str, optional
        Where the grid came from (a file path), for messages.
    """

    __slots__ = ("_blocked", "_cost", "_resolution", "_origin", "_unknown", "_source", "_min_cost")

    def __init__(
        self,
        blocked: np.ndarray | Sequence[Sequence[bool]],
        cost: np.ndarray | Sequence[Sequence[float]] | None = None,
        resolution: float | None = None,
        origin: tuple[float, float] | Sequence[float] | None = None,
        *,
        unknown: np.ndarray | None = None,
        source: str | None = None,
    ):
        blocked_arr = np.asarray(blocked)
        if blocked_arr.ndim != 2:
            raise InvalidGridError(
                f"blocked must be a 2-D array of rows x cols, got shape {blocked_arr.shape}"
            )
        if 0 in blocked_arr.shape:
            raise InvalidGridError(f"blocked must have at least one row and one column, got shape {blocked_arr.shape}")
        if blocked_arr.dtype != np.bool_:
            if not (np.issubdtype(blocked_arr.dtype, np.integer) or np.issubdtype(blocked_arr.dtype, np.floating)):
                raise InvalidGridError(f"blocked must be a bool array (True = blocked), got dtype {blocked_arr.dtype}")
            values = np.unique(blocked_arr)
            if not np.isin(values, (0, 1)).all():
                raise InvalidGridError(
                    "blocked must hold booleans or 0/1, got values such as "
                    f"{values[~np.isin(values, (0, 1))][:3].tolist()}; threshold your array first"
                )
            blocked_arr = blocked_arr.astype(bool)
        self._blocked = _readonly(blocked_arr.copy())

        if cost is None:
            self._cost = None
            self._min_cost = 1.0
        else:
            cost_arr = np.asarray(cost, dtype=np.float64)
            if cost_arr.shape != blocked_arr.shape:
                raise InvalidGridError(
                    f"cost has shape {cost_arr.shape} but blocked has shape {blocked_arr.shape}; they must match"
                )
            free = ~self._blocked
            free_costs = cost_arr[free]
            bad = ~(np.isfinite(free_costs) & (free_costs > 0))
            if bad.any():
                r, c = np.argwhere(free)[np.flatnonzero(bad)[0]]
                raise InvalidGridError(
                    f"cost must be finite and > 0 on every free cell; cell ({r}, {c}) has "
                    f"{float(cost_arr[r, c])!r} (block the cell instead of giving it cost <= 0 or inf)"
                )
            self._cost = _readonly(cost_arr.copy())
            self._min_cost = float(free_costs.min()) if free_costs.size else 1.0

        if resolution is not None:
            if isinstance(resolution, bool) or not isinstance(resolution, numbers.Real) or not (
                np.isfinite(resolution) and resolution > 0
            ):
                raise InvalidGridError(f"resolution must be a finite number of metres per cell > 0, got {resolution!r}")
            resolution = float(resolution)
        self._resolution = resolution

        if origin is not None:
            try:
                ox, oy = (float(v) for v in origin)
            except (TypeError, ValueError):
                raise InvalidGridError(f"origin must be a pair (x, y) of metres, got {origin!r}") from None
            if not (np.isfinite(ox) and np.isfinite(oy)):
                raise InvalidGridError(f"origin must be finite, got {origin!r}")
            origin = (ox, oy)
        self._origin = origin

        if unknown is not None:
            unknown_arr = np.asarray(unknown, dtype=bool)
            if unknown_arr.shape != blocked_arr.shape:
                raise InvalidGridError(
                    f"unknown has shape {unknown_arr.shape} but blocked has shape {blocked_arr.shape}; they must match"
                )
            unknown = _readonly(unknown_arr.copy())
        self._unknown = unknown
        self._source = source

    # ----------------------------------------------------------------- data
    @property
    def blocked(self) -> np.ndarray:
        """Read-only bool array, True = blocked."""
        return self._blocked

    @property
    def cost(self) -> np.ndarray | None:
        """Read-only float array of entry costs, or None (every cell costs 1)."""
        return self._cost

    @property
    def min_cost(self) -> float:
        """Smallest entry cost of a free cell (1.0 without a cost array); scales heuristics."""
        return self._min_cost

    @property
    def resolution(self) -> float | None:
        """Metres per cell, or None for a grid without geometry."""
        return self._resolution

    @property
    def origin(self) -> tuple[float, float] | None:
        """World (x, y) of the map's outer corner, or None."""
        return self._origin

    @property
    def unknown(self) -> np.ndarray | None:
        """Read-only bool mask of cells the map did not know, or None."""
        return self._unknown

    @property
    def source(self) -> str | None:
        """Where the grid was loaded from, if anywhere."""
        return self._source

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return self._blocked.shape  # type: ignore[return-value]

    @property
    def rows(self) -> int:
        return self._blocked.shape[0]

    @property
    def cols(self) -> int:
        return self._blocked.shape[1]

    @property
    def free_count(self) -> int:
        """Number of free cells."""
        return int(self._blocked.size - np.count_nonzero(self._blocked))

    # ---------------------------------------------------------------- cells
    def in_bounds(self, cell: Sequence[int]) -> bool:
        """Whether ``(row, col)`` lies on the grid."""
        r, c = cell
        return 0 <= r < self.rows and 0 <= c < self.cols

    def check_cell(self, cell: object, name: str = "cell") -> Cell:
        """Return ``cell`` as a ``(row, col)`` pair of ints, or raise a clear error.

        Raises :class:`InvalidRequestError` when it is not a pair of integers and
        :class:`OutOfBoundsError` when it lies off the grid.
        """
        if type(cell) is tuple and len(cell) == 2:  # the common case, checked cheaply
            r, c = cell
            if type(r) is int and type(c) is int and 0 <= r < self._blocked.shape[0] and 0 <= c < self._blocked.shape[1]:
                return cell  # type: ignore[return-value]
        try:
            r, c = cell  # type: ignore[misc]
        except (TypeError, ValueError):
            raise InvalidRequestError(f"{name} must be a (row, col) pair of integers, got {cell!r}") from None
        for v in (r, c):
            if isinstance(v, bool) or not isinstance(v, numbers.Integral):
                raise InvalidRequestError(f"{name} must be a (row, col) pair of integers, got {cell!r}")
        r, c = int(r), int(c)
        if not self.in_bounds((r, c)):
            raise OutOfBoundsError(
                f"{name} ({r}, {c}) is outside the {self.rows}x{self.cols} grid "
                f"(rows 0..{self.rows - 1}, cols 0..{self.cols - 1})"
            )
        return (r, c)

    def is_free(self, cell: Sequence[int]) -> bool:
        """Whether an in-bounds cell is free."""
        r, c = cell
        return not bool(self._blocked[r, c])

    # ------------------------------------------------------ world <-> cell
    def _geometry(self, what: str) -> tuple[float, float, float]:
        if self._resolution is None:
            raise InvalidRequestError(
                f"{what} needs metres per cell, but this grid has no resolution; load a map_server "
                "map (.yaml) or create the grid with Grid(..., resolution=...)"
            )
        ox, oy = self._origin if self._origin is not None else (0.0, 0.0)
        return self._resolution, ox, oy

    def world_to_cell(self, x: float, y: float, *, name: str = "point") -> Cell:
        """The ``(row, col)`` of the cell that contains the world point ``(x, y)`` (metres).

        map_server convention: ``origin`` is the lower-left corner of the
        bottom-left cell (``(rows - 1, 0)``; ``(0, 0)`` when the grid has no
        origin), x grows with ``col`` and y grows *up*, towards row 0 (image row 0
        is the top of the picture). A cell holds the points ``x0 <= x < x0 + res``
        and ``y0 <= y < y0 + res`` of its square, so the left and bottom edges of
        the map are on it and the right and top edges are not. Points off the map
        raise :class:`gridnav.OutOfBoundsError`; a grid without ``resolution``
        raises :class:`gridnav.InvalidRequestError`. ``name`` says in messages
        which point it is (``"start"``, ``"goal"``).

        >>> g = Grid(np.zeros((4, 6), dtype=bool), resolution=0.5, origin=(-1.0, 2.0))
        >>> g.world_to_cell(-1.0, 2.0), g.world_to_cell(1.9, 3.9)
        ((3, 0), (0, 5))
        >>> g.world_to_cell(2.0, 3.0)
        Traceback (most recent call last):
        ...
        gridnav.errors.OutOfBoundsError: point (2, 3) m is outside the map: x must be in [-1, 2) and y in [2, 4)
        """
        res, ox, oy = self._geometry("world_to_cell")
        for axis, v in (("x", x), ("y", y)):
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not np.isfinite(v):
                raise InvalidRequestError(f"{name} {axis} must be a finite number of metres, got {v!r}")
        col = int(np.floor((float(x) - ox) / res))
        up = int(np.floor((float(y) - oy) / res))
        row = self.rows - 1 - up
        if not (0 <= col < self.cols and 0 <= up < self.rows):
            raise OutOfBoundsError(
                f"{name} ({x:g}, {y:g}) m is outside the map: x must be in [{ox:g}, {ox + self.cols * res:g}) "
                f"and y in [{oy:g}, {oy + self.rows * res:g})"
            )
        return (row, col)

    @overload
    def cell_to_world(self, row: int | np.integer, col: int | np.integer) -> tuple[float, float]: ...

    @overload
    def cell_to_world(self, row: np.ndarray, col: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def cell_to_world(self, row: int | np.integer | np.ndarray, col: int | np.integer | np.ndarray) -> Any:
        """World ``(x, y)`` in metres of the centre of cell ``(row, col)``.

        The inverse of :meth:`world_to_cell`: ``world_to_cell(*cell_to_world(r, c))
        == (r, c)`` for every cell. ``row`` and ``col`` may also be integer arrays
        of the same shape (a path's columns); then ``x`` and ``y`` are arrays.
        Cells off the grid raise :class:`gridnav.OutOfBoundsError`.

        >>> g = Grid(np.zeros((4, 6), dtype=bool), resolution=0.5, origin=(-1.0, 2.0))
        >>> g.cell_to_world(3, 0), g.cell_to_world(0, 5)
        ((-0.75, 2.25), (1.75, 3.75))
        """
        res, ox, oy = self._geometry("cell_to_world")
        if np.ndim(row) == 0 and np.ndim(col) == 0:
            r, c = self.check_cell((row, col), "cell")
            return (ox + (c + 0.5) * res, oy + (self.rows - r - 0.5) * res)
        rows_arr = np.asarray(row)
        cols_arr = np.asarray(col)
        if rows_arr.shape != cols_arr.shape or not (
            np.issubdtype(rows_arr.dtype, np.integer) and np.issubdtype(cols_arr.dtype, np.integer)
        ):
            raise InvalidRequestError("row and col must be integers or integer arrays of one shape")
        off = (rows_arr < 0) | (rows_arr >= self.rows) | (cols_arr < 0) | (cols_arr >= self.cols)
        if off.any():
            i = np.flatnonzero(off.ravel())[0]
            self.check_cell((int(rows_arr.ravel()[i]), int(cols_arr.ravel()[i])), "cell")
        return (ox + (cols_arr + 0.5) * res, oy + (self.rows - rows_arr - 0.5) * res)

    def with_blocked(self, blocked: np.ndarray) -> "Grid":
        """A copy of this grid with another ``blocked`` array (costs and geometry kept)."""
        return Grid(blocked, self._cost, self._resolution, self._origin, unknown=self._unknown, source=self._source)

    def __repr__(self) -> str:
        extra = ""
        if self._cost is not None:
            extra += ", with costs"
        if self._resolution is not None:
            extra += f", {self._resolution:g} m/cell"
        if self._source is not None:
            extra += f", from {self._source}"
        return f"<Grid {self.rows}x{self.cols}, {self.free_count} free{extra}>"
