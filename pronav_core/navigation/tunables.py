"""Design constants as dataclass fields that carry their meaning: one way to declare them.

The navigator's second tier of values (`NavigatorTunables` and its parts, the tracker's
`TrackerConfig`) are not ROS parameters but are documented like them. Each field says what it
means (and, where it is checked, its range), and docs/controller.md is written from that.
"""

from __future__ import annotations

from dataclasses import field
from typing import Any


def tunable(
    default: Any, description: str, minimum: float | None = None, maximum: float | None = None
) -> Any:
    """A field with its default, its one-line meaning and, optionally, its accepted range."""
    metadata = {"description": description, "minimum": minimum, "maximum": maximum}
    return field(default=default, metadata=metadata)
