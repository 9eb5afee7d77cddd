"""The trial loop shared by everything: ``run_campaign`` and its ``History``.

A *campaign* is a sequence of trials of one env with one learning agent::

    obs, info = env.reset(seed=seed)
    command = agent.reset(info["reference"], info["dt"])
    for j in range(trials):
        error, reward, terminated, truncated, info = env.step(command)
        command = agent.update(error)
        env.reset()

Only the first ``reset`` is seeded; later resets continue the env's random stream, as
Gymnasium intends, so a seeded campaign is repeatable as a whole.
"""

from __future__ import annotations

import csv
import json
import time
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ilc_gym.serialization import json_default

__all__ = ["RECORDS", "Agent", "History", "divergence_onset", "run_campaign", "run_campaigns"]

RECORDS = ("all", "rms", "last")
"""What ``run_campaign(record=...)`` keeps of each trial (see :class:`History`)."""

_HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"
_NPZ_FIELDS = (
    "rms",
    "rms_per_joint",
    "errors",
    "commands",
    "diverged",
    "reference",
    "dt",
    "trial_seconds",
    "interrupted",
    "metadata",
)


class Agent(Protocol):
    """The agent contract: pure numpy, shapes (p, n), no environment access."""

    def reset(self, reference: np.ndarray, dt: float) -> np.ndarray: ...

    def update(self, error: np.ndarray) -> np.ndarray: ...


def divergence_onset(rms: np.ndarray, factor: float = 2.0) -> int | None:
    """First trial (0-based) whose RMS exceeds ``factor`` × the minimum RMS of the trials before it.

    ``None`` when no trial does. A non-finite RMS counts as exceeding.
    """
    rms = np.asarray(rms, dtype=float)
    if rms.size < 2:
        return None
    running_min = np.minimum.accumulate(np.where(np.isfinite(rms), rms, np.inf))[:-1]
    later = rms[1:]
    exceeded = ~np.isfinite(later) | (later > factor * running_min)
    hits = np.flatnonzero(exceeded)
    return int(hits[0] + 1) if hits.size else None


