"""The docs' commands that start nodes over DDS (`make demo`, `pronav demo`, `.venv/bin/simulator`
...): every page holding one runs here, in order (test/helpers/docs_commands.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from docs_commands import PAGES, page_commands, run_command, scratch_folder

LIVE_PAGES = [page for page in PAGES if any(doc.live for doc in page_commands(page))]


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize("page", LIVE_PAGES)
def test_each_command_of_a_page_runs_without_a_traceback_and_with_its_documented_status(
    page: str, tmp_path: Path
) -> None:
    folder = scratch_folder(tmp_path)
    for doc in page_commands(page):
        if doc.skip is None:
            run_command(doc, folder)
