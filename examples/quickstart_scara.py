"""Quick start: paper 000's phase-lead ILC learning the 10° turn on the simulated SCARA."""

import gymnasium as gym
import numpy as np

import ilc_gym
from ilc_gym.agents import PhaseLeadILC

env = gym.make("ILCScara-v0")  # shoulder joint, 1 s "cosine" turn, dt = 0.01 s, PD at 1 kHz
agent = PhaseLeadILC(gain=1.0, lead=5, cutoff_hz=15.0)  # paper 000, Experiment 1
history = ilc_gym.run_campaign(env, agent, trials=50, seed=0)
for trial in (0, 5, 10, 20, 49):
    print(f"trial {trial:2d}: RMS error {np.rad2deg(history.rms[trial]):.5f} deg")
env.close()