@dataclass
class History:
    """What a campaign recorded, one row per trial.

    Attributes:
        rms: (trials,) RMS of the whole error of each trial (rad for the robot).
        rms_per_joint: (trials, n) RMS per joint/output.
        errors: (trials, p, n) error = reference − output of each trial.
        commands: (trials, p, n) the command each trial applied (after the env's clipping).
        diverged: (trials,) the env's ``info["diverged"]`` of each trial.
        reference: (p, n) the reference of the campaign.
        dt: sampling period, s.
        trial_seconds: (trials,) wall time of each trial (env step + agent update), s.
        interrupted: True when a KeyboardInterrupt ended the campaign early.
        metadata: free-form JSON-serializable description (env id, agent, parameters, seed).
        probe: (trials,) True for the trials whose command was a probe of the agent (its
            ``last_was_probe`` when it returned that command, e.g. ``ModelFreeILC``'s
            gradient probes), not a learned command; all False for other agents. ``None``
            (given no value) means no trial was a probe.
        record: what ``run_campaign`` kept of each trial: ``"all"`` (every trial's errors and
            commands), ``"rms"`` (none: ``errors``/``commands`` are (0, p, n)) or ``"last"``
            (the last trial's: (1, p, n)); the scalars above are always kept for every trial.
        recorded: (k,) the trial indices whose arrays ``errors[i]``/``commands[i]`` hold
            (``None``: all of them, 0..trials−1).
        tool_rms: (trials,) the env's ``info["tool_rms"]`` of each trial (m: the tool's RMS
            distance to its path on a tool-path task), or ``None`` when the env reports no
            tool error.
    """

    rms: np.ndarray
    rms_per_joint: np.ndarray
    errors: np.ndarray
    commands: np.ndarray
    diverged: np.ndarray
    reference: np.ndarray
    dt: float
    trial_seconds: np.ndarray
    interrupted: bool = False
    metadata: dict[str, Any] = field(default_factory=dict)
    probe: np.ndarray | None = None
    record: str = "all"
    recorded: np.ndarray | None = None
    tool_rms: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.probe is None:
            self.probe = np.zeros(self.rms.shape[0], dtype=bool)
        self.probe = np.asarray(self.probe, dtype=bool)
        if self.recorded is None:
            self.recorded = np.arange(self.errors.shape[0])
        self.recorded = np.asarray(self.recorded, dtype=np.int64)
        if self.tool_rms is not None:
            self.tool_rms = np.asarray(self.tool_rms, dtype=float)

    def final_command(self) -> np.ndarray:
        """(p, n) the command of the last recorded trial that was not a probe (``ValueError``
        when no such trial's arrays were kept)."""
        learned = [i for i, t in enumerate(self.recorded) if not self.probe[t]]
        if not learned:
            raise ValueError(
                f"no learned (non-probe) command was recorded (record={self.record!r})"
            )
        return self.commands[learned[-1]]

    def thinned(self, keep: Any) -> History:
        """A copy that keeps the arrays of the trials ``keep`` (indices into 0..trials−1)
        only (``record="last"`` when that is one trial, else ``"rms"`` for none)."""
        rows = [int(np.flatnonzero(self.recorded == t)[0]) for t in np.atleast_1d(keep)]
        return replace(
            self,
            errors=self.errors[rows].copy(),
            commands=self.commands[rows].copy(),
            record="last" if len(rows) == 1 else ("rms" if not rows else "all"),
            recorded=self.recorded[rows].copy(),
        )

    @property
    def trials(self) -> int:
        """Number of trials recorded."""
        return int(self.rms.shape[0])

    @property
    def wall_time(self) -> float:
        """Total wall time of the recorded trials, s."""
        return float(np.sum(self.trial_seconds))

    @property
    def divergence_onset(self) -> int | None:
        """First trial whose RMS exceeds twice the running minimum, or where the env reported
        divergence (whichever comes first); ``None`` if neither happened."""
        by_rms = divergence_onset(self.rms)
        flagged = np.flatnonzero(self.diverged)
        candidates = [
            c for c in (by_rms, int(flagged[0]) if flagged.size else None) if c is not None
        ]
        return min(candidates) if candidates else None

    def save(self, path: str | Path) -> Path:
        """Write the history to a NumPy ``.npz`` archive (metadata as JSON text)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = (
                path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")
            )
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **self.members())
        return path

    def members(self) -> dict[str, np.ndarray]:
        """The arrays :meth:`save` writes (metadata as JSON text), by name (``tool_rms``
        only when the history has one)."""
        tool = {} if self.tool_rms is None else {"tool_rms": self.tool_rms}
        return {
            **tool,
            "rms": self.rms,
            "rms_per_joint": self.rms_per_joint,
            "errors": self.errors,
            "commands": self.commands,
            "diverged": self.diverged,
            "reference": self.reference,
            "dt": np.float64(self.dt),
            "trial_seconds": self.trial_seconds,
            "interrupted": np.bool_(self.interrupted),
            "metadata": np.str_(json.dumps(self.metadata, default=json_default)),
            "probe": self.probe,
            "record": np.str_(self.record),
            "recorded": self.recorded,
        }

    @classmethod
    def from_members(cls, data: Any, source: str = "the archive") -> History:
        """The history of :meth:`members`' arrays (``data``: a mapping such as an open npz);
        ``ValueError`` naming ``source`` when a field is missing."""
        files = set(data.keys()) if hasattr(data, "keys") else set(data.files)
        missing = sorted(set(_NPZ_FIELDS) - files)
        if missing:
            raise ValueError(f"{source} is not a History archive: it has no {missing}")
        return cls(
            rms=data["rms"],
            rms_per_joint=data["rms_per_joint"],
            errors=data["errors"],
            commands=data["commands"],
            diverged=data["diverged"],
            reference=data["reference"],
            dt=float(data["dt"]),
            trial_seconds=data["trial_seconds"],
            interrupted=bool(data["interrupted"]),
            metadata=json.loads(str(data["metadata"])),
            probe=data["probe"] if "probe" in files else None,
            record=str(data["record"]) if "record" in files else "all",
            recorded=data["recorded"] if "recorded" in files else None,
            tool_rms=data["tool_rms"] if "tool_rms" in files else None,
        )

    @classmethod
    def load(cls, path: str | Path) -> History:
        """Read a history written by :meth:`save` (``.npz``; files from before ``probe`` or
        ``record`` existed load with no probe trials and every trial recorded) or a campaign
        log (HDF5, ``run_campaign(..., log=path)``; readable while the campaign runs).

        Raises ``ValueError`` naming the file when it is neither (truncated, foreign, or
        missing a field)."""
        path = Path(path)
        with path.open("rb") as f:
            magic = f.read(8)
        if magic == _HDF5_MAGIC:
            from ilc_gym.trial_log import read_log

            return cls(**read_log(path))
        if not magic.startswith(b"PK"):
            raise ValueError(
                f"{path} is not a History file (an .npz from History.save or an HDF5 log "
                "from run_campaign(log=...))"
            )
        try:
            with np.load(path, allow_pickle=False) as data:
                return cls.from_members(data, str(path))
        except (zipfile.BadZipFile, EOFError, OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{path} is not a readable History archive ({exc})") from None
        except ValueError as exc:  # numpy: object arrays, bad headers
            if str(exc).startswith(str(path)):
                raise
            raise ValueError(f"{path} is not a readable History archive ({exc})") from None

    def to_csv(self, path: str | Path) -> Path:
        """Write one row per trial: trial, rms, rms_<joint>..., diverged, seconds."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        n = self.rms_per_joint.shape[1]
        names = self.metadata.get("joint_names") or [str(i) for i in range(n)]
        if len(names) != n:
            raise ValueError(
                f"metadata['joint_names'] has {len(names)} names but the history has {n} "
                f"joints: {names!r}"
            )
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(
                ["trial", "rms", *(f"rms_{name}" for name in names), "diverged", "seconds"]
            )
            for j in range(self.trials):
                writer.writerow(
                    [
                        j,
                        repr(float(self.rms[j])),
                        *(repr(float(v)) for v in self.rms_per_joint[j]),
                        int(self.diverged[j]),
                        repr(float(self.trial_seconds[j])),
                    ]
                )
        return path


