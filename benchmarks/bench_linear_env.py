"""Trials per second of ``gym.make("ILCLinear-v0")`` against a bare ``scipy.signal.lfilter``.

The floor is the plant simulation alone: ``lfilter(b, a, command)`` of the same discretized
plant on the same (p, 1) command. The env adds validation, clipping, the error, RMS and info,
and Gymnasium's wrappers (order enforcing, passive checker). Run:

    .venv/bin/python benchmarks/bench_linear_env.py
"""

from __future__ import annotations

import time

import gymnasium as gym
from scipy import signal

import ilc_gym  # noqa: F401  (registers the env ids)
from ilc_gym import plants


def _rate(fn, min_seconds: float = 1.0) -> float:
    """Calls per second of ``fn`` (best of 5 batches lasting ≥ min_seconds/5 each)."""
    fn()
    best = 0.0
    for _ in range(5):
        calls, start = 0, time.perf_counter()
        while (elapsed := time.perf_counter() - start) < min_seconds / 5:
            fn()
            calls += 1
        best = max(best, calls / elapsed)
    return best


def main() -> None:
    model = plants.to_discrete(plants.tt3000())
    print(f"{'p':>7} {'env trials/s':>14} {'lfilter/s':>12} {'ratio':>7}")
    for duration in (1.0, 100.0):  # p = 100 and p = 10,000 at dt = 0.01 s
        env = gym.make("ILCLinear-v0", duration=duration)
        _, info = env.reset(seed=0)
        command = info["reference"] + 1e-3

        def trial(env=env, command=command):
            env.reset()
            env.step(command)

        def floor(command=command):
            signal.lfilter(model.b, model.a, command, axis=0)

        env_rate, floor_rate = _rate(trial), _rate(floor)
        p = command.shape[0]
        print(f"{p:>7} {env_rate:>14,.0f} {floor_rate:>12,.0f} {floor_rate / env_rate:>7.1f}")
        env.close()


if __name__ == "__main__":
    main()
