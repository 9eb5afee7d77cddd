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

__all__ = ["TRAINING_LIBRARIES", "compare_training", "library_versions", "policy_digest"]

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


def compare_training(new: str, shipped: str) -> str:
    """One line saying whether the training folder ``new`` holds the very policy of the
    training folder ``shipped`` (their ``train.json``'s ``policy_sha256``), and, when not,
    which library versions differ."""
    import json
    from pathlib import Path

    def summary(folder: str) -> dict[str, Any]:
        path = Path(folder) / "train.json"
        return json.loads(path.read_text()) if path.is_file() else {}

    ours, theirs = summary(new), summary(shipped)
    digest = ours.get("policy_sha256")
    if digest is None:
        return f"{new}: no trained policy (train.json without policy_sha256)"
    if digest == theirs.get("policy_sha256"):
        return f"{new}: the same policy as {shipped} (sha256 {digest[:16]}…)"
    ours_v, theirs_v = ours.get("versions") or {}, theirs.get("versions") or {}
    changed = {k: (theirs_v.get(k), v) for k, v in ours_v.items() if theirs_v.get(k) != v}
    why = f"library versions (shipped, here): {changed}" if changed else "same library versions"
    return f"{new}: a DIFFERENT policy from {shipped} ({why})"


if __name__ == "__main__":  # python -m ilc_gym.rl.digest NEW_FOLDER SHIPPED_FOLDER
    import sys

    if len(sys.argv) != 3:
        sys.stderr.write("usage: python -m ilc_gym.rl.digest NEW_FOLDER SHIPPED_FOLDER\n")
        raise SystemExit(2)
    print(compare_training(sys.argv[1], sys.argv[2]))
