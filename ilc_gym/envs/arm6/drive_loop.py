"""The servo loop of ``ILCArm6-v0`` with digital drives or flexible joints, for one arm and for a
batched world of arms (:mod:`ilc_gym.envs.arm6.drives` describes the models).

Both loops keep their per-joint state in a :class:`DriveLoop` over flat lists, replica 0's joints
first, and compute every physics step with :meth:`DriveLoop.forces`: the same floating-point
operations, in the same order, for a joint of a single arm and for the same joint of replica k of
a batched world, which is what keeps sub-env k of the native vector env bit-identical to the
single env under every drive model. One rigid arm (no pacing) runs those operations written
out for its 6 joints with plain floats (:func:`_track_rigid`, the default digital arm's loop:
the comprehensions cost more than the physics step's pybullet calls). The ideal rigid arm keeps
its own hand-unrolled loops (:meth:`ilc_gym.envs.arm6.robot.Arm6Robot.track`,
:meth:`ilc_gym.envs.arm6.batched.BatchedArm6World.track`).

Per physics step n (state n − 1 read, ``b`` the state-independent torque of
:meth:`~ilc_gym.envs.arm6.robot.Arm6Robot._bias`), joint i with measured position and
velocity (θ, ω) — the drive's output side for a flexible joint, the link (q, q̇) otherwise::

    c = sat(b − Kp·θ − Kd·ω)                                   the servo's command
    τ = α·x + β·c_prev + γ·c;   x ← a·x + b·c_prev + c·c        the drive (torque_filter)
    flexible: s = k·(θ − q) + d·(ω − q̇);  ω ← ω + h/J_m·(τ − s);  θ ← θ + h·ω;  link torque s
    rigid:    link torque τ

(x = c_prev = the command holding the start state with the reference at home, Kp·home + g(0)
− Kp·θ − Kd·ω, at the first step: the drive starts in the steady state of the rest before the
trial, whatever the trial's first command). A joint is at its limit
when its *measured* position leaves the safe range (the encoder, as a controller's soft
limits check it); the outputs are the measured positions.
"""

from __future__ import annotations

import struct
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pybullet

from ilc_gym.envs.batched_world import ReplicaStops
from ilc_gym.envs.manipulator_robot import SafetyStop

__all__ = ["DriveLoop", "rows_at_stop", "sampled_positions", "track_batched", "track_single"]


