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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy import signal

from ilc_gym import plants
from ilc_gym.references import make_reference, sample_count

__all__ = [
    "SPLITS",
    "LinearTT3000Family",
    "Variation",
    "VariationFamily",
    "default_family",
    "held_out",
    "perturbed_tt3000",
]

SPLITS = ("train", "test")
HELD_OUT_STREAM = 0x5EED_0E7A
"""Spawn key of the random stream of held-out variations (never used by training draws)."""


@dataclass
class Variation:
    """One episode's draw: base-env keyword arguments and a JSON-able description."""

    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: dict[str, Any] = field(default_factory=dict)


class VariationFamily(Protocol):
    """Draws variations of a base env (see the module docstring)."""

    def sample(
        self, rng: np.random.Generator, split: str = "train", index: int | None = None
    ) -> Variation: ...

    def nominal(self) -> Variation: ...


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
        if not 0 < resonance_hz < 0.5 / dt:
            raise ValueError(f"resonance_hz must be in (0, {0.5 / dt:g}) Hz, got {resonance_hz}")
        w = 2.0 * np.pi * resonance_hz
        rn, rd, _ = signal.cont2discrete(
            ([w * w], [1.0, 2.0 * resonance_damping * w, w * w]), dt, method="zoh"
        )
        num = np.polymul(num, np.trim_zeros(np.ravel(rn), "f"))
        den = np.polymul(den, rd)
    return signal.dlti(num, den, dt=dt)


class LinearTT3000Family:
    """Variations of ``ILCLinear-v0`` around paper 000's eq. 12 (see the module docstring).

    Args:
        dc_gain_factor: range of k, drawn log-uniformly.
        pole_factor: range of b, drawn log-uniformly.
        resonance_probability: probability of a flexible mode in an episode.
        resonance_hz: range of its frequency f_r = ω_r/2π, log-uniform, Hz.
        resonance_damping: range of its damping ratio ζ, log-uniform.
        noise_ratio: range of ρ (noise std / max|r|), log-uniform.
        amplitude_deg: range of the training references' peak A, uniform, degrees.
        harmonics: largest K of the training references (K uniform in 1..harmonics).
        test_references: the held-out references, used in turn by the ``"test"`` split.
        duration: trial length T, s (p = T/0.01 samples).
    """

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
        test_references: tuple[str, ...] = ("cosine", "multi-frequency", "harmonic"),
        duration: float = 1.0,
    ) -> None:
        self.dc_gain_factor = _check_range(dc_gain_factor, "dc_gain_factor")
        self.pole_factor = _check_range(pole_factor, "pole_factor")
        if not 0.0 <= resonance_probability <= 1.0:
            raise ValueError(
                f"resonance_probability must be in [0, 1], got {resonance_probability!r}"
            )
        self.resonance_probability = float(resonance_probability)
        self.resonance_hz = _check_range(resonance_hz, "resonance_hz")
        if self.resonance_hz[1] >= 0.5 / plants.TT3000_DT:
            raise ValueError(
                f"resonance_hz must stay below the Nyquist frequency 50 Hz, got {resonance_hz!r}"
            )
        self.resonance_damping = _check_range(resonance_damping, "resonance_damping")
        self.noise_ratio = _check_range(noise_ratio, "noise_ratio")
        self.amplitude_deg = _check_range(amplitude_deg, "amplitude_deg")
        if (
            isinstance(harmonics, bool)
            or not isinstance(harmonics, (int, np.integer))
            or (harmonics < 1)
        ):
            raise ValueError(f"harmonics must be a positive integer, got {harmonics!r}")
        self.harmonics = int(harmonics)
        if not test_references:
            raise ValueError("test_references must name at least one reference")
        self.test_references = tuple(test_references)
        self.duration = float(duration)
        self.dt = plants.TT3000_DT
        self.p = sample_count(self.duration, self.dt)
        for name in self.test_references:  # fail early on an unknown name
            make_reference(name, duration=self.duration, dt=self.dt)

    def nominal_plant(self) -> signal.dlti:
        """The model a designer knows: eq. 12 (:func:`ilc_gym.plants.tt3000`)."""
        return plants.tt3000()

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
            },
        )

    @staticmethod
    def categories(description: dict[str, Any]) -> dict[str, str]:
        """Breakdown groups of a variation: ``plant`` = resonant / no resonance."""
        resonant = description.get("resonance_hz") is not None
        return {"plant": "resonant" if resonant else "no resonance"}

    def _random_reference(self, rng: np.random.Generator) -> tuple[np.ndarray, str]:
        t = np.arange(self.p) * self.dt / self.duration
        k = int(rng.integers(1, self.harmonics + 1))
        m = np.arange(1, k + 1)
        a = rng.normal(size=k) / m
        shape = (a[None, :] * (1.0 - np.cos(2.0 * np.pi * m[None, :] * t[:, None]))).sum(axis=1)
        amplitude = rng.uniform(*self.amplitude_deg)
        peak = np.max(np.abs(shape))
        reference = np.deg2rad(amplitude) * shape / peak
        return reference, f"raised-cosines(K={k}, peak={amplitude:.1f} deg)"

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
        rho = _log_uniform(rng, self.noise_ratio)
        if split == "train":
            reference, ref_name = self._random_reference(rng)
        else:
            if index is None:
                index = int(rng.integers(len(self.test_references)))
            ref_name = self.test_references[index % len(self.test_references)]
            reference = make_reference(ref_name, duration=self.duration, dt=self.dt)[:, 0]
        plant = perturbed_tt3000(k, b, f_r, zeta if zeta is not None else 0.1)
        noise = rho * float(np.max(np.abs(reference)))
        return Variation(
            {"plant": plant, "reference": reference, "noise_std": noise},
            {
                "dc_gain_factor": k,
                "pole_factor": b,
                "resonance_hz": f_r,
                "resonance_damping": zeta,
                "noise_ratio": rho,
                "reference": ref_name,
            },
        )


_DEFAULT_FAMILIES = {"ILCLinear-v0": LinearTT3000Family}


def default_family(base_env: str) -> VariationFamily | None:
    """The built-in family of ``base_env`` (None: the env id has none, no randomization)."""
    factory = _DEFAULT_FAMILIES.get(base_env)
    return factory() if factory is not None else None


def held_out(family: VariationFamily, count: int, seed: int = 0) -> list[Variation]:
    """``count`` test-split variations from a stream no training draw uses (seeded by
    ``seed`` and :data:`HELD_OUT_STREAM`), the test references taken in turn."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(HELD_OUT_STREAM,)))
    return [family.sample(rng, "test", index=i) for i in range(count)]
