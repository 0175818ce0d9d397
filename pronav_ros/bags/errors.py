"""Errors of the bag tools: one class, the bag and the reason in the message."""

from __future__ import annotations


class BagError(Exception):
    """A bag that cannot be written or read whole: `BagError: bags/x: read 10 of 12 messages`."""
