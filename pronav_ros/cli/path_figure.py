"""A PNG of predicted paths (42) for `pronav predict` and `pronav plan` (matplotlib, Agg)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pronav_core.types import FloatArray


def write_path_figure(
    file: str | Path,
    title: str,
    paths: Sequence[tuple[str, FloatArray]],
    points: Sequence[tuple[str, tuple[float, float]]],
) -> Path:
    """Draw labelled polylines (k, 2) and labelled points in the plane frame; write a PNG."""
    figure = Figure(figsize=(6.4, 6.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for label, path in paths:
        axes.plot(path[:, 0], path[:, 1], label=label)
    for label, (x, y) in points:
        axes.plot([x], [y], marker="o", linestyle="none", label=label)
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x")
    axes.set_ylabel("y")
    axes.grid(True, linewidth=0.5)
    axes.legend(loc="best", fontsize="small")
    axes.set_title(title)
    target = Path(file)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=110)
    return target
