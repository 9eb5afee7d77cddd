"""The field's standard ILC laws on ``ILCLinear-v0``, at either injection point.

A discrete plant P (a motor, zero-order hold at 10 ms) under discrete PD feedback C gives the
two closed-loop paths a command can take: reference → output, T = PC/(1 + PC), and plant
input → output, S_P = P/(1 + PC). Every law is given the model of the path its command takes.
The models here are python-control objects; scipy ``dlti`` models work the same way. Run:

    .venv/bin/python examples/standard_laws.py
"""

from __future__ import annotations

import control as ct
import gymnasium as gym
import numpy as np
from scipy import signal

import ilc_gym
from ilc_gym import dsp, plants
from ilc_gym.agents import GradientILC, NormOptimalILC, QLFilterILC

DT = 0.01
P = ct.c2d(ct.tf([20.0], [0.05, 1.0, 0.0]), DT)  # motor: 20/(s(0.05 s + 1)), rad per unit input
C = ct.tf([2.0 + 0.1 / DT, -0.1 / DT], [1.0, 0.0], DT)  # PD: Kp = 2, Kd = 0.1 (backward difference)
T = ct.feedback(P * C, 1)  # reference -> output
S_P = ct.feedback(P, C)  # plant input -> output


def laws(model, injection: str) -> dict[str, object]:
    """One agent per law for the path ``model`` (T for "reference", S_P for "input")."""
    peak = np.max(np.abs(plants.frequency_response(model, np.linspace(0.0, 0.5 / DT, 501))))
    q = signal.dlti(*signal.butter(2, 0.6), dt=DT)  # Q: 30 Hz low-pass, applied forward+backward
    return {
        "Q/L, half inverse": QLFilterILC(q, dsp.inverse(model, gain=0.5), injection=injection),
        "norm-optimal": NormOptimalILC(
            model, rho=0.0, lam=1e-3, method="riccati", injection=injection
        ),
        "gradient": GradientILC(model, step=1.0 / peak**2, injection=injection),
    }


def main() -> None:
    trials = 30
    print(f"{'injection':<10} {'law':<18} {'RMS trial 0':>12} {'trial 10':>10} {'trial 29':>10}")
    for injection, model in (("reference", T), ("input", S_P)):
        for name, agent in laws(model, injection).items():
            env = gym.make(
                "ILCLinear-v0",
                plant=T,
                reference="multi-frequency",
                injection=injection,
                input_plant=S_P if injection == "input" else None,
            )
            rms = ilc_gym.run_campaign(env, agent, trials).rms
            print(f"{injection:<10} {name:<18} {rms[0]:>12.2e} {rms[10]:>10.2e} {rms[-1]:>10.2e}")


if __name__ == "__main__":
    main()
