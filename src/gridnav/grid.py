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

import math
from collections.abc import Callable, Sequence
from typing import Any, overload

import numpy as np

from ._checks import is_whole, real_array, real_value
from .errors import InvalidGridError, InvalidRequestError, OutOfBoundsError, shown

__all__ = ["Grid", "Cell", "check_cell_costs", "MIN_CELL_COST", "MAX_CELL_COST", "MIN_RESOLUTION", "MAX_RESOLUTION",
           "MAX_ORIGIN_CELLS"]

Cell = tuple[int, int]

# Accepted cell costs (on free cells), resolutions (m/cell) and origins (|origin| / resolution, in cells).
# Beyond them sums of costs, key scales or world coordinates would overflow or lose whole cells;
# docs/contract.md ("Limits") says why each bound is where it is.
MIN_CELL_COST = 1e-100
MAX_CELL_COST = 1e100
MIN_RESOLUTION = 1e-9
MAX_RESOLUTION = 1e9
MAX_ORIGIN_CELLS = 2.0**32

_NOT_CELLS = (str, bytes, bytearray, memoryview)


def _frozen(array: np.ndarray) -> np.ndarray:
    """A copy of ``array`` that cannot be made writable again.

    The data lives in a ``bytes`` object, which is immutable, so
    ``setflags(write=True)`` raises on the array and on its base alike (an
    array that owns its data could be flipped back to writable).
    """
    array = np.ascontiguousarray(array)
    return np.frombuffer(array.tobytes(), dtype=array.dtype).reshape(array.shape)


def _as_array(value: object, name: str) -> np.ndarray:
    """``np.asarray`` with NumPy's errors for ragged input turned into :class:`InvalidGridError`."""
    try:
        return np.asarray(value)
    except (TypeError, ValueError, OverflowError) as err:
        raise InvalidGridError(f"{name} must be a rectangular 2-D array of values (rows x cols), got {shown(value)} "
                               f"({str(err).split('.')[0][:80]})") from None


def _finite_float(value: object) -> float | None:
    """``float(value)`` for a finite real number (not a bool), else None."""
    v = real_value(value)
    return v if v is not None and math.isfinite(v) else None


def _mask(value: object, name: str, meaning: str) -> np.ndarray:
    """A bool array from booleans or 0/1 numbers (one rule for ``blocked`` and ``unknown``); anything else refused."""
    arr = _as_array(value, name)
    if arr.dtype == np.bool_:
        return arr
    if arr.dtype.kind not in "iuf":  # strings, complex numbers, objects: np.asarray(..., bool) reads "no" as True
        raise InvalidGridError(f"{name} must be a bool array (True = {meaning}), got dtype {arr.dtype}")
    zero_one = (arr == 0) | (arr == 1)
    if not zero_one.all():
        bad = arr[~zero_one]
        raise InvalidGridError(
            f"{name} must hold booleans or 0/1, got values such as {np.unique(bad[:1000])[:3].tolist()}; "
            "threshold your array first"
        )
    return arr.astype(bool)


def check_cell_costs(
    costs: object,
    *,
    name: str = "cost",
    selected: np.ndarray | None = None,
    where: Callable[[tuple[int, ...]], str] | None = None,
) -> np.ndarray:
    """``costs`` as a float64 array of entry costs, checked: the one rule for every cell cost gridnav takes.

    ``costs`` holds real numbers (integers or floats, NumPy's too); booleans,
    complex numbers, strings and other objects are refused (NumPy would read
    ``True`` as 1 and ``"1_0"`` as 10, and drop an imaginary part with only a
    warning). Every value that ``selected`` (a bool mask of ``costs``' shape;
    default all) marks must be finite and in ``[MIN_CELL_COST,
    MAX_CELL_COST]``; a :class:`gridnav.Grid` checks its free cells, which are
    the only ones entered. ``where(index)`` names the entry at ``index`` (a
    tuple) in messages; by default ``cell (r, c)`` for a 2-D array, else
    ``name[i]``. Raises :class:`gridnav.InvalidGridError` naming the first bad
    entry in row-major order.

    >>> check_cell_costs([[1, 2.5]]).tolist()
    [[1.0, 2.5]]
    >>> check_cell_costs(np.array([1.0, 2 + 1j]), name="costs")
    Traceback (most recent call last):
    ...
    gridnav.errors.InvalidGridError: costs must hold real numbers, got dtype complex128; give np.abs(costs) or costs.real if that is what you mean
    """
    arr = real_array(costs, name, error=InvalidGridError)
    values = arr if selected is None else arr[selected]
    if ((values >= MIN_CELL_COST) & (values <= MAX_CELL_COST)).all():  # the common case in one pass (NaN fails it)
        return arr
    with np.errstate(invalid="ignore"):
        bad = ~(np.isfinite(values) & (values > 0))
        outside = ~bad & ((values < MIN_CELL_COST) | (values > MAX_CELL_COST))
    for wrong, rule in ((bad, "; a cost must be finite and > 0 (block the cell instead of giving it cost <= 0 or inf)"),
                        (outside, f", outside the accepted [{MIN_CELL_COST:g}, {MAX_CELL_COST:g}]; rescale the "
                                  "costs (only their ratios matter to a plan)")):
        if wrong.any():
            first = int(np.flatnonzero(wrong)[0])
            flat = first if selected is None else int(np.flatnonzero(np.asarray(selected).ravel())[first])
            index = tuple(int(i) for i in np.unravel_index(flat, arr.shape))
            if where is not None:
                what = where(index)
            elif len(index) == 2:
                what = f"cell ({index[0]}, {index[1]})"
            else:
                what = f"{name}[{', '.join(map(str, index))}]"
            raise InvalidGridError(f"{what} has cost {float(arr[index])!r}{rule}")
    return arr


