"""The 6-DOF arm of ``ILCArm6-v0``: its URDF, its joint servo loops, and one trial's motion.

The robot (``assets/arm6.urdf``) has the kinematics of paper 002's CRS A465 (Sec. 5): waist,
shoulder, elbow, wrist yaw, wrist pitch, wrist roll (base to shoulder 0.33 m, upper arm
0.305 m, forearm 0.33 m, wrist to flange 0.076 m; about 29.6 kg of drawn solids). Home, all
joints 0, is the "ready" configuration: upper arm vertical, forearm horizontal, flange facing
down. Each link carries its drive's reflected rotor inertia about its joint axis (see the
URDF), so the joints are stiff against gravity and nearly decoupled, as geared servos are.

Servo loop of joint i (torque mode, computed at every physics step n of h = 1/physics_hz s)::

    τ_i(n) = sat_i( Kp_i·(κ_i·r_i(n − d_i) − q_i(n)) − Kd_i·q̇_i(n) + g_i(0) + f_i(n − d_i) )

with r the target held between samples (zero-order hold, home before the trial), the
derivative on the measurement, g(0) the gravity torques at home (computed from the URDF
masses; a payload is *not* compensated), f an optional feedforward torque, |τ_i| ≤ the effort
limit. Two properties of the real servos that eq. 21 shows are modelled explicitly:

- **servo delay** d_i physics steps on the command path (reference and feedforward): eq. 21's
  right-half-plane zeros (−a s + b with a > 0 on J1, J2, J4, J5, J6) have the phase of a delay
  T = a/b at the frequencies that matter (0.16, 0.16, 1.34, 1.06, 0.44 ms); J3's zero is in the
  left half-plane (a lead, not modelled: d = 0). d_i = round(T_i·physics_hz).
- **command scale** κ_i: eq. 21's DC gains 0.88–0.95 are below the 1 a PD loop around a rigid
  joint gives; a drive gets such a static loss from a command scale that differs from the true
  transmission ratio, or from friction and compliance against a loop without integral action.
  Here it is a scale on the command path (the mechanism that leaves eq. 21's poles in place).

Linearized at home, with J_i the mass-matrix diagonal and k_i = ∂g_i/∂q_i the gravity
stiffness (the upper arm is an inverted pendulum on the shoulder: k < 0; the hanging wrist a
pendulum on wrist yaw and pitch: k > 0), joint i's loop is

    G_i(s) = κ_i·Kp_i·e^{−s·d_i·h} / (J_i s² + (Kd_i + b_i) s + Kp_i + k_i),

and the default gains are designed from eq. 21's denominators s² + 2ζωn s + ωn² and DC gains
G_i(0): Kp = J·ωn² − k, Kd = 2ζωn·J − b, κ = G(0)·J·ωn²/Kp. At physics_hz = 1000:

===========  =======  =========  ======  =====  ====  =====  =====  =====  =====  =====
joint        J        k          Kp      Kd     b     ωn     ζ      κ      G(0)   d
===========  =======  =========  ======  =====  ====  =====  =====  =====  =====  =====
waist        3.891    0          6852    152.4  1.0   41.96  0.470  0.922  0.922  0
shoulder     6.159    −25.40     8488    215.5  1.0   37.07  0.474  0.952  0.955  0
elbow        0.470    0.333      648.0   16.29  0.5   37.15  0.481  0.932  0.931  0
wrist_yaw    0.0377   0.333      32.83   3.389  0.05  29.68  1.539  0.915  0.905  1
wrist_pitch  0.0269   0.333      15.91   1.601  0.05  24.57  1.248  0.955  0.935  1
wrist_roll   0.0102   0          5.536   0.544  0.02  23.35  1.190  0.883  0.883  0
===========  =======  =========  ======  =====  ====  =====  =====  =====  =====  =====

Units: J kg·m², k and Kp N·m/rad, Kd and b N·m·s/rad, ωn rad/s, d physics steps at 1 kHz.
The numbers are recomputed at construction from the URDF and
:data:`ilc_gym.papers.paper_002.EQ_21`; :meth:`Arm6Robot.design` returns them. The explicit PD
is stable at the physics step when (Kd + b)·h/J = 2ζωn·h < 2: at most 0.09 at 1 kHz.

Sampling as for the SCARA (:mod:`ilc_gym.envs.scara.robot`): output sample k is the joint
position at t = k·dt, read before target sample k starts acting, so the sampled loop is
strictly proper and matches the zero-order-hold discretization of G_i(s).

**Drives.** The loop above is the ``drive_model="ideal"`` one (the torque acts in the step it
is computed in; d_i whole steps). The default ``"digital"`` drive adds a computation delay and
a current loop to the torque path, takes eq. 21's right-half-plane zeros as exact fractional
delays and J3's left-half-plane zero as a velocity feedforward; ``flexible_joints=True`` makes
J1–J5 two-inertia harmonic drives (motor side measured and fed back). Both are described in
:mod:`ilc_gym.envs.arm6.drives`; their servo loop is :mod:`ilc_gym.envs.arm6.drive_loop`'s.
"""

