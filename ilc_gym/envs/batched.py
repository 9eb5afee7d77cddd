"""Batched SCARA worlds: N copies of the SCARA as one multibody, one PD loop for all of them.

A trial of ``ILCScara-v0`` costs about 3.4× the bare physics of its steps: per physics step
the PD loop calls ``getJointStates`` and ``setJointMotorControlArray`` once each (~4 µs
together) for a robot whose physics costs ~2.5 µs. Putting N copies of the robot in one
multibody under a fixed base lets one ``getJointStates`` and one
``setJointMotorControlArray`` call per physics step serve all N copies, so the calls'
overhead is shared.

**Why the copies step bit-identically to one robot.** :func:`batched_urdf` builds the
multibody from the text of ``assets/scara.urdf``: one fixed base link carrying N pedestals
(visual only) and, for copy k, the SCARA's four links and joints with names suffixed
``_k``, the shoulder joint of each copy placed on the common base ``spacing`` m apart along
y. With a fixed base the base never accelerates, so Featherstone's articulated-body
algorithm computes each copy's subtree from that copy's own state and torques only: copy k
of the batch and a single robot evaluate the same floating-point operations. The copies never
touch: the SCARA has no collision shapes, links of one multibody do not collide with each
other unless loaded with ``URDF_USE_SELF_COLLISION`` (they are not), and copies ``spacing``
apart (≥ 1.3 m: twice a SCARA's 0.65 m reach) could not overlap anyway.

**The exception: Coulomb friction.** pybullet's velocity motors (Coulomb friction, see
:meth:`ilc_gym.envs.manipulator.ManipulatorRobot.set_friction`) are constraints of one
iterative solver for the whole multibody, which stops iterating when the residual summed over
*all* constraints is small: with non-zero friction on two or more copies, a copy's trial
differs from the single robot's by ~1e−7–1e−6 rad (the solver iterates longer). Without
friction (zero-force motors never act), trials are bit-identical: payloads, gains, noise,
randomized payloads, initial-state noise and safety stops of other copies included.
:func:`exact_batch` says whether a configuration is bit-identical. (Separate bodies might be
solved as separate simulation islands, untested here, but would need one get and one set call
per robot and physics step: the cost the batch removes.)

:class:`BatchedScaraWorld` owns the one :class:`~ilc_gym.envs.bullet_sim.BulletSim` and the
multibody; :meth:`BatchedScaraWorld.track` runs one trial of every copy with per-copy
targets, feedforward, gains, payload and Coulomb friction, and per-copy safety stops: a copy
whose joint comes within ``limit_margin`` of a URDF limit (or whose state is non-finite)
stops: its outputs hold the position at the stop (NaN for a non-finite state), as
``ILCScara-v0``'s do, it is put at rest where it stopped and its PD loop then holds that
position, while the other copies run on. :class:`ScaraCopy` is the view of one copy that an
:class:`~ilc_gym.envs.scara.ILCScaraEnv` uses as its robot, so each sub-env of the vector env
(:mod:`ilc_gym.envs.batched_vector`) keeps the single env's bookkeeping exactly.

The PD law, gains, joint names and tool link are those of :mod:`ilc_gym.envs.scara_robot`
(imported, not restated); the loop here computes
``τ = sat(Kp·(r − q) − Kd·q̇ + f)`` in the same floating-point order as
:meth:`ilc_gym.envs.scara_robot.ScaraRobot.track`, over flat per-joint lists of all copies.
"""

from __future__ import annotations

import copy as _copy
import os
import tempfile
import xml.etree.ElementTree as ET
from importlib import resources

import numpy as np
import pybullet

from ilc_gym.envs.bullet_sim import BulletSim
from ilc_gym.envs.manipulator import ManipulatorRobot, SafetyStop
from ilc_gym.envs.scara_robot import (
    DEFAULT_KD,
    DEFAULT_KP,
    JOINT_NAMES,
    TOOL_LINK,
    URDF_FILE,
    ScaraRobot,
)

__all__ = ["MAX_COPIES", "BatchedScaraWorld", "ScaraCopy", "batched_urdf", "exact_batch"]

_JOINTS = len(JOINT_NAMES)
_QUILL = JOINT_NAMES.index("quill")
DEFAULT_SPACING = 2.0
"""Distance between neighbouring copies along y, m (each SCARA reaches 0.65 m)."""
STATE_COORDINATES = 128
"""Position coordinates of one body that pybullet's state transfer holds, 7 of them the base's
pose: ``getJointStates`` of more than 121 joints of one body returns wrong states for the
joints past that count (measured: every copy's states exact at 30 SCARAs, 120 joints; copy
30's wrong at 31 copies) and fails at 128."""
MAX_COPIES = (STATE_COORDINATES - 7) // _JOINTS
"""The most SCARAs one batched world holds (30)."""


