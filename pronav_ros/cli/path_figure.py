"""PNGs of paths (matplotlib, Agg): predicted paths (42) for `pronav predict` and `pronav plan`,
and a world's runs for `pronav demo`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from pronav_core.types import FloatArray
from sim_node.world import World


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


def world_axes(world: World, size: tuple[float, float]) -> tuple[Figure, Axes]:
    """A figure of `size` inches whose axes show the world's still obstacles."""
    figure = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for x, y, radius in np.asarray(world.circles).reshape(-1, 3).tolist():
        axes.add_patch(Circle((x, y), radius, color="0.35"))
    for polygon in world.polygons:
        axes.add_patch(Polygon(np.asarray(polygon), closed=True, color="0.35"))
    return figure, axes


def save_world_figure(figure: Figure, axes: Axes, title: str, file: Path) -> Path:
    """Equal axes in the odometry frame with a grid and the title; the PNG written."""
    axes.set_aspect("equal", adjustable="datalim")
    axes.autoscale_view()
    axes.grid(True, linewidth=0.5)
    axes.set_axisbelow(True)
    axes.set_xlabel("x (m, odom)")
    axes.set_ylabel("y (m, odom)")
    axes.set_title(title, fontsize=10)
    file.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(file, dpi=110)
    return file
