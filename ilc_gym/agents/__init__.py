"""Policy-free ILC agents: ``reset(reference, dt) -> command``, ``update(error) -> command``."""

from ilc_gym.agents.d_type import (
    ApproxDTypeILC,
    CutoffILC,
    DTypeILC,
    UnitGainDTypeILC,
    cutoff_update,
)
from ilc_gym.agents.phase_cancel import PhaseCancelILC
from ilc_gym.agents.phase_lead import PhaseLeadILC, phase_lead_update
from ilc_gym.agents.wavelet_tuning import WaveletTuningILC, region_cutoffs, wavelet_tuning_update

__all__ = [
    "ApproxDTypeILC",
    "CutoffILC",
    "DTypeILC",
    "PhaseCancelILC",
    "PhaseLeadILC",
    "UnitGainDTypeILC",
    "WaveletTuningILC",
    "cutoff_update",
    "phase_lead_update",
    "region_cutoffs",
    "wavelet_tuning_update",
]
