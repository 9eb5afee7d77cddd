"""The figures people want to look at; every function returns a matplotlib ``Figure``."""

from ilc_gym.plotting.wavelet import (
    plot_band_components,
    plot_band_signals,
    plot_cutoffs,
    plot_distribution_index,
)

__all__ = [
    "plot_band_components",
    "plot_band_signals",
    "plot_cutoffs",
    "plot_distribution_index",
]
