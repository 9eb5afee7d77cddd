"""Rollout speed of the batched schedule VecEnv against SB3's DummyVecEnv, in the same run.

N copies of ``ILCScaraSchedule-v0`` (50-trial campaigns) step with the same uniform random
actions (no policy: the env's own cost) in a
:class:`~ilc_gym.rl.schedule_vec.BatchedScheduleVecEnv` (one batched physics call for the N
trials of a step) and in a ``DummyVecEnv`` of the same envs (N separate single-robot worlds,
one after the other). Printed: rollout steps per second (one step = one trial of each of the
N envs, so N env steps), and the ratio. Two families: without Coulomb friction (the batch is
bit-identical, what ``train`` batches automatically) and the default family (friction drawn
per episode; the batch then differs by ~1e−7 rad and is used only with ``--batched``).
Rounds alternate between the two VecEnvs (best of ``--repeats``), so a load change on the
shared machine hits both alike; each round includes the episode resets. Run:

    .venv/bin/python benchmarks/bench_schedule_vec.py [--envs 8] [--steps 100] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv

import ilc_gym  # noqa: F401  (registers the env ids)
from ilc_gym.rl.schedule_vec import BatchedScheduleVecEnv
from ilc_gym.rl.variations import ScaraFamily


def _rollout(venv, actions: np.ndarray) -> float:
    """Seconds for ``len(actions)`` steps after a seeded reset."""
    venv.seed(0)
    start = time.perf_counter()
    venv.reset()
    for action in actions:
        venv.step(action)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--envs", type=int, default=8, help="N (default 8)")
    parser.add_argument("--steps", type=int, default=100, help="steps per round (default 100)")
    parser.add_argument("--repeats", type=int, default=3, help="rounds (default 3)")
    args = parser.parse_args()
    families = {
        "no friction (exact)": ScaraFamily(shoulder_friction=(0.0, 0.0)),
        "default (friction)": ScaraFamily(),
    }
    print(
        f"ILCScaraSchedule-v0, N = {args.envs}, {args.steps} steps per round, best of "
        f"{args.repeats}"
    )
    print(f"{'family':<22}{'DummyVecEnv':>14}{'batched':>14}{'ratio':>8}   (steps/s)")
    for name, family in families.items():
        fns = [partial(gym.make, "ILCScaraSchedule-v0", variations=family)] * args.envs
        venvs = {"dummy": DummyVecEnv(fns), "batched": BatchedScheduleVecEnv(fns)}
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (args.steps, args.envs, 2)).astype(np.float32)
        best = {key: np.inf for key in venvs}
        for _ in range(args.repeats):
            for key, venv in venvs.items():
                best[key] = min(best[key], _rollout(venv, actions))
        rate = {key: args.steps / seconds for key, seconds in best.items()}
        print(
            f"{name:<22}{rate['dummy']:>14.1f}{rate['batched']:>14.1f}"
            f"{rate['batched'] / rate['dummy']:>7.2f}×"
        )
        for venv in venvs.values():
            venv.close()


if __name__ == "__main__":
    main()