class _Recorder:
    """The arrays of a campaign of ``trials`` trials, kept as ``record`` says."""

    def __init__(self, record: str, trials: int, p: int, n: int) -> None:
        self.record = record
        rows = {"all": trials, "last": 1, "rms": 0}[record]
        self.errors = np.empty((rows, p, n))
        self.commands = np.empty((rows, p, n))
        self.rms = np.empty(trials)
        self.rms_per_joint = np.empty((trials, n))
        self.diverged = np.zeros(trials, dtype=bool)
        self.seconds = np.zeros(trials)
        self.probes = np.zeros(trials, dtype=bool)
        self.tool_rms = np.full(trials, np.nan)
        self.has_tool = False
        self.last = -1

    def store(self, j: int, error: np.ndarray, info: dict[str, Any], probe: bool) -> None:
        row = {"all": j, "last": 0, "rms": None}[self.record]
        if row is not None:
            self.errors[row] = error
            self.commands[row] = info["command"]
        self.last = j
        self.rms[j] = info["rms"]
        self.rms_per_joint[j] = info["rms_per_joint"]
        self.diverged[j] = bool(info["diverged"])
        self.probes[j] = probe
        if "tool_rms" in info:
            self.tool_rms[j] = info["tool_rms"]
            self.has_tool = True

    def restore(self, history: History) -> None:
        """Fill the first trials from a checkpoint's history (same ``record``)."""
        k = history.trials
        self.rms[:k], self.rms_per_joint[:k] = history.rms, history.rms_per_joint
        self.diverged[:k], self.seconds[:k], self.probes[:k] = (
            history.diverged,
            history.trial_seconds,
            history.probe,
        )
        if history.tool_rms is not None:
            self.tool_rms[:k], self.has_tool = history.tool_rms, True
        rows = history.errors.shape[0]
        self.errors[:rows] = history.errors
        self.commands[:rows] = history.commands
        self.last = k - 1

    def history(self, done: int, reference, dt, interrupted, metadata) -> History:
        if self.record == "all":
            rows, recorded = slice(0, done), None
        elif self.record == "last" and done:
            rows, recorded = slice(0, 1), [self.last]
        else:
            rows, recorded = slice(0, 0), []
        return History(
            rms=self.rms[:done].copy(),
            rms_per_joint=self.rms_per_joint[:done].copy(),
            errors=self.errors[rows].copy(),
            commands=self.commands[rows].copy(),
            diverged=self.diverged[:done].copy(),
            reference=reference,
            dt=dt,
            trial_seconds=self.seconds[:done].copy(),
            interrupted=interrupted,
            metadata=metadata,
            probe=self.probes[:done].copy(),
            record=self.record,
            recorded=recorded,
            tool_rms=self.tool_rms[:done].copy() if self.has_tool else None,
        )


