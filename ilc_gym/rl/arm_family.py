"""Per-episode variations of ``ILCArm6-v0``, paper 002's 6-DOF arm: what the arm's schedule
must generalize over.

:class:`Arm6Family` draws, per episode: each joint's proportional gain Kp_i = Kp_i⁰·κ_i (κ_i
log-uniform, independently per joint; Kd and the command scale's DC design are kept, so every
loop's poles and damping move like a retuned or worn drive), a payload of m kg at the flange
(not gravity-compensated), measurement noise ρ·max|r| and, in a share of the episodes, a
trial-varying torque disturbance on every joint of RMS ρ_d·Kp_i⁰·max|r_i| (N·m; see
:class:`ilc_gym.rl.variations._TaskFamily`). Training references are one random sum of raised
cosines per joint (peak 3–12°, the paper's eq. 22 swings 9°); the test split's are
paper 002's ``"harmonic"`` (eq. 22, Sec. 5's task, on all six joints), paper 000's
``"cosine"`` and ``"multi-frequency"``, neither symmetric about T/2 but the cosine.

The nominal variation (what a designer knows) is Sec. 5's task: the nominal arm, eq. 22 on
every joint, no noise, so the catalogue designs paper 002's laws on it (Table 1's cutoffs and
Sec. 5's gains per joint).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from ilc_gym.papers import paper_002
from ilc_gym.rl.variations import (
    DISTURBANCE_CUTOFF_HZ,
    DISTURBANCE_PROBABILITY,
    DISTURBANCE_RATIO,
    NO_DISTURBANCE,
    TEST_REFERENCES,
    Variation,
    _check_range,
    _check_split,
    _log_uniform,
    _TaskFamily,
    disturbance_group,
)

__all__ = ["Arm6Family", "nominal_arm_gains"]

JOINTS = 6


@lru_cache(maxsize=1)
def nominal_arm_gains() -> tuple[float, ...]:
    """The arm's default Kp (6,), N·m/rad (the eq. 21 design at home, from the robot's own
    model: one nominal env is built once per process)."""
    import gymnasium as gym  # pybullet only when the arm is used

    env = gym.make("ILCArm6-v0", disable_env_checker=True)
    try:
        env.reset(seed=0)
        return tuple(float(k) for k in env.unwrapped.robot.kp)
    finally:
        env.close()


class Arm6Family(_TaskFamily):
    """Variations of ``ILCArm6-v0`` (all six joints learn; see the module docstring).

    Args:
        kp_factor: range of each κ_i, log-uniform.
        payload_kg: range of m, uniform, kg.
        noise_ratio, amplitude_deg, harmonics, test_references, duration, dt: the task
            (:class:`~ilc_gym.rl.variations._TaskFamily`), one training shape per joint.
        disturbance_probability, disturbance_ratio, disturbance_cutoff_hz: the trial-varying
            disturbance, a torque on every joint (s_i = its nominal Kp_i⁰).
    """

    channels = JOINTS
    batch_exact = True
    """No Coulomb friction is drawn: the batched arm world runs every draw bit for bit."""

    def __init__(
        self,
        *,
        kp_factor: tuple[float, float] = (0.7, 1.4),
        payload_kg: tuple[float, float] = (0.0, 2.0),
        noise_ratio: tuple[float, float] = (1e-4, 3e-3),
        amplitude_deg: tuple[float, float] = (3.0, 12.0),
        harmonics: int = 4,
        test_references: tuple[str, ...] = TEST_REFERENCES,
        duration: float = paper_002.EQ_22_DURATION,
        dt: float = paper_002.DT,
        disturbance_probability: float = DISTURBANCE_PROBABILITY,
        disturbance_ratio: tuple[float, float] = DISTURBANCE_RATIO,
        disturbance_cutoff_hz: tuple[float, float] = DISTURBANCE_CUTOFF_HZ,
    ) -> None:
        super().__init__(
            noise_ratio,
            amplitude_deg,
            harmonics,
            test_references,
            duration,
            dt,
            disturbance_probability,
            disturbance_ratio,
            disturbance_cutoff_hz,
        )
        self.kp_factor = _check_range(kp_factor, "kp_factor")
        self.payload_kg = _check_range(payload_kg, "payload_kg", positive=False)
        if self.payload_kg[0] < 0:
            raise ValueError(f"payload_kg must be a non-negative range, got {payload_kg!r}")

    @property
    def disturbance_scale(self) -> np.ndarray:
        """s_i = Kp_i⁰ (6,), N·m/rad."""
        return np.asarray(nominal_arm_gains())

    def _base(self, kp_factor: np.ndarray | None = None) -> dict[str, Any]:
        kwargs: dict[str, Any] = {"duration": self.duration, "dt": self.dt}
        if kp_factor is not None:
            kwargs["kp"] = (np.asarray(nominal_arm_gains()) * kp_factor).tolist()
        return kwargs

    def nominal(self) -> Variation:
        """Sec. 5's task: the nominal arm, eq. 22 on every joint, no noise."""
        return Variation(
            {**self._base(), "reference": "harmonic"},
            {
                "kp_factor": [1.0] * JOINTS,
                "payload_kg": 0.0,
                "noise_ratio": 0.0,
                "reference": "harmonic",
                **NO_DISTURBANCE,
            },
        )

    @staticmethod
    def categories(description: dict[str, Any]) -> dict[str, str]:
        """Breakdown groups: ``payload`` = light (< 1 kg) / heavy (≥ 1 kg), and
        ``disturbance`` (:func:`~ilc_gym.rl.variations.disturbance_group`)."""
        heavy = description.get("payload_kg", 0.0) >= 1.0
        return {
            "payload": "heavy (>= 1 kg)" if heavy else "light (< 1 kg)",
            **disturbance_group(description),
        }

    def sample(
        self, rng: np.random.Generator, split: str = "train", index: int | None = None
    ) -> Variation:
        """One variation for ``split`` drawn from ``rng`` (``index``: as
        :meth:`~ilc_gym.rl.variations.LinearTT3000Family.sample`)."""
        _check_split(split)
        kappa = np.array([_log_uniform(rng, self.kp_factor) for _ in range(JOINTS)])
        payload = float(rng.uniform(*self.payload_kg))
        kwargs, description = self._task(rng, split, index)
        return Variation(
            {**self._base(kappa), "payload_kg": payload, **kwargs},
            {"kp_factor": kappa.tolist(), "payload_kg": payload, **description},
        )
