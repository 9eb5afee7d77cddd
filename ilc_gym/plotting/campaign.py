"""Campaign figures: RMS error against trial."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ilc_gym.plotting._figure import new_figure
from ilc_gym.trial import History


def plot_rms(
    histories: Mapping[str, History | Sequence[History]],
    *,
    degrees: bool = True,
    title: str | None = None,
) -> Figure:
    """RMS error against trial, log scale, one line per label.

    Each value is one history or several (one per seed): the line is their median and the
    shaded band spans min to max. ``degrees`` converts radians to degrees for the label only.
    """
    fig = new_figure()
    ax = fig.add_subplot()
    scale = np.rad2deg(1.0) if degrees else 1.0
    for label, runs in histories.items():
        runs = [runs] if isinstance(runs, History) else list(runs)
        if not runs:
            continue
        length = min(h.trials for h in runs)
        rms = np.stack([h.rms[:length] for h in runs]) * scale
        trials = np.arange(length)
        (line,) = ax.semilogy(trials, np.median(rms, axis=0), lw=1.5, label=label)
        if len(runs) > 1:
            ax.fill_between(
                trials, rms.min(axis=0), rms.max(axis=0), color=line.get_color(), alpha=0.2, lw=0
            )
    ax.set_xlabel("trial")
    ax.set_ylabel("RMS error (deg)" if degrees else "RMS error")
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig
