"""A trained policy's fingerprint: what makes "the same model" checkable.

:func:`policy_digest` is the SHA-256 of the policy's tensors — every entry of
``model.policy.state_dict()`` in name order, each as its name, dtype, shape and the bytes of
its values (C order, little-endian as torch stores them on this machine) — so two models
digest alike exactly when every weight is bit-identical, whatever the zip file around them
(stable-baselines3's ``model.zip`` also holds pickled objects and metadata, which differ
between equal runs). ``ilc-gym train`` writes it into ``train.json`` (``policy_sha256``),
beside :func:`library_versions`, the versions a rebuild must match: a seeded run gives the same
weights only with the same torch, stable-baselines3, numpy and gymnasium.
"""

from __future__ import annotations

import hashlib
import platform
from importlib import metadata
from typing import Any

__all__ = ["TRAINING_LIBRARIES", "library_versions", "policy_digest"]

TRAINING_LIBRARIES = ("torch", "stable_baselines3", "numpy", "gymnasium", "scipy", "PyWavelets")
"""The libraries a trained policy's weights depend on (besides this package's own code)."""


def policy_digest(model: Any) -> str:
    """SHA-256 (hex) of ``model.policy``'s tensors (module docstring)."""
    digest = hashlib.sha256()
    state = model.policy.state_dict()
    for name in sorted(state):
        tensor = state[name].detach().cpu().contiguous()
        digest.update(name.encode())
        digest.update(str(tensor.dtype).encode())
        digest.update(str(tuple(tensor.shape)).encode())
        digest.update(tensor.numpy().tobytes())
    return digest.hexdigest()


def library_versions() -> dict[str, str]:
    """The installed versions of :data:`TRAINING_LIBRARIES` and Python's."""
    versions = {"python": platform.python_version()}
    for name in TRAINING_LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions
