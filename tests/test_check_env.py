"""Gymnasium's ``check_env`` with its defaults (the render check included) on every registered
``ILC*`` id, on a machine without a display.

The checker builds the env once per mode in ``env.metadata["render_modes"]`` and renders it;
an instance declares the modes that work where it runs (``"human"``, pybullet's GUI, only
with a display), so the check is honest headless and with a display alike.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ilc_gym  # noqa: F401  (registers the ids)
from ilc_gym.envs import bullet_sim

IDS = sorted(i for i in gym.registry if i.startswith("ILC"))


def test_every_ilc_id_is_checked():
    assert IDS == [
        "ILCArm6-v0",
        "ILCArm6Schedule-v0",
        "ILCLinear-v0",
        "ILCLinearSchedule-v0",
        "ILCScara-v0",
        "ILCScaraSchedule-v0",
    ]


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env_with_its_defaults_headless(env_id, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    env.close()
    messages = [f"{w.filename}: {w.message}" for w in caught]
    assert messages == [], messages


@pytest.mark.parametrize("env_id", ["ILCScara-v0", "ILCArm6-v0"])
def test_robots_declare_human_only_with_a_display_and_render_rgb_headless(env_id, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    env = gym.make(env_id, render_mode="rgb_array")
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array"]
    assert "human" in env.unwrapped.__class__.metadata["render_modes"]  # with a display
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (240, 320, 3)
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10  # a picture, not a blank
    env.close()
    with pytest.raises(RuntimeError, match=r'render_mode="human" needs a display'):
        gym.make(env_id, render_mode="human")
    monkeypatch.setattr(bullet_sim, "check_display", lambda: None)  # as if a display answered
    assert gym.make(env_id).unwrapped.metadata["render_modes"] == ["human", "rgb_array"]


@pytest.mark.parametrize("env_id", IDS)
def test_stable_baselines3_checker_warns_only_what_docs_envs_explains(env_id):
    """The schedule envs (the RL baseline's) pass SB3's checker silently; the trial envs give
    its three advice warnings, by design (docs/envs.md, "The checkers")."""
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_checker.check_env(env)
    env.close()
    found = sorted(str(w.message).split(" (")[0].split(" cf.")[0][:40] for w in caught)
    expected = (
        []
        if "Schedule" in env_id
        else [
            "We recommend you to use a symmetric and ",
            "Your action space has dtype float64, we ",
            "Your observation  has an unconventional ",
        ]
    )
    assert found == expected
