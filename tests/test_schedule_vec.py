"""The batched schedule VecEnv: N schedule envs on one native vector env, equal to SB3's
DummyVecEnv of the same envs; its training path; the vector env's rebuild and subset step."""

import json
from functools import partial

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.error import ResetNeeded
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan, VecMonitor

import ilc_gym  # noqa: F401  (registers the env ids)
from ilc_gym.cli import main
from ilc_gym.rl.schedule_vec import BatchedScheduleVecEnv, NotBatchable
from ilc_gym.rl.training import _batched_vec_env, load_config, make_vec_env, train
from ilc_gym.rl.variations import ScaraFamily, Variation, perturbed_tt3000

torch.set_num_threads(1)

# SCARA episodes without Coulomb friction: the batched world is then bit-identical
NO_FRICTION = {"variations": ScaraFamily(shoulder_friction=(0.0, 0.0))}
# trials per env: the episodes end at different steps (2, 3 and 4 steps), so a finished
# episode's reset runs while the others go on
CASES = {
    "ILCLinearSchedule-v0": ({}, (3, 4, 5)),
    "ILCScaraSchedule-v0": (NO_FRICTION, (3, 4, 3)),
    "ILCArm6Schedule-v0": ({}, (3, 2, 3)),  # its family draws no friction: exact by default
}


def _fns(env_id, count, trials, **kwargs):
    return [partial(gym.make, env_id, trials=trials[k], **kwargs) for k in range(count)]


def _assert_same_infos(ours, theirs):
    assert len(ours) == len(theirs)
    for a, b in zip(ours, theirs, strict=True):
        assert sorted(a) == sorted(b)
        for key, value in b.items():
            if isinstance(value, dict):
                assert a[key] == value, key
            else:
                np.testing.assert_array_equal(a[key], value, err_msg=key)


def _assert_same_step(ours, theirs):
    for a, b in zip(ours[:3], theirs[:3], strict=True):
        np.testing.assert_array_equal(a, b)
        assert a.dtype == b.dtype
    _assert_same_infos(ours[3], theirs[3])


@pytest.mark.parametrize("count", [1, 3])
@pytest.mark.parametrize("env_id", list(CASES))
def test_batched_vec_env_equals_a_dummy_vec_env_over_several_episodes(env_id, count):
    kwargs, trials = CASES[env_id]
    fns = _fns(env_id, count, trials, **kwargs)
    ours, theirs = BatchedScheduleVecEnv(fns), DummyVecEnv(fns)
    assert ours.bit_identical
    assert (ours.num_envs, ours.observation_space, ours.action_space) == (
        theirs.num_envs,
        theirs.observation_space,
        theirs.action_space,
    )
    assert ours.seed(7) == theirs.seed(7)
    np.testing.assert_array_equal(ours.reset(), theirs.reset())
    _assert_same_infos(ours.reset_infos, theirs.reset_infos)
    rng = np.random.default_rng(1)
    ends = np.zeros(count, int)
    fraction = -1 - ours.action_space.shape[0]  # the trial fraction, before the last action
    for _ in range(9):  # ≥ 2 episodes of every env (at most 4 steps each)
        actions = rng.uniform(-1, 1, (count, *ours.action_space.shape)).astype(np.float32)
        ours.step_async(actions)
        theirs.step_async(actions)
        result = ours.step_wait()
        _assert_same_step(result, theirs.step_wait())
        _assert_same_infos(ours.reset_infos, theirs.reset_infos)
        ends += result[2]
        for k in np.flatnonzero(result[2]):  # the finished episode's last obs, the new first
            assert result[3][k]["TimeLimit.truncated"]
            assert result[3][k]["terminal_observation"][fraction] == 1.0
            assert result[0][k][fraction] == 0.0
    assert np.all(ends >= 2)
    # the VecEnv API acts on the schedule envs as DummyVecEnv's does
    assert ours.get_attr("trials") == theirs.get_attr("trials") == list(trials[:count])
    assert ours.env_is_wrapped(Monitor) == theirs.env_is_wrapped(Monitor)
    ours.set_attr("note", "x")
    assert ours.get_attr("note") == ["x"] * count
    np.testing.assert_array_equal(
        ours.env_method("schedule", np.full(ours.action_space.shape, 0.5), indices=[0]),
        theirs.env_method("schedule", np.full(ours.action_space.shape, 0.5), indices=[0]),
    )
    if env_id == "ILCLinearSchedule-v0":
        _assert_divergence_resets_alike(ours, theirs, count)
    ours.close()
    theirs.close()


