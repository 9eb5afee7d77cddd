import numpy as np
import pytest
from matplotlib.figure import Figure

from ilc_gym import analysis, plants, run_campaign
from ilc_gym.agents import PhaseLeadILC
from ilc_gym.envs import ILCLinearEnv
from ilc_gym.plotting import plot_contraction, plot_norrlof, plot_rms


def test_plot_rms_draws_the_median_and_a_seed_band(tmp_path):
    runs = [
        run_campaign(ILCLinearEnv(noise_std=1e-4), PhaseLeadILC(cutoff_hz=12.0), 5, seed=s)
        for s in range(3)
    ]
    fig = plot_rms({"phase-lead": runs, "single": runs[0]})
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["phase-lead", "single"]
    median = np.median(np.stack([h.rms for h in runs]), axis=0) * np.rad2deg(1.0)
    np.testing.assert_allclose(lines[0].get_ydata(), median)
    assert len(ax.collections) == 1  # one band: only the multi-seed entry has one
    fig.savefig(tmp_path / "rms.png")
    assert (tmp_path / "rms.png").stat().st_size > 0


def test_plot_contraction_marks_the_learnable_bandwidth():
    fig = plot_contraction(plants.tt3000(), gain=1.0, lead=5)
    marker = fig.axes[0].get_lines()[-1]
    fb = analysis.learnable_bandwidth(plants.tt3000(), gain=1.0, lead=5)
    assert marker.get_xdata()[0] == pytest.approx(fb)
    assert "13.65 Hz" in marker.get_label()


def test_plot_norrlof_states_the_verdict():
    lead5 = lambda f: np.exp(2j * np.pi * f * 0.05)  # noqa: E731
    check = analysis.norrlof_condition(plants.tt3000(), lead5)
    assert "fails" in plot_norrlof(check).axes[0].get_title()
    cutoff = lambda f: (np.asarray(f) <= 10.0).astype(float)  # noqa: E731
    assert (
        "holds"
        in plot_norrlof(analysis.norrlof_condition(plants.tt3000(), lead5, cutoff))
        .axes[0]
        .get_title()
    )
