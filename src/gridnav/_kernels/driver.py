"""The driver of the compiled searches: the workspaces and their buffers, one compiled call per query, the result.

A :class:`KernelSearch` is built once per :class:`gridnav.Planner` (so per
map and options). Its map is a :class:`gridnav._kernels.engine.PaddedMap`,
whose one read-only buffer also holds the search's options. A query takes a
:class:`Workspace` from the planner's pool, makes **one compiled call** (the
kernel starts the search, runs it and writes the path into the workspace) and
builds the result with :func:`gridnav.result.outcome`, copying the path out
of the workspace (the next query reuses it). It comes back to Python before
the search ends only when a time limit is set (the clock is read between
chunks of :data:`CHUNK_EXPANSIONS` expansions: compiled code cannot read it)
or when a buffer is full (the driver grows it and the kernel resumes: its
state lives in its buffers).

A workspace is two buffers (:mod:`gridnav._kernels.layout` has their
layouts), so a call passes three arrays in all (numba checks and unpacks each
array argument, about 0.1 us apiece):

* the **cell buffer**, one array per padded cell, made once and never grown:
  stamps, G, parents, heap positions (or a FIFO), as the kernel class
  declares (:meth:`KernelSearch._cell_regions`), behind an ``int64`` header
  holding the search's state. Its dtype is that of its index arrays: ``int32``,
  or ``int64`` on maps of more than ``INT32_CELLS`` padded cells, and when a
  heap outgrows the rows an ``int32`` position can name (:meth:`Workspace.widen`);
* the **extra buffer**, which grows: heaps, the path buffer, the trace
  buffers, several ends, ... (:meth:`KernelSearch._extra_regions`). A kernel
  that finds one of its arrays full returns ``FULL`` naming it; the driver
  makes a larger buffer (:meth:`Workspace.grow`), copies every array into it,
  and calls again.

Per-query state costs nothing to reset: the kernel stamps cells with the
query's generation (:func:`gridnav._kernels.open_list.begin_query`), so a
query costs only the cells it touches.

Workspaces are shared by threads through a pool without a lock on the common
path: a query pops an idle workspace from a list and appends it back, both
atomic under the GIL; a query that finds none idle makes one (under a lock,
rarely), kept for later queries.

Loading: every kernel class declares the compiled functions it calls from
Python (``entry_points``). The first planner of a class in a process runs one
search on a tiny map of its own, so numba loads (or compiles) them while the
planner is built; a query's ``time_s`` is the search alone and the one-time
load is ``setup_s``.

>>> import numpy as np
>>> from gridnav import Grid, Planner
>>> planner = Planner(Grid(np.zeros((10, 10), dtype=bool)), backend="numba")
>>> result = planner.plan((0, 0), (9, 9))
>>> result.backend, result.path_nodes, round(result.cost, 4)
('numba', 10, 12.7279)
"""

from __future__ import annotations

import math
import mmap
import threading
import time
from collections.abc import Callable

import numpy as np

from .._memory import check_fits
from ..grid import Cell, Grid
from ..heuristics import HEURISTICS
from ..options import PlanOptions
from ..result import PlanResult, PlanStatus, outcome
from ..tiebreak import search_key_scale
from ..trace import SearchTrace
from .engine import PaddedMap, index_dtype
from .layout import (
    ENDS_BOX, ENDS_BOX_AT, ENDS_DATA, ENDS_GOALS, ENDS_SOURCES, ENDS_TARGETS, FOUND, FULL, LIMIT_REACHED, M_GREEDY,
    M_HEURISTIC, M_MAX_EXPANSIONS, MF_H_SCALE, MF_KEY_SCALE, MF_WEIGHT, N_W_HEADER, N_X_HEADER, NO_PATH, PAUSED,
    S_EVENTS, S_FULL, S_GEN, S_NEED, W_PARENT, W_REGIONS, X_ENDS, X_EV_CELL, X_EV_KIND, X_EV_PARENT, X_EV_VALUE,
    X_HEAP, X_MARK, X_PATH,
)
from .open_list import MAX_GENERATION

