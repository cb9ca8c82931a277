"""The one place numba is imported; importing it costs about half a second, so only engines do."""

from numba import config, njit

__all__ = ["njit", "trailing_zeros"]

if config.DISABLE_JIT:  # NUMBA_DISABLE_JIT=1 runs kernel bodies as Python, where an intrinsic cannot run

    def trailing_zeros(x):
        """Index of the lowest set bit of a non-zero integer (count-trailing-zeros)."""
        x = int(x)
        return (x & -x).bit_length() - 1

else:
    from numba.cpython.unsafe.numbers import trailing_zeros  # LLVM cttz: one instruction (tzcnt / bsf)