def _assert_divergence_resets_alike(ours, theirs, count):
    """Reset options, and episodes ended by divergence: γ = 2 on eq. 12 with its DC gain ×1.6
    (1 − γG < −1; the robot's loops do not diverge so easily)."""
    stiff = Variation({"plant": perturbed_tt3000(dc_gain_factor=1.6)})
    for venv in (ours, theirs):
        venv.env_method("set_wrapper_attr", "trials", 30)  # set_attr would set the wrapper's
        venv.env_method("set_wrapper_attr", "divergence_factor", 2.0)
        venv.set_options({"variation": stiff, "base_seed": 3})
    np.testing.assert_array_equal(ours.reset(), theirs.reset())
    worse = np.ones((count, *ours.action_space.shape), np.float32)  # 2γ₀, 4f₀ (capped)
    diverged = np.zeros(count, bool)
    for _ in range(29):
        result = ours.step(worse)
        _assert_same_step(result, theirs.step(worse))
        diverged |= [i["diverged"] and not i["TimeLimit.truncated"] for i in result[3]]
    assert diverged.all()  # every env terminated at least once and was reset


def test_vec_check_nan_a_bad_action_and_seeded_resets():
    fns = _fns("ILCLinearSchedule-v0", 2, (3, 3))
    venv = VecCheckNan(BatchedScheduleVecEnv(fns), raise_exception=True)
    venv.seed(0)
    first = venv.reset()
    for _ in range(4):
        venv.step(np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError, match="action must be finite"):
        venv.unwrapped.step(np.array([[0, 0], [np.nan, 0]], np.float32))
    # the failed step moved no law on: the same seeds replay the same campaigns
    venv.seed(0)
    np.testing.assert_array_equal(venv.reset(), first)
    with pytest.raises(NotBatchable, match="not a ScheduleEnv"):
        BatchedScheduleVecEnv([partial(gym.make, "ILCLinear-v0")])
    with pytest.raises(NotBatchable, match="other base_kwargs"):
        BatchedScheduleVecEnv(
            [
                partial(gym.make, "ILCLinearSchedule-v0"),
                partial(gym.make, "ILCLinearSchedule-v0", base_kwargs={"noise_std": 1e-3}),
            ]
        )
    venv.close()


def test_coulomb_friction_makes_the_scara_batch_close_but_not_bit_identical():
    fns = _fns("ILCScaraSchedule-v0", 2, (3, 3))  # the default family draws friction
    ours, theirs = BatchedScheduleVecEnv(fns), DummyVecEnv(fns)
    assert not ours.bit_identical
    ours.seed(0)
    theirs.seed(0)
    np.testing.assert_allclose(ours.reset(), theirs.reset(), atol=1e-4)
    actions = np.zeros((2, 2), np.float32)
    np.testing.assert_allclose(ours.step(actions)[1], theirs.step(actions)[1], atol=1e-4)
    ours.close()
    theirs.close()
    # automatic batching falls back (to SubprocVecEnv) as the batch is not exact; forced, it runs
    assert _batched_vec_env("ILCScaraSchedule-v0", 2, {"trials": 3}, None) is None
    venv = make_vec_env("ILCScaraSchedule-v0", 2, env_kwargs={"trials": 3}, batched=True)
    assert isinstance(venv.unwrapped, BatchedScheduleVecEnv)
    venv.close()


