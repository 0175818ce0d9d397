"""Markdown pages from the Jinja2 templates of pronav_bench/templates/."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

import jinja2

TEMPLATES = jinja2.PackageLoader("pronav_bench", "templates")


def render(
    template: str, filters: Mapping[str, Callable[..., Any]] | None = None, **context: Any
) -> str:
    """The template (a file name in templates/) filled in, blank lines kept to one in a row.

    `filters` are added to Jinja2's own. An undefined name in the template is an error.
    """
    environment = jinja2.Environment(
        loader=TEMPLATES,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    environment.filters.update(filters or {})
    text = environment.get_template(template).render(**context)
    return re.sub(r"\n{3,}", "\n\n", text).strip("\n") + "\n"
