"""ilc-gym sweep: spec validation, streamed and resumable results, identical rows from every
executor (in-process, process pool, a local Ray instance), Ctrl-C, the maps, compare --workers."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from interruptible import popen_interruptible

from ilc_gym import History, cli, comparison, executor
from ilc_gym.commands.sweep import override
from ilc_gym.executor import cells as executor_cells
from ilc_gym.sweep import load_spec, parse_spec
from ilc_gym.sweep.spec import SpecError, example_path, example_specs, read_spec

ROOT = Path(__file__).resolve().parents[1]

SPEC = """
env = "ILCLinear-v0"
trials = {trials}
seeds = 2

[env_kwargs]
plant = "tt3000"

[[agents]]
name = "phase-lead"
params = {{ lead = 5 }}
[agents.grid]
cutoff_hz = [10.0, 25.0]

[[agents]]
name = "wavelet-tuning"
params = {{ wavelet = "db3" }}
[agents.grid]
bandwidth_hz = [15.0, 25.0]
level = [2, 3]
"""
CELLS = 2 * 2 + 2 * 2 * 2  # (phase-lead 2 + wavelet 4) × 2 seeds


def write_spec(tmp_path: Path, text: str | None = None, trials: int = 12) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.format(trials=trials) if text is None else text)
    return path


def rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "results.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def numbers(folder: Path) -> list[tuple]:
    """Every row without its wall time, sorted: what must not depend on the executor."""
    return sorted(tuple(v for k, v in r.items() if k != "wall_seconds") for r in rows(folder))


def sweep(*argv: str) -> int:
    return cli.main(["sweep", *argv, "--no-progress"])


def error_of(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as exc:
        sweep(*argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.startswith("usage: ilc-gym sweep")
    return err.strip().splitlines()[-1]


# --- validation ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            'env = "ILCLinear-v0"',
            'env = "ILCLinaer-v0"',
            "unknown env 'ILCLinaer-v0'; ilc-gym envs: ILCArm6-v0, ILCArm6Schedule-v0, "
            "ILCLinear-v0, ",
        ),
        (
            'plant = "tt3000"',
            'plant = "tt3000"\nnoise = 0.1',
            "unknown argument 'noise' for env ILCLinear-v0; its arguments: plant, reference, dt, "
            "duration, injection, input_plant, noise_std, command_limit, divergence_bound, "
            "disturbance, disturbance_at, render_mode",
        ),
        (
            'name = "phase-lead"',
            'name = "phase-leed"',
            "unknown agent 'phase-leed'; known agents: phase-lead, wavelet-tuning, d-type",
        ),
        (
            "cutoff_hz = [",
            "cutof_hz = [",
            "unknown parameter 'cutof_hz' for agent 'phase-lead'; its parameters: gain, lead, "
            "cutoff_hz, window, normalize",
        ),
        ("seeds = 2", "seeds = 2\nseed = 3", "unknown key 'seed' in the spec; valid keys: env, "),
        ("level = [2, 3]", "level = []", "agents[1].grid.level must be a non-empty list"),
        ("level = [2, 3]", "level = [2, 3]\nwavelet = ['db2']", "parameter 'wavelet' of agent"),
        ("level = [2, 3]", "level = [2, 9]", "agent 'wavelet-tuning' with "),
    ],
)
def test_bad_spec_exits_2_naming_the_problem(tmp_path, capsys, old, new, message):
    text = SPEC.format(trials=5).replace(old, new, 1)
    spec = write_spec(tmp_path, text)
    line = error_of(capsys, str(spec), "--out", str(tmp_path / "out"))
    assert message in line
    assert not (tmp_path / "out").exists()  # nothing ran, nothing written


def test_spec_cells_are_the_product(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the shipped examples load by name from anywhere
    assert example_specs() == ["paper000-fb-levels", "paper002-cutoff-gain"]
    spec = load_spec("paper000-fb-levels")
    counts = {}
    for cell in spec.cells():
        counts[cell.agent] = counts.get(cell.agent, 0) + 1
    lead = next(a for a in spec.agents if a.name == "phase-lead")
    wave = next(a for a in spec.agents if a.name == "wavelet-tuning")
    seeds = len(spec.seeds)
    assert counts["phase-lead"] == len(lead.grid["cutoff_hz"]) * seeds
    assert counts["wavelet-tuning"] == np.prod([len(v) for v in wave.grid.values()]) * seeds
    assert set(wave.grid["band_mapping"]) == {"paper", "hz"}
    assert load_spec(example_path("paper002-cutoff-gain")).trials == 1000
    with pytest.raises(SpecError, match=r"seeds repeats a seed"):
        parse_spec(
            {"env": "ILCLinear-v0", "trials": 1, "seeds": [1, 1], "agents": [{"name": "d-type"}]}
        )


def test_examples_by_name_and_set_overrides(tmp_path, capsys, monkeypatch):
    """``SPEC`` or ``--example`` names a shipped spec; ``--set`` changes values (dotted keys
    reach into tables) before the spec is checked, so a bad override fails like a bad spec."""
    monkeypatch.chdir(tmp_path)
    raw = read_spec("paper002-cutoff-gain")
    changed = override(raw, ["trials=3", "seeds=[4, 5]", "env_kwargs.noise_std=0.0"])
    assert (changed["trials"], changed["seeds"], changed["env_kwargs"]["noise_std"]) == (
        3,
        [4, 5],
        0.0,
    )
    assert raw["trials"] == 1000 and raw["env_kwargs"]["noise_std"] == 2e-5  # not modified
    with pytest.raises(ValueError, match=r"'trials' is not a table of the spec"):
        override(raw, ["trials.x=1"])
    line = error_of(capsys, "--example", "nope")
    assert "argument --example: invalid choice: 'nope'" in line
    line = error_of(capsys, "paper002-cutoff-gain", "--example", "paper000-fb-levels")
    assert line.endswith("give a spec: a TOML file or an example name, or --example NAME")
    line = error_of(capsys, "paper002-cutoff-gain", "--set", "trials=0")
    assert "trials" in line
    line = error_of(capsys, "nope")
    assert line.endswith(
        "cannot read spec 'nope': No such file or directory; or an example: "
        "paper000-fb-levels, paper002-cutoff-gain"
    )
    assert not (tmp_path / "results").exists()


def test_output_folder_checks(tmp_path, capsys):
    spec = write_spec(tmp_path, trials=3)
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert "is a file, not a folder" in error_of(capsys, str(spec), "--out", str(afile))
    line = error_of(capsys, str(spec), "--out", str(afile / "out"))  # under a file: even root
    assert line.startswith("ilc-gym sweep: ") and "Not a directory" in line, line
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    line = error_of(capsys, str(spec), "--out", str(other))
    assert f"output folder {other} is not empty (1 entries, e.g. notes.txt)" in line
    assert sweep(str(spec), "--out", str(other), "--force", "--workers", "1") == 0
    assert (other / "notes.txt").read_text() == "mine"  # --force removes only a sweep's files
    assert len(rows(other)) == CELLS


# --- resume, Ctrl-C, a different spec -------------------------------------------------------


def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch, capsys):
    spec = write_spec(tmp_path)
    out = tmp_path / "out"
    real = executor.run_cell
    calls = []

    def interrupting(cell, keep_history=False, **options):
        calls.append(cell)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(cell, keep_history, **options)

    monkeypatch.setattr(executor_cells, "run_cell", interrupting)
    assert sweep(str(spec), "--out", str(out), "--workers", "1", "--batch", "1") == 130
    assert "rerun the same command to resume" in capsys.readouterr().err
    assert len(rows(out)) == 3  # every finished cell kept, the one in flight lost
    assert json.loads((out / "sweep.json").read_text())["status"] == "interrupted"

    calls.clear()
    monkeypatch.setattr(
        executor_cells,
        "run_cell",
        lambda c, k=False, **options: (calls.append(c), real(c, k, **options))[1],
    )
    assert sweep(str(spec), "--out", str(out), "--workers", "1", "--batch", "1") == 0
    assert len(calls) == CELLS - 3
    done = rows(out)
    assert len(done) == CELLS
    assert len({tuple(r.values()) for r in done}) == CELLS
    calls.clear()
    assert (
        sweep(str(spec), "--out", str(out), "--workers", "1", "--batch", "1") == 0
    )  # nothing left to do
    assert calls == []
    assert {p.name for p in out.glob("map_*.png")} == {
        f"map_{a}_{m}.png"
        for a in ("phase-lead", "wavelet-tuning")
        for m in ("final_rms", "divergence_onset")
    }
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["status"] == "complete"
    assert manifest["versions"]["ilc-gym"]
    assert manifest["spec"]["trials"] == 12

    write_spec(tmp_path, trials=13)  # another spec: refused, then --force starts over
    capsys.readouterr()
    line = error_of(capsys, str(spec), "--out", str(out))
    assert "holds a sweep of another spec" in line
    calls.clear()
    assert sweep(str(spec), "--out", str(out), "--workers", "1", "--batch", "1", "--force") == 0
    assert len(calls) == CELLS
    assert len(rows(out)) == CELLS


def ctrl_c_sweep(tmp_path: Path, *options: str) -> tuple[int, str]:
    """Run a 400-trial sweep in a child with ``options``, Ctrl-C it after its first row
    (exit 130, no traceback), then rerun it in one process to the end; return the rows the
    interrupted run kept and the rerun's stderr."""
    spec = write_spec(tmp_path, trials=400)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    command = [sys.executable, "-m", "ilc_gym.cli", "sweep", str(spec), "--out", str(out)]
    proc = popen_interruptible(
        [*command, *options, "--no-progress"], env=env, stderr=subprocess.PIPE, text=True
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if (out / "results.csv").exists() and len(rows(out)) >= 1:
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:  # never leave a sweep behind
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    kept = len(rows(out))
    again = subprocess.run(
        [*command, "--workers", "1", "--no-progress"], env=env, capture_output=True, text=True
    )
    assert again.returncode == 0, again.stderr
    assert len(rows(out)) == CELLS
    return kept, again.stderr


def test_ctrl_c_stops_the_pool_and_keeps_finished_rows(tmp_path):
    kept, rerun = ctrl_c_sweep(tmp_path, "--workers", "2", "--batch", "1")
    assert 1 <= kept < CELLS
    assert f"{CELLS - kept} already in" not in rerun
    assert f", {kept} already in" in rerun


# --- the same numbers from every executor ---------------------------------------------------


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'ilc-gym[ray]')")
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": str(ROOT)}},
    )
    yield ray
    ray.shutdown()


