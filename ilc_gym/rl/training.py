"""Training a schedule policy with stable-baselines3 (the engine of ``ilc-gym train``).

``train`` builds ``n_envs`` copies of a schedule env, each copy seeded ``seed + i``: with
``n_envs > 1``, a :class:`~ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv` (the copies' trials
run as one batch on the base env's native vector env, in this process) when the env allows it
and the batch is bit-identical to separate envs (``batched=None``, the default; ``True``
forces it, ``False`` never), else a ``SubprocVecEnv`` (the workers ignore Ctrl-C so that the
main process alone handles it); one copy is a ``DummyVecEnv``. It wraps them in
``VecMonitor`` (episode returns in ``monitor.csv``), and trains PPO
(default) or SAC with stable-baselines3's default hyperparameters except
:data:`DEFAULT_ALGO_KWARGS`, unless ``algo_kwargs`` overrides them. Under ``out`` it writes

- ``config.json`` at the start: env id and kwargs, algorithm and hyperparameters, seed,
  ``n_envs``, ``batched`` (whether the copies ran as one batch), requested timesteps (what
  ``ilc-gym evaluate`` needs to rebuild the env);
- ``checkpoints/model_<steps>_steps.zip`` every ``checkpoint_every`` steps, each written to a
  temporary file first and renamed, so an interruption never leaves a truncated checkpoint;
- ``model.zip``, the final model, when training completes;
- ``train.json`` at the end (also after Ctrl-C): timesteps done, wall time, whether it was
  interrupted, the last checkpoint and the final model (None when interrupted);
- ``tb/`` TensorBoard logs when ``tensorboard`` is installed.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import signal
import time
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor

from ilc_gym.rl import shipped
from ilc_gym.rl.digest import library_versions, policy_digest
from ilc_gym.rl.schedule_vec import BatchedScheduleVecEnv, NotBatchable
from ilc_gym.validation import positive_int

__all__ = [
    "ALGORITHMS",
    "DEFAULT_ALGO_KWARGS",
    "TrainResult",
    "algo_kwargs_for",
    "initial_policy",
    "load_config",
    "load_model",
    "make_vec_env",
    "resolve_model",
    "train",
]

ALGORITHMS = {"ppo": PPO, "sac": SAC}
"""The stable-baselines3 algorithms ``train`` offers, by name."""

DEFAULT_ALGO_KWARGS: dict[str, dict[str, Any]] = {
    "ppo": {"policy_kwargs": {"log_std_init": -2.0}},
    "sac": {"buffer_size": 100_000},
}
"""Where ``train`` departs from stable-baselines3's defaults. PPO: an initial exploration
standard deviation of e^−2 ≈ 0.14 of the action half-range instead of 1: with the residual
action map the untrained mean action (≈ 0) is the catalogue law, and a small spread keeps early
exploration near it (±0.14 octave of gain, ±0.27 octave of cutoff); with 1, clipping to
[−1, 1] would make the early policy close to the random one. SAC: a replay buffer of 10⁵
trials instead of 10⁶ (a long run's worth; less memory). ``algo_kwargs`` override these
(``policy_kwargs`` entries one by one)."""


def algo_kwargs_for(algo: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """:data:`DEFAULT_ALGO_KWARGS` of ``algo`` updated with ``overrides``."""
    merged = {
        k: dict(v) if isinstance(v, dict) else v for k, v in DEFAULT_ALGO_KWARGS[algo].items()
    }
    for key, value in (overrides or {}).items():
        if key == "policy_kwargs" and isinstance(value, dict):
            merged[key] = {**merged.get(key, {}), **value}
        else:
            merged[key] = value
    return merged


def _algorithm(name: str) -> type[BaseAlgorithm]:
    if name not in ALGORITHMS:
        raise ValueError(f"algo must be one of {sorted(ALGORITHMS)}, got {name!r}")
    return ALGORITHMS[name]


@dataclass
class TrainResult:
    """What :func:`train` did (also written to ``out/train.json``)."""

    out: str
    timesteps: int
    seconds: float
    interrupted: bool
    last_checkpoint: str | None
    model: str | None
    policy_sha256: str | None = None
    """:func:`ilc_gym.rl.digest.policy_digest` of the final model (None without one)."""
    versions: dict[str, str] | None = None
    """:func:`ilc_gym.rl.digest.library_versions` of the training run."""


def _make_env(env_id: str, env_kwargs: dict[str, Any], ignore_sigint: bool) -> gym.Env:
    if ignore_sigint:  # a SubprocVecEnv worker: Ctrl-C is the main process's business
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    # the env ids are registered: importing this module imported the ilc_gym package
    return gym.make(env_id, **env_kwargs)


def _batched_vec_env(
    env_id: str, n_envs: int, kwargs: dict[str, Any], batched: bool | None
) -> BatchedScheduleVecEnv | None:
    """The batched copies, or ``None`` to fall back: ``batched=None`` gives ``None`` for
    one copy, an env that cannot be batched (:class:`NotBatchable`) or a batch that is not
    bit-identical; ``True`` raises ``NotBatchable`` instead of falling back."""
    if batched is False or (batched is None and n_envs == 1):
        return None
    fns = [partial(_make_env, env_id, kwargs, False) for _ in range(n_envs)]
    try:
        venv = BatchedScheduleVecEnv(fns)
    except NotBatchable:
        if batched:
            raise
        return None
    if batched is None and not venv.bit_identical:
        venv.close()
        return None
    return venv


def make_vec_env(
    env_id: str,
    n_envs: int = 1,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    monitor_file: str | Path | None = None,
    batched: bool | None = None,
) -> VecEnv:
    """``n_envs`` seeded copies of ``env_id`` in a ``VecMonitor``: one batch
    (:class:`~ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv`) or subprocesses when > 1,
    ``batched`` as in :func:`train` (module docstring)."""
    n_envs = positive_int(n_envs, "n_envs")
    if batched not in (None, True, False):
        raise ValueError(f"batched must be None, True or False, got {batched!r}")
    kwargs = dict(env_kwargs or {})
    venv = _batched_vec_env(env_id, int(n_envs), kwargs, batched)
    if venv is None:
        subprocess = n_envs > 1
        fns = [partial(_make_env, env_id, kwargs, subprocess) for _ in range(n_envs)]
        venv = SubprocVecEnv(fns) if subprocess else DummyVecEnv(fns)
    venv.seed(seed)
    return VecMonitor(venv, filename=None if monitor_file is None else str(monitor_file))


def _abandon_pending_steps(venv: VecEnv) -> None:
    """After a Ctrl-C inside ``step_wait`` some workers' results may already have been read:
    ``SubprocVecEnv.close`` would then wait forever for them. Their trials are discarded
    anyway, so the close must not wait for any (the workers exit on the "close" message)."""
    base = venv.unwrapped
    if isinstance(base, SubprocVecEnv):
        base.waiting = False


def _atomic_save(model: BaseAlgorithm, path: Path) -> Path:
    """``model.save`` to a temporary file renamed to ``path``: never a truncated file."""
    tmp = path.with_name(f".{path.stem}.tmp.zip")
    model.save(tmp)
    os.replace(tmp, path)
    return path


class _Progress(BaseCallback):
    """Checkpoints every ``every`` steps and a tqdm progress bar with the mean campaign score."""

    def __init__(self, folder: Path, every: int, total: int, progress: bool) -> None:
        super().__init__()
        self.folder, self.every, self.total, self.progress = folder, every, total, progress
        self.last: Path | None = None
        self._next = every
        self._bar = None

    def _on_training_start(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        if self.progress:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.total, unit="step", desc="training")

    def _on_step(self) -> bool:
        steps = self.num_timesteps
        if self._bar is not None:
            self._bar.n = min(steps, self.total)
            returns = [episode["r"] for episode in self.model.ep_info_buffer]
            if returns:
                self._bar.set_postfix(score=f"{np.mean(returns):.3f}", refresh=False)
            self._bar.refresh()
        if steps >= self._next:
            self.last = _atomic_save(self.model, self.folder / f"model_{steps}_steps.zip")
            self._next = (steps // self.every + 1) * self.every
        return True

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _callbacks(
    out: Path,
    env: tuple[str, dict[str, Any], int, int],
    checkpoint_every: int,
    timesteps: int,
    progress: bool,
    evaluation: tuple[int | None, int],
) -> tuple[_Progress, CallbackList, VecEnv | None]:
    """(the checkpoint/progress callback, all callbacks, the evaluation env or None).

    With ``evaluation = (every, episodes)`` and ``every`` set, stable-baselines3's
    ``EvalCallback`` scores the deterministic policy every ``every`` steps (summed over the
    copies) on ``episodes`` campaigns of one more copy of the env (``env = (id, kwargs, seed,
    copies)``; its seed is ``seed + copies``, past the training copies' seeds), keeps the best
    policy in ``out/best_model.zip`` and the scores in ``out/eval/evaluations.npz``."""
    env_id, env_kwargs, seed, n_envs = env
    every, episodes = evaluation
    saver = _Progress(out / "checkpoints", int(checkpoint_every), int(timesteps), progress)
    if every is None:
        return saver, CallbackList([saver]), None
    eval_env = make_vec_env(env_id, 1, seed + n_envs, env_kwargs)
    scorer = EvalCallback(
        eval_env,
        n_eval_episodes=int(episodes),
        eval_freq=max(int(every) // n_envs, 1),
        log_path=str(out / "eval"),
        best_model_save_path=str(out),
        deterministic=True,
        verbose=0,
    )
    return saver, CallbackList([saver, scorer]), eval_env


def _torch_and_tensorboard(torch_threads: int | None, tensorboard: bool | None) -> bool:
    """Set torch's threads (None: leave them); whether to write TensorBoard logs (``None``:
    when tensorboard is installed)."""
    if torch_threads is not None:
        import torch

        torch.set_num_threads(int(torch_threads))
    return (
        importlib.util.find_spec("tensorboard") is not None if tensorboard is None else tensorboard
    )


def _fit(
    build: Any,
    envs: tuple[VecEnv, VecEnv | None],
    callbacks: tuple[CallbackList, _Progress],
    timesteps: int,
    out: Path,
) -> tuple[BaseAlgorithm | None, bool, Path | None]:
    """(the model, whether Ctrl-C interrupted it, ``out/model.zip`` or None): build the model,
    learn, save; the envs (training, evaluation) are closed whatever happens."""
    model = None
    every, saver = callbacks
    try:
        model = build()
        model.learn(total_timesteps=int(timesteps), callback=every)
        return model, False, _atomic_save(model, out / "model.zip")
    except KeyboardInterrupt:
        _abandon_pending_steps(envs[0])
        return model, True, None
    finally:
        saver.close()
        for venv in envs:
            if venv is not None:
                venv.close()


def initial_policy(spec: str | Path, spaces: Any) -> BaseAlgorithm:
    """The model whose policy weights a run starts from (``init_policy``): a model spec
    (:func:`resolve_model`: a shipped name or a training folder) whose observation and action
    spaces equal ``spaces``' (an env or a VecEnv); ``ValueError`` when they do not."""
    model = load_model(resolve_model(spec)[0])
    for name in ("observation_space", "action_space"):
        theirs, ours = getattr(model, name), getattr(spaces, name)
        if theirs != ours:
            raise ValueError(f"{spec}: its {name} {theirs} is not the env's {ours}")
    return model


def _warm_started(build: Any, source: BaseAlgorithm | None) -> Any:
    """``build`` with the new model's policy weights (and exploration std) replaced by
    ``source``'s; the optimizer starts afresh."""
    if source is None:
        return build

    def make() -> BaseAlgorithm:
        model = build()
        model.policy.load_state_dict(source.policy.state_dict())
        return model

    return make


def train(
    env_id: str = "ILCLinearSchedule-v0",
    *,
    out: str | Path,
    algo: str = "ppo",
    timesteps: int = 50_000,
    seed: int = 0,
    n_envs: int = 1,
    batched: bool | None = None,
    checkpoint_every: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
    algo_kwargs: dict[str, Any] | None = None,
    progress: bool = True,
    tensorboard: bool | None = None,
    torch_threads: int | None = 1,
    verbose: int = 0,
    device: str = "cpu",
    eval_every: int | None = None,
    eval_episodes: int = 5,
    init_policy: str | Path | None = None,
) -> TrainResult:
    """Train ``algo`` (``"ppo"``/``"sac"``) on ``env_id`` (a schedule env, or any Box-action
    env) for ``timesteps`` steps (trials, summed over the ``n_envs`` copies; copy i is seeded
    ``seed + i``) and save under ``out`` (created).

    ``batched``: the copies as one batch on the base env's native vector env
    (:class:`~ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv`) — ``None`` when ``n_envs > 1``
    and the batch is bit-identical to separate envs, ``True`` always (``NotBatchable`` if it
    cannot), ``False`` never (a ``SubprocVecEnv``). ``algo_kwargs`` override
    :data:`DEFAULT_ALGO_KWARGS`; ``tensorboard`` defaults to "when installed";
    ``torch_threads`` to 1 (tiny networks; None leaves torch's); ``device`` to ``"cpu"`` (a
    64-64 MLP gains nothing on a GPU; ``"cuda"``, ``"auto"``). ``eval_every`` /
    ``eval_episodes``: an evaluation that keeps ``best_model.zip`` (:func:`_callbacks`).
    ``init_policy``: start from that trained policy's weights (:func:`initial_policy`; e.g. a
    robot family fine-tuned from the linear family's policy), recorded in ``config.json``.

    Ctrl-C stops training, keeps the checkpoints and records the interruption in
    ``train.json`` (no ``model.zip``). Without a batch, ``n_envs > 1`` starts workers by
    forkserver, which re-imports the calling script (guard it with ``__main__``). The same
    arguments give bit-identical weights on the same machine and library versions, batched
    or not.
    """
    cls = _algorithm(algo)
    timesteps = positive_int(timesteps, "timesteps")
    checkpoint_every = positive_int(checkpoint_every, "checkpoint_every")
    eval_every = None if eval_every is None else positive_int(eval_every, "eval_every")
    eval_episodes = positive_int(eval_episodes, "eval_episodes")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = dict(env_kwargs or {})
    algo_kwargs = algo_kwargs_for(algo, algo_kwargs)
    tensorboard = _torch_and_tensorboard(torch_threads, tensorboard)
    start = time.perf_counter()
    venv = make_vec_env(
        env_id, n_envs, seed, env_kwargs, monitor_file=out / "monitor.csv", batched=batched
    )
    source = None if init_policy is None else initial_policy(init_policy, venv)
    config = dict(env_id=env_id, env_kwargs=env_kwargs, algo=algo, algo_kwargs=algo_kwargs)
    if source is not None:
        config["init_policy"] = {"spec": str(init_policy), "policy_sha256": policy_digest(source)}
    config.update(
        seed=seed, n_envs=n_envs, batched=isinstance(venv.unwrapped, BatchedScheduleVecEnv)
    )
    config.update(timesteps=timesteps, device=device, eval_every=eval_every)
    (out / "config.json").write_text(json.dumps(config, indent=2, default=repr))
    evaluation, copies = (eval_every, eval_episodes), (env_id, env_kwargs, seed, n_envs)
    saver, callbacks, eval_env = _callbacks(
        out, copies, checkpoint_every, timesteps, progress, evaluation
    )
    tb = str(out / "tb") if tensorboard else None
    model_kwargs = dict(seed=seed, verbose=verbose, device=device, tensorboard_log=tb)
    model, interrupted, final = _fit(
        _warm_started(partial(cls, "MlpPolicy", venv, **model_kwargs, **algo_kwargs), source),
        (venv, eval_env),
        (callbacks, saver),
        timesteps,
        out,
    )
    result = TrainResult(
        out=str(out),
        timesteps=0 if model is None else int(model.num_timesteps),
        seconds=time.perf_counter() - start,
        interrupted=interrupted,
        last_checkpoint=None if saver.last is None else str(saver.last),
        model=None if final is None else str(final),
        policy_sha256=None if final is None else policy_digest(model),
        versions=library_versions(),
    )
    (out / "train.json").write_text(json.dumps(asdict(result), indent=2))
    return result


def load_config(folder: str | Path) -> dict[str, Any]:
    """The ``config.json`` of a training folder."""
    path = Path(folder) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"no config.json in {folder} (not a training folder?)")
    return json.loads(path.read_text())


