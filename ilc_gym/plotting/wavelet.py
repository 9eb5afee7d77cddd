"""Figures of paper 000's wavelet-packet error analysis and of the tuned cutoff.

- :func:`plot_band_signals`: the 2^M band signals ẽ^i(k) of an error (Fig. 2: time step,
  frequency region, magnitude).
- :func:`plot_distribution_index`: the distribution index m(k) over the trial (Fig. 3).
- :func:`plot_band_components`: the components ẽ^i(k) over the regions at a few samples (Fig. 4).
- :func:`plot_cutoffs`: the per-sample cutoff f_j(k) of a trial (``last_cutoffs_hz`` of
  :class:`~ilc_gym.agents.WaveletTuningILC`).

Errors are one joint's, shape (p,), in rad (plotted in degrees unless ``degrees=False``).
Time steps are the 0-based samples k; regions are numbered 1..2^M as in the paper. Every
function returns a new :class:`matplotlib.figure.Figure` (no pyplot state).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from ilc_gym.dsp import distribution_index, packet_band_edges, packet_bands
from ilc_gym.plotting._figure import new_figure

__all__ = ["plot_band_components", "plot_band_signals", "plot_cutoffs", "plot_distribution_index"]


def _one_joint(error: np.ndarray) -> np.ndarray:
    error = np.asarray(error, dtype=float)
    if error.ndim == 2 and error.shape[1] == 1:
        error = error[:, 0]
    if error.ndim != 1:
        raise ValueError(
            f"error must be one joint's signal, shape (p,) or (p, 1), got {error.shape}"
        )
    return error


def _unit(degrees: bool) -> tuple[float, str]:
    return (180.0 / np.pi, "deg") if degrees else (1.0, "rad")


def plot_band_signals(
    error: np.ndarray,
    dt: float,
    level: int = 3,
    wavelet: str = "db4",
    mode: str = "symmetric",
    degrees: bool = True,
) -> Figure:
    """The band signals ẽ^i(k), i = 1..2^M, on 3-D axes: time step, region, magnitude (Fig. 2).

    Args:
        error: one joint's (preprocessed) error, shape (p,), rad.
        dt: sampling period, s (for the regions' nominal frequency ranges in the legend).
        level, wavelet, mode: the packet decomposition (see :func:`ilc_gym.dsp.packet_bands`).
        degrees: plot rad as degrees.
    """
    error = _one_joint(error)
    scale, unit = _unit(degrees)
    bands = packet_bands(error, level, wavelet, mode) * scale
    edges = packet_band_edges(level, dt)
    k = np.arange(error.size)
    fig = new_figure(8, 5, layout="constrained")
    ax = fig.add_subplot(projection="3d")
    for i, band in enumerate(bands):
        ax.plot(
            k,
            np.full(k.size, i + 1),
            band,
            lw=0.9,
            label=f"{i + 1}: {edges[i]:.3g}–{edges[i + 1]:.3g} Hz",
        )
    ax.set_xlabel("time step k")
    ax.set_ylabel("frequency region")
    ax.set_zlabel(f"magnitude ({unit})")
    ax.set_yticks(np.arange(1, bands.shape[0] + 1))
    ax.set_title(f"wavelet packet bands ({wavelet}, level {level})")
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def plot_distribution_index(
    error: np.ndarray,
    dt: float,
    level: int = 3,
    wavelet: str = "db4",
    mode: str = "symmetric",
    measure: str = "abs",
    degrees: bool = True,
) -> Figure:
    """The error (top) and its distribution index m(k) ∈ 1..2^M over the trial (Fig. 3)."""
    error = _one_joint(error)
    scale, unit = _unit(degrees)
    index = distribution_index(packet_bands(error, level, wavelet, mode), measure)
    k = np.arange(error.size)
    fig = new_figure(8, 5, layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(k, error * scale, lw=1.0)
    top.set_ylabel(f"error ({unit})")
    top.set_title(f"distribution index ({wavelet}, level {level}, dt = {dt:g} s)")
    bottom.step(k, index, where="mid", lw=1.0)
    bottom.set_ylim(0.5, 2**level + 0.5)
    bottom.set_yticks(np.arange(1, 2**level + 1))
    bottom.set_ylabel("region m(k)")
    bottom.set_xlabel("time step k")
    return fig


def plot_band_components(
    error: np.ndarray,
    samples: Sequence[int],
    dt: float,
    level: int = 3,
    wavelet: str = "db4",
    mode: str = "symmetric",
    degrees: bool = True,
) -> Figure:
    """The components ẽ^i(k) over the regions i at each sample k of ``samples`` (Fig. 4);
    the region of the largest |ẽ^i(k)| (the distribution index) is highlighted."""
    error = _one_joint(error)
    samples = [int(s) for s in samples]
    if not samples or min(samples) < 0 or max(samples) >= error.size:
        raise ValueError(f"samples must be sample indices in 0..{error.size - 1}, got {samples}")
    scale, unit = _unit(degrees)
    bands = packet_bands(error, level, wavelet, mode) * scale
    edges = packet_band_edges(level, dt)
    regions = np.arange(1, bands.shape[0] + 1)
    fig = new_figure(3.2 * len(samples), 3.4, layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(samples), sharey=True))
    for ax, k in zip(axes, samples, strict=True):
        values = bands[:, k]
        colours = ["C1" if i == np.argmax(np.abs(values)) else "C0" for i in range(values.size)]
        ax.bar(regions, values, color=colours)
        ax.set_xticks(regions)
        ax.set_xlabel(f"region (each {edges[1]:.3g} Hz)")
        ax.set_title(f"time step {k}")
    axes[0].set_ylabel(f"component ({unit})")
    return fig


def plot_cutoffs(
    cutoffs_hz: np.ndarray,
    dt: float,
    bandwidth_hz: float | None = None,
    error: np.ndarray | None = None,
    degrees: bool = True,
) -> Figure:
    """The per-sample cutoff f_j(k) of one trial, Hz, against time (s).

    Args:
        cutoffs_hz: (p,) or (p, n) cutoffs (e.g. ``WaveletTuningILC.last_cutoffs_hz``).
        dt: sampling period, s.
        bandwidth_hz: draw the estimated learnable bandwidth f_b as a dashed line.
        error: (p,) or (p, n) error of the same trial, drawn on a second panel.
        degrees: plot the error's rad as degrees.
    """
    cutoffs = np.asarray(cutoffs_hz, dtype=float)
    if cutoffs.ndim == 1:
        cutoffs = cutoffs[:, None]
    if cutoffs.ndim != 2:
        raise ValueError(f"cutoffs_hz must have shape (p,) or (p, n), got {np.shape(cutoffs_hz)}")
    t = np.arange(cutoffs.shape[0]) * dt
    fig = new_figure(8, 5 if error is not None else 3.2, layout="constrained")
    axes = np.atleast_1d(fig.subplots(2 if error is not None else 1, 1, sharex=True))
    ax = axes[0]
    for i in range(cutoffs.shape[1]):
        ax.step(
            t,
            cutoffs[:, i],
            where="mid",
            lw=1.0,
            label=f"joint {i}" if cutoffs.shape[1] > 1 else None,
        )
    if bandwidth_hz is not None:
        ax.axhline(bandwidth_hz, color="k", ls="--", lw=0.8, label=f"f_b = {bandwidth_hz:g} Hz")
    ax.set_ylabel("cutoff f(k) (Hz)")
    ax.set_ylim(0, None)
    ax.set_title("per-sample cutoff of the tuning filter")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small")
    if error is not None:
        scale, unit = _unit(degrees)
        err = np.asarray(error, dtype=float)
        axes[1].plot(t, (err if err.ndim == 2 else err[:, None]) * scale, lw=1.0)
        axes[1].set_ylabel(f"error ({unit})")
    axes[-1].set_xlabel("time (s)")
    return fig
