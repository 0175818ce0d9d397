"""A log that says each cause once, then at most once a period with the count in between.

The nodes log refused input, skipped views and refused transitions through it, so that a stream
of bad messages is said, never flooded (docs/reliability.md).
"""

from __future__ import annotations

import time
from collections.abc import Callable

REJECTION_LOG_PERIOD = 10.0
"""Seconds between two log lines about the same cause of rejected input."""


class CauseLog:
    """Logs each cause once, then at most once per `period` seconds with the count in between."""

    def __init__(self, log: Callable[[str], object], period: float = REJECTION_LOG_PERIOD) -> None:
        self._log = log
        self._period = period
        self._seen: dict[str, tuple[float, int]] = {}

    def report(self, cause: str, message: str) -> None:
        now = time.monotonic()
        seen = self._seen.get(cause)
        if seen is None:
            self._log(message)
            self._seen[cause] = (now, 0)
        elif now - seen[0] >= self._period:
            self._log(f"{message} (and {seen[1]} more times since)" if seen[1] else message)
            self._seen[cause] = (now, 0)
        else:
            self._seen[cause] = (seen[0], seen[1] + 1)


__all__ = ["REJECTION_LOG_PERIOD", "CauseLog"]
