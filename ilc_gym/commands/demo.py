"""``ilc-gym demo``: a short phase-lead ILC campaign on ILCLinear-v0, RMS printed per trial."""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from ilc_gym.agents import PhaseLeadILC
from ilc_gym.trial import run_campaign


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("demo", help="a short campaign on ILCLinear-v0")
    parser.add_argument("--trials", type=int, default=30, help="number of trials (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.set_defaults(func=run, command_parser=parser)


def run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.trials < 1:
        parser.error(f"--trials must be a positive integer, got {args.trials}")
    env = gym.make("ILCLinear-v0", plant="tt3000", reference="cosine")
    agent = PhaseLeadILC(gain=1.0, lead=5, cutoff_hz=12.0)
    history = run_campaign(env, agent, args.trials, seed=args.seed, interruptible=True)
    print("PhaseLeadILC(gain=1, lead=5, cutoff 12 Hz) on ILCLinear-v0 (paper 000 eq. 12, cosine)")
    for j, rms in enumerate(history.rms):
        print(f"trial {j:3d}  RMS {np.rad2deg(rms):.6f} deg")
    return 0
