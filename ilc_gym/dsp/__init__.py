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
from ilc_gym.dsp.oustaloup import (
    OUSTALOUP_SCALINGS,
    oustaloup,
    oustaloup_discrete,
    oustaloup_frequencies,
)

__all__ = [
    "OUSTALOUP_SCALINGS",
    "allpass_filter",
    "allpass_response",
    "dft_filter",
    "dft_frequencies",
    "dft_lowpass",
    "dft_lowpass_response",
    "filter_backward",
    "filter_forward",
    "inverse",
    "oustaloup",
    "oustaloup_discrete",
    "oustaloup_frequencies",
    "sections",
]
