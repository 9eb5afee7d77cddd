"""The figures people want to look at; every function returns a matplotlib ``Figure``.

Figures are built on the Agg canvas without pyplot state, so they work headless; save them
with ``fig.savefig(path)``.
"""

from ilc_gym.plotting.analysis import plot_contraction, plot_norrlof
from ilc_gym.plotting.campaign import plot_rms

__all__ = ["plot_contraction", "plot_norrlof", "plot_rms"]