def exact_batch(env_kwargs: dict) -> bool:
    """Whether sub-envs of ``ILCScara-v0`` options ``env_kwargs`` step bit-identically to
    single envs in a batched world: true unless ``coulomb_friction`` is non-zero (module
    docstring)."""
    return not np.any(np.asarray(env_kwargs.get("coulomb_friction", 0.0), dtype=float))


def _urdf_text() -> str:
    return resources.files("ilc_gym.envs").joinpath("assets", URDF_FILE).read_text()


def batched_urdf(copies: int, spacing: float = DEFAULT_SPACING) -> str:
    """The URDF text of ``copies`` SCARAs as one multibody (see the module docstring).

    Copy k's links and joints are the SCARA's with ``_k`` appended to their names; its
    shoulder sits on the common base link ``base`` at y = k·``spacing`` (m), its pedestal is
    one visual of that base. The joint order of the multibody is shoulder_0, elbow_0,
    quill_0, wrist_0, shoulder_1, …: joint index 4k + j is joint j of copy k.
    """
    if isinstance(copies, bool) or not isinstance(copies, (int, np.integer)) or copies < 1:
        raise ValueError(f"copies must be a positive integer, got {copies!r}")
    if copies > MAX_COPIES:
        raise ValueError(
            f"a batched world holds at most {MAX_COPIES} SCARAs (pybullet reads the states of "
            f"at most {STATE_COORDINATES - 7} joints of one body), got {copies}"
        )
    source = ET.fromstring(_urdf_text())
    links = {link.get("name"): link for link in source.findall("link")}
    joints = source.findall("joint")
    root_links = set(links) - {j.find("child").get("link") for j in joints}
    if len(root_links) != 1:
        raise RuntimeError(f"{URDF_FILE} must have one root link, has {sorted(root_links)}")
    (root,) = root_links
    out = ET.Element("robot", name=f"{source.get('name')}_x{copies}")
    for material in source.findall("material"):
        out.append(_copy.deepcopy(material))
    base = ET.SubElement(out, "link", name=root)
    base.append(_copy.deepcopy(links[root].find("inertial")))
    for k in range(copies):
        for visual in links[root].findall("visual"):
            visual = _copy.deepcopy(visual)
            origin = visual.find("origin")
            x, y, z = (float(v) for v in origin.get("xyz", "0 0 0").split())
            origin.set("xyz", f"{x!r} {y + k * spacing!r} {z!r}")
            base.append(visual)
    for k in range(copies):
        for joint in joints:
            joint = _copy.deepcopy(joint)
            joint.set("name", f"{joint.get('name')}_{k}")
            parent, child = joint.find("parent"), joint.find("child")
            if parent.get("link") != root:
                parent.set("link", f"{parent.get('link')}_{k}")
            else:
                origin = joint.find("origin")
                x, y, z = (float(v) for v in origin.get("xyz", "0 0 0").split())
                origin.set("xyz", f"{x!r} {y + k * spacing!r} {z!r}")
            link = _copy.deepcopy(links[child.get("link")])
            link.set("name", f"{link.get('name')}_{k}")
            child.set("link", link.get("name"))
            out.append(joint)
            out.append(link)
    return ET.tostring(out, encoding="unicode")


