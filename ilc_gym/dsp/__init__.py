"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""

from ilc_gym.dsp.inverse import inverse
from ilc_gym.dsp.lead import lead_shift
from ilc_gym.dsp.noncausal import NoncausalFilter, as_filter
from ilc_gym.dsp.time_reversal import backward_lfilter, forward_backward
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
    "NoncausalFilter",
    "as_filter",
    "backward_lfilter",
    "check_window",
    "forward_backward",
    "hamming_sinc_kernel",
    "inverse",
    "lead_shift",
    "windowed_filter",
    "zero_phase_filter",
    "zero_phase_response",
]