__all__ = [
    "KernelSearch", "Workspace", "Region", "CHUNK_EXPANSIONS",
    "INITIAL_EVENTS", "INITIAL_HEAP_ROWS", "INITIAL_PATH_ROWS", "MAX_GENERATION", "INT32_ROWS", "NO_BUDGET",
    "compiled_functions", "needs_loading", "load_kernels", "run_chunks", "resume", "expansion_limit",
    "workspace_bytes_per_cell", "map_bytes", "cell_buffer_bytes", "extra_buffer_bytes", "EVENT_GROUP",
    "event_regions", "KEPT_EVENTS",
]

# Expansions between two readings of the clock when a time limit is set.
CHUNK_EXPANSIONS = 4096
# Trace events allocated when a traced query starts; the buffers double when full, and a
# query that grew them past KEPT_EVENTS gives them back when it ends.
INITIAL_EVENTS = 4096
KEPT_EVENTS = 16 * INITIAL_EVENTS
# Heap rows allocated up front (or the map's cells, if fewer); a heap doubles when an expansion might not fit.
INITIAL_HEAP_ROWS = 1024
# Rows of the path buffer; it grows for a longer path.
INITIAL_PATH_ROWS = 1024
# Heap rows an int32 heap position can name; a heap that would grow beyond makes the positions int64.
INT32_ROWS = 2**31 - 1
# A budget no search reaches: "no time limit".
NO_BUDGET = 2**62
# Bytes every array of a buffer is aligned to (heap rows of 32 bytes: two siblings share a cache line).
LINE = 64
# Bytes of a memory page: Workspace.map_pages writes one byte in each.
PAGE = mmap.PAGESIZE
# A planner maps its first workspace's pages when it is built only up to this size: beyond it mapping costs
# more than the page faults a first query pays for the pages it touches (0.25 ms a MB here), and it would make
# a huge map's whole workspace resident for a short query.
MAP_PAGES_MAX_BYTES = 32 * 2**20

_STATUS = {FOUND: PlanStatus.FOUND, NO_PATH: PlanStatus.NO_PATH, LIMIT_REACHED: PlanStatus.LIMIT_REACHED}
_FOUND = PlanStatus.FOUND
_NAN = math.nan
_clock = time.perf_counter

# Kernel classes whose compiled code is loaded in this process (see KernelSearch.setup_s).
_LOADED: set[type] = set()


def expansion_limit(max_expansions: int | None) -> int:
    """The ``max_expansions`` slot of a kernel: -1 for none; a limit beyond any search's reach is no limit,
    clamped so every whole number fits the int64 slot."""
    return -1 if max_expansions is None else min(max_expansions, NO_BUDGET)


def workspace_bytes_per_cell(has_cost: bool, bfs: bool, neighborhood: int = 8) -> int:
    """Bytes per padded cell of A*, Dijkstra, greedy (and ``bfs``): the map's and one workspace's arrays.

    The map's legal-move byte (1) and costs (8, with a cost array); stamp 4, G
    8, parent 4 and, with 8 neighbours, the heap position 4 (BFS: its FIFO, 4,
    instead). The heap, the path and trace buffers and the headers come on top
    (:func:`map_bytes`, :func:`cell_buffer_bytes`, :func:`extra_buffer_bytes`).
    """
    extra = 4 if bfs or neighborhood == 8 else 0
    return 1 + 4 + 8 + 4 + (8 if has_cost else 0) + extra


