"""The one place numba is imported; importing it costs about half a second, so only engines do.

Every kernel is compiled with ``nogil=True``: a kernel works on its own
workspace and on read-only map arrays and touches no Python object, so it lets
other threads run while it searches. That is what makes threads sharing one
:class:`gridnav.Planner` (``Planner.plan_many``) run in parallel.

numba's on-disk cache does not key compiled code on these flags, only on the
kernel's own source file: after changing them here, clear the cache
(``make clean``).
"""

from numba import config
from numba import njit as _njit

__all__ = ["njit", "trailing_zeros"]


def njit(*args, **options):
    """``numba.njit`` with ``nogil=True`` unless a kernel says otherwise."""
    options.setdefault("nogil", True)
    return _njit(*args, **options)


if config.DISABLE_JIT:  # NUMBA_DISABLE_JIT=1 runs kernel bodies as Python, where an intrinsic cannot run

    def trailing_zeros(x):
        """Index of the lowest set bit of a non-zero integer (count-trailing-zeros)."""
        x = int(x)
        return (x & -x).bit_length() - 1

else:
    from numba.cpython.unsafe.numbers import trailing_zeros  # LLVM cttz: one instruction (tzcnt / bsf)
