"""Compiled kernels: the few inner loops where numpy's per-call cost outweighs the arithmetic.

A navigator step works on arrays of a few dozen elements (five speed shares, a dozen samples
of a stop, a few hundred nearby returns), where each numpy call costs a few microseconds
whatever its size; a loop of a hundred such calls then costs more than the numbers it moves
(docs/benchmarks.md, where the step's time goes). `kernel` compiles such a loop with numba
(nopython, no Python objects inside) and caches the machine code on disk: beside the module,
or in numba's user cache where the package is installed read-only. A process then pays the
load, not the compilation, and its results are those of the same loop in IEEE double precision.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

KernelFunction = TypeVar("KernelFunction", bound=Callable[..., Any])


def kernel(function: KernelFunction) -> KernelFunction:
    """`function` compiled in nopython mode, cached on disk, releasing the GIL while it runs."""
    return cast(KernelFunction, numba.njit(cache=True, nogil=True)(function))


__all__ = ["kernel"]
