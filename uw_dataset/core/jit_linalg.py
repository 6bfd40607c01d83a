# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Small dense products for compiled loops (numba) that write into given arrays.

numba's ``@`` on small arrays allocates its result and calls BLAS (a 6 x 6 product cost
more in the call than in the arithmetic), whose summation order depends on the kernel
OpenBLAS picks for the CPU (SkylakeX, Haswell and Sandybridge kernels give different last
bits). These loops allocate nothing and sum in index order on every CPU. (What the
simulation takes from LAPACK, the LQR gain and the thrust allocation, may still differ
between CPUs in the last bits.)

``no_refcount_jit``: numba's ``njit`` for kernels that allocate nothing. numba's runtime counts
the references of every array view a kernel takes (``w[row]``, ``state[3:6]``: a call
to increment and one to decrement each); in the Fossen derivative those calls cost more
than its arithmetic. Without the runtime (numba's ``_nrt`` option) views are plain
structs, and an allocation in such a kernel is refused when it compiles.
"""
from __future__ import annotations

from typing import Any, Callable, TypeVar, cast

import numpy as np
from numpy.typing import NDArray
from numba import njit

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['no_refcount_jit', 'mat_vec', 'mat_t_vec', 'cross_into', 'mat_t_mat']

_F = TypeVar('_F', bound=Callable[..., Any])


def no_refcount_jit(inline: bool = False, error_model: str = 'numpy') -> Callable[[_F], _F]:
    """Return ``njit`` (cached) without reference counting, inlined where it is called if asked."""
    options: dict[str, Any] = {'cache': True, 'error_model': error_model, '_nrt': False}
    if inline:
        options['inline'] = 'always'
    return cast(Callable[[_F], _F], njit(**options))


@no_refcount_jit(inline=True)
def mat_vec(a: FloatArray, x: FloatArray, out: FloatArray) -> None:
    """Write a x into ``out`` (sums in index order)."""
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] = s


@no_refcount_jit(inline=True)
def mat_t_vec(a: FloatArray, x: FloatArray, out: FloatArray) -> None:
    """Write a^T x into ``out``."""
    for i in range(a.shape[1]):
        s = 0.0
        for j in range(a.shape[0]):
            s += a[j, i] * x[j]
        out[i] = s


@no_refcount_jit(inline=True)
def cross_into(a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """Write a x b into ``out`` (as np.cross: a1 b2 - a2 b1, ...; not aliasing a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@no_refcount_jit(inline=True)
def mat_t_mat(a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """Write a^T b of 3 x 3 matrices into ``out``."""
    for i in range(3):
        for j in range(3):
            s = 0.0
            for m in range(3):
                s += a[m, i] * b[m, j]
            out[i, j] = s
