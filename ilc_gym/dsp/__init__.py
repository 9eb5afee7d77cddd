"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""

from ilc_gym.dsp.lead import lead_shift
from ilc_gym.dsp.window_sinc import (
    HammingSincBank,
    check_window,
    hamming_sinc_kernel,
    windowed_filter,
    zero_phase_filter,
    zero_phase_response,
)

__all__ = [
    "HammingSincBank",
    "check_window",
    "hamming_sinc_kernel",
    "lead_shift",
    "windowed_filter",
    "zero_phase_filter",
    "zero_phase_response",
]