def check_free_costs(costs: np.ndarray, cell_of: Callable[[int], tuple[int, int]]) -> None:
    """:func:`check_cell_costs` of the free cells' costs ``costs`` (1-D, row-major), naming cell ``cell_of(i)``.

    :class:`Grid` and :meth:`gridnav.ReplanningPlanner.update_costs` check costs
    with the one rule, so they refuse the same costs with the same message.
    """
    check_cell_costs(costs, where=lambda index: "cell ({}, {})".format(*cell_of(index[0])))


def check_cost_span(free_count: int, min_cost: float, max_cost: float) -> None:
    """The rule for the spread of costs: the dearest path a map allows
    (:func:`gridnav.tiebreak.cost_span`) may cost at most 2**40 times its
    least cost. Raises :class:`gridnav.InvalidGridError` (shared as
    :func:`check_free_costs` is)."""
    from .tiebreak import MAX_COST_SPAN, cost_span

    span = cost_span(free_count, min_cost, max_cost)
    if span > MAX_COST_SPAN:
        raise InvalidGridError(
            f"cell costs from {min_cost:.3g} to {max_cost:.3g} over {free_count} free cells "
            f"allow paths costing {span:.3g} times the smallest cost, more than the {MAX_COST_SPAN:.3g} "
            "(2**40) gridnav orders exactly; narrow the range of costs (clip the largest, or block those "
            "cells) or use a smaller map"
        )


# Cell edges this close (in cells) count as one when a map is resampled: rounding, not a sliver of a cell.
_EDGE = 1e-9


def _edge_floor(t: np.ndarray) -> np.ndarray:
    near = np.round(t)
    return np.where(np.abs(t - near) < _EDGE, near, np.floor(t)).astype(np.int64)


def _edge_ceil(t: np.ndarray) -> np.ndarray:
    near = np.round(t)
    return np.where(np.abs(t - near) < _EDGE, near, np.ceil(t)).astype(np.int64)


def _cover(count: int, ratio: float) -> int:
    """New cells (``ratio`` old cells each) that cover ``count`` old cells."""
    return max(1, int(_edge_ceil(np.array([count / ratio]))[0]))


