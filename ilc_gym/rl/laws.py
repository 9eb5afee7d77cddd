"""Parametric learning laws whose gain and cutoff may change from trial to trial.

The schedule env (:class:`ilc_gym.rl.ScheduleEnv`) holds one of these and sets its gain γ_j and
cutoff f_j (one per joint) before every update. Each law reuses the update function and the
``dsp`` filter of the fixed-parameter agent it schedules, so a constant schedule is exactly
that agent.

- ``"phase-lead"`` (:class:`ScheduledPhaseLead`): paper 000's conventional ILC (eq. 10),
  u_{j+1}(k) = u_j(k) + γ_j Σ_h ẑ_j(h) e_j(k + l + h − m), ẑ_j the zero-phase
  Hamming-windowed-sinc kernel (eqs. 8–9) at cutoff f_j; a constant schedule is
  :class:`ilc_gym.agents.PhaseLeadILC` (γ, l, f_c, N).
"""

from __future__ import annotations

import numpy as np

from ilc_gym.agents import PhaseLeadILC, phase_lead_update
from ilc_gym.agents._params import per_joint_int
from ilc_gym.dsp import check_window, hamming_sinc_kernel

__all__ = ["LAWS", "ScheduledPhaseLead", "make_law"]


class ScheduledPhaseLead:
    """Paper 000 eq. 10 with a gain and a cutoff given anew at every update.

    Args:
        lead: lead l, samples ≥ 0 (paper 000: 5), scalar or per joint.
        window: odd width N of the Hamming window, samples (paper 000 leaves it open; 21 as in
            :class:`~ilc_gym.agents.PhaseLeadILC`).
        normalize: unit-DC-gain kernels (eqs. 8–9 as printed: False).
    """

    name = "phase-lead"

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


LAWS = {"phase-lead": ScheduledPhaseLead}
"""Scheduled laws by name (the ``law`` argument of the schedule env)."""


def make_law(name: str, **kwargs) -> ScheduledPhaseLead:
    """The scheduled law ``name`` (a key of :data:`LAWS`) with its keyword arguments."""
    if name not in LAWS:
        raise ValueError(f"law must be one of {sorted(LAWS)}, got {name!r}")
    return LAWS[name](**kwargs)
