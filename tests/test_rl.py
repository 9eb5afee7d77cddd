"""The RL baseline: schedule envs, features, scoring, SB3 training/evaluation and the CLI."""

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import pywt
import torch
from cli_helpers import run_cli, usage_error
from gymnasium.utils.env_checker import check_env
from interruptible import popen_interruptible
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import ilc_gym
from ilc_gym.agents import PhaseLeadILC, Task, UnitGainDTypeILC
from ilc_gym.cli import main
from ilc_gym.rl import (
    PolicyAgent,
    ScheduleEnv,
    Variation,
    band_energy_shares,
    campaign_score,
    held_out,
    perturbed_tt3000,
)
from ilc_gym.rl.evaluation import (
    agent_campaign,
    evaluate,
    hand_designed_agents,
    policy_campaign,
    sb3_policy,
)
from ilc_gym.rl.shipped import shipped_dir
from ilc_gym.rl.training import load_config, load_model, train
from ilc_gym.trial import run_campaign

torch.set_num_threads(1)

SCHEDULE_ENVS = ["ILCLinearSchedule-v0", "ILCScaraSchedule-v0", "ILCArm6Schedule-v0"]
# the PPO settings of the short run: small rollouts so that a few thousand steps are ~10 updates
SHORT_PPO = {"n_steps": 256, "batch_size": 64, "learning_rate": 1e-3}
SHORT_ENV = {"trials": 20, "action": "absolute"}


def _needs(env_id):
    if env_id not in gym.registry:
        pytest.skip(f"{env_id} is not registered on this branch yet")


@pytest.fixture(scope="module")
def linear_env():
    env = gym.make("ILCLinearSchedule-v0", trials=10, action="absolute").unwrapped
    yield env
    env.close()


@pytest.mark.parametrize(
    ("env_id", "law"),
    [(env_id, "phase-lead") for env_id in SCHEDULE_ENVS]
    + [("ILCLinearSchedule-v0", "unit-gain-d-type")],
)
def test_schedule_envs_pass_gymnasium_and_sb3_checkers(env_id, law):
    _needs(env_id)
    env = gym.make(env_id, trials=3, law=law, per_joint=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checkers warn about every contract problem
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_action_map_ends_midpoint_clipping_and_inverse(linear_env):
    env = linear_env
    assert env.cutoff_range_hz == (1.0, 50.0)  # f_N/50 .. f_N at dt = 0.01 s
    gain, cut = env.schedule(np.array([-1.0, -1.0], np.float32))
    assert gain[0] == 0.0 and cut[0] == pytest.approx(1.0)
    gain, cut = env.schedule(np.array([1.0, 1.0], np.float32))
    assert gain[0] == 2.0 and cut[0] == 50.0  # the Nyquist frequency: no filter
    gain, cut = env.schedule(np.zeros(2, np.float32))
    assert gain[0] == 1.0 and cut[0] == pytest.approx(np.sqrt(50.0))  # log scale: geometric mean
    np.testing.assert_array_equal(env.schedule([5.0, -7.0]), env.schedule([1.0, -1.0]))
    a = env.action_for(0.7, 13.65)
    gain, cut = env.schedule(a)
    assert gain[0] == pytest.approx(0.7, rel=1e-6) and cut[0] == pytest.approx(13.65, rel=1e-6)
    with pytest.raises(ValueError, match=r"action must have shape \(2,\), got \(3,\)"):
        env.schedule(np.zeros(3))
    with pytest.raises(ValueError, match="action must be finite"):
        env.schedule([np.nan, 0.0])


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="trials must be an integer >= 2, got 1"):
        ScheduleEnv(trials=1)
    with pytest.raises(ValueError, match="base_env must be a registered env id"):
        ScheduleEnv("NoSuchEnv-v0")
    with pytest.raises(ValueError, match="cutoff_range_hz must stay at or below the Nyquist"):
        ScheduleEnv(action="absolute", cutoff_range_hz=(1.0, 60.0))
    with pytest.raises(ValueError, match="level=4 is too deep for p=100"):
        ScheduleEnv(level=4)
    with pytest.raises(ValueError, match="law must be one of"):
        ScheduleEnv(law="pid")


