"""Policy-free ILC agents: ``reset(reference, dt) -> command``, ``update(error) -> command``."""

from ilc_gym.agents.phase_lead import PhaseLeadILC, phase_lead_update

__all__ = ["PhaseLeadILC", "phase_lead_update"]
