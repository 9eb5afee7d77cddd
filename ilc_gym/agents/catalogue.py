"""The agent catalogue: every learning law by name, built with its paper's defaults for a task.

``ilc-gym compare``, ``ilc-gym reproduce`` and the examples build agents through
:func:`make_agent`, so "the paper's defaults" are applied in one place, here; the rules live in
:mod:`ilc_gym.agents.design` and the papers' numbers in :mod:`ilc_gym.papers`.

A :class:`~ilc_gym.agents.task.Task` describes what the defaults may depend on — the sampling
period, the trial length, the channels, which paper's set-up the env is, and (for model-based
laws) a nominal model per channel — without any access to the env itself (agents never import
envs; :func:`ilc_gym.agents.task.task_from_env` asks the env for it).

Agents: ``phase-lead`` (paper 000 eq. 10), ``wavelet-tuning`` (paper 000 Sec. III-A),
``d-type`` (paper 002 eq. 9), ``approx-d-type`` (eq. 23), ``unit-gain-d-type`` (eq. 14),
``phase-cancel`` (Remark 3), ``ql-filter``, ``norm-optimal``, ``gradient``,
``constrained-norm-optimal`` and ``model-free`` (the field's laws), and ``decreasing-gain``
(one of the phase-lead / D-type laws with the stochastic-approximation gain
γ_j = γ₀/(1 + (j − 1)/k₀), :mod:`ilc_gym.agents.decreasing_gain`); each entry's defaults
function documents its rule.

Parameter overrides (``--set agent.param=value``) are checked against the law's constructor
signature, so an unknown name is reported with the list of valid ones.

Names with a registered prefix (:func:`register_resolver`) are resolved by the package that
registered it, so the catalogue never imports it: ``rl:<model folder>`` (a learned schedule,
:class:`ilc_gym.rl.PolicyAgent`) once :mod:`ilc_gym.rl` is imported.

**Your own laws.** An installed package lists its laws in the entry-point group
:data:`ENTRY_POINT_GROUP` (``ilc_gym.agents``; ``name = "mypkg.laws:MyILC"`` in its
``[project.entry-points."ilc_gym.agents"]``): each name is then an agent everywhere
(``compare``, ``sweep``, ``bench``), loaded the first time it is asked for. A law on the command
line, ``--agents mypkg.laws:MyILC``, is imported by :func:`register_law` — the user's own code,
asked for by the user; a name in a file (a sweep spec) is never imported. The object named is an
:class:`ILCAgent` subclass (its defaults on a task: its class method ``catalogue_defaults(task)``
if it has one, else its constructor's) or an :class:`AgentEntry`.
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import numpy as np

from ilc_gym.agents import design
from ilc_gym.agents.base import ILCAgent
from ilc_gym.agents.constrained_norm_optimal import ConstrainedNormOptimalILC
from ilc_gym.agents.d_type import ApproxDTypeILC, DTypeILC, UnitGainDTypeILC
from ilc_gym.agents.decreasing_gain import FALLBACK_K0, WRAPPABLE_LAWS, DecreasingGainILC
from ilc_gym.agents.gradient import GradientILC
from ilc_gym.agents.model_free import ModelFreeILC
from ilc_gym.agents.norm_optimal import NormOptimalILC
from ilc_gym.agents.phase_cancel import PhaseCancelILC
from ilc_gym.agents.phase_lead import PhaseLeadILC
from ilc_gym.agents.ql_filter import QLFilterILC
from ilc_gym.agents.task import Task
from ilc_gym.agents.wavelet_tuning import WaveletTuningILC

__all__ = [
    "CATALOGUE",
    "ENTRY_POINT_GROUP",
    "LAW_CLASSES",
    "AgentEntry",
    "agent_names",
    "build_agent",
    "check_overrides",
    "default_parameters",
    "installed_laws",
    "make_agent",
    "register_law",
    "register_resolver",
    "user_laws",
]


@dataclass(frozen=True)
class AgentEntry:
    """One catalogue entry.

    Attributes:
        name: the CLI name (``--agents``, ``--set name.param=…``).
        factory: the law's class (or a classmethod building one, e.g.
            ``QLFilterILC.from_model``); its signature's names are the valid parameters.
        summary: one line naming the law, its paper and equation.
        defaults: ``defaults(task) -> dict`` of constructor arguments for a task.
        complete: ``complete(task, params) -> dict`` for defaults that depend on other
            parameters' values (a wrapper's base law): called with every parameter after the
            defaults and the overrides, its result updates them (``None``: no such defaults).
    """

    name: str
    factory: Callable[..., Any]
    summary: str
    defaults: Callable[[Task], dict[str, Any]]
    complete: Callable[[Task, dict[str, Any]], dict[str, Any]] | None = None

    @property
    def parameters(self) -> list[str]:
        """The constructor's parameter names, in order."""
        return [
            name
            for name, par in inspect.signature(self.factory).parameters.items()
            if par.kind not in (par.VAR_POSITIONAL, par.VAR_KEYWORD)
        ]


