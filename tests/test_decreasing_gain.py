"""The decreasing-gain law (``decreasing-gain``, :class:`ilc_gym.agents.DecreasingGainILC`) and
the ``theory`` row of ``ilc-gym evaluate``: stochastic-approximation ILC's γ_j = γ₀/(1 + (j−1)/k₀)
on a base law."""

from __future__ import annotations

import json
import math
import re

import gymnasium as gym
import numpy as np
import pytest

import ilc_gym  # noqa: F401  (registers the envs)
from ilc_gym import plants, run_campaign
from ilc_gym.agents import DecreasingGainILC, Task, catalogue, task_from_env
from ilc_gym.agents.decreasing_gain import WRAPPABLE_LAWS, design_k0

LAWS = sorted(WRAPPABLE_LAWS)


def crs465_task(joints=(5,), p: int = 400) -> Task:
    return Task(
        0.001,
        p,
        len(joints),
        setup="paper-002",
        plant_names=[f"crs465-j{j}" for j in joints],
        models=[plants.crs465(j) for j in joints],
    )


def reference(p: int, n: int, dt: float = 0.001) -> np.ndarray:
    t = np.arange(p) * dt
    return (0.1 * (1 - np.cos(2 * np.pi * t / (p * dt))))[:, None] * (1 + np.arange(n))


