"""The one place numba is imported; importing it costs about half a second, so only engines do."""

from numba import njit

__all__ = ["njit"]