LAW_CLASSES: tuple[type, ...] = (
    PhaseLeadILC,
    WaveletTuningILC,
    DTypeILC,
    ApproxDTypeILC,
    UnitGainDTypeILC,
    PhaseCancelILC,
    QLFilterILC,
    NormOptimalILC,
    GradientILC,
    ConstrainedNormOptimalILC,
    ModelFreeILC,
    DecreasingGainILC,
)
"""Every law class of ilc-gym (what an agent file, :mod:`ilc_gym.agents.persist`, may name)."""


def _decreasing_gain_defaults(task: Task) -> dict[str, Any]:
    """The base law's catalogue parameters for the task (``law``, default phase-lead) and
    k₀ by the designer's rule on the task's nominal model: the trials the base law needs,
    noise-free, to come within a factor 2 of its lowest error (``k0="auto"``), or
    :data:`~ilc_gym.agents.decreasing_gain.FALLBACK_K0` = 20 trials without a model."""
    return {}


def _decreasing_gain_parameters(task: Task, params: dict[str, Any]) -> dict[str, Any]:
    """``decreasing-gain``: the base law ``law``'s catalogue parameters for the task, with the
    ``law_parameters`` given applied to them; for ``k0="auto"`` the task's nominal models (the
    rule of :func:`ilc_gym.agents.decreasing_gain.design_k0` runs at ``reset``), or, when the
    task has none, ``k0`` = :data:`~ilc_gym.agents.decreasing_gain.FALLBACK_K0` trials."""
    law = params["law"]
    if not isinstance(law, str) or law not in WRAPPABLE_LAWS:
        raise ValueError(f"law must be one of {sorted(WRAPPABLE_LAWS)}, got {law!r}")
    given = params.get("law_parameters") or {}
    if not isinstance(given, Mapping):
        raise ValueError(f"law_parameters must be a dict of {law}'s arguments, got {given!r}")
    out: dict[str, Any] = {"law_parameters": default_parameters(law, task, given)}
    if params.get("k0") == "auto" and params.get("model") is None:
        try:
            out["model"] = list(task.models)
        except ValueError:  # no nominal model: the documented fixed k0
            out["k0"] = FALLBACK_K0
    return out