def errors(count: int, p: int, n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [1e-3 * rng.normal(size=(p, n)) for _ in range(count)]


def test_the_law_is_in_the_catalogue_and_its_file_format():
    assert "decreasing-gain" in catalogue.agent_names()
    assert DecreasingGainILC in catalogue.LAW_CLASSES


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("joints", [(5,), (1, 3, 5)])
def test_k0_inf_is_the_base_law_bit_for_bit(law, joints):
    task = crs465_task(joints)
    n = len(joints)
    scheduled = catalogue.make_agent("decreasing-gain", task, {"law": law, "k0": math.inf})
    base = catalogue.make_agent(law, task)
    ref = reference(400, n)
    np.testing.assert_array_equal(scheduled.reset(ref, 0.001), base.reset(ref, 0.001))
    for e in errors(8, 400, n):
        np.testing.assert_array_equal(scheduled.update(e), base.update(e))
    assert scheduled.trials == base.trials == 8


@pytest.mark.parametrize("law", LAWS)
def test_the_gain_of_update_j_is_g0_over_1_plus_j_minus_1_over_k0(law):
    """γ_j read from the agent equals γ₀/(1 + (j−1)/k₀) computed here, and update j equals the
    base law's update with that gain as a per-trial override, from the same state."""
    joints = (1, 3, 5)  # per-joint gains for the Oustaloup laws (Sec. 5)
    task, k0 = crs465_task(joints), 4.0
    agent = catalogue.make_agent("decreasing-gain", task, {"law": law, "k0": k0})
    base = catalogue.make_agent(law, task)
    ref = reference(400, len(joints))
    agent.reset(ref, 0.001)
    base.reset(ref, 0.001)
    gain0 = np.broadcast_to(np.asarray(catalogue.default_parameters(law, task)["gain"]), (3,))
    for j, e in enumerate(errors(10, 400, len(joints)), start=1):
        expected = np.array([g / (1.0 + (j - 1) / k0) for g in gain0])
        np.testing.assert_allclose(agent.scheduled_gain(j), expected, rtol=1e-15, atol=0)
        np.testing.assert_array_equal(agent.update(e), base.update(e, gain=expected))
    assert agent.scheduled_gain(1).tolist() == gain0.tolist()  # update 1 is the base law's
    np.testing.assert_allclose(agent.scheduled_gain(1 + 4 * 9) * 10, gain0, rtol=1e-14)


def test_the_designer_rule_is_the_first_trial_within_a_factor_2_of_the_lowest_error():
    env = gym.make("ILCLinear-v0")
    _, info = env.reset(seed=0)
    task = task_from_env(env)
    agent = catalogue.make_agent("decreasing-gain", task)
    assert agent.law == "phase-lead" and agent.k0 == "auto"
    assert agent.law_parameters == catalogue.default_parameters("phase-lead", task)
    agent.reset(info["reference"], info["dt"])
    rms = agent.design_rms
    assert rms.size == 101
    first = next(j for j in range(1, rms.size) if rms[j] <= 2 * rms.min())
    assert agent.k0_trials == first == 13  # the value docs/compare.md states
    # the rule is design_k0 on a fresh base law and the task's model, independent of the agent
    base = catalogue.make_agent("phase-lead", task)
    k0, levels = design_k0(base, list(task.models), info["reference"], info["dt"])
    assert k0 == 13 and np.array_equal(levels, rms)
    env.close()


def test_decreasing_gain_beats_the_fixed_law_under_trial_varying_noise():
    """Stochastic ILC: with a large non-repeating output disturbance the fixed-gain phase-lead
    law keeps feeding the last trial's noise back, the decreasing gain averages it out, and its
    final RMS (mean of the last 10 of 60 trials) is lower on every seed."""
    noise = [{"kind": "noise", "rms": 0.01, "cutoff_hz": 5.0}]
    fixed, decreasing = [], []
    for seed in range(4):
        env = gym.make("ILCLinear-v0", disturbance=noise)
        task = task_from_env(env)
        for finals, name in ((fixed, "phase-lead"), (decreasing, "decreasing-gain")):
            history = run_campaign(env, catalogue.make_agent(name, task), 60, seed=seed)
            finals.append(float(np.mean(history.rms[-10:])))
        env.close()
    fixed, decreasing = np.array(fixed), np.array(decreasing)
    assert np.all(decreasing < fixed), (decreasing, fixed)
    assert decreasing.mean() < 0.95 * fixed.mean(), (decreasing, fixed)


@pytest.mark.parametrize("k0", [0, -1.0, float("nan"), True, "fast", None, [3]])
def test_a_bad_k0_is_refused(k0):
    message = f'k0 must be a number of trials > 0 (inf: the fixed base law) or "auto", got {k0!r}'
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        DecreasingGainILC(k0=k0, model=plants.tt3000())
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        catalogue.make_agent("decreasing-gain", crs465_task(), {"k0": k0})


def test_an_unknown_law_or_a_missing_model_is_refused():
    message = (
        "law must be one of ['approx-d-type', 'd-type', 'phase-lead', 'unit-gain-d-type'], "
        "got 'norm-optimal'"
    )
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        DecreasingGainILC(law="norm-optimal", k0=5)
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        catalogue.make_agent("decreasing-gain", crs465_task(), {"law": "norm-optimal"})
    message = 'k0="auto" needs the nominal model (model=..., one per channel) or a number of trials'
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        DecreasingGainILC()
    message = (
        "law_parameters do not fit d-type: DTypeILC.__init__() missing 2 required positional "
        "arguments: 'gain' and 'cutoff_hz'"
    )
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        DecreasingGainILC(law="d-type", k0=5)


def test_without_a_nominal_model_the_catalogue_uses_the_fixed_k0():
    from ilc_gym.agents.decreasing_gain import FALLBACK_K0

    task = Task(0.01, 100, 1, setup="paper-000", plant_names=["tt3000"])  # no model
    agent = catalogue.make_agent("decreasing-gain", task)
    assert agent.k0 == agent.k0_trials == FALLBACK_K0 and agent.model is None


def test_a_saved_agent_loads_with_its_k0(tmp_path):
    from ilc_gym.agents import load_agent, save_agent

    task = crs465_task((1, 3))
    agent = catalogue.make_agent("decreasing-gain", task, {"law": "unit-gain-d-type"})
    agent.reset(reference(400, 2), 0.001)
    first, second = errors(2, 400, 2)
    agent.update(first)
    loaded = load_agent(save_agent(tmp_path / "a.npz", agent))
    assert loaded.k0_trials == agent.k0_trials and loaded.trials == 1
    np.testing.assert_array_equal(loaded.update(second), agent.update(second))


def test_evaluate_has_the_theory_row_and_the_best_fixed_comparison(tmp_path):
    from ilc_gym.rl.evaluation import evaluate, hand_designed_agents, theory_agent

    env = gym.make("ILCLinearSchedule-v0", trials=8).unwrapped
    factories, _ = hand_designed_agents(env, ["phase-lead", "unit-gain-d-type"])

    def still(_obs: np.ndarray) -> np.ndarray:  # the residual policy at rest, as "learned"
        return np.zeros(env.action_space.shape, dtype=np.float32)

    ev = evaluate(env, still, variations=2, seed=3, baselines=factories, include_random=False)
    assert ev.methods == ["learned", "zero", "theory", "phase-lead", "unit-gain-d-type"]
    _, params = theory_agent(env)
    assert params["law"] == env.law_name
    assert params["law_parameters"] == env.law_parameters
    assert ev.config["theory"]["law_parameters"] == env.law_parameters
    rows = {r["method"]: r for r in ev.summary()}
    fixed = ("zero", "phase-lead", "unit-gain-d-type")
    best = max(fixed, key=lambda m: rows[m]["score_mean"])
    c = ev.comparisons()
    assert c["best_fixed"] == best
    assert c["learned_minus_best_fixed"]["diff"] == rows[best]["learned_diff"]
    assert c["learned_minus_best_fixed"]["se"] == rows[best]["learned_diff_se"]
    assert c["learned_minus_theory"]["diff"] == rows["theory"]["learned_diff"]
    line = ev.comparison_line()
    assert line.startswith(f"best fixed law: {best}; learned − best fixed ")
    assert "learned − theory " in line
    ev.write(tmp_path)
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["comparisons"] == json.loads(json.dumps(c))
    without = evaluate(env, None, variations=1, baselines={}, include_theory=False)
    assert "theory" not in without.methods
    env.close()