def test_band_shares_equal_pywavelets_packet_energies_in_frequency_order():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(100, 3))
    for level in (1, 2, 3):
        tree = pywt.WaveletPacket(x.T.copy(), "db4", mode="periodization", maxlevel=level)
        energy = np.stack([np.sum(n.data**2, axis=-1) for n in tree.get_level(level, "freq")])
        np.testing.assert_allclose(band_energy_shares(x, level), energy / energy.sum(axis=0))
    # a slow and a fast sine put their energy in the lowest and the highest band
    t = np.arange(256) * 0.01
    pair = np.column_stack([np.sin(2 * np.pi * 2 * t), np.sin(2 * np.pi * 47 * t)])
    shares = band_energy_shares(pair, 3)
    assert np.argmax(shares[:, 0]) == 0 and np.argmax(shares[:, 1]) == 7


def test_constant_schedule_is_exactly_the_fixed_phase_lead_law(linear_env):
    """A constant action gives PhaseLeadILC's campaign bit for bit (same plant, reference and
    noise stream), and the rewards add up to the campaign score."""
    env = linear_env
    variation = held_out(env.family, 2, seed=5)[1]
    action = env.action_for(1.0, 12.0)
    _, info = env.reset(options={"variation": variation, "base_seed": 11})
    rms, rewards = [info["rms"]], []
    done = False
    while not done:
        _, reward, terminated, truncated, step = env.step(action)
        rms.append(step["rms"])
        rewards.append(reward)
        done = terminated or truncated
    assert truncated and not terminated and len(rms) == env.trials
    gain, cutoff = env.schedule(action)  # ≈ (1, 12 Hz) up to the float32 action
    agent = PhaseLeadILC(float(gain[0]), 5, float(cutoff[0]))
    fixed = agent_campaign(env, agent, variation, 11, 0, "fixed")
    np.testing.assert_array_equal(rms, fixed.rms)
    assert sum(rewards) == pytest.approx(step["score"], abs=1e-12)
    assert step["score"] == pytest.approx(campaign_score(np.array(rms), env.trials))
    assert step["score"] == pytest.approx(np.mean(np.log10(rms[0] / np.array(rms[1:]))))


def test_constant_schedule_of_the_unit_gain_law_is_exactly_the_agent(linear_env):
    env = gym.make(
        "ILCLinearSchedule-v0", trials=8, law="unit-gain-d-type", action="absolute"
    ).unwrapped
    variation = held_out(env.family, 3, seed=2)[2]
    action = env.action_for(0.5, 13.0)
    _, info = env.reset(options={"variation": variation, "base_seed": 4})
    rms = [info["rms"]]
    for _ in range(env.trials - 1):
        step = env.step(action)[-1]
        rms.append(step["rms"])
    gain, cutoff = env.schedule(action)
    agent = UnitGainDTypeILC(float(gain[0]), float(cutoff[0]), band_hz=(1.5, 50.0))
    np.testing.assert_array_equal(rms, agent_campaign(env, agent, variation, 4, 0, "x").rms)
    assert env.gain_range == (0.0, 2.0) and rms[-1] < 0.25 * rms[0]  # it learns
    env.close()


def test_divergence_terminates_and_the_return_holds_the_last_level():
    env = ScheduleEnv(trials=30)
    stiff = Variation({"plant": perturbed_tt3000(dc_gain_factor=1.6)}, {"reference": "cosine"})
    obs, info = env.reset(options={"variation": stiff, "base_seed": 0})
    rms, rewards = [info["rms"]], []
    terminated = truncated = False
    while not (terminated or truncated):  # γ = 2 on a plant of DC gain 1.52: 1 − γG < −1
        obs, reward, terminated, truncated, step = env.step(env.action_for(2.0, 50.0))
        rms.append(step["rms"])
        rewards.append(reward)
    assert terminated and not truncated and step["diverged"]
    assert len(rms) < env.trials and rms[-1] > 10 * rms[0]
    score = campaign_score(np.array(rms), env.trials)
    assert score < 0 and sum(rewards) == pytest.approx(score) == pytest.approx(step["score"])
    assert obs.dtype == np.float32 and np.all(np.abs(obs) <= 10)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(env.action_for(1.0, 10.0))
    env.close()


