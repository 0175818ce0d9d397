"""Compiled kernels: the inner loops where numpy's per-call cost outweighs the arithmetic.

`kernel` compiles a function with numba (nopython: no Python object inside) for the argument
types it names, when its module is imported. The machine code is cached on disk; where and
when is told in docs/controller.md, "First start".

A kernel gives the results of the same arithmetic in IEEE double precision, in numpy's order of
operations where it replaced numpy code. sin, arcsin or a power may still differ from numpy's
in the last bit, which is why the reference bags are made from the compiled code.

Arrays of any layout are accepted ("float64[:, :]") if writable, read-only ones where the
signature says so (`read_only`). An argument of another type is a TypeError, not a new
compilation. Settings go in as structured arrays of one record (`record`), read by name.
"""

from __future__ import annotations

import functools
import importlib
import struct
import warnings
from collections.abc import Callable
from typing import Any, Literal, TypeVar, cast

import numba
import numpy as np

KERNEL_MODULES = (
    "pronav_core.navigation.family",
    "pronav_core.navigation.guidance",
    "pronav_core.navigation.moving",
    "pronav_core.navigation.navigation_function",
    "pronav_core.navigation.safety",
    "pronav_core.navigation.scan_objects",
    "pronav_core.navigation.scan_processing",
    "pronav_core.navigation.tracking",
)
"""The modules that define kernels (test/unit/test_compiled.py checks the list is complete)."""

KernelFunction = TypeVar("KernelFunction", bound=Callable[..., Any])


def kernel(signature: str, **records: np.dtype[Any]) -> Callable[[KernelFunction], KernelFunction]:
    """The decorator compiling a function for `signature` in nopython mode, cached on disk.

    `signature` lists numba's argument types, as "(float64, float64[:, :])". Each keyword names
    a structured dtype; in the signature, that name is an array of its records (any layout),
    readonly(name) a read-only one. The compiled function releases the GIL.
    """
    return _compiler(_argument_types(signature, records), "never")


def kernel_step(
    signature: str, **records: np.dtype[Any]
) -> Callable[[KernelFunction], KernelFunction]:
    """`kernel` for a step of a larger kernel: inlined where another kernel calls it, so that
    splitting a kernel into named steps costs no call."""
    return _compiler(_argument_types(signature, records), "always")


def _compiler(
    types: Any, inline: Literal["always", "never"]
) -> Callable[[KernelFunction], KernelFunction]:
    """The decorator of `kernel` and `kernel_step`, for numba's argument types."""

    def compiled(function: KernelFunction) -> KernelFunction:
        try:
            dispatcher = numba.njit(types, cache=True, nogil=True, inline=inline)(function)
        except RuntimeError as error:  # numba finds no writable folder for its cache
            warnings.warn(
                f"{function.__qualname__}: {error}; compiled without a cache", stacklevel=3
            )
            dispatcher = numba.njit(types, nogil=True, inline=inline)(function)
        return cast(KernelFunction, dispatcher)

    return compiled


def _argument_types(signature: str, records: dict[str, np.dtype[Any]]) -> Any:
    """numba's argument types of `signature`, the names of `records` read as record arrays."""
    if not records:
        return signature
    names = {name: numba.from_dtype(dtype)[:] for name, dtype in records.items()}
    return eval(
        signature, {"__builtins__": {}}, {**vars(numba.types), **names, "readonly": _readonly}
    )


def _readonly(array: Any) -> Any:
    """The read-only form of a numba array type, for a signature."""
    return numba.types.Array(array.dtype, array.ndim, "A", readonly=True)


def record(dtype: np.dtype[Any], **values: Any) -> np.ndarray:
    """A structured array of one record of `dtype`, every field given by name, in its order.

    Kernels take their settings so: numba passes a record array as fast as a float, and its
    fields read by name.
    """
    if tuple(values) != dtype.names:
        raise TypeError(f"fields {tuple(values)} are not those of {dtype}, in its order")
    packed = bytearray(_packing(dtype).pack(*values.values()))
    return np.frombuffer(packed, dtype)


_FIELD_CODES = {"f8": "d", "i8": "q", "b1": "?"}


@functools.lru_cache(maxsize=64)
def _packing(dtype: np.dtype[Any]) -> struct.Struct:
    """The struct layout of a packed, native dtype of float64, int64 and bool fields."""
    codes = [_FIELD_CODES[dtype[name].str[1:]] for name in dtype.names or ()]
    packing = struct.Struct("=" + "".join(codes))
    if packing.size != dtype.itemsize:
        raise TypeError(f"{dtype} is not packed")
    return packing


def read_only(dtype: str, dimensions: int = 1) -> str:
    """numba's type, for a signature, of a read-only array of any layout.

    Such are a table cached by the caller or a message's buffer. For "float64" it is
    'Array(float64, 1, "A", readonly=True)'.
    """
    return f'Array({dtype}, {dimensions}, "A", readonly=True)'


def compile_all() -> list[str]:
    """Import every module of KERNEL_MODULES, so that each kernel is compiled and cached.

    A kernel already cached is loaded instead. Returns the modules' files. setup.py's install
    runs it on the installed package.
    """
    return [str(importlib.import_module(name).__file__) for name in KERNEL_MODULES]


__all__ = ["KERNEL_MODULES", "compile_all", "kernel", "kernel_step", "read_only", "record"]
