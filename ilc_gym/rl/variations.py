"""Per-episode variations of a base env: the plant and the task a schedule must generalize over.

A *variation* is one draw of keyword arguments for the base env (``gym.make(base_id,
**base_kwargs, **variation.env_kwargs)``) plus a JSON-able description of what was drawn. A
*family* draws variations from a ``numpy.random.Generator`` (the schedule env's
``np_random``, once per episode) for a ``split``:

- ``"train"``: what training episodes see;
- ``"test"``: the held-out evaluation set — the plant parameters come from the same ranges but
  from a separate random stream (:func:`held_out`), and the references come from a family the
  training split never uses.

:class:`LinearTT3000Family` (for ``ILCLinear-v0``): paper 000's identified joint loop (eq. 12,
dt = 0.01 s) perturbed per episode,

    G(z) = k · g₀ z / ((z − p₁^b)(z − p₂^b)) · R(z),

with g₀ chosen so that the DC gain is k times eq. 12's (0.949), the poles p₁ = 0.9007,
p₂ = 0.7583 moved to p^b (b scales both pole frequencies: b > 1 faster), and, with probability
``resonance_probability``, an unmodelled flexible mode R(z): the zero-order-hold
discretization of ω_r²/(s² + 2ζω_r s + ω_r²) (unit DC gain, one extra sample of relative
degree). Measurement noise of standard deviation ρ·max|r|. Training references are random
sums of K ≤ ``harmonics`` raised cosines of the trial, r(t) = Σ_m a_m (1 − cos 2πmt/T),
scaled to a peak of A degrees (all symmetric about T/2, starting and ending at rest); test
references are paper 000's ``"cosine"`` (a member of the training family, K = 1) and
``"multi-frequency"`` and paper 002's ``"harmonic"`` (neither symmetric about T/2: outside the
training family).

:class:`ScaraFamily` (for ``ILCScara-v0``, the shoulder learning): the shoulder's PD gain
Kp scaled by κ, a payload at the tool and Coulomb friction on the shoulder, drawn per episode;
references and noise as above.

What a designer knows of a family is its nominal variation (:meth:`nominal`): the hand-designed
laws of :mod:`ilc_gym.rl.evaluation` take their set-up and nominal model from the
``task_spec()`` of its base env (eq. 12 itself; the nominal robot's shoulder loop identified
from its own trials).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy import signal

from ilc_gym import plants
from ilc_gym.papers import paper_000
from ilc_gym.references import make_reference, sample_count
from ilc_gym.validation import frequency, positive_int, probability

__all__ = [
    "SPLITS",
    "LinearTT3000Family",
    "ScaraFamily",
    "Variation",
    "VariationFamily",
    "held_out",
    "perturbed_tt3000",
]

SPLITS = ("train", "test")
TEST_REFERENCES = ("cosine", "multi-frequency", "harmonic")
"""The held-out references of the test split (paper 000's two, paper 002's eq. 22)."""
HELD_OUT_STREAM = 0x5EED_0E7A
"""Spawn key of the random stream of held-out variations (never used by training draws)."""


@dataclass
class Variation:
    """One episode's draw: base-env keyword arguments and a JSON-able description."""

    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: dict[str, Any] = field(default_factory=dict)


class VariationFamily(Protocol):
    """Draws variations of a base env (see the module docstring).

    A family may also say ``batch_exact = True``: every variation it draws runs bit for bit
    as a single env in the base env's native vector env, so
    :class:`ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv` equals a ``DummyVecEnv`` on it
    (a family without the attribute counts as not exact).
    """

    def sample(
        self, rng: np.random.Generator, split: str = "train", index: int | None = None
    ) -> Variation: ...

    def nominal(self) -> Variation: ...


DISTURBANCE_PROBABILITY = 0.75
"""Share of the built-in families' episodes with a trial-varying disturbance."""
DISTURBANCE_RATIO = (3e-3, 3e-2)
"""Range of the built-in families' disturbance level ρ_d (:class:`_TaskFamily`)."""
DISTURBANCE_CUTOFF_HZ = (1.0, 20.0)
"""Range of the built-in families' disturbance bandwidth f_d, Hz."""
NO_DISTURBANCE = {"disturbance_ratio": 0.0, "disturbance_cutoff_hz": None}
"""The description of a variation without a trial-varying disturbance."""