def _check_trials(trials: Any, record: str) -> None:
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise ValueError(f"trials must be a positive integer, got {trials!r}")
    if record not in RECORDS:
        raise ValueError(f"record must be one of {RECORDS}, got {record!r}")


class _Campaign:
    """One campaign between its trials, for :func:`run_campaign` and :func:`run_campaigns`:
    its agent and next command, its :class:`_Recorder`, its log and its checkpoint.

    The loop that owns the env(s) calls :meth:`start` after the seeded reset, :meth:`begin`
    for the first command, then per trial j: :meth:`store` (the step's error (p, n) and
    info), :meth:`learn` (the next command) and :meth:`end_trial` (its time, log,
    checkpoint), and finally :meth:`close` and :meth:`history`. Construction loads ``resume``
    (so ``seed`` is the checkpoint's) and checks the arguments, before any env is touched.
    """

    def __init__(
        self,
        agent: Agent | None,
        trials: int,
        seed: int | None,
        record: str,
        stop_on_divergence: bool,
        checkpoint: str | Path | None,
        resume: str | Path | None,
    ) -> None:
        self.saved = None
        if resume is not None:
            from ilc_gym.checkpoint import load_checkpoint

            self.saved = load_checkpoint(resume, agent)
            agent, seed = self.saved.agent, self.saved.seed
            if self.saved.history.record != record:
                raise ValueError(
                    f"{resume} recorded with record={self.saved.history.record!r}, not {record!r}"
                )
            if self.saved.history.trials >= trials:
                raise ValueError(
                    f"{resume} already holds {self.saved.history.trials} trials; ask for more "
                    "than that"
                )
        elif agent is None:
            raise ValueError("agent is required unless resume= names a checkpoint")
        if checkpoint is not None:
            from ilc_gym.agents import ILCAgent

            if not isinstance(agent, ILCAgent):
                raise TypeError(
                    f"checkpoint= needs an ILCAgent law (its state is saved), got a "
                    f"{type(agent).__name__}"
                )
        self.agent, self.seed, self.trials, self.record = agent, seed, int(trials), record
        self.stop_on_divergence = stop_on_divergence
        self.checkpoint, self.resume = checkpoint, resume
        self.trial_log: Any = None
        self.first = self.done = self.logged = 0
        self.stopped = False

    def start(
        self,
        env: Any,
        reference: np.ndarray,
        dt: float,
        joint_names: Sequence[str],
        metadata: dict[str, Any] | None,
        log: str | Path | None,
    ) -> None:
        """After the seeded reset of ``env`` (the env whose state a checkpoint saves and
        ``resume`` loads): the recorder, the resumed trials and the log."""
        self.env, self.reference, self.dt = env, np.asarray(reference, dtype=float), float(dt)
        p, n = self.reference.shape
        self.meta = dict(metadata or {})
        self.meta.setdefault("joint_names", list(joint_names))
        self.rec = _Recorder(self.record, self.trials, p, n)
        if self.saved is not None:
            if not np.array_equal(self.saved.history.reference, self.reference):
                raise ValueError(f"{self.resume} was saved on an env with another reference")
            self.rec.restore(self.saved.history)
            self.meta = {**self.saved.history.metadata, **self.meta}
            self.first = self.done = self.logged = self.saved.history.trials
            _load_env_state(env, self.saved.env_state)
        if log is not None:
            from ilc_gym.trial_log import TrialLog

            self.trial_log = TrialLog(log, self.reference, self.dt, self.meta)

    def begin(self) -> None:
        """The command of the first trial to run (the checkpoint's, or ``agent.reset``)."""
        if self.saved is not None:
            self.command, self.probe = self.saved.command, self.saved.probe
        else:
            self.command = np.asarray(self.agent.reset(self.reference, self.dt), dtype=float)
            self.probe = bool(getattr(self.agent, "last_was_probe", False))

    @property
    def running(self) -> bool:
        """Whether trials remain (not all asked for have run, and no divergence stop)."""
        return self.done < self.trials and not self.stopped

    def store(self, j: int, error: np.ndarray, info: dict[str, Any], seconds: float) -> None:
        """Record trial ``j`` (its error, step info and time so far, s)."""
        self.rec.store(j, error, info, self.probe)
        self.error, self.applied = error, info["command"]
        # trial j is recorded, its time so far included (an interrupt in the update that
        # follows keeps it with the time of its step)
        self.rec.seconds[j] = seconds
        self.done = j + 1
        self.stopped = bool(self.rec.diverged[j]) and self.stop_on_divergence

    def learn(self) -> None:
        """The next trial's command from the stored trial's error (if a next trial runs)."""
        if self.running:
            self.command = np.asarray(self.agent.update(self.error), dtype=float)
            self.probe = bool(getattr(self.agent, "last_was_probe", False))

    def end_trial(self, seconds: float) -> None:
        """The stored trial's whole time (s), then its log entry and the checkpoint."""
        j = self.done - 1
        self.rec.seconds[j] = seconds
        if self.trial_log is not None:
            _log_trial(self.trial_log, self.rec, j, self.error, self.applied)
            self.logged = j + 1
        if self.checkpoint is not None and self.running:
            from ilc_gym.checkpoint import save_checkpoint

            history = self.rec.history(self.done, self.reference, self.dt, False, self.meta)
            save_checkpoint(
                self.checkpoint,
                self.agent,
                history,
                self.command,
                self.probe,
                self.env,
                self.seed,
            )

    def close(self, completed: bool) -> None:
        """Close the log (a trial interrupted in its update is logged first)."""
        if self.trial_log is not None:
            if self.logged < self.done:
                _log_trial(self.trial_log, self.rec, self.done - 1, self.error, self.applied)
            self.trial_log.close("finished" if completed else "interrupted")

    def history(self, interrupted: bool) -> History:
        return self.rec.history(self.done, self.reference, self.dt, interrupted, self.meta)


