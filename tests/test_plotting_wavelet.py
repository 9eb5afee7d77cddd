"""Figures of the wavelet-packet analysis (paper 000 Figs. 2–4) and of the per-sample cutoff."""

import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy.signal import chirp

from ilc_gym.dsp import distribution_index, packet_bands
from ilc_gym.plotting import (
    plot_band_components,
    plot_band_signals,
    plot_cutoffs,
    plot_distribution_index,
)

DT = 0.01
ERROR = np.deg2rad(0.1) * chirp(np.arange(200) * DT, 1.0, 2.0, 40.0)


def test_band_signals_draw_every_band_in_degrees():
    fig = plot_band_signals(ERROR, DT, level=3)
    assert isinstance(fig, Figure)
    lines = fig.axes[0].get_lines()
    assert len(lines) == 8
    bands = packet_bands(ERROR, 3)
    for i, line in enumerate(lines):
        np.testing.assert_allclose(line.get_data_3d()[2], np.rad2deg(bands[i]))
        np.testing.assert_array_equal(line.get_data_3d()[1], i + 1)


def test_distribution_index_panel_shows_the_index():
    fig = plot_distribution_index(ERROR, DT, level=2, degrees=False)
    index_line = fig.axes[1].get_lines()[0]
    np.testing.assert_array_equal(
        index_line.get_ydata(), distribution_index(packet_bands(ERROR, 2))
    )
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), ERROR)


def test_band_components_bars_are_the_components_at_the_samples():
    fig = plot_band_components(ERROR, [0, 50, 150], DT, level=3)
    bands = np.rad2deg(packet_bands(ERROR, 3))
    assert len(fig.axes) == 3
    for ax, k in zip(fig.axes, [0, 50, 150], strict=True):
        heights = [patch.get_height() for patch in ax.patches]
        np.testing.assert_allclose(heights, bands[:, k])
    with pytest.raises(ValueError, match=r"samples must be sample indices in 0..199, got \[200\]"):
        plot_band_components(ERROR, [200], DT)


def test_cutoffs_figure_with_error_panel():
    cutoffs = np.repeat([[2.0, 4.0]], 200, axis=0)
    fig = plot_cutoffs(cutoffs, DT, bandwidth_hz=16.0, error=np.zeros((200, 2)))
    assert len(fig.axes) == 2
    steps = fig.axes[0].get_lines()
    np.testing.assert_array_equal(steps[1].get_ydata(), 4.0)
    assert steps[-1].get_ydata()[0] == 16.0  # the f_b line
    assert len(plot_cutoffs(cutoffs[:, 0], DT).axes) == 1
