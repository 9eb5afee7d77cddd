"""``ILCLinearSchedule-v0`` / ``ILCScaraSchedule-v0`` / ``ILCArm6Schedule-v0``: learning a
gain/cutoff schedule over trials.

One step of the schedule env is one trial of a trial-contract base env with a parametric ILC law
inside; one episode is a whole campaign. The campaign score, which the rewards add up to, is
defined by :func:`ilc_gym.metrics.campaign_score` so that the hand-designed laws can be scored
the same way. The laws it drives, its two action maps and their argument rules are in
:mod:`ilc_gym.rl.schedule_map`.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from ilc_gym.agents.task import Task, task_from_env
from ilc_gym.rl.families import default_family
from ilc_gym.rl.features import OBS_BOUND, check_level, error_features
from ilc_gym.rl.schedule_map import (
    ACTION_MAPS,
    DEFAULT_CUTOFF_OCTAVES,
    DEFAULT_GAIN_OCTAVES,
    SCHEDULED_LAWS,
    AbsoluteMap,
    ResidualMap,
    ScheduledLaw,
    absolute_law,
    check_env_arguments,
    check_law,
    residual_law,
)
from ilc_gym.rl.variations import Variation, VariationFamily
from ilc_gym.validation import options as check_options

__all__ = [
    "ACTION_MAPS",
    "DEFAULT_CUTOFF_OCTAVES",
    "DEFAULT_GAIN_OCTAVES",
    "SCHEDULED_LAWS",
    "ILCArm6ScheduleEnv",
    "ILCLinearScheduleEnv",
    "ILCScaraScheduleEnv",
    "ScheduleEnv",
    "ScheduledLaw",
]

_RESET_OPTIONS = ("variation", "base_seed")


def _map_parameter(kind: type, name: str, doc: str) -> property:
    """A read-only attribute of the env: the parameter ``name`` of its action map, which must
    be a ``kind`` (:class:`ResidualMap` or :class:`AbsoluteMap`)."""

    def get(self: ScheduleEnv) -> Any:
        if not isinstance(self._map, kind):
            raise AttributeError(f"{name}: the {self.action_map!r} action map has no {name}")
        return getattr(self._map, name)

    return property(get, doc=doc)


class ScheduleEnv(gym.Env):
    """A learned tuner's view of ILC: one step sets one trial's learning gain and cutoff.

    ## Description

    Each episode is a campaign of ``trials`` trials of a trial-contract base env (``base_env``,
    any env id whose episode is one trial, e.g. ``ILCLinear-v0`` or ``ILCScara-v0``) with a
    parametric learning law inside (``law``; default paper 000's phase-lead law with a
    zero-phase windowed-sinc cutoff, eq. 10; or paper 002's D-type family with the DFT cutoff
    on the command, :data:`SCHEDULED_LAWS`; the schedule reaches the law through its
    per-trial overrides, ``update(error, gain=γ_j, cutoff_hz=f_j)``). ``reset`` draws this
    episode's variation of the base env (plant parameters, reference, noise) from ``np_random``
    (:mod:`ilc_gym.rl.variations`), builds the base env for it and runs the first trial with
    u_0 = y_d (nothing is learned yet). Every ``step(action)`` then sets the gain γ_j and the
    cutoff f_j, updates u_j = law(u_{j−1}, e_{j−1}; γ_j, f_j) and runs trial j.

    ## Action Space

    ``Box(-1, 1, shape=(2,) or (2n,), float32)``: [gain, cutoff], or with ``per_joint=True``
    [gain_1..gain_n, cutoff_1..cutoff_n]. Two maps (``action``):

    ``"residual"`` (default): the action scales the catalogue's law around its defaults,

    - gain γ = γ₀·2^(a_g·k_g) (``gain_octaves`` k_g, a number or (down, up), default (3, 1):
      γ₀/8 … 2γ₀; never negative; far down, where a gain that falls with the trials beats
      any fixed one under trial-varying disturbances),
    - cutoff f = min(f₀·2^(a_f·k_f), f_N) (``cutoff_octaves`` k_f, default 2: f₀/4 … 4f₀,
      capped at the Nyquist frequency f_N = 1/(2 dt), where the kernel is the unit impulse),

    where γ₀, f₀ (and the law's other parameters, e.g. phase lead's l) are
    :func:`ilc_gym.agents.catalogue.default_parameters` of the law on the designer's task:
    :func:`ilc_gym.agents.task_from_env` of the base env of the family's nominal variation,
    the task the hand-designed laws of :mod:`ilc_gym.rl.evaluation` get (paper 000's set-up on
    both built-in families: phase lead γ₀ = 1, l = 5, f₀ = 15 Hz, no model needed). So the
    zero action *is* the catalogue law: the same commands, bit for bit. The task is computed
    once per env, so a law whose defaults need a model identifies it once.

    ``"absolute"``: each entry a ∈ [−1, 1] maps, with s = (a + 1)/2, to

    - gain γ = γ_min + s·(γ_max − γ_min) (linear; ``gain_range``, default the law's: (0, 2)
      for the phase-lead law, whose paper uses 1; 0 stops learning),
    - cutoff f = f_min·(f_max/f_min)^s (log scale; ``cutoff_range_hz``, default
      (f_N/50, f_N): no filtering at the top), with the law's other parameters from
      :data:`SCHEDULED_LAWS` and ``law_kwargs``.

    Values outside [−1, 1] are clipped; NaN/inf, complex values or a wrong shape raise
    ``ValueError``.

    ## Observation Space

    ``Box(-10, 10, shape=(n·(3 + 2^M) + 1 + action_dim,), float32)``: the features of the last
    trial's error (:func:`ilc_gym.rl.features.error_features`: per joint, log10 RMS relative
    to the first trial, log10 RMS relative to the previous trial, the correlation of the last
    two trials' errors — near 1 while the error repeats, ≤ 0 at the floor of a trial-varying
    disturbance —, log10 share of the error energy in each of the 2^M wavelet-packet bands),
    then the trial fraction j/(trials − 1), then the previous action (zeros after ``reset``).

    ## Rewards

    r_j = (T − j)/(T − 1) · log10(rms_{j−1}/rms_j), T = ``trials``: this trial's improvement
    in decades, counted once for every trial of the campaign from j on. The undiscounted
    return is then exactly :func:`ilc_gym.metrics.campaign_score`, the mean over trials 1..T−1 of
    L_j = log10(rms_0/rms_j) (decades below the first trial), because
    Σ_j L_j = Σ_i (T − i)·log10(rms_{i−1}/rms_i): a campaign that converges faster or lower
    scores higher, and each reward is the immediate effect of its action. A terminated
    (diverged) campaign scores as if it stayed at its last level, with no extra penalty term.

    ## Starting State

    The base env's variation and its seed come from ``np_random`` (or from the reset
    options ``variation`` and ``base_seed``); the first trial has run when ``reset`` returns.

    ## Episode End

    Truncated after trial ``trials − 1`` (the campaign is complete). Terminated when trial j
    diverges: rms_j > ``divergence_factor``·rms_0, or the base env flags ``diverged``.

    ## Info

    ``reset``: ``trial`` (0), ``rms``, ``rms_per_joint``, ``variation`` (the description of the
    draw), ``base_seed``. ``step``: ``trial``, ``rms``, ``rms_per_joint``, ``gain`` (n,),
    ``cutoff_hz`` (n,), ``level`` (L_j), ``diverged``; on the last step also ``score``
    (the campaign score).

    ## Arguments

    - ``base_env``: the trial-contract env id (default ``"ILCLinear-v0"``); ``base_kwargs``:
      its fixed keyword arguments.
    - ``variations``: ``"default"`` (the base env's built-in family, see
      :func:`ilc_gym.rl.families.default_family`; none for unknown ids), ``None`` (no
      randomization) or a family object; ``split``: ``"train"`` or ``"test"`` (held-out
      references).
    - ``law``: ``"phase-lead"`` (default), ``"d-type"``, ``"approx-d-type"`` or
      ``"unit-gain-d-type"`` (:data:`SCHEDULED_LAWS`); ``law_kwargs``: its arguments (phase
      lead: ``lead`` 5, ``window`` 21, ``normalize`` False; the D-type family: the agent's own).
    - ``trials``: campaign length, ≥ 2 (default 50); ``per_joint``: one gain and cutoff per
      joint (default False: shared).
    - ``action``: ``"residual"`` (default) or ``"absolute"`` (see Action Space);
      ``gain_octaves``, ``cutoff_octaves``: the residual ranges k_g, k_f; ``gain_range``,
      ``cutoff_range_hz``: the absolute ranges (each pair only with its map).
    - ``level``, ``wavelet``: the packet decomposition of the features (default 3, ``"db4"``).
    - ``divergence_factor``: see Episode End (default 10).

    ## Version History

    - v0: initial release; residual actions (the new default, ``action="residual"``) added,
      the original map kept as ``action="absolute"``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(
        self,
        base_env: str = "ILCLinear-v0",
        *,
        base_kwargs: dict[str, Any] | None = None,
        variations: str | VariationFamily | None = "default",
        split: str = "train",
        law: str = "phase-lead",
        law_kwargs: dict[str, Any] | None = None,
        trials: int = 50,
        per_joint: bool = False,
        action: str = "residual",
        gain_octaves: float | tuple[float, float] = DEFAULT_GAIN_OCTAVES,
        cutoff_octaves: float = DEFAULT_CUTOFF_OCTAVES,
        gain_range: tuple[float, float] | None = None,
        cutoff_range_hz: tuple[float, float] | None = None,
        level: int = 3,
        wavelet: str = "db4",
        divergence_factor: float = 10.0,
    ) -> None:
        check_env_arguments(base_env, split, trials, divergence_factor)
        self.base_env_id = base_env
        self.base_kwargs = dict(base_kwargs or {})
        self.family = default_family(base_env) if variations == "default" else variations
        if isinstance(self.family, str):
            raise ValueError(f'variations must be "default", None or a family, got {variations!r}')
        self.split = split
        self.trials = int(trials)
        self.per_joint = bool(per_joint)
        self.divergence_factor = float(divergence_factor)
        check_law(law, law_kwargs)
        self.law_name = law
        self.law_kwargs = dict(law_kwargs or {})
        self.wavelet = wavelet
        self._base: gym.Env | None = None
        self._base_variation: Variation | None = None
        self._probe_trial(level)
        self._set_action_map(
            action,
            gain_octaves,
            cutoff_octaves,
            {"gain_range": gain_range, "cutoff_range_hz": cutoff_range_hz},
        )
        self._params = self.n if self.per_joint else 1
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2 * self._params,), dtype=np.float32)
        dim = self.n * (3 + 2**self.level) + 1 + 2 * self._params
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(dim,), dtype=np.float32)
        self._ready = False

    # -- set-up -----------------------------------------------------------------------------
    def _probe_trial(self, level: int) -> None:
        """Reset the base env of the family's nominal variation (of the base env itself
        without a family) once: the designer's task, the trial's shape (p, n), dt and joint
        names, and the packet level of the features checked against p."""
        probe = self.family.nominal() if self.family is not None else Variation()
        _, info = self._make_base(probe).reset(seed=0)
        self._designer_task = task_from_env(self._base)
        self.p, self.n = np.shape(info["reference"])
        self.dt = float(info["dt"])
        self.joint_names = list(info["joint_names"])
        self.level = check_level(level, self.p, self.wavelet)

    def _set_action_map(
        self, action: str, gain_octaves: Any, cutoff_octaves: Any, ranges: dict[str, Any]
    ) -> None:
        """Check ``action`` and build its map with the law: ``law``, ``law_parameters`` (the
        catalogue's, ``None`` for the absolute map) and the map's parameters (``ranges``: the
        absolute map's ``gain_range`` and ``cutoff_range_hz`` as given)."""
        if action not in ACTION_MAPS:
            raise ValueError(f"action must be one of {ACTION_MAPS}, got {action!r}")
        self.action_map = action
        if action == "residual":
            self.law, self.law_parameters, self._map = residual_law(
                self.law_name,
                self.designer_task(),
                self.law_kwargs,
                n=self.n,
                dt=self.dt,
                gain_octaves=gain_octaves,
                cutoff_octaves=cutoff_octaves,
                ranges=ranges,
            )
        else:
            self.law, self.law_parameters, self._map = absolute_law(
                self.law_name, self.law_kwargs, dt=self.dt, **ranges
            )

    # the action map's parameters, read from it (AttributeError on the other map)
    gain_octaves = _map_parameter(
        ResidualMap, "gain_octaves", "(down, up) octaves k_g of the residual map."
    )
    cutoff_octaves = _map_parameter(ResidualMap, "cutoff_octaves", "k_f of the residual map.")
    nominal_gain = _map_parameter(ResidualMap, "nominal_gain", "γ₀ (n,) of the residual map.")
    nominal_cutoff_hz = _map_parameter(
        ResidualMap, "nominal_cutoff_hz", "f₀ (n,) of the residual map, Hz."
    )
    gain_range = _map_parameter(AbsoluteMap, "gain_range", "(γ_min, γ_max) of the absolute map.")
    cutoff_range_hz = _map_parameter(
        AbsoluteMap, "cutoff_range_hz", "(f_min, f_max) of the absolute map, Hz."
    )

    def designer_task(self) -> Task:
        """The :class:`~ilc_gym.agents.Task` the catalogue designs the law for: that of the
        base env of the family's nominal variation (of the base env itself without a
        family), taken once when the env is built (models a law needs are identified once)."""
        return self._designer_task

    def base_env_kwargs(self, variation: Variation) -> dict[str, Any]:
        """The keyword arguments of the base env for ``variation``: ``base_kwargs`` updated
        with the variation's."""
        return {**self.base_kwargs, **variation.env_kwargs}

    def make_base_env(self, variation: Variation) -> gym.Env:
        """A new base env for ``variation`` (the caller closes it)."""
        return gym.make(
            self.base_env_id, disable_env_checker=True, **self.base_env_kwargs(variation)
        )

    def _make_base(self, variation: Variation) -> gym.Env:
        """The base env for ``variation`` (kept when the variation is the one it was built for)."""
        if self._base is not None and variation is self._base_variation:
            return self._base
        if self._base is not None:
            self._base.close()
        self._base = self.make_base_env(variation)
        self._base_variation = variation
        return self._base

    def release_base(self) -> Variation:
        """Close the env's own base env and return the variation it was built for: for a
        runner that runs this env's trials on base envs of its own
        (:class:`ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv`). ``reset`` builds a new one
        if it is called again."""
        variation = self._base_variation
        if self._base is not None:
            self._base.close()
        self._base = None
        return variation

    # -- the action map -----------------------------------------------------------------------
    def schedule(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        """The (gain (n,), cutoff_hz (n,)) that ``action`` sets (see Action Space)."""
        if np.iscomplexobj(action):
            raise ValueError(
                "action must be real, got a complex array (its imaginary part would be lost)"
            )
        arr = np.asarray(action, dtype=np.float64)
        if arr.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"action must be finite, got {arr.tolist()}")
        a = np.clip(arr, -1.0, 1.0)
        a_gain = np.broadcast_to(a[: self._params], (self.n,))
        a_cut = np.broadcast_to(a[self._params :], (self.n,))
        return self._map.schedule(a_gain, a_cut)

    def action_for(self, gain: float, cutoff_hz: float) -> np.ndarray:
        """The action that sets ``gain`` and ``cutoff_hz`` on every joint (inverse map; in
        the residual map relative to joint 0's defaults)."""
        a_gain, a_cut = self._map.action(gain, cutoff_hz)
        for name, a in (("gain", a_gain), ("cutoff_hz", a_cut)):
            if not -1.0 - 1e-9 <= a <= 1.0 + 1e-9:
                raise ValueError(f"{name} is outside the action range, got {gain, cutoff_hz}")
        out = np.repeat([a_gain, a_cut], self._params).astype(np.float32)
        return np.clip(out, -1.0, 1.0)

    # -- episode ----------------------------------------------------------------------------
    # ``reset`` and ``step`` are the phases below run on the env's own base env; a runner that
    # owns the base envs (:class:`ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv`: the sub-envs
    # of one native vector env) runs the same phases around its own resets and trials:
    #   reset: begin_episode → base reset(seed=base_seed) → first_command → trial →
    #          first_trial_done
    #   step:  trial_command → base reset() → trial → trial_done
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        variation, base_seed = self.begin_episode(seed=seed, options=options)
        base = self._make_base(variation)
        _, base_info = base.reset(seed=base_seed)
        error, _, _, _, info = base.step(self.first_command(base_info))
        return self.first_trial_done(error, info)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        command = self.trial_command(action)
        self._base.reset()
        error, _, _, _, info = self._base.step(command)
        return self.trial_done(error, info)

    def begin_episode(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Variation, int]:
        """The first phase of ``reset``: seed ``np_random`` (with ``seed``), check the reset
        options, draw this episode's variation and the base env's seed (or take them from
        ``options``); returns (variation, base seed). The base env must then be the one of
        this variation, reset with this seed."""
        options = check_options(options)
        super().reset(seed=seed)
        unknown = sorted(set(options) - set(_RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset options {unknown}; known: {list(_RESET_OPTIONS)}")
        variation = options.get("variation")
        if variation is None:
            variation = (
                self.family.sample(self.np_random, self.split)
                if self.family is not None
                else self._base_variation or Variation()
            )
        base_seed = options.get("base_seed")
        if base_seed is None:
            base_seed = int(self.np_random.integers(2**31 - 1))
        self._ready = False
        self._episode = (variation, int(base_seed))
        return variation, int(base_seed)

    def first_command(self, base_info: dict[str, Any]) -> np.ndarray:
        """u_0 (p, n) of the episode from the base env's reset ``info`` (its ``reference``
        (p, n) and ``dt``, s), which must have the env's trial shape and dt."""
        reference = np.asarray(base_info["reference"], dtype=float)
        if reference.shape != (self.p, self.n) or not np.isclose(base_info["dt"], self.dt):
            raise ValueError(
                f"the variation changed the trial's shape or dt: {reference.shape}, "
                f"{base_info['dt']} (expected {(self.p, self.n)}, {self.dt})"
            )
        return self.law.reset(reference, self.dt)

    def first_trial_done(
        self, error: np.ndarray, info: dict[str, Any]
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """The last phase of ``reset``: its (observation, info) from trial 0's ``error``
        (p, n) and base-env step ``info`` (``rms``, ``rms_per_joint`` (n,))."""
        variation, base_seed = self._episode
        self._error = np.asarray(error, dtype=float)
        self._previous_error: np.ndarray | None = None
        self._rms0 = float(info["rms"])
        if not np.isfinite(self._rms0) or self._rms0 <= 0:
            raise ValueError(f"the first trial's RMS must be positive, got {self._rms0}")
        self._rms0_joint = np.asarray(info["rms_per_joint"], dtype=float)
        self._rms_prev = self._rms0_joint
        self._levels: list[float] = []
        self._level = 0.0
        self._j = 0
        self._prev_action = np.zeros(self.action_space.shape, dtype=np.float64)
        self._ready = True
        obs = self._observation(self._rms0_joint)
        return obs, {
            "trial": 0,
            "rms": self._rms0,
            "rms_per_joint": self._rms0_joint.copy(),
            "variation": dict(variation.description),
            "base_seed": base_seed,
        }

    def trial_command(self, action: Any) -> np.ndarray:
        """The first phase of ``step``: the command u_j (p, n) of the trial that ``action``
        schedules (``ResetNeeded`` when the campaign is over or not begun)."""
        if not self._ready:
            raise ResetNeeded("ScheduleEnv: call reset() before step() (the campaign is over)")
        gain, cutoff = self.schedule(action)
        self._pending = (gain, cutoff, np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0))
        return self.law.update(self._error, gain=gain, cutoff_hz=cutoff)

    def trial_done(
        self, error: np.ndarray, info: dict[str, Any]
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The last phase of ``step``: its results from trial j's ``error`` (p, n) and base-env
        step ``info`` (``rms``, ``rms_per_joint`` (n,), ``diverged``)."""
        gain, cutoff, action = self._pending
        self._previous_error = self._error
        self._error = np.asarray(error, dtype=float)
        self._j += 1
        rms = float(info["rms"])
        diverged = bool(info["diverged"]) or rms > self.divergence_factor * self._rms0
        level = float(np.log10(self._rms0 / max(rms, np.finfo(float).tiny)))
        terminated = diverged
        truncated = not terminated and self._j == self.trials - 1
        remaining = self.trials - self._j
        reward = (level - self._level) * remaining / (self.trials - 1)
        self._level = level
        self._levels.extend([level] * (remaining if terminated else 1))
        self._prev_action = action
        obs = self._observation(np.asarray(info["rms_per_joint"], dtype=float))
        out = {
            "trial": self._j,
            "rms": rms,
            "rms_per_joint": np.asarray(info["rms_per_joint"], dtype=float).copy(),
            "gain": gain,
            "cutoff_hz": cutoff,
            "level": level,
            "diverged": diverged,
        }
        if terminated or truncated:
            self._ready = False
            out["score"] = float(np.mean(self._levels))
        return obs, float(reward), terminated, truncated, out

    def _observation(self, rms_per_joint: np.ndarray) -> np.ndarray:
        features = error_features(
            self._error,
            self._rms0_joint,
            self._rms_prev,
            self.level,
            self.wavelet,
            previous_error=self._previous_error,
        )
        fraction = [self._j / (self.trials - 1)]
        obs = np.concatenate([features, fraction, self._prev_action])
        self._rms_prev = rms_per_joint
        return np.clip(obs, -OBS_BOUND, OBS_BOUND).astype(np.float32)

    def close(self) -> None:
        if self._base is not None:
            self._base.close()
            self._base = None
            self._base_variation = None
        super().close()


class ILCLinearScheduleEnv(ScheduleEnv):
    """:class:`ScheduleEnv` on ``ILCLinear-v0`` with its variation family around paper 000's
    eq. 12 (:class:`ilc_gym.rl.variations.LinearTT3000Family`)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ILCLinear-v0", **kwargs)


class ILCScaraScheduleEnv(ScheduleEnv):
    """:class:`ScheduleEnv` on ``ILCScara-v0``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ILCScara-v0", **kwargs)


class ILCArm6ScheduleEnv(ScheduleEnv):
    """:class:`ScheduleEnv` on ``ILCArm6-v0``, paper 002's arm, with paper 002's family.

    Defaults: ``law="unit-gain-d-type"`` (eq. 14 with the catalogue's Sec. 5 gains Γ = 0.5 on
    J1–J3 and 0.2 on J4–J6, Table 1's cutoffs 36, 27, 100, 15, 27, 34 Hz; any of the D-type
    family by ``law=``) and ``per_joint=True``: the action is a gain and a cutoff per joint,
    ``Box(-1, 1, (12,))``; the observation has 6·(3 + 2^M) + 1 + 12 entries (67 at M = 3).
    Variations: :class:`ilc_gym.rl.arm_family.Arm6Family` (per-joint drive gains, payload,
    noise, trial-varying torque disturbances). One step runs a 1 s trial of all six joints at
    1 kHz."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("law", "unit-gain-d-type")
        kwargs.setdefault("per_joint", True)
        super().__init__("ILCArm6-v0", **kwargs)
