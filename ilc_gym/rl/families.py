"""The built-in variation family of each base env: what ``variations="default"`` of the
schedule envs draws (:mod:`ilc_gym.rl.variations`, :mod:`ilc_gym.rl.arm_family`)."""

from __future__ import annotations

from collections.abc import Callable

from ilc_gym.rl.arm_family import Arm6Family
from ilc_gym.rl.variations import LinearTT3000Family, ScaraFamily, VariationFamily

__all__ = ["DEFAULT_FAMILIES", "default_family"]

DEFAULT_FAMILIES: dict[str, Callable[[], VariationFamily]] = {
    "ILCLinear-v0": LinearTT3000Family,
    "ILCScara-v0": ScaraFamily,
    "ILCArm6-v0": Arm6Family,
}
"""Base env id → its family's class (built with its defaults)."""


def default_family(base_env: str) -> VariationFamily | None:
    """The built-in family of ``base_env`` (None: the env id has none, no randomization)."""
    factory = DEFAULT_FAMILIES.get(base_env)
    return factory() if factory is not None else None
