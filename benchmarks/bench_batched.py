"""Speed of batched robot worlds: per-robot trial time against N, beside the single env and
the fair floor, all measured in the same run.

For N in ``--sizes`` (default 1, 2, 4, 8, 16): one ``step`` of the native vector env
(``gymnasium.make_vec(env, num_envs=N, vectorization_mode="vector_entry_point")`` of
``--env``: ``ILCScara-v0``, the default, N trials of p = 100 samples at dt = 0.01 s, 990
physics steps at 1 kHz; ``ILCArm6-v0``, p = 1000 samples at dt = 1 ms, 999 physics steps;
every robot tracking the default reference) divided by N, against the fair floor of that
world: the same number of bare ``pybullet.stepSimulation(physicsClientId=...)`` calls on the
vector env's own world with gravity off, so that no joint rests on a limit (the unpowered
SCARA would fall onto its quill's limit, which makes each step dearer), divided by N. Beside
them, in the same rounds, one ``env.step`` of the single env against its own floor. A second
floor ("moving") has every revolute joint turning at 0.3 rad/s (prismatic joints still, no
joint reaching a limit): pybullet's step costs more with the joints moving than at rest (its
broadphase keeps re-sorting the moving links' bounding boxes), and a trial's joints move. A
third floor ("API") adds to each moving step one ``getJointStates`` and one
``setJointMotorControlArray`` call for all joints of the world: the least any servo loop
through pybullet's Python API can cost, so trial / API is what the PD arithmetic and the
env's bookkeeping add. Rounds alternate over all configurations (best of ``--repeats`` each,
and the median), so a load change on the shared machine hits every column alike. The printed
ratio trial / floor is what the batch leaves of the Python PD loop's overhead. Run:

    .venv/bin/python benchmarks/bench_batched.py [--env ILCArm6-v0] [--repeats 15]
        [--sizes 1,2,4,8,16]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import gymnasium as gym
import pybullet
from _robot_speed import api_floor_seconds, floor_seconds

import ilc_gym  # noqa: F401  (registers the env ids)


class _Single:
    def __init__(self, env_id: str) -> None:
        self.env = gym.make(env_id)
        _, info = self.env.reset(seed=0)
        self.command = info["reference"]
        self.robots = 1
        base = self.env.unwrapped
        self.steps = base._substeps * (self.command.shape[0] - 1)
        self.client, self.gravity = base.client, base.robot.sim.gravity
        self.body, self.indices = base.robot.body, base.robot.indices

    def trial(self) -> float:
        self.env.reset()
        start = time.perf_counter()
        self.env.step(self.command)
        return time.perf_counter() - start

    def floor(self, moving: bool = False, api: bool = False) -> float:
        """Bare physics of the trial's step count, gravity off; ``moving``: every revolute
        joint turning at 0.3 rad/s (none reaches a limit in 1 s), prismatic ones still;
        ``api``: moving, with one get and one set call per step (module docstring)."""
        self.env.reset()
        if moving or api:
            for j in self.indices:
                prismatic = self.client.getJointInfo(self.body, j)[2] == pybullet.JOINT_PRISMATIC
                self.client.resetJointState(self.body, j, 0.0, 0.0 if prismatic else 0.3)
        if api:
            return api_floor_seconds(self.client, self.gravity, self.steps, self.body, self.indices)
        return floor_seconds(self.client, self.gravity, self.steps)

    def close(self) -> None:
        self.env.close()


class _Batch(_Single):
    def __init__(self, env_id: str, robots: int) -> None:
        self.env = gym.make_vec(env_id, num_envs=robots, vectorization_mode="vector_entry_point")
        _, info = self.env.reset(seed=0)
        self.command = info["reference"]
        self.robots = robots
        world = self.env.unwrapped.world
        self.steps = self.env.unwrapped.envs[0]._substeps * (self.command.shape[1] - 1)
        self.client, self.gravity = world.sim.client, world.sim.gravity
        self.body, self.indices = world.body, world.indices


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="ILCScara-v0", choices=["ILCScara-v0", "ILCArm6-v0"])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--sizes", default="1,2,4,8,16", help="comma-separated N")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"{args.env}; load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    configs = {
        "single env": _Single(args.env),
        **{f"batch N = {n}": _Batch(args.env, n) for n in sizes},
    }
    trials = {name: [] for name in configs}
    floors = {name: [] for name in configs}
    moving = {name: [] for name in configs}
    api = {name: [] for name in configs}
    for _ in range(args.repeats):
        for name, config in configs.items():
            trials[name].append(config.trial() / config.robots)
            floors[name].append(config.floor() / config.robots)
            moving[name].append(config.floor(moving=True) / config.robots)
            api[name].append(config.floor(api=True) / config.robots)
    single_floor = min(floors["single env"])
    print("per-robot times, ms, best of the rounds (median in brackets for the trial)")
    print(
        f"{'':14s} {'trial':>16s} {'floor':>7s} {'moving':>7s} {'API':>7s} {'trial/floor':>12s} "
        f"{'trial/moving':>13s} {'API/floor':>10s} {'trial/API':>10s} "
        f"{'trial/single-robot floor':>25s}"
    )
    for name, config in configs.items():
        best, med = min(trials[name]), statistics.median(trials[name])
        floor, still, calls = min(floors[name]), min(moving[name]), min(api[name])
        print(
            f"{name:14s} {best * 1e3:7.3f} ({med * 1e3:6.3f}) {floor * 1e3:7.3f} "
            f"{still * 1e3:7.3f} {calls * 1e3:7.3f} {best / floor:12.2f} {best / still:13.2f} "
            f"{calls / floor:10.2f} {best / calls:10.2f} {best / single_floor:25.2f}"
        )
        config.close()
    print(f"load average after:  {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