CATALOGUE: dict[str, AgentEntry] = {
    entry.name: entry
    for entry in (
        AgentEntry(
            "phase-lead",
            PhaseLeadILC,
            "conventional phase-lead ILC with a fixed zero-phase window filter (paper 000 eq. 10)",
            design.phase_lead_defaults,
        ),
        AgentEntry(
            "wavelet-tuning",
            WaveletTuningILC,
            "wavelet-packet cutoff-frequency tuning ILC (paper 000 Sec. III-A)",
            design.wavelet_defaults,
        ),
        AgentEntry(
            "d-type",
            DTypeILC,
            "Arimoto's D-type ILC with a DFT cutoff on the input (paper 002 eq. 9)",
            design.d_family_defaults("d-type", DTypeILC),
        ),
        AgentEntry(
            "approx-d-type",
            ApproxDTypeILC,
            "approximate D-type ILC, Oustaloup s^1 (paper 002 eq. 23)",
            design.d_family_defaults("approx-d-type", ApproxDTypeILC),
        ),
        AgentEntry(
            "unit-gain-d-type",
            UnitGainDTypeILC,
            "unit-gain (all-pass) D-type ILC, s^0.5 forward, 1/s^0.5 backward (paper 002 eq. 14)",
            design.d_family_defaults("unit-gain-d-type", UnitGainDTypeILC),
        ),
        AgentEntry(
            "phase-cancel",
            PhaseCancelILC,
            "unit-gain phase cancellation with a plant model (paper 002 Remark 3)",
            design.phase_cancel_defaults,
        ),
        AgentEntry(
            "ql-filter",
            QLFilterILC.from_model,
            "Q/L-filter ILC, L = gain x model inverse, zero-phase Butterworth Q",
            design.ql_filter_defaults,
        ),
        AgentEntry(
            "norm-optimal",
            NormOptimalILC,
            "norm-optimal ILC, min |e|^2 + rho |a|^2 + lam |a - a_prev|^2 (Norrlof)",
            design.norm_optimal_defaults,
        ),
        AgentEntry(
            "gradient",
            GradientILC,
            "steepest-descent ILC with the adjoint (time-reversed) model",
            design.gradient_defaults,
        ),
        AgentEntry(
            "constrained-norm-optimal",
            ConstrainedNormOptimalILC,
            "norm-optimal ILC as a QP with bounds on u, its rate and the output (OSQP)",
            design.constrained_norm_optimal_defaults,
        ),
        AgentEntry(
            "model-free",
            ModelFreeILC,
            "gradient ILC with the adjoint measured by time-reversed probe trials",
            design.model_free_defaults,
        ),
        AgentEntry(
            "decreasing-gain",
            DecreasingGainILC,
            "a base law with the decreasing gain g0/(1 + (j-1)/k0) (stochastic approximation)",
            _decreasing_gain_defaults,
            _decreasing_gain_parameters,
        ),
    )
}


def agent_names() -> list[str]:
    """The catalogue's agent names, in catalogue order."""
    return list(CATALOGUE)


_RESOLVERS: dict[str, Callable[[str], AgentEntry]] = {}
_RESOLVED: dict[str, AgentEntry] = {}
_LAZY_PREFIXES = {"rl:": "ilc_gym.rl.policy_agent"}
"""Prefixes whose resolver a module of ilc-gym registers on import: a name with such a prefix
imports that module first (this table names every one; the agents package itself imports
none of them)."""


ENTRY_POINT_GROUP = "ilc_gym.agents"
"""The entry-point group an installed package lists its laws in (module docstring)."""
_USER_LAWS: list[str] = []
"""The ``module:Class`` laws :func:`register_law` imported, in order (the executor registers
them again in its worker processes)."""
_LAW_SPEC = re.compile(r"[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_][\w]*")


def _law_entry(name: str, law: Any) -> AgentEntry:
    """The :class:`AgentEntry` of a user's law object: an entry as it is, or an
    :class:`ILCAgent` subclass with its ``catalogue_defaults(task)`` (default: none)."""
    if isinstance(law, AgentEntry):
        return law
    if not (isinstance(law, type) and issubclass(law, ILCAgent)):
        raise ValueError(f"{name!r} is a {type(law).__name__}, not an ILCAgent law")
    summary = (inspect.getdoc(law) or law.__name__).splitlines()[0]
    rule = getattr(law, "catalogue_defaults", None)

    def defaults(task: Task) -> dict[str, Any]:
        return {} if rule is None else dict(rule(task))

    defaults.__doc__ = "The law's catalogue_defaults(task)." if rule else "Its constructor's."
    return AgentEntry(name, law, summary, defaults)


def register_law(spec: str) -> str:
    """Import the user's law ``"package.module:Class"`` (the command line's ``--agents``) and
    make ``spec`` an agent name; ``ValueError`` for a malformed spec, a module that cannot be
    imported or an object that is not a law. Returns ``spec``."""
    if not _LAW_SPEC.fullmatch(spec):
        raise ValueError(f"a law must be given as package.module:Class, got {spec!r}")
    module, _, attribute = spec.partition(":")
    try:
        law = getattr(importlib.import_module(module), attribute)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot load the law {spec!r}: {exc}") from None
    _RESOLVED[spec] = _law_entry(spec, law)
    if spec not in _USER_LAWS:
        _USER_LAWS.append(spec)
    return spec


