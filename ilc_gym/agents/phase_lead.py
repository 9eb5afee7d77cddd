"""Conventional phase-lead ILC with a fixed zero-phase filter (Zhang, Wang, Ye, paper 000).

The command given to the feedback loop is u_j = y_d + u_{L,j} (eq. 5), so u_0 = y_d and

    u_{j+1}(k) = u_j(k) + γ · e*_j(k),   e*_j(k) = Σ_h ẑ(h) e_j(k + l + h − m)        (eq. 10)

with a constant cutoff f_c for the Hamming-windowed-sinc kernel ẑ (eqs. 8–9, width N,
m = (N − 1)/2): eq. 7 with a fixed filter F. Without a filter (``cutoff_hz=None``) it is the
plain phase-lead law of eq. 5, e*_j(k) = e_j(k + l). Samples beyond the ends of the trial are
the end points (eq. 11, Remark 1). The lead is in true samples of the 0-based arrays: u(k)
learns from e(k + l).

Learning operator (``frequency_response``): L(z) = γ · z^l · F(z), F real (zero phase).
Paper 000 eq. 6: the error decays monotonically at frequencies where |1 − L G| < 1.

Every parameter may be given per joint (an array of length n); joints learn independently.
"""

from __future__ import annotations

import numpy as np

from ilc_gym.agents._params import joint_count, per_joint_float, per_joint_int
from ilc_gym.dsp import hamming_sinc_kernel, lead_shift, windowed_filter, zero_phase_response

__all__ = ["PhaseLeadILC", "phase_lead_update"]


def phase_lead_update(
    command: np.ndarray, error: np.ndarray, gain: float, lead: int, kernel: np.ndarray | None
) -> np.ndarray:
    """One trial of eq. 10 for one joint: u + γ Σ_h ẑ(h) e(k + l + h − m), or u + γ e(k + l)
    (eq. 5) when ``kernel`` is None. ``command`` and ``error`` have shape (p,)."""
    learned = lead_shift(error, lead) if kernel is None else windowed_filter(error, kernel, lead)
    return command + gain * learned


class PhaseLeadILC:
    """Paper 000's conventional ILC: gain γ, lead l, fixed zero-phase low-pass (eqs. 5, 7, 10).

    Args:
        gain: learning gain γ > 0 (paper 000: 1).
        lead: lead l, samples ≥ 0 (paper 000: 5; see the module docstring for the convention).
        cutoff_hz: cutoff of the zero-phase filter, Hz (≤ Nyquist, checked at ``reset``);
            ``None``: no filter.
        window: odd width N of the Hamming window, samples.
        normalize: unit-DC-gain kernel (eqs. 8–9 as printed: False).

    Each of gain, lead, cutoff_hz and window may be an array with one value per joint.
    """

    def __init__(
        self,
        gain: float | np.ndarray = 1.0,
        lead: int | np.ndarray = 5,
        cutoff_hz: float | np.ndarray | None = None,
        window: int | np.ndarray = 21,
        normalize: bool = False,
    ) -> None:
        self.gain = per_joint_float(gain, "gain")
        self.lead = per_joint_int(lead, "lead", minimum=0)
        self.cutoff_hz = None if cutoff_hz is None else per_joint_float(cutoff_hz, "cutoff_hz")
        self.window = per_joint_int(window, "window", minimum=1, odd=True)
        self.normalize = bool(normalize)
        params = {"gain": self.gain, "lead": self.lead, "window": self.window}
        if self.cutoff_hz is not None:
            params["cutoff_hz"] = self.cutoff_hz
        self._joints = joint_count(**params)
        self._command: np.ndarray | None = None
        self._kernels: list[np.ndarray | None] = []

    def _per_joint(self, n: int) -> list[tuple[float, int, float | None, int]]:
        if self._joints is not None and self._joints != n:
            raise ValueError(
                f"per-joint parameters have {self._joints} values but the trial has {n} joints"
            )
        cut = [None] * n if self.cutoff_hz is None else np.broadcast_to(self.cutoff_hz, (n,))
        return list(
            zip(
                np.broadcast_to(self.gain, (n,)).tolist(),
                np.broadcast_to(self.lead, (n,)).tolist(),
                [None if c is None else float(c) for c in cut],
                np.broadcast_to(self.window, (n,)).tolist(),
                strict=True,
            )
        )

    def reset(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """Start a campaign: u_0 = y_d (eq. 5 with u_L = 0). ``reference`` (p, n), ``dt`` s."""
        reference = np.asarray(reference, dtype=float)
        if reference.ndim != 2 or reference.shape[0] < 2:
            raise ValueError(f"reference must have shape (p, n) with p >= 2, got {reference.shape}")
        p, n = reference.shape
        joints = self._per_joint(n)
        for _, lead, _, _ in joints:
            if lead >= p:
                raise ValueError(f"lead must be smaller than the trial length p={p}, got {lead}")
        # hamming_sinc_kernel checks every cutoff against the Nyquist frequency of dt
        self._kernels = [
            None if cut is None else hamming_sinc_kernel(cut, dt, window, self.normalize)
            for _, _, cut, window in joints
        ]
        self._params = joints
        self._command = reference.copy()
        return self._command.copy()

    def update(self, error: np.ndarray) -> np.ndarray:
        """Next trial's command from this trial's error (p, n): eq. 10 on every joint."""
        if self._command is None:
            raise RuntimeError("PhaseLeadILC.update() called before reset()")
        error = np.asarray(error, dtype=float)
        if error.shape != self._command.shape:
            raise ValueError(f"error must have shape {self._command.shape}, got {error.shape}")
        for i, ((gain, lead, _, _), kernel) in enumerate(
            zip(self._params, self._kernels, strict=True)
        ):
            self._command[:, i] = phase_lead_update(
                self._command[:, i], error[:, i], gain, lead, kernel
            )
        return self._command.copy()

    def frequency_response(self, f_hz: np.ndarray, dt: float) -> np.ndarray:
        """L(e^{jωT}) = γ e^{jωT l} F(e^{jωT}) at ``f_hz`` (Hz), ω = 2πf, T = ``dt``.

        Shape (F,) for scalar parameters, (F, n) when any parameter is per joint.
        """
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        n = self._joints or 1
        columns = []
        for gain, lead, cut, window in self._per_joint(n):
            response = gain * np.exp(2j * np.pi * f * dt * lead)
            if cut is not None:
                response = response * zero_phase_response(f, cut, dt, window, self.normalize)
            columns.append(response)
        out = np.stack(columns, axis=-1)
        return out if self._joints is not None else out[:, 0]
