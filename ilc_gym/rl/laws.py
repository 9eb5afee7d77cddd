"""Parametric learning laws whose gain and cutoff may change from trial to trial.

The schedule env (:class:`ilc_gym.rl.ScheduleEnv`) holds one of these and sets its gain γ_j and
cutoff f_j (one per joint) before every update. Each law reuses the update function and the
filters of the fixed-parameter agent it schedules, so a constant schedule is exactly that
agent (:meth:`fixed` builds it).

- ``"phase-lead"`` (:class:`ScheduledPhaseLead`): paper 000's conventional ILC (eq. 10),
  u_{j+1}(k) = u_j(k) + γ_j Σ_h ẑ_j(h) e_j(k + l + h − m), ẑ_j the zero-phase
  Hamming-windowed-sinc kernel (eqs. 8–9) at cutoff f_j acting on the error; constant:
  :class:`ilc_gym.agents.PhaseLeadILC`.
- ``"d-type"``, ``"approx-d-type"``, ``"unit-gain-d-type"`` (:class:`ScheduledCutoffILC`):
  paper 002's family u_{j+1} = Q_j(u_j + Γ_j Φ e_j) (eq. 3) with the DFT ideal cutoff Q_j at
  f_j acting on the command and the compensator Φ of :class:`~ilc_gym.agents.DTypeILC`
  (eq. 9), :class:`~ilc_gym.agents.ApproxDTypeILC` (eq. 23) or
  :class:`~ilc_gym.agents.UnitGainDTypeILC` (eq. 14).

Each law has a ``nominal_gain`` (its paper's value) and a ``gain_range`` (the schedule env's
default action range for the gain: 0 to about twice the paper's gains).
"""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np

from ilc_gym.agents import (
    ApproxDTypeILC,
    CutoffILC,
    DTypeILC,
    PhaseLeadILC,
    UnitGainDTypeILC,
    cutoff_update,
    phase_lead_update,
)
from ilc_gym.agents._params import per_joint_int
from ilc_gym.dsp import check_window, hamming_sinc_kernel

__all__ = ["LAWS", "ScheduledCutoffILC", "ScheduledPhaseLead", "make_law"]