def user_laws() -> list[str]:
    """The laws :func:`register_law` registered in this process, in order."""
    return list(_USER_LAWS)


def installed_laws() -> list[str]:
    """The agent names installed packages list under :data:`ENTRY_POINT_GROUP`, sorted."""
    return sorted({ep.name for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)})


def _installed_entry(name: str) -> AgentEntry | None:
    for point in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if point.name == name:
            try:
                law = point.load()
            except Exception as exc:  # the package's own import error, named
                raise ValueError(
                    f"cannot load the installed law {name!r} ({point.value}): {exc}"
                ) from None
            return _law_entry(name, law)
    return None


def register_resolver(prefix: str, resolve: Callable[[str], AgentEntry]) -> None:
    """Resolve every agent name starting with ``prefix`` (e.g. ``"rl:"``) by
    ``resolve(name) -> AgentEntry`` (called once per name; it raises ``ValueError`` for a name
    it cannot resolve). Registering a prefix again replaces its resolver."""
    if not isinstance(prefix, str) or not prefix.endswith(":") or len(prefix) < 2:
        raise ValueError(f"prefix must be a non-empty string ending in ':', got {prefix!r}")
    _RESOLVERS[prefix] = resolve
    for name in [n for n in _RESOLVED if n.startswith(prefix)]:
        del _RESOLVED[name]


def _entry(name: str) -> AgentEntry:
    if name in CATALOGUE:
        return CATALOGUE[name]
    if name in _RESOLVED:
        return _RESOLVED[name]
    for prefix, module in _LAZY_PREFIXES.items():
        if name.startswith(prefix) and prefix not in _RESOLVERS:
            importlib.import_module(module)  # registers its resolver
    for prefix, resolve in _RESOLVERS.items():
        if name.startswith(prefix):
            entry = resolve(name)
            _RESOLVED[name] = entry
            return entry
    installed = _installed_entry(name)
    if installed is not None:
        _RESOLVED[name] = installed
        return installed
    hint = " (a law of your own: --agents package.module:Class)" if ":" in name else ""
    known = ", ".join([*CATALOGUE, *installed_laws()])
    raise ValueError(f"unknown agent {name!r}{hint}; known agents: {known}")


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
    """Every constructor argument of agent ``name`` on ``task``: the signature's defaults, then
    the catalogue's defaults for the task, then ``overrides`` (checked against the
    signature)."""
    overrides = dict(overrides or {})
    check_overrides(name, overrides)
    entry = _entry(name)
    params = {
        key: par.default
        for key, par in inspect.signature(entry.factory).parameters.items()
        if par.default is not par.empty
    }
    defaults = entry.defaults(task)
    _check_bands(name, entry, task, {k: v for k, v in defaults.items() if k not in overrides})
    params.update(defaults)
    params.update(overrides)
    if entry.complete is not None:
        params.update(entry.complete(task, params))
    return params


def _check_bands(name: str, entry: AgentEntry, task: Task, defaults: dict[str, Any]) -> None:
    """A default band (``*_hz``) of 0 Hz means the rule found no learnable band on the
    task's plant: say so, with the plant, the law and the rule, rather than letting the law
    reject a parameter the user never set."""
    for key, value in defaults.items():
        if not key.endswith("_hz") or isinstance(value, tuple):
            continue
        bands = np.atleast_1d(np.asarray(value, dtype=float))
        empty = np.flatnonzero(~(bands > 0))
        if empty.size:
            names = list(task.plant_names)
            channel = int(empty[0])
            plant = (
                f"plant {names[channel]!r}" if names[channel] else f"the model of channel {channel}"
            )
            rule = " ".join((entry.defaults.__doc__ or "").split())
            raise ValueError(
                f"agent {name!r} has no default {key} on {plant}: its rule finds no "
                f"learnable band there ({key} = {bands[channel]:g} Hz). Rule: {rule} "
                f"Set it with --set {name}.{key}=VALUE (or choose another law)"
            )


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