class DriveLoop:
    """The drive and motor state of ``robots`` (:class:`~ilc_gym.envs.arm6.robot.Arm6Robot`
    or its batched replicas, in world order) over flat per-joint lists, and one physics step
    of their servo loops (module docstring)."""

    def __init__(self, robots: Sequence[Any], physics_hz: float) -> None:
        def flat(name: str) -> list[float]:
            return [float(v) for r in robots for v in np.asarray(getattr(r, name), dtype=float)]

        self.kp, self.kd = flat("kp"), flat("kd")
        self.effort = flat("effort")
        self.neg_effort = [-e for e in self.effort]
        filters = [f for r in robots for f in [r.torque_filter] * len(r.kp)]
        self.fa, self.fb, self.fg, self.xa, self.xb, self.xc = (
            [f[i] for f in filters] for i in range(6)
        )
        self.stiffness, self.damping = flat("torsion_stiffness"), flat("torsion_damping")
        self.flex = [k > 0.0 for k in self.stiffness]
        self.flexible = any(self.flex)
        h = 1.0 / physics_hz
        self.h = h
        self.h_over_j = [
            h / j if f else 0.0 for j, f in zip(flat("motor_inertia"), self.flex, strict=True)
        ]
        state = np.concatenate([np.asarray(r.motor_state, dtype=float) for r in robots], axis=1)
        self.theta, self.omega = state[0].tolist(), state[1].tolist()
        self.rest = [
            float(kp * q + g)
            for r in robots
            for kp, q, g in zip(r.kp, r.home, r.gravity_torque, strict=True)
        ]
        self.x: list[float] | None = None
        self.c_prev: list[float] = []

    def resync(self, robots: Sequence[Any], replicas: Sequence[int], joints: int) -> None:
        """Re-read the motor state of ``replicas`` (indices into ``robots``) after a reset."""
        for c in replicas:
            state = np.asarray(robots[c].motor_state, dtype=float)
            own = slice(c * joints, (c + 1) * joints)
            self.theta[own], self.omega[own] = state[0].tolist(), state[1].tolist()

    def measured(self, states: Sequence[tuple]) -> list[float]:
        """The positions the servos measure at the state just read (θ of flexible joints)."""
        if not self.flexible:
            return [s[0] for s in states]
        return [th if f else s[0] for th, f, s in zip(self.theta, self.flex, states, strict=True)]

    def forces(self, states: Sequence[tuple], b_row: Sequence[float]) -> list[float]:
        """The link torques of one physics step from state ``states`` (``getJointStates``)
        and the step's state-independent torques ``b_row``; advances the drive and motor
        states (module docstring's equations)."""
        if not self.flexible and self.x is not None:
            return self._rigid_forces(states, b_row)
        if self.flexible:
            pos = [
                th if f else s[0] for th, f, s in zip(self.theta, self.flex, states, strict=True)
            ]
            vel = [
                om if f else s[1] for om, f, s in zip(self.omega, self.flex, states, strict=True)
            ]
        else:
            pos, vel = [s[0] for s in states], [s[1] for s in states]
        commands = [
            e if (t := b - kp * q - kd * v) > e else (ne if t < ne else t)
            for q, v, b, kp, kd, e, ne in zip(
                pos, vel, b_row, self.kp, self.kd, self.effort, self.neg_effort, strict=True
            )
        ]
        if self.x is None:  # in steady state with the command that held the start
            held = [
                e if (t := b - kp * q - kd * v) > e else (ne if t < ne else t)
                for q, v, b, kp, kd, e, ne in zip(
                    pos, vel, self.rest, self.kp, self.kd, self.effort, self.neg_effort, strict=True
                )
            ]
            self.x, self.c_prev = held, list(held)
        x, prev = self.x, self.c_prev
        torques = [
            fa * xi + fb * p + fg * c
            for fa, fb, fg, xi, p, c in zip(
                self.fa, self.fb, self.fg, x, prev, commands, strict=True
            )
        ]
        self.x = [
            xa * xi + xb * p + xc * c
            for xa, xb, xc, xi, p, c in zip(
                self.xa, self.xb, self.xc, x, prev, commands, strict=True
            )
        ]
        self.c_prev = commands
        if not self.flexible:
            return torques
        springs = [
            k * (th - s[0]) + d * (om - s[1]) if f else tau
            for k, d, th, om, s, f, tau in zip(
                self.stiffness, self.damping, pos, vel, states, self.flex, torques, strict=True
            )
        ]
        self.omega = [
            om + hj * (tau - sp) if f else 0.0
            for om, hj, tau, sp, f in zip(
                vel, self.h_over_j, torques, springs, self.flex, strict=True
            )
        ]
        h = self.h
        self.theta = [
            th + h * om if f else 0.0 for th, om, f in zip(pos, self.omega, self.flex, strict=True)
        ]
        return springs

    def _rigid_forces(self, states: Sequence[tuple], b_row: Sequence[float]) -> list[float]:
        """:meth:`forces` of rigid joints after the first step, in one pass over the joints
        (the same operations in the same order as the comprehensions of :meth:`forces`)."""
        torques: list[float] = []
        states_x: list[float] = []
        commands: list[float] = []
        add_torque, add_x, add_command = torques.append, states_x.append, commands.append
        for (q, v, _, _), b, kp, kd, e, ne, fa, fb, fg, xa, xb, xc, x, p in zip(
            states,
            b_row,
            self.kp,
            self.kd,
            self.effort,
            self.neg_effort,
            self.fa,
            self.fb,
            self.fg,
            self.xa,
            self.xb,
            self.xc,
            self.x,
            self.c_prev,
            strict=True,
        ):
            c = e if (t := b - kp * q - kd * v) > e else (ne if t < ne else t)
            add_torque(fa * x + fb * p + fg * c)
            add_x(xa * x + xb * p + xc * c)
            add_command(c)
        self.x, self.c_prev = states_x, commands
        return torques


