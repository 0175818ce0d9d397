"""Write docs/paper.md, its figures and the closed-loop records: `make paper`.

    python -m pronav_bench.paper docs/paper.md docs/paper/

About a minute on one core: the closed-form facts take seconds, the closed-loop runs the rest.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pronav_bench.paper.closed_loop import closed_loop
from pronav_bench.paper.figures import closed_form_facts
from pronav_bench.paper.page import RECORDS_FILE, render_page
from pronav_bench.paper.plots import write_plots
from pronav_bench.report import json_ready


def records_text(records: dict[str, object]) -> str:
    """The closed-loop records as the JSON file holds them (non-finite numbers as null)."""
    return json.dumps(json_ready(records), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m pronav_bench.paper",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("page", type=Path, help="the Markdown page to write (docs/paper.md)")
    parser.add_argument("figures", type=Path, help="folder of its PNGs and JSON (docs/paper/)")
    args = parser.parse_args(argv)
    facts = closed_form_facts()
    runs, records = closed_loop(facts)
    args.figures.mkdir(parents=True, exist_ok=True)
    text = records_text(records)
    (args.figures / RECORDS_FILE).write_text(text, encoding="utf-8")
    for path in write_plots(facts, runs, args.figures):
        print(f"wrote {path}", file=sys.stderr)
    page = render_page(facts, json.loads(text), args.page.parent, args.figures)
    args.page.parent.mkdir(parents=True, exist_ok=True)
    args.page.write_text(page, encoding="utf-8")
    print(f"wrote {args.page} and {args.figures / RECORDS_FILE}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
