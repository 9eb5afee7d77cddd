"""A decreasing learning gain: the stochastic-approximation schedule of ILC theory as a law.

Under trial-varying (non-repeating) disturbances a fixed-gain ILC law does not converge to the
best command: every update adds γ·L applied to the trial's fresh noise, so the error settles at a
floor that grows with γ. Stochastic-approximation ILC (the Robbins–Monro conditions applied to
the trial domain: Σ_j γ_j = ∞, Σ_j γ_j² < ∞, e.g. γ_j ∝ 1/j) averages the noise out over the
trials and converges to the repeating error's optimum, while a high gain is what removes the
repeating error fastest in the first trials. :class:`DecreasingGainILC` is the hand-made schedule
between the two: the gain of a base law (one that takes per-trial gain overrides) held near its
designer value γ₀ for about k₀ trials and falling as 1/j afterwards,

    γ_j = γ₀ / (1 + (j − 1)/k₀),        j = 1, 2, …  (update j learns from trial j − 1)

so update 1 is exactly the base law's and k₀ = ∞ is the base law bit for bit. For the laws here
(phase lead, paper 000 eq. 10; the D-type family, paper 002 eqs. 9, 14, 23) a gain factor
c = γ_j/γ₀ ∈ (0, 1] keeps every frequency the base law contracts contracting:
|1 − c·LG| ≤ (1 − c) + c·|1 − LG| < 1, so the schedule never loses the base law's monotone
convergence, only its speed.

k₀ by the designer's rule (:data:`DESIGN_TRIALS`, :data:`DESIGN_FACTOR`): the number of trials
the base law needs on the nominal model, noise-free, to bring the RMS error within a factor 2 of
the lowest level it reaches in :data:`DESIGN_TRIALS` trials — the gain stays high while the
repeating error dominates and starts to fall once that error is near its floor. ``k0="auto"``
computes it at ``reset`` from the trial's reference and ``model``.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from ilc_gym import plants
from ilc_gym.agents.base import ILCAgent
from ilc_gym.agents.d_type import ApproxDTypeILC, DTypeILC, UnitGainDTypeILC
from ilc_gym.agents.phase_lead import PhaseLeadILC

__all__ = [
    "DESIGN_FACTOR",
    "DESIGN_TRIALS",
    "FALLBACK_K0",
    "WRAPPABLE_LAWS",
    "DecreasingGainILC",
    "design_k0",
]

WRAPPABLE_LAWS: dict[str, type[ILCAgent]] = {
    "phase-lead": PhaseLeadILC,
    "d-type": DTypeILC,
    "approx-d-type": ApproxDTypeILC,
    "unit-gain-d-type": UnitGainDTypeILC,
}
"""The base laws (catalogue names) a decreasing gain can wrap: those whose ``update`` takes a
per-trial ``gain`` (the laws the RL schedule env drives)."""
DESIGN_TRIALS = 100
"""Noise-free trials of the base law on the nominal model that :func:`design_k0` runs."""
DESIGN_FACTOR = 2.0
"""k₀ is the first trial whose RMS error is within this factor of the lowest RMS error of the
:data:`DESIGN_TRIALS` noise-free trials."""
FALLBACK_K0 = 20.0
"""k₀ (trials) the catalogue uses when the task has no nominal model. A round number between
what the rule gives on the project's envs (ILCLinear-v0, paper 000's set-up: 13 trials with
phase lead, 36 with the unit-gain D-type; ILCArm6-v0 with the unit-gain D-type: 60, its error
still falling at the rule's horizon of 100 trials), not a measured optimum."""


def _k0(value: Any) -> float | str:
    if value == "auto" and isinstance(value, str):
        return value
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not (ok and not math.isnan(value) and value > 0):
        raise ValueError(
            f'k0 must be a number of trials > 0 (inf: the fixed base law) or "auto", got {value!r}'
        )
    return float(value)


def design_k0(
    base: ILCAgent,
    models: list[Any],
    reference: np.ndarray,
    dt: float,
    *,
    trials: int = DESIGN_TRIALS,
    factor: float = DESIGN_FACTOR,
) -> tuple[float, np.ndarray]:
    """(k₀, the RMS error of each noise-free trial) of the designer's rule: run ``base`` (a
    fresh law, reset here) for ``trials`` trials on ``models`` (one per channel, the command →
    output model at ``dt``) with ``reference`` (p, n); k₀ is the first trial j ≥ 1 whose RMS is
    ≤ ``factor`` × the lowest RMS of the run (1 when the error is zero or the law diverges on
    the model at once)."""
    loops = [plants.to_discrete(m, dt) for m in models]
    command = base.reset(reference, dt)
    rms = []
    for _ in range(trials + 1):
        output = np.column_stack([loop.simulate(command[:, i]) for i, loop in enumerate(loops)])
        error = reference - output
        rms.append(float(np.sqrt(np.mean(error**2))))
        if not np.isfinite(rms[-1]) or len(rms) > trials:
            break
        try:
            command = base.update(error)
        except ValueError:  # the law diverges on the model: no later trial counts
            break
    levels = np.asarray(rms)
    finite = levels[np.isfinite(levels)]
    floor = float(np.min(finite)) if finite.size else 0.0
    within = np.flatnonzero(levels[1:] <= factor * floor)
    return (float(within[0] + 1) if within.size else 1.0), levels


