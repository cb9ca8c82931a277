"""Compiled kernels (numba) and the engine that drives them.

Nothing here is imported by ``import gridnav``: the ``numba`` backend's loader
in :mod:`gridnav.backends` imports :mod:`gridnav._kernels.engine` on first use,
and that is when numba itself is loaded. Kernels are compiled with
``cache=True``, so a fresh install compiles once and later processes load the
machine code from numba's on-disk cache.
"""
