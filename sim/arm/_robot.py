"""``SimRobot``: the MuJoCo arm behind :class:`vsl_sp.execution.robot.Robot`.

Control scheme: every ``control_dt`` (0.01 s) the differential IK
(:class:`sim.arm._ik.PalmIK`) takes one step toward the next palm target and
the resulting joint configuration is written to the arm's position actuators;
the physics then advances ``control_dt / timestep`` steps (5 at 2 ms). The torso
takes part in the IK with a large posture weight, so it leans only where the
arm alone cannot reach (the far corners); see :class:`ArmSettings`.

Time accounting: ``SimRobot.timings`` accumulates wall-clock seconds spent in
the IK (``"ik"``), in ``mj_step`` (``"physics"``) and in rendering
(``"render"``); ``SimRobot.counts`` counts control steps, physics steps and
renders. ``reset_timings()`` zeroes both.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.arm._config import (
    PALM_SITE,
    REST_POSE,
    ArmSettings,
    SimulatorLike,
)
from sim.arm._ik import PalmIK
from sim.arm._paths import MIN_JERK_PEAK_RATIO, min_jerk_profile, segment_duration
from sim.simulator import ARM_JOINTS, TORSO_JOINTS
from vsl_sp.errors import ExecutionError, InvalidInputError
from vsl_sp.execution.robot import TrackingReport
from vsl_sp.perception.camera import CameraModel


def kinematic_model(sim: SimulatorLike) -> tuple[mujoco.MjModel, NDArray[np.intp]]:
    """The robot without the cubes, for the IK, and its qpos indices into the simulator's qpos.

    The differential IK only needs the robot's kinematics; solving it on the
    full scene would carry six frozen degrees of freedom per cube through every
    QP (measured: 260 us per IK step with one cube, 710 us with eight). If the
    simulator exposes its ``spec`` (``mujoco.MjSpec``), the cube bodies (those
    with free joints) and the keyframes are deleted from a copy of it and the
    copy is compiled; otherwise the simulator's own model is used.

    Returns
    -------
    model
        The kinematic model.
    qpos_map
        Shape (model.nq,): ``sim_qpos[qpos_map]`` is the kinematic model's qpos.
    """
    full = sim.model
    spec = getattr(sim, "spec", None)
    if isinstance(spec, mujoco.MjSpec):
        copy = spec.copy()
        for body in list(copy.bodies):
            if any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in body.joints):
                copy.delete(body)
        for key in list(copy.keys):
            copy.delete(key)
        kin = copy.compile()
        one_dof = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
        if all(int(kin.jnt_type[j]) in one_dof for j in range(kin.njnt)) and kin.nq == kin.njnt:
            qmap = np.array(
                [full.jnt_qposadr[full.joint(kin.joint(j).name).id] for j in range(kin.njnt)],
                dtype=np.intp,
            )
            return kin, qmap
    return full, np.arange(full.nq, dtype=np.intp)


def resample(positions: NDArray[np.float64], dt: float, new_dt: float) -> NDArray[np.float64]:
    """Linearly resample a trajectory sampled every ``dt`` to every ``new_dt``.

    Parameters
    ----------
    positions
        Shape (T, D).
    dt, new_dt
        Old and new sample periods, seconds.

    Returns
    -------
    numpy.ndarray
        Shape (T', D) with ``T' = floor((T - 1) dt / new_dt) + 1`` (plus the
        exact last sample if the grid does not land on it).
    """
    if abs(dt - new_dt) < 1e-12 or len(positions) < 2:
        return np.asarray(positions, dtype=np.float64)
    t_old = np.arange(len(positions)) * dt
    t_new = np.arange(0.0, t_old[-1] + 1e-9, new_dt)
    if t_old[-1] - t_new[-1] > 1e-9:
        t_new = np.append(t_new, t_old[-1])
    return np.stack(
        [np.interp(t_new, t_old, positions[:, k]) for k in range(positions.shape[1])], 1
    )


class SimRobot:
    """The simulated iCub-like right arm, implementing :class:`vsl_sp.execution.robot.Robot`.

    Parameters
    ----------
    sim
        The simulator (``sim.simulator.Simulator`` or anything with ``model``,
        ``data``, ``render`` and ``camera_model``).
    settings
        Control settings; defaults are the tuned ones.
    start
        ``"home"`` (default) or ``"rest"``: the pose the arm is put in (set
        directly, no motion) at construction; ``None`` keeps the simulator's.

    Attributes
    ----------
    timings
        Wall-clock seconds per activity: ``"ik"``, ``"physics"``, ``"render"``.
    counts
        ``"control_steps"``, ``"physics_steps"``, ``"renders"``.
    last_trace
        Actual palm positions at every control step of the last motion, shape
        (T, 3), world metres (first row: the position before the motion).
    on_control_step
        Optional callable run after every control step of every motion (e.g. to
        record video or to stop the arm: an exception it raises ends the motion
        where the arm is).
    """

    def __init__(
        self,
        sim: SimulatorLike,
        settings: ArmSettings | None = None,
        *,
        start: str | None = "home",
    ) -> None:
        self.sim = sim
        self.settings = settings or ArmSettings()
        model = sim.model
        self._model = model
        self._data = sim.data
        n_sub = self.settings.control_dt / model.opt.timestep
        if abs(n_sub - round(n_sub)) > 1e-6 or round(n_sub) < 1:
            raise InvalidInputError(
                f"control_dt {self.settings.control_dt} s is not a whole number of physics "
                f"steps of {model.opt.timestep} s"
            )
        self._n_sub = round(n_sub)
        self.joint_names: tuple[str, ...] = TORSO_JOINTS + ARM_JOINTS
        jids = [model.joint(n).id for n in self.joint_names]
        self._qadr = np.array([model.jnt_qposadr[j] for j in jids], dtype=np.intp)
        self._vadr = np.array([model.jnt_dofadr[j] for j in jids], dtype=np.intp)
        self._act = np.array([self._actuator_of(j) for j in jids], dtype=np.intp)
        self._site = model.site(PALM_SITE).id
        self._home = self._pose_vector(self.settings.home)
        sim_rest = getattr(sim, "rest_qpos", None)
        rest = sim_rest if sim_rest is not None and self.settings.rest is REST_POSE else None
        self._rest = self._pose_vector(rest or self.settings.rest)
        self._retract_low_q = self._pose_vector(self.settings.retract_low_pose)
        n_torso = len(TORSO_JOINTS)
        self._n_fixed = 0 if self.settings.use_torso else n_torso
        ik_joints = self.joint_names[self._n_fixed :]
        costs = np.array(
            [
                self.settings.ik.torso_posture_cost
                if j in TORSO_JOINTS
                else self.settings.ik.posture_cost
                for j in ik_joints
            ]
        )
        self._kin_model, self._kin_map = kinematic_model(sim)
        self._ik = PalmIK(
            self._kin_model,
            PALM_SITE,
            ik_joints,
            self._home[self._n_fixed :],
            self.settings.ik,
            costs,
        )
        scratch = mujoco.MjData(model)
        scratch.qpos[:] = self._data.qpos
        scratch.qpos[self._qadr] = self._home
        mujoco.mj_kinematics(model, scratch)
        self._home_palm = np.array(scratch.site_xpos[self._site], dtype=np.float64)
        self.timings: dict[str, float] = {}
        self.counts: dict[str, int] = {}
        self.reset_timings()
        self.last_trace: NDArray[np.float64] = np.zeros((0, 3))
        self.on_control_step: Callable[[], None] | None = None
        if start is not None:
            self.place(start)
        else:
            self._command(self.joint_positions())
            self._sync_ik()

    # ----------------------------------------------------------------- helpers
    def _actuator_of(self, joint_id: int) -> int:
        m = self._model
        for a in range(m.nu):
            if (
                m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                and m.actuator_trnid[a, 0] == joint_id
            ):
                return a
        raise ExecutionError(f"joint {m.joint(joint_id).name!r} has no actuator")

    def _pose_vector(self, pose: Mapping[str, float]) -> NDArray[np.float64]:
        missing = set(self.joint_names) - set(pose)
        if missing:
            raise InvalidInputError(f"pose lacks joints {sorted(missing)}")
        return np.array([pose[n] for n in self.joint_names], dtype=np.float64)

    def _command(self, q: NDArray[np.float64]) -> None:
        self._data.ctrl[self._act] = q

    def _sync_ik(self) -> None:
        """Make the IK's commanded configuration equal to the commanded actuator targets."""
        qpos = self._data.qpos.copy()
        qpos[self._qadr] = self._data.ctrl[self._act]
        self._ik.reset(qpos[self._kin_map])

    def _physics(self) -> None:
        t0 = time.perf_counter()
        mujoco.mj_step(self._model, self._data, nstep=self._n_sub)
        self.timings["physics"] += time.perf_counter() - t0
        self.counts["physics_steps"] += self._n_sub
        self.counts["control_steps"] += 1
        if self.on_control_step is not None:
            self.on_control_step()

    def reset_timings(self) -> None:
        """Zero :attr:`timings` and :attr:`counts`."""
        self.timings.update({"ik": 0.0, "physics": 0.0, "render": 0.0})
        self.counts.update({"control_steps": 0, "physics_steps": 0, "renders": 0})

    # ------------------------------------------------------------------ state
    @property
    def control_dt(self) -> float:
        """Control period, seconds."""
        return self.settings.control_dt

    @property
    def home_q(self) -> NDArray[np.float64]:
        """Home configuration, shape (10,) in :attr:`joint_names` order, radians."""
        return self._home.copy()

    @property
    def rest_q(self) -> NDArray[np.float64]:
        """Rest configuration, shape (10,) in :attr:`joint_names` order, radians."""
        return self._rest.copy()

    def joint_limits(self) -> NDArray[np.float64]:
        """Joint ranges, shape (10, 2) in :attr:`joint_names` order, radians."""
        ids = [self._model.joint(n).id for n in self.joint_names]
        return np.array(self._model.jnt_range[ids], dtype=np.float64)

    def joint_positions(self) -> NDArray[np.float64]:
        """Measured joint values, shape (10,) in :attr:`joint_names` order, radians."""
        return np.array(self._data.qpos[self._qadr], dtype=np.float64)

    def commanded_positions(self) -> NDArray[np.float64]:
        """Actuator targets, shape (10,) in :attr:`joint_names` order, radians."""
        return np.array(self._data.ctrl[self._act], dtype=np.float64)

    def palm_position(self) -> NDArray[np.float64]:
        """Palm contact-point position, shape (3,), world metres."""
        return np.array(self._data.site_xpos[self._site], dtype=np.float64)

    def palm_rotation(self) -> NDArray[np.float64]:
        """Palm site rotation (site-to-world), shape (3, 3)."""
        return np.array(self._data.site_xmat[self._site], dtype=np.float64).reshape(3, 3)

    def place(self, pose: str) -> None:
        """Put the arm in ``"home"`` or ``"rest"`` instantly (no motion), at rest.

        Used to set up scenes; a running task moves with :meth:`go_home` / :meth:`rest`.
        """
        q = self._named_pose(pose)
        self._data.qpos[self._qadr] = q
        self._data.qvel[self._vadr] = 0.0
        self._command(q)
        mujoco.mj_forward(self._model, self._data)
        self._sync_ik()

    def _named_pose(self, pose: str) -> NDArray[np.float64]:
        if pose == "home":
            return self._home.copy()
        if pose == "rest":
            return self._rest.copy()
        raise InvalidInputError(f"unknown pose {pose!r}: expected 'home' or 'rest'")

    # ----------------------------------------------------------------- motion
    def follow(self, positions: NDArray[np.float64], dt: float) -> TrackingReport:
        """Track a palm trajectory through the differential IK.

        Parameters
        ----------
        positions
            Shape (T, 3), world-frame palm targets in metres, one every ``dt``
            seconds; the first sample is where the motion starts from (it should
            be close to :meth:`palm_position`).
        dt
            Sample period of ``positions``, seconds; resampled linearly to
            :attr:`control_dt` if different.

        Returns
        -------
        TrackingReport
            Errors between each commanded target and the palm after that
            control step, and after the final ``settle_s`` hold.

        Raises
        ------
        InvalidInputError
            If ``positions`` is not a finite (T, 3) array or ``dt`` is not positive.
        ExecutionError
            If the IK has no solution.
        """
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0 or not np.isfinite(pos).all():
            raise InvalidInputError(f"positions must be a finite (T, 3) array, got {pos.shape}")
        if not dt > 0.0:
            raise InvalidInputError(f"dt must be positive, got {dt}")
        targets = resample(pos, dt, self.control_dt)
        wall0 = time.perf_counter()
        t_sim0 = float(self._data.time)
        n_settle = max(0, round(self.settings.settle_s / self.control_dt))
        n_fixed = self._n_fixed
        q_cmd = self.commanded_positions()
        trace = np.empty((len(targets) + n_settle + 1, 3))
        palm = self._data.site_xpos[self._site]  # a live view: one copy per step into trace
        trace[0] = palm
        ik_step, dt_c, last = self._ik.step, self.control_dt, len(targets) - 1
        for k in range(len(targets) + n_settle):
            t0 = time.perf_counter()
            q_cmd[n_fixed:] = ik_step(targets[min(k, last)], dt_c)
            self.timings["ik"] += time.perf_counter() - t0
            self._command(q_cmd)
            self._physics()
            trace[k + 1] = palm
        errors = np.sqrt(np.sum((trace[1 : len(targets) + 1] - targets) ** 2, axis=1))
        max_err = float(errors.max())
        final_err = float(np.linalg.norm(trace[-1] - targets[-1]))
        self.last_trace = trace
        return TrackingReport(
            max_error_m=max_err,
            final_error_m=final_err,
            duration_s=float(self._data.time) - t_sim0,
            wall_s=time.perf_counter() - wall0,
        )

    def move_joints(self, q_target: NDArray[np.float64], duration_s: float | None = None) -> None:
        """Joint-space minimum-jerk move of the commanded configuration to ``q_target``.

        Parameters
        ----------
        q_target
            Shape (10,) in :attr:`joint_names` order, radians (clipped to the joint ranges).
        duration_s
            Move duration, seconds; default from the largest joint displacement
            and ``settings.joint_speed``.
        """
        lim = self.joint_limits()
        goal = np.clip(np.asarray(q_target, dtype=np.float64), lim[:, 0], lim[:, 1])
        start = self.commanded_positions()
        if duration_s is None:
            largest = float(np.max(np.abs(goal - start)))
            duration_s = MIN_JERK_PEAK_RATIO * largest / self.settings.joint_speed
        n = max(1, round(duration_s / self.control_dt))
        n_settle = max(0, round(self.settings.settle_s / self.control_dt))
        trace = [self.palm_position()]
        for s in np.concatenate([min_jerk_profile(n), np.ones(n_settle)]):
            self._command(start + s * (goal - start))
            self._physics()
            trace.append(self.palm_position())
        self.last_trace = np.asarray(trace)
        self._sync_ik()

    def move_to(self, goal: NDArray[np.float64], speed: float | None = None) -> TrackingReport:
        """Straight minimum-jerk palm move to ``goal`` (shape (3,), world metres)."""
        here = self.palm_position()
        goal = np.asarray(goal, dtype=np.float64)
        v = self.settings.lift_speed if speed is None else speed
        n = max(1, round(segment_duration(here, goal, v) / self.control_dt))
        path = here + min_jerk_profile(n)[:, None] * (goal - here)
        return self.follow(np.vstack([here, path]), self.control_dt)

    def lift(self, height: float | None = None) -> None:
        """Raise the palm vertically to ``height`` (default ``settings.lift_height``) if lower."""
        z = self.settings.lift_height if height is None else height
        here = self.palm_position()
        if here[2] < z - 1e-3:
            self.move_to(np.array([here[0], here[1], z]))

    def _behind_table(self) -> bool:
        """True if the palm is on the robot's side of the table's near edge."""
        return bool(self.palm_position()[0] < self.settings.table_edge_x)

    def go_home(self) -> None:
        """Move to the home pose without sweeping through the cubes or the table.

        Over the table: lift to ``lift_height``, move across at that height to
        above the home palm point, then a short joint-space move to the exact
        home configuration. From beside the body (e.g. rest): joint-space to the
        low retract pose, straight up to the high retract point behind the table
        edge, then joint-space to home.
        """
        if self._behind_table():
            if self.palm_position()[2] < self.settings.retract_low[2] + 0.05:
                self.move_joints(self._retract_low_q)
            self.move_to(np.asarray(self.settings.retract_high))
        else:
            self.lift()
            above = self._home_palm.copy()
            above[2] = max(above[2], self.settings.lift_height)
            self.move_to(above)
        self.move_joints(self._home)

    def rest(self) -> None:
        """Move to the rest pose (arm down beside the body) without touching table or cubes.

        Over the table: lift, move across to the high retract point behind the
        table edge, straight down to the low retract point, then joint-space to
        rest. Already beside the body: joint-space to rest.
        """
        if not self._behind_table():
            self.lift()
            self.move_to(np.asarray(self.settings.retract_high))
        if self.palm_position()[2] > self.settings.retract_low[2] + 0.05:
            self.move_to(np.asarray(self.settings.retract_low))
        self.move_joints(self._rest)

    def clear_view(self, camera: str) -> None:
        """Move out of ``camera``'s view of the table the quick way, to observe between steps.

        For the overhead camera the high retract point behind the table edge is
        enough (the arm then projects outside the image of the work area; the
        perceived cubes are the same as from rest): lift and move across, about
        a third of the control steps of :meth:`rest` there and of :meth:`go_home`
        back. Any other camera (the eye in the head looks down past the
        shoulder): :meth:`rest`.
        """
        if camera != "overhead":
            self.rest()
            return
        if not self._behind_table():
            self.lift()
            self.move_to(np.asarray(self.settings.retract_high))

    # ------------------------------------------------------------------ camera
    def observe(self, camera: str) -> NDArray[np.uint8]:
        """Render ``camera`` as RGB, shape (H, W, 3) uint8 (time counted in ``timings``)."""
        t0 = time.perf_counter()
        image = self.sim.render(camera)
        self.timings["render"] += time.perf_counter() - t0
        self.counts["renders"] += 1
        return image

    def camera_model(self, camera: str) -> CameraModel:
        """Intrinsics and extrinsics of ``camera``."""
        return self.sim.camera_model(camera)
