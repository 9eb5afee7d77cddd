"""A matplotlib Figure on the Agg canvas, without pyplot state (works headless)."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def new_figure(width: float = 6.4, height: float = 4.0, **kwargs) -> Figure:
    """A fresh ``Figure`` attached to an Agg canvas, so ``fig.savefig`` works anywhere."""
    fig = Figure(figsize=(width, height), **kwargs)
    FigureCanvasAgg(fig)
    return fig