class DecreasingGainILC(ILCAgent):
    """A base law with the decreasing gain γ_j = γ₀ / (1 + (j − 1)/k₀) (module docstring).

    Update j (j = 1, 2, …: the j-th learning update, from trial j − 1's error) is the base law's
    update with the per-trial gain γ_j, where γ₀ is the base law's own gain (one per joint when
    the base's gain is per joint) and the cutoff is the base law's. Shapes and units are the
    base law's: reference, error and command (p, n), time first, SI units; gains per joint (n,).

    Args:
        law: the base law, a catalogue name of :data:`WRAPPABLE_LAWS` (default
            ``"phase-lead"``).
        k0: k₀, trials > 0 (``inf``: the base law bit for bit), or ``"auto"`` (default):
            :func:`design_k0` on ``model`` at ``reset``.
        law_parameters: the base law's constructor arguments (its own defaults for the rest;
            the catalogue gives its defaults for the task, completed by what is given).
        model: the nominal command → output model of each channel (a list, or one model for
            one channel), needed by ``k0="auto"`` only.

    After ``reset``, :attr:`k0_trials` is the k₀ in use and :meth:`scheduled_gain` gives γ_j.
    ``frequency_response`` (and ``q_response``, when the base law has one) are the base law's,
    at γ₀: the operator of update 1; update j's is γ_j/γ₀ times it. No per-trial overrides (the
    schedule sets the gain).
    """

    def __init__(
        self,
        law: str = "phase-lead",
        k0: float | str = "auto",
        law_parameters: dict[str, Any] | None = None,
        model: Any = None,
    ) -> None:
        if not isinstance(law, str) or law not in WRAPPABLE_LAWS:
            raise ValueError(f"law must be one of {sorted(WRAPPABLE_LAWS)}, got {law!r}")
        self.law = law
        self.k0 = _k0(k0)
        if law_parameters is not None and not isinstance(law_parameters, dict):
            raise ValueError(
                f"law_parameters must be a dict of {law}'s arguments, got {law_parameters!r}"
            )
        self.law_parameters = dict(law_parameters or {})
        try:
            self._base = WRAPPABLE_LAWS[law](**self.law_parameters)
        except TypeError as exc:
            raise ValueError(f"law_parameters do not fit {law}: {exc}") from None
        self.model = model
        if self.k0 == "auto" and model is None:
            raise ValueError(
                'k0="auto" needs the nominal model (model=..., one per channel) '
                "or a number of trials"
            )
        self._models = None if model is None else (list(model) if _is_list(model) else [model])
        self._k0_trials: float | None = None if self.k0 == "auto" else self.k0
        self.design_rms: np.ndarray | None = None
        """The noise-free RMS errors the rule ran (``k0="auto"``, after ``reset``)."""

    # -- the schedule --------------------------------------------------------------------------
    @property
    def k0_trials(self) -> float:
        """k₀ in use (trials); with ``k0="auto"`` known after ``reset``."""
        if self._k0_trials is None:
            raise RuntimeError('k0="auto" is computed at reset(reference, dt)')
        return self._k0_trials

    @property
    def nominal_gain(self) -> np.ndarray:
        """γ₀: the base law's gain (a number, or one per joint)."""
        return self._base.gain

    def scheduled_gain(self, j: int) -> np.ndarray:
        """γ_j (n,) of update j ≥ 1 (after ``reset``): γ₀ / (1 + (j − 1)/k₀)."""
        if self._reference is None:
            raise RuntimeError("scheduled_gain() needs reset(reference, dt) first")
        n = self._reference.shape[1]
        gain0 = np.broadcast_to(np.asarray(self._base.gain, dtype=float), (n,))
        return gain0 / (1.0 + (j - 1) / self.k0_trials)

    # -- the agent hooks -----------------------------------------------------------------------
    def _prepare(self, p: int, n: int, dt: float) -> None:
        self._base._prepare(p, n, dt)  # the base law's checks, before any state changes
        if self._models is not None and len(self._models) != n:
            raise ValueError(f"model has {len(self._models)} channel(s) but the trial has {n}")

    def _initial_state(self, reference: np.ndarray) -> np.ndarray:
        if self.k0 == "auto":
            probe = WRAPPABLE_LAWS[self.law](**self.law_parameters)
            self._k0_trials, self.design_rms = design_k0(probe, self._models, reference, self._dt)
        return self._base.reset(reference, self._dt)

    def _learn(
        self, state: np.ndarray, error: np.ndarray, overrides: dict[str, np.ndarray]
    ) -> np.ndarray:
        """The base law's update from ``state`` with the gain γ_j, j = trials so far + 1."""
        return self._base._learn(state, error, {"gain": self.scheduled_gain(self._trials + 1)})

    def frequency_response(self, f_hz: np.ndarray, dt: float) -> np.ndarray:
        """The base law's L at γ₀ (update 1's operator; update j's is γ_j/γ₀ times it)."""
        return self._base.frequency_response(f_hz, dt)

    @property
    def q_response(self) -> Any:
        """The base law's ``q_response`` (``AttributeError`` when it has none)."""
        return self._base.q_response


def _is_list(model: Any) -> bool:
    return isinstance(model, (list, tuple))
