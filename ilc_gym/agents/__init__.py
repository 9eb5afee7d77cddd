"""Policy-free ILC agents: ``reset(reference, dt) -> command``, ``update(error) -> command``."""

from ilc_gym.agents.gradient import GradientILC, gradient_update
from ilc_gym.agents.norm_optimal import NormOptimalILC, norm_optimal_update
from ilc_gym.agents.phase_lead import PhaseLeadILC, phase_lead_update
from ilc_gym.agents.ql_filter import QLFilterILC, ql_filter_update

__all__ = [
    "GradientILC",
    "NormOptimalILC",
    "PhaseLeadILC",
    "QLFilterILC",
    "gradient_update",
    "norm_optimal_update",
    "phase_lead_update",
    "ql_filter_update",
]