def test_episodes_are_randomized_by_the_seed_and_held_out_references_are_unseen(linear_env):
    env = linear_env
    first = env.reset(seed=7)
    again = env.reset(seed=7)
    other = env.reset(seed=8)
    np.testing.assert_array_equal(first[0], again[0])
    assert first[1]["variation"] == again[1]["variation"] != other[1]["variation"]
    rng = np.random.default_rng(0)
    train_refs = {env.family.sample(rng, "train").description["reference"] for _ in range(30)}
    assert all(ref.startswith("raised-cosines") for ref in train_refs)
    tests = held_out(env.family, 6, seed=0)
    assert [v.description["reference"] for v in tests] == 2 * [
        "cosine",
        "multi-frequency",
        "harmonic",
    ]
    again = held_out(env.family, 6, seed=0)
    assert [v.description for v in tests] == [v.description for v in again]


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A seeded PPO run of 3072 steps on ILCLinearSchedule-v0 (20-trial campaigns), with the
    absolute action map and an initial std of e^-1: from the random-like start the policy
    must learn (with residual actions it would start at the law, see the shipped models)."""
    out = tmp_path_factory.mktemp("ppo")
    result = train(
        "ILCLinearSchedule-v0",
        out=out,
        timesteps=3072,
        seed=0,
        checkpoint_every=1024,
        env_kwargs=SHORT_ENV,
        algo_kwargs={**SHORT_PPO, "policy_kwargs": {"log_std_init": -1.0}},
        progress=False,
        tensorboard=False,
    )
    return result, out


def test_short_ppo_run_beats_the_random_policy_on_held_out_variations(short_run):
    """Mean paired score difference on 12 held-out variations > 0.1 decade.

    Measured on this machine with these settings: 0.24, 0.25 and 0.29 for training seeds 0, 1
    and 2, paired standard errors 0.04–0.05. The bar of 0.1 decade (a 21 % lower RMS on
    average over the campaign) sits more than 3 standard errors below each, so numerical
    differences between machines (torch kernels, BLAS) cannot flip it, while a policy no better
    than the random one (a difference near 0) fails it."""
    result, _ = short_run
    assert not result.interrupted and result.timesteps >= 3072
    model = load_model(result.model)
    env = gym.make("ILCLinearSchedule-v0", **SHORT_ENV).unwrapped
    ev = evaluate(env, sb3_policy(model), variations=12, seed=1, baselines={})
    learned = np.array([c.score for c in ev.of("learned")])
    random = np.array([c.score for c in ev.of("random")])
    assert np.mean(learned - random) > 0.1
    env.close()


def test_saved_model_round_trips_and_the_config_rebuilds_the_env(short_run):
    result, out = short_run
    config = load_config(out)
    assert config["env_id"] == "ILCLinearSchedule-v0" and config["env_kwargs"] == SHORT_ENV
    assert config["algo_kwargs"]["n_steps"] == 256
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
        "model_1024_steps.zip",
        "model_2048_steps.zip",
        "model_3072_steps.zip",
    ]
    first = load_model(result.model)
    env = gym.make(config["env_id"], **config["env_kwargs"])
    obs = np.stack([env.reset(seed=s)[0] for s in range(5)])
    again_path = out / "again.zip"
    first.save(again_path)
    second = load_model(again_path, "ppo")
    np.testing.assert_array_equal(
        first.predict(obs, deterministic=True)[0], second.predict(obs, deterministic=True)[0]
    )
    with torch.no_grad():
        for a, b in zip(first.policy.parameters(), second.policy.parameters(), strict=True):
            assert torch.equal(a, b)
    env.close()


def test_evaluate_command_writes_tables_and_plots(short_run, tmp_path, capsys):
    _, out = short_run
    argv = f"evaluate --model {out} --variations 3 --out {tmp_path} --no-progress".split()
    code = main(argv)
    assert code == 0
    printed = capsys.readouterr().out
    for method in ("learned", "random", "phase-lead", "wavelet-tuning", "unit-gain-d-type"):
        assert method in printed
    names = {p.name for p in tmp_path.iterdir()}
    assert {
        "summary.csv",
        "summary.json",
        "campaigns.csv",
        "schedules.csv",
        "rms.png",
        "schedule.png",
    } <= names
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [row["method"] for row in summary["summary"]][:2] == ["learned", "random"]
    baselines = summary["config"]["baselines"]
    assert baselines["phase-lead"]["cutoff_hz"] == 15.0  # paper 000 Experiment 1's f_b
    assert baselines["unit-gain-d-type"]["gain"] == 0.5
    assert len(summary["campaigns"]) == 3 * len(summary["summary"])


def test_sac_option_trains_saves_and_loads_as_sac(tmp_path):
    argv = f"train --algo sac --timesteps 300 --checkpoint-every 150 --out {tmp_path}"
    code = main([*argv.split(), "--env-kw", "trials=5", "--no-progress", "--no-tensorboard"])
    assert code == 0
    config = load_config(tmp_path)
    assert config["algo"] == "sac" and config["algo_kwargs"] == {"buffer_size": 100_000}
    model = load_model(tmp_path / "model.zip")
    assert type(model).__name__ == "SAC" and model.num_timesteps == 300
    obs = gym.make("ILCLinearSchedule-v0", trials=5).reset(seed=0)[0]
    action = model.predict(obs, deterministic=True)[0]
    assert action.shape == (2,) and np.all(np.abs(action) <= 1)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "--env", "Nope-v0"], "unknown env id 'Nope-v0'"),
        (["train", "--timesteps", "0"], "--timesteps must be a positive integer, got 0"),
        (["train", "--env-kw", "trials"], "--env-kw expects key=value, got 'trials'"),
        (["train", "--env-kw", "trials=1"], "trials must be an integer >= 2, got 1"),
        (["train", "--algo-kw", "nsteps=5"], "--algo-kw: ppo does not take nsteps"),
        (["train", "--algo", "dqn"], "invalid choice: 'dqn'"),
        (["evaluate", "--model", "/no/such/model.zip"], "no such model file"),
        (["evaluate", "--variations", "0"], "--variations must be a positive integer"),
        (["evaluate", "--baselines", "pid"], "unknown agent 'pid'"),
        (["evaluate", "--set", "phase-lead.gian=1"], "unknown parameter 'gian'"),
        (["evaluate", "--set", "d-type.gain=1"], "--set names d-type, which is not among"),
        (["evaluate", "--set", "phase-lead.gain=-1"], "gain must be positive and finite"),
    ],
)
def test_bad_cli_arguments_exit_2_with_a_message(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seed", "-1"], "--seed must be an integer in [0, 2**32), got -1"),
        (
            ["--algo-kw", "n_steps=-5"],
            "--algo-kw: `n_steps * n_envs` must be greater than 1. Currently n_steps=-5 and "
            "n_envs=1",
        ),
    ],
)
def test_bad_train_arguments_give_a_usage_error(args, message, tmp_path, capsys):
    argv = ["train", "--timesteps", "10", "--out", str(tmp_path / "t"), *args]
    last = usage_error(*run_cli(argv, capsys), "train")
    assert last == f"ilc-gym train: error: {message}"
    assert not (tmp_path / "t").exists()


TRAIN_FOREVER = (
    "--timesteps 1000000 --n-envs 2 --no-batched --checkpoint-every 200 --algo-kw n_steps=64 "
    "--no-progress --no-tensorboard"
).split()


def test_ctrl_c_keeps_the_last_checkpoint(tmp_path):
    """SIGINT to a 2-process training run: exit code 130, checkpoints kept and loadable,
    train.json records the interruption, no final model."""
    out = tmp_path / "run"
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(Path(ilc_gym.__file__).parents[1])}
    proc = popen_interruptible(
        [sys.executable, "-m", "ilc_gym.cli", "train", "--out", str(out), *TRAIN_FOREVER],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 90
        while not list((out / "checkpoints").glob("model_*_steps.zip")):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no checkpoint within 90 s"
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:  # never leave a training run behind
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "interrupted; last checkpoint:" in stdout
    summary = json.loads((out / "train.json").read_text())
    assert summary["interrupted"] and summary["model"] is None
    assert not (out / "model.zip").exists()
    kept = Path(summary["last_checkpoint"])
    assert kept.is_file() and not list((out / "checkpoints").glob(".*tmp*"))
    model = load_model(kept)
    assert model.observation_space.shape == (14,)


# -- residual actions, the zero row, the learned schedule as an agent, the shipped models ------

MODELS = shipped_dir()


@pytest.mark.parametrize(
    ("env_id", "trials"), [("ILCLinearSchedule-v0", 12), ("ILCScaraSchedule-v0", 5)]
)
def test_zero_residual_action_is_the_catalogue_law_bit_for_bit(env_id, trials):
    """The residual map's zero action runs the catalogue's phase-lead law (paper 000's γ = 1,
    l = 5, f_c = 15 Hz) on the designer's task: the same RMS, bit for bit, as the fixed law."""
    env = gym.make(env_id, trials=trials).unwrapped
    assert env.action_map == "residual"
    assert repr(env.law) == (
        "PhaseLeadILC(gain=1.0, lead=5, cutoff_hz=15.0, window=21, normalize=False)"
    )
    factories, _ = hand_designed_agents(env, ["phase-lead"])
    variation = held_out(env.family, 2, seed=9)[1]  # multi-frequency, a perturbed plant
    zero = np.zeros(env.action_space.shape, np.float32)
    learned = policy_campaign(env, lambda _: zero, variation, 3, 0, "zero")
    fixed = agent_campaign(env, factories["phase-lead"](), variation, 3, 0, "phase-lead")
    np.testing.assert_array_equal(learned.rms, fixed.rms)
    assert learned.score == fixed.score
    np.testing.assert_array_equal(learned.gain, 1.0)
    np.testing.assert_array_equal(learned.cutoff_hz, 15.0)
    env.close()


