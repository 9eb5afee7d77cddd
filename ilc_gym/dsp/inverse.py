"""The exact non-causal inverse of a discrete SISO model, as an ILC learning filter.

Write the model as G(z) = z^−d·B′(z⁻¹)/A(z⁻¹), d its relative degree (the leading zeros of its
lfilter numerator b) and b′₀ ≠ 0. Its inverse is

    G⁻¹(z) = γ · z^d · A(z⁻¹)/B′(z⁻¹),

the output advanced by d samples, then the causal filter A/B′ (γ = ``gain``).

Minimum-phase models (all zeros strictly inside the unit circle): A/B′ is stable and the
inverse is exact on every finite trial: with zero initial states, G applied to inverse(r)
equals γ·r at samples d … p−1 (the first d output samples of G do not depend on the input,
and the last d input samples of the inverse, which would need the reference beyond the trial,
are zero).

Non-minimum-phase zeros β (|β| > 1): a stable *causal* inverse does not exist (1/(1 − βz⁻¹) is
unstable forwards in time). With ``unstable_zeros="anticausal"`` (default) each such factor is
inverted anti-causally instead,

    1/(1 − βz⁻¹) = −β⁻¹·z · 1/(1 − z/β),

one more sample of advance and a first-order filter run backwards in time, stable because
|1/β| < 1. The result is the stable two-sided inverse of G: G·G⁻¹ = 1 at every frequency and
on the bi-infinite time axis. On a finite trial the part of the inverse's response that would
act before t = 0 is cut off, so G applied to inverse(r) differs from γ·r by a transient at the
start of the trial, which decays like the model's own free response (its poles); after it the
inverse is exact to rounding, up to the end of the trial. The transient vanishes when r is zero
over the first samples (longer than the anti-causal response, ~ 1/ln|β| samples).
``unstable_zeros="raise"`` refuses such models with a ``ValueError`` instead. Zeros on the unit
circle (|β| = 1 within 1e-8) have no stable inverse either way and always raise.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ilc_gym.dsp.noncausal import NoncausalFilter, as_filter

__all__ = ["inverse"]

_UNSTABLE_ZEROS = ("anticausal", "raise")
_UNIT_CIRCLE_TOL = 1e-8


def inverse(model: Any, gain: float = 1.0, unstable_zeros: str = "anticausal") -> NoncausalFilter:
    """γ·G⁻¹ of the discrete SISO model ``model`` as a :class:`NoncausalFilter`.

    Args:
        model: anything :func:`ilc_gym.dsp.as_filter` accepts that is a causal model (a scipy
            ``dlti``, a discrete python-control model, lfilter ``(b, a)``, a
            ``plants.DiscreteModel``); continuous models must be discretized first.
        gain: γ, finite and non-zero (a learning gain when the inverse is the ILC's L).
        unstable_zeros: ``"anticausal"`` (invert zeros outside the unit circle backwards in
            time, see the module docstring) or ``"raise"``.

    Returns:
        The inverse, with ``lead`` = relative degree + number of zeros outside the unit circle,
        the causal part A/B′_stable and the anti-causal part 1/C(z) of the unstable zeros.
    """
    if not (np.isscalar(gain) and np.isfinite(gain) and gain != 0):
        raise ValueError(f"gain must be a finite non-zero number, got {gain!r}")
    if unstable_zeros not in _UNSTABLE_ZEROS:
        raise ValueError(f"unstable_zeros must be one of {_UNSTABLE_ZEROS}, got {unstable_zeros!r}")
    filt = as_filter(model)
    if not filt.is_causal:
        raise ValueError("inverse: the model must be causal (no lead, no anti-causal part)")
    nonzero = np.flatnonzero(filt.b)
    if nonzero.size == 0:
        raise ValueError("inverse: the model is identically zero")
    d = int(nonzero[0]) - filt.lead  # relative degree: leading zeros of b plus any delay
    tail = filt.b[d:]  # B'(z^-1): tail[0] != 0
    zeros = np.roots(tail)
    if np.any(np.abs(np.abs(zeros) - 1.0) <= _UNIT_CIRCLE_TOL):
        raise ValueError(
            f"inverse: the model has zeros on the unit circle ({_fmt(zeros)}); no stable inverse "
            "exists"
        )
    unstable = zeros[np.abs(zeros) > 1.0]
    if unstable.size == 0:
        return NoncausalFilter(b=gain * filt.a / tail[0], a=tail / tail[0], lead=d, dt=filt.dt)
    if unstable_zeros == "raise":
        raise ValueError(
            f"inverse: the model is non-minimum phase (zeros {_fmt(unstable)} outside the unit "
            "circle); a stable causal inverse does not exist. Use unstable_zeros='anticausal' "
            "for the stable non-causal inverse"
        )
    stable = zeros[np.abs(zeros) <= 1.0]
    scale = tail[0] * np.real(np.prod(-unstable))
    return NoncausalFilter(
        b=gain * filt.a / scale,
        a=np.real(np.poly(stable)),
        lead=d + unstable.size,
        anticausal=np.real(np.poly(1.0 / unstable)),
        dt=filt.dt,
    )


def _fmt(values: np.ndarray) -> str:
    return ", ".join(f"{v:.6g}" for v in np.sort_complex(values))