def test_identical_rows_in_process_pool_and_ray(tmp_path, local_ray):
    spec = write_spec(tmp_path)
    runs = {  # every executor batches the cells (one env configuration) unless --batch 1
        "single": ["--workers", "1", "--batch", "1"],
        "pool": ["--workers", "2", "--batch", "1"],
        "ray": ["--ray", "--batch", "1"],
        "ray-batched": ["--ray", "--batch", "4"],
    }
    for name, options in runs.items():
        assert sweep(str(spec), "--out", str(tmp_path / name), *options) == 0
        assert len(rows(tmp_path / name)) == CELLS
    for name in ("pool", "ray", "ray-batched"):
        assert numbers(tmp_path / "single") == numbers(tmp_path / name), name
    assert local_ray.is_initialized()  # the sweep left the instance it found running
    # the rows carry compare's metrics: a campaign of phase-lead at 25 Hz diverges on tt3000
    by = {(r["agent"], r["cutoff_hz"], r["seed"]): r for r in rows(tmp_path / "single")}
    assert float(by[("phase-lead", "10.0", "0")]["final_rms"]) < 1e-3


def test_histories_and_sweep_plot(tmp_path, capsys):
    spec = write_spec(tmp_path, trials=4)
    out = tmp_path / "out"
    assert sweep(str(spec), "--out", str(out), "--workers", "1", "--save-histories") == 0
    saved = sorted((out / "histories").glob("*.npz"))
    assert len(saved) == CELLS
    for path in out.glob("map_*.png"):
        path.unlink()
    capsys.readouterr()
    assert cli.main(["sweep-plot", str(out)]) == 0
    assert len(capsys.readouterr().out.split()) == 4
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep-plot", str(tmp_path)])
    assert exc.value.code == 2


def test_compare_workers_gives_the_sequential_table(tmp_path):
    kwargs = {"env_kwargs": {"plant": "tt3000"}, "trials": 6, "seeds": 2}
    agents = ["phase-lead", "gradient"]
    one = comparison.compare("ILCLinear-v0", agents, **kwargs)
    two = comparison.compare("ILCLinear-v0", agents, workers=2, out=tmp_path, **kwargs)
    assert one.table() == two.table()
    assert one.summary() == two.summary()
    for name in agents:
        assert two.runs[name].seeds == [0, 1]
        for seed, a in zip(one.runs[name].seeds, one.runs[name].histories, strict=True):
            saved = History.load(tmp_path / f"history_{name}_seed{seed}.npz")  # written whole
            np.testing.assert_array_equal(a.rms, saved.rms)
            np.testing.assert_array_equal(a.commands, saved.commands)
