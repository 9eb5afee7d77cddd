"""ilc-gym: iterative learning control on the Gymnasium interface.

Importing the package registers the environments with Gymnasium:

- ``ILCLinear-v0``: linear plants (the papers' identified models or the user's own).
- ``ILCScara-v0``: a PyBullet SCARA manipulator (SEIKO TT3000-like) under joint PD feedback;
  ``gymnasium.make_vec("ILCScara-v0", num_envs=N)`` is its native vector env, N robots in one
  physics world (:mod:`ilc_gym.envs.scara.batched`; autoreset disabled: reset between
  trials, :func:`run_campaigns` does).
- ``ILCArm6-v0``: a PyBullet 6-DOF arm (CRS465-like, paper 002) whose joint loops match eq. 21;
  its native vector env puts N ≤ 20 arms in one world (:mod:`ilc_gym.envs.arm6.batched`).
- ``ILCLinearSchedule-v0``, ``ILCScaraSchedule-v0``, ``ILCArm6Schedule-v0``: one step = one
  trial of ``ILCLinear-v0`` / ``ILCScara-v0`` / ``ILCArm6-v0`` with the action setting a
  learning law's gain and cutoff, one episode = a campaign (the RL baseline, :mod:`ilc_gym.rl`).
"""

from gymnasium.envs.registration import register, registry

from ilc_gym.history import History
from ilc_gym.trial import run_campaign, run_campaigns

__all__ = ["History", "run_campaign", "run_campaigns"]
__version__ = "0.1.0"

_ENVS = {
    "ILCLinear-v0": "ilc_gym.envs.linear:ILCLinearEnv",
    "ILCScara-v0": "ilc_gym.envs.scara.env:ILCScaraEnv",
    "ILCArm6-v0": "ilc_gym.envs.arm6.env:ILCArm6Env",
    "ILCLinearSchedule-v0": "ilc_gym.rl.schedule_env:ILCLinearScheduleEnv",
    "ILCScaraSchedule-v0": "ilc_gym.rl.schedule_env:ILCScaraScheduleEnv",
    "ILCArm6Schedule-v0": "ilc_gym.rl.schedule_env:ILCArm6ScheduleEnv",
}

_VECTOR_ENTRY_POINTS = {
    "ILCLinear-v0": "ilc_gym.envs.linear_vector:make_linear_vector",
    "ILCScara-v0": "ilc_gym.envs.scara.batched:BatchedScaraVectorEnv",
    "ILCArm6-v0": "ilc_gym.envs.arm6.batched:BatchedArm6VectorEnv",
}
"""Native vector envs (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``):
the robots share one physics world (:mod:`ilc_gym.envs.scara.batched`,
:mod:`ilc_gym.envs.arm6.batched`), the linear plants one filtered array
(:mod:`ilc_gym.envs.linear_vector`)."""

for _env_id, _entry_point in _ENVS.items():
    if _env_id not in registry:
        # no TimeLimit: a trial env's every step terminates its episode (one trial) and the
        # schedule envs truncate their campaigns themselves, so a step limit could only add a
        # spurious truncation
        register(
            id=_env_id,
            entry_point=_entry_point,
            vector_entry_point=_VECTOR_ENTRY_POINTS.get(_env_id),
            max_episode_steps=None,
        )
