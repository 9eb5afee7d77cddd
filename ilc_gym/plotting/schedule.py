"""Figures of the RL baseline: relative RMS of scheduled and fixed laws, and learned schedules."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ilc_gym.plotting._figure import new_figure

__all__ = ["plot_relative_rms", "plot_schedule"]


def plot_relative_rms(
    groups: Mapping[str, Mapping[str, np.ndarray]], *, title: str | None = None
) -> Figure:
    """rms_j / rms_0 against trial j, log scale: one panel per group (e.g. per held-out
    reference), one line per method (median over the group's campaigns) with an
    interquartile band.

    Args:
        groups: group name → method name → (campaigns, trials) array of rms_j/rms_0.
        title: figure title.
    """
    count = max(len(groups), 1)
    fig = new_figure(4.0 * count, 3.6)
    axes = fig.subplots(1, count, sharey=True, squeeze=False)[0]
    for ax, (group, methods) in zip(axes, groups.items(), strict=False):
        campaigns = 0
        for i, (method, ratios) in enumerate(methods.items()):
            ratios = np.atleast_2d(np.asarray(ratios, dtype=float))
            trials = np.arange(ratios.shape[1])
            low, mid, high = np.percentile(ratios, [25, 50, 75], axis=0)
            (line,) = ax.semilogy(trials, mid, lw=1.5, color=f"C{i}", label=method)
            if ratios.shape[0] > 1:
                ax.fill_between(trials, low, high, color=line.get_color(), alpha=0.15, lw=0)
            campaigns = max(campaigns, ratios.shape[0])
        ax.set_title(f"{group} ({campaigns} campaigns)", fontsize="medium")
        ax.set_xlabel("trial")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("RMS / RMS of trial 0")
    axes[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_schedule(
    gain: np.ndarray,
    cutoff_hz: np.ndarray,
    labels: Sequence[str],
    *,
    bandwidth_hz: float | None = None,
    title: str | None = None,
) -> Figure:
    """The learned gain and cutoff against trial, one line per campaign, coloured by label.

    Args:
        gain, cutoff_hz: (campaigns, trials − 1) the schedule of trials 1..; NaN where a
            campaign ended early.
        labels: (campaigns,) the group of each campaign (one colour per distinct label).
        bandwidth_hz: a reference cutoff to mark (e.g. the nominal learnable bandwidth).
        title: figure title.
    """
    gain = np.atleast_2d(np.asarray(gain, dtype=float))
    cutoff = np.atleast_2d(np.asarray(cutoff_hz, dtype=float))
    colours = {label: f"C{i}" for i, label in enumerate(dict.fromkeys(labels))}
    fig = new_figure(8.0, 3.6)
    ax_gain, ax_cut = fig.subplots(1, 2)
    trials = np.arange(1, gain.shape[1] + 1)
    shown: set[str] = set()
    for g, c, label in zip(gain, cutoff, labels, strict=True):
        kwargs = {"color": colours[label], "lw": 1.0, "alpha": 0.7}
        if label not in shown:
            kwargs["label"] = label
            shown.add(label)
        ax_gain.plot(trials, g, **kwargs)
        ax_cut.semilogy(trials, c, color=colours[label], lw=1.0, alpha=0.7)
    if bandwidth_hz is not None:
        ax_cut.axhline(bandwidth_hz, color="k", ls="--", lw=0.8, label=f"f_b {bandwidth_hz:.2f} Hz")
        ax_cut.legend(loc="best", fontsize="small")
    ax_gain.set_ylabel("learning gain γ")
    ax_cut.set_ylabel("cutoff (Hz)")
    for ax in (ax_gain, ax_cut):
        ax.set_xlabel("trial")
        ax.grid(True, which="both", alpha=0.3)
    ax_gain.legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
