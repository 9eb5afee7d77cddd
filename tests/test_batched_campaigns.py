"""run_campaigns at parity with run_campaign: per-campaign HDF5 logs, checkpoints and resume,
an interrupted batched run that resumes to the uninterrupted result."""

import gymnasium as gym
import numpy as np
import pytest

import ilc_gym
from ilc_gym.agents import catalogue, task_from_env
from ilc_gym.checkpoint import load_checkpoint

pytestmark = pytest.mark.filterwarnings(
    "ignore:.*(unconventional shape|symmetric and normalized|np.float32).*:UserWarning"
)

FIELDS = ("errors", "commands", "rms", "rms_per_joint", "diverged", "probe", "reference")
CASES = [
    ("ILCLinear-v0", {"noise_std": 1e-4}, ["phase-lead", "model-free", "d-type"]),
    ("ILCScara-v0", {"noise_std": 1e-4, "randomize": 0.3}, ["d-type", "phase-lead", "gradient"]),
]
SEEDS = [4, 5, 6]
TRIALS = 9


def _agents(env_id, kwargs, laws):
    env = gym.make(env_id, **kwargs)
    task = task_from_env(env)
    env.close()
    return [catalogue.make_agent(law, task) for law in laws]


def _vector(env_id, kwargs, count=3):
    return gym.make_vec(env_id, num_envs=count, vectorization_mode="vector_entry_point", **kwargs)


def _same(a, b):
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.metadata == b.metadata
    assert list(a.recorded) == list(b.recorded)


def _interrupted_update(agent, at):
    """``agent`` (the law itself, so a checkpoint takes it) whose ``at``-th update raises
    KeyboardInterrupt (Ctrl-C while it learns)."""
    real, updates = agent.update, []

    def update(error, **overrides):
        updates.append(1)
        if len(updates) == at:
            raise KeyboardInterrupt
        return real(error, **overrides)

    agent.update = update
    return agent


@pytest.mark.parametrize(("env_id", "kwargs", "laws"), CASES, ids=["linear", "scara"])
def test_logs_and_checkpoints_are_run_campaigns_files(tmp_path, env_id, kwargs, laws):
    """Each campaign's log and last checkpoint are the files run_campaign writes."""
    vector = _vector(env_id, kwargs)
    paths = {kind: [tmp_path / f"{kind}{k}.h5" for k in range(3)] for kind in ("log", "ckpt")}
    batched = ilc_gym.run_campaigns(
        vector,
        _agents(env_id, kwargs, laws),
        TRIALS,
        SEEDS,
        metadata={"run": "x"},
        record="last",
        log=paths["log"],
        checkpoint=paths["ckpt"],
    )
    vector.close()
    for k, agent in enumerate(_agents(env_id, kwargs, laws)):
        env = gym.make(env_id, **kwargs)
        single = ilc_gym.run_campaign(
            env,
            agent,
            TRIALS,
            seed=SEEDS[k],
            metadata={"run": "x"},
            record="last",
            log=tmp_path / "single.h5",
            checkpoint=tmp_path / "single.npz",
        )
        env.close()
        _same(batched[k], single)
        _same(ilc_gym.History.load(paths["log"][k]), ilc_gym.History.load(tmp_path / "single.h5"))
        mine, theirs = load_checkpoint(paths["ckpt"][k]), load_checkpoint(tmp_path / "single.npz")
        _same(mine.history, theirs.history)
        np.testing.assert_array_equal(mine.command, theirs.command)
        assert (mine.seed, mine.probe, mine.env_state) == (
            theirs.seed,
            theirs.probe,
            theirs.env_state,
        )
        assert repr(mine.agent.state_dict()) == repr(theirs.agent.state_dict())


@pytest.mark.parametrize(("env_id", "kwargs", "laws"), CASES, ids=["linear", "scara"])
def test_an_interrupted_batch_resumes_to_the_uninterrupted_result(tmp_path, env_id, kwargs, laws):
    full = ilc_gym.run_campaigns(
        _vector(env_id, kwargs), _agents(env_id, kwargs, laws), TRIALS, SEEDS
    )
    checkpoints = [tmp_path / f"c{k}.npz" for k in range(3)]
    logs = [tmp_path / f"log{k}.h5" for k in range(3)]

    # Ctrl-C between vector steps: the 6th step never runs
    vector = _vector(env_id, kwargs)
    real, calls = vector.step, []

    def step(actions):
        calls.append(1)
        if len(calls) == 6:
            raise KeyboardInterrupt
        return real(actions)

    vector.step = step
    part = ilc_gym.run_campaigns(
        vector,
        _agents(env_id, kwargs, laws),
        TRIALS,
        SEEDS,
        interruptible=True,
        checkpoint=checkpoints,
        log=logs,
    )
    vector.close()
    assert [h.trials for h in part] == [5, 5, 5] and all(h.interrupted for h in part)
    for k in range(3):
        assert ilc_gym.History.load(logs[k]).trials == 5  # every done trial logged
        assert ilc_gym.History.load(logs[k]).interrupted

    # Ctrl-C in campaign 1's update of the 7th trial: campaign 0 has learned from it,
    # campaign 2 has not; every campaign keeps the trial, checkpoints at 7, 6 and 6 trials
    agents = [None, _interrupted_update(load_checkpoint(checkpoints[1]).agent, 2), None]
    again = ilc_gym.run_campaigns(
        _vector(env_id, kwargs),
        agents,
        TRIALS,
        [None] * 3,
        interruptible=True,
        checkpoint=checkpoints,
        resume=checkpoints,
    )
    assert [h.trials for h in again] == [7, 7, 7]
    assert [load_checkpoint(c).history.trials for c in checkpoints] == [7, 6, 6]

    # campaigns resumed at different trials, side by side, and one started afresh
    resumed = ilc_gym.run_campaigns(
        _vector(env_id, kwargs),
        [None, None, _agents(env_id, kwargs, laws)[2]],
        TRIALS,
        [None, None, SEEDS[2]],
        resume=[checkpoints[0], checkpoints[1], None],
    )
    for a, b in zip(resumed, full, strict=True):
        assert a.trials == TRIALS and not a.interrupted
        _same(a, b)


def test_per_campaign_files_are_checked():
    vector = _vector("ILCLinear-v0", {}, 2)
    agents = _agents("ILCLinear-v0", {}, ["phase-lead", "phase-lead"])
    with pytest.raises(ValueError, match="log must have 2 entries"):
        ilc_gym.run_campaigns(vector, agents, 2, [0, 1], log=["a.h5"])
    with pytest.raises(ValueError, match="checkpoint must be a sequence of 2 paths"):
        ilc_gym.run_campaigns(vector, agents, 2, [0, 1], checkpoint="c.npz")
    with pytest.raises(ValueError, match="agent is required unless resume"):
        ilc_gym.run_campaigns(vector, [None, agents[1]], 2, [0, 1])
    vector.close()
