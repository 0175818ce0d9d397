"""Error classes of pronav_core: each names the offending value."""

from __future__ import annotations


class PronavError(ValueError):
    """Base class: an input that the mathematics of the paper does not accept."""


class NavigationConstantError(PronavError):
    """The navigation constant N of (19) must satisfy N >= 1."""

    def __init__(self, value: object) -> None:
        super().__init__(f"navigation constant N = {value} must be >= 1 (law (19))")


class DegenerateGeometryError(PronavError):
    """A point coincides with another where a line of sight is needed."""