from __future__ import annotations

import struct
import time
from typing import Any

import numpy as np
import pybullet

from ilc_gym.envs.arm6 import drives
from ilc_gym.envs.arm6.drive_loop import rows_at_stop, sampled_positions, track_single
from ilc_gym.envs.bullet_sim import BulletSim
from ilc_gym.envs.manipulator_robot import ManipulatorRobot, TrialResult
from ilc_gym.papers.paper_002 import EQ_21

__all__ = ["Arm6Robot", "eq21_design_targets"]

URDF_FILE = "arm6.urdf"
JOINT_NAMES = ("waist", "shoulder", "elbow", "wrist_yaw", "wrist_pitch", "wrist_roll")
TOOL_LINK = 5
"""Link index of the tool flange (child of wrist roll); a payload is a point mass at its centre."""
GRAVITY_STIFFNESS_STEP = 1e-5
"""Finite-difference step (rad) of the gravity stiffness ∂g_i/∂q_i at home."""


def eq21_design_targets() -> dict[str, np.ndarray]:
    """Paper 002 eq. 21 read as servo-loop targets, arrays of shape (6,) for J1..J6:
    ``omega_n`` (rad/s), ``zeta``, ``dc_gain``, ``delay`` (s; a/b of a right-half-plane
    numerator −a s + b, 0 for J3's left-half-plane zero) and ``lead`` (s; a/b of a
    left-half-plane numerator a s + b, J3's, 0 elsewhere)."""
    omega, zeta, dc, delay, lead = [], [], [], [], []
    for j in range(1, 7):
        (a, b), (_, c1, c0) = EQ_21[j]
        omega.append(np.sqrt(c0))
        zeta.append(c1 / (2.0 * np.sqrt(c0)))
        dc.append(b / c0)
        delay.append(max(0.0, -a / b))
        lead.append(max(0.0, a / b))
    return {
        "omega_n": np.array(omega),
        "zeta": np.array(zeta),
        "dc_gain": np.array(dc),
        "delay": np.array(delay),
        "lead": np.array(lead),
    }


