"""The policies shipped inside the package, found by name.

``ilc_gym/rl/models/<name>/`` holds each shipped policy as a training folder of
``ilc-gym train`` (``model.zip``, ``config.json``, ``train.json``) with its held-out evaluation
(``summary.csv``, ``summary.json``, ``evaluation.txt``); ``make models`` rebuilds them. A model
spec (``ilc-gym evaluate --model SPEC``, the agent name ``rl:SPEC``, :class:`PolicyAgent`) is
a path when one exists there, else the name of a shipped policy.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["locate", "shipped_dir", "shipped_models"]


def shipped_dir() -> Path:
    """The folder of the shipped policies inside the installed package."""
    return Path(str(resources.files("ilc_gym.rl") / "models"))


def shipped_models() -> list[str]:
    """The names of the shipped policies (``arm6-ppo``, ``linear-ppo``, ``scara-ppo``), sorted."""
    folder = shipped_dir()
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / "model.zip").is_file())


def locate(spec: str | Path) -> Path:
    """The path a model spec names: ``spec`` itself when it exists, else the shipped policy
    of that name (``linear-ppo`` → ``<package>/rl/models/linear-ppo``).

    Raises ``FileNotFoundError`` naming the shipped policies when it is neither.
    """
    path = Path(spec)
    if path.exists():
        return path
    name = str(spec)
    if name in shipped_models():
        return shipped_dir() / name
    names = ", ".join(shipped_models()) or "none"
    raise FileNotFoundError(
        f"{spec}: no such model file or training folder, and no shipped policy of that name "
        f"(shipped: {names})"
    )
