"""Validation of agent parameters that may be given per joint (scalar or length-n array)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["joint_count", "per_joint_float", "per_joint_int"]


def _array(value: Any, name: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.size == 0):
        raise ValueError(
            f"{name} must be a scalar or a 1-D array with one value per joint, got {value!r}"
        )
    return arr


def per_joint_float(value: Any, name: str, *, positive: bool = True) -> np.ndarray:
    """``value`` as a float array (0-D or 1-D), every entry finite and > 0 (``positive``)."""
    arr = _array(value, name)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise ValueError(f"{name} must be a number or an array of numbers, got {value!r}")
    arr = arr.astype(float)
    ok = np.isfinite(arr) & ((arr > 0) if positive else np.ones(arr.shape, dtype=bool))
    if not np.all(ok):
        rule = "positive and finite" if positive else "finite"
        raise ValueError(f"{name} must be {rule}, got {value!r}")
    return arr


def per_joint_int(value: Any, name: str, *, minimum: int = 0, odd: bool = False) -> np.ndarray:
    """``value`` as an int array (0-D or 1-D), every entry an integer ≥ ``minimum`` (and odd)."""
    arr = _array(value, name)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name} must be an integer or an array of integers, got {value!r}")
    arr = arr.astype(int)
    if np.any(arr < minimum) or (odd and np.any(arr % 2 == 0)):
        rule = f"an odd integer >= {minimum}" if odd else f"an integer >= {minimum}"
        raise ValueError(f"{name} must be {rule}, got {value!r}")
    return arr


def joint_count(**params: np.ndarray) -> int | None:
    """The common length of the 1-D parameters (None when all are scalars); raises when the
    per-joint arrays disagree."""
    lengths = {name: arr.size for name, arr in params.items() if arr.ndim == 1}
    if len(set(lengths.values())) > 1:
        shown = ", ".join(f"{name} has {size}" for name, size in lengths.items())
        raise ValueError(f"per-joint parameters must have the same length: {shown}")
    return next(iter(lengths.values()), None)
