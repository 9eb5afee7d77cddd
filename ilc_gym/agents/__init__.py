"""Policy-free ILC agents: ``reset(reference, dt) -> command``, ``update(error) -> command``.

Every law is an :class:`ILCAgent` (:mod:`ilc_gym.agents.base`); the catalogue builds them by
name with their papers' defaults.
"""

from ilc_gym.agents.base import ILCAgent
from ilc_gym.agents.catalogue import CATALOGUE, agent_names, make_agent
from ilc_gym.agents.constrained_norm_optimal import ConstrainedNormOptimalILC
from ilc_gym.agents.d_type import (
    ApproxDTypeILC,
    CutoffILC,
    DTypeILC,
    UnitGainDTypeILC,
    cutoff_update,
)
from ilc_gym.agents.decreasing_gain import DecreasingGainILC
from ilc_gym.agents.gradient import GradientILC, gradient_update
from ilc_gym.agents.model_free import ModelFreeILC
from ilc_gym.agents.norm_optimal import NormOptimalILC, norm_optimal_update
from ilc_gym.agents.phase_cancel import PhaseCancelILC
from ilc_gym.agents.phase_lead import PhaseLeadILC, phase_lead_update
from ilc_gym.agents.ql_filter import QLFilterILC, ql_filter_update
from ilc_gym.agents.task import Task, task_from_env
from ilc_gym.agents.wavelet_tuning import WaveletTuningILC, region_cutoffs, wavelet_tuning_update

__all__ = [
    "CATALOGUE",
    "ApproxDTypeILC",
    "ConstrainedNormOptimalILC",
    "CutoffILC",
    "DTypeILC",
    "DecreasingGainILC",
    "GradientILC",
    "ILCAgent",
    "ModelFreeILC",
    "NormOptimalILC",
    "PhaseCancelILC",
    "PhaseLeadILC",
    "QLFilterILC",
    "Task",
    "UnitGainDTypeILC",
    "WaveletTuningILC",
    "agent_names",
    "cutoff_update",
    "gradient_update",
    "make_agent",
    "norm_optimal_update",
    "phase_lead_update",
    "ql_filter_update",
    "region_cutoffs",
    "task_from_env",
    "wavelet_tuning_update",
]

from ilc_gym.agents.persist import load_agent, save_agent

__all__ += ["load_agent", "save_agent"]
