"""Errors of the bag tools: one class, the bag and the reason in the message."""

from __future__ import annotations


class BagError(Exception):
    """A bag that cannot be written or read whole: `BagError: bags/x: read 10 of 12 messages`."""


class IncompleteBagError(BagError):
    """A bag read whole that lacks what a replay needs; `missing` names each absent topic."""

    def __init__(self, message: str, missing: tuple[str, ...]) -> None:
        super().__init__(message)
        self.missing = missing
