"""The RL baseline where schedules matter: the arm's schedule env, the families' trial-varying
disturbances and the feature that lets a policy see them."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import ilc_gym  # noqa: F401  (registers the envs)
from ilc_gym.rl.arm_family import Arm6Family, nominal_arm_gains
from ilc_gym.rl.evaluation import agent_campaign, hand_designed_agents, policy_campaign
from ilc_gym.rl.features import error_correlation, error_features
from ilc_gym.rl.variations import (
    DISTURBANCE_PROBABILITY,
    LinearTT3000Family,
    ScaraFamily,
    held_out,
)


def test_the_arm_schedule_env_passes_gymnasium_and_sb3_checkers():
    env = gym.make("ILCArm6Schedule-v0", trials=3)
    assert env.action_space.shape == (12,)  # a gain and a cutoff per joint
    assert env.observation_space.shape == (6 * (3 + 8) + 1 + 12,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_the_arm_zero_action_is_the_catalogue_law_bit_for_bit():
    """Paper 002's unit-gain D-type with Sec. 5's gains and Table 1's cutoffs, as the catalogue
    designs it on the nominal arm, and the schedule env at rest run the same campaign."""
    env = gym.make("ILCArm6Schedule-v0", trials=4).unwrapped
    assert env.law_name == "unit-gain-d-type"
    np.testing.assert_array_equal(env.nominal_gain, [0.5, 0.5, 0.5, 0.2, 0.2, 0.2])
    np.testing.assert_array_equal(env.nominal_cutoff_hz, [36.0, 27.0, 100.0, 15.0, 27.0, 34.0])
    factories, _ = hand_designed_agents(env, ["unit-gain-d-type"])
    variation = next(
        v for v in held_out(env.family, 8, seed=1) if v.description["disturbance_ratio"]
    )
    zero = np.zeros(env.action_space.shape, np.float32)
    at_rest = policy_campaign(env, lambda _: zero, variation, 5, 0, "zero")
    fixed = agent_campaign(env, factories["unit-gain-d-type"](), variation, 5, 0, "fixed")
    np.testing.assert_array_equal(at_rest.rms, fixed.rms)
    np.testing.assert_array_equal(at_rest.gain[0], env.nominal_gain)
    env.close()


def test_the_arm_family_draws_drives_payload_references_and_a_torque_disturbance():
    family = Arm6Family()
    kp0 = np.asarray(nominal_arm_gains())
    rng = np.random.default_rng(3)
    draws = [family.sample(rng) for _ in range(40)]
    disturbed = [v for v in draws if v.description["disturbance_ratio"] > 0]
    assert 0.5 < len(disturbed) / len(draws) < 0.95  # 3/4 of the episodes
    for v in draws:
        kappa = np.asarray(v.description["kp_factor"])
        assert kappa.shape == (6,) and np.all((kappa >= 0.7) & (kappa <= 1.4))
        np.testing.assert_allclose(v.env_kwargs["kp"], kp0 * kappa)
        assert v.env_kwargs["reference"].shape == (1000, 6)
        assert 0.0 <= v.env_kwargs["payload_kg"] <= 2.0
    v = disturbed[0]
    (spec,) = v.env_kwargs["disturbance"]
    peak = np.max(np.abs(v.env_kwargs["reference"]), axis=0)
    ratio = v.description["disturbance_ratio"]
    np.testing.assert_allclose(spec["rms"], ratio * kp0 * peak)  # ρ_d·Kp_i⁰·max|r_i|, N·m
    assert spec["kind"] == "noise" and spec["cutoff_hz"] == v.description["disturbance_cutoff_hz"]
    # the base env draws it anew every trial: two trials of one command differ
    env = gym.make("ILCArm6-v0", **v.env_kwargs)
    _, info = env.reset(seed=0)
    _, _, _, _, first = env.step(info["reference"])
    env.reset()
    _, _, _, _, second = env.step(info["reference"])
    assert first["rms"] != second["rms"]
    assert first["disturbance_rms"] == pytest.approx(
        np.sqrt(np.mean(np.square(spec["rms"]))), rel=0.5
    )
    env.close()
    nominal = family.nominal()
    assert "disturbance" not in nominal.env_kwargs and nominal.env_kwargs["reference"] == "harmonic"
    test = held_out(family, 3)
    assert [t.description["reference"] for t in test] == ["cosine", "multi-frequency", "harmonic"]


@pytest.mark.parametrize("family", [LinearTT3000Family(), ScaraFamily()])
def test_the_single_joint_families_draw_the_disturbance_where_it_acts(family):
    rng = np.random.default_rng(0)
    draws = [family.sample(rng) for _ in range(200)]
    share = np.mean([v.description["disturbance_ratio"] > 0 for v in draws])
    assert abs(share - DISTURBANCE_PROBABILITY) < 0.1
    v = next(v for v in draws if v.description["disturbance_ratio"] > 0)
    (spec,) = v.env_kwargs["disturbance"]
    scale = 1.0 if isinstance(family, LinearTT3000Family) else 300.0  # output / shoulder Kp
    expected = (
        v.description["disturbance_ratio"] * scale * np.max(np.abs(v.env_kwargs["reference"]))
    )
    assert spec["rms"] == pytest.approx(expected)
    if isinstance(family, LinearTT3000Family):
        assert v.env_kwargs["disturbance_at"] == "output"
    groups = family.categories(v.description)
    assert groups["disturbance"] in ("weak (< 1 %)", "strong (>= 1 %)")
    assert family.categories(family.nominal().description)["disturbance"] == "none"
    with pytest.raises(ValueError, match="disturbance_cutoff_hz must stay below the Nyquist"):
        type(family)(disturbance_cutoff_hz=(1.0, 60.0))
    with pytest.raises(ValueError, match="disturbance_probability"):
        type(family)(disturbance_probability=1.5)


def test_error_correlation_is_the_normalized_inner_product_per_joint():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    b[:, 1] = 2.0 * a[:, 1]  # same shape: 1
    b[:, 2] = -a[:, 2]  # opposite: −1
    expected = [
        np.dot(a[:, i], b[:, i]) / np.linalg.norm(a[:, i]) / np.linalg.norm(b[:, i])
        for i in range(3)
    ]
    np.testing.assert_allclose(error_correlation(a, b), expected)
    assert error_correlation(a, b)[1] == pytest.approx(1.0)
    assert error_correlation(a, b)[2] == pytest.approx(-1.0)
    np.testing.assert_array_equal(error_correlation(a, None), 0.0)  # the first trial
    np.testing.assert_array_equal(error_correlation(np.zeros((5, 2)), np.ones((5, 2))), 0.0)
    features = error_features(a, np.ones(3), np.ones(3), 2, previous_error=b)
    np.testing.assert_allclose(features[6:9], expected)  # after the two RMS ratios


@pytest.mark.parametrize("gain", [0.25, 1.0])
def test_at_a_disturbance_floor_the_correlation_is_minus_half_the_gain(gain):
    """The feature's documented meaning: for e_{j+1} = (1 − γ)·e_j + d_j − d_{j+1} (d white over
    trials) consecutive errors correlate as −γ/2 once the repeating error is gone."""
    rng = np.random.default_rng(1)
    p, trials = 20_000, 60
    d = rng.normal(size=(trials + 1, p, 1))
    e = np.zeros((p, 1))
    values = []
    for j in range(trials):
        new = (1.0 - gain) * e + d[j] - d[j + 1]
        if j > 30:
            values.append(error_correlation(new, e)[0])
        e = new
    assert np.mean(values) == pytest.approx(-gain / 2.0, abs=0.02)


def test_the_arm_policy_runs_in_compare_and_is_ranked_only_where_it_fits(capsys, tmp_path):
    """``rl:arm6-ppo`` is an agent of ``compare`` on the arm; a bench plan keeps it for an arm
    task at paper 002's set-up and marks it not applicable to a one-joint task."""
    from cli_helpers import run_cli

    from ilc_gym.bench import run as bench_run
    from ilc_gym.bench.suite import load_suite

    argv = ["compare", "--env", "ILCArm6-v0", "--agents", "unit-gain-d-type,rl:arm6-ppo"]
    code, out, err = run_cli(
        [*argv, "--trials", "2", "--seeds", "1", "--out", str(tmp_path / "c")], capsys
    )
    assert code == 0, err
    assert "rl:arm6-ppo" in out
    suite = tmp_path / "s.toml"
    suite.write_text(
        'suite = "t"\nsuite_version = "1"\nseeds = [0]\n'
        '[[tasks]]\nname = "arm"\nenv = "ILCArm6-v0"\ntrials = 2\n'
        "[tasks.conditions]\nnominal = {}\n"
        '[[tasks]]\nname = "tt3000"\nenv = "ILCLinear-v0"\nenv_kwargs = { plant = "tt3000" }\n'
        "trials = 2\n[tasks.conditions]\nnominal = {}\n"
    )
    planned = bench_run.plan(load_suite(suite), ["unit-gain-d-type", "rl:arm6-ppo"])
    assert ("rl:arm6-ppo", "arm") not in planned.not_applicable
    assert "trained on trials of 1000 samples" in planned.not_applicable[("rl:arm6-ppo", "tt3000")]