def run_campaign(
    env: Any,
    agent: Agent | None,
    trials: int,
    seed: int | None = None,
    progress: bool = False,
    *,
    stop_on_divergence: bool = True,
    interruptible: bool = False,
    metadata: dict[str, Any] | None = None,
    record: str = "all",
    log: str | Path | None = None,
    checkpoint: str | Path | None = None,
    resume: str | Path | None = None,
) -> History:
    """Run ``trials`` trials of ``env`` with ``agent`` and return their :class:`History`.

    Args:
        env: a trial-contract env (``ILCLinear-v0``, ``ILCScara-v0`` or any env whose episode
            is one trial), as made by ``gymnasium.make`` or constructed directly.
        agent: an object with ``reset(reference, dt) -> command`` and
            ``update(error) -> command``, arrays of shape (p, n) (``None`` with ``resume``:
            the checkpoint's agent).
        trials: number of trials of the whole campaign (≥ 1; with ``resume``, including the
            trials the checkpoint already holds).
        seed: seeds the env's first ``reset`` (and so the whole campaign).
        progress: show a tqdm progress bar with the latest RMS.
        stop_on_divergence: end the campaign after a trial the env reports as diverged.
        interruptible: a KeyboardInterrupt (Ctrl-C) ends the campaign and returns what
            finished, with ``interrupted=True``, instead of propagating.
        metadata: stored in ``History.metadata`` (the env's joint names are added).
        record: what the returned History keeps of each trial (:data:`RECORDS`): ``"all"``
            (errors and commands of every trial, 2·trials·p·n floats), ``"rms"`` (only the
            RMS, per joint RMS and flags: memory independent of the trial length) or
            ``"last"`` (those plus the last trial's error and command).
        log: an HDF5 file receiving every trial, all arrays, as it ends
            (:mod:`ilc_gym.trial_log`; flushed per trial, readable with ``History.load``
            while the campaign runs), whatever ``record`` says.
        checkpoint: a file rewritten atomically after every trial with what ``resume``
            needs (:mod:`ilc_gym.checkpoint`; the agent must be an ``ILCAgent``).
        resume: a checkpoint file: continue that campaign (same env configuration, agent
            law and ``record``); trials k+1… equal the uninterrupted campaign's bit for bit.
    """
    _check_trials(trials, record)
    campaign = _Campaign(agent, trials, seed, record, stop_on_divergence, checkpoint, resume)
    _, info = env.reset(seed=campaign.seed)
    campaign.start(env, info["reference"], info["dt"], info.get("joint_names", []), metadata, log)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(
            total=trials,
            desc=str(metadata.get("agent", "campaign")) if metadata else "campaign",
            unit="trial",
            leave=False,
        )
    interrupted = completed = False
    try:
        start = time.perf_counter()
        campaign.begin()
        if bar is not None:
            bar.update(campaign.first)
        for j in range(campaign.first, trials):
            if j > 0:
                env.reset()
            error, _, _, _, step_info = env.step(campaign.command)
            campaign.store(j, error, step_info, time.perf_counter() - start)
            campaign.learn()
            now = time.perf_counter()
            campaign.end_trial(now - start)
            start = now
            if bar is not None:
                bar.update(1)
                bar.set_postfix(rms=f"{campaign.rec.rms[j]:.3g}")
            if not campaign.running:
                break
        completed = True
    except KeyboardInterrupt:
        if not interruptible:
            raise
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
        campaign.close(completed)
    return campaign.history(interrupted)