def test_ppo_on_the_batch_learns_exactly_what_it_learns_on_a_dummy_vec_env(tmp_path):
    """A few hundred PPO steps on 2 envs (several episodes, 2 updates): the same weights and
    the same monitor log (the episodes' returns and lengths) either way."""
    runs = {}
    for name, cls in (("batched", BatchedScheduleVecEnv), ("dummy", DummyVecEnv)):
        path = tmp_path / f"{name}.monitor.csv"
        venv = VecMonitor(cls(_fns("ILCLinearSchedule-v0", 2, (6, 6))), filename=str(path))
        model = PPO("MlpPolicy", venv, seed=3, n_steps=64, batch_size=32, n_epochs=2)
        model.learn(total_timesteps=256)
        runs[name] = (
            model.policy.state_dict(),
            np.genfromtxt(path, delimiter=",", names=True, skip_header=1),
        )
        venv.close()
    (ours, our_log), (theirs, their_log) = runs["batched"], runs["dummy"]
    assert ours.keys() == theirs.keys()
    for key in theirs:
        assert torch.equal(ours[key], theirs[key]), key
    assert len(their_log) == 2 * (128 // 5)  # 2 envs, 128 steps each, 5-step episodes
    np.testing.assert_array_equal(our_log["r"], their_log["r"])
    np.testing.assert_array_equal(our_log["l"], their_log["l"])


def test_train_batches_automatically_and_the_cli_option_forces_or_refuses(tmp_path, capsys):
    kwargs = {"trials": 5}
    small = {"n_steps": 32, "batch_size": 32, "n_epochs": 1}
    for batched in (None, False):
        train(
            "ILCLinearSchedule-v0",
            out=tmp_path / str(batched),
            timesteps=64,
            n_envs=2 if batched is None else 1,
            batched=batched,
            env_kwargs=kwargs,
            algo_kwargs=small,
            progress=False,
            tensorboard=False,
        )
    assert load_config(tmp_path / "None")["batched"] is True
    assert load_config(tmp_path / "False")["batched"] is False
    out = tmp_path / "cli"
    argv = ["train", "--out", str(out), "--timesteps", "32", "--batched", "--no-progress"]
    assert (
        main(
            [
                *argv,
                "--no-tensorboard",
                "--algo-kw",
                "n_steps=32",
                "--algo-kw",
                "batch_size=32",
                "--env-kw",
                "trials=5",
            ]
        )
        == 0
    )
    assert "(one batch)" in capsys.readouterr().out
    assert json.loads((out / "config.json").read_text())["n_envs"] == 1
    with pytest.raises(SystemExit):
        main(["train", "--env", "ILCLinear-v0", "--batched", "--out", str(tmp_path / "no")])
    assert "--batched:" in capsys.readouterr().err


# -- the vector env's extras the batch uses ------------------------------------------------


@pytest.mark.parametrize("env_id", ["ILCLinear-v0", "ILCScara-v0", "ILCArm6-v0"])
def test_rebuild_and_subset_steps_keep_every_sub_env_a_single_env(env_id):
    """Sub-env 1 rebuilt with other options runs the single env of those options; a subset
    step runs only its sub-envs, and the others' next trials are unchanged."""
    extra = {"noise_std": 1e-3, "reference": "multi-frequency"}
    vec = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    vec.rebuild(1, extra)
    singles = [gym.make(env_id, **(extra if k == 1 else {})) for k in range(3)]
    _, info = vec.reset(seed=[5, 6, 7])
    refs = []
    for k, single in enumerate(singles):
        refs.append(single.reset(seed=5 + k)[1]["reference"])
    np.testing.assert_array_equal(info["reference"], np.stack(refs))
    mask = np.array([False, True, False])
    for step in range(3):
        subset = step == 1
        errors, _, terminated, _, infos = (
            vec.step_subset(np.stack(refs), mask) if subset else vec.step(np.stack(refs))
        )
        for k, single in enumerate(singles):
            if subset and not mask[k]:
                assert not terminated[k] and not infos["_rms"][k]
                np.testing.assert_array_equal(errors[k], 0.0)
                continue
            np.testing.assert_array_equal(errors[k], single.step(refs[k])[0])
            single.reset()
        vec.reset(options={"reset_mask": mask} if subset else None)
    vec.step_subset(np.stack(refs), mask)
    with pytest.raises(ResetNeeded, match="sub-env 1"):
        vec.step_subset(np.stack(refs), mask)
    with pytest.raises(ValueError, match="other spaces"):
        vec.rebuild(2, {"duration": 2.0})
    with pytest.raises(ValueError, match="k must be"):
        vec.rebuild(3, {})
    assert vec.bit_identical
    if env_id != "ILCLinear-v0":
        vec.rebuild(2, {"coulomb_friction": 0.1})
        assert not vec.bit_identical
    vec.close()
    for single in singles:
        single.close()
