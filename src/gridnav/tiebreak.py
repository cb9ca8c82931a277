"""The tie-break rule shared by every engine.

The open list pops the entry with the lowest ``f``, then the lowest ``h``, then
the one inserted first. ``f`` and ``h`` are compared as integers on a fixed
quantum of 2**-30 cells (about 1e-9), so two sums of the same steps taken in
different orders, which can differ in the last bits of a float, still tie.
Multiplying by a power of two is exact, so every engine computes the same key
from the same float.

>>> priority_key(1.0 + 2 ** -40) == priority_key(1.0)
True
>>> priority_key(0.5) < priority_key(0.5 + 2 ** -29)
True
"""

from __future__ import annotations

import math

__all__ = ["QUANTUM_BITS", "QUANTUM_SCALE", "priority_key"]

QUANTUM_BITS = 30
QUANTUM_SCALE = float(2**QUANTUM_BITS)


def priority_key(value: float) -> int:
    """``value`` rounded to the nearest multiple of the quantum, as an integer count."""
    return int(math.floor(value * QUANTUM_SCALE + 0.5))
