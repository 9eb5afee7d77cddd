"""Scoring a learned schedule against hand-designed laws on held-out variations.

Every method runs the same campaigns: for each held-out variation i
(:func:`ilc_gym.rl.variations.held_out`, the ``"test"`` split: references and plant draws
training never saw) the base env is built for that variation and seeded with the same base
seed, so every method sees the same plant, reference and measurement-noise sequence. Methods:

- ``"learned"``: the policy's deterministic action in the schedule env;
- ``"zero"`` (residual action map only): the zero action, the residual policy at rest, which
  is the catalogue law the schedule env wraps: its row must equal that law's row (phase-lead's
  by default), a built-in fairness check;
- ``"random"``: uniform random actions in [−1, 1] (a seeded generator);
- ``"theory"`` (``include_theory``): stochastic-approximation ILC's decreasing gain on the
  env's own law, the catalogue's ``decreasing-gain`` law (γ_j = γ₀/(1 + (j − 1)/k₀),
  :class:`ilc_gym.agents.DecreasingGainILC`) wrapping the schedule env's ``law_name`` with its
  ``law_parameters`` (the residual map's zero action is exactly that law; with the absolute
  map, the law's catalogue parameters) and k₀ by the designer's rule on the designer task's
  nominal model, run on the base env like the fixed laws;
- the hand-designed laws (:data:`BASELINES`), fixed through the campaign and run by
  :func:`ilc_gym.run_campaign` on the base env, built by the agent catalogue with its paper
  defaults for the family's set-up (:func:`hand_designed_agents`; the same agents as
  ``ilc-gym compare``): ``"phase-lead"`` (paper 000's conventional ILC, γ = 1, l = 5,
  f_c = f_b = 15 Hz of paper 000 Experiment 1), ``"wavelet-tuning"`` (paper 000's cutoff
  tuning, the same γ, l, f_b, M = 3) and ``"unit-gain-d-type"`` (paper 002's all-pass law,
  Γ = 0.5, cutoff at the edge of its learnable band on the family's nominal model).

Each campaign is scored by :func:`ilc_gym.metrics.campaign_score` (the schedule env's return), so
all methods are judged by one rule, including its divergence cut-off.

:meth:`Evaluation.comparisons` names the best fixed law (the highest mean score among the
hand-designed fixed rows, the ``zero`` row counting as the env's law) and gives the learned
schedule's paired difference ± SE against it and against ``theory``; ``ilc-gym evaluate`` prints
it under the table and ``summary.json`` stores it (``comparisons``).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ilc_gym.agents import catalogue
from ilc_gym.agents.task import Task, task_from_env
from ilc_gym.campaign import Agent
from ilc_gym.metrics import campaign_levels
from ilc_gym.plotting import plot_relative_rms, plot_schedule
from ilc_gym.rl.schedule_env import ScheduleEnv
from ilc_gym.rl.variations import Variation, held_out
from ilc_gym.serialization import json_default
from ilc_gym.trial import run_campaign

__all__ = [
    "BASELINES",
    "Campaign",
    "Evaluation",
    "agent_campaign",
    "baseline_task",
    "evaluate",
    "hand_designed_agents",
    "policy_campaign",
    "sb3_policy",
    "theory_agent",
    "variation_groups",
]

Policy = Callable[[np.ndarray], np.ndarray]


@dataclass
class Campaign:
    """One method on one held-out variation.

    Attributes:
        method: the method's name.
        variation: index of the held-out variation.
        description: what the variation drew (plant parameters, reference, noise).
        rms: (trials,) RMS of each trial run (shorter when the campaign was cut off).
        levels: (trials − 1,) log10(rms_0/rms_j) with the last level held after a cut-off.
        score: mean of ``levels`` (the schedule env's return).
        diverged: the campaign was cut off (divergence rule of the schedule env).
        gain, cutoff_hz: (trials run − 1, n) the schedule applied (None for fixed laws).
        groups: category → group of the variation (always ``"reference"``; the family may
            add more, e.g. ``"plant"``), for the breakdown tables.
    """

    method: str
    variation: int
    description: dict[str, Any]
    rms: np.ndarray
    levels: np.ndarray
    score: float
    diverged: bool
    gain: np.ndarray | None = None
    cutoff_hz: np.ndarray | None = None
    groups: dict[str, str] = field(default_factory=dict)

    @property
    def final_ratio(self) -> float:
        """rms of the last counted trial / rms_0 (10^−level)."""
        return float(10.0 ** -self.levels[-1])


BASELINES = ("phase-lead", "wavelet-tuning", "unit-gain-d-type")
"""The hand-designed laws :func:`evaluate` compares with by default (catalogue names)."""
THEORY = "theory"
"""The method name of the decreasing-gain schedule (:func:`theory_agent`)."""
_NOT_FIXED = ("learned", "random", THEORY)
"""Rows that are not a fixed hand-designed law (``zero`` is: the env's law)."""


def baseline_task(env: ScheduleEnv) -> Task:
    """The catalogue :class:`~ilc_gym.agents.Task` of the env's trials as a designer knows
    them: the ``task_spec()`` of the base env of the family's nominal variation
    (:func:`ilc_gym.agents.task_from_env`), so its set-up (``"paper-000"`` for both built-in
    families) and its nominal model, the only plant knowledge a designer has (eq. 12 for
    ``ILCLinear-v0``; the nominal robot's loop identified from its own trials for
    ``ILCScara-v0``, only if a law's defaults need it)."""
    family = env.family
    if family is None:
        raise ValueError(f"{env.base_env_id}: the hand-designed laws need a variation family")
    base = env.make_base_env(family.nominal())
    try:
        return task_from_env(base)
    finally:
        base.close()


def hand_designed_agents(
    env: ScheduleEnv,
    names: Sequence[str] = BASELINES,
    overrides: Mapping[str, Mapping[str, Any]] | None = None,
) -> tuple[dict[str, Callable[[], Agent]], dict[str, dict[str, Any]]]:
    """Factories of the fixed laws ``names`` with the agent catalogue's defaults for the env's
    set-up (the same agents ``ilc-gym compare`` runs; ``overrides``: {name: {param: value}}),
    and the parameters each was built with."""
    task = baseline_task(env)
    overrides = overrides or {}
    params = {name: catalogue.default_parameters(name, task, overrides.get(name)) for name in names}
    factories = {
        name: (lambda name=name, p=p: catalogue.build_agent(name, p)) for name, p in params.items()
    }
    return factories, params


def theory_agent(env: ScheduleEnv) -> tuple[Callable[[], Agent], dict[str, Any]]:
    """A factory of the ``decreasing-gain`` law wrapping the schedule env's own law
    (``env.law_name``) with the designer parameters the residual map uses
    (``env.law_parameters``; with the absolute map, which has none, the law's catalogue
    parameters on the designer task), k₀ by the catalogue's rule on the designer task, and the
    parameters it is built with."""
    task = env.designer_task()
    overrides: dict[str, Any] = {"law": env.law_name}
    if env.law_parameters is not None:
        overrides["law_parameters"] = dict(env.law_parameters)
    params = catalogue.default_parameters("decreasing-gain", task, overrides)
    return (lambda: catalogue.build_agent("decreasing-gain", params)), params


def policy_campaign(
    env: ScheduleEnv, policy: Policy, variation: Variation, base_seed: int, index: int, name: str
) -> Campaign:
    """Run ``policy`` (observation → action) for one campaign of the schedule env."""
    obs, info = env.reset(options={"variation": variation, "base_seed": base_seed})
    rms, flags, gains, cutoffs = [info["rms"]], [False], [], []
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        rms.append(info["rms"])
        flags.append(info["diverged"])
        gains.append(info["gain"])
        cutoffs.append(info["cutoff_hz"])
    rms_arr = np.asarray(rms)
    levels = campaign_levels(rms_arr, env.trials, env.divergence_factor, np.asarray(flags))
    return Campaign(
        name,
        index,
        dict(variation.description),
        rms_arr,
        levels,
        float(np.mean(levels)),
        bool(terminated),
        np.asarray(gains),
        np.asarray(cutoffs),
    )


def agent_campaign(
    env: ScheduleEnv, agent: Agent, variation: Variation, base_seed: int, index: int, name: str
) -> Campaign:
    """Run a fixed ``agent`` on the base env of ``variation`` (seeded ``base_seed``)."""
    base = env.make_base_env(variation)
    try:
        history = run_campaign(base, agent, env.trials, seed=base_seed)
    finally:
        base.close()
    rms, flags = history.rms, history.diverged
    # the schedule env's termination rule: the first trial j >= 1 that diverges ends it
    cut = np.flatnonzero((rms[1:] > env.divergence_factor * rms[0]) | flags[1:])
    if cut.size:
        rms, flags = rms[: cut[0] + 2], flags[: cut[0] + 2]
    levels = campaign_levels(rms, env.trials, env.divergence_factor, flags)
    return Campaign(
        name,
        index,
        dict(variation.description),
        rms,
        levels,
        float(np.mean(levels)),
        bool(cut.size),
    )


@dataclass
class Evaluation:
    """All campaigns of an evaluation, with the summary tables."""

    campaigns: list[Campaign]
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def methods(self) -> list[str]:
        return list(dict.fromkeys(c.method for c in self.campaigns))

    def of(self, method: str) -> list[Campaign]:
        return [c for c in self.campaigns if c.method == method]

    def summary(self) -> list[dict[str, Any]]:
        """One row per method: mean/std score, median final ratio, cut-off campaigns and, when
        a learned schedule was evaluated, the paired comparison with it: on how many
        variations it scored higher (``learned_wins``) and lower (``learned_losses``), and the
        mean paired difference learned − method (``learned_diff``) with its standard error
        (``learned_diff_se``)."""
        learned = {c.variation: c.score for c in self.of("learned")}
        rows = []
        for method in self.methods:
            runs = self.of(method)
            scores = np.array([c.score for c in runs])
            row = {
                "method": method,
                "campaigns": len(runs),
                "score_mean": float(scores.mean()),
                "score_std": float(scores.std(ddof=1)) if len(runs) > 1 else 0.0,
                "final_ratio_median": float(np.median([c.final_ratio for c in runs])),
                "cut_off": int(sum(c.diverged for c in runs)),
            }
            if learned and method != "learned":
                diff = np.array([learned[c.variation] - c.score for c in runs])
                row["learned_wins"] = int(np.sum(diff > 0))
                row["learned_losses"] = int(np.sum(diff < 0))
                row["learned_diff"] = float(diff.mean())
                row["learned_diff_se"] = (
                    float(diff.std(ddof=1) / np.sqrt(diff.size)) if diff.size > 1 else 0.0
                )
            rows.append(row)
        return rows

    def comparisons(self) -> dict[str, Any]:
        """The learned schedule against the best fixed law and the theory schedule:
        ``best_fixed`` (the highest ``score_mean`` among the fixed hand-designed rows, ``zero``
        counting as the env's law; None without one) and, when a learned schedule was
        evaluated, ``learned_minus_best_fixed`` and ``learned_minus_theory`` (each
        ``{"method", "diff", "se", "wins", "losses"}``: the :meth:`summary` row's paired
        difference, or None without that row)."""
        rows = {r["method"]: r for r in self.summary()}
        fixed = [r for m, r in rows.items() if m not in _NOT_FIXED]
        best = max(fixed, key=lambda r: r["score_mean"])["method"] if fixed else None

        def paired(method: str | None) -> dict[str, Any] | None:
            row = rows.get(method) if method is not None else None
            if row is None or "learned_diff" not in row:
                return None
            return {
                "method": method,
                "diff": row["learned_diff"],
                "se": row["learned_diff_se"],
                "wins": row["learned_wins"],
                "losses": row["learned_losses"],
            }

        return {
            "best_fixed": best,
            "learned_minus_best_fixed": paired(best),
            "learned_minus_theory": paired(THEORY),
        }

    def comparison_line(self) -> str:
        """:meth:`comparisons` as the line ``ilc-gym evaluate`` prints under the table."""
        c = self.comparisons()
        if c["best_fixed"] is None:
            return "best fixed law: none evaluated"
        parts = [f"best fixed law: {c['best_fixed']}"]
        for key, label in (
            ("learned_minus_best_fixed", "learned − best fixed"),
            ("learned_minus_theory", "learned − theory"),
        ):
            d = c[key]
            if d is not None:
                parts.append(f"{label} {d['diff']:+.3f} ±{d['se']:.3f} ({d['wins']}/{d['losses']})")
        return "; ".join(parts)

    def breakdowns(self) -> dict[str, dict[str, dict[str, float]]]:
        """Mean score per category, group of variations and method:
        ``{category: {group: {method: mean score}}}``."""
        out: dict[str, dict[str, dict[str, list[float]]]] = {}
        for c in self.campaigns:
            for category, group in c.groups.items():
                by = out.setdefault(category, {}).setdefault(group, {})
                by.setdefault(c.method, []).append(c.score)
        return {
            cat: {g: {m: float(np.mean(v)) for m, v in by.items()} for g, by in groups.items()}
            for cat, groups in out.items()
        }

    def breakdown_table(self) -> str:
        """:meth:`breakdowns` as text: one block per category, one column per method."""
        methods = self.methods
        lines = []
        for category, groups in self.breakdowns().items():
            head = f"{category:<24}" + "".join(f"{m:>18}" for m in methods)
            lines += [head, "-" * len(head)]
            for group, by in groups.items():
                count = sum(1 for c in self.of(methods[0]) if c.groups.get(category) == group)
                label = f"{group} ({count})"
                lines.append(
                    f"{label:<24}" + "".join(f"{by.get(m, np.nan):>18.3f}" for m in methods)
                )
            lines.append("")
        return "\n".join(lines).rstrip()

    def relative_rms(self, method: str, campaigns: Sequence[Campaign] | None = None) -> np.ndarray:
        """(campaigns, trials) rms_j/rms_0 of ``method`` (held after a cut-off)."""
        runs = self.of(method) if campaigns is None else campaigns
        return np.stack([np.concatenate([[1.0], 10.0**-c.levels]) for c in runs])

    def figures(self) -> dict[str, Figure]:
        """``rms``: relative RMS per held-out reference and method; ``schedule``: the learned
        gain and cutoff over trials (when a learned method was evaluated)."""
        references = list(dict.fromkeys(c.groups["reference"] for c in self.campaigns))
        groups = {
            ref: {
                m: self.relative_rms(m, [c for c in self.of(m) if c.groups["reference"] == ref])
                for m in self.methods
            }
            for ref in references
        }
        figures = {"rms": plot_relative_rms(groups, title="held-out variations")}
        learned = self.of("learned")
        if learned:
            width = self.config.get("trials", max(c.gain.shape[0] for c in learned) + 1) - 1
            gain = np.full((len(learned), width), np.nan)
            cutoff = np.full((len(learned), width), np.nan)
            for k, c in enumerate(learned):
                gain[k, : c.gain.shape[0]] = c.gain[:, 0]
                cutoff[k, : c.gain.shape[0]] = c.cutoff_hz[:, 0]
            figures["schedule"] = plot_schedule(
                gain,
                cutoff,
                [c.groups["reference"] for c in learned],
                bandwidth_hz=_phase_lead_cutoff(self.config),
                title="learned schedule (joint 0)",
            )
        return figures

    def table(self) -> str:
        """The summary as a fixed-width text table (what ``ilc-gym evaluate`` prints):
        ``learned wins`` = wins/losses/campaigns of the learned schedule against the row,
        ``learned − it`` = the mean paired score difference ± its standard error."""
        rows = self.summary()
        head = (
            f"{'method':<18}{'score':>14}{'final/first':>13}{'cut off':>9}"
            f"{'learned wins':>14}{'learned − it':>18}"
        )
        lines = [head, "-" * len(head)]
        for r in rows:
            if "learned_wins" in r:
                wins = f"{r['learned_wins']}/{r['learned_losses']}/{r['campaigns']}"
                diff = f"{r['learned_diff']:+.3f} ±{r['learned_diff_se']:.3f}"
            else:
                wins = diff = "-"
            lines.append(
                f"{r['method']:<18}{r['score_mean']:>8.3f} ±{r['score_std']:<5.2f}"
                f"{r['final_ratio_median']:>13.2e}{r['cut_off']:>9d}{wins:>14}{diff:>18}"
            )
        return "\n".join(lines)

    def write(self, out: str | Path) -> list[Path]:
        """summary.csv, campaigns.csv, schedules.csv, summary.json under ``out``."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        rows = self.summary()
        path = out / "summary.csv"
        with path.open("w", newline="") as f:
            fields = list(dict.fromkeys(k for r in rows for k in r))
            writer = csv.DictWriter(f, fieldnames=fields)
            writer.writeheader()
            writer.writerows(rows)
        written.append(path)
        path = out / "campaigns.csv"
        keys = list(dict.fromkeys(k for c in self.campaigns for k in c.description))
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(
                ["method", "variation", *keys, "score", "final_ratio", "cut_off", "trials_run"]
            )
            for c in self.campaigns:
                writer.writerow(
                    [
                        c.method,
                        c.variation,
                        *(c.description.get(k) for k in keys),
                        repr(c.score),
                        repr(c.final_ratio),
                        int(c.diverged),
                        c.rms.size,
                    ]
                )
        written.append(path)
        path = out / "schedules.csv"
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["method", "variation", "trial", "joint", "gain", "cutoff_hz", "rms"])
            for c in self.campaigns:
                if c.gain is None:
                    continue
                for j in range(c.gain.shape[0]):
                    for i in range(c.gain.shape[1]):
                        writer.writerow(
                            [
                                c.method,
                                c.variation,
                                j + 1,
                                i,
                                repr(float(c.gain[j, i])),
                                repr(float(c.cutoff_hz[j, i])),
                                repr(float(c.rms[j + 1])),
                            ]
                        )
        written.append(path)
        path = out / "summary.json"
        payload = {
            "config": self.config,
            "summary": rows,
            "comparisons": self.comparisons(),
            "breakdowns": self.breakdowns(),
            "campaigns": [
                {
                    "method": c.method,
                    "variation": c.variation,
                    "description": c.description,
                    "score": c.score,
                    "final_ratio": c.final_ratio,
                    "cut_off": c.diverged,
                    "rms": c.rms.tolist(),
                }
                for c in self.campaigns
            ],
        }
        path.write_text(json.dumps(payload, indent=2, default=json_default))
        written.append(path)
        for name, fig in self.figures().items():
            path = out / f"{name}.png"
            fig.savefig(path, dpi=100)
            written.append(path)
        return written


def _phase_lead_cutoff(config: dict[str, Any]) -> float | None:
    cutoff = config.get("baselines", {}).get("phase-lead", {}).get("cutoff_hz")
    return None if cutoff is None or np.ndim(cutoff) else float(cutoff)


def variation_groups(family: Any, description: dict[str, Any]) -> dict[str, str]:
    """The breakdown groups of a variation: its reference family ("raised-cosines(K=2, ...)"
    → "raised-cosines") and whatever ``family.categories(description)`` adds."""
    groups = {"reference": str(description.get("reference", "")).split("(")[0]}
    if hasattr(family, "categories"):
        groups.update(family.categories(description))
    return groups


def evaluate(
    env: ScheduleEnv,
    policy: Policy | None,
    *,
    variations: int = 24,
    seed: int = 0,
    baselines: Mapping[str, Callable[[], Agent]] | None = None,
    include_random: bool = True,
    include_zero: bool | None = None,
    include_theory: bool = True,
    progress: bool = False,
) -> Evaluation:
    """Run ``policy`` (None: skip), the zero action (``include_zero``; default: with the
    residual action map), the random policy, the theory schedule (``include_theory``:
    :func:`theory_agent`) and the ``baselines`` (default
    :func:`hand_designed_agents`) on ``variations`` held-out
    variations of ``env``'s family (seed ``seed``); base seeds ``seed·10⁶ + i``."""
    if env.family is None:
        raise ValueError(f"{env.base_env_id}: evaluation needs a variation family")
    cases = held_out(env.family, variations, seed)
    config: dict[str, Any] = {"variations": variations, "seed": seed, "trials": env.trials}
    if baselines is None:
        baselines, params = hand_designed_agents(env)
        config["baselines"] = params
    rng = np.random.default_rng(seed)
    methods: list[tuple[str, Callable[[Variation, int, int], Campaign]]] = []
    if policy is not None:
        methods.append(
            ("learned", lambda v, s, i: policy_campaign(env, policy, v, s, i, "learned"))
        )
    if include_zero is None:
        include_zero = env.action_map == "residual"
    if include_zero:

        def zero_policy(_: np.ndarray) -> np.ndarray:
            return np.zeros(env.action_space.shape, dtype=np.float32)

        methods.append(("zero", lambda v, s, i: policy_campaign(env, zero_policy, v, s, i, "zero")))
    if include_random:

        def random_policy(_: np.ndarray) -> np.ndarray:
            return rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)

        methods.append(
            ("random", lambda v, s, i: policy_campaign(env, random_policy, v, s, i, "random"))
        )
    if include_theory:
        theory, config["theory"] = theory_agent(env)
        methods.append((THEORY, lambda v, s, i: agent_campaign(env, theory(), v, s, i, THEORY)))
    for name, factory in baselines.items():
        methods.append(
            (name, lambda v, s, i, f=factory, n=name: agent_campaign(env, f(), v, s, i, n))
        )
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(cases) * len(methods), unit="campaign", desc="evaluating")
    campaigns = []
    try:
        for i, variation in enumerate(cases):
            base_seed = seed * 1_000_000 + i
            groups = variation_groups(env.family, variation.description)
            for _, run in methods:
                campaign = run(variation, base_seed, i)
                campaign.groups = dict(groups)
                campaigns.append(campaign)
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return Evaluation(campaigns, config)


def sb3_policy(model: Any) -> Policy:
    """A stable-baselines3 model as a deterministic observation → action function."""
    return lambda obs: model.predict(obs, deterministic=True)[0]
