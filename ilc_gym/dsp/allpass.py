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

__all__ = ["allpass_filter", "allpass_response", "filter_backward", "filter_forward", "inverse"]


def _discrete_zpk(phi: signal.ZerosPolesGain) -> signal.ZerosPolesGain:
    if not isinstance(phi, signal.ZerosPolesGain) or not isinstance(phi, signal.dlti):
        raise TypeError(
            "phi must be a discrete scipy.signal.ZerosPolesGain (e.g. oustaloup_discrete(...)), "
            f"got {type(phi).__name__}"
        )
    if np.any(np.abs(phi.poles) >= 1.0):
        raise ValueError("phi must be stable: all poles strictly inside the unit circle")
    return phi


def _sos(phi: signal.ZerosPolesGain) -> np.ndarray:
    return signal.zpk2sos(phi.zeros, phi.poles, phi.gain)


def inverse(phi: signal.ZerosPolesGain) -> signal.ZerosPolesGain:
    """1/φ: zeros and poles swapped, gain inverted. φ's zeros must be inside the unit circle."""
    phi = _discrete_zpk(phi)
    if phi.zeros.size != phi.poles.size:
        raise ValueError(
            f"phi must have as many zeros as poles to be inverted causally, got "
            f"{phi.zeros.size} zeros and {phi.poles.size} poles"
        )
    if np.any(np.abs(phi.zeros) >= 1.0) or phi.gain == 0:
        raise ValueError("phi must be minimum phase (zeros strictly inside the unit circle)")
    return signal.ZerosPolesGain(phi.poles, phi.zeros, 1.0 / phi.gain, dt=phi.dt)


def filter_forward(phi: signal.ZerosPolesGain, x: np.ndarray) -> np.ndarray:
    """φ(z) x: causal filtering along axis 0 from a zero initial state. Shape of ``x``."""
    return signal.sosfilt(_sos(_discrete_zpk(phi)), np.asarray(x, dtype=float), axis=0)


def filter_backward(phi: signal.ZerosPolesGain, x: np.ndarray) -> np.ndarray:
    """φ(z⁻¹) x = J φ J x: reverse the trial, filter from a zero state, reverse back."""
    x = np.asarray(x, dtype=float)
    return filter_forward(phi, x[::-1])[::-1]


def allpass_filter(phi: signal.ZerosPolesGain, x: np.ndarray) -> np.ndarray:
    """Eq. 14: φ forward, then 1/φ backward; the noncausal all-pass φ(z)/φ(z⁻¹) applied to x.

    ``x`` has time along axis 0, shape (p,) or (p, n); the result has the same shape.
    """
    return filter_backward(inverse(phi), filter_forward(phi, x))


def allpass_response(phi: signal.ZerosPolesGain, f_hz: np.ndarray) -> np.ndarray:
    """φ(e^{jω dt})/φ(e^{−jω dt}) = exp(2j∠φ) at ``f_hz`` (Hz), shape of ``f_hz``."""
    phi = _discrete_zpk(phi)
    f = np.asarray(f_hz, dtype=float)
    _, h = signal.freqz_zpk(phi.zeros, phi.poles, phi.gain, worN=f.ravel(), fs=1.0 / phi.dt)
    return (h / np.conj(h)).reshape(f.shape)