def test_residual_map_ranges_clipping_inverse_and_errors():
    env = ScheduleEnv(trials=3, per_joint=True)
    assert (env.gain_octaves, env.cutoff_octaves) == ((3.0, 1.0), 2.0)
    gain, cut = env.schedule([-1.0, -1.0])
    assert gain[0] == 0.125 and cut[0] == 3.75  # γ₀/8, f₀/4
    gain, cut = env.schedule([1.0, 1.0])
    assert gain[0] == 2.0 and cut[0] == 50.0  # 4 f₀ = 60 Hz capped at the Nyquist frequency
    gain, cut = env.schedule([0.5, -0.5])
    assert gain[0] == pytest.approx(np.sqrt(2.0)) and cut[0] == pytest.approx(7.5)
    np.testing.assert_array_equal(env.schedule([9.0, -9.0]), env.schedule([1.0, -1.0]))
    gain, cut = env.schedule([-0.5, 0.5])
    assert gain[0] == pytest.approx(2.0**-1.5) and cut[0] == pytest.approx(30.0)
    for target in (0.8, 1.6, 0.2):  # down and up: the inverse uses the side's octaves
        a = env.action_for(target, 11.0)
        gain, cut = env.schedule(a)
        assert gain[0] == pytest.approx(target, rel=1e-6)
        assert cut[0] == pytest.approx(11.0, rel=1e-6)
    wide = ScheduleEnv(trials=3, gain_octaves=2.0, cutoff_octaves=1.0)
    assert wide.gain_octaves == (2.0, 2.0)
    assert wide.schedule([-1.0, -1.0])[0][0] == 0.25 and wide.schedule([-1.0, -1.0])[1][0] == 7.5
    assert wide.schedule([1.0, 1.0])[0][0] == 4.0
    lopsided = ScheduleEnv(trials=3, gain_octaves=(1.0, 0.5))
    assert lopsided.schedule([-1.0, 0.0])[0][0] == 0.5
    assert lopsided.schedule([1.0, 0.0])[0][0] == pytest.approx(np.sqrt(2.0))
    with pytest.raises(ValueError, match=r"gain_octaves must be a positive number or a pair"):
        ScheduleEnv(gain_octaves=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match=r"gain_octaves \(up\) must be a positive finite"):
        ScheduleEnv(gain_octaves=(1.0, -2.0))
    with pytest.raises(ValueError, match="action must be one of"):
        ScheduleEnv(action="relative")
    with pytest.raises(ValueError, match="gain_range belongs to action='absolute'"):
        ScheduleEnv(gain_range=(0.0, 1.0))
    with pytest.raises(ValueError, match="cutoff_octaves must be a positive finite number"):
        ScheduleEnv(cutoff_octaves=0.0)
    with pytest.raises(ValueError, match="gain is outside the action range"):
        env.action_for(3.0, 15.0)
    with pytest.raises(ValueError, match="gain is outside the action range"):
        env.action_for(0.1, 15.0)


