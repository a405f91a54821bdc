"""Profile plots of a comparison: particles as dots, exact solution as a line.

Figures are drawn on matplotlib's Agg canvas directly rather than through
pyplot, so the plots work without a display and never change the backend of
a program (or notebook) that imports kilonova.
"""

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .comparison import Comparison
from .errors import KilonovaError

PANEL_COLUMNS = 2
PANEL_SIZE_INCHES = (5.0, 3.6)


def _title(comparison: Comparison) -> str:
    errors = ", ".join(
        f"{profile.label} {comparison.l1[profile.name]:.3g}"
        for profile in comparison.profiles
    )
    return (
        f"{comparison.problem_type}: t = {comparison.time:.4g}, "
        f"{comparison.n_compared} particles compared\nL1: {errors}"
    )


def _draw_region_bounds(axes, region) -> None:
    """Dashed lines where the error region ends, when it does inside the plot."""
    for bound in region:
        if np.isfinite(bound):
            axes.axvline(bound, color="grey", linestyle="--", linewidth=0.8)


def _draw_profile(axes, comparison: Comparison, profile) -> None:
    axes.plot(
        comparison.coordinate,
        profile.particle_values,
        linestyle="none",
        marker=".",
        markersize=2,
        color="tab:blue",
        label="kilonova",
    )
    axes.plot(
        comparison.curve_coordinate,
        profile.exact_on_curve,
        color="black",
        linewidth=1.0,
        label="exact",
    )
    _draw_region_bounds(axes, comparison.region)
    axes.set_xlabel(comparison.coordinate_label)
    axes.set_ylabel(profile.label)


def plot_comparison(comparison: Comparison, output) -> Path:
    """Write a PNG with one panel per compared quantity; returns its path."""
    output = Path(output)
    if not output.parent.is_dir():
        raise KilonovaError(f"cannot write {output}: no directory {output.parent}")

    rows = math.ceil(len(comparison.profiles) / PANEL_COLUMNS)
    figure = Figure(
        figsize=(PANEL_SIZE_INCHES[0] * PANEL_COLUMNS, PANEL_SIZE_INCHES[1] * rows),
        layout="constrained",
    )
    FigureCanvasAgg(figure)
    panels = figure.subplots(rows, PANEL_COLUMNS, squeeze=False).ravel()
    for axes, profile in zip(panels, comparison.profiles):
        _draw_profile(axes, comparison, profile)
    for unused in panels[len(comparison.profiles):]:
        unused.set_visible(False)
    panels[0].legend(loc="best", fontsize="small")
    figure.suptitle(_title(comparison))
    figure.savefig(output, format="png", dpi=120)
    return output
