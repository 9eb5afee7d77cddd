"""The agent catalogue: every learning law by name, built with its paper's defaults for a task.

``ilc-gym compare``, ``ilc-gym reproduce`` and the examples build agents through
:func:`make_agent`, so "the paper's defaults" are written down once, here.

A :class:`Task` describes what the defaults may depend on — the sampling period, the trial
length, the channels, which paper's set-up the env is, and (for model-based laws) a nominal
model per channel — without any access to the env itself (agents never import envs; the
caller builds the task, see :func:`ilc_gym.comparison.task_from_env`).

Defaults, per set-up:

- ``"paper-000"`` (paper 000's TT3000 joint loop: ``ILCLinear-v0`` with ``plant="tt3000"``,
  or ``ILCScara-v0`` whose shoulder loop is built to resemble eq. 12; dt = 0.01 s): gain
  γ = 1, lead l = 5 and the estimated learnable bandwidth f_b = 15 Hz of Experiment 1 (the
  robot's "actual learnable bandwidth"; eq. 12 itself gives 13.65 Hz), decomposition level 3.
- ``"paper-002"`` (paper 002's CRS465 joints, eq. 21, dt = 1 ms): Table 1's cutoffs and the
  gains of Sec. 5 for each joint.
- anything else (a user's model): the law's parameters are derived from the nominal model by
  the rule each entry documents (e.g. the lead that maximises the learnable bandwidth, and the
  cutoff at the upper edge of the learnable band, see :func:`band_edge`).

Parameter overrides (``--set agent.param=value``) are checked against the law's constructor
signature, so an unknown name is reported with the list of valid ones.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ilc_gym import analysis
from ilc_gym.agents.phase_lead import PhaseLeadILC

__all__ = [
    "CATALOGUE",
    "PAPER_000_BANDWIDTH_HZ",
    "PAPER_000_GAIN",
    "PAPER_000_LEAD",
    "AgentEntry",
    "Task",
    "agent_names",
    "band_edge",
    "best_lead",
    "build_agent",
    "check_overrides",
    "default_parameters",
    "make_agent",
]

PAPER_000_GAIN = 1.0
"""Paper 000 Sec. IV: learning gain γ = 1."""
PAPER_000_LEAD = 5
"""Paper 000 Sec. IV: lead-step l = 5 samples (at dt = 0.01 s)."""
PAPER_000_BANDWIDTH_HZ = 15.0
"""Paper 000 Experiment 1: f_b = 15 Hz, the TT3000's actual learnable bandwidth (found by
experiment; eq. 12 gives 13.65 Hz)."""

SETUPS = ("paper-000", "paper-002")


class Task:
    """What an agent's defaults may depend on: the trial and, lazily, a nominal plant model.

    Args:
        dt: sampling period, s.
        p: samples per trial.
        n: channels (joints).
        setup: ``"paper-000"``, ``"paper-002"`` or ``None`` (see the module docstring).
        plant_names: the named plant of each channel (e.g. ``"crs465-j5"``) or ``None``s.
        models: the nominal model of each channel (scipy/python-control models at ``dt``),
            or a callable returning them, called at most once and only if a law needs them
            (identifying a simulator's loop costs trials).
    """

    def __init__(
        self,
        dt: float,
        p: int,
        n: int,
        *,
        setup: str | None = None,
        plant_names: Sequence[str | None] | None = None,
        models: Sequence[Any] | Callable[[], Sequence[Any]] | None = None,
    ) -> None:
        if not (np.isscalar(dt) and np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        if setup is not None and setup not in SETUPS:
            raise ValueError(f"setup must be None or one of {SETUPS}, got {setup!r}")
        self.dt = float(dt)
        self.p = int(p)
        self.n = int(n)
        self.setup = setup
        names = [None] * self.n if plant_names is None else list(plant_names)
        if len(names) != self.n:
            raise ValueError(f"plant_names has {len(names)} entries for {self.n} channels")
        self.plant_names: tuple[str | None, ...] = tuple(names)
        self._models = models
        self._resolved: tuple[Any, ...] | None = None

    @property
    def models(self) -> tuple[Any, ...]:
        """The nominal model of every channel (resolved on first use)."""
        if self._resolved is None:
            if self._models is None:
                raise ValueError(
                    "this law needs a nominal model of the plant and the task has none; "
                    "give the model parameter explicitly"
                )
            models = self._models() if callable(self._models) else self._models
            models = tuple(models)
            if len(models) != self.n:
                raise ValueError(f"{len(models)} nominal models for {self.n} channels")
            self._resolved = models
        return self._resolved

    @property
    def crs465_joints(self) -> list[int]:
        """Paper 002's joint number (1..6) of every channel (``paper-002`` set-up only)."""
        joints = []
        for name in self.plant_names:
            match = re.fullmatch(r"crs465-j([1-6])", name or "")
            if match is None:
                raise ValueError(f"channel plant {name!r} is not a CRS465 joint")
            joints.append(int(match.group(1)))
        return joints

    @property
    def nyquist_hz(self) -> float:
        return 0.5 / self.dt

    def per_channel(self, values: Sequence[float]) -> float | np.ndarray:
        """A scalar when every channel has the same value, else the (n,) array."""
        arr = np.asarray(values, dtype=float)
        return float(arr[0]) if np.all(arr == arr[0]) else arr

    def __repr__(self) -> str:
        return (
            f"Task(dt={self.dt:g}, p={self.p}, n={self.n}, setup={self.setup!r}, "
            f"plant_names={self.plant_names!r})"
        )


def best_lead(model: Any, dt: float, *, gain: float = 1.0, max_lead: int = 50) -> tuple[int, float]:
    """(lead, learnable bandwidth in Hz) of the lead 0..``max_lead`` samples that maximises the
    learnable bandwidth of u_{j+1} = u_j + γ z^l e_j on ``model`` (paper 000 eq. 6)."""
    bands = [
        analysis.learnable_bandwidth(model, gain=gain, lead=lead, dt=dt, points=4001)
        for lead in range(max_lead + 1)
    ]
    lead = int(np.argmax(bands))
    return lead, float(bands[lead])


def band_edge(
    model: Any, agent: Any, dt: float, *, joint: int | None = None, points: int = 4001
) -> float:
    """Upper edge (Hz) of the learnable band of ``agent`` on ``model``: the first frequency
    above the minimum of |1 − L G| where |1 − L G| reaches 1 (the Nyquist frequency if it never
    does).

    This is paper 002's starting point for its cutoffs ("starting from the frequency points
    where |1 − ΓG_pΦ_c| = 1", Sec. 5) and, for laws that learn from DC (phase lead), it equals
    :func:`ilc_gym.analysis.learnable_bandwidth`. It also works for D-type laws, whose
    contraction is just above 1 at DC (they cannot learn DC) and dips below 1 above it.
    """
    dt = analysis.sampling_period(model, dt)
    f = np.linspace(0.0, 0.5 / dt, points)[1:]
    c = analysis.contraction(model, f, compensator=agent, dt=dt, joint=joint)
    lowest = int(np.argmin(c))
    above = np.flatnonzero(c[lowest:] >= 1.0)
    if above.size == 0:
        return float(0.5 / dt)
    i = lowest + int(above[0])
    if i == 0:
        return float(f[0])
    # linear interpolation of the crossing between grid points
    frac = (1.0 - c[i - 1]) / (c[i] - c[i - 1])
    return float(f[i - 1] + frac * (f[i] - f[i - 1]))


@dataclass(frozen=True)
class AgentEntry:
    """One catalogue entry.

    Attributes:
        name: the CLI name (``--agents``, ``--set name.param=…``).
        factory: the law's class; its constructor's keyword names are the valid parameters.
        summary: one line naming the law, its paper and equation.
        defaults: ``defaults(task) -> dict`` of constructor arguments for a task.
    """

    name: str
    factory: type
    summary: str
    defaults: Callable[[Task], dict[str, Any]]

    @property
    def parameters(self) -> list[str]:
        """The constructor's parameter names, in order."""
        return [
            name
            for name, par in inspect.signature(self.factory.__init__).parameters.items()
            if name != "self" and par.kind not in (par.VAR_POSITIONAL, par.VAR_KEYWORD)
        ]


def _phase_lead_defaults(task: Task) -> dict[str, Any]:
    """Paper 000: γ = 1, l = 5, cutoff f_b = 15 Hz. Elsewhere: γ = 1, per channel the lead that
    maximises the learnable bandwidth on the nominal model and the cutoff at that bandwidth."""
    if task.setup == "paper-000":
        return {"gain": PAPER_000_GAIN, "lead": PAPER_000_LEAD, "cutoff_hz": PAPER_000_BANDWIDTH_HZ}
    leads, bands = zip(
        *(best_lead(m, task.dt, gain=PAPER_000_GAIN) for m in task.models), strict=True
    )
    return {
        "gain": PAPER_000_GAIN,
        "lead": int(leads[0]) if len(set(leads)) == 1 else np.array(leads),
        "cutoff_hz": task.per_channel(bands),
    }


CATALOGUE: dict[str, AgentEntry] = {
    entry.name: entry
    for entry in (
        AgentEntry(
            "phase-lead",
            PhaseLeadILC,
            "conventional phase-lead ILC with a fixed zero-phase window filter (paper 000 eq. 10)",
            _phase_lead_defaults,
        ),
    )
}


def agent_names() -> list[str]:
    """The catalogue's agent names, in catalogue order."""
    return list(CATALOGUE)


def _entry(name: str) -> AgentEntry:
    try:
        return CATALOGUE[name]
    except KeyError:
        raise ValueError(f"unknown agent {name!r}; known agents: {', '.join(CATALOGUE)}") from None


def check_overrides(name: str, overrides: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` naming the valid parameters if ``overrides`` has an unknown one."""
    entry = _entry(name)
    unknown = [key for key in overrides if key not in entry.parameters]
    if unknown:
        raise ValueError(
            f"unknown parameter {unknown[0]!r} for agent {name!r}; "
            f"its parameters: {', '.join(entry.parameters)}"
        )


def default_parameters(
    name: str, task: Task, overrides: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The constructor arguments of agent ``name`` on ``task``: its defaults, then
    ``overrides`` (checked against the constructor signature)."""
    overrides = dict(overrides or {})
    check_overrides(name, overrides)
    params = _entry(name).defaults(task)
    params.update(overrides)
    return params


def make_agent(name: str, task: Task, overrides: Mapping[str, Any] | None = None) -> Any:
    """A fresh agent ``name`` with its defaults for ``task`` and ``overrides`` applied.

    Raises ``ValueError`` for an unknown agent, an unknown parameter, or a value the law
    rejects (the law's own message).
    """
    return build_agent(name, default_parameters(name, task, overrides))


def build_agent(name: str, parameters: Mapping[str, Any]) -> Any:
    """A fresh agent ``name`` from its full constructor arguments (as
    :func:`default_parameters` gives them)."""
    return _entry(name).factory(**parameters)