def disturbance_group(description: dict[str, Any]) -> dict[str, str]:
    """The ``disturbance`` breakdown group of a variation: none / weak (ρ_d < 1 %) /
    strong (ρ_d ≥ 1 %)."""
    ratio = float(description.get("disturbance_ratio") or 0.0)
    if ratio <= 0:
        return {"disturbance": "none"}
    return {"disturbance": "strong (>= 1 %)" if ratio >= 0.01 else "weak (< 1 %)"}


def _check_split(split: str) -> str:
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    return split


def _check_range(value: Any, name: str, *, positive: bool = True) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not (np.isfinite(low) and np.isfinite(high) and low <= high and (low > 0 or not positive)):
        rule = "0 < low <= high" if positive else "low <= high"
        raise ValueError(f"{name} must be finite with {rule}, got {value!r}")
    return low, high


def _log_uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    low, high = bounds
    return float(np.exp(rng.uniform(np.log(low), np.log(high))))


def perturbed_tt3000(
    dc_gain_factor: float = 1.0,
    pole_factor: float = 1.0,
    resonance_hz: float | None = None,
    resonance_damping: float = 0.1,
) -> signal.dlti:
    """Eq. 12 with DC gain × ``dc_gain_factor``, poles p → p^``pole_factor`` and an optional
    flexible mode at ``resonance_hz`` (damping ratio ``resonance_damping``), dt = 0.01 s.

    With the defaults it is eq. 12 (to rounding).
    """
    nominal = plants.tt3000()
    dt = plants.TT3000_DT
    den = np.real(np.poly(np.roots(nominal.den) ** pole_factor))
    dc = np.polyval(nominal.num, 1.0) / np.polyval(nominal.den, 1.0)
    num = np.array([dc_gain_factor * dc * np.polyval(den, 1.0), 0.0])  # g0 · z
    if resonance_hz is not None:
        frequency(resonance_hz, "resonance_hz", dt)
        w = 2.0 * np.pi * resonance_hz
        rn, rd, _ = signal.cont2discrete(
            ([w * w], [1.0, 2.0 * resonance_damping * w, w * w]), dt, method="zoh"
        )
        num = np.polymul(num, np.trim_zeros(np.ravel(rn), "f"))
        den = np.polymul(den, rd)
    return signal.dlti(num, den, dt=dt)