def test_evaluate_zero_row_scores_exactly_the_law_it_wraps():
    env = gym.make("ILCLinearSchedule-v0", trials=10).unwrapped
    factories, _ = hand_designed_agents(env, ["phase-lead"])
    ev = evaluate(env, None, variations=3, seed=2, baselines=factories, include_random=False)
    assert ev.methods == ["zero", "theory", "phase-lead"]
    assert [c.score for c in ev.of("zero")] == [c.score for c in ev.of("phase-lead")]
    absolute = gym.make("ILCLinearSchedule-v0", trials=10, action="absolute").unwrapped
    assert "zero" not in evaluate(absolute, None, variations=1, baselines={}).methods
    env.close()
    absolute.close()


def test_policy_agent_replays_the_schedule_env_and_runs_in_compare(tmp_path):
    """``PolicyAgent`` builds the schedule env's observations from the campaign's history:
    on the same plant, reference and noise its campaign is the schedule env's, bit for bit;
    ``rl:<folder>`` is an agent of ``compare``; a trial or a law the policy does not fit is
    refused."""
    out = MODELS / "linear-ppo"
    env = gym.make("ILCLinearSchedule-v0").unwrapped
    model = load_model(out / "model.zip")
    variation = held_out(env.family, 3, seed=4)[2]
    in_env = policy_campaign(env, sb3_policy(model), variation, 7, 0, "learned")
    agent = PolicyAgent(out)
    as_agent = agent_campaign(env, agent, variation, 7, 0, "agent")
    np.testing.assert_array_equal(in_env.rms, as_agent.rms)
    np.testing.assert_array_equal(in_env.gain, np.array(agent.gains)[: len(in_env.gain)])
    assert not np.all(in_env.gain == 1.0)  # the trained policy moved off the law

    code = main(
        [
            "compare",
            "--env",
            "ILCLinear-v0",
            "--agents",
            f"phase-lead,rl:{out}",
            "--trials",
            "25",
            "--seeds",
            "1",
            "--out",
            str(tmp_path / "cmp"),
            "--no-progress",
        ]
    )
    assert code == 0
    summary = json.loads((tmp_path / "cmp" / "summary.json").read_text())
    assert [row["agent"] for row in summary["agents"]] == ["phase-lead", f"rl:{out}"]
    assert all(path.is_file() for path in (tmp_path / "cmp").iterdir())  # no "/" in names

    with pytest.raises(ValueError, match=r"trained on trials of 100 samples x 1 joint\(s\)"):
        agent.reset(np.zeros((1000, 6)), 0.001)
    other = Task(dt=0.01, p=100, n=1, setup=None, models=[ilc_gym.plants.tt3000()])
    with pytest.raises(ValueError, match="on this env the catalogue's phase-lead is"):
        agent.check_task(other)
    with pytest.raises(ValueError, match="no such model file or training folder"):
        PolicyAgent(tmp_path / "none")
    env.close()