def track_single(
    robot: Any,
    targets: np.ndarray,
    feedforward: np.ndarray | None,
    substeps: int,
    pace: float | None = None,
) -> tuple[np.ndarray, SafetyStop | None]:
    """One trial of ``robot`` (an :class:`~ilc_gym.envs.arm6.robot.Arm6Robot`) with its
    drives (semantics of :meth:`~ilc_gym.envs.manipulator_robot.ManipulatorRobot.track`; a stop
    when a measured position leaves the safe range)."""
    p = targets.shape[0]
    loop = DriveLoop([robot], robot.sim.physics_hz)
    if not loop.flexible and pace is None:
        return _track_rigid(
            robot, loop, robot._bias_array(targets, feedforward, substeps), p, substeps
        )
    bias = robot._bias(targets, feedforward, substeps)
    get_states, set_control = pybullet.getJointStates, pybullet.setJointMotorControlArray
    step, torque_mode = pybullet.stepSimulation, pybullet.TORQUE_CONTROL
    cid, body, indices = robot.sim.client_id, robot.body, robot.indices
    lows = (robot.lower + robot.limit_margin).tolist()
    highs = (robot.upper - robot.limit_margin).tolist()
    rows: list[list[float]] = []
    start = time.perf_counter()
    states = get_states(body, indices, physicsClientId=cid)
    for n in range(len(bias) + 1):
        if n:
            forces = loop.forces(states, bias[n - 1])
            set_control(body, indices, torque_mode, forces=forces, physicsClientId=cid)
            step(physicsClientId=cid)
            states = get_states(body, indices, physicsClientId=cid)
        measured = loop.measured(states)
        sample = n % substeps == 0
        if not _inside(measured, lows, highs):
            rows.append(measured)  # a sample, or the state at the stop
            return robot._stopped(rows, p, n, mid_interval=not sample)
        if sample:
            rows.append(measured)
            if pace is not None and n:
                delay = start + n // substeps * pace - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
    return np.array(rows), None


def sampled_positions(flat: list[float], substeps: int) -> np.ndarray:
    """The samples (every ``substeps``-th row) of a trial's positions kept flat, 6 per physics
    step (a flat list converts to an array in a third of the time of a list of rows)."""
    every = np.fromiter(flat, float, len(flat)).reshape(-1, 6)
    return every if substeps == 1 else every[::substeps].copy()


def rows_at_stop(flat: list[float], n: int, substeps: int) -> list[tuple[float, ...]]:
    """The rows :meth:`~ilc_gym.envs.manipulator_robot.ManipulatorRobot._stopped` takes for a
    stop after physics step ``n``, from the positions kept flat (6 per step): the samples
    before, then the state at the stop."""
    rows = [tuple(flat[6 * k : 6 * k + 6]) for k in range(0, n, substeps)]
    rows.append(tuple(flat[6 * n : 6 * n + 6]))
    return rows