class BatchedScaraWorld:
    """``copies`` SCARAs as one multibody in one :class:`BulletSim` (module docstring).

    Args:
        copies: N, the number of robots (≥ 1).
        physics_hz: physics and PD rate, Hz.
        spacing: distance between neighbouring copies along y, m.

    Per-copy state, arrays of shape (N, 4) in the units of :mod:`ilc_gym.envs.scara_robot`:
    ``kp``, ``kd`` (the gains in effect, defaults ``DEFAULT_KP`` / ``DEFAULT_KD``; a
    :class:`ScaraCopy` sets its own), ``lower``, ``upper``, ``effort``, ``damping``,
    ``home_inertia``; ``gravity_load`` (N,) the quill loads, N; ``limit_margin`` (N,).
    ``needs_reload`` is set after a copy's state turned non-finite (call :meth:`reload`).
    """

    def __init__(self, copies: int, physics_hz: float, *, spacing: float = DEFAULT_SPACING) -> None:
        self.urdf = batched_urdf(copies, spacing)
        self.copies = int(copies)
        self.sim = BulletSim(physics_hz)
        self.kp = np.tile(np.array(DEFAULT_KP, dtype=float), (copies, 1))
        self.kd = np.tile(np.array(DEFAULT_KD, dtype=float), (copies, 1))
        self.limit_margin = np.full(copies, 1e-3)
        try:
            self.load()
        except Exception:
            self.sim.close()
            raise
        self.needs_reload = False
        self._last: tuple[np.ndarray, list[SafetyStop | None], np.ndarray] | None = None

    # -- set-up ---------------------------------------------------------------------------
    def load(self) -> None:
        """Load the batched URDF into the (empty) world and read every copy's joint data."""
        client = self.sim.client
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "scara_batch.urdf")
            with open(path, "w") as f:
                f.write(self.urdf)
            self.body = client.loadURDF(
                path, useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE
            )
        count = client.getNumJoints(self.body)
        infos = [client.getJointInfo(self.body, j) for j in range(count)]
        names = tuple(info[1].decode() for info in infos)
        expected = tuple(f"{n}_{k}" for k in range(self.copies) for n in JOINT_NAMES)
        if names != expected:
            raise RuntimeError(f"the batched SCARA has joints {names}, expected {expected}")
        self.indices = list(range(count))
        shape = (self.copies, _JOINTS)
        self.damping = np.array([info[6] for info in infos]).reshape(shape)
        self.lower = np.array([info[8] for info in infos]).reshape(shape)
        self.upper = np.array([info[9] for info in infos]).reshape(shape)
        self.effort = np.array([info[10] for info in infos]).reshape(shape)
        for link in [-1, *self.indices]:
            client.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0)
        self.tool_mass, self.tool_inertia, self.gravity_load = [], [], np.empty(self.copies)
        for k in range(self.copies):
            tool = client.getDynamicsInfo(self.body, self.link(k, TOOL_LINK))
            quill = client.getDynamicsInfo(self.body, self.link(k, _QUILL))
            self.tool_mass.append(tool[0])
            self.tool_inertia.append(tuple(tool[2]))
            self.gravity_load[k] = (quill[0] + tool[0]) * self.sim.gravity
        mass_matrix = client.calculateMassMatrix(self.body, [0.0] * count)
        self.home_inertia = np.diag(np.asarray(mass_matrix)).reshape(shape)
        for k in range(self.copies):
            self.set_friction(k, np.zeros(_JOINTS))

    def reload(self) -> None:
        """Rebuild the world from the URDF (after a non-finite state); gains are kept."""
        self.sim.reset_world()
        self.load()
        self.needs_reload = False

    def link(self, k: int, j: int) -> int:
        """The multibody's link (= joint) index of joint ``j`` of copy ``k``."""
        return _JOINTS * k + j

    def set_payload(self, k: int, kg: float) -> None:
        """A point mass of ``kg`` at copy ``k``'s tool centre of mass (inertia kept)."""
        self.sim.client.changeDynamics(
            self.body,
            self.link(k, TOOL_LINK),
            mass=self.tool_mass[k] + kg,
            localInertiaDiagonal=self.tool_inertia[k],
        )

    def set_friction(self, k: int, coulomb: np.ndarray) -> None:
        """Coulomb friction (4,) of copy ``k``'s joints: velocity motors, target 0, force F_c."""
        self.sim.client.setJointMotorControlArray(
            self.body,
            [self.link(k, j) for j in range(_JOINTS)],
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[0.0] * _JOINTS,
            forces=[float(f) for f in coulomb],
        )

    def reset(self, k: int, q0: np.ndarray) -> None:
        """Put copy ``k``'s joints at ``q0`` (4,) (rad or m) with zero velocity."""
        client = self.sim.client
        for j in range(_JOINTS):
            client.resetJointState(self.body, self.link(k, j), float(q0[j]), 0.0)

    def close(self) -> None:
        """Disconnect the simulation (idempotent)."""
        self.sim.close()

    # -- one trial of every copy ------------------------------------------------------------
    def track(
        self,
        targets: np.ndarray,
        feedforward: np.ndarray | None,
        substeps: int,
        robots: list[ManipulatorRobot] | None = None,
    ) -> tuple[np.ndarray, list[SafetyStop | None]]:
        """Run one trial of every copy from the current state.

        ``targets`` (N, p, 4) are each copy's PD targets, held for ``substeps`` physics steps
        per sample; ``feedforward`` (N, p, 4) torques likewise (``None``: none). Returns the
        sampled positions (N, p, 4) and each copy's :class:`SafetyStop` (``None``: none),
        with the semantics of :meth:`ilc_gym.envs.scara_robot.ScaraRobot.track` per copy: row
        k is q(t = k·dt) read before target row k acts, a joint within the copy's
        ``limit_margin`` of a URDF limit or a non-finite state stops that copy (checked
        after every physics step), its remaining rows hold the stop position (NaN after a
        non-finite state). A stopped copy is put at rest where it stopped (at home after a
        non-finite state, and ``needs_reload`` is set) and its PD loop holds it there for
        the rest of the trial; the other copies' trials are those they would have alone.
        ``robots``: the copies' :class:`ManipulatorRobot` views whose ``_stopped`` builds a
        stopped copy's rows (default: plain :class:`ScaraCopy` views).

        One ``getJointStates`` and one ``setJointMotorControlArray`` call per physics step
        serve all copies; the PD arithmetic runs over flat lists of the 4N joints.
        """
        n_copies, p, _ = targets.shape
        if targets.shape != (self.copies, p, _JOINTS):
            raise ValueError(f"targets must have shape ({self.copies}, p, 4), got {targets.shape}")
        if feedforward is None:
            feedforward = np.zeros_like(targets)
        # flat per-joint rows of all copies: sample k → [copy 0 joints..., copy 1 joints...]
        ff = feedforward.copy()
        ff[:, :, _QUILL] += self.gravity_load[:, None]
        target_rows = targets.transpose(1, 0, 2).reshape(p, -1).tolist()
        ff_rows = ff.transpose(1, 0, 2).reshape(p, -1).tolist()
        kps, kds = self.kp.ravel().tolist(), self.kd.ravel().tolist()
        efforts = self.effort.ravel().tolist()
        neg_efforts = [-e for e in efforts]
        margin = self.limit_margin[:, None]
        lows = (self.lower + margin).ravel().tolist()
        highs = (self.upper - margin).ravel().tolist()
        get_states = pybullet.getJointStates
        set_control = pybullet.setJointMotorControlArray
        step = pybullet.stepSimulation
        torque_mode = pybullet.TORQUE_CONTROL
        cid, body, indices = self.sim.client_id, self.body, self.indices
        joints = len(indices)
        rows: list[list[float]] = []
        # per stopped copy: (its rows, physics steps, mid_interval) and its hold position
        stopped: dict[int, tuple[list, int, bool]] = {}
        hold: dict[int, list[float]] = {}

        def stop_outside(states, steps: int, sample: bool) -> None:
            """Stop the copies with a joint out of range (``sample``: the state is the row
            just recorded, else a state between samples)."""
            qs = [s[0] for s in states]
            for j, (q, lo, hi) in enumerate(zip(qs, lows, highs, strict=True)):
                if not lo < q < hi:
                    c = j // _JOINTS
                    own = [row[c * _JOINTS : (c + 1) * _JOINTS] for row in rows]
                    if not sample:
                        own.append(qs[c * _JOINTS : (c + 1) * _JOINTS])
                    stopped[c] = (own, steps, not sample)
                    state = np.array(qs[c * _JOINTS : (c + 1) * _JOINTS])
                    if not np.isfinite(state).all():
                        self.needs_reload = True
                        state = np.zeros(_JOINTS)
                    self.reset(c, state)  # at rest where it stopped
                    hold[c] = state.tolist()
                    for i in range(c * _JOINTS, (c + 1) * _JOINTS):  # never checked again
                        lows[i], highs[i] = -np.inf, np.inf

        def sample_parameters(k: int) -> list[tuple[float, ...]]:
            """Per joint (kp, kd, target, feedforward, effort, −effort, low, high) of
            sample ``k``, stopped copies holding their stop position."""
            r_row = target_rows[k]
            for c, q in hold.items():
                r_row[c * _JOINTS : (c + 1) * _JOINTS] = q
            return list(
                zip(kps, kds, r_row, ff_rows[k], efforts, neg_efforts, lows, highs, strict=True)
            )

        # The range check of a state rides on the PD pass that uses it: a joint out of range
        # drops out of ``forces`` (the comprehension's filter), so a short list means a stop
        # (checked before the torques act, as after every physics step in ScaraRobot.track).
        states = get_states(body, indices, physicsClientId=cid)
        for k in range(p):
            rows.append([s[0] for s in states])
            if k == p - 1:
                if not all(lo < s[0] < hi for s, lo, hi in zip(states, lows, highs, strict=True)):
                    stop_outside(states, k * substeps, True)
                break
            parameters = sample_parameters(k)
            for i in range(substeps):
                forces = [
                    e if (t := kp * (r - q) - kd * v + f) > e else (ne if t < ne else t)
                    for (q, v, _, _), (kp, kd, r, f, e, ne, lo, hi) in zip(
                        states, parameters, strict=True
                    )
                    if lo < q < hi
                ]
                if len(forces) < joints:
                    stop_outside(states, k * substeps + i, i == 0)
                    if len(stopped) == n_copies:
                        break
                    states = get_states(body, indices, physicsClientId=cid)
                    parameters = sample_parameters(k)
                    forces = [
                        e if (t := kp * (r - q) - kd * v + f) > e else (ne if t < ne else t)
                        for (q, v, _, _), (kp, kd, r, f, e, ne, _, _) in zip(
                            states, parameters, strict=True
                        )
                    ]
                set_control(body, indices, torque_mode, forces=forces, physicsClientId=cid)
                step(physicsClientId=cid)
                states = get_states(body, indices, physicsClientId=cid)
            if len(stopped) == n_copies:
                break
        views = robots or [ScaraCopy(self.sim, world=self, index=c) for c in range(n_copies)]
        sampled = np.array(rows).reshape(len(rows), n_copies, _JOINTS)
        positions = np.empty((n_copies, p, _JOINTS))
        stops: list[SafetyStop | None] = [None] * n_copies
        for c in range(n_copies):
            if c in stopped:
                own, steps, mid = stopped[c]
                positions[c], stops[c] = views[c]._stopped(own, p, steps, mid_interval=mid)
            else:
                positions[c] = sampled[:, c]
        self._last = (targets, stops, positions)
        return positions, stops

    def last_trial(self, k: int, targets: np.ndarray) -> tuple[np.ndarray, SafetyStop | None]:
        """Copy ``k``'s positions (p, 4) and stop of the last :meth:`track`, whose targets
        for copy ``k`` must equal ``targets`` (``RuntimeError`` otherwise)."""
        if self._last is None or not np.array_equal(self._last[0][k], targets):
            raise RuntimeError(
                f"copy {k}: no batched trial with these targets has run (run track first)"
            )
        return self._last[2][k].copy(), self._last[1][k]