def _per_campaign(value: Any, count: int, name: str) -> list[Any]:
    """``value`` as ``count`` entries: ``None`` → all ``None``, else a sequence of that many
    (``ValueError`` otherwise)."""
    if value is None:
        return [None] * count
    if isinstance(value, (str, Path)):
        raise ValueError(f"{name} must be a sequence of {count} paths (one per sub-env)")
    entries = list(value)
    if len(entries) != count:
        raise ValueError(f"{name} must have {count} entries (one per sub-env), got {len(entries)}")
    return entries


def run_campaigns(
    vector_env: Any,
    agents: Sequence[Agent | None],
    trials: int,
    seeds: Sequence[int | None],
    progress: bool = False,
    *,
    stop_on_divergence: bool = True,
    interruptible: bool = False,
    metadata: dict[str, Any] | Sequence[dict[str, Any]] | None = None,
    record: str = "all",
    log: Sequence[str | Path | None] | None = None,
    checkpoint: Sequence[str | Path | None] | None = None,
    resume: Sequence[str | Path | None] | None = None,
) -> list[History]:
    """Run one campaign per sub-env of ``vector_env`` at once and return their histories.

    Sub-env k runs ``trials`` trials with ``agents[k]``, its first reset seeded with
    ``seeds[k]``; each vector step is one trial of every sub-env, so the robots of a batched
    world (``gymnasium.make_vec("ILCScara-v0", num_envs=N,
    vectorization_mode="vector_entry_point")``) share its physics steps. History k equals
    :func:`run_campaign` on a single env of the same configuration with ``seeds[k]`` and the
    same ``log``/``checkpoint``/``resume`` files (every field but ``trial_seconds``, which is
    the vector step's time shared equally among the campaigns still running plus the agent's
    own update), and writes the same files.

    Args:
        vector_env: a Gymnasium ``VectorEnv`` of trial-contract sub-envs whose
            ``metadata["autoreset_mode"]`` is ``AutoresetMode.DISABLED`` (every step ends
            every episode; this loop resets between trials, as :func:`run_campaign` does);
            with ``checkpoint`` or ``resume`` its ``unwrapped.envs`` must be the sub-envs
            (as :class:`~ilc_gym.envs.trial_vector.TrialVectorEnv`'s are).
        agents: one agent per sub-env (``reset``/``update`` on (p, n) arrays; ``None`` where
            ``resume`` names a checkpoint: its agent).
        trials: trials per campaign (≥ 1; with ``resume``, including the checkpoint's).
        seeds: one seed per sub-env (``None``: unseeded; a resumed campaign's is its
            checkpoint's).
        progress: a tqdm bar over the vector steps.
        stop_on_divergence: a campaign ends after a trial its sub-env reports as diverged;
            its sub-env keeps stepping with its last command (results discarded) until every
            campaign has ended. So do the sub-envs of campaigns that resumed later and have
            run all their trials.
        interruptible: a KeyboardInterrupt returns what finished: every campaign that still
            had trials to run is ``interrupted``, with its trials so far (a trial whose
            agent update was interrupted kept, as :func:`run_campaign` keeps it).
        metadata: one dict for every history, or one per sub-env (the joint names are added).
        record: as :func:`run_campaign`'s (:data:`RECORDS`).
        log: ``None`` or one HDF5 file (or ``None``) per campaign, as :func:`run_campaign`'s.
        checkpoint: ``None`` or one checkpoint file (or ``None``) per campaign, rewritten
            after each of its trials, as :func:`run_campaign`'s.
        resume: ``None`` or one checkpoint file (or ``None``: a new campaign) per sub-env;
            campaigns resumed at different trials run side by side, each from its own.
    """
    from gymnasium.vector import AutoresetMode

    _check_trials(trials, record)
    count = int(vector_env.num_envs)
    agents, seeds = list(agents), list(seeds)
    if len(agents) != count or len(seeds) != count:
        raise ValueError(
            f"need one agent and one seed per sub-env ({count}), got {len(agents)} agents "
            f"and {len(seeds)} seeds"
        )
    logs = _per_campaign(log, count, "log")
    checkpoints = _per_campaign(checkpoint, count, "checkpoint")
    resumes = _per_campaign(resume, count, "resume")
    mode = vector_env.metadata.get("autoreset_mode")
    if mode != AutoresetMode.DISABLED:
        raise ValueError(
            f"run_campaigns needs a vector env with autoreset disabled "
            f"(AutoresetMode.DISABLED), got autoreset_mode={mode!r}"
        )
    if metadata is None or isinstance(metadata, dict):
        metas = [dict(metadata or {}) for _ in range(count)]
    else:
        metas = [dict(m) for m in metadata]
        if len(metas) != count:
            raise ValueError(f"metadata must be one dict or {count} dicts, got {len(metas)}")
    sub_envs: list[Any] = [None] * count
    if any(c is not None for c in (*checkpoints, *resumes)):
        sub_envs = list(getattr(vector_env.unwrapped, "envs", ()))
        if len(sub_envs) != count:
            raise TypeError(
                "checkpoint= and resume= need a vector env whose unwrapped.envs are its "
                f"{count} sub-envs (a TrialVectorEnv), got {type(vector_env.unwrapped).__name__}"
            )
    campaigns = [
        _Campaign(
            agents[k],
            trials,
            seeds[k],
            record,
            stop_on_divergence,
            checkpoints[k],
            resumes[k],
        )
        for k in range(count)
    ]
    _, info = vector_env.reset(seed=[c.seed for c in campaigns])
    references = np.asarray(info["reference"], dtype=float)
    names = np.asarray(info["joint_names"])
    try:
        for k, campaign in enumerate(campaigns):
            campaign.start(
                sub_envs[k],
                references[k].copy(),
                float(np.asarray(info["dt"])[k]),
                list(names[k]),
                metas[k],
                logs[k],
            )
    except BaseException:
        for campaign in campaigns:
            campaign.close(False)
        raise
    firsts = np.array([c.first for c in campaigns])
    steps = int(np.max(trials - firsts))
    interrupted = False
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=steps, desc=f"{count} campaigns", unit="trial", leave=False)
    running = list(range(count))
    try:
        start = time.perf_counter()
        for campaign in campaigns:
            campaign.begin()
        shared = (time.perf_counter() - start) / count
        for s in range(steps):
            start = time.perf_counter()
            if s > 0:
                vector_env.reset()
            elif np.any(firsts > 0):  # resumed campaigns: the reset after the loaded state
                vector_env.reset(options={"reset_mask": firsts > 0})
            errors, _, _, _, infos = vector_env.step(np.stack([c.command for c in campaigns]))
            shared += (time.perf_counter() - start) / len(running)
            for k in running:  # every trial of this step recorded before any update
                step_info = {key: infos[key][k] for key in _STORED_INFO if key in infos}
                campaigns[k].store(int(firsts[k]) + s, errors[k], step_info, shared)
            for k in running:
                start = time.perf_counter()
                campaigns[k].learn()
                campaigns[k].end_trial(shared + time.perf_counter() - start)
            shared = 0.0
            running = [k for k in running if campaigns[k].running]
            if bar is not None:
                bar.update(1)
            if not running:
                break
    except KeyboardInterrupt:
        if not interruptible:
            raise
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
        for campaign in campaigns:
            campaign.close(not campaign.running)
    return [c.history(interrupted and c.running) for c in campaigns]


_STORED_INFO = ("command", "rms", "rms_per_joint", "diverged", "tool_rms")
"""The step-info keys a :class:`_Recorder` reads (``tool_rms`` only when the env has it)."""


def _log_trial(trial_log: Any, rec: _Recorder, j: int, error: np.ndarray, command) -> None:
    trial_log.write(
        errors=error,
        commands=command,
        rms_per_joint=rec.rms_per_joint[j],
        diverged=rec.diverged[j],
        trial_seconds=rec.seconds[j],
        probe=rec.probes[j],
        rms=rec.rms[j],
    )


def _load_env_state(env: Any, state: dict[str, Any]) -> None:
    base = getattr(env, "unwrapped", env)
    if hasattr(base, "load_campaign_state"):
        base.load_campaign_state(state)
    else:
        base.np_random.bit_generator.state = state["bit_generator"]