class _TaskFamily:
    """What every family draws the same way: the reference (random raised cosines for training,
    named references in turn for the test split), the measurement noise ρ·max|r| and the
    trial-varying disturbance.

    The disturbance (with probability ``disturbance_probability``, else none) is band-limited
    noise drawn anew every trial by the base env (:mod:`ilc_gym.envs.disturbances`, kind
    ``"noise"``: white noise through a 2nd-order Butterworth low-pass at f_d) of standard
    deviation ρ_d·s·max|r| per channel, where s is the family's ``disturbance_scale`` of the
    channel: 1 where it acts at a linear plant's output (the same units as the reference),
    the joint's nominal stiffness Kp (N·m/rad) where it acts as a torque at a robot's joint
    (so ρ_d is the share of the reference peak that the torque would move the joint
    statically). ILC cannot learn it away, and a fixed gain feeds it back into the next trial
    (the floor of :mod:`ilc_gym.rl.features`).

    Args:
        noise_ratio: range of ρ (noise std / max|r|), log-uniform.
        amplitude_deg: range of the training references' peak A, uniform, degrees.
        harmonics: largest K of the training references (K uniform in 1..harmonics).
        test_references: the held-out references of the ``"test"`` split.
        duration: trial length T, s.
        dt: sampling period, s.
        disturbance_probability: probability of a trial-varying disturbance in an episode.
        disturbance_ratio: range of ρ_d, log-uniform.
        disturbance_cutoff_hz: range of f_d, log-uniform, Hz (below the Nyquist frequency).
    """

    def __init__(
        self,
        noise_ratio: tuple[float, float],
        amplitude_deg: tuple[float, float],
        harmonics: int,
        test_references: tuple[str, ...],
        duration: float,
        dt: float,
        disturbance_probability: float = 0.0,
        disturbance_ratio: tuple[float, float] = (1e-3, 1e-2),
        disturbance_cutoff_hz: tuple[float, float] = (1.0, 10.0),
    ) -> None:
        self.disturbance_probability = probability(
            disturbance_probability, "disturbance_probability"
        )
        self.disturbance_ratio = _check_range(disturbance_ratio, "disturbance_ratio")
        self.disturbance_cutoff_hz = _check_range(disturbance_cutoff_hz, "disturbance_cutoff_hz")
        if self.disturbance_cutoff_hz[1] >= 0.5 / dt:
            raise ValueError(
                f"disturbance_cutoff_hz must stay below the Nyquist frequency {0.5 / dt:g} Hz, "
                f"got {disturbance_cutoff_hz!r}"
            )
        self.noise_ratio = _check_range(noise_ratio, "noise_ratio")
        self.amplitude_deg = _check_range(amplitude_deg, "amplitude_deg")
        self.harmonics = positive_int(harmonics, "harmonics")
        if not test_references:
            raise ValueError("test_references must name at least one reference")
        self.test_references = tuple(test_references)
        self.duration = float(duration)
        self.dt = float(dt)
        self.p = sample_count(self.duration, self.dt)
        for name in self.test_references:  # fail early on an unknown name
            make_reference(name, duration=self.duration, dt=self.dt)

    channels = 1
    """Channels of the reference: 1 ((p,), the one learning joint) or n ((p, n), one
    training shape drawn per channel; a named test reference on every channel)."""

    def _raised_cosines(self, rng: np.random.Generator) -> tuple[np.ndarray, str]:
        """One training reference (p,) and its name (class docstring)."""
        t = np.arange(self.p) * self.dt / self.duration
        k = int(rng.integers(1, self.harmonics + 1))
        m = np.arange(1, k + 1)
        a = rng.normal(size=k) / m
        shape = (a[None, :] * (1.0 - np.cos(2.0 * np.pi * m[None, :] * t[:, None]))).sum(1)
        amplitude = rng.uniform(*self.amplitude_deg)
        reference = np.deg2rad(amplitude) * shape / np.max(np.abs(shape))
        return reference, f"raised-cosines(K={k}, peak={amplitude:.1f} deg)"

    def _task(
        self, rng: np.random.Generator, split: str, index: int | None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """(env kwargs, description) of the reference and the noise."""
        if split == "train":
            columns = [self._raised_cosines(rng) for _ in range(self.channels)]
            reference = (
                columns[0][0] if self.channels == 1 else np.stack([c[0] for c in columns], 1)
            )
            name = " | ".join(c[1] for c in columns)
        else:
            if index is None:
                index = int(rng.integers(len(self.test_references)))
            name = self.test_references[index % len(self.test_references)]
            named = make_reference(name, duration=self.duration, dt=self.dt, n=self.channels)
            reference = named[:, 0] if self.channels == 1 else named
        rho = _log_uniform(rng, self.noise_ratio)
        noise = rho * float(np.max(np.abs(reference)))
        kwargs, description = self._disturbance(rng, reference)
        return (
            {"reference": reference, "noise_std": noise, **kwargs},
            {"noise_ratio": rho, "reference": name, **description},
        )

    disturbance_scale: np.ndarray | float = 1.0
    """s of the disturbance's RMS ρ_d·s·max|r| (class docstring), a number or one per channel."""
    disturbance_kwargs: dict[str, Any] = {}  # noqa: RUF012 - read only
    """Base-env keyword arguments every disturbed variation adds (``disturbance_at``)."""

    def _disturbance(
        self, rng: np.random.Generator, reference: np.ndarray
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """(env kwargs, description) of the episode's trial-varying disturbance; the three
        numbers are drawn whether or not the episode has one (the stream stays aligned)."""
        present = bool(rng.uniform() < self.disturbance_probability)
        ratio = _log_uniform(rng, self.disturbance_ratio)
        cutoff = _log_uniform(rng, self.disturbance_cutoff_hz)
        if not present:
            return {}, dict(NO_DISTURBANCE)
        peak = np.max(np.abs(np.reshape(reference, (len(reference), -1))), axis=0)
        rms = ratio * np.asarray(self.disturbance_scale, dtype=float) * peak
        spec = {
            "kind": "noise",
            "rms": rms.tolist() if rms.size > 1 else float(rms[0]),
            "cutoff_hz": cutoff,
            "order": 2,
        }
        return (
            {"disturbance": [spec], **self.disturbance_kwargs},
            {"disturbance_ratio": ratio, "disturbance_cutoff_hz": cutoff},
        )


class LinearTT3000Family(_TaskFamily):
    """Variations of ``ILCLinear-v0`` around paper 000's eq. 12 (see the module docstring).

    Args:
        dc_gain_factor: range of k, drawn log-uniformly.
        pole_factor: range of b, drawn log-uniformly.
        resonance_probability: probability of a flexible mode in an episode.
        resonance_hz: range of its frequency f_r = ω_r/2π, log-uniform, Hz.
        resonance_damping: range of its damping ratio ζ, log-uniform.
        noise_ratio, amplitude_deg, harmonics, test_references, duration: the task (reference
            and noise, see :class:`_TaskFamily`); dt is eq. 12's 0.01 s.
        disturbance_probability, disturbance_ratio, disturbance_cutoff_hz: the trial-varying
            disturbance (:class:`_TaskFamily`), at the plant's output (s = 1).
    """

    disturbance_kwargs: dict[str, Any] = {"disturbance_at": "output"}  # noqa: RUF012

    def __init__(
        self,
        *,
        dc_gain_factor: tuple[float, float] = (0.6, 1.6),
        pole_factor: tuple[float, float] = (0.8, 1.25),
        resonance_probability: float = 0.5,
        resonance_hz: tuple[float, float] = (5.0, 25.0),
        resonance_damping: tuple[float, float] = (0.05, 0.3),
        noise_ratio: tuple[float, float] = (1e-4, 3e-3),
        amplitude_deg: tuple[float, float] = (5.0, 20.0),
        harmonics: int = 4,
        test_references: tuple[str, ...] = TEST_REFERENCES,
        duration: float = 1.0,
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
            plants.TT3000_DT,
            disturbance_probability,
            disturbance_ratio,
            disturbance_cutoff_hz,
        )
        self.dc_gain_factor = _check_range(dc_gain_factor, "dc_gain_factor")
        self.pole_factor = _check_range(pole_factor, "pole_factor")
        self.resonance_probability = probability(resonance_probability, "resonance_probability")
        self.resonance_hz = _check_range(resonance_hz, "resonance_hz")
        if self.resonance_hz[1] >= 0.5 / self.dt:
            raise ValueError(
                f"resonance_hz must stay below the Nyquist frequency 50 Hz, got {resonance_hz!r}"
            )
        self.resonance_damping = _check_range(resonance_damping, "resonance_damping")

    batch_exact = True
    """Linear plants are filtered bit-identically in ``ILCLinear-v0``'s vector env."""

    def nominal(self) -> Variation:
        """Eq. 12 itself, the paper's cosine, no noise."""
        return Variation(
            {"plant": "tt3000", "reference": "cosine", "duration": self.duration},
            {
                "dc_gain_factor": 1.0,
                "pole_factor": 1.0,
                "resonance_hz": None,
                "resonance_damping": None,
                "noise_ratio": 0.0,
                "reference": "cosine",
                **NO_DISTURBANCE,
            },
        )

    @staticmethod
    def categories(description: dict[str, Any]) -> dict[str, str]:
        """Breakdown groups of a variation: ``plant`` = resonant / no resonance, and
        ``disturbance`` (:func:`disturbance_group`)."""
        resonant = description.get("resonance_hz") is not None
        return {
            "plant": "resonant" if resonant else "no resonance",
            **disturbance_group(description),
        }

    def sample(
        self, rng: np.random.Generator, split: str = "train", index: int | None = None
    ) -> Variation:
        """One variation for ``split`` drawn from ``rng``; for ``"test"``, ``index`` picks the
        reference (``test_references[index % len]``; None: drawn from ``rng``)."""
        _check_split(split)
        k = _log_uniform(rng, self.dc_gain_factor)
        b = _log_uniform(rng, self.pole_factor)
        resonant = bool(rng.uniform() < self.resonance_probability)
        f_r = _log_uniform(rng, self.resonance_hz) if resonant else None
        zeta = _log_uniform(rng, self.resonance_damping) if resonant else None
        kwargs, description = self._task(rng, split, index)
        plant = perturbed_tt3000(k, b, f_r, zeta if zeta is not None else 0.1)
        return Variation(
            {"plant": plant, "duration": self.duration, **kwargs},
            {
                "dc_gain_factor": k,
                "pole_factor": b,
                "resonance_hz": f_r,
                "resonance_damping": zeta,
                **description,
            },
        )


class ScaraFamily(_TaskFamily):
    """Variations of ``ILCScara-v0`` (the shoulder learns, the other joints hold home).

    Per episode: the shoulder's proportional gain Kp = 300·κ N·m/rad (Kd kept at 39: the loop's
    poles and damping move, like a retuned or worn drive), a payload of m kg at the tool (not
    gravity-compensated, so an unknown load on the arm's inertia) and a Coulomb friction of c
    N·m on the shoulder; the reference and noise as :class:`_TaskFamily` (on the shoulder).

    Args:
        kp_factor: range of κ, log-uniform.
        payload_kg: range of m, uniform, kg.
        shoulder_friction: range of c, uniform, N·m.
        noise_ratio, amplitude_deg, harmonics, test_references, duration, dt: the task.
        disturbance_probability, disturbance_ratio, disturbance_cutoff_hz: the trial-varying
            disturbance (:class:`_TaskFamily`), a torque on the shoulder (s = its nominal
            Kp, 300 N·m/rad).
    """

    def __init__(
        self,
        *,
        kp_factor: tuple[float, float] = (0.7, 1.4),
        payload_kg: tuple[float, float] = (0.0, 2.0),
        shoulder_friction: tuple[float, float] = (0.0, 2.0),
        noise_ratio: tuple[float, float] = (1e-4, 3e-3),
        amplitude_deg: tuple[float, float] = (5.0, 20.0),
        harmonics: int = 4,
        test_references: tuple[str, ...] = TEST_REFERENCES,
        duration: float = 1.0,
        dt: float = paper_000.DT,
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
        from ilc_gym.envs.scara.robot import DEFAULT_KP  # pybullet only when the robot is used

        self.disturbance_scale = float(DEFAULT_KP[0])
        self.kp_factor = _check_range(kp_factor, "kp_factor")
        self.payload_kg = _check_range(payload_kg, "payload_kg", positive=False)
        self.shoulder_friction = _check_range(
            shoulder_friction, "shoulder_friction", positive=False
        )
        if self.payload_kg[0] < 0 or self.shoulder_friction[0] < 0:
            raise ValueError("payload_kg and shoulder_friction must be non-negative ranges")

    @property
    def batch_exact(self) -> bool:
        """Whether the batched SCARA world runs every draw bit-identically: only without
        Coulomb friction (``shoulder_friction = (0, 0)``; see :mod:`ilc_gym.envs.scara.batched`)."""
        return self.shoulder_friction == (0.0, 0.0)

    def _base(self, kp_factor: float = 1.0) -> dict[str, Any]:
        from ilc_gym.envs.scara.robot import DEFAULT_KP  # pybullet only when the robot is used

        kp = list(DEFAULT_KP)
        kp[0] *= kp_factor
        return {"kp": kp, "duration": self.duration, "dt": self.dt}

    def nominal(self) -> Variation:
        """The nominal robot (κ = 1, no payload, no friction), the paper's cosine, no noise."""
        return Variation(
            {**self._base(), "reference": "cosine"},
            {
                "kp_factor": 1.0,
                "payload_kg": 0.0,
                "shoulder_friction": 0.0,
                "noise_ratio": 0.0,
                "reference": "cosine",
                **NO_DISTURBANCE,
            },
        )

    @staticmethod
    def categories(description: dict[str, Any]) -> dict[str, str]:
        """Breakdown groups: ``payload`` = light (< 1 kg) / heavy (≥ 1 kg), and
        ``disturbance`` (:func:`disturbance_group`)."""
        heavy = description.get("payload_kg", 0.0) >= 1.0
        return {
            "payload": "heavy (>= 1 kg)" if heavy else "light (< 1 kg)",
            **disturbance_group(description),
        }

    def sample(
        self, rng: np.random.Generator, split: str = "train", index: int | None = None
    ) -> Variation:
        """One variation for ``split`` drawn from ``rng`` (``index``: as
        :meth:`LinearTT3000Family.sample`)."""
        _check_split(split)
        kappa = _log_uniform(rng, self.kp_factor)
        payload = float(rng.uniform(*self.payload_kg))
        friction = float(rng.uniform(*self.shoulder_friction))
        kwargs, description = self._task(rng, split, index)
        return Variation(
            {
                **self._base(kappa),
                "payload_kg": payload,
                "coulomb_friction": [friction, 0.0, 0.0, 0.0],
                **kwargs,
            },
            {
                "kp_factor": kappa,
                "payload_kg": payload,
                "shoulder_friction": friction,
                **description,
            },
        )


def held_out(family: VariationFamily, count: int, seed: int = 0) -> list[Variation]:
    """``count`` test-split variations from a stream no training draw uses (seeded by
    ``seed`` and :data:`HELD_OUT_STREAM`), the test references taken in turn."""
    count = positive_int(count, "count")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(HELD_OUT_STREAM,)))
    return [family.sample(rng, "test", index=i) for i in range(count)]
