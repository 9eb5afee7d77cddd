"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""

from ilc_gym.dsp.lead import lead_shift
from ilc_gym.dsp.wavelet_packet import (
    INDEX_MEASURES,
    check_mode,
    check_wavelet,
    distribution_index,
    max_packet_level,
    packet_band_edges,
    packet_bands,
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
    "INDEX_MEASURES",
    "HammingSincBank",
    "check_mode",
    "check_wavelet",
    "check_window",
    "distribution_index",
    "hamming_sinc_kernel",
    "lead_shift",
    "max_packet_level",
    "packet_band_edges",
    "packet_bands",
    "windowed_filter",
    "zero_phase_filter",
    "zero_phase_response",
]
