"""The observation of the schedule env: a compact, scale-free summary of one trial's error.

For a trial j with error e_j (p, n) the features are, per joint i:

- ``log10(rms_j,i / rms_0,i)``: how far below the campaign's first trial (u_0 = y_d) the error
  is, in decades;
- ``log10(rms_j,i / rms_{j−1},i)``: the last trial's improvement (negative = better), 0 for
  the first trial;
- ``c_j,i = Σ_t e_j,i(t)·e_{j−1},i(t) / sqrt(Σ_t e_j,i(t)² · Σ_t e_{j−1},i(t)²)``: the
  correlation of the last two trials' errors (0 for the first trial, or when either is 0),
  what tells the policy whether the error still repeats. While a repeating error dominates
  and the law contracts it smoothly, consecutive errors have the same shape (c near 1). At the
  floor of a trial-varying disturbance d (white over trials, variance σ²) they do not: for the
  scalar loop e_{j+1} = (1 − γ)·e_j + d_j − d_{j+1} the stationary variance is
  V = 2σ²/(2 − γ) and the correlation −γ/2, so c ≤ 0 says that the gain now only feeds
  disturbances back (and the floor falls from 2σ² at γ = 1 towards σ² as γ → 0, what a
  decreasing gain exploits);
- ``log10(E_b,i / Σ_b E_b,i)``, b = 1..2^M: the share of the error energy in each of the 2^M
  frequency-ordered wavelet-packet bands at level M (PyWavelets ``WaveletPacket``,
  ``order="freq"``; E_b = Σ c² over the band's coefficients). Band b spans nominally
  [b − 1, b]·f_N/2^M, f_N the Nyquist frequency (real wavelet filters overlap neighbours).

Before the logarithm ``FLOOR`` × (the largest first-trial RMS) is added to every RMS and the
band shares are floored at ``FLOOR`` (joints that do not move have an error of 0); every
feature is clipped to ±``OBS_BOUND``.
"""

from __future__ import annotations

import numpy as np
import pywt

from ilc_gym.dsp import max_packet_level
from ilc_gym.validation import positive_int

__all__ = [
    "FLOOR",
    "OBS_BOUND",
    "band_energy_shares",
    "check_level",
    "error_correlation",
    "error_features",
]

FLOOR = 1e-9
"""Relative floor of the RMS values and band shares before the logarithm."""
OBS_BOUND = 10.0
"""Every feature is clipped to [−OBS_BOUND, OBS_BOUND] (decades)."""

_MODE = "periodization"


def check_level(level: int, p: int, wavelet: str) -> int:
    """``level`` as an int after checking the wavelet name and that p samples allow it."""
    level = positive_int(level, "level")
    deepest = max_packet_level(p, wavelet)  # checks the wavelet name
    if level > deepest:
        raise ValueError(
            f"level={level} is too deep for p={p} samples with wavelet {wavelet!r} "
            f"(pywt.dwt_max_level: {deepest})"
        )
    return int(level)


def band_energy_shares(error: np.ndarray, level: int, wavelet: str = "db4") -> np.ndarray:
    """Share of each joint's error energy in the 2^M frequency-ordered packet bands.

    The packet tree is computed level by level with one ``pywt.dwt`` call over all nodes
    (periodization mode); node k's children are 2k (approximation) and 2k + 1 (detail), the
    natural (Paley) order, and frequency position b holds natural node b XOR (b >> 1) (the Gray
    code, as in PyWavelets' ``order="freq"``).

    Args:
        error: (p, n) error of one trial.
        level: packet level M.
        wavelet: PyWavelets wavelet name.

    Returns:
        (2^M, n) non-negative shares, each column summing to 1 (a column of zeros gives equal
        shares).
    """
    nodes = np.asarray(error, dtype=float).T[None]  # (nodes, n, samples)
    for _ in range(level):
        approx, detail = pywt.dwt(nodes, wavelet, mode=_MODE, axis=-1)
        nodes = np.stack([approx, detail], axis=1).reshape(-1, *approx.shape[1:])
    energy = np.sum(nodes * nodes, axis=-1)  # (2^M, n), natural order
    bands = energy.shape[0]
    position = np.arange(bands)
    energy = energy[position ^ (position >> 1)]
    total = energy.sum(axis=0)
    return np.where(total > 0, energy / np.where(total > 0, total, 1.0), 1.0 / bands)


def error_correlation(error: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """Per-joint correlation c (n,) of two trials' errors (module docstring), in [−1, 1].

    Args:
        error: (p, n) this trial's error.
        previous: (p, n) the previous trial's error, or None (the first trial: zeros).
    """
    error = np.asarray(error, dtype=float)
    if previous is None:
        return np.zeros(error.shape[1])
    previous = np.asarray(previous, dtype=float)
    cross = np.sum(error * previous, axis=0)
    norm = np.sqrt(np.sum(error * error, axis=0) * np.sum(previous * previous, axis=0))
    safe = np.where(norm > 0, norm, 1.0)
    return np.where(norm > 0, np.clip(cross / safe, -1.0, 1.0), 0.0)


def _log_ratio(num: np.ndarray, den: np.ndarray, tiny: float) -> np.ndarray:
    return np.log10((num + tiny) / (den + tiny))


def error_features(
    error: np.ndarray,
    rms_first: np.ndarray,
    rms_previous: np.ndarray,
    level: int,
    wavelet: str = "db4",
    previous_error: np.ndarray | None = None,
) -> np.ndarray:
    """The per-joint features of one trial (see the module docstring), float64.

    Args:
        error: (p, n) the trial's error.
        rms_first: (n,) per-joint RMS of the campaign's first trial.
        rms_previous: (n,) per-joint RMS of the previous trial (the first trial's own for it).
        level, wavelet: the packet decomposition.
        previous_error: (p, n) the previous trial's error (None for the first trial).

    Returns:
        (n·(3 + 2^M),): [log RMS ratio to the first trial (n), log RMS ratio to the previous
        trial (n), correlation with the previous trial's error (n), log band shares (2^M·n,
        band-major)], clipped to ±OBS_BOUND.
    """
    error = np.asarray(error, dtype=float)
    rms = np.sqrt(np.mean(error * error, axis=0))
    rms_first = np.asarray(rms_first, dtype=float)
    scale = FLOOR * float(np.max(rms_first))
    tiny = scale if scale > 0 else FLOOR
    shares = band_energy_shares(error, level, wavelet)
    out = np.concatenate(
        [
            _log_ratio(rms, rms_first, tiny),
            _log_ratio(rms, np.asarray(rms_previous, dtype=float), tiny),
            error_correlation(error, previous_error),
            np.log10(np.maximum(shares, FLOOR)).ravel(),
        ]
    )
    return np.clip(out, -OBS_BOUND, OBS_BOUND)
