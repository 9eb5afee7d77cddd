"""Forward and backward (time-reversed) filtering of a trial, and the noncausal all-pass
φ(s)/φ(−s) they realize (paper 002 eqs. 8, 14–15).

A trial is sampled at t_k = k·dt, k = 0..p−1, time along axis 0. With J the time reversal
(J x)[k] = x[p − 1 − k]:

- forward filtering by H(z): y = H x, the causal recursion from a **zero initial state**
  (``scipy.signal.sosfilt``; the value before k = 0 is taken as 0);
- backward filtering by H: y = J H J x — reverse the trial, filter it causally from a zero state,
  reverse the result back. It realizes H(z⁻¹), the anticausal mirror of H (H(−s) in the paper's
  Laplace notation, eq. 15: the transform of e(T − t) is e^{Ts}E(−s)); the state is zero *after*
  the last sample.

Eq. 14 is exactly :func:`allpass_filter`: e1 = φ e (forward), e2 = J e1, e3 = (1/φ) e2 (forward),
e4 = J e3, i.e. e4 = φ(z) · 1/φ(z⁻¹) e: on the unit circle φ(e^{jω})/φ(e^{−jω}) =
φ/conj(φ) = exp(2j∠φ), gain 1 and twice φ's phase (eq. 8). 1/φ must be stable, so φ must have
its zeros strictly inside the unit circle (minimum phase), as the digital Oustaloup filter has.

The finite trial makes the realization exact only up to end effects: the forward pass starts from
rest at k = 0 and the backward pass from rest at k = p − 1. Paper 002 Remark 6: a reference that
starts and ends at zero (eq. 22) makes these effects trivial; otherwise extend the ends first.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

__all__ = [
    "allpass_filter",
    "allpass_response",
    "filter_backward",
    "filter_forward",
    "reciprocal",
    "sections",
]

Filter = signal.ZerosPolesGain | np.ndarray
"""A discrete filter: a ``ZerosPolesGain`` with ``dt`` set, or its second-order sections."""


def _discrete_zpk(phi: signal.ZerosPolesGain) -> signal.ZerosPolesGain:
    if not isinstance(phi, signal.ZerosPolesGain) or not isinstance(phi, signal.dlti):
        raise TypeError(
            "phi must be a discrete scipy.signal.ZerosPolesGain (e.g. oustaloup_discrete(...)) "
            f"or its second-order sections, got {type(phi).__name__}"
        )
    if np.any(np.abs(phi.poles) >= 1.0):
        raise ValueError("phi must be stable: all poles strictly inside the unit circle")
    return phi


def _inside_unit_circle(monic: np.ndarray) -> bool:
    """Whether every 1 + c1 z⁻¹ + c2 z⁻² (rows of ``monic`` = (1, c1, c2)) has its roots strictly
    inside the unit circle: |c2| < 1 and |c1| < 1 + c2 (the second-order stability triangle)."""
    c1, c2 = monic[:, 1], monic[:, 2]
    return bool(np.all((np.abs(c2) < 1.0) & (np.abs(c1) < 1.0 + c2)))


def sections(phi: Filter) -> np.ndarray:
    """φ as second-order sections (``scipy.signal.zpk2sos``), shape (sections, 6).

    The time-domain functions below accept either form; converting once with this function
    saves the conversion (the costly part for short trials) when φ is applied trial after trial.
    """
    if isinstance(phi, np.ndarray):
        sos = np.asarray(phi, dtype=float)
        if sos.ndim != 2 or sos.shape[1] != 6 or sos.shape[0] == 0:
            raise ValueError(f"second-order sections must have shape (k, 6), got {sos.shape}")
        if not np.allclose(sos[:, 3], 1.0):
            raise ValueError("second-order sections must be normalized (a0 = 1 in every row)")
        if not _inside_unit_circle(sos[:, 3:]):
            raise ValueError("phi must be stable: all poles strictly inside the unit circle")
        return sos
    phi = _discrete_zpk(phi)
    return signal.zpk2sos(phi.zeros, phi.poles, phi.gain)


def reciprocal(phi: Filter) -> Filter:
    """1/φ, in the form given: zeros and poles swapped, gain inverted (sections: numerator and
    denominator of every section swapped). φ's zeros must be strictly inside the unit circle."""
    if isinstance(phi, np.ndarray):
        sos = sections(phi)
        b0 = sos[:, 0]
        if np.any(b0 == 0) or not _inside_unit_circle(sos[:, :3] / b0[:, None]):
            raise ValueError("phi must be minimum phase (zeros strictly inside the unit circle)")
        return np.hstack([sos[:, 3:], sos[:, :3]]) / b0[:, None]
    phi = _discrete_zpk(phi)
    if phi.zeros.size != phi.poles.size:
        raise ValueError(
            f"phi must have as many zeros as poles to be inverted causally, got "
            f"{phi.zeros.size} zeros and {phi.poles.size} poles"
        )
    if np.any(np.abs(phi.zeros) >= 1.0) or phi.gain == 0:
        raise ValueError("phi must be minimum phase (zeros strictly inside the unit circle)")
    return signal.ZerosPolesGain(phi.poles, phi.zeros, 1.0 / phi.gain, dt=phi.dt)


def filter_forward(phi: Filter, x: np.ndarray) -> np.ndarray:
    """φ(z) x: causal filtering along axis 0 from a zero initial state. Shape of ``x``."""
    return signal.sosfilt(sections(phi), np.asarray(x, dtype=float), axis=0)


def filter_backward(phi: Filter, x: np.ndarray) -> np.ndarray:
    """φ(z⁻¹) x = J φ J x: reverse the trial, filter from a zero state, reverse back."""
    x = np.asarray(x, dtype=float)
    return filter_forward(phi, x[::-1])[::-1]


def allpass_filter(phi: Filter, x: np.ndarray) -> np.ndarray:
    """Eq. 14: φ forward, then 1/φ backward; the noncausal all-pass φ(z)/φ(z⁻¹) applied to x.

    ``x`` has time along axis 0, shape (p,) or (p, n); the result has the same shape.
    """
    sos = sections(phi)
    return filter_backward(reciprocal(sos), filter_forward(sos, x))


def allpass_response(phi: signal.ZerosPolesGain, f_hz: np.ndarray) -> np.ndarray:
    """φ(e^{jω dt})/φ(e^{−jω dt}) = exp(2j∠φ) at ``f_hz`` (Hz), shape of ``f_hz``.

    ``phi`` is a discrete ``ZerosPolesGain`` (its ``dt`` gives the frequency scale).
    """
    phi = _discrete_zpk(phi)
    f = np.asarray(f_hz, dtype=float)
    _, h = signal.freqz_zpk(phi.zeros, phi.poles, phi.gain, worN=f.ravel(), fs=1.0 / phi.dt)
    return (h / np.conj(h)).reshape(f.shape)
