"""What one step of the schedule env sets: its laws, its two action maps and their arguments.

:class:`~ilc_gym.rl.schedule_env.ScheduleEnv` drives a law of :data:`SCHEDULED_LAWS` through
its per-trial overrides; an action a ∈ [−1, 1] per parameter sets the trial's gain and cutoff
through one of the :data:`ACTION_MAPS`:

- :class:`ResidualMap` (``"residual"``): γ = γ₀·2^(a_g·k_g), f = min(f₀·2^(a_f·k_f), f_N),
  around the catalogue's defaults γ₀, f₀ (so a = 0 *is* the catalogue's law), with k_g the
  downward range for a_g < 0 and the upward one for a_g > 0;
- :class:`AbsoluteMap` (``"absolute"``): with s = (a + 1)/2, γ = γ_min + s·(γ_max − γ_min)
  and f = f_min·(f_max/f_min)^s.

:func:`residual_law` and :func:`absolute_law` check a map's arguments and build it with its
law; :func:`check_env_arguments` and :func:`check_law` check the env's other arguments.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from ilc_gym.agents import (
    ApproxDTypeILC,
    DTypeILC,
    ILCAgent,
    PhaseLeadILC,
    UnitGainDTypeILC,
    catalogue,
)
from ilc_gym.agents.task import Task
from ilc_gym.papers import paper_000, paper_002
from ilc_gym.rl.variations import SPLITS
from ilc_gym.validation import integer, positive_number

__all__ = [
    "ACTION_MAPS",
    "DEFAULT_CUTOFF_OCTAVES",
    "DEFAULT_GAIN_OCTAVES",
    "SCHEDULED_LAWS",
    "AbsoluteMap",
    "ResidualMap",
    "ScheduledLaw",
    "absolute_law",
    "check_env_arguments",
    "check_law",
    "residual_law",
]

ACTION_MAPS = ("residual", "absolute")
"""The ``action`` argument: scale the catalogue's law (default) or set absolute values."""
DEFAULT_GAIN_OCTAVES = (3.0, 1.0)
"""(down, up) octaves k_g of the residual map: the gain spans γ₀/8 … 2γ₀ (γ = γ₀·2^(a·k_g),
k_g = 3 for a < 0, 1 for a > 0). Down far, because under trial-varying disturbances a
gain that falls with the trials is what beats a fixed one (to γ₀/8 by the end of a campaign,
cf. γ₀/(1 + k/k₀)); up little, because twice the papers' gains is already near their
stability edge."""
DEFAULT_CUTOFF_OCTAVES = 2.0
"""k_f of the residual map: the cutoff spans f₀/4 … 4f₀, capped at the Nyquist frequency
(f = min(f₀·2^(a·k_f), f_N)); at paper 000's f₀ = 15 Hz: 3.75 … 50 Hz."""


class ScheduledLaw(NamedTuple):
    """A law the schedule env can drive: the agent class (its ``update`` takes ``gain`` and
    ``cutoff_hz`` overrides), its paper's gain, and the default action range of the gain."""

    agent: type[ILCAgent]
    nominal_gain: float
    gain_range: tuple[float, float]

    def build(self, dt: float, **kwargs: Any) -> ILCAgent:
        """The agent with its paper's gain, the cutoff at the Nyquist frequency of ``dt`` (both
        overridden at every update) and ``kwargs``. The Oustaloup laws' band defaults to
        paper 002's (1.5 Hz, 500 Hz) with its upper edge capped at the Nyquist frequency."""
        nyquist = 0.5 / dt
        if "band_hz" in inspect.signature(self.agent).parameters and "band_hz" not in kwargs:
            low, high = paper_002.OUSTALOUP_BAND_HZ
            kwargs["band_hz"] = (low, min(high, nyquist))
        return self.agent(gain=self.nominal_gain, cutoff_hz=nyquist, **kwargs)


SCHEDULED_LAWS = {
    "phase-lead": ScheduledLaw(PhaseLeadILC, paper_000.GAIN, (0.0, 2.0)),
    "d-type": ScheduledLaw(DTypeILC, paper_002.D_TYPE_GAIN, (0.0, 0.1)),
    "approx-d-type": ScheduledLaw(ApproxDTypeILC, paper_002.GAINS[0], (0.0, 1.0)),
    "unit-gain-d-type": ScheduledLaw(UnitGainDTypeILC, paper_002.GAINS[0], (0.0, 2.0)),
}
"""The laws of the ``law`` argument: paper 000's phase lead (eq. 10) and paper 002's D-type
family (eqs. 9, 23, 14); gain ranges 0 to about twice the paper's gains (Γ_1 of Sec. 5 for the
Oustaloup laws)."""


