"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""

from ilc_gym.dsp.allpass import (
    allpass_filter,
    allpass_response,
    filter_backward,
    filter_forward,
    inverse,
    sections,
)
from ilc_gym.dsp.dft import dft_filter, dft_frequencies, dft_lowpass, dft_lowpass_response
from ilc_gym.dsp.lead import lead_shift
from ilc_gym.dsp.oustaloup import (
    OUSTALOUP_SCALINGS,
    oustaloup,
    oustaloup_discrete,
    oustaloup_frequencies,
)
from ilc_gym.dsp.window_sinc import (
    HammingSincBank,
    check_window,
    hamming_sinc_kernel,
    windowed_filter,
    zero_phase_filter,
    zero_phase_response,
)

__all__ = [
    "OUSTALOUP_SCALINGS",
    "HammingSincBank",
    "allpass_filter",
    "allpass_response",
    "check_window",
    "dft_filter",
    "dft_frequencies",
    "dft_lowpass",
    "dft_lowpass_response",
    "filter_backward",
    "filter_forward",
    "hamming_sinc_kernel",
    "inverse",
    "lead_shift",
    "oustaloup",
    "oustaloup_discrete",
    "oustaloup_frequencies",
    "sections",
    "windowed_filter",
    "zero_phase_filter",
    "zero_phase_response",
]