def _spans(new_count: int, ratio: float, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per new cell along one axis: the old cells ``[lo, hi)`` it overlaps, and whether it reaches past the map."""
    k = np.arange(new_count, dtype=np.float64)
    lo, hi = _edge_floor(k * ratio), _edge_ceil((k + 1) * ratio)
    return np.clip(lo, 0, count), np.clip(hi, 0, count), hi > count


class Grid:
    """An occupancy grid: ``blocked`` cells, optional cell ``cost``, map geometry.

    Parameters
    ----------
    blocked : array_like of bool, shape (rows, cols)
        True where a cell is blocked. Copied; the grid never changes after creation
        (its arrays are read-only and cannot be made writable).
    cost : array_like of float, optional
        Cost multiplier of entering each cell; finite, in [1e-100, 1e100] on every
        free cell (blocked cells are never entered, so their value is ignored).
        ``None`` means every cell costs 1. The largest cost a path could have
        (``sqrt(2) * (free cells - 1) * max cost``) may be at most 2**40 times
        the smallest cost, so that every engine orders paths exactly
        (:mod:`gridnav.tiebreak`).
    resolution : float, optional
        Metres per cell, in [1e-9, 1e9].
    origin : (float, float), optional
        World ``(x, y)`` in metres of the map's outer corner (for map_server maps
        the lower-left corner of the bottom-left pixel); at most 2**32 cells
        (``2**32 * resolution`` metres) from the world's origin.
    unknown : array_like of bool, optional
        Cells whose state the map did not know (kept as metadata; ``blocked``
        already says how they plan).
    obstacles : array_like of bool, optional
        The obstacle cells ``blocked`` was grown from, each blocked too:
        :func:`gridnav.inflate` keeps the map's own blocked cells here, so that
        the option ``sight_clearance`` measures a segment's clearance from their
        centres and not from the cells the robot's radius added. ``None`` (the
        default): the blocked cells are the obstacles.
    source : str, optional
        Where the grid came from (a file path), for messages.

    A grid whose arrays would not fit in the memory available raises
    :class:`gridnav.MapTooLargeError` (a ``MemoryError``) before any is made.
    """

    __slots__ = ("_blocked", "_cost", "_resolution", "_origin", "_unknown", "_obstacles", "_source", "_min_cost",
                 "_max_cost", "_free_count")

    def __init__(
        self,
        blocked: np.ndarray | Sequence[Sequence[bool]],
        cost: np.ndarray | Sequence[Sequence[float]] | None = None,
        resolution: float | None = None,
        origin: tuple[float, float] | Sequence[float] | None = None,
        *,
        unknown: np.ndarray | None = None,
        obstacles: np.ndarray | None = None,
        source: str | None = None,
    ):
        from ._memory import check_fits

        blocked_arr = _as_array(blocked, "blocked")
        if blocked_arr.ndim != 2:
            raise InvalidGridError(
                f"blocked must be a 2-D array of rows x cols, got shape {blocked_arr.shape}"
            )
        if 0 in blocked_arr.shape:
            raise InvalidGridError(f"blocked must have at least one row and one column, got shape {blocked_arr.shape}")
        rows, cols = blocked_arr.shape
        cells = rows * cols
        # The copies below, with a working copy each: 1 byte per cell for blocked and unknown, 8 for costs.
        masks = 1 + (0 if unknown is None else 1) + (0 if obstacles is None else 1)
        check_fits(f"a {rows}x{cols} grid", 2 * cells * (masks + (0 if cost is None else 8)),
                   "load a part of the map, or a coarser one")
        blocked_arr = _mask(blocked_arr, "blocked", "blocked")
        self._blocked = _frozen(blocked_arr)
        self._free_count = int(cells - np.count_nonzero(self._blocked))

        if cost is None:
            self._cost = None
            self._min_cost = self._max_cost = 1.0
        else:
            cost_arr = _as_array(cost, "cost")
            if cost_arr.shape != blocked_arr.shape:
                raise InvalidGridError(
                    f"cost has shape {cost_arr.shape} but blocked has shape {blocked_arr.shape}; they must match"
                )
            free = ~self._blocked
            cost_arr = check_cell_costs(cost_arr, selected=free)  # blocked cells are never entered: any value
            free_costs = cost_arr[free]
            self._min_cost = float(free_costs.min()) if free_costs.size else 1.0
            self._max_cost = float(free_costs.max()) if free_costs.size else 1.0
            check_cost_span(self._free_count, self._min_cost, self._max_cost)
            self._cost = _frozen(cost_arr)

        if resolution is not None:
            res = _finite_float(resolution)
            if res is None or not (MIN_RESOLUTION <= res <= MAX_RESOLUTION):
                raise InvalidGridError(
                    f"resolution must be a number of metres per cell in [{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}], "
                    f"got {shown(resolution)}"
                )
            resolution = res
        self._resolution = resolution

        if origin is not None:
            if isinstance(origin, _NOT_CELLS) or not isinstance(origin, (Sequence, np.ndarray)) or len(origin) != 2:
                raise InvalidGridError(f"origin must be a pair (x, y) of metres, got {shown(origin)}")
            ox, oy = (_finite_float(v) for v in origin)
            if ox is None or oy is None:
                raise InvalidGridError(f"origin must be a pair (x, y) of finite metres, got {shown(origin)}")
            reach = MAX_ORIGIN_CELLS * (resolution if resolution is not None else 1.0)
            if max(abs(ox), abs(oy)) > reach:
                raise InvalidGridError(
                    f"origin ({ox:g}, {oy:g}) m is more than 2**32 cells ({reach:g} m) from the world origin, "
                    "too far for its cells to be told apart in floating point; move the map frame closer"
                )
            origin = (ox, oy)
        self._origin = origin

        if unknown is not None:
            unknown_arr = _mask(unknown, "unknown", "unknown")
            if unknown_arr.shape != blocked_arr.shape:
                raise InvalidGridError(
                    f"unknown has shape {unknown_arr.shape} but blocked has shape {blocked_arr.shape}; they must match"
                )
            unknown = _frozen(unknown_arr)
        self._unknown = unknown

        if obstacles is not None:
            obstacles_arr = _mask(obstacles, "obstacles", "an obstacle the grid was grown from")
            if obstacles_arr.shape != blocked_arr.shape:
                raise InvalidGridError(
                    f"obstacles has shape {obstacles_arr.shape} but blocked has shape {blocked_arr.shape}; "
                    "they must match"
                )
            loose = obstacles_arr & ~self._blocked
            if loose.any():
                r, c = np.argwhere(loose)[0]
                raise InvalidGridError(
                    f"obstacle cell ({r}, {c}) is free in blocked; obstacles are the cells blocked was grown from, "
                    "so each must be blocked too"
                )
            obstacles = _frozen(obstacles_arr)
        self._obstacles = obstacles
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
    def max_cost(self) -> float:
        """Largest entry cost of a free cell (1.0 without a cost array)."""
        return self._max_cost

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
    def obstacles(self) -> np.ndarray | None:
        """Read-only bool mask of the obstacle cells ``blocked`` was grown from (by :func:`gridnav.inflate`), or None.

        None means the blocked cells themselves are the obstacles
        (:attr:`obstacle_cells` gives the mask either way).
        """
        return self._obstacles

    @property
    def obstacle_cells(self) -> np.ndarray:
        """The obstacle cells: :attr:`obstacles`, or :attr:`blocked` when the grid was not grown from others."""
        return self._blocked if self._obstacles is None else self._obstacles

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
        return self._free_count

    # ---------------------------------------------------------------- cells
    def in_bounds(self, cell: Sequence[int]) -> bool:
        """Whether ``(row, col)`` lies on the grid."""
        r, c = cell
        return 0 <= r < self.rows and 0 <= c < self.cols

    def check_cell(self, cell: object, name: str = "cell") -> Cell:
        """Return ``cell`` as a ``(row, col)`` pair of ints, or raise a clear error.

        A cell is a sequence of exactly two integers (a tuple or a list; NumPy
        integers too) or a NumPy integer array of shape ``(2,)``. Anything else
        (a set, a dict, a string, bytes, floats, bools) raises
        :class:`InvalidRequestError`; a cell off the grid raises
        :class:`OutOfBoundsError`.

        >>> g = Grid(np.zeros((3, 4), dtype=bool))
        >>> g.check_cell([1, 2]), g.check_cell(np.array([2, 3]))
        ((1, 2), (2, 3))
        >>> g.check_cell({1, 2}, "start")
        Traceback (most recent call last):
        ...
        gridnav.errors.InvalidRequestError: start must be a (row, col) pair of integers (a tuple, list or integer array of 2), got {1, 2}
        """
        if type(cell) is tuple and len(cell) == 2:  # the common case, checked cheaply
            r, c = cell
            if type(r) is int and type(c) is int and 0 <= r < self._blocked.shape[0] and 0 <= c < self._blocked.shape[1]:
                return cell  # type: ignore[return-value]
        if isinstance(cell, np.ndarray):
            ok = cell.shape == (2,) and np.issubdtype(cell.dtype, np.integer)
            pair = cell.tolist() if ok else ()
        else:
            ok = isinstance(cell, Sequence) and not isinstance(cell, _NOT_CELLS) and len(cell) == 2
            pair = tuple(cell) if ok else ()  # type: ignore[arg-type]
            ok = ok and all(is_whole(v) for v in pair)
        if not ok:
            raise InvalidRequestError(
                f"{name} must be a (row, col) pair of integers (a tuple, list or integer array of 2), got {shown(cell)}"
            )
        r, c = (int(v) for v in pair)
        if not self.in_bounds((r, c)):
            raise OutOfBoundsError(
                f"{name} ({shown(r)}, {shown(c)}) is outside the {self.rows}x{self.cols} grid "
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
        point = []
        for axis, v in (("x", x), ("y", y)):
            value = _finite_float(v)
            if value is None:
                raise InvalidRequestError(f"{name} {axis} must be a finite number of metres, got {shown(v)}")
            point.append(value)
        x, y = point
        # In floats first: a point far off the map gives a cell index no integer type holds.
        col_f = math.floor((x - ox) / res) if math.isfinite((x - ox) / res) else math.copysign(math.inf, x - ox)
        up_f = math.floor((y - oy) / res) if math.isfinite((y - oy) / res) else math.copysign(math.inf, y - oy)
        if not (0 <= col_f < self.cols and 0 <= up_f < self.rows):
            raise OutOfBoundsError(
                f"{name} ({x:g}, {y:g}) m is outside the map: x must be in [{ox:g}, {ox + self.cols * res:g}) "
                f"and y in [{oy:g}, {oy + self.rows * res:g})"
            )
        col, up = int(col_f), int(up_f)
        return (self.rows - 1 - up, col)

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
        """A copy of this grid with another ``blocked`` array (costs and geometry kept).

        The copy has no :attr:`obstacles`: its blocked cells are its obstacles.
        """
        return Grid(blocked, self._cost, self._resolution, self._origin, unknown=self._unknown, source=self._source)

    def resampled(self, resolution: float) -> "Grid":
        """This map at another ``resolution`` (metres per cell), conservatively: a cell is blocked where any part of
        it was blocked or lies off this map, unknown where any part was unknown, and costs the most of the cells it
        covers.

        The origin (the lower-left corner) stays; the new map covers at least this one's extent
        (``ceil(rows * r / resolution)`` rows, likewise columns). Cell edges within 1e-9 cells of each other count
        as one, so an exact multiple (0.025 m to 0.05 m) takes whole blocks of cells. The blocked area only grows:
        a footprint clear of the new map's blocked cells is clear of this map's. For a state lattice, whose
        control set fixes the resolution:

        >>> import numpy as np
        >>> fine = Grid(np.eye(4, dtype=bool), resolution=0.025)
        >>> coarse = fine.resampled(0.05)
        >>> coarse.blocked.astype(int).tolist(), coarse.resolution
        ([[1, 0], [0, 1]], 0.05)
        """
        if self._resolution is None:
            raise InvalidRequestError(
                "resampled() needs the map's own resolution: make the grid with Grid(..., resolution=M) or load a "
                "map that has one")
        new = _finite_float(resolution)
        if new is None or not (MIN_RESOLUTION <= new <= MAX_RESOLUTION):
            raise InvalidRequestError(
                f"resolution must be a number of metres per cell in [{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}], "
                f"got {shown(resolution)}")
        rows, cols = self.shape
        ratio = new / self._resolution
        new_rows, new_cols = _cover(rows, ratio), _cover(cols, ratio)
        from ._memory import check_fits

        check_fits(f"a {new_rows}x{new_cols} grid", 16 * new_rows * new_cols, "resample to a coarser resolution")
        # Old cells [lo, hi) under each new cell, along each axis (rows counted from the bottom, as y grows).
        col_lo, col_hi, col_off = _spans(new_cols, ratio, cols)
        row_lo, row_hi, row_off = _spans(new_rows, ratio, rows)

        def take(values: np.ndarray, fill: Any) -> np.ndarray:
            bottom_up = values[::-1]
            across = np.empty((rows, new_cols), dtype=values.dtype)
            for c in range(new_cols):
                across[:, c] = bottom_up[:, col_lo[c]:col_hi[c]].max(axis=1) if col_hi[c] > col_lo[c] else fill
            out = np.empty((new_rows, new_cols), dtype=values.dtype)
            for r in range(new_rows):
                out[r] = across[row_lo[r]:row_hi[r]].max(axis=0) if row_hi[r] > row_lo[r] else fill
            return out[::-1]

        off = (row_off[:, None] | col_off[None, :])[::-1]
        blocked = take(self._blocked, True) | off
        cost = None if self._cost is None else np.where(blocked, 1.0, take(np.where(self._blocked, -np.inf, self._cost),
                                                                            1.0))
        unknown = None if self._unknown is None else take(self._unknown, False)
        obstacles = None if self._obstacles is None else take(self._obstacles, False)
        return Grid(blocked, cost, new, self._origin, unknown=unknown, obstacles=obstacles, source=self._source)

    def __repr__(self) -> str:
        extra = ""
        if self._cost is not None:
            extra += ", with costs"
        if self._resolution is not None:
            extra += f", {self._resolution:g} m/cell"
        if self._source is not None:
            extra += f", from {self._source}"
        return f"<Grid {self.rows}x{self.cols}, {self.free_count} free{extra}>"
