"""N schedule envs whose trials run as one batch: a stable-baselines3 ``VecEnv``.

:class:`BatchedScheduleVecEnv` holds N :class:`~ilc_gym.rl.schedule_env.ScheduleEnv` s (built
by the same env functions a ``DummyVecEnv`` takes) and runs their base envs' trials as the
N sub-envs of *one* native vector env of the base env id (``gymnasium.make_vec(base_env,
num_envs=N, vectorization_mode="vector_entry_point")``: one batched physics world for
``ILCScara-v0``, one filtered array for ``ILCLinear-v0``). One ``step_async`` /
``step_wait`` computes every schedule env's command from its action (the schedule env's own
phases: :meth:`~ilc_gym.rl.schedule_env.ScheduleEnv.trial_command` …
:meth:`~ilc_gym.rl.schedule_env.ScheduleEnv.trial_done`), resets every sub-env and runs one
trial of all of them in one batched call.

**Equal to a** ``DummyVecEnv`` **of the same envs.** Observations, rewards, dones and infos
(``TimeLimit.truncated``, ``terminal_observation``, the schedule env's own keys) are those of
``DummyVecEnv(env_fns)`` with the same seeds, bit for bit, whenever the base env's vector env
is bit-identical to single envs for every variation drawn (:attr:`bit_identical`; the SCARA's
batched world is not with Coulomb friction, which :class:`~ilc_gym.rl.variations.ScaraFamily`
draws by default: then the trials differ by ~1e−7 rad). Each schedule env's random streams
(its ``np_random`` for the variations and base seeds, each base env's for the noise) are its
own, as in the ``DummyVecEnv``.

**Episode ends.** As ``DummyVecEnv`` does, a finished schedule episode is reset at once (no
seed): its schedule env draws the next variation and base seed, its sub-env is rebuilt for
the new variation (:meth:`~ilc_gym.envs.trial_vector.TrialVectorEnv.rebuild`, unless the
variation is the one it was built for, as the schedule env keeps its base env), reset with
the base seed alone (``reset_mask``), and trial 0 of the new episode runs for the finished
sub-envs only (:meth:`~ilc_gym.envs.trial_vector.TrialVectorEnv.step_subset`, one more
batched call in that step; the other sub-envs draw nothing). The observation is then the new
episode's first, the finished one's last is ``info["terminal_observation"]``.

``get_attr``, ``set_attr``, ``env_method``, ``env_is_wrapped`` and ``seed`` act on the
schedule envs as ``DummyVecEnv``'s do (on the envs the functions returned, wrappers
included). The schedule envs' own ``reset`` and ``step`` are not used (their wrappers are
bypassed; the phases run on the unwrapped envs): calling them through ``env_method`` would
run a trial on a base env of their own, outside the batch.
"""

from __future__ import annotations

from collections.abc import Callable
from copy import deepcopy
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from ilc_gym.envs.trial_vector import TrialVectorEnv
from ilc_gym.rl.schedule_env import ScheduleEnv
from ilc_gym.rl.variations import Variation

__all__ = ["BatchedScheduleVecEnv", "NotBatchable", "batch_problem"]


class NotBatchable(ValueError):
    """The envs cannot share one native vector env (not schedule envs, a base env without a
    ``vector_entry_point``, or schedule envs of different base envs)."""


def batch_problem(env: gym.Env) -> str | None:
    """Why ``env`` cannot run in a :class:`BatchedScheduleVecEnv` (``None``: it can): it
    must be a schedule env whose base env id has a ``vector_entry_point``."""
    schedule = env.unwrapped
    if not isinstance(schedule, ScheduleEnv):
        return f"{type(schedule).__name__} is not a ScheduleEnv"
    if gym.spec(schedule.base_env_id).vector_entry_point is None:
        return f"its base env {schedule.base_env_id} has no vector_entry_point"
    return None