def _round_up(n: int, to: int = LINE) -> int:
    return -(-n // to) * to


def map_bytes(cells: int, has_cost: bool) -> int:
    """Bytes of a :class:`gridnav._kernels.engine.PaddedMap` buffer: headers, offsets and steps (448 bytes),
    the legal-move bytes rounded up to 64, the costs (8 bytes without a cost array)."""
    return 448 + _round_up(cells) + (8 * cells if has_cost else 8)


def cell_buffer_bytes(cells: int, itemsizes: tuple[int, ...]) -> int:
    """Bytes of a cell buffer whose per-cell arrays have ``itemsizes``: a 512-byte header, then each array
    rounded up to 64 bytes."""
    return 8 * N_W_HEADER + sum(_round_up(cells * size) for size in itemsizes)


def extra_buffer_bytes(arrays: tuple[int, ...]) -> int:
    """Bytes of an extra buffer whose arrays take ``arrays`` bytes: a 256-byte header, each array rounded
    up to 64 bytes, and 64 bytes of slack to align the buffer on a cache line."""
    return 8 * N_X_HEADER + sum(_round_up(n) for n in arrays) + LINE


# ---------------------------------------------------------------------------------- loading
def compiled_functions(functions) -> list:
    """The numba dispatchers among ``functions`` (none with ``NUMBA_DISABLE_JIT``: they are plain functions)."""
    return [f for f in functions if hasattr(f, "stats")]


def _cache_misses(dispatchers: list) -> int:
    return sum(sum(d.stats.cache_misses.values()) for d in dispatchers)


def needs_loading(cls: type) -> bool:
    """Whether the first planner of kernel class ``cls`` must load its compiled code (see :func:`load_kernels`)."""
    if cls in _LOADED:
        return False
    if all(d.signatures for d in compiled_functions(cls.entry_points)):
        _LOADED.add(cls)  # in memory already (another class calls the same functions)
        return False
    return True


def load_kernels(cls: type, warm_up: Callable[[], object]) -> tuple[float, bool]:
    """Run ``warm_up`` (a search on a tiny map) so numba loads or compiles ``cls.entry_points``.

    Returns the seconds it took and whether numba compiled a kernel (a fresh
    install or a stale cache) rather than loading every one from its cache.
    """
    dispatchers = compiled_functions(cls.entry_points)
    misses = _cache_misses(dispatchers)
    began = _clock()
    _LOADED.add(cls)  # first, so the tiny instance of the warm-up does not load again
    try:
        warm_up()
    except BaseException:
        _LOADED.discard(cls)
        raise
    return _clock() - began, _cache_misses(dispatchers) > misses


def run_chunks(step: Callable[[int], int], deadline: float | None) -> int:
    """Run ``step(budget)`` (a kernel call returning a status) to the end, or in chunks until ``deadline``.

    For a kernel whose calls do not take the frame's buffers (D* Lite; the
    frame's kernels go through :func:`resume`). Without a deadline the kernel
    runs in one call. With one (``time.perf_counter``'s), the first call only
    starts the search, and each later one runs at most
    :data:`CHUNK_EXPANSIONS` expansions; the clock is read in between, and the
    search stops with ``LIMIT_REACHED`` once the deadline has passed.
    """
    if deadline is None:
        return step(NO_BUDGET)
    status = step(0)
    while status == PAUSED:
        if _clock() > deadline:
            return LIMIT_REACHED
        status = step(CHUNK_EXPANSIONS)
    return status


def resume(kernel, buffer: np.ndarray, ws: "Workspace", s: int, t: int, trace: int, r: tuple,
           deadline: float | None, positions: bool = False) -> tuple:
    """Call a kernel on the search frame again until its query ends; ``r`` is what its last call returned.

    A ``FULL`` buffer is grown (:meth:`Workspace.grow`; with ``positions``, a
    heap beyond :data:`INT32_ROWS` rows makes the index arrays int64) and the
    kernel resumes; with a ``deadline`` (``time.perf_counter``'s) the clock is
    read between chunks of :data:`CHUNK_EXPANSIONS` expansions and the query
    ends ``LIMIT_REACHED`` once it has passed. Returns the kernel's last answer.
    """
    while True:
        status = r[0]
        if status == PAUSED:  # only with a deadline
            if _clock() > deadline:  # type: ignore[operator]
                return (LIMIT_REACHED,) + r[1:]
        elif status == FULL:
            slot = int(ws.state[S_FULL])
            ws.grow(slot, int(ws.state[S_NEED]))
            if positions and slot == X_HEAP and ws.rows[slot] - 1 > INT32_ROWS:
                ws.widen()  # the heap positions must name rows beyond int32
        else:
            return r
        budget = NO_BUDGET if deadline is None else CHUNK_EXPANSIONS
        r = kernel(buffer, ws.buffer, ws.extra, s, t, 0, trace, budget)


# ---------------------------------------------------------------------------------- buffers
class Region:
    """One array of a workspace buffer: its slot (``W_*`` or ``X_*``) and what its rows hold.

    ``dtype`` is a NumPy dtype, or ``"index"`` for the cell buffer's index
    dtype; a row is ``width`` values. An array of the extra buffer starts with
    ``rows`` rows (0: absent until a query asks for it) and grows with the
    other arrays of its ``group`` (the four trace buffers grow together); with
    ``lanes`` it is that many arrays of equal length side by side, each grown in
    place (the ring of buckets of a distance field).
    """

    __slots__ = ("slot", "dtype", "width", "rows", "lanes", "group")

    def __init__(self, slot: int, dtype, width: int = 1, rows: int = 0, lanes: int = 1, group: tuple[int, ...] = ()):
        self.slot, self.dtype, self.width, self.rows, self.lanes = slot, dtype, width, rows, lanes
        self.group = group or (slot,)

    def itemsize(self, index_size: int) -> int:
        return index_size if self.dtype == "index" else np.dtype(self.dtype).itemsize

    def nbytes(self, rows: int, index_size: int = 8) -> int:
        return self.lanes * rows * self.width * self.itemsize(index_size)


#: The four trace buffers, one group.
EVENT_GROUP = (X_EV_KIND, X_EV_CELL, X_EV_PARENT, X_EV_VALUE)


def event_regions() -> tuple[Region, ...]:
    """The trace buffers of the extra buffer (absent until a traced query)."""
    return (Region(X_EV_KIND, np.uint8, group=EVENT_GROUP), Region(X_EV_CELL, np.int64, group=EVENT_GROUP),
            Region(X_EV_PARENT, np.int64, group=EVENT_GROUP), Region(X_EV_VALUE, np.float64, 3, group=EVENT_GROUP))


class Workspace:
    """The mutable, per-query part of a search: its cell buffer and extra buffer (see the module docstring).

    ``state`` is the cell buffer's ``int64`` header (the search's counters, its
    generation); ``path`` the ``(rows, 2)`` view of the path buffer.
    """

    __slots__ = ("cells", "buffer", "state", "extra", "path", "rows", "_cell_regions", "_extra_regions")

    def __init__(self, cells: int, cell_regions: tuple[Region, ...], extra_regions: tuple[Region, ...],
                 dtype: np.dtype):
        self.cells = cells
        self._cell_regions = cell_regions
        self._extra_regions = {r.slot: r for r in extra_regions}
        self._layout_cells(np.dtype(dtype), None)
        self.extra = np.zeros(N_X_HEADER, dtype=np.int64)
        self.rows = {slot: 0 for slot in self._extra_regions}
        self._layout_extra({r.slot: r.rows for r in extra_regions})

    # -- the cell buffer
    def _layout_cells(self, dtype: np.dtype, old: np.ndarray | None) -> None:
        size = dtype.itemsize
        at = 8 * N_W_HEADER // size
        spans = []
        for r in self._cell_regions:
            n = self.cells * r.itemsize(size)
            spans.append((r, at, at + -(-n // size)))
            at += _round_up(n) // size
        buffer = np.zeros(at, dtype=dtype)  # its pages are mapped when first written (see map_pages)
        state = buffer[:8 * N_W_HEADER // size].view(np.int64)
        if old is not None:
            state[:] = old.view(np.int64)[:N_W_HEADER]
        for r, a, b in spans:
            state[W_REGIONS + 2 * r.slot] = a
            state[W_REGIONS + 2 * r.slot + 1] = b
            if old is not None:  # the same values, index arrays converted
                was = old[self._span(old, r)]
                if r.dtype == "index":
                    buffer[a:b][:self.cells] = was[:self.cells]
                else:
                    buffer[a:b].view(np.uint8)[:self.cells * r.itemsize(size)] = \
                        was.view(np.uint8)[:self.cells * r.itemsize(size)]
        self.buffer, self.state = buffer, state

    def _span(self, buffer: np.ndarray, region: Region) -> slice:
        state = buffer[:8 * N_W_HEADER // buffer.itemsize].view(np.int64)
        return slice(int(state[W_REGIONS + 2 * region.slot]), int(state[W_REGIONS + 2 * region.slot + 1]))

    def cell_array(self, slot: int, dtype=None) -> np.ndarray:
        """A per-cell array (``W_*``) as the kernels see it (``dtype``: a view of another type)."""
        a, b = int(self.state[W_REGIONS + 2 * slot]), int(self.state[W_REGIONS + 2 * slot + 1])
        array = self.buffer[a:b]
        return array if dtype is None else array.view(dtype)

    @property
    def parent(self) -> np.ndarray:
        """The parents (``W_PARENT``), in the index dtype."""
        return self.cell_array(W_PARENT)

    def widen(self) -> None:
        """Make the index arrays int64 (the values kept): a heap outgrew the rows int32 positions can name."""
        if self.buffer.itemsize < 8:
            self._layout_cells(np.dtype(np.int64), self.buffer)

    @property
    def generation(self) -> int:
        """The generation of the last query (stamps hold ``2 * gen`` and ``2 * gen + 1``)."""
        return int(self.state[S_GEN])

    @generation.setter
    def generation(self, value: int) -> None:
        self.state[S_GEN] = value

    # -- the extra buffer
    def _layout_extra(self, rows: dict[int, int]) -> None:
        """A new extra buffer where array ``slot`` holds ``rows[slot]`` rows; the old arrays' rows are copied."""
        isz = self.buffer.itemsize
        at = N_X_HEADER
        spans = {}
        for slot in sorted(self._extra_regions):
            r = self._extra_regions[slot]
            n = r.nbytes(rows[slot], isz)
            spans[slot] = (at, at + n // 8 if n % 8 == 0 else at + n // 8 + 1)
            at += _round_up(n) // 8
        raw = np.zeros(at + LINE // 8, dtype=np.int64)
        skip = (-raw.ctypes.data % LINE) // 8
        extra = raw[skip:skip + at]
        old = self.extra
        for slot, (a, b) in spans.items():
            extra[2 * slot] = a
            extra[2 * slot + 1] = b
            was = old[old[2 * slot]:old[2 * slot + 1]]
            if was.size:
                r = self._extra_regions[slot]
                lanes = r.lanes
                old_lane, new_lane = was.size // lanes, (b - a) // lanes
                kept = min(old_lane, new_lane)
                for lane in range(lanes):
                    extra[a + lane * new_lane:a + lane * new_lane + kept] = was[lane * old_lane:lane * old_lane + kept]
        self.extra = extra
        self.rows = dict(rows)
        if X_PATH in spans:
            a, b = spans[X_PATH]
            self.path = extra[a:b].reshape(-1, 2)

    def extra_array(self, slot: int) -> np.ndarray:
        """Array ``slot`` (``X_*``) of the extra buffer, as int64."""
        return self.extra[int(self.extra[2 * slot]):int(self.extra[2 * slot + 1])]

    def grow(self, slot: int, need: int = 0) -> None:
        """Give array ``slot`` (and its group) at least ``need`` rows, and at least twice its rows when ``need`` is 0."""
        region = self._extra_regions[slot]
        rows = dict(self.rows)
        new = max(need, 2 * rows[slot], 1) if need == 0 or need > rows[slot] else rows[slot]
        for member in region.group:
            rows[member] = new
        self._layout_extra(rows)

    def ensure(self, slot: int, need: int) -> None:
        """At least ``need`` rows in array ``slot`` (and its group), kept from query to query."""
        if self.rows[slot] < need:
            self.grow(slot, need)

    def drop(self, slot: int) -> None:
        """Give array ``slot`` (and its group) back: no rows until a query asks again."""
        rows = dict(self.rows)
        for member in self._extra_regions[slot].group:
            rows[member] = 0
        self._layout_extra(rows)

    @property
    def nbytes(self) -> int:
        """Bytes held: the cell buffer and the extra buffer (with its alignment slack)."""
        return int(self.buffer.nbytes + self.extra.base.nbytes)

    def map_pages(self) -> None:
        """Have the system map every page of a fresh workspace now, by writing a zero into each.

        ``np.zeros`` leaves a large buffer's pages unmapped until they are first
        written, and each first write stops the kernel for a page fault (a few
        microseconds each: two thirds of the first query's time on a 384x384
        map, which took ten times its later queries). A planner maps its first workspace
        while it is built, so a query's ``time_s`` is its search. Only on a fresh
        workspace (all zeros beyond its headers); a buffer that grows later is
        mapped by the query that grows it.
        """
        self.buffer.view(np.uint8)[8 * N_W_HEADER::PAGE] = 0
        self.extra.view(np.uint8)[8 * N_X_HEADER::PAGE] = 0


class _WorkspacePool:
    """Every workspace a search has made, and the idle ones (the mixin of both drivers)."""

    def _pool_init(self) -> None:
        self._lock = threading.Lock()  # taken only to make a workspace and to read the list of them
        self._workspaces: list = []  # every workspace made: the most queries that ran at once
        self._idle: list = []
        self.workspace = self._new_workspace_kept()  # the first, made up front
        if self.workspace.nbytes <= MAP_PAGES_MAX_BYTES:
            self.workspace.map_pages()  # while the planner is built: the first query does not pay the page faults
        self._idle.append(self.workspace)

    def _new_workspace_kept(self):
        ws = self.new_workspace()
        with self._lock:
            self._workspaces.append(ws)
        return ws

    def _take(self):
        """An idle workspace, or a new one when every workspace is in use by another thread."""
        try:
            return self._idle.pop()  # atomic under the GIL: two threads never get the same one
        except IndexError:
            return self._new_workspace_kept()

    def _give_back(self, ws) -> None:
        self._idle.append(ws)

    @property
    def workspace_bytes(self) -> int:
        """Bytes held now: the map's arrays plus every workspace (heaps as they have grown so far).

        One workspace unless queries ran at the same time from several threads:
        then one per query that ran at once.
        """
        with self._lock:
            held = sum(ws.nbytes for ws in self._workspaces)
        return int(self.map.nbytes + held)

    @property
    def workspace_count(self) -> int:
        """Workspaces made so far: the most queries that ran at the same time."""
        return len(self._workspaces)


class KernelSearch(_WorkspacePool):
    """Drives one compiled search on the search frame for one grid and options (see the module docstring).

    A subclass declares its compiled functions (``entry_points``; the first is
    the query's kernel, called ``kernel(map_buffer, cell_buffer, extra_buffer,
    start, goal, fresh, trace, budget)`` and returning ``(status, expanded,
    visited, path rows, cost, length)``), its per-cell arrays
    (:meth:`_cell_regions`), the arrays of its extra buffer
    (:meth:`_extra_regions`) and the options it writes into the map's header
    (:meth:`_configure`). ``start`` and ``goal`` are padded cells, -1 for
    several (then in the ``X_ENDS`` array); ``fresh`` starts a new query, else
    the call resumes the one under way.

    ``setup_s`` is the time this instance spent loading the class's compiled
    code (numba's cache or a compilation): non-zero only for the first instance
    of the class in a process, 0.0 for every later one.
    """

    #: The compiled functions queries call; loaded when the first planner of the class is built.
    entry_points: tuple = ()
    #: The map and query of the loading search: the smallest problem that runs the whole kernel
    #: (a free 2x3 map, corner to corner, so the path has a diagonal step with 8 neighbours).
    WARM_UP_SHAPE = (2, 3)
    #: Per-cell arrays of the extra buffer a traced query needs besides the trace buffers (X_* slots).
    trace_arrays: tuple[int, ...] = ()
    #: Whether ``W_POS`` holds heap rows (then a heap beyond INT32_ROWS rows makes the index arrays int64).
    positions = False
    #: ``_result(ws, answer, trace)``, a subclass's method, makes the result of a query whose answer (the
    #: kernel's last tuple) says more than a cell path in ``X_PATH`` (jump points, a polyline); None: that path.
    _result = None

    def __init__(self, grid: Grid, options: PlanOptions):
        self.grid = grid
        self.options = options
        rows, cols = grid.shape
        cells = self._padded_cells()
        self.index_dtype = index_dtype(cells)
        per_cell = self._bytes_per_cell()
        check_fits(f"a planner's workspace for the {rows}x{cols} grid ({per_cell} bytes per cell)", cells * per_cell,
                   "plan on a part of the map, or a coarser one")
        self._build()
        self._time_limit_s = options.time_limit_s
        self._pool_init()
        self.setup_compiled = False
        self.setup_s = 0.0
        if needs_loading(type(self)):
            self.setup_s, self.setup_compiled = load_kernels(type(self), self._warm_up)

    def _warm_up(self) -> None:
        rows, cols = self.WARM_UP_SHAPE
        unlimited = self.options._derived(max_expansions=None, time_limit_s=None)  # a full search
        tiny = type(self)(Grid(np.zeros((rows, cols), dtype=bool)), unlimited)
        tiny.search((0, 0), (rows - 1, cols - 1))

    # --- hooks -------------------------------------------------------------------
    def _padded_cells(self) -> int:
        """Cells of the per-cell arrays: the padded map's."""
        rows, cols = self.grid.shape
        return (rows + 2) * (cols + 2)

    def _bytes_per_cell(self) -> int:
        """Bytes per padded cell a planner needs while it is built (checked before anything is allocated)."""
        per_cell = workspace_bytes_per_cell(self.grid.cost is not None, bfs=True) + 3  # + legal_move_map's temporaries
        return per_cell + (8 if self.index_dtype.itemsize == 8 else 0)

    def _build(self) -> None:
        """Make ``self.map`` with the search's options in its header."""
        options, grid = self.options, self.grid
        self.map = m = self._new_map()
        m.thaw()
        m.ints[M_HEURISTIC] = HEURISTICS[options.effective_heuristic].code
        m.ints[M_MAX_EXPANSIONS] = expansion_limit(options.max_expansions)
        m.floats[MF_WEIGHT] = options.weight
        m.floats[MF_H_SCALE] = grid.min_cost
        self._configure(m)
        m.freeze()
        self._buffer = m.buffer
        self._width = m.width
        self._kernel = self.entry_points[0]

    def _new_map(self) -> PaddedMap:
        """The map: the padded cell map with the kernel's own per-map arrays (:meth:`_own_bytes`)."""
        options = self.options
        return PaddedMap(self.grid, options.neighborhood, options.corner_cutting, self._own_bytes())

    def _own_bytes(self) -> tuple[int, ...]:
        """Sizes in bytes of the kernel's own per-map arrays (:meth:`PaddedMap.own_array`), filled by :meth:`_configure`."""
        return ()

    def _configure(self, m: PaddedMap) -> None:
        """Write what the kernel reads beyond the common options into the map's header (and its own arrays)."""
        m.ints[M_GREEDY] = 0
        m.floats[MF_KEY_SCALE] = search_key_scale(self.grid, self.options)  # refuses as the reference does

    def _cell_regions(self) -> tuple[Region, ...]:
        raise NotImplementedError

    def _heap_rows(self) -> int:
        """Rows of a heap as first made: :data:`INITIAL_HEAP_ROWS`, or the map's cells if fewer, plus row 0."""
        return min(INITIAL_HEAP_ROWS, max(self.map.cells, 16)) + 1

    def _extra_regions(self) -> tuple[Region, ...]:
        raise NotImplementedError

    def new_workspace(self) -> Workspace:
        """A fresh workspace for this map (one per concurrent query)."""
        return Workspace(self.map.cells, self._cell_regions(), self._extra_regions(), self.index_dtype)

    # --- the query -----------------------------------------------------------------
    def search(self, start: Cell, goal: Cell, trace: bool = False) -> PlanResult:
        """Search between free, in-bounds ``(row, col)`` cells; safe to call from several threads."""
        try:
            ws = self._idle.pop()  # atomic under the GIL: two threads never get the same one
        except IndexError:
            ws = self._new_workspace_kept()
        try:
            width = self._width
            return self._query(ws, start[0] * width + start[1] + width + 1, goal[0] * width + goal[1] + width + 1,
                               1 if trace else 0)
        finally:
            self._idle.append(ws)

    def search_many(self, starts: tuple[Cell, ...], goals: tuple[Cell, ...], trace: bool = False) -> PlanResult:
        """Search from any of ``starts`` to the cheapest of ``goals`` (free, in-bounds, distinct cells)."""
        if len(starts) == 1 and len(goals) == 1:
            return self.search(starts[0], goals[0], trace)
        ws = self._take()
        try:
            return self._query(ws, *self._write_ends(ws, starts, goals), 1 if trace else 0)
        finally:
            self._give_back(ws)

    def _query(self, ws: Workspace, s: int, t: int, trace: int) -> PlanResult:
        """One query on ``ws`` from padded cell ``s`` to ``t`` (-1: several, in ``X_ENDS``): one compiled call
        unless a time limit is set or a buffer is full; the result with a copy of the path."""
        if trace:
            self._start_trace(ws)
        kernel = self._kernel
        if self._time_limit_s is None:
            r = kernel(self._buffer, ws.buffer, ws.extra, s, t, 1, trace, NO_BUDGET)
            if r[0] > LIMIT_REACHED:  # a buffer is full
                r = resume(kernel, self._buffer, ws, s, t, trace, r, None, self.positions)
        else:
            deadline = _clock() + self._time_limit_s
            r = resume(kernel, self._buffer, ws, s, t, trace, kernel(self._buffer, ws.buffer, ws.extra, s, t, 1, trace, 0),
                       deadline, self.positions)
        events = self._events(ws) if trace else None
        if self._result is not None:
            return self._result(ws, r, events)
        status, expanded, visited, rows, cost, length = r
        if status == FOUND:
            return outcome(_FOUND, ws.path[:rows].copy(), cost, expanded, visited, events, length)
        return outcome(_STATUS[status], None, _NAN, expanded, visited, events)

    def _write_ends(self, ws: Workspace, starts: tuple[Cell, ...], goals: tuple[Cell, ...]) -> tuple[int, int]:
        """Several starts or goals into ``X_ENDS`` (the layout's ``ENDS_*``); the kernel's ``start`` and ``goal``."""
        from ..ends import HEURISTIC_GOALS, goal_box

        width = self.map.width
        sources = (np.array(starts, dtype=np.int64) + 1) @ np.array([width, 1], dtype=np.int64)
        padded_rc = np.array(goals, dtype=np.int64).reshape(-1, 2) + 1
        targets = padded_rc if len(goals) <= HEURISTIC_GOALS else padded_rc[:0]
        several_starts, several_goals = len(starts) > 1, len(goals) > 1
        n_sources = len(sources) if several_starts else 0
        n_goals = len(goals) if several_goals else 0
        n_targets = len(targets) if several_goals else 0
        ws.ensure(X_ENDS, ENDS_DATA + n_sources + n_goals + 2 * n_targets)
        if several_goals:
            ws.ensure(X_MARK, self.map.cells)
        ends = ws.extra_array(X_ENDS)
        ends[ENDS_SOURCES], ends[ENDS_GOALS], ends[ENDS_TARGETS] = n_sources, n_goals, n_targets
        ends[ENDS_BOX] = 1 if several_goals and n_targets == 0 else 0
        if ends[ENDS_BOX]:
            ends[ENDS_BOX_AT:ENDS_BOX_AT + 4] = np.array(goal_box(goals), dtype=np.int64) + 1
        at = ENDS_DATA
        ends[at:at + n_sources] = sources[:n_sources]
        at += n_sources
        ends[at:at + n_goals] = (padded_rc[:, 0] * width + padded_rc[:, 1])[:n_goals]
        at += n_goals
        ends[at:at + 2 * n_targets] = targets[:n_targets].reshape(-1)
        s = -1 if several_starts else int(sources[0])
        t = -1 if several_goals else int(padded_rc[0, 0] * width + padded_rc[0, 1])
        return s, t

    def _start_trace(self, ws: Workspace) -> None:
        ws.ensure(X_EV_KIND, INITIAL_EVENTS)
        for slot in self.trace_arrays:
            ws.ensure(slot, self.map.cells)

    def _events(self, ws: Workspace) -> SearchTrace:
        """The trace of the query that just ended; its own copies (the next query reuses the buffers)."""
        n = int(ws.state[S_EVENTS])
        m = self.map
        trace = SearchTrace.from_events(
            m.shape, ws.extra_array(X_EV_KIND).view(np.uint8)[:n].copy(), m.unpad(ws.extra_array(X_EV_CELL)[:n]),
            m.unpad(ws.extra_array(X_EV_PARENT)[:n]), ws.extra_array(X_EV_VALUE).view(np.float64)[:3 * n],
        )
        if ws.rows[X_EV_KIND] > KEPT_EVENTS:
            ws.drop(X_EV_KIND)
        return trace