class ScheduledPhaseLead:
    """Paper 000 eq. 10 with a gain and a cutoff given anew at every update.

    Args:
        lead: lead l, samples ≥ 0 (paper 000: 5), scalar or per joint.
        window: odd width N of the Hamming window, samples (paper 000 leaves it open; 21 as in
            :class:`~ilc_gym.agents.PhaseLeadILC`).
        normalize: unit-DC-gain kernels (eqs. 8–9 as printed: False).
    """

    nominal_gain = 1.0
    """Paper 000's γ."""
    gain_range = (0.0, 2.0)

    def __init__(self, lead: int | np.ndarray = 5, window: int = 21, normalize: bool = False):
        self.lead = per_joint_int(lead, "lead", minimum=0)
        self.window = check_window(window)
        self.normalize = bool(normalize)
        self._command: np.ndarray | None = None
        self._dt = 0.0

    def reset(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """u_0 = y_d. ``reference`` (p, n), ``dt`` s."""
        reference = np.asarray(reference, dtype=float)
        p, n = reference.shape
        if self.lead.ndim == 1 and self.lead.size != n:
            raise ValueError(f"lead has {self.lead.size} values but the trial has {n} joints")
        self._leads = np.broadcast_to(self.lead, (n,)).tolist()
        if max(self._leads) >= p:
            raise ValueError(f"lead must be smaller than the trial length p={p}, got {self.lead}")
        self._dt = float(dt)
        self._command = reference.copy()
        return self._command.copy()

    def update(self, error: np.ndarray, gain: np.ndarray, cutoff_hz: np.ndarray) -> np.ndarray:
        """u_{j+1} from e_j (p, n) with this trial's ``gain`` (n,) and ``cutoff_hz`` (n,)."""
        if self._command is None:
            raise RuntimeError("ScheduledPhaseLead.update() called before reset()")
        for i, lead in enumerate(self._leads):
            kernel = hamming_sinc_kernel(float(cutoff_hz[i]), self._dt, self.window, self.normalize)
            self._command[:, i] = phase_lead_update(
                self._command[:, i], error[:, i], float(gain[i]), lead, kernel
            )
        return self._command.copy()

    def fixed(self, gain: float | np.ndarray, cutoff_hz: float | np.ndarray) -> PhaseLeadILC:
        """The fixed-parameter agent a constant schedule (``gain``, ``cutoff_hz``) equals."""
        return PhaseLeadILC(
            gain=gain,
            lead=self.lead,
            cutoff_hz=cutoff_hz,
            window=self.window,
            normalize=self.normalize,
        )


class ScheduledCutoffILC:
    """Paper 002's u_{j+1} = Q_j(u_j + Γ_j Φ e_j) with Γ_j and the cutoff of Q_j given anew at
    every update (Φ and Q are the agent's own: :meth:`CutoffILC.compensate` and
    :func:`ilc_gym.agents.cutoff_update`).

    Args:
        agent: the :class:`~ilc_gym.agents.CutoffILC` subclass whose Φ is used.
        nominal_gain: its paper's Γ; gain_range: the schedule env's default gain range.
        **kwargs: the agent's other parameters (``alpha``, ``order``, ``difference``, ...).
            For the Oustaloup laws ``band_hz`` defaults to (1.5 Hz, f_N): paper 002's lower
            edge and its upper edge at the Nyquist frequency (paper 002's 500 Hz is its
            Nyquist frequency at 1 kHz; the agents would clamp it there with a warning).
    """

    def __init__(
        self,
        agent: type[CutoffILC],
        nominal_gain: float,
        gain_range: tuple[float, float],
        **kwargs: Any,
    ) -> None:
        self.agent = agent
        self.nominal_gain = float(nominal_gain)
        self.gain_range = gain_range
        self.kwargs = kwargs
        self._uses_band = "band_hz" in inspect.signature(agent).parameters
        agent(self.nominal_gain, 1.0, **kwargs)  # validates the parameters now
        self._compensator: CutoffILC | None = None
        self._command: np.ndarray | None = None
        self._dt = 0.0

    def _kwargs(self, dt: float) -> dict[str, Any]:
        if self._uses_band and "band_hz" not in self.kwargs:
            return {**self.kwargs, "band_hz": (1.5, 0.5 / dt)}
        return dict(self.kwargs)

    def reset(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """u_0 = y_d. ``reference`` (p, n), ``dt`` s."""
        reference = np.asarray(reference, dtype=float)
        if self._compensator is None or self._dt != float(dt):
            self._compensator = self.agent(self.nominal_gain, 0.5 / dt, **self._kwargs(dt))
        self._compensator.reset(reference, dt)  # prepares Φ for this trial length and dt
        self._dt = float(dt)
        self._command = reference.copy()
        return self._command.copy()

    def update(self, error: np.ndarray, gain: np.ndarray, cutoff_hz: np.ndarray) -> np.ndarray:
        """u_{j+1} = Q(u_j + Γ Φ e_j) with this trial's ``gain`` (n,) and ``cutoff_hz`` (n,)."""
        if self._command is None:
            raise RuntimeError("ScheduledCutoffILC.update() called before reset()")
        compensated = self._compensator.compensate(error)
        self._command = cutoff_update(self._command, compensated, gain, cutoff_hz, self._dt)
        return self._command.copy()

    def fixed(self, gain: float | np.ndarray, cutoff_hz: float | np.ndarray) -> CutoffILC:
        """The fixed-parameter agent a constant schedule (``gain``, ``cutoff_hz``) equals, for
        the sampling period of the last ``reset`` (needed for the default ``band_hz``)."""
        if not self._dt:
            raise RuntimeError("fixed() needs a reset() first (the filter depends on dt)")
        return self.agent(gain, cutoff_hz, **self._kwargs(self._dt))


LAWS = {
    "phase-lead": ScheduledPhaseLead,
    "d-type": lambda **kw: ScheduledCutoffILC(DTypeILC, 0.05, (0.0, 0.1), **kw),
    "approx-d-type": lambda **kw: ScheduledCutoffILC(ApproxDTypeILC, 0.5, (0.0, 1.0), **kw),
    "unit-gain-d-type": lambda **kw: ScheduledCutoffILC(UnitGainDTypeILC, 0.5, (0.0, 2.0), **kw),
}
"""Scheduled laws by name (the ``law`` argument of the schedule env). Paper gains: 1 (paper
000), 0.05 (D-type), 0.5 (approximate and unit-gain D-type, paper 002 Sec. 5 joints 1–3)."""


def make_law(name: str, **kwargs: Any) -> ScheduledPhaseLead | ScheduledCutoffILC:
    """The scheduled law ``name`` (a key of :data:`LAWS`) with its keyword arguments."""
    if name not in LAWS:
        raise ValueError(f"law must be one of {sorted(LAWS)}, got {name!r}")
    return LAWS[name](**kwargs)
