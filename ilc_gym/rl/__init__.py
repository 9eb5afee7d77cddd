"""The RL baseline: a schedule env where an agent tunes an ILC law's gain and cutoff per trial,
and its stable-baselines3 training and evaluation (``ilc-gym train`` / ``ilc-gym evaluate``).

The schedule env imports gymnasium, numpy and the agents; stable-baselines3 is imported by
:mod:`ilc_gym.rl.training`, :mod:`ilc_gym.rl.evaluation` and :mod:`ilc_gym.rl.schedule_vec`
(N schedule envs on one native vector env, a batched ``VecEnv``) when they are used, and by
:class:`PolicyAgent` when it loads a policy. Importing this package registers the ``rl:``
agent names with the catalogue (:mod:`ilc_gym.rl.policy_agent`).
"""

from ilc_gym.metrics import campaign_levels, campaign_score
from ilc_gym.rl.arm_family import Arm6Family
from ilc_gym.rl.families import default_family
from ilc_gym.rl.features import band_energy_shares, error_features
from ilc_gym.rl.policy_agent import PolicyAgent, load_policy
from ilc_gym.rl.schedule_env import (
    ILCArm6ScheduleEnv,
    ILCLinearScheduleEnv,
    ILCScaraScheduleEnv,
    ScheduleEnv,
)
from ilc_gym.rl.schedule_map import SCHEDULED_LAWS, ScheduledLaw
from ilc_gym.rl.variations import (
    LinearTT3000Family,
    ScaraFamily,
    Variation,
    held_out,
    perturbed_tt3000,
)

__all__ = [
    "SCHEDULED_LAWS",
    "Arm6Family",
    "ILCArm6ScheduleEnv",
    "ILCLinearScheduleEnv",
    "ILCScaraScheduleEnv",
    "LinearTT3000Family",
    "PolicyAgent",
    "ScaraFamily",
    "ScheduleEnv",
    "ScheduledLaw",
    "Variation",
    "band_energy_shares",
    "campaign_levels",
    "campaign_score",
    "default_family",
    "error_features",
    "held_out",
    "load_policy",
    "perturbed_tt3000",
]
