"""Speed of a PyBullet robot env (``ILCScara-v0``, ``ILCArm6-v0``): shared by the robots'
benchmarks (``bench_scara.py``, ``bench_arm6.py``), which say what they measure.

1. One ``env.step`` against the floor of bare ``pybullet.stepSimulation`` calls on the env's
   own client (called directly, ``physicsClientId=...``: the client wrapper adds ~1 µs per
   call), measured alternately in the same run (best of ``repeats`` each, plus the median):
   1000 calls, and as many calls as the trial runs physics steps. The floor runs with gravity
   off, so the unpowered robot rests at home as the servoed one does in a trial: with gravity
   on it falls onto its joint limits, and a joint resting on a limit makes every step dearer
   (that floor is printed too, for comparison). The difference is the servo
   loop: one ``getJointStates`` and one ``setJointMotorControlArray`` call and the loop
   arithmetic per physics step, plus the env's validation and bookkeeping once per trial.
2. Trials per second of ``gymnasium.vector.AsyncVectorEnv`` with 2 worker processes against 1
   (``autoreset_mode=SAME_STEP``: every vector step is one trial per worker, the reset
   included), next to the same ratio for 2 processes running bare ``stepSimulation`` loops:
   on a shared machine that is the most the vector env can reach at that moment.
"""

from __future__ import annotations

import argparse
import functools
import multiprocessing
import os
import statistics
import time

import gymnasium as gym
import numpy as np
import pybullet

import ilc_gym  # noqa: F401  (registers the env ids)


def floor_seconds(client, gravity: float, steps: int, with_gravity: bool = False) -> float:
    """Seconds of ``steps`` bare ``pybullet.stepSimulation`` calls on ``client``'s world
    (called directly with its id), gravity off unless ``with_gravity`` (then ``gravity``,
    m/s², which is restored afterwards either way)."""
    cid = client._client
    client.setGravity(0.0, 0.0, -gravity if with_gravity else 0.0)
    start = time.perf_counter()
    for _ in range(steps):
        pybullet.stepSimulation(physicsClientId=cid)
    elapsed = time.perf_counter() - start
    client.setGravity(0.0, 0.0, -gravity)
    return elapsed


def api_floor_seconds(client, gravity: float, steps: int, body: int, indices: list[int]) -> float:
    """Seconds of ``steps`` rounds of the least a servo loop through pybullet's Python API
    does per physics step: one ``getJointStates`` and one ``setJointMotorControlArray``
    (zero torques) call for ``indices`` of ``body``, and one ``stepSimulation``; gravity
    off (restored to ``gravity`` afterwards)."""
    cid = client._client
    get_states, set_control = pybullet.getJointStates, pybullet.setJointMotorControlArray
    step, torque_mode = pybullet.stepSimulation, pybullet.TORQUE_CONTROL
    zeros = [0.0] * len(indices)
    client.setGravity(0.0, 0.0, 0.0)
    start = time.perf_counter()
    for _ in range(steps):
        get_states(body, indices, physicsClientId=cid)
        set_control(body, indices, torque_mode, forces=zeros, physicsClientId=cid)
        step(physicsClientId=cid)
    elapsed = time.perf_counter() - start
    client.setGravity(0.0, 0.0, -gravity)
    return elapsed


def step_versus_floor(env_id: str, repeats: int) -> float:
    """Print the trial and floor timings of ``env_id``; return the best-of ratio at the same
    number of physics steps."""
    env = gym.make(env_id)
    _, info = env.reset(seed=0)
    command = info["reference"]
    physics_steps = env.unwrapped._substeps * (command.shape[0] - 1)

    client, gravity = env.unwrapped.client, env.unwrapped.robot.sim.gravity

    def bare(n: int, with_gravity: bool = False) -> float:
        env.reset()
        return floor_seconds(client, gravity, n, with_gravity)

    trial, floor, floor_same, floor_falling = [], [], [], []
    for _ in range(repeats):
        env.reset()
        start = time.perf_counter()
        env.step(command)
        trial.append(time.perf_counter() - start)
        floor.append(bare(1000))
        floor_same.append(bare(physics_steps))
        floor_falling.append(bare(physics_steps, with_gravity=True))
    env.close()
    best, med = min(trial), statistics.median(trial)
    p, n = command.shape
    print(f"env.step (p = {p}, n = {n}):  best {best * 1e3:7.2f} ms   median {med * 1e3:7.2f} ms")
    print(
        f"1000 x stepSimulation:           best {min(floor) * 1e3:7.2f} ms   median "
        f"{statistics.median(floor) * 1e3:7.2f} ms"
    )
    print(
        f"step / floor (1000 steps):       best {best / min(floor):5.2f}        median "
        f"{med / statistics.median(floor):5.2f}"
    )
    ratio = best / min(floor_same)
    print(
        f"step / floor ({physics_steps} steps, same count): best {ratio:5.2f}   "
        f"median {med / statistics.median(floor_same):5.2f}"
    )
    print(
        f"step / floor with gravity (the robot falls onto its limits): best "
        f"{best / min(floor_falling):5.2f}   median {med / statistics.median(floor_falling):5.2f}"
    )
    return ratio


def vector_rate(env_id: str, workers: int, seconds: float) -> float:
    """Trials per second of an AsyncVectorEnv with ``workers`` processes."""
    envs = gym.vector.AsyncVectorEnv(
        [functools.partial(gym.make, env_id)] * workers,
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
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


def main(env_id: str, description: str) -> None:
    """The command line of a robot benchmark: ``[--repeats 30] [--seconds 3]``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    step_versus_floor(env_id, args.repeats)
    one = vector_rate(env_id, 1, args.seconds)
    two = vector_rate(env_id, 2, args.seconds)
    bare_one = bare_rate(1, args.seconds)
    bare_two = bare_rate(2, args.seconds)
    print(f"AsyncVectorEnv 1 process:  {one:7.1f} trials/s")
    print(f"AsyncVectorEnv 2 processes: {two:7.1f} trials/s   ratio {two / one:4.2f}")
    print(
        f"bare stepSimulation, 2 processes vs 1 (what the machine gives now): "
        f"ratio {bare_two / bare_one:4.2f}"
    )
    print(f"load average after:  {os.getloadavg()[0]:.2f}")
