"""The drives of ``ILCArm6-v0``'s joints: what lies between a servo's torque command and its link.

Two drive models (``drive_model``), and optionally flexible joints (``flexible_joints``).

**"ideal"** (the arm's first model): the saturated PD torque acts on the link in the physics
step it is computed in, and eq. 21's right-half-plane zeros are command-path delays rounded
to whole physics steps (0, 0, 0, 1, 1, 0 at 1 kHz). Its loops match eq. 21 at DC and in the
band, but above it they lag *less* than eq. 21's zero-order-hold discretization: 5–8° at
20 Hz, 12–17° at 50 Hz, 17–34° at 100 Hz (J3: 0–6°). Two causes, both measured: the
simulator integrates each physics step semi-implicitly (v ← v + h·τ/J, then q ← q + h·v),
which advances a double integrator's response by h/2 against the zero-order hold (18° at
100 Hz for h = 1 ms), and the rounded delays miss 0.16–0.44 ms of J1, J2 and J6's zeros.

**"digital"** (default): a sampled servo with the three properties of a digital drive that
eq. 21's loops carry and the ideal model does not:

- *computation delay* δ·h: the torque computed from the state sampled at t_n acts from
  t_n + δ·h (``computation_delay`` δ, a fraction of a physics step; default 0.25);
- *current loop*: the torque follows its command through a first-order lag of bandwidth
  f_c (``current_loop_hz``, default 1000 Hz). With the computation delay it is integrated
  exactly over each physics step (:func:`torque_filter`): the step's mean torque is
  α·x_n + β·c_{n−1} + γ·c_n (x the lag's state, c the commands), and the drive starts each
  trial in the steady state of the rest before it (the command that holds the start state
  with the reference at home);
- *eq. 21's zeros on the command path*: a right-half-plane zero (−a s + b, a > 0) is the
  delay T = a/b it approximates, exactly (a fractional delay of the held command,
  :func:`command_path`: the mean over each physics step of the command delayed by T), and
  J3's left-half-plane zero (a lead of T = a/b = 0.50 ms) a velocity feedforward
  κ·Kp·T·ṙ (ṙ the command's backward difference over a physics step).

δ and f_c together delay the torque by about δ·h + 1/(2π f_c) ≈ 0.41 ms at 1 kHz, which takes
back the semi-implicit step's h/2 lead; they are sized (δ = 0.25 at f_c = 1 kHz) so that
every joint's identified loop matches eq. 21's zero-order-hold phase within 10° at 20, 50
and 100 Hz, DC within 5 % and the −90° band within 15 % (``docs/arm6_drives.md``,
``examples/arm6_drive_models.py``). They are typical of, not measured on, the CRS465's
drives: the paper gives no drive data.

**Flexible joints** (``flexible_joints=True``): joints J1–J5 become two-inertia drives. The
drive's reflected rotor inertia J_m (lumped into the link in the URDF: 1.0, 5.0, 0.2, 0.02,
0.02 kg·m²) is taken out of the link and becomes a motor inertia integrated here, coupled to
its link through the harmonic drive's torsional stiffness k and damping d::

    J_m·ω̇_m = τ_m − k·(θ_m − q) − d·(ω_m − q̇),      τ_link = k·(θ_m − q) + d·(ω_m − q̇),

θ_m the drive's output-side angle (the motor angle over the gear ratio). The servo's PD acts
on θ_m, and the measured joint position is θ_m, as with the CRS465's motor-mounted encoders.
k is the slope of the harmonic drive's piecewise-linear torsion curve (K1 below T1, K2 up to
T2, K3 above) at the joint's gravity torque at home; each joint's drive is the Harmonic Drive
CHA servo actuator whose output-side reflected inertia matches the URDF's rotor inertia
(:data:`HARMONIC_DRIVES`, data from Harmonic Drive AG, "Engineering Data AC Servo Actuators
CHA", 1018854 12/2015 V01: moment of inertia tables and Table 50.4, torsional stiffness).
The damping is d = 2ζ·√(k·J_m·J_l/(J_m + J_l)) with ζ = 0.05 (the catalogue's hysteresis
loss, < 1 arcmin for ratios ≥ 50 and < 3 arcmin for 30, bounds the equivalent damping ratio
η/2 = H/(π·φ(T2)) at 0.06–0.09 for these sizes; ζ = 0.05 lies inside that bound). J6 stays
rigid: with the flange alone its drive's resonance (k = 1900 N·m/rad on 1.5e-4 kg·m²,
≈ 560 Hz) lies above the 500 Hz Nyquist frequency and beyond what an explicit 1 kHz
physics step integrates (ω·h < 2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "COMPUTATION_DELAY",
    "CURRENT_LOOP_HZ",
    "DEFAULT_DRIVE_MODEL",
    "DRIVE_MODELS",
    "FLEXIBLE_JOINTS",
    "HARMONIC_DRIVES",
    "ROTOR_INERTIA",
    "TORSION_DAMPING_RATIO",
    "HarmonicDrive",
    "check_drive_options",
    "check_motor_budget",
    "command_path",
    "digital_bias",
    "flexible_start",
    "load_flexible",
    "torque_filter",
]

DRIVE_MODELS = ("ideal", "digital")
DEFAULT_DRIVE_MODEL = "digital"
COMPUTATION_DELAY = 0.25
"""δ of the digital drive: its torque acts δ·h after the state it is computed from."""
CURRENT_LOOP_HZ = 1000.0
"""f_c of the digital drive's current loop (first-order lag), Hz."""
IDEAL_FILTER = (0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
"""The ideal drive as a :func:`torque_filter`: the step's torque is the command."""

ROTOR_INERTIA = (1.0, 5.0, 0.2, 0.02, 0.02, 0.01)
"""The reflected rotor inertia N²·J_m lumped into each link of ``assets/arm6.urdf`` about its
joint axis (half of it about each other axis), kg·m²."""
FLEXIBLE_JOINTS = (0, 1, 2, 3, 4)
"""The joints ``flexible_joints=True`` makes two-inertia drives (J6 stays rigid: module
docstring)."""
TORSION_DAMPING_RATIO = 0.05
"""ζ of each drive's torsion mode (module docstring)."""
MAX_TORSION_STEP = 1.0
"""ω·h of a torsion mode above which a flexible joint is refused (explicit steps: < 2)."""


@dataclass(frozen=True)
class HarmonicDrive:
    """One Harmonic Drive CHA servo actuator: the catalogue's name, gear ratio, output-side
    reflected inertia (kg·m²), limit torques T1, T2 (N·m) and torsional stiffnesses K1, K2,
    K3 (N·m/rad) of the three regions of its torsion curve."""

    name: str
    ratio: int
    inertia: float
    t1: float
    t2: float
    k1: float
    k2: float
    k3: float

    def stiffness(self, torque: float) -> float:
        """The torsion curve's slope at output torque ``torque`` (N·m), N·m/rad."""
        load = abs(torque)
        return self.k1 if load <= self.t1 else (self.k2 if load <= self.t2 else self.k3)


HARMONIC_DRIVES = (
    HarmonicDrive("CHA-25A", 50, 0.97, 14.0, 48.0, 25e3, 34e3, 44e3),
    HarmonicDrive("CHA-25A", 120, 4.6, 14.0, 48.0, 31e3, 50e3, 57e3),
    HarmonicDrive("CHA-17A", 50, 0.218, 3.9, 12.0, 8.1e3, 11e3, 13e3),
    HarmonicDrive("CHA-14A", 30, 0.020, 2.0, 6.9, 1.9e3, 2.4e3, 3.4e3),
    HarmonicDrive("CHA-14A", 30, 0.020, 2.0, 6.9, 1.9e3, 2.4e3, 3.4e3),
    HarmonicDrive("CHA-14A", 30, 0.020, 2.0, 6.9, 1.9e3, 2.4e3, 3.4e3),
)
"""Per joint J1..J6, the CHA actuator whose output-side inertia (catalogue, motor feedback
M512P / C1024 for size 25, M128S / D2048 for 17 and 14) is nearest the URDF's rotor inertia:
0.97 ↔ 1.0, 4.6 ↔ 5.0, 0.218 ↔ 0.2, 0.020 ↔ 0.02 kg·m² (J6's 0.01 is below the smallest,
CHA-14A at ratio 30). Stiffnesses of Table 50.4 (ratio 50, ">50" for 120, 30)."""


def check_drive_options(
    drive_model: str, computation_delay: float, current_loop_hz: float
) -> tuple[str, float, float]:
    """Validate the drive options (``ValueError`` naming the bad one); returns them."""
    if drive_model not in DRIVE_MODELS:
        raise ValueError(f"drive_model must be one of {DRIVE_MODELS}, got {drive_model!r}")
    if (
        isinstance(computation_delay, bool)
        or not np.isscalar(computation_delay)
        or not 0.0 <= computation_delay < 1.0
    ):
        raise ValueError(
            "computation_delay must be a fraction of a physics step in [0, 1), got "
            f"{computation_delay!r}"
        )
    if (
        isinstance(current_loop_hz, bool)
        or not np.isscalar(current_loop_hz)
        or not (np.isfinite(current_loop_hz) and current_loop_hz > 0)
    ):
        raise ValueError(
            f"current_loop_hz must be a positive finite number, got {current_loop_hz!r}"
        )
    return drive_model, float(computation_delay), float(current_loop_hz)


def torque_filter(
    physics_hz: float, computation_delay: float, current_loop_hz: float
) -> tuple[float, float, float, float, float, float]:
    """(α, β, γ, a, b, c) of the digital drive over one physics step of h = 1/physics_hz s.

    The command switches from c_{n−1} to c_n at δ·h (δ = ``computation_delay``) and drives a
    first-order lag x of time constant τ = 1/(2π·``current_loop_hz``); exactly, with
    e₁ = e^{−δh/τ}, e₂ = e^{−(1−δ)h/τ}, the step's mean torque and the lag's next state are

        τ̄_n = α·x_n + β·c_{n−1} + γ·c_n,   α = τ(1 − e₁e₂)/h,  β = (δh − τ(1 − e₁)e₂)/h,
                                           γ = ((1 − δ)h − τ(1 − e₂))/h,
        x_{n+1} = a·x_n + b·c_{n−1} + c·c_n,  a = e₁e₂,  b = e₂(1 − e₁),  c = 1 − e₂

    (α + β + γ = a + b + c = 1: unit DC gain).
    """
    h = 1.0 / physics_hz
    tau = 1.0 / (2.0 * math.pi * current_loop_hz)
    delay = computation_delay * h
    e1, e2 = math.exp(-delay / tau), math.exp(-(h - delay) / tau)
    return (
        tau * (1.0 - e1 * e2) / h,
        (delay - tau * (1.0 - e1) * e2) / h,
        ((h - delay) - tau * (1.0 - e2)) / h,
        e1 * e2,
        e2 * (1.0 - e1),
        1.0 - e2,
    )


def command_path(held: np.ndarray, before: np.ndarray, delay: np.ndarray, h: float) -> np.ndarray:
    """The held command ``held`` (steps, J) delayed by ``delay`` (J,) s, as its mean over each
    physics step of ``h`` s: with T = (m + f)·h (m whole steps, 0 ≤ f < 1),
    r_T(n) = (1 − f)·r(n − m) + f·r(n − m − 1), where r before the trial is ``before`` (J,)."""
    steps, joints = held.shape
    out = np.empty_like(held)
    for j in range(joints):
        ratio = float(delay[j]) / h
        m = math.floor(ratio + 1e-9)
        f = max(ratio - m, 0.0)
        padded = np.concatenate([np.full(m + 1, before[j]), held[:, j]])
        now, earlier = padded[1 : steps + 1], padded[:steps]
        out[:, j] = (1.0 - f) * now + f * earlier if f > 0.0 else now
    return out


def digital_bias(robot: Any, held: np.ndarray, ff: np.ndarray) -> np.ndarray:
    """The digital drive's state-independent torque per physics step (steps, 6):
    Kp·(home + κ·(r_T(n) − home)) + K_v·(r_T(n) − r_T(n − 1))/h + f_T(n) + g(0), with r_T and
    f_T the held command and feedforward delayed by ``robot.delay`` (:func:`command_path`),
    K_v = ``robot.velocity_feedforward`` and r_T = home before the trial."""
    h = 1.0 / robot.sim.physics_hz
    home = robot.home
    r = command_path(held, home, robot.delay, h)
    f = command_path(ff, np.zeros_like(home), robot.delay, h)
    rate = np.diff(r, axis=0, prepend=home[None, :]) / h
    scaled = home + robot.command_scale * (r - home)
    bias = robot.kp * scaled + robot.velocity_feedforward * rate + f + robot.gravity_torque
    return bias


def load_flexible(robot: Any) -> None:
    """Set ``robot``'s torsion data (zeros unless ``robot.flexible_joints``); with flexible
    joints take the rotor inertias of :data:`FLEXIBLE_JOINTS` out of their links and make
    ``robot.home_inertia`` (the mass matrix diagonal at home, rotors included) the drive's
    motor plus link side (module docstring).

    The link side of joint i loses the rotor of every flexible joint j ≥ i (the links beyond
    i move with it): a thin disc R_j·(1 + (a_i·a_j)²)/2 about axis a_i, a the joint axes (all
    link frames are parallel at home). pybullet's ``calculateMassMatrix`` keeps the inertias
    the body was loaded with, so this is computed, not read back."""
    joints = len(ROTOR_INERTIA)
    robot.torsion_stiffness = np.zeros(joints)
    robot.torsion_damping = np.zeros(joints)
    robot.motor_inertia = np.zeros(joints)
    robot.motor_state = np.zeros((2, joints))
    if not robot.flexible_joints:
        return
    client = robot.sim.client
    axes = np.array([client.getJointInfo(robot.body, link)[13] for link in robot.indices])
    link_side = np.array(robot.home_inertia, dtype=float)
    for j in FLEXIBLE_JOINTS:
        link, rotor, axis = robot.indices[j], ROTOR_INERTIA[j], int(np.argmax(np.abs(axes[j])))
        inertia = np.array(client.getDynamicsInfo(robot.body, link)[2]) - 0.5 * rotor
        inertia[axis] -= 0.5 * rotor
        client.changeDynamics(robot.body, link, localInertiaDiagonal=inertia.tolist())
        if not np.allclose(client.getDynamicsInfo(robot.body, link)[2], inertia, atol=1e-12):
            raise RuntimeError(f"joint {j}: the link inertia without its rotor was refused")
        for i in range(j + 1):
            link_side[i] -= 0.5 * rotor * (1.0 + float(axes[i] @ axes[j]) ** 2)
    for j in FLEXIBLE_JOINTS:
        rotor, load = ROTOR_INERTIA[j], float(link_side[j])
        stiffness = HARMONIC_DRIVES[j].stiffness(float(robot.gravity_torque[j]))
        robot.torsion_stiffness[j] = stiffness
        robot.motor_inertia[j] = rotor
        robot.torsion_damping[j] = (
            2.0 * TORSION_DAMPING_RATIO * math.sqrt(stiffness * rotor * load / (rotor + load))
        )
        link_side[j] = load + rotor
    robot.home_inertia = link_side


def check_motor_budget(robot: Any, physics_hz: float) -> None:
    """``ValueError`` unless every flexible joint's explicit steps are stable: the PD on the
    motor side, Kd·h/J_m < 2, and the torsion mode, ω_t·h < :data:`MAX_TORSION_STEP`."""
    h = 1.0 / physics_hz
    for j in np.flatnonzero(robot.torsion_stiffness > 0):
        motor, load = robot.motor_inertia[j], robot.home_inertia[j] - robot.motor_inertia[j]
        mode = math.sqrt(robot.torsion_stiffness[j] * (motor + load) / (motor * load))
        name = robot.JOINT_NAMES[j]
        if robot.kd[j] * h / motor >= 2.0:
            raise ValueError(
                f"kd[{j}] = {robot.kd[j]} ({name}) is unstable on the motor side of its "
                f"flexible drive at physics_hz = {physics_hz:g}: Kd·h/J_m must be below 2"
            )
        if mode * h >= MAX_TORSION_STEP:
            raise ValueError(
                f"the torsion mode of {name}'s flexible drive ({mode / (2 * math.pi):.0f} Hz) "
                f"needs physics_hz above {mode / MAX_TORSION_STEP:.0f}"
            )


def flexible_start(
    robot: Any, q0: np.ndarray, gravity_at: Callable[[np.ndarray], np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """(link positions (6,), motor state (2, 6)) of ``robot`` at rest with its measured
    positions at ``q0``: the drives' output side at ``q0`` and, for flexible joints, each link
    deflected by its gravity load, q = q0 − g(q)/k (two fixed-point steps, ``gravity_at(q)``
    the gravity torques at q)."""
    q0 = np.asarray(q0, dtype=float)
    state = np.zeros((2, q0.size))
    state[0] = q0
    stiffness = robot.torsion_stiffness
    flexible = stiffness > 0
    if not flexible.any():
        return q0, state
    links = q0.copy()
    safe = np.where(flexible, stiffness, 1.0)
    for _ in range(2):
        links = np.where(flexible, q0 - gravity_at(links) / safe, q0)
    return links, state
