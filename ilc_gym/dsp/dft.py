"""Filtering a whole trial in the DFT domain: the ideal zero-phase cutoff of paper 002
("cutoff is realized by DFT/IDFT with no end-extension", Sec. 5) and general per-bin responses.

A trial of p samples at spacing dt has the DFT bins f_k = k/(p·dt), k = 0..⌊p/2⌋ (one-sided,
``numpy.fft.rfftfreq``). Filtering multiplies bin k by a response R(f_k) and transforms back:
x ↦ IDFT(R · DFT(x)). This treats the trial as one period of a periodic signal (circular
convolution); no samples are added at the ends. For a real result R(−f) = conj(R(f)) is
implied; the imaginary part of R at DC (and at the Nyquist bin when p is even) is discarded.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "dft_bin_energy",
    "dft_filter",
    "dft_frequencies",
    "dft_lowpass",
    "dft_lowpass_response",
]


def dft_frequencies(p: int, dt: float) -> np.ndarray:
    """The one-sided DFT bin frequencies f_k = k/(p·dt), Hz, shape (⌊p/2⌋ + 1,)."""
    return np.fft.rfftfreq(p, dt)


def dft_bin_energy(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The energy of ``x`` (p,) or (p, n) in each one-sided DFT bin, summed over channels.

    Returns (f_k, E_k), both (⌊p/2⌋ + 1,): E_k = dt/p · w_k · Σ_channels |X_k|², w_k = 2 for the
    bins that stand for ±f_k and 1 for DC and (p even) the Nyquist bin, so Σ_k E_k = ∫ x² dt
    (Parseval; unit² · s). The energy of the part of x in a band is the sum over its bins.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    p = x.shape[0]
    weight = np.full(p // 2 + 1, 2.0)
    weight[0] = 1.0
    if p % 2 == 0:
        weight[-1] = 1.0
    power = np.sum(np.abs(np.fft.rfft(x, axis=0)) ** 2, axis=1)
    return dft_frequencies(p, dt), dt / p * weight * power


def dft_filter(x: np.ndarray, response: np.ndarray) -> np.ndarray:
    """IDFT(R · DFT(x)) along axis 0.

    Args:
        x: (p,) or (p, n), time along axis 0.
        response: R at :func:`dft_frequencies`, shape (⌊p/2⌋ + 1,) or (⌊p/2⌋ + 1, n).

    Returns:
        Real array with the broadcast shape of ``x`` and the response, (p,) or (p, n).
    """
    x = np.asarray(x, dtype=float)
    p = x.shape[0]
    response = np.asarray(response)
    if response.shape[0] != p // 2 + 1:
        raise ValueError(
            f"response must have {p // 2 + 1} bins for a {p}-sample trial, got {response.shape[0]}"
        )
    if x.ndim == 1 and response.ndim == 2:
        x = x[:, None]
    elif x.ndim == 2 and response.ndim == 1:
        response = response[:, None]
    return np.fft.irfft(np.fft.rfft(x, axis=0) * response, n=p, axis=0)


def dft_lowpass_response(f_hz: np.ndarray, cutoff_hz: float | np.ndarray) -> np.ndarray:
    """The ideal zero-phase low-pass: 1 where |f| ≤ cutoff, else 0.

    Shape (F,) for a scalar cutoff, (F, n) for n cutoffs (one per joint).
    """
    f = np.abs(np.asarray(f_hz, dtype=float))
    cutoff = np.asarray(cutoff_hz, dtype=float)
    if cutoff.ndim > 1:
        raise ValueError(f"cutoff_hz must be a scalar or 1-D, got shape {cutoff.shape}")
    if cutoff.ndim == 1:
        f = f[:, None]
    return (f <= cutoff).astype(float)


def dft_lowpass(x: np.ndarray, cutoff_hz: float | np.ndarray, dt: float) -> np.ndarray:
    """Ideal zero-phase cutoff of a trial: the DFT bins above ``cutoff_hz`` are set to zero.

    ``x`` is (p,) or (p, n); ``cutoff_hz`` a scalar or (n,) (one per column); ``dt`` in s.
    A cutoff at or above the Nyquist frequency keeps every bin.
    """
    x = np.asarray(x, dtype=float)
    return dft_filter(x, dft_lowpass_response(dft_frequencies(x.shape[0], dt), cutoff_hz))