def load_model(path: str | Path, algo: str | None = None) -> BaseAlgorithm:
    """A saved model: a ``.zip`` or a training folder of ``ilc-gym train``, found by
    :func:`resolve_model` (which refuses anything else: a model is a pickle); ``algo``
    defaults to the one in the folder's config.json."""
    model, folder = resolve_model(path)
    return _algorithm(algo or load_config(folder)["algo"]).load(model, device="cpu")


def _newest_checkpoint(folder: Path) -> Path | None:
    steps = {}
    for path in (folder / "checkpoints").glob("model_*_steps.zip"):
        match = re.fullmatch(r"model_(\d+)_steps\.zip", path.name)
        if match:
            steps[int(match.group(1))] = path
    return steps[max(steps)] if steps else None


def _is_training_folder(folder: Path) -> bool:
    """Whether ``folder`` holds the ``config.json`` and ``train.json`` that :func:`train`
    writes (JSON objects with their keys)."""
    try:
        config = json.loads((folder / "config.json").read_text())
        record = json.loads((folder / "train.json").read_text())
    except (OSError, ValueError):
        return False
    return (
        isinstance(config, dict)
        and {"env_id", "env_kwargs", "algo"} <= set(config)
        and isinstance(record, dict)
        and {"timesteps", "interrupted", "model"} <= set(record)
    )


