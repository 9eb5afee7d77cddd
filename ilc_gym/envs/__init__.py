"""Trial-contract environments: one episode is one trial."""

from ilc_gym.envs.linear import ILCLinearEnv

__all__ = ["ILCLinearEnv"]
