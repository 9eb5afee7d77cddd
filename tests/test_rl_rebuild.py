"""Learned results that rebuild: a short seeded training run's policy is pinned by its digest,
and every shipped policy is the one its ``train.json`` says was trained."""

import json

import pytest

from ilc_gym.rl.digest import library_versions, policy_digest
from ilc_gym.rl.shipped import shipped_dir, shipped_models
from ilc_gym.rl.training import load_model, train

# The short run below, trained with this package's training path (schedule env, features,
# action map, PPO defaults, seeding) and these library versions. A change to the training
# path changes the digest and fails this test: re-pin it on purpose, and rebuild the shipped
# policies (make models), whose weights then change too.
PINNED_DIGEST = "cdd60b1f2b961bc1eff8935c2380b4055c95ef81edc389cceff33bb64fa4dfad"
PINNED_VERSIONS = {
    "torch": "2.13.0+cpu",
    "stable_baselines3": "2.9.2",
    "numpy": "2.4.6",
    "gymnasium": "1.4.0",
    "scipy": "1.17.1",
    "PyWavelets": "1.9.0",
}


def test_a_short_seeded_training_run_gives_the_pinned_policy(tmp_path):
    versions = library_versions()
    other = {k: (v, versions[k]) for k, v in PINNED_VERSIONS.items() if versions[k] != v}
    if other:
        pytest.skip(f"the digest was pinned with other library versions (pinned, here): {other}")
    result = train(
        "ILCLinearSchedule-v0",
        out=tmp_path,
        timesteps=512,
        seed=3,
        checkpoint_every=10_000,
        env_kwargs={"trials": 8},
        algo_kwargs={"n_steps": 128, "batch_size": 64, "learning_rate": 1e-3},
        progress=False,
        tensorboard=False,
    )
    assert result.timesteps == 512
    assert result.policy_sha256 == PINNED_DIGEST
    assert policy_digest(load_model(result.model)) == PINNED_DIGEST  # as saved and loaded
    summary = json.loads((tmp_path / "train.json").read_text())
    assert summary["policy_sha256"] == PINNED_DIGEST
    assert summary["versions"] == versions


@pytest.mark.parametrize("name", shipped_models())
def test_each_shipped_policy_is_the_one_its_training_wrote(name):
    folder = shipped_dir() / name
    summary = json.loads((folder / "train.json").read_text())
    assert summary["policy_sha256"] == policy_digest(load_model(folder / "model.zip"))
    assert set(summary["versions"]) >= set(PINNED_VERSIONS)


def test_the_three_families_are_shipped():
    assert {"linear-ppo", "scara-ppo", "arm6-ppo"} <= set(shipped_models())


def test_a_rebuild_says_whether_it_is_the_shipped_policy(tmp_path):
    from ilc_gym.rl.digest import compare_training

    def folder(name, digest, torch="2.13.0+cpu"):
        path = tmp_path / name
        path.mkdir()
        summary = {"policy_sha256": digest, "versions": {"torch": torch}}
        (path / "train.json").write_text(json.dumps(summary))
        return str(path)

    shipped = folder("shipped", "ab" * 32)
    assert "the same policy as" in compare_training(folder("same", "ab" * 32), shipped)
    other = compare_training(folder("other", "cd" * 32, torch="2.14.0"), shipped)
    assert "a DIFFERENT policy" in other and "'torch': ('2.13.0+cpu', '2.14.0')" in other
    assert "no trained policy" in compare_training(str(tmp_path / "missing"), shipped)


def test_a_run_can_start_from_a_trained_policy(tmp_path, capsys):
    """``init_policy``: the new model starts with the source's weights (with a learning rate of
    0 they stay exactly those), ``config.json`` names the source and its digest; a policy of
    other spaces is refused before training, as a usage error."""
    from cli_helpers import run_cli, usage_error

    shipped = json.loads((shipped_dir() / "linear-ppo" / "train.json").read_text())
    result = train(
        "ILCLinearSchedule-v0",
        out=tmp_path / "warm",
        timesteps=64,
        seed=1,
        checkpoint_every=10_000,
        env_kwargs={"trials": 4},
        algo_kwargs={"n_steps": 32, "batch_size": 16, "learning_rate": 0.0},
        progress=False,
        tensorboard=False,
        init_policy="linear-ppo",
    )
    assert result.policy_sha256 == shipped["policy_sha256"]
    config = json.loads((tmp_path / "warm" / "config.json").read_text())
    assert config["init_policy"] == {
        "spec": "linear-ppo",
        "policy_sha256": shipped["policy_sha256"],
    }
    argv = ["train", "--env", "ILCArm6Schedule-v0", "--init-policy", "linear-ppo"]
    last = usage_error(*run_cli([*argv, "--out", str(tmp_path / "arm")], capsys), "train")
    assert last.startswith("ilc-gym train: error: --init-policy: linear-ppo: its observation_space")
    assert "is not the env's Box(-10.0, 10.0, (79,), float32)" in last


def _make_models_trainings():
    """The ``ilc-gym train`` command lines of the Makefile's ``models`` recipe, as argv lists."""
    import shlex
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "Makefile").read_text()
    recipe = text.split("\nmodels:", 1)[1].split("\n\n", 1)[0].replace("\\\n", " ")
    commands = []
    for line in recipe.splitlines():
        words = shlex.split(line)
        if words[:2] == ["$(BIN)/ilc-gym", "train"]:
            commands.append(words[1:])
    return commands


def test_make_models_trains_each_shipped_policy_with_its_recorded_configuration():
    """``make models`` rebuilds what is shipped: its train commands are, argument by argument,
    the configurations the shipped policies' ``config.json`` recorded, one per shipped policy."""
    from pathlib import Path

    from ilc_gym.cli import build_parser
    from ilc_gym.commands._args import parse_assignments
    from ilc_gym.commands.train import resolve_hyperparams
    from ilc_gym.rl.training import algo_kwargs_for

    trained = {}
    for argv in _make_models_trainings():
        args = build_parser().parse_args(argv)
        trained[Path(args.out).name] = {
            "env_id": args.env,
            "env_kwargs": parse_assignments(args.env_kw, "--env-kw"),
            "algo": args.algo,
            "algo_kwargs": algo_kwargs_for(args.algo, resolve_hyperparams(args)),
            "seed": args.seed,
            "n_envs": args.n_envs,
            "timesteps": args.timesteps,
        }
    assert sorted(trained) == shipped_models()
    for name, expected in trained.items():
        config = json.loads((shipped_dir() / name / "config.json").read_text())
        assert {key: config[key] for key in expected} == expected, name