def _track_rigid(
    robot: Any, loop: DriveLoop, bias: np.ndarray, p: int, substeps: int
) -> tuple[np.ndarray, SafetyStop | None]:
    """:func:`track_single` for rigid joints without pacing (``bias`` the (steps, 6) array of
    :meth:`~ilc_gym.envs.arm6.robot.Arm6Robot._bias_array`): :meth:`DriveLoop.forces`'s
    floating-point operations, in the same order, written out for the 6 joints with plain
    floats, so the trial is bit for bit the drive loop's (and the batched world's). Longer
    than the project's 80 lines on purpose: with the drive loop's list comprehensions the
    default digital arm's trial took 1.9× its API floor (one ``getJointStates`` and one
    ``setJointMotorControlArray`` per physics step), written out 1.1–1.27×. Every physics
    step's positions are kept and the samples taken at the end (no per-step sample test)."""
    get_states, set_control = pybullet.getJointStates, pybullet.setJointMotorControlArray
    step, torque_mode = pybullet.stepSimulation, pybullet.TORQUE_CONTROL
    cid, body, indices = robot.sim.client_id, robot.body, robot.indices
    # all arguments by position (keywords cost pybullet's parser ~0.4 µs a call); torque mode
    # reads only the forces, the target positions, velocities and gains are ignored
    unused = (0.0,) * len(indices)
    kp0, kp1, kp2, kp3, kp4, kp5 = loop.kp
    kd0, kd1, kd2, kd3, kd4, kd5 = loop.kd
    e0, e1, e2, e3, e4, e5 = loop.effort
    n0, n1, n2, n3, n4, n5 = loop.neg_effort
    fa, fb, fg, xa, xb, xc = robot.torque_filter  # DriveLoop's fa … xc of every joint
    lo0, lo1, lo2, lo3, lo4, lo5 = (robot.lower + robot.limit_margin).tolist()
    hi0, hi1, hi2, hi3, hi4, hi5 = (robot.upper - robot.limit_margin).tolist()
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
        return robot._stopped(rows_at_stop(flat, 0, substeps), p, 0)
    # the drive in the steady state of the command that held the start (DriveLoop.forces)
    r0, r1, r2, r3, r4, r5 = loop.rest
    x0 = e0 if (t := r0 - kp0 * q0 - kd0 * v0) > e0 else (n0 if t < n0 else t)
    x1 = e1 if (t := r1 - kp1 * q1 - kd1 * v1) > e1 else (n1 if t < n1 else t)
    x2 = e2 if (t := r2 - kp2 * q2 - kd2 * v2) > e2 else (n2 if t < n2 else t)
    x3 = e3 if (t := r3 - kp3 * q3 - kd3 * v3) > e3 else (n3 if t < n3 else t)
    x4 = e4 if (t := r4 - kp4 * q4 - kd4 * v4) > e4 else (n4 if t < n4 else t)
    x5 = e5 if (t := r5 - kp5 * q5 - kd5 * v5) > e5 else (n5 if t < n5 else t)
    p0, p1, p2, p3, p4, p5 = x0, x1, x2, x3, x4, x5
    extend = flat.extend
    # the bias rows as float tuples straight from the buffer (half the cost of tolist)
    for b0, b1, b2, b3, b4, b5 in struct.iter_unpack("6d", np.ascontiguousarray(bias, dtype=float)):
        # per joint: the servo's command c (p the previous one), the drive's mean torque u
        # and its next state x
        c = e0 if (t := b0 - kp0 * q0 - kd0 * v0) > e0 else (n0 if t < n0 else t)
        u0 = fa * x0 + fb * p0 + fg * c
        x0 = xa * x0 + xb * p0 + xc * c
        p0 = c
        c = e1 if (t := b1 - kp1 * q1 - kd1 * v1) > e1 else (n1 if t < n1 else t)
        u1 = fa * x1 + fb * p1 + fg * c
        x1 = xa * x1 + xb * p1 + xc * c
        p1 = c
        c = e2 if (t := b2 - kp2 * q2 - kd2 * v2) > e2 else (n2 if t < n2 else t)
        u2 = fa * x2 + fb * p2 + fg * c
        x2 = xa * x2 + xb * p2 + xc * c
        p2 = c
        c = e3 if (t := b3 - kp3 * q3 - kd3 * v3) > e3 else (n3 if t < n3 else t)
        u3 = fa * x3 + fb * p3 + fg * c
        x3 = xa * x3 + xb * p3 + xc * c
        p3 = c
        c = e4 if (t := b4 - kp4 * q4 - kd4 * v4) > e4 else (n4 if t < n4 else t)
        u4 = fa * x4 + fb * p4 + fg * c
        x4 = xa * x4 + xb * p4 + xc * c
        p4 = c
        c = e5 if (t := b5 - kp5 * q5 - kd5 * v5) > e5 else (n5 if t < n5 else t)
        u5 = fa * x5 + fb * p5 + fg * c
        x5 = xa * x5 + xb * p5 + xc * c
        p5 = c
        forces = (u0, u1, u2, u3, u4, u5)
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
            n = len(flat) // 6 - 1  # the physics step of the stop
            rows = rows_at_stop(flat, n, substeps)
            return robot._stopped(rows, p, n, mid_interval=n % substeps != 0)
    return sampled_positions(flat, substeps), None


