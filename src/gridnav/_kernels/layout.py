"""The kernels' argument layout and codes, derived from the core tables.

A kernel takes one ``int64`` vector ``ints`` (the query, the options as
integer codes and the search's counters, so a paused search resumes from its
arrays alone) and one ``float64`` vector ``floats``, indexed by the ``I_*``
and ``F_*`` slots below. Heuristic codes come from
:data:`gridnav.heuristics.HEURISTICS` and trace event codes from
:mod:`gridnav.trace`, so the kernels and the Python side cannot disagree.

numba caches compiled kernels keyed on their own source file: after editing a
table these constants come from, clear the cache (``make clean``).
"""

from __future__ import annotations

from ..heuristics import HEURISTICS
from ..trace import EXPAND, OPEN, UPDATE

# --- ``ints`` (int64) ---------------------------------------------------------------
I_START = 0           # padded index of the start
I_GOAL = 1            # padded index of the goal
I_WIDTH = 2           # padded width (cols + 2)
I_NEIGHBORS = 3       # 4 or 8
I_HEURISTIC = 4       # heuristic code (H_* below)
I_GREEDY = 5          # 1: priority h and first parent kept
I_MAX_EXPANSIONS = 6  # -1: no limit
I_HAS_COST = 7        # 1: the cost array holds entry costs
I_GEN = 8             # generation of this query (>= 1)
I_TRACE = 9           # 1: record events in the trace buffers
I_EXPANDED = 10       # state: cells closed so far
I_VISITED = 11        # state: distinct cells that entered the open list
I_COUNTER = 12        # state: insertions so far (the tie-break's last key)
I_SIZE = 13           # state: heap entries / BFS queue tail
I_HEAD = 14           # state: BFS queue head
I_STARTED = 15        # state: 1 once the start is in the open list
I_EVENTS = 16         # state: trace events recorded so far
N_INTS = 17

# --- ``floats`` (float64) -----------------------------------------------------------
F_WEIGHT = 0
F_H_SCALE = 1
F_KEY_SCALE = 2   # gridnav.tiebreak.search_key_scale: f and h times this, rounded, are the keys
N_FLOATS = 3

# --- what a kernel call returns -----------------------------------------------------
FOUND = 0
NO_PATH = 1
LIMIT_REACHED = 2
PAUSED = 3      # ``budget`` expansions done: read the clock, call again
HEAP_FULL = 4   # grow the heap (keep its rows), call again
TRACE_FULL = 5  # grow the trace buffers (keep their rows), call again

# --- ``offsets`` (int64): three blocks of 8, one entry per OFFSETS row --------------
O_FLAT = 0   # d_row * width + d_col
O_DR = 8     # d_row
O_DC = 16    # d_col
N_OFFSETS = 24

# --- heuristic codes ------------------------------------------------------------------
H_MANHATTAN = HEURISTICS["manhattan"].code
H_EUCLIDEAN = HEURISTICS["euclidean"].code
H_OCTILE = HEURISTICS["octile"].code
H_CHEBYSHEV = HEURISTICS["chebyshev"].code
H_ZERO = HEURISTICS["zero"].code

# --- trace events -------------------------------------------------------------------
EV_OPEN = OPEN
EV_UPDATE = UPDATE
EV_EXPAND = EXPAND
# Events one expansion can add at most: its own, plus one per neighbour.
EVENTS_PER_EXPANSION = 9