SHIPPED_LAWS = {
    "linear-ppo": "phase-lead",
    "scara-ppo": "phase-lead",
    "arm6-ppo": "unit-gain-d-type",
}
"""The catalogue law each shipped policy's residual map scales."""


@pytest.mark.parametrize("name", list(SHIPPED_LAWS))
def test_shipped_models_load_run_and_their_summary_holds_the_claim(name):
    """``models/<name>`` loads as an agent and runs trials on its base env; its evaluation
    summary records the zero row equal to its law's, the theory row and the comparisons, and
    the learned schedule more than two SEs above the best fixed law."""
    folder = MODELS / name
    assert sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) < 1_000_000
    agent = PolicyAgent(folder)
    base = agent.schedule_env.make_base_env(agent.schedule_env.family.nominal())
    history = run_campaign(base, agent, 3, seed=0)
    base.close()
    assert history.rms[-1] < history.rms[0] and len(agent.gains) == 2  # 3 trials, 2 updates
    summary = json.loads((folder / "summary.json").read_text())
    rows = {row["method"]: row for row in summary["summary"]}
    assert rows["zero"]["score_mean"] == rows[SHIPPED_LAWS[name]]["score_mean"]
    assert {"learned", "random", "theory", "wavelet-tuning", "unit-gain-d-type"} <= set(rows)
    comparisons = summary["comparisons"]
    best = comparisons["learned_minus_best_fixed"]
    assert best["diff"] == pytest.approx(
        rows["learned"]["score_mean"] - rows[comparisons["best_fixed"]]["score_mean"]
    )
    # issue 27's acceptance, on each family's held-out set: more than twice its SE above the
    # best fixed law
    assert best["diff"] > 2 * best["se"], (name, best)
