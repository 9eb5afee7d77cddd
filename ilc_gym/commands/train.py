"""``ilc-gym train``: learn a gain/cutoff schedule with stable-baselines3 (PPO or SAC).

Runs :func:`ilc_gym.rl.training.train` and writes ``config.json``, ``checkpoints/``,
``model.zip``, ``monitor.csv``, ``train.json`` and (with tensorboard installed) ``tb/`` to
``--out``. Ctrl-C stops training and keeps the checkpoints written so far.
"""

from __future__ import annotations

import argparse
import inspect
from pathlib import Path
from typing import Any

import gymnasium as gym

from ilc_gym.commands._args import (
    add_output_options,
    add_repeatable,
    check_positive,
    open_output_dir,
    parse_assignments,
)

DEFAULT_ENV = "ILCLinearSchedule-v0"
DEFAULT_TIMESTEPS = 50_000
_RESERVED = {"policy", "env", "seed", "verbose", "tensorboard_log"}
"""Algorithm arguments ``train`` sets itself (not accepted in --algo-kw)."""
STALE = (
    "config.json",
    "checkpoints",
    "model.zip",
    "monitor.csv",
    "train.json",
    "tb",
    "best_model.zip",
    "eval",
)
"""What a training run writes (``--force`` removes an earlier run's copies first)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="learn a gain/cutoff schedule with stable-baselines3",
        description=(
            "Train PPO (default) or SAC on a schedule env (one step = one trial, one episode = "
            "a campaign); checkpoints and the final model go to --out."
        ),
    )
    parser.add_argument("--env", default=DEFAULT_ENV, help=f"env id (default {DEFAULT_ENV})")
    parser.add_argument("--algo", default="ppo", choices=("ppo", "sac"), help="default ppo")
    parser.add_argument(
        "--timesteps",
        type=int,
        help=f"environment steps = trials (default {DEFAULT_TIMESTEPS}, or the "
        "--hyperparams file's n_timesteps)",
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="seed (env copy i: seed + i; default 0)"
    )
    parser.add_argument(
        "--n-envs", type=int, help="env copies (default 1, or the --hyperparams file's n_envs)"
    )
    parser.add_argument(
        "--hyperparams",
        metavar="FILE.yml",
        help="hyperparameters in rl-baselines3-zoo's format (a table per env id: n_timesteps, "
        "n_envs, policy_kwargs, lin_<x> schedules, the algorithm's arguments); --timesteps, "
        "--n-envs and --algo-kw win over it (default: none)",
    )
    parser.add_argument(
        "--device",
        default="cpu",
        help="torch device: cpu, cuda, cuda:N or auto (default cpu: the 64-64 networks gain "
        "nothing on a GPU)",
    )
    parser.add_argument(
        "--eval-every",
        type=int,
        metavar="STEPS",
        help="score the deterministic policy every STEPS steps on --eval-episodes campaigns "
        "of a separate env copy and keep the best in best_model.zip (default: no evaluation)",
    )
    parser.add_argument(
        "--eval-episodes", type=int, default=5, help="campaigns per evaluation (default 5)"
    )
    parser.add_argument(
        "--batched",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=(
            "run the --n-envs copies as one batch on the base env's native vector env, in "
            "this process (default: when n-envs > 1 and the batch is bit-identical to "
            "separate envs; else one process per copy)"
        ),
    )
    parser.add_argument(
        "--checkpoint-every",
        type=int,
        default=10_000,
        help="steps between checkpoints (default 10000)",
    )
    add_output_options(
        parser,
        out_help="output folder, new or empty (default results/train-<timestamp>/)",
        force_help="reuse a non-empty --out (an earlier run's files there are removed)",
    )
    add_repeatable(
        parser, "--env-kw", "schedule-env keyword argument (a Python literal), e.g. trials=50"
    )
    add_repeatable(
        parser, "--algo-kw", "stable-baselines3 hyperparameter (a Python literal), e.g. n_steps=512"
    )
    parser.add_argument(
        "--init-policy",
        metavar="MODEL",
        help="start from this trained policy's weights (a shipped name, e.g. linear-ppo, or a "
        "training folder; its spaces must be the env's)",
    )
    parser.add_argument("--no-tensorboard", action="store_true", help="no TensorBoard logs")
    parser.set_defaults(func=run, command_parser=parser)


def resolve_hyperparams(args: argparse.Namespace) -> dict[str, Any]:
    """The algorithm's keyword arguments: the ``--hyperparams`` file's table for ``--env``
    updated by ``--algo-kw``; sets ``args.timesteps`` / ``args.n_envs`` from the file where
    they were not given, else the defaults (``ValueError`` for a bad file or item)."""
    from ilc_gym.rl.hyperparams import load_hyperparams

    table = {"train": {}, "algo_kwargs": {}}
    if args.hyperparams is not None:
        table = load_hyperparams(args.hyperparams, args.env)
    if args.timesteps is None:
        args.timesteps = table["train"].get("timesteps", DEFAULT_TIMESTEPS)
    if args.n_envs is None:
        args.n_envs = table["train"].get("n_envs", 1)
    return {**table["algo_kwargs"], **parse_assignments(args.algo_kw, "--algo-kw")}


def device_problem(device: str) -> str | None:
    """Why torch cannot use ``device`` here (not a device name, or CUDA absent), or None."""
    import torch

    if device == "auto":
        return None
    try:
        kind = torch.device(device).type
    except (RuntimeError, TypeError):
        return "not a torch device (cpu, cuda, cuda:N, auto)"
    if kind == "cuda" and not torch.cuda.is_available():
        return "torch sees no CUDA device here"
    return None


def _check_numbers(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    """Usage error (exit 2) for a count that is not positive, a seed out of range or a device
    torch cannot use."""
    check_positive(
        parser,
        ("--timesteps", args.timesteps),
        ("--n-envs", args.n_envs),
        ("--checkpoint-every", args.checkpoint_every),
        ("--eval-every", 1 if args.eval_every is None else args.eval_every),
        ("--eval-episodes", args.eval_episodes),
    )
    if not 0 <= args.seed < 2**32:
        parser.error(f"--seed must be an integer in [0, 2**32), got {args.seed}")
    problem = device_problem(args.device)
    if problem:
        parser.error(f"--device {args.device}: {problem}")


def run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    # the folder first, locked for this run: a bad or busy --out fails before torch loads
    out, lock = open_output_dir(parser, args.out, "train", force=args.force, stale=STALE)
    with lock:
        return _train(args, parser, out)


def _train(args: argparse.Namespace, parser: argparse.ArgumentParser, out: Path) -> int:
    """Check the arguments and train into the locked folder ``out`` (the exit code)."""
    from ilc_gym.rl import training
    from ilc_gym.rl.schedule_vec import batch_problem

    if args.env not in gym.registry:
        parser.error(f"unknown env id {args.env!r}")
    try:
        env_kwargs = parse_assignments(args.env_kw, "--env-kw")
        algo_kwargs = resolve_hyperparams(args)
    except ValueError as exc:
        parser.error(str(exc))
    _check_numbers(args, parser)
    accepted = set(inspect.signature(training.ALGORITHMS[args.algo]).parameters) - _RESERVED
    unknown = sorted(set(algo_kwargs) - accepted)
    if unknown:
        parser.error(f"--algo-kw: {args.algo} does not take {', '.join(unknown)}")
    try:  # fail here, with a clean message, rather than inside a worker process
        probe = gym.make(args.env, **env_kwargs)
    except (TypeError, ValueError) as exc:
        parser.error(f"--env-kw: {exc}")
    if not isinstance(probe.action_space, gym.spaces.Box):
        probe.close()
        parser.error(
            f"{args.env} has a {type(probe.action_space).__name__} action space; "
            "PPO/SAC here need a Box"
        )
    if args.batched and (problem := batch_problem(probe)) is not None:
        probe.close()
        parser.error(f"--batched: {problem}")
    if args.init_policy is not None:
        try:
            training.initial_policy(args.init_policy, probe)
        except (FileNotFoundError, ValueError) as exc:
            probe.close()
            parser.error(f"--init-policy: {exc}")
    try:  # the algorithm checks its hyperparameters (SB3 asserts): build it once on the probe
        training.ALGORITHMS[args.algo](
            "MlpPolicy", probe, device="cpu", **training.algo_kwargs_for(args.algo, algo_kwargs)
        )
    except (AssertionError, ValueError, TypeError) as exc:
        parser.error(f"--algo-kw: {exc}")
    finally:
        probe.close()
    print(
        f"training {args.algo.upper()} on {args.env} for {args.timesteps} steps "
        f"({args.n_envs} env(s)), output in {out}"
    )
    result = training.train(
        args.env,
        out=out,
        algo=args.algo,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs,
        batched=args.batched,
        checkpoint_every=args.checkpoint_every,
        env_kwargs=env_kwargs,
        algo_kwargs=algo_kwargs,
        progress=not args.no_progress,
        tensorboard=False if args.no_tensorboard else None,
        device=args.device,
        eval_every=args.eval_every,
        eval_episodes=args.eval_episodes,
        init_policy=args.init_policy,
    )
    how = "one batch" if training.load_config(out)["batched"] else "separate envs"
    print(f"{result.timesteps} steps in {result.seconds:.1f} s ({how})")
    if result.interrupted:
        kept = result.last_checkpoint or "none (interrupted before the first checkpoint)"
        print(f"interrupted; last checkpoint: {kept}")
        return 130
    print(f"model: {result.model}")
    return 0
