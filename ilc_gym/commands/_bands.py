"""Shared by ``bandwidth`` and ``identify``: the two bandwidths of a model, and a model
identified from an env."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ilc_gym import analysis, identify
from ilc_gym.agents import catalogue
from ilc_gym.comparison import make_env


def lead_operator(lead: int, dt: float):
    """The lead z^l as a compensator callable f_hz -> e^{j2πf·dt·l}."""
    return lambda f: np.exp(2j * np.pi * np.asarray(f, dtype=float) * dt * lead)


def report(
    model: Any, dt: float, *, gain: float, lead: int, agent: Any = None
) -> tuple[float, float]:
    """(learnable bandwidth, utmost learnable bandwidth), Hz, of gain·z^lead or of ``agent``."""
    if agent is not None:
        return (
            catalogue.band_edge(model, agent, dt),
            analysis.utmost_learnable_bandwidth(model, compensator=agent, dt=dt),
        )
    return (
        analysis.learnable_bandwidth(model, gain=gain, lead=lead, dt=dt),
        analysis.utmost_learnable_bandwidth(model, compensator=lead_operator(lead, dt), dt=dt),
    )


def identify_env(
    env_id: str, env_kwargs: Mapping[str, Any], *, joint: int, order: int, trials: int
) -> identify.ClosedLoopModel:
    """:func:`ilc_gym.identify.closed_loop_model` on a fresh env (``ValueError`` for an unknown
    env or bad arguments, see :func:`ilc_gym.comparison.make_env`)."""
    env = make_env(env_id, env_kwargs)
    try:
        return identify.closed_loop_model(env, joint=joint, order=order, trials=trials)
    finally:
        env.close()
