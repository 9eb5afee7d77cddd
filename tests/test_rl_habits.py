"""stable-baselines3 / rl-zoo users' habits on ``ilc-gym train``: ``--hyperparams FILE.yml``
(the zoo's format), ``--device``, an evaluation callback keeping ``best_model.zip``; the
shipped policies by name."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from ilc_gym.cli import main
from ilc_gym.rl import PolicyAgent
from ilc_gym.rl.hyperparams import load_hyperparams, parse_expression
from ilc_gym.rl.shipped import shipped_dir, shipped_models
from ilc_gym.rl.training import load_config, load_model, resolve_model

ZOO = """\
ILCLinearSchedule-v0:
  n_timesteps: !!float 2e2
  policy: 'MlpPolicy'
  n_envs: 1
  n_steps: 50
  batch_size: 25
  learning_rate: lin_3e-4
  policy_kwargs: "dict(log_std_init=-1.5, net_arch=dict(pi=[16], vf=[16]))"
"""


def test_zoo_file_eval_callback_and_best_model(tmp_path):
    """The zoo's table sets the steps, the network and a linear learning-rate schedule; the
    evaluation every 100 steps writes best_model.zip and evaluations.npz (2 evaluations)."""
    spec = tmp_path / "ppo.yml"
    spec.write_text(ZOO)
    out = tmp_path / "run"
    argv = ["train", "--hyperparams", str(spec), "--env-kw", "trials=5", "--out", str(out)]
    argv += ["--eval-every", "100", "--eval-episodes", "2", "--no-progress", "--no-tensorboard"]
    assert main(argv) == 0
    config = load_config(out)
    assert config["timesteps"] == 200 and config["device"] == "cpu"
    assert config["algo_kwargs"]["n_steps"] == 50
    model = load_model(out / "model.zip")
    assert config["algo_kwargs"]["policy_kwargs"]["log_std_init"] == -1.5
    assert model.policy.log_std.detach().numpy() == pytest.approx([-1.5, -1.5], abs=0.05)
    assert model.policy.net_arch == {"pi": [16], "vf": [16]}
    assert model.lr_schedule(1.0) == pytest.approx(3e-4) and model.lr_schedule(0.5) == 1.5e-4
    best = load_model(out / "best_model.zip")
    assert best.observation_space == model.observation_space
    evaluations = np.load(out / "eval" / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [100, 200]
    assert evaluations["results"].shape == (2, 2)  # 2 evaluations x 2 campaigns


def test_zoo_files_are_read_without_running_code(tmp_path):
    assert parse_expression("dict(a=1, b=[2, 3], c=dict(d=(4,)))", "x") == {
        "a": 1,
        "b": [2, 3],
        "c": {"d": (4,)},
    }
    with pytest.raises(ValueError, match=r"only literals and dict\(...\) are read, got 'nn.ReLU'"):
        parse_expression("dict(activation_fn=nn.ReLU)", "x")
    spec = tmp_path / "h.yml"
    spec.write_text("ILCLinearSchedule-v0:\n  normalize: true\n")
    with pytest.raises(ValueError, match="not supported here: normalize"):
        load_hyperparams(spec, "ILCLinearSchedule-v0")
    with pytest.raises(ValueError, match=r"no table for ILCScaraSchedule-v0 \(its env ids: ILC"):
        load_hyperparams(spec, "ILCScaraSchedule-v0")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--device", "cuda"], "--device cuda: torch sees no CUDA device here"),
        (["--device", "gpu0"], "--device gpu0: not a torch device"),
        (["--eval-every", "0"], "--eval-every must be a positive integer, got 0"),
        (["--hyperparams", "/no/such.yml"], "cannot read /no/such.yml"),
    ],
)
def test_bad_rl_options_exit_2(argv, message, capsys, tmp_path):
    import torch

    if torch.cuda.is_available() and argv[1] == "cuda":
        pytest.skip("this machine has CUDA")
    with pytest.raises(SystemExit) as exc:
        main(["train", *argv, "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_shipped_policies_resolve_by_name_and_a_path_wins(tmp_path, monkeypatch):
    """A shipped policy's name resolves inside the package from any working folder; an
    existing path of the same name is used instead; an unknown name lists the shipped ones."""
    assert shipped_models() == ["arm6-ppo", "linear-ppo", "scara-ppo"]
    monkeypatch.chdir(tmp_path)
    model, folder = resolve_model("linear-ppo")
    assert folder == shipped_dir() / "linear-ppo" and model == folder / "model.zip"
    assert PolicyAgent("linear-ppo").schedule_env.spec.id == "ILCLinearSchedule-v0"
    mine = tmp_path / "linear-ppo"
    mine.mkdir()
    with pytest.raises(FileNotFoundError, match=r"linear-ppo: no model\.zip and no checkpoints"):
        resolve_model("linear-ppo")  # the local folder, not the shipped policy
    with pytest.raises(ValueError, match=r"shipped: arm6-ppo, linear-ppo, scara-ppo"):
        PolicyAgent("linear-sac")
