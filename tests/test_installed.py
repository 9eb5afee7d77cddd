"""The wheel is the product: build it, install it into a fresh venv and run the documented
commands from an empty folder outside the repository.

The venv sees the test environment's already-installed dependencies through a ``.pth`` file
(so nothing is downloaded) and gets only the wheel itself, ``pip install --no-deps``; the
package it imports must be the installed one, never the source tree.
"""

from __future__ import annotations

import os
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(args: list[str], cwd: Path, env: dict[str, str], timeout: float = 300) -> str:
    done = subprocess.run(
        args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert done.returncode == 0, f"{' '.join(args)} exited {done.returncode}:\n{done.stderr}"
    return done.stdout


def _copy_sources(dest: Path) -> None:
    """The tracked and new (not ignored) files of the checkout, as ``make dist`` copies them."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.split(b"\0")
    for name in filter(None, (item.decode() for item in listed)):
        source = ROOT / name
        if source.is_file():
            target = dest / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(source.read_bytes())


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the venv's bin folder, the environment to run it with, an empty working folder)."""
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the sources to build are the tracked files")
    base = tmp_path_factory.mktemp("installed")
    src, dist = base / "src", base / "dist"
    _copy_sources(src)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    # sdist, then the wheel from the sdist (what an index would serve); the build backend is
    # the test environment's setuptools (no download)
    build = [sys.executable, "-m", "build", "--no-isolation", "--outdir", str(dist), str(src)]
    _run(build, base, env)
    (wheel,) = dist.glob("*.whl")
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], base, env)
    query = "import sysconfig; print(sysconfig.get_path('purelib'))"
    purelib = subprocess.run(
        [str(venv / "bin" / "python"), "-c", query],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    deps = [*site.getsitepackages(), sysconfig.get_path("purelib")]
    Path(purelib, "_test_dependencies.pth").write_text("\n".join(dict.fromkeys(deps)) + "\n")
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(venv / "bin" / "python"),
            "install",
            "--no-deps",
            "--no-index",
            "--quiet",
            str(wheel),
        ],
        base,
        env,
    )
    work = base / "empty"
    work.mkdir()
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return venv / "bin", env, work, wheel


def test_the_wheel_carries_the_data_and_the_typing_marker(installed):
    *_, wheel = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in (
        "ilc_gym/py.typed",
        "ilc_gym/envs/assets/scara.urdf",
        "ilc_gym/envs/assets/arm6.urdf",
        "ilc_gym/rl/models/linear-ppo/model.zip",
        "ilc_gym/rl/models/linear-ppo/config.json",
        "ilc_gym/rl/models/scara-ppo/train.json",
        "ilc_gym/rl/models/arm6-ppo/model.zip",
        "ilc_gym/sweep/examples/paper000-fb-levels.toml",
        "ilc_gym/sweep/examples/paper002-cutoff-gain.toml",
    ):
        assert name in names, name
    assert not any(n.startswith(("tests/", "docs/", "examples/")) for n in names)


def test_the_documented_commands_run_from_an_empty_folder(installed):
    """From outside the repository: ``--version``, every registered id, a short ``compare``,
    a shipped policy by name (``evaluate`` and ``rl:`` in ``compare``), a packaged sweep with a
    small override, ``reproduce all --quick``."""
    bin_dir, env, work, _ = installed
    cli = str(bin_dir / "ilc-gym")
    python = str(bin_dir / "python")
    assert _run([cli, "--version"], work, env).strip() == "ilc-gym 0.1.0"
    where = _run(
        [
            python,
            "-c",
            "import gymnasium as gym, ilc_gym\n"
            "ids = [i for i in gym.registry if i.startswith('ILC')]\n"
            "for i in ids: gym.make(i).close()\n"
            "print(ilc_gym.__file__); print(len(ids))",
        ],
        work,
        env,
    ).split()
    assert Path(where[0]).is_relative_to(bin_dir.parent) and where[1] == "6"
    out = _run([cli, "compare", "--trials", "3", "--seeds", "1", "--no-progress"], work, env)
    assert "ILCScara-v0: 3 trials x 1 seeds" in out and "model-free" in out
    out = _run(
        [cli, "evaluate", "--model", "linear-ppo", "--variations", "2", "--no-progress"], work, env
    )
    assert "learned" in out and "phase-lead" in out
    out = _run(
        [
            cli,
            "compare",
            "--env",
            "ILCLinear-v0",
            "--agents",
            "phase-lead,rl:linear-ppo",
            "--trials",
            "5",
            "--seeds",
            "1",
            "--no-progress",
        ],
        work,
        env,
    )
    assert "rl:linear-ppo" in out
    out = _run(
        [
            cli,
            "sweep",
            "paper000-fb-levels",
            "--set",
            "trials=4",
            "--set",
            "seeds=1",
            "--workers",
            "1",
            "--no-progress",
        ],
        work,
        env,
    )
    assert "63 of 63 cells" in out
    assert (work / "results" / "sweep-paper000-fb-levels" / "results.csv").is_file()
    _run([cli, "reproduce", "all", "--quick"], work, env)
    help_text = _run([cli, "sweep", "--help"], work, env)
    assert "https://" in help_text and "docs/sweep.md" not in help_text
    assert sorted(p.name for p in work.iterdir()) == ["results"]  # nothing outside results/
