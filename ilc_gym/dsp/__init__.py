"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""

from ilc_gym.dsp.inverse import inverse
from ilc_gym.dsp.noncausal import NoncausalFilter, as_filter
from ilc_gym.dsp.time_reversal import backward_lfilter, forward_backward

__all__ = ["NoncausalFilter", "as_filter", "backward_lfilter", "forward_backward", "inverse"]
