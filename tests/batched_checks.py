"""Shared checks of the native vector envs: sub-env k against a single env seeded s + k."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

STEP_KEYS = (
    "output",
    "command",
    "rms",
    "rms_per_joint",
    "max_abs_error",
    "clipped",
    "trial",
    "diverged",
    "safety_stop",
    "joint_positions",
)


def make_vector(env_id, num_envs, **kwargs):
    return gym.make_vec(
        env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs
    )


def commands(reference, trial):
    """A different command per sub-env and trial, (N, p, n)."""
    scale = 1.0 + 0.05 * np.arange(reference.shape[0])[:, None, None] + 0.1 * trial
    return reference * scale


def single_trials(env_id, kwargs, seed, trial_commands):
    """(error, reward, info) of each command on a single env reset with ``seed`` first."""
    env = gym.make(env_id, **kwargs)
    _, info = env.reset(seed=seed)
    out = [info]
    for j, command in enumerate(trial_commands):
        if j:
            out.append(env.reset()[1])
        error, reward, _, _, step_info = env.step(command)
        out.append((error, reward, step_info))
    env.close()
    return out


def assert_sub_env_equals(vector_out, k, single_out, step_keys=STEP_KEYS):
    reset_info = single_out[0]
    v_reset = vector_out[0]
    for key in ("reference", "payload_kg", "coulomb_friction", "trial"):
        np.testing.assert_array_equal(v_reset[key][k], reset_info[key])
    for (errors, rewards, infos), (error, reward, info) in zip(
        vector_out[1::2], single_out[1::2], strict=True
    ):
        np.testing.assert_array_equal(errors[k], error)
        assert rewards[k] == reward
        for key in step_keys:
            np.testing.assert_array_equal(infos[key][k], info[key], err_msg=key)
            assert infos[f"_{key}"][k]
    for v_info, info in zip(vector_out[2::2], single_out[2::2], strict=True):
        assert v_info["payload_kg"][k] == info["payload_kg"]  # the next reset's draw


def run_vector(envs, seed, trials):
    _, info = envs.reset(seed=seed)
    reference = info["reference"]
    out = [info]
    for j in range(trials):
        if j:
            out.append(envs.reset()[1])
        errors, rewards, terminated, truncated, infos = envs.step(commands(reference, j))
        assert terminated.all() and not truncated.any()
        out.append((errors, rewards, infos))
    return out, reference
