"""Compiled kernels: the few inner loops where numpy's per-call cost outweighs the arithmetic.

A navigator step works on arrays of a few dozen elements (five speed shares, a dozen samples
of a stop, a few hundred nearby returns), where each numpy call costs a few microseconds
whatever its size; a loop of a hundred such calls then costs more than the numbers it moves
(docs/benchmarks.md, where the step's time goes). `kernel` compiles such a loop with numba
(nopython, no Python objects inside) for the argument types it names, when its module is
imported, and caches the machine code on disk: beside the module, or in numba's user cache
where the package is installed read-only. A process then pays the load (about a second, once,
before a node is ready) rather than the compilation, never at its first step; its results are
those of the same loop in IEEE double precision. Arrays of any layout are accepted
("float64[:, :]") if writable, and an argument of another type (a read-only array is one) is
a TypeError, not a new compilation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

KernelFunction = TypeVar("KernelFunction", bound=Callable[..., Any])


def kernel(signature: str) -> Callable[[KernelFunction], KernelFunction]:
    """The decorator compiling a function for `signature` (numba's argument types, as
    "(float64, float64[:, :])") in nopython mode, cached on disk, releasing the GIL."""

    def compiled(function: KernelFunction) -> KernelFunction:
        return cast(KernelFunction, numba.njit(signature, cache=True, nogil=True)(function))

    return compiled


__all__ = ["kernel"]
