"""A trained schedule policy as an ILC agent: ``rl:<model>`` in ``ilc-gym compare``.

:class:`PolicyAgent` runs a policy from ``ilc-gym train`` on any env of the trial contract, not
only inside its schedule env: it keeps the campaign's history (the first and the previous
trial's RMS per joint, the previous action, the trial index), builds from it the schedule env's
observation of each trial's error (:func:`ilc_gym.rl.features.error_features`, exactly as
:meth:`ilc_gym.rl.ScheduleEnv.step` does), asks the policy for an action and applies the gain
and cutoff it maps to through the wrapped law's per-trial overrides,
``law.update(error, gain=γ_j, cutoff_hz=f_j)``. On the schedule env's own base env, with the
same plant, reference and noise, its commands are the schedule env's.

Importing :mod:`ilc_gym.rl` registers the ``rl:`` prefix with the agent catalogue
(:func:`ilc_gym.agents.catalogue.register_resolver`), so ``rl:linear-ppo`` (a shipped policy,
:mod:`ilc_gym.rl.shipped`) or ``rl:path/to/folder`` is an agent name wherever the catalogue
builds agents; the agents package itself never imports this one.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from ilc_gym.agents import ILCAgent, catalogue
from ilc_gym.agents.catalogue import AgentEntry
from ilc_gym.agents.task import Task
from ilc_gym.extras import require
from ilc_gym.rl.features import OBS_BOUND, error_features
from ilc_gym.rl.schedule_env import ScheduleEnv

__all__ = ["PREFIX", "PolicyAgent", "load_policy"]

PREFIX = "rl:"
"""The catalogue prefix of learned schedules: ``rl:<model .zip, training folder or shipped
policy>``."""

_LOADED: dict[str, tuple[ScheduleEnv, Any]] = {}


def load_policy(path: str | Path) -> tuple[ScheduleEnv, Any]:
    """(the schedule env the policy was trained on, rebuilt from its ``config.json``; the
    stable-baselines3 model) of a model ``.zip`` or training folder, loaded once per path.

    Raises ``ValueError`` when there is no model, no ``config.json``, the env is not a
    schedule env or the model's spaces do not fit it.
    """
    require("stable_baselines3", "a learned schedule (rl:<model>, PolicyAgent)")
    from ilc_gym.rl import training  # stable-baselines3, only when a policy is used

    try:
        model_path, folder = training.resolve_model(path)
    except FileNotFoundError as exc:
        raise ValueError(str(exc)) from None
    key = str(model_path.resolve())
    if key in _LOADED:
        return _LOADED[key]
    if folder is None:
        raise ValueError(f"{path}: no config.json next to the model (not a training folder?)")
    config = training.load_config(folder)
    env = gym.make(config["env_id"], **config["env_kwargs"]).unwrapped
    if not isinstance(env, ScheduleEnv):
        env.close()
        raise ValueError(f"{path}: trained on {config['env_id']}, which is not a schedule env")
    model = training.load_model(model_path, config["algo"])
    for name in ("observation_space", "action_space"):
        if getattr(model, name).shape != getattr(env, name).shape:
            env.close()
            raise ValueError(
                f"{path}: the model's {name} {getattr(model, name).shape} does not fit "
                f"{config['env_id']}'s {getattr(env, name).shape}"
            )
    _LOADED[key] = (env, model)
    return env, model


class PolicyAgent(ILCAgent):
    """A learned gain/cutoff schedule as an ILC law (module docstring).

    Args:
        path: the model: a ``.zip`` or a training folder of ``ilc-gym train`` (its
            ``config.json`` rebuilds the schedule env: law, action map, features).
        deterministic: use the policy's mean action (default) rather than a sample.

    The trial must fit the policy: the schedule env's dt, samples per trial and joint count
    (``reset`` raises ``ValueError`` otherwise). Campaigns longer than the policy's
    ``trials`` see the trial fraction held at 1 (the schedule of its last trials continues).
    A campaign cannot be resumed from ``state_dict``: the observation needs the history.
    """

    def __init__(self, path: str | Path, deterministic: bool = True) -> None:
        self.path = str(path)
        self.deterministic = bool(deterministic)
        self.schedule_env, self.model = load_policy(path)
        env = self.schedule_env
        self.law = copy.deepcopy(env.law)  # the training env's law, with its own state
        self.gains: list[np.ndarray] = []
        self.cutoffs_hz: list[np.ndarray] = []

    def check_fits(self, p: int, n: int, dt: float) -> None:
        """Raise ``ValueError`` unless a trial of ``p`` samples, ``n`` joints at ``dt`` s is
        the policy's."""
        env = self.schedule_env
        if not np.isclose(dt, env.dt) or p != env.p or n != env.n:
            raise ValueError(
                f"the policy {self.path} was trained on trials of {env.p} samples x {env.n} "
                f"joint(s) at dt = {env.dt:g} s ({env.base_env_id}); this trial has {p} x {n} "
                f"at dt = {dt:g} s"
            )

    def check_task(self, task: Task) -> None:
        """Raise ``ValueError`` unless ``task``'s trial fits (:meth:`check_fits`) and, for a
        residual policy, the catalogue designs the policy's law on ``task`` as on the training
        env (the zero action must be the same law: same set-up, same defaults)."""
        self.check_fits(task.p, task.n, task.dt)
        env = self.schedule_env
        if env.law_parameters is None:
            return
        here = catalogue.default_parameters(env.law_name, task, env.law_kwargs)
        if repr(catalogue.build_agent(env.law_name, here)) != repr(self.law):
            raise ValueError(
                f"the policy {self.path} scales {self.law!r} (the catalogue's {env.law_name} "
                f"on {env.base_env_id}); on this env the catalogue's {env.law_name} is "
                f"{catalogue.build_agent(env.law_name, here)!r}"
            )

    # -- the hooks ---------------------------------------------------------------------------
    def _prepare(self, p: int, n: int, dt: float) -> None:
        self.check_fits(p, n, dt)

    def _initial_state(self, reference: np.ndarray) -> np.ndarray:
        self._rms_first: np.ndarray | None = None
        self._rms_previous: np.ndarray | None = None
        self._previous_error: np.ndarray | None = None
        self._previous_action = np.zeros(self.schedule_env.action_space.shape)
        self.gains, self.cutoffs_hz = [], []
        return self.law.reset(reference, self._dt)

    def _learn(
        self, state: np.ndarray, error: np.ndarray, overrides: dict[str, np.ndarray]
    ) -> np.ndarray:
        """The schedule env's observation of this trial's error, the policy's action, and one
        update of the law with the gain and cutoff it maps to."""
        env = self.schedule_env
        p = error.shape[0]
        rms = np.sqrt(np.sum(error * error, axis=0) / p)  # as the base env's rms_per_joint
        if self._rms_first is None:
            self._rms_first = self._rms_previous = rms
        features = error_features(
            error,
            self._rms_first,
            self._rms_previous,
            env.level,
            env.wavelet,
            previous_error=self._previous_error,
        )
        fraction = [min(self.trials / (env.trials - 1), 1.0)]
        obs = np.concatenate([features, fraction, self._previous_action])
        obs = np.clip(obs, -OBS_BOUND, OBS_BOUND).astype(np.float32)
        action = self.model.predict(obs, deterministic=self.deterministic)[0]
        gain, cutoff = env.schedule(action)
        command = self.law.update(error, gain=gain, cutoff_hz=cutoff)
        self._previous_action = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        self._rms_previous = rms
        self._previous_error = np.array(error, dtype=float)
        self.gains.append(gain)
        self.cutoffs_hz.append(cutoff)
        return command

    def frequency_response(self, f_hz: np.ndarray, dt: float) -> np.ndarray:
        """The wrapped law's L at its own parameters (the residual map's zero action), not the
        per-trial schedule the policy chooses."""
        return self.law.frequency_response(f_hz, dt)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Not supported: the policy's observation needs the campaign's whole history."""
        raise NotImplementedError(
            "PolicyAgent cannot resume a campaign from a state: its observation needs the "
            "campaign's history (first and previous trial's RMS, previous action)"
        )

    def _parameters(self) -> dict[str, Any]:
        return {"path": self.path, "deterministic": self.deterministic}


def _resolve(name: str) -> AgentEntry:
    """The catalogue entry of ``rl:<path>``: a :class:`PolicyAgent` whose defaults on a task
    are its path, after checking that the policy fits the task (:meth:`check_task`)."""
    path = name[len(PREFIX) :]
    if not path:
        raise ValueError(f"agent {name!r}: give the model after {PREFIX!r}, e.g. rl:linear-ppo")
    agent = PolicyAgent(path)  # loads (once) and checks the model

    def defaults(task: Task) -> dict[str, Any]:
        agent.check_task(task)
        return {"path": path}

    defaults.__doc__ = f"The learned schedule {path} (it must fit the task)."
    return AgentEntry(
        name, PolicyAgent, f"learned gain/cutoff schedule {path} on {agent.law!r}", defaults
    )


catalogue.register_resolver(PREFIX, _resolve)