class Arm6Robot(ManipulatorRobot):
    """The 6-DOF arm in one :class:`BulletSim`, with its joint servo loops (module docstring).

    Args:
        sim: the simulation that owns the physics server.
        kp, kd: PD gains per joint (6 values each, N·m/rad and N·m·s/rad), or ``None`` for
            the eq. 21 design of the module table.
        command_scale: κ per joint (6 values), or ``None``: eq. 21's DC gain for the gains in
            effect, κ = G(0)·(Kp + k)/Kp.
        servo_delay: command-path delay per joint, s (6 values; the ideal drive rounds them to
            whole physics steps), or ``None``: eq. 21's, a/b of each right-half-plane zero.
        limit_margin: a joint counts as at its limit within this distance of a URDF limit, rad.
        drive_model: ``"digital"`` (default) or ``"ideal"`` (:mod:`~ilc_gym.envs.arm6.drives`).
        computation_delay, current_loop_hz: the digital drive's δ (fraction of a physics
            step) and current-loop bandwidth (Hz); ignored by the ideal drive.
        flexible_joints: J1–J5 as two-inertia harmonic drives (default ``False``).

    Attributes besides :class:`ManipulatorRobot`'s: ``gravity_torque`` (6,) g(0), N·m;
    ``gravity_stiffness`` (6,) ∂g_i/∂q_i at home, N·m/rad; ``command_scale`` (6,);
    ``delay`` (6,) the command-path delays, s, and ``delay_steps`` (6,) their whole physics
    steps (the ideal drive's); ``velocity_feedforward`` (6,) N·m·s/rad; ``torque_filter`` the
    drive's :func:`~ilc_gym.envs.arm6.drives.torque_filter`; ``torsion_stiffness``,
    ``torsion_damping``, ``motor_inertia`` (6,), zero for rigid joints; ``motor_state``
    (2, 6) the drives' output-side angle and velocity (flexible joints; set by ``reset``).
    With flexible joints ``home_inertia`` is the drive's motor plus the link side (the mass
    matrix diagonal without the rotors), the inertia the PD gains are designed for.
    """

    URDF_FILE = URDF_FILE
    JOINT_NAMES = JOINT_NAMES
    TOOL_LINK = TOOL_LINK

    def __init__(
        self,
        sim: BulletSim,
        *,
        kp: np.ndarray | None = None,
        kd: np.ndarray | None = None,
        command_scale: np.ndarray | None = None,
        servo_delay: np.ndarray | None = None,
        limit_margin: float = 1e-3,
        drive_model: str = drives.DEFAULT_DRIVE_MODEL,
        computation_delay: float = drives.COMPUTATION_DELAY,
        current_loop_hz: float = drives.CURRENT_LOOP_HZ,
        flexible_joints: bool = False,
    ) -> None:
        self.drive_model, delta, bandwidth = drives.check_drive_options(
            drive_model, computation_delay, current_loop_hz
        )
        if not isinstance(flexible_joints, (bool, np.bool_)):
            raise ValueError(f"flexible_joints must be True or False, got {flexible_joints!r}")
        self.flexible_joints = bool(flexible_joints)
        super().__init__(sim, kp=kp, kd=kd, limit_margin=limit_margin)
        targets = eq21_design_targets()
        natural = self.kp + self.gravity_stiffness
        if np.any(natural <= 0):
            j = int(np.argmin(natural))
            raise ValueError(
                f"kp[{j}] = {self.kp[j]} ({JOINT_NAMES[j]}) does not hold the joint against "
                f"gravity: kp + ∂g/∂q = {natural[j]:.3g} N·m/rad must be positive"
            )
        default_scale = targets["dc_gain"] * natural / self.kp
        self.command_scale = self._gains(
            command_scale, default_scale, "command_scale", positive=True
        )
        self.delay = self._gains(servo_delay, targets["delay"], "servo_delay", positive=False)
        self.delay_steps = np.rint(self.delay * sim.physics_hz).astype(int)
        if self.drive_model == "ideal":
            self.torque_filter = drives.IDEAL_FILTER
            self.velocity_feedforward = np.zeros(len(JOINT_NAMES))
        else:
            self.torque_filter = drives.torque_filter(sim.physics_hz, delta, bandwidth)
            self.velocity_feedforward = self.command_scale * self.kp * targets["lead"]
        drives.check_motor_budget(self, sim.physics_hz)

    def default_gains(self) -> tuple[np.ndarray, np.ndarray]:
        """Kp = J·ωn² − k and Kd = 2ζωn·J − b from eq. 21 and the home inertia (module table)."""
        t = eq21_design_targets()
        inertia = self.home_inertia
        kp = inertia * t["omega_n"] ** 2 - self.gravity_stiffness
        kd = 2.0 * t["zeta"] * t["omega_n"] * inertia - self.damping
        return kp, kd

    def _on_load(self) -> None:
        self._load_gravity()
        drives.load_flexible(self)

    def gravity_at(self, q: np.ndarray) -> np.ndarray:
        """The gravity torques g(q) (6,) that hold the links at ``q``, N·m."""
        zeros = [0.0] * len(JOINT_NAMES)
        return np.array(self.sim.client.calculateInverseDynamics(self.body, list(q), zeros, zeros))

    def _load_gravity(self) -> None:
        client, zeros = self.sim.client, [0.0] * len(JOINT_NAMES)
        home = self.home.tolist()
        gravity = client.calculateInverseDynamics(self.body, home, zeros, zeros)
        self.gravity_torque = np.array(gravity)
        stiffness = []
        for j in self.indices:
            q = list(home)
            q[j] += GRAVITY_STIFFNESS_STEP
            g = client.calculateInverseDynamics(self.body, q, zeros, zeros)
            stiffness.append((g[j] - self.gravity_torque[j]) / GRAVITY_STIFFNESS_STEP)
        self.gravity_stiffness = np.array(stiffness)

    def design(self) -> dict[str, Any]:
        """The loop numbers of the module table, arrays (6,): ``inertia`` J, ``gravity_stiffness``
        k, ``kp``, ``kd``, ``damping`` b, ``omega_n`` = √((Kp + k)/J), ``zeta`` = (Kd + b)/(2ωn J),
        ``command_scale`` κ, ``dc_gain`` κ·Kp/(Kp + k), ``delay_steps``."""
        natural = self.kp + self.gravity_stiffness
        omega = np.sqrt(natural / self.home_inertia)
        return {
            "inertia": self.home_inertia.copy(),
            "gravity_stiffness": self.gravity_stiffness.copy(),
            "kp": self.kp.copy(),
            "kd": self.kd.copy(),
            "damping": self.damping.copy(),
            "omega_n": omega,
            "zeta": (self.kd + self.damping) / (2.0 * omega * self.home_inertia),
            "command_scale": self.command_scale.copy(),
            "dc_gain": self.command_scale * self.kp / natural,
            "delay_steps": self.delay_steps.copy(),
            "delay": self.delay.copy(),
            "velocity_feedforward": self.velocity_feedforward.copy(),
            "drive_model": self.drive_model,
            "torque_filter": self.torque_filter,
            "torsion_stiffness": self.torsion_stiffness.copy(),
            "torsion_damping": self.torsion_damping.copy(),
            "motor_inertia": self.motor_inertia.copy(),
        }

    def reset(self, q0: np.ndarray) -> None:
        """Put every joint at ``q0`` at rest; with flexible joints the drives' output side at
        ``q0`` and each link at its static deflection under gravity
        (:func:`~ilc_gym.envs.arm6.drives.flexible_start`)."""
        links, self.motor_state = drives.flexible_start(self, q0, self.gravity_at)
        super().reset(links)

    # -- one trial ------------------------------------------------------------------------
    def _bias(
        self, targets: np.ndarray, feedforward: np.ndarray | None, substeps: int
    ) -> list[list[float]]:
        """:meth:`_bias_array` as lists (steps of 6 floats)."""
        return self._bias_array(targets, feedforward, substeps).tolist()

    def _bias_array(
        self, targets: np.ndarray, feedforward: np.ndarray | None, substeps: int
    ) -> np.ndarray:
        """Per physics step n < (p − 1)·substeps, the torque part that does not depend on the
        state: Kp·(home + κ·(r(n − d) − home)) + f(n − d) + g(0), (steps, 6) (the digital
        drive's: :func:`~ilc_gym.envs.arm6.drives.digital_bias`)."""
        held = np.repeat(targets[:-1], substeps, axis=0)
        steps = held.shape[0]
        ff = (
            np.zeros_like(held)
            if feedforward is None
            else np.repeat(feedforward[:-1], substeps, axis=0)
        )
        if self.drive_model != "ideal":
            return drives.digital_bias(self, held, ff)
        for j, d in enumerate(self.delay_steps.tolist()):
            if d > 0:
                d = min(d, steps)
                held[:, j] = np.concatenate([np.full(d, self.home[j]), held[: steps - d, j]])
                ff[:, j] = np.concatenate([np.zeros(d), ff[: steps - d, j]])
        scaled = self.home + self.command_scale * (held - self.home)
        return self.kp * scaled + ff + self.gravity_torque

    def track(self, targets, feedforward, substeps, pace=None) -> TrialResult:
        """One trial (see :meth:`ManipulatorRobot.track`); the servo loop of the module
        docstring, written out for the 6 joints with plain floats (the ideal rigid arm; the
        other drives run :func:`~ilc_gym.envs.arm6.drive_loop.track_single`). Longer than the
        project's 80 lines on purpose: the per-step arithmetic is inline, because a function
        call per joint and physics step would cost as much as the physics step itself. Every
        physics step's positions are kept and the samples taken at the end."""
        if self.drive_model != "ideal" or self.flexible_joints:
            return track_single(self, targets, feedforward, substeps, pace)
        p = targets.shape[0]
        bias = self._bias_array(targets, feedforward, substeps)
        get_states = pybullet.getJointStates
        set_control = pybullet.setJointMotorControlArray
        step = pybullet.stepSimulation
        torque_mode = pybullet.TORQUE_CONTROL
        cid, body, indices = self.sim.client_id, self.body, self.indices
        # all arguments by position (keywords cost pybullet's parser ~0.4 µs a call); torque
        # mode reads only the forces, the target positions, velocities and gains are ignored
        unused = (0.0,) * len(indices)
        kp0, kp1, kp2, kp3, kp4, kp5 = self.kp.tolist()
        kd0, kd1, kd2, kd3, kd4, kd5 = self.kd.tolist()
        e0, e1, e2, e3, e4, e5 = self.effort.tolist()
        lo0, lo1, lo2, lo3, lo4, lo5 = (self.lower + self.limit_margin).tolist()
        hi0, hi1, hi2, hi3, hi4, hi5 = (self.upper - self.limit_margin).tolist()
        start = time.perf_counter()
        (
            (q0, v0, _, _),
            (q1, v1, _, _),
            (q2, v2, _, _),
            (q3, v3, _, _),
            (q4, v4, _, _),
            (q5, v5, _, _),
        ) = get_states(body, indices, cid)
        flat = [q0, q1, q2, q3, q4, q5]  # every physics step's positions
        if not (
            lo0 < q0 < hi0
            and lo1 < q1 < hi1
            and lo2 < q2 < hi2
            and lo3 < q3 < hi3
            and lo4 < q4 < hi4
            and lo5 < q5 < hi5
        ):
            return self._stopped(rows_at_stop(flat, 0, substeps), p, 0)
        extend = flat.extend
        # the bias rows as float tuples straight from the buffer (half the cost of tolist)
        steps = struct.iter_unpack("6d", np.ascontiguousarray(bias, dtype=float))
        for n, (b0, b1, b2, b3, b4, b5) in enumerate(steps, 1):
            t0 = b0 - kp0 * q0 - kd0 * v0
            t1 = b1 - kp1 * q1 - kd1 * v1
            t2 = b2 - kp2 * q2 - kd2 * v2
            t3 = b3 - kp3 * q3 - kd3 * v3
            t4 = b4 - kp4 * q4 - kd4 * v4
            t5 = b5 - kp5 * q5 - kd5 * v5
            forces = (
                e0 if t0 > e0 else (-e0 if t0 < -e0 else t0),
                e1 if t1 > e1 else (-e1 if t1 < -e1 else t1),
                e2 if t2 > e2 else (-e2 if t2 < -e2 else t2),
                e3 if t3 > e3 else (-e3 if t3 < -e3 else t3),
                e4 if t4 > e4 else (-e4 if t4 < -e4 else t4),
                e5 if t5 > e5 else (-e5 if t5 < -e5 else t5),
            )
            set_control(body, indices, torque_mode, unused, unused, forces, unused, unused, cid)
            step(cid)
            (
                (q0, v0, _, _),
                (q1, v1, _, _),
                (q2, v2, _, _),
                (q3, v3, _, _),
                (q4, v4, _, _),
                (q5, v5, _, _),
            ) = get_states(body, indices, cid)
            extend((q0, q1, q2, q3, q4, q5))
            if not (
                lo0 < q0 < hi0
                and lo1 < q1 < hi1
                and lo2 < q2 < hi2
                and lo3 < q3 < hi3
                and lo4 < q4 < hi4
                and lo5 < q5 < hi5
            ):
                rows = rows_at_stop(flat, n, substeps)
                return self._stopped(rows, p, n, mid_interval=n % substeps != 0)
            if pace is not None and n % substeps == 0:
                delay = start + n // substeps * pace - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
        return sampled_positions(flat, substeps), None