def resolve_model(spec: str | Path) -> tuple[Path, Path]:
    """(model file, its training folder) of a model spec: a training folder of ``ilc-gym
    train`` (its ``model.zip``, else its newest checkpoint), a ``.zip`` inside one (or in
    its ``checkpoints/``), or the name of a shipped policy (:func:`ilc_gym.rl.shipped.locate`).

    **A model is a pickle**: stable-baselines3's ``.zip`` holds pickled Python objects, and
    loading one runs whatever code they name (stable-baselines3 says so itself). So only the
    project's own model folders are loaded — ones with the ``config.json`` and ``train.json``
    :func:`train` writes; trust a model folder as you would trust code. ``FileNotFoundError``
    for a missing spec, ``ValueError`` for a zip outside such a folder.
    """
    path = shipped.locate(spec)
    if path.is_dir():
        folder = path
        model = path / "model.zip"
        if not model.is_file():
            model = _newest_checkpoint(path)
            if model is None:
                raise FileNotFoundError(f"{spec}: no model.zip and no checkpoints")
    elif path.is_file():
        model = path
        parent = path.parent
        folder = parent.parent if parent.name == "checkpoints" else parent
    else:
        raise FileNotFoundError(f"{spec}: not a model file or a training folder")
    if not _is_training_folder(folder):
        raise ValueError(
            f"{spec}: not in a training folder of ilc-gym train (no config.json and "
            "train.json next to the model); a model .zip is a pickle that can run any code, "
            "so ilc-gym loads only its own model folders"
        )
    return model, folder