def _inside(measured: list[float], lows: list[float], highs: list[float]) -> bool:
    """Whether every measured position is inside its safe range (a plain loop: a generator in
    ``all`` costs twice as much per joint)."""
    for m, lo, hi in zip(measured, lows, highs, strict=True):
        if not lo < m < hi:
            return False
    return True


def _hold(bias: list[list[float]], n: int, c: int, joints: int, kps, hold, gravity) -> None:
    """From physics step n on, replica c's servo holds its stop position: b = Kp·q_s + g(0)."""
    own = slice(c * joints, (c + 1) * joints)
    row = [kp * q + g for kp, q, g in zip(kps[own], hold, gravity, strict=True)]
    for later in bias[n:]:
        later[own] = row


def track_batched(
    world: Any,
    bias: list[list[float]],
    p: int,
    substeps: int,
    robots: Sequence[Any],
) -> tuple[np.ndarray, list[SafetyStop | None]]:
    """One trial of every replica of ``world`` (a
    :class:`~ilc_gym.envs.arm6.batched.BatchedArm6World`) with their drives; ``bias`` the
    flat per-step state-independent torques of all replicas. The semantics of
    :meth:`~ilc_gym.envs.arm6.batched.BatchedArm6World.track`, with the stops of
    :func:`track_single` (measured positions)."""
    joints, n_copies = world.joints, world.copies
    total = (p - 1) * substeps
    kps, _, _, _, lows, highs = world.flat_parameters()
    loop = DriveLoop(robots, world.sim.physics_hz)
    get_states, set_control = pybullet.getJointStates, pybullet.setJointMotorControlArray
    step, torque_mode = pybullet.stepSimulation, pybullet.TORQUE_CONTROL
    cid, body, indices = world.sim.client_id, world.body, world.indices
    book = ReplicaStops(world, lows, highs)
    rows, stopped = book.rows, book.stopped
    held: set[int] = set()
    states = get_states(body, indices, physicsClientId=cid)
    measured = loop.measured(states)
    rows.append(measured)
    for n in range(1, total + 1):
        if not _inside(measured, lows, highs):
            book.stop_outside([(m,) for m in measured], n - 1, (n - 1) % substeps == 0)
            if len(stopped) == n_copies:
                break
            new = sorted(book.hold.keys() - held)
            for c in new:
                gravity = robots[c].gravity_torque.tolist()
                _hold(bias, n - 1, c, joints, kps, book.hold[c], gravity)
            held.update(new)
            states = get_states(body, indices, physicsClientId=cid)
            loop.resync(robots, new, joints)
        forces = loop.forces(states, bias[n - 1])
        set_control(body, indices, torque_mode, forces=forces, physicsClientId=cid)
        step(physicsClientId=cid)
        states = get_states(body, indices, physicsClientId=cid)
        measured = loop.measured(states)
        if n % substeps == 0:
            rows.append(measured)
    else:  # the last sample's state
        if not _inside(measured, lows, highs):
            book.stop_outside([(m,) for m in measured], total, True)
    return book.results(p, list(robots))
