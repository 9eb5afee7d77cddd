"""The native vector env of ``ILCScara-v0``: N sub-envs whose robots share one physics world.

``gymnasium.make_vec("ILCScara-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` returns a :class:`BatchedScaraVectorEnv`. Its sub-env k is an
:class:`ScaraCopyEnv`, an :class:`~ilc_gym.envs.scara.ILCScaraEnv` whose robot is copy k of
one :class:`~ilc_gym.envs.batched.BatchedScaraWorld`: every validation, random draw (noise,
randomization, initial-state noise, from the sub-env's own ``np_random``) and ``info`` entry
is the single env's code, and the physics of the copies steps bit-identically to a single
robot, so sub-env k reset with seed s gives bit for bit the trials of
``gymnasium.make("ILCScara-v0", **kwargs)`` reset with seed s — except with non-zero
``coulomb_friction``, where pybullet's shared constraint solver makes the copies differ from
single robots by ~1e−7 rad (:mod:`ilc_gym.envs.batched`, :func:`~ilc_gym.envs.batched.exact_batch`).
One vector ``step`` runs one
trial of every sub-env in one batched PD loop (one ``getJointStates`` and one
``setJointMotorControlArray`` call per physics step for all N robots).

Autoreset is disabled and ``info`` is Gymnasium's vector form: see
:mod:`ilc_gym.envs.trial_vector`, the plant-independent part.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from ilc_gym.envs.batched import DEFAULT_SPACING, BatchedScaraWorld, ScaraCopy, exact_batch
from ilc_gym.envs.bullet_sim import BulletSim
from ilc_gym.envs.scara import ILCScaraEnv
from ilc_gym.envs.trial_vector import TrialVectorEnv

__all__ = ["BatchedScaraVectorEnv", "ScaraCopyEnv", "make_scara_vector"]


class ScaraCopyEnv(ILCScaraEnv):
    """``ILCScara-v0`` on copy ``index`` of ``world`` (its options are
    :class:`~ilc_gym.envs.scara.ILCScaraEnv`'s; ``physics_hz`` must be the world's and
    ``render_mode`` ``None``). ``step`` needs the world's batched trial of this copy to have
    run with the same command (:class:`BatchedScaraVectorEnv` runs it); ``close`` leaves the
    shared world open."""

    ROBOT = ScaraCopy

    def __init__(
        self,
        world: BatchedScaraWorld,
        index: int,
        reference: str | np.ndarray | None = None,
        **options: Any,
    ) -> None:
        if options.get("render_mode") is not None:
            raise ValueError("the sub-envs of a batched world do not render (render_mode=None)")
        if options.get("robot_kwargs"):
            raise ValueError("robot_kwargs are not supported by a batched world")
        self._world = world
        options["robot_kwargs"] = {"world": world, "index": index}
        super().__init__(reference, **options)

    def _make_sim(self, physics_hz: float, gui: bool) -> BulletSim:
        sim = self._world.sim
        if float(physics_hz) != sim.physics_hz:
            raise ValueError(
                f"physics_hz = {physics_hz!r} differs from the batched world's "
                f"{sim.physics_hz:g} Hz"
            )
        return sim

    def close(self) -> None:
        gym.Env.close(self)


class BatchedScaraVectorEnv(TrialVectorEnv):
    """N ``ILCScara-v0`` sub-envs on one batched physics world (module docstring).

    Args:
        num_envs: N ≥ 1.
        per_env_kwargs: optional list of N dicts: sub-env k's options that differ from
            ``kwargs`` (e.g. ``payload_kg``, ``coulomb_friction``, ``kp``, ``noise_std``);
            every sub-env must end with the same observation and action spaces, ``dt`` and
            ``physics_hz``.
        spacing: distance between the robots of the world along y, m.
        **kwargs: the options of ``ILCScara-v0`` shared by every sub-env (see
            :class:`~ilc_gym.envs.scara.ILCScaraEnv`); ``render_mode`` must be ``None``.

    Spaces, ``envs``, ``reset`` and ``step``: :class:`~ilc_gym.envs.trial_vector.TrialVectorEnv`.
    ``world`` is the :class:`~ilc_gym.envs.batched.BatchedScaraWorld`; ``bit_identical``
    is false when a sub-env has Coulomb friction (:func:`~ilc_gym.envs.batched.exact_batch`).
    """

    def __init__(
        self,
        num_envs: int = 1,
        *,
        per_env_kwargs: Sequence[dict[str, Any]] | None = None,
        spacing: float = DEFAULT_SPACING,
        **kwargs: Any,
    ) -> None:
        physics_hz = kwargs.get("physics_hz", 1000.0)
        ILCScaraEnv._physics_substeps(physics_hz, 0.01)  # only its physics_hz check matters
        copies = num_envs if isinstance(num_envs, (int, np.integer)) and num_envs > 0 else 1
        self.world = BatchedScaraWorld(int(copies), float(physics_hz), spacing=spacing)
        try:
            self._build(
                num_envs,
                lambda k, options: ScaraCopyEnv(self.world, k, **options),
                kwargs,
                per_env_kwargs,
                same=lambda env, first: env._substeps == first._substeps,
            )
        except Exception:
            self.world.close()
            raise

    def _before_reset(self) -> None:
        if self.world.needs_reload or any(env._needs_reload for env in self.envs):
            self.world.reload()
            for env in self.envs:  # the rebuilt world lost every copy's state
                env.robot.load()
                env._needs_reload = False
                env._ready = False

    def _exact(self, options: dict[str, Any]) -> bool:
        return exact_batch(options)

    def _run_batch(self, applied: list[np.ndarray | None]) -> None:
        client, body = self.world.sim.client, self.world.body
        targets, feedforward = [], []
        idle: dict[int, list[tuple[float, float]]] = {}
        for k, (env, command) in enumerate(zip(self.envs, applied, strict=True)):
            if command is None:  # no trial: the PD holds the copy, its state is put back after
                idle[k] = [s[:2] for s in client.getJointStates(body, env.robot.indices)]
                hold = np.array([q for q, _ in idle[k]])
                targets.append(np.tile(hold, (env.reference.shape[0], 1)))
                feedforward.append(np.zeros_like(targets[-1]))
                continue
            target, ff = env._trial_inputs(command)
            targets.append(target)
            feedforward.append(np.zeros_like(target) if ff is None else ff)
        self.world.track(
            np.stack(targets),
            np.stack(feedforward),
            self.envs[0]._substeps,
            robots=[env.robot for env in self.envs],
        )
        for k, state in idle.items():
            for j, (q, v) in zip(self.envs[k].robot.indices, state, strict=True):
                client.resetJointState(body, j, q, v)

    def close_extras(self, **kwargs: Any) -> None:
        super().close_extras(**kwargs)
        self.world.close()


def make_scara_vector(num_envs: int = 1, **kwargs: Any) -> BatchedScaraVectorEnv:
    """The ``vector_entry_point`` of ``ILCScara-v0`` (``gymnasium.make_vec``'s keywords go to
    :class:`BatchedScaraVectorEnv`)."""
    return BatchedScaraVectorEnv(num_envs, **kwargs)
