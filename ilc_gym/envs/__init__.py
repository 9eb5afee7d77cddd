"""Trial-contract environments: one episode is one trial."""

from ilc_gym.envs.linear import ILCLinearEnv
from ilc_gym.envs.scara import ILCScaraEnv

__all__ = ["ILCLinearEnv", "ILCScaraEnv"]