def _same_kwargs(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two keyword dicts hold equal values (arrays compared elementwise)."""
    return a.keys() == b.keys() and all(
        np.array_equal(a[key], b[key])
        if isinstance(a[key], np.ndarray) or isinstance(b[key], np.ndarray)
        else a[key] == b[key]
        for key in a
    )


def _sub_info(infos: dict[str, Any], k: int) -> dict[str, Any]:
    """Sub-env ``k``'s entries of a Gymnasium vector ``info`` (its single env's info)."""
    return {
        key: value[k]
        for key, value in infos.items()
        if not key.startswith("_") and infos[f"_{key}"][k]
    }


class BatchedScheduleVecEnv(DummyVecEnv):
    """N schedule envs on one native vector env of their base env (module docstring).

    Args:
        env_fns: N functions returning schedule envs (``gymnasium.make`` of a schedule env
            id, wrapped or not, as for ``DummyVecEnv``), all on one base env id with the same
            ``base_kwargs`` (their variations differ per episode).

    Raises :class:`NotBatchable` when the envs cannot share a vector env.

    Attributes: ``schedules`` (the N unwrapped schedule envs), ``vector_env`` (the
    :class:`~ilc_gym.envs.trial_vector.TrialVectorEnv`; its sub-env k runs schedule env k's
    trials), :attr:`bit_identical`.
    """

    def __init__(self, env_fns: list[Callable[[], gym.Env]]) -> None:
        super().__init__(env_fns)
        self.schedules: list[ScheduleEnv] = [env.unwrapped for env in self.envs]
        first = self.schedules[0]
        for k, env in enumerate(self.schedules):
            problem = batch_problem(env)
            if problem is None and (
                env.base_env_id != first.base_env_id
                or not _same_kwargs(env.base_kwargs, first.base_kwargs)
            ):
                problem = (
                    f"it runs {env.base_env_id} with other base_kwargs than env 0 (one vector "
                    "env needs one base env configuration)"
                )
            if problem is not None:
                super().close()
                raise NotBatchable(f"env {k}: {problem}")
        # sub-env k starts as schedule env k's base env was: built for its probe variation
        self._built_for: list[Variation] = [env.release_base() for env in self.schedules]
        try:
            vector = gym.make_vec(
                first.base_env_id,
                num_envs=self.num_envs,
                vectorization_mode="vector_entry_point",
                per_env_kwargs=[dict(v.env_kwargs) for v in self._built_for],
                **first.base_kwargs,
            ).unwrapped
        except Exception:
            super().close()
            raise
        if not isinstance(vector, TrialVectorEnv):
            vector.close()
            super().close()
            raise NotBatchable(f"the vector env of {first.base_env_id} is not a TrialVectorEnv")
        self.vector_env: TrialVectorEnv = vector

    @property
    def bit_identical(self) -> bool:
        """Whether the trials equal those of the schedule envs' own base envs bit for bit:
        the vector env is bit-identical for its current sub-envs and every schedule env's
        variation family guarantees it for every draw (its ``batch_exact``; no family: the
        base env never changes)."""
        return self.vector_env.bit_identical and all(
            env.family is None or bool(getattr(env.family, "batch_exact", False))
            for env in self.schedules
        )

    # -- the VecEnv contract ----------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        """Begin an episode of every schedule env (with the seeds of :meth:`seed` and the
        options of ``set_options``, used once) and run every first trial in one batch."""
        starts = [
            env.begin_episode(seed=self._seeds[k], options=self._options[k] or None)
            for k, env in enumerate(self.schedules)
        ]
        self._first_trials(np.ones(self.num_envs, dtype=bool), starts)
        self._reset_seeds()
        self._reset_options()
        return self._obs_from_buf()

    def step_wait(self) -> VecEnvStepReturn:
        """One trial of every schedule env in one batched call (module docstring); finished
        episodes are reset as ``DummyVecEnv`` resets them."""
        for env, action in zip(self.schedules, self.actions, strict=True):
            env.schedule(action)  # a bad action fails here, before any law moves on
        commands = np.empty(self.vector_env.action_space.shape)
        for k, env in enumerate(self.schedules):
            commands[k] = env.trial_command(self.actions[k])
        self.vector_env.reset()  # every trial starts from the base env's reset
        errors, _, _, _, infos = self.vector_env.step(commands)
        starts: list[tuple[Variation, int] | None] = [None] * self.num_envs
        for k, env in enumerate(self.schedules):
            obs, self.buf_rews[k], terminated, truncated, self.buf_infos[k] = env.trial_done(
                errors[k], _sub_info(infos, k)
            )
            self.buf_dones[k] = terminated or truncated
            self.buf_infos[k]["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[k]:
                self.buf_infos[k]["terminal_observation"] = obs
                starts[k] = env.begin_episode()
            else:
                self._save_obs(k, obs)
        if self.buf_dones.any():
            self._first_trials(self.buf_dones.copy(), starts)
        return (
            self._obs_from_buf(),
            np.copy(self.buf_rews),
            np.copy(self.buf_dones),
            deepcopy(self.buf_infos),
        )

    def close(self) -> None:
        super().close()
        self.vector_env.close()

    # -- helpers ----------------------------------------------------------------------------
    def _first_trials(self, mask: np.ndarray, starts: list[tuple[Variation, int] | None]) -> None:
        """Trial 0 of the new episodes of the schedule envs in ``mask`` (N,): rebuild their
        sub-envs for the drawn variations, reset them with the base seeds and run the trial
        in one batched call; saves their observations and reset infos."""
        seeds: list[int | None] = [None] * self.num_envs
        for k in np.flatnonzero(mask):
            variation, seeds[k] = starts[k]
            if variation is not self._built_for[k]:
                self.vector_env.rebuild(k, variation.env_kwargs)
                self._built_for[k] = variation
        _, infos = self.vector_env.reset(seed=seeds, options={"reset_mask": mask})
        commands = np.zeros(self.vector_env.action_space.shape)
        for k in np.flatnonzero(mask):
            commands[k] = self.schedules[k].first_command(_sub_info(infos, k))
        errors, _, _, _, infos = self.vector_env.step_subset(commands, mask)
        for k in np.flatnonzero(mask):
            obs, self.reset_infos[k] = self.schedules[k].first_trial_done(
                errors[k], _sub_info(infos, k)
            )
            self._save_obs(k, obs)
