"""Speed of ``ILCScara-v0``: one trial against bare ``stepSimulation``, and 2 processes against 1.

1. One ``env.step`` (p = 100 samples at dt = 0.01 s, 1 kHz physics: 990 physics steps, since
   output sample 99 is read at t = 0.99 s) against the floor of 1000 bare
   ``pybullet.stepSimulation`` calls on the env's own client, measured alternately in the same
   run (best of ``--repeats`` each, plus the median). The difference is the PD loop: one
   ``getJointStates`` and one ``setJointMotorControlArray`` call and the PD arithmetic per
   physics step, plus the env's validation and bookkeeping once per trial.
2. Trials per second of ``gymnasium.vector.AsyncVectorEnv`` with 2 worker processes against 1
   (``autoreset_mode=SAME_STEP``: every vector step is one trial per worker, the reset
   included), next to the same ratio for 2 processes running bare ``stepSimulation`` loops:
   on a shared machine that is the most the vector env can reach at that moment.

The machine may be shared: the printed load average says how much; repeat the run to see the
spread. Run:

    .venv/bin/python benchmarks/bench_scara.py [--repeats 30] [--seconds 3]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import time

import gymnasium as gym
import numpy as np
import pybullet

import ilc_gym  # noqa: F401  (registers the env ids)


def step_versus_floor(repeats: int) -> None:
    env = gym.make("ILCScara-v0")
    _, info = env.reset(seed=0)
    command = info["reference"]
    cid = env.unwrapped.client._client
    substeps = round(1000 * info["dt"]) * (command.shape[0] - 1)  # the default physics_hz

    def bare(n: int) -> float:
        start = time.perf_counter()
        for _ in range(n):
            pybullet.stepSimulation(physicsClientId=cid)
        return time.perf_counter() - start

    trial, floor, floor_same = [], [], []
    for _ in range(repeats):
        env.reset()
        start = time.perf_counter()
        env.step(command)
        trial.append(time.perf_counter() - start)
        env.reset()
        floor.append(bare(1000))
        env.reset()
        floor_same.append(bare(substeps))
    env.close()
    best, med = min(trial), statistics.median(trial)
    print(
        f"env.step (p = 100, 1 kHz):       best {best * 1e3:7.2f} ms   median {med * 1e3:7.2f} ms"
    )
    print(
        f"1000 x stepSimulation:           best {min(floor) * 1e3:7.2f} ms   median "
        f"{statistics.median(floor) * 1e3:7.2f} ms"
    )
    print(
        f"step / floor (1000 steps):       best {best / min(floor):5.2f}        median "
        f"{med / statistics.median(floor):5.2f}"
    )
    print(
        f"step / floor ({substeps} steps, same count): best {best / min(floor_same):5.2f}   "
        f"median {med / statistics.median(floor_same):5.2f}"
    )


def _make_env():
    return gym.make("ILCScara-v0")


def vector_rate(workers: int, seconds: float) -> float:
    """Trials per second of an AsyncVectorEnv with ``workers`` processes."""
    envs = gym.vector.AsyncVectorEnv(
        [_make_env] * workers, autoreset_mode=gym.vector.AutoresetMode.SAME_STEP
    )
    _, infos = envs.reset(seed=0)
    command = np.asarray(infos["reference"])
    envs.step(command)  # warm-up
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        envs.step(command)
        steps += 1
    envs.close()
    return steps * workers / elapsed


def _bare_worker(seconds: float, queue) -> None:
    client = pybullet.connect(pybullet.DIRECT)
    pybullet.setTimeStep(0.001, physicsClientId=client)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(1000):
            pybullet.stepSimulation(physicsClientId=client)
        steps += 1000
    queue.put(steps / (time.perf_counter() - start))
    pybullet.disconnect(physicsClientId=client)


def bare_rate(workers: int, seconds: float) -> float:
    """Total stepSimulation calls per second (empty world) of ``workers`` processes at once:
    what the machine gives right now, the floor of the vector-env scaling."""
    context = multiprocessing.get_context()
    queue = context.Queue()
    procs = [context.Process(target=_bare_worker, args=(seconds, queue)) for _ in range(workers)]
    for proc in procs:
        proc.start()
    total = sum(queue.get() for _ in procs)
    for proc in procs:
        proc.join()
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    step_versus_floor(args.repeats)
    one = vector_rate(1, args.seconds)
    two = vector_rate(2, args.seconds)
    bare_one = bare_rate(1, args.seconds)
    bare_two = bare_rate(2, args.seconds)
    print(f"AsyncVectorEnv 1 process:  {one:7.1f} trials/s")
    print(f"AsyncVectorEnv 2 processes: {two:7.1f} trials/s   ratio {two / one:4.2f}")
    print(
        f"bare stepSimulation, 2 processes vs 1 (what the machine gives now): "
        f"ratio {bare_two / bare_one:4.2f}"
    )
    print(f"load average after:  {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