@dataclass(frozen=True)
class ResidualMap:
    """γ = γ₀·2^(a_g·k_g), f = min(f₀·2^(a_f·k_f), f_N): the catalogue's law scaled.

    ``nominal_gain`` γ₀ and ``nominal_cutoff_hz`` f₀ (n,), ``gain_octaves`` k_g as (down,
    up): the octaves of a_g = −1 and of a_g = +1, ``cutoff_octaves`` k_f, ``nyquist``
    f_N = 1/(2·dt) (Hz).
    """

    nominal_gain: np.ndarray
    nominal_cutoff_hz: np.ndarray
    gain_octaves: tuple[float, float]
    cutoff_octaves: float
    nyquist: float

    def schedule(self, a_gain: np.ndarray, a_cut: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(gain (n,), cutoff_hz (n,)) of the actions a_g, a_f ∈ [−1, 1] (n,)."""
        down, up = self.gain_octaves
        gain = self.nominal_gain * 2.0 ** (a_gain * np.where(a_gain < 0, down, up))
        cutoff = self.nominal_cutoff_hz * 2.0 ** (a_cut * self.cutoff_octaves)
        return gain, np.minimum(cutoff, self.nyquist)

    def action(self, gain: float, cutoff_hz: float) -> tuple[float, float]:
        """(a_g, a_f) that set ``gain`` and ``cutoff_hz`` relative to joint 0's defaults."""
        if not (gain > 0 and cutoff_hz > 0):
            raise ValueError(f"the residual map needs gain, cutoff_hz > 0, got {gain, cutoff_hz}")
        octaves = np.log2(gain / self.nominal_gain[0])
        a_gain = octaves / self.gain_octaves[0 if octaves < 0 else 1]
        a_cut = np.log2(cutoff_hz / self.nominal_cutoff_hz[0]) / self.cutoff_octaves
        return a_gain, a_cut


@dataclass(frozen=True)
class AbsoluteMap:
    """γ = γ_min + s·(γ_max − γ_min), f = f_min·(f_max/f_min)^s with s = (a + 1)/2.

    ``gain_range`` (γ_min, γ_max) and ``cutoff_range_hz`` (f_min, f_max), Hz.
    """

    gain_range: tuple[float, float]
    cutoff_range_hz: tuple[float, float]

    def schedule(self, a_gain: np.ndarray, a_cut: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(gain (n,), cutoff_hz (n,)) of the actions a_g, a_f ∈ [−1, 1] (n,)."""
        s_gain, s_cut = (a_gain + 1.0) / 2.0, (a_cut + 1.0) / 2.0
        g_lo, g_hi = self.gain_range
        f_lo, f_hi = self.cutoff_range_hz
        gain = g_lo + s_gain * (g_hi - g_lo)
        cutoff = np.minimum(f_lo * (f_hi / f_lo) ** s_cut, f_hi)
        return gain, cutoff

    def action(self, gain: float, cutoff_hz: float) -> tuple[float, float]:
        """(a_g, a_f) that set ``gain`` and ``cutoff_hz`` (the inverse map)."""
        g_lo, g_hi = self.gain_range
        f_lo, f_hi = self.cutoff_range_hz
        a_gain = 2.0 * (gain - g_lo) / (g_hi - g_lo) - 1.0
        a_cut = 2.0 * np.log(cutoff_hz / f_lo) / np.log(f_hi / f_lo) - 1.0
        return a_gain, a_cut


def check_env_arguments(base_env: Any, split: Any, trials: Any, divergence_factor: Any) -> None:
    """The schedule env's ``base_env`` (a registered id), ``split`` (:data:`SPLITS`),
    ``trials`` (an integer ≥ 2) and ``divergence_factor`` (a number > 1)."""
    if not isinstance(base_env, str) or base_env not in gym.registry:
        raise ValueError(f"base_env must be a registered env id, got {base_env!r}")
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    integer(trials, "trials", minimum=2, kind="an integer >= 2")
    try:
        above_one = bool(np.isscalar(divergence_factor) and divergence_factor > 1)
    except TypeError:  # a string, a complex number
        above_one = False
    if not above_one:
        raise ValueError(f"divergence_factor must be a number > 1, got {divergence_factor!r}")


def check_law(law: Any, law_kwargs: dict[str, Any] | None) -> None:
    """``law`` one of :data:`SCHEDULED_LAWS`, ``law_kwargs`` without the scheduled ``gain``
    and ``cutoff_hz``."""
    if law not in SCHEDULED_LAWS:
        raise ValueError(f"law must be one of {sorted(SCHEDULED_LAWS)}, got {law!r}")
    fixed = sorted({"gain", "cutoff_hz"} & set(law_kwargs or {}))
    if fixed:
        raise ValueError(f"law_kwargs must not set {fixed}: the schedule sets them per trial")


def _range(value: Any, name: str, *, minimum: float, strict: bool = False) -> tuple[float, float]:
    """A finite pair (low, high), minimum ≤ low < high (minimum < low with ``strict``)."""
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    ok = np.isfinite(low) and np.isfinite(high) and low < high
    ok = ok and (low > minimum if strict else low >= minimum)
    if not ok:
        rule = f"{minimum:g} < low < high" if strict else f"{minimum:g} <= low < high"
        raise ValueError(f"{name} must be finite with {rule}, got {value!r}")
    return low, high


def octave_pair(value: Any, name: str) -> tuple[float, float]:
    """The residual gain range as (down, up) octaves: a positive number (the same both ways)
    or a pair of them."""
    if np.ndim(value) == 0:
        octaves = positive_number(value, name)
        return (octaves, octaves)
    try:
        down, up = value
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a positive number or a pair (down, up) of them, got {value!r}"
        ) from None
    return (positive_number(down, f"{name} (down)"), positive_number(up, f"{name} (up)"))


def _per_joint_default(value: Any, name: str, law: str, n: int) -> np.ndarray:
    """A catalogue default (a number or one per joint) as an (n,) float array."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.size != n) or value is None:
        raise ValueError(f"the {law} default {name} {value!r} does not fit {n} joint(s)")
    return np.broadcast_to(arr, (n,)).astype(float)


def residual_law(
    law: str,
    task: Task,
    law_kwargs: dict[str, Any] | None,
    *,
    n: int,
    dt: float,
    gain_octaves: Any,
    cutoff_octaves: Any,
    ranges: dict[str, Any],
) -> tuple[ILCAgent, dict[str, Any], ResidualMap]:
    """The catalogue's ``law`` on ``task`` (with ``law_kwargs``), its default parameters and
    the :class:`ResidualMap` around them for n joints at ``dt`` (s). ``ranges``: the absolute
    map's ``gain_range`` and ``cutoff_range_hz`` as given, which must be ``None`` here."""
    given = [name for name, value in ranges.items() if value is not None]
    if given:
        raise ValueError(
            f"{given[0]} belongs to action='absolute'; the residual map takes "
            "gain_octaves and cutoff_octaves"
        )
    gain_octaves = octave_pair(gain_octaves, "gain_octaves")
    cutoff_octaves = positive_number(cutoff_octaves, "cutoff_octaves")
    params = catalogue.default_parameters(law, task, law_kwargs)
    agent = catalogue.build_agent(law, params)
    nominal_gain = _per_joint_default(params["gain"], "gain", law, n)
    nominal_cutoff_hz = _per_joint_default(params["cutoff_hz"], "cutoff_hz", law, n)
    nyquist = 0.5 / dt
    if np.any(nominal_cutoff_hz > nyquist * (1 + 1e-12)):
        raise ValueError(
            f"the {law} default cutoff {nominal_cutoff_hz.tolist()} Hz is above "
            f"the Nyquist frequency {nyquist:g} Hz"
        )
    mapping = ResidualMap(nominal_gain, nominal_cutoff_hz, gain_octaves, cutoff_octaves, nyquist)
    return agent, params, mapping


def absolute_law(
    law: str,
    law_kwargs: dict[str, Any] | None,
    *,
    dt: float,
    gain_range: Any,
    cutoff_range_hz: Any,
) -> tuple[ILCAgent, None, AbsoluteMap]:
    """The :data:`SCHEDULED_LAWS` ``law`` at ``dt`` (s) with ``law_kwargs``, no catalogue
    parameters, and the :class:`AbsoluteMap` of ``gain_range`` (default the law's) and
    ``cutoff_range_hz`` (default (f_N/50, f_N), at most f_N)."""
    agent = SCHEDULED_LAWS[law].build(dt, **(law_kwargs or {}))
    nyquist = 0.5 / dt
    gains = _range(
        SCHEDULED_LAWS[law].gain_range if gain_range is None else gain_range,
        "gain_range",
        minimum=0.0,
    )
    cutoffs = _range(
        cutoff_range_hz if cutoff_range_hz is not None else (nyquist / 50.0, nyquist),
        "cutoff_range_hz",
        minimum=0.0,
        strict=True,
    )
    if cutoffs[1] > nyquist * (1 + 1e-12):
        raise ValueError(
            f"cutoff_range_hz must stay at or below the Nyquist frequency {nyquist:g} "
            f"Hz, got {cutoff_range_hz!r}"
        )
    return agent, None, AbsoluteMap(gains, cutoffs)
