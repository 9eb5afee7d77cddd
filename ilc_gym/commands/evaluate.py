"""``ilc-gym evaluate``: a learned schedule against the hand-designed laws on held-out variations.

Loads a model from ``ilc-gym train`` (a training folder: its ``model.zip``, or its newest
checkpoint after an interrupted run; or a ``.zip`` in one — a model is a pickle, trusted like
code, so only folders with the ``config.json`` / ``train.json`` train writes are loaded:
:func:`ilc_gym.rl.training.resolve_model`), rebuilds the schedule env from the folder's
``config.json``, and runs :func:`ilc_gym.rl.evaluation.evaluate` (with residual actions it
adds the ``zero`` row, the policy at rest, which must score exactly the law it wraps; the
``theory`` row is the decreasing-gain schedule on the env's own law). Under the table it prints
the best fixed law and the learned − best-fixed and learned − theory paired differences. Writes
``summary.csv``, ``summary.json``, ``campaigns.csv``, ``schedules.csv``, ``rms.png`` and
``schedule.png`` to ``--out`` and prints the summary and the breakdown tables.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

from ilc_gym.commands._args import (
    add_repeatable,
    check_positive,
    parse_agent_sets,
    parse_assignments,
    split_names,
)
from ilc_gym.rl.shipped import shipped_models

DEFAULT_VARIATIONS = 24


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="compare a learned schedule with the hand-designed laws on held-out variations",
        description=(
            "Score a trained schedule policy, the zero residual action (the wrapped law itself), "
            "a random policy, the theory's decreasing-gain schedule and the fixed hand-designed "
            "laws on the same held-out variations "
            "(plants, references and noise training never saw); write tables and plots to --out."
        ),
    )
    parser.add_argument(
        "--model",
        help="a training folder of 'ilc-gym train', a .zip in one, or the name of a shipped "
        f"policy ({', '.join(shipped_models())}) (default: none, the baselines only). A model "
        "is a pickle: loading it runs code it holds, so trust it as you trust code; only "
        "folders with the config.json and train.json that train writes are loaded",
    )
    parser.add_argument("--env", help="schedule env id (default: the training run's)")
    add_repeatable(
        parser, "--env-kw", "override a schedule-env keyword argument (a Python literal)"
    )
    parser.add_argument(
        "--variations",
        type=int,
        default=DEFAULT_VARIATIONS,
        help=f"held-out variations (default {DEFAULT_VARIATIONS})",
    )
    parser.add_argument(
        "--baselines",
        help="comma-separated catalogue agents to compare with "
        "(default phase-lead,wavelet-tuning,unit-gain-d-type; 'none' for none)",
    )
    add_repeatable(
        parser,
        "--set",
        "override a baseline's parameter (a Python literal)",
        metavar="AGENT.PARAM=VALUE",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the held-out set (default 0)")
    parser.add_argument("--out", help="output directory (default results/evaluate-<timestamp>/)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run, command_parser=parser)


def run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from ilc_gym.agents import catalogue
    from ilc_gym.rl import ScheduleEnv, evaluation, training  # importing registers the ids

    check_positive(parser, ("--variations", args.variations))
    try:
        overrides = parse_assignments(args.env_kw, "--env-kw")
        sets = parse_agent_sets(args.sets)
        if args.baselines is None:
            names = list(evaluation.BASELINES)
        elif args.baselines == "none":
            names = []
        else:
            names = split_names(args.baselines, "--baselines")
        for name in names:
            catalogue.check_overrides(name, sets.get(name, {}))
    except ValueError as exc:
        parser.error(str(exc))
    stray = sorted(set(sets) - set(names))
    if stray:
        parser.error(f"--set names {', '.join(stray)}, which is not among the baselines")
    config: dict[str, Any] = {"env_id": "ILCLinearSchedule-v0", "env_kwargs": {}, "algo": "ppo"}
    model = None
    if args.model:
        try:
            model_path, folder = training.resolve_model(args.model)
        except (FileNotFoundError, ValueError) as exc:
            parser.error(str(exc))
        config = training.load_config(folder)
    env_id = args.env or config["env_id"]
    if env_id not in gym.registry:
        parser.error(f"unknown env id {env_id!r}")
    try:
        env = gym.make(env_id, **{**config["env_kwargs"], **overrides}).unwrapped
    except (TypeError, ValueError) as exc:
        parser.error(f"--env-kw: {exc}")
    if not isinstance(env, ScheduleEnv) or env.family is None:
        parser.error(f"{env_id} is not a schedule env with a variation family")
    if args.model:
        model = training.load_model(model_path, config["algo"])
        if model.observation_space.shape != env.observation_space.shape:
            parser.error(
                f"the model expects observations of shape {model.observation_space.shape}, "
                f"{env_id} gives {env.observation_space.shape}"
            )
    out = Path(args.out or f"results/evaluate-{time.strftime('%Y%m%d-%H%M%S')}")
    policy = None if model is None else evaluation.sb3_policy(model)
    try:
        try:
            baselines, params = evaluation.hand_designed_agents(env, names, sets)
            for factory in baselines.values():
                factory()  # a law rejecting an overridden value says so here
        except ValueError as exc:
            parser.error(str(exc))
        result = evaluation.evaluate(
            env,
            policy,
            variations=args.variations,
            seed=args.seed,
            baselines=baselines,
            progress=not args.no_progress,
        )
    finally:
        env.close()
    result.config["baselines"] = params
    result.config.update({"env_id": env_id, "model": None if model is None else str(model_path)})
    written = result.write(out)
    print(
        f"{env_id}: {args.variations} held-out variations, {env.trials} trials each; score = "
        "mean log10(rms_0/rms_j) over trials 1.. (higher is better)"
    )
    print(result.table())
    print(result.comparison_line())
    print()
    print(result.breakdown_table())
    print(f"\nwrote {', '.join(p.name for p in written)} to {out}")
    return 0
