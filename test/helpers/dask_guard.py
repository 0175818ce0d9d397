"""Preload of the tests' Dask workers (`dask worker --preload`): a worker may not open a file
under the folders of PRONAV_FORBIDDEN (the repository's worlds/), so a run that reads a world
or data file on the worker instead of getting it with its task fails."""

from __future__ import annotations

import os
import sys
from typing import Any

FORBIDDEN = [os.path.abspath(path) for path in os.environ["PRONAV_FORBIDDEN"].split(os.pathsep)]


def _refuse_forbidden_opens(event: str, args: tuple[Any, ...]) -> None:
    if event != "open" or not args or not isinstance(args[0], str | bytes | os.PathLike):
        return
    path = os.path.abspath(os.fsdecode(args[0]))
    if any(path == folder or path.startswith(folder + os.sep) for folder in FORBIDDEN):
        raise PermissionError(f"a Dask worker opened {path}, which its task should carry")


sys.addaudithook(_refuse_forbidden_opens)
