"""Trial-contract environments: one episode is one trial.

``ILCScaraEnv`` is imported on first use, so linear-only work never loads pybullet.
"""

from typing import Any

from ilc_gym.envs.linear import ILCLinearEnv

__all__ = ["ILCLinearEnv", "ILCScaraEnv"]


def __getattr__(name: str) -> Any:
    if name == "ILCScaraEnv":
        from ilc_gym.envs.scara import ILCScaraEnv

        return ILCScaraEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
