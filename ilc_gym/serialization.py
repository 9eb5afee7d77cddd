"""JSON for results: numpy values as plain numbers and lists."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["json_default"]


def json_default(value: Any) -> Any:
    """``json.dump(..., default=json_default)``: arrays as lists, numpy scalars as Python
    numbers, anything else as its ``repr``."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return repr(value)