class ScaraCopy(ScaraRobot):
    """Copy ``index`` of a :class:`BatchedScaraWorld`, as the robot of an
    :class:`~ilc_gym.envs.scara.ILCScaraEnv` (the same attributes as
    :class:`~ilc_gym.envs.scara_robot.ScaraRobot`, arrays of shape (4,)).

    Its gains (validated as a single robot's, then written into the world's ``kp``/``kd``
    row), payload, friction and resets act on that copy only. :meth:`track` does not run
    physics: it returns this copy's part of the world's last batched trial, which must
    have run the same targets (the vector env runs it for all copies first).
    """

    def __init__(
        self,
        sim: BulletSim,
        *,
        world: BatchedScaraWorld,
        index: int,
        kp: np.ndarray | None = None,
        kd: np.ndarray | None = None,
        limit_margin: float = 1e-3,
    ) -> None:
        if sim is not world.sim:
            raise ValueError("a ScaraCopy lives in its world's simulation")
        if not 0 <= index < world.copies:
            raise ValueError(f"index must be in 0..{world.copies - 1}, got {index!r}")
        self.world, self.index = world, int(index)
        super().__init__(sim, kp=kp, kd=kd, limit_margin=limit_margin)
        world.kp[index], world.kd[index] = self.kp, self.kd
        world.limit_margin[index] = self.limit_margin

    def load(self) -> None:
        """Read this copy's joint data from the world (the world loads the URDF)."""
        w, k = self.world, self.index
        self.body = w.body
        self.indices = [w.link(k, j) for j in range(_JOINTS)]
        self.damping, self.lower, self.upper = w.damping[k], w.lower[k], w.upper[k]
        self.effort, self.home_inertia = w.effort[k], w.home_inertia[k]
        self.home = np.zeros(_JOINTS)
        self._tool_mass, self._tool_inertia = w.tool_mass[k], w.tool_inertia[k]
        self.gravity_load = float(w.gravity_load[k])
        self.set_friction(np.zeros(_JOINTS))

    def reload(self) -> None:
        """Re-read the copy after the world was rebuilt (the vector env rebuilds it)."""
        if self.world.needs_reload:
            self.world.reload()
        self.load()

    def set_payload(self, kg: float) -> None:
        self.world.set_payload(self.index, kg)

    def reset(self, q0: np.ndarray) -> None:
        self.world.reset(self.index, q0)

    def track(
        self,
        targets: np.ndarray,
        feedforward: np.ndarray | None,
        substeps: int,
        pace: float | None = None,
    ) -> tuple[np.ndarray, SafetyStop | None]:
        """This copy's part of the world's last batched trial (class docstring)."""
        if pace is not None:
            raise ValueError("a batched copy cannot run at wall-clock pace")
        return self.world.last_trial(self.index, targets)
