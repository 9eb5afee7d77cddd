"""Analysis figures: the contraction curve of paper 000 Fig. 6 and the Norrlöf condition."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ilc_gym import analysis
from ilc_gym.plotting._figure import new_figure


def plot_contraction(
    plant: Any,
    *,
    gain: float = 1.0,
    lead: int = 0,
    compensator: Any = None,
    dt: float | None = None,
    f_max: float | None = None,
    title: str | None = None,
) -> Figure:
    """|1 − γ z^l G Φ| against frequency with the unit line and the learnable bandwidth marked
    (paper 000 Fig. 6)."""
    fb = analysis.learnable_bandwidth(
        plant, gain=gain, lead=lead, compensator=compensator, dt=dt, f_max=f_max
    )
    dt_eff = analysis.sampling_period(plant, dt)
    upper = analysis.upper_frequency(plant, dt_eff, f_max)
    f = np.linspace(0.0, upper, 2001)
    c = analysis.contraction(plant, f, gain=gain, lead=lead, compensator=compensator, dt=dt_eff)
    fig = new_figure()
    ax = fig.add_subplot()
    ax.plot(f, c, lw=1.5, label=r"$|1-\gamma z^{l} G \Phi|$")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.axvline(fb, color="C3", lw=1.0, ls=":", label=f"learnable bandwidth {fb:.2f} Hz")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("contraction")
    ax.set_title(title or f"gain {gain:g}, lead {lead}")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def plot_norrlof(check: analysis.NorrlofCheck, *, title: str | None = None) -> Figure:
    """|1 − L G| and |Q⁻¹| against frequency, with the verdict in the title."""
    fig = new_figure()
    ax = fig.add_subplot()
    ax.semilogy(check.freqs_hz, check.lhs, lw=1.5, label=r"$|1 - L G|$")
    finite = np.isfinite(check.rhs)
    ax.semilogy(check.freqs_hz[finite], check.rhs[finite], lw=1.5, label=r"$|Q^{-1}|$")
    verdict = "holds" if check.holds else f"fails (worst at {check.worst_hz:.2f} Hz)"
    ax.set_title(title or f"Norrlöf condition {verdict}")
    ax.set_xlabel("frequency (Hz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig
