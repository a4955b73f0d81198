"""The MuJoCo table-top world: build a scene from a spec, step it, render it, read ground truth.

>>> from sim import Simulator, SceneSpec, ObjectSpec
>>> from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine
>>> with Simulator(SceneSpec((ObjectSpec("red", Zone.NEAR), ObjectSpec("blue", Zone.FAR)))) as s:
...     img = s.observe("overhead")          # (480, 640, 3) uint8, arm at rest
...     poses = s.cube_poses()               # ground truth by body name

Frames: world x forward (away from the robot), y left, z up, metres; table top
at z = 0. Cube bodies are ``cube_<colour>`` / ``cube_<colour>_<k>`` with geoms
``<body>_geom`` and free joints ``<body>_joint``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import TracebackType
from typing import Final

import mujoco
import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import NotFoundError, SceneError
from vsl_sp.perception.camera import BUILTIN_CAMERAS, CameraModel
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine

from . import render
from .builder import SCENE_XML, build_spec, yaw_quat
from .scene import (
    STRADDLE_MARGIN_M,
    TABLE_Z,
    SceneSpec,
    place_objects,
)

__all__ = [
    "ARM_JOINTS",
    "CAMERAS",
    "IMAGE_HEIGHT",
    "IMAGE_WIDTH",
    "ROBOT_JOINTS",
    "SCENE_XML",
    "TORSO_JOINTS",
    "CubePose",
    "Simulator",
    "build_spec",
]

TORSO_JOINTS: Final = ("torso_pitch", "torso_roll", "torso_yaw")
ARM_JOINTS: Final = (
    "r_shoulder_pitch",
    "r_shoulder_roll",
    "r_shoulder_yaw",
    "r_elbow",
    "r_wrist_prosup",
    "r_wrist_pitch",
    "r_wrist_yaw",
)
ROBOT_JOINTS: Final = TORSO_JOINTS + ARM_JOINTS
"""Actuated joints; actuator of joint ``j`` is ``act_<j>``."""
CAMERAS: Final = BUILTIN_CAMERAS
IMAGE_WIDTH: Final = 640
IMAGE_HEIGHT: Final = 480

_REST_TOL_RAD = 0.03
_PALM_SITE = "palm_contact"
_LIFT_TO_M = 0.22
_LIFT_SPEED_M_S = 0.3
_TABLE_FRONT_X = -0.06
_RETRACT_QPOS: Final = {
    "torso_pitch": 0.0,
    "torso_roll": 0.0,
    "torso_yaw": 0.0,
    "r_shoulder_pitch": 0.0,
    "r_shoulder_roll": 1.4,
    "r_shoulder_yaw": 0.0,
    "r_elbow": 0.1,
    "r_wrist_prosup": 0.0,
    "r_wrist_pitch": 0.0,
    "r_wrist_yaw": 0.0,
}
"""Arm raised sideways: the waypoint between any pose over the table and rest."""
_REST_SPEED_RAD_S = 1.5
_STILL_LIN_M_S = 1e-3
_STILL_ANG_RAD_S = 1e-2
_STILL_STEPS = 10
_OVERHEAD_BYTES = 1 << 20
"""Allowance for the MjSpec and Python objects of one simulator (measured: ~2 MB RSS a scene)."""


@dataclass(frozen=True)
class CubePose:
    """Ground-truth pose of one cube.

    Attributes
    ----------
    name
        Body name, e.g. ``cube_red_2``.
    color
        Palette colour name.
    position
        Centre in world coordinates, shape (3,), metres.
    quaternion
        Orientation ``(w, x, y, z)``, shape (4,).
    zone
        ``near``/``far``, or ``None`` when the centre is within the straddle margin
        of the line.
    signed_distance_m
        Signed distance of the centre to the line's centre, positive = far, metres.
    """

    name: str
    color: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    zone: Zone | None
    signed_distance_m: float

    @property
    def yaw(self) -> float:
        """Rotation about world z, radians (valid while the cube lies flat)."""
        w, x, y, z = self.quaternion
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    @property
    def xy(self) -> tuple[float, float]:
        """Centre on the table plane, world metres."""
        return (self.position[0], self.position[1])


class Simulator:
    """A built scene: MuJoCo model and data, cameras, ground truth.

    Parameters
    ----------
    scene
        What to build (cubes, seed, line offset/tilt, light scale).
    straddle_margin
        Ground-truth straddle margin for :meth:`cube_poses`, metres.

    Attributes
    ----------
    scene
        The spec it was built from.
    spec
        The compiled ``mujoco.MjSpec``.
    model, data
        MuJoCo model and data.
    cube_names
        Cube body names in spec order.
    colors
        Cube body name -> colour name.
    placed
        Initial placement of every cube.
    borderline
        The line's geometry.
    """

    def __init__(self, scene: SceneSpec, *, straddle_margin: float = STRADDLE_MARGIN_M) -> None:
        self.scene = scene
        self.straddle_margin = float(straddle_margin)
        self.placed = place_objects(scene)
        self.spec = build_spec(scene, self.placed)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.borderline: TableLine = scene.borderline
        self.cube_names: tuple[str, ...] = tuple(c.name for c in self.placed)
        self.colors: dict[str, str] = {c.name: c.color for c in self.placed}
        m = self.model
        self._jid = {j: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ROBOT_JOINTS}
        self._aid = {
            j: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"act_{j}") for j in ROBOT_JOINTS
        }
        self._robot_qadr = np.array([m.jnt_qposadr[self._jid[j]] for j in ROBOT_JOINTS])
        self._robot_dadr = np.array([m.jnt_dofadr[self._jid[j]] for j in ROBOT_JOINTS])
        self._robot_act = np.array([self._aid[j] for j in ROBOT_JOINTS])
        self._cube_qadr: dict[str, int] = {}
        self._cube_dadr: dict[str, int] = {}
        for n in self.cube_names:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{n}_joint")
            self._cube_qadr[n] = int(m.jnt_qposadr[jid])
            self._cube_dadr[n] = int(m.jnt_dofadr[jid])
        self._cube_dofs = np.array(
            [self._cube_dadr[n] + k for n in self.cube_names for k in range(6)], dtype=int
        )
        rest_key = m.key("rest")
        self.rest_qpos: dict[str, float] = {
            j: float(rest_key.qpos[a]) for j, a in zip(ROBOT_JOINTS, self._robot_qadr, strict=True)
        }
        self._light_diffuse0 = m.light_diffuse.copy()
        self._light_specular0 = m.light_specular.copy()
        self._head_ambient0 = m.vis.headlight.ambient.copy()
        self._head_diffuse0 = m.vis.headlight.diffuse.copy()
        self.light_scale = 1.0
        self._vis_scene: mujoco.MjvScene | None = None  # what to draw; the GL side is shared

        mujoco.mj_resetDataKeyframe(m, self.data, rest_key.id)
        mujoco.mj_forward(m, self.data)
        self.set_light_scale(scene.light_scale)
        self.settle()

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Release what rendering holds for this world (the model and data stay usable).

        The GL context is shared by every simulator of the process
        (:mod:`sim.render`); this drops the simulator's own draw list.
        """
        if self._vis_scene is not None:
            self._vis_scene = None
            render.forget(self.model)

    def memory_bytes(self) -> int:
        """What this world holds in memory, bytes (an estimate for memory budgets).

        The model and data buffers, the arena's peak use so far, the draw list
        if it has rendered, and a fixed allowance for the compiled spec and the
        Python objects. The GL context is shared (:mod:`sim.render`) and not counted.
        """
        total = int(self.model.nbuffer) + int(self.data.nbuffer) + int(self.data.maxuse_arena)
        if self._vis_scene is not None:
            total += render.scene_bytes(self._vis_scene)
        return total + _OVERHEAD_BYTES

    def __enter__(self) -> Simulator:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -------------------------------------------------------------------- physics
    @property
    def timestep(self) -> float:
        """Physics step, seconds."""
        return float(self.model.opt.timestep)

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps (actuator targets unchanged)."""
        for _ in range(int(n)):
            mujoco.mj_step(self.model, self.data)

    def cubes_still(self) -> bool:
        """True if every cube moves slower than 1 mm/s and 0.01 rad/s."""
        if not self.cube_names:
            return True
        v = self.data.qvel[self._cube_dofs].reshape(-1, 6)
        return bool(
            np.all(np.abs(v[:, :3]) < _STILL_LIN_M_S)
            and np.all(np.abs(v[:, 3:]) < _STILL_ANG_RAD_S)
        )

    def settle(self, max_steps: int = 2500) -> int:
        """Step until the cubes have been still for 10 consecutive steps.

        Returns
        -------
        Number of steps taken (``max_steps`` if they never came to rest).
        """
        still = 0
        for k in range(int(max_steps)):
            mujoco.mj_step(self.model, self.data)
            still = still + 1 if self.cubes_still() else 0
            if still >= _STILL_STEPS:
                mujoco.mj_forward(self.model, self.data)
                return k + 1
        mujoco.mj_forward(self.model, self.data)
        return int(max_steps)

    # ------------------------------------------------------------------------ arm
    def joint_qpos(self, name: str) -> float:
        """Current position of a robot (or any 1-dof) joint, radians."""
        jid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise NotFoundError(f"no joint named {name!r}; robot joints: {', '.join(ROBOT_JOINTS)}")
        return float(self.data.qpos[self.model.jnt_qposadr[jid]])

    def robot_qpos(self) -> dict[str, float]:
        """Current position of every actuated robot joint, radians."""
        return {
            j: float(self.data.qpos[a]) for j, a in zip(ROBOT_JOINTS, self._robot_qadr, strict=True)
        }

    def set_arm_pose(self, qpos: Mapping[str, float]) -> None:
        """Teleport robot joints to ``qpos`` (radians by joint name) and hold them there.

        Sets the joints' positions and their actuators' targets, zeroes their
        velocities and recomputes kinematics. Joints not named keep their state.
        """
        for j, q in qpos.items():
            if j not in self._jid:
                raise NotFoundError(
                    f"no actuated robot joint named {j!r}; robot joints: {', '.join(ROBOT_JOINTS)}"
                )
            a = self._robot_qadr[ROBOT_JOINTS.index(j)]
            self.data.qpos[a] = q
            self.data.qvel[self._robot_dadr[ROBOT_JOINTS.index(j)]] = 0.0
            self.data.ctrl[self._aid[j]] = q
        mujoco.mj_forward(self.model, self.data)

    def arm_at_rest(self, tol: float = _REST_TOL_RAD) -> bool:
        """True if every robot joint is within ``tol`` rad of the rest pose."""
        q = self.data.qpos[self._robot_qadr]
        rest = np.array([self.rest_qpos[j] for j in ROBOT_JOINTS])
        return bool(np.all(np.abs(q - rest) < tol))

    def rest_arm(self, max_steps: int = 3000) -> None:
        """Drive the robot to its rest pose (clear of cubes and camera views) and settle.

        Three stages, all tracked by the position actuators with physics running:

        1. if the palm is over the table and lower than 0.22 m, lift it straight
           up to 0.22 m (a Cartesian line, damped least-squares IK of the arm
           joints);
        2. move in joint space to a retract pose with the arm raised sideways:
           first torso upright and shoulder roll to 1.4 rad (the elbow as it
           was), then the other arm joints (elbow nearly straight);
        3. lower the arm sideways in joint space to the rest pose; the arm sweeps
           a plane behind the table's front edge, so it never touches the table.

        Joint-space segments run at up to 1.5 rad/s. The robot is then held until
        every joint is within 0.03 rad of the rest pose. Checked from 48 random
        collision-free IK poses with the palm 3-12 cm above the reachable area:
        no robot contact with the table or cubes on the way.

        Raises
        ------
        SceneError
            If the arm did not get there (blocked).
        """
        if self.arm_at_rest():
            return
        mujoco.mj_forward(self.model, self.data)
        p = self.palm_position()
        if p[0] > _TABLE_FRONT_X - 0.03 and p[2] < _LIFT_TO_M:  # over the table: lift first
            self._palm_line(np.array([p[0], p[1], _LIFT_TO_M]))
        q_now = self.data.qpos[self._robot_qadr].copy()
        retract = np.array([_RETRACT_QPOS.get(j, self.rest_qpos[j]) for j in ROBOT_JOINTS])
        rest = np.array([self.rest_qpos[j] for j in ROBOT_JOINTS])
        abducted = q_now.copy()  # first raise the arm sideways, elbow still as it was
        for j in ("torso_pitch", "torso_roll", "torso_yaw", "r_shoulder_roll"):
            abducted[ROBOT_JOINTS.index(j)] = retract[ROBOT_JOINTS.index(j)]
        self._joint_move(q_now, abducted)
        self._joint_move(abducted, retract)
        self._joint_move(retract, rest)
        for _ in range(int(max_steps)):
            if self.arm_at_rest() and np.all(np.abs(self.data.qvel[self._robot_dadr]) < 0.05):
                break
            mujoco.mj_step(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        if not self.arm_at_rest(tol=2 * _REST_TOL_RAD):
            raise SceneError(
                "the arm did not reach its rest pose (blocked?): "
                + ", ".join(f"{j}={v:.2f}" for j, v in self.robot_qpos().items())
            )

    def palm_position(self) -> NDArray[np.float64]:
        """Current ``palm_contact`` site position, shape (3,), world metres."""
        return np.array(self.data.site(_PALM_SITE).xpos, dtype=np.float64)

    def _joint_move(self, q0: NDArray[np.float64], q1: NDArray[np.float64]) -> None:
        """Ramp the actuator targets linearly from ``q0`` to ``q1`` at <= 1.5 rad/s."""
        n = max(1, math.ceil(float(np.max(np.abs(q1 - q0))) / _REST_SPEED_RAD_S / self.timestep))
        for k in range(1, n + 1):
            self.data.ctrl[self._robot_act] = q0 + (q1 - q0) * (k / n)
            mujoco.mj_step(self.model, self.data)

    def _palm_line(self, goal_pos: NDArray[np.float64]) -> None:
        """Move the palm along a straight line to ``goal_pos`` (world m), arm joints only."""
        mujoco.mj_forward(self.model, self.data)
        p0 = self.palm_position()
        m = self.model
        scratch = mujoco.MjData(m)
        scratch.qpos[:] = self.data.qpos
        site = m.site(_PALM_SITE).id
        arm = np.array([ROBOT_JOINTS.index(j) for j in ARM_JOINTS])
        qadr, dadr = self._robot_qadr[arm], self._robot_dadr[arm]
        lo = m.jnt_range[[self._jid[j] for j in ARM_JOINTS], 0]
        hi = m.jnt_range[[self._jid[j] for j in ARM_JOINTS], 1]
        jp = np.zeros((3, m.nv))
        dist = float(np.linalg.norm(goal_pos - p0))
        n = max(2, math.ceil(dist / _LIFT_SPEED_M_S / self.timestep))
        ctrl = self.data.ctrl[self._robot_act].copy()
        for k in range(1, n + 1):
            s = k / n
            goal = p0 + (goal_pos - p0) * (s * s * (3.0 - 2.0 * s))
            for _ in range(3):
                mujoco.mj_kinematics(m, scratch)
                mujoco.mj_comPos(m, scratch)
                mujoco.mj_jacSite(m, scratch, jp, None, site)
                e = goal - scratch.site_xpos[site]
                J = jp[:, dadr]
                dq = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), e)
                scratch.qpos[qadr] = np.clip(scratch.qpos[qadr] + dq, lo, hi)
            ctrl[arm] = scratch.qpos[qadr]
            self.data.ctrl[self._robot_act] = ctrl
            mujoco.mj_step(m, self.data)

    # -------------------------------------------------------------------- lights
    def set_light_scale(self, scale: float) -> None:
        """Scale every light (and the headlight) by ``scale`` relative to the MJCF values."""
        if not scale > 0.0 or not math.isfinite(scale):
            raise SceneError(f"light scale must be a positive number, got {scale}")
        m = self.model
        m.light_diffuse[:] = np.clip(self._light_diffuse0 * scale, 0.0, 1.0)
        m.light_specular[:] = np.clip(self._light_specular0 * scale, 0.0, 1.0)
        m.vis.headlight.ambient[:] = np.clip(self._head_ambient0 * scale, 0.0, 1.0)
        m.vis.headlight.diffuse[:] = np.clip(self._head_diffuse0 * scale, 0.0, 1.0)
        self.light_scale = float(scale)

    # ------------------------------------------------------------------ cameras
    def _camera_id(self, camera: str) -> int:
        cid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cid < 0:
            raise NotFoundError(f"no camera named {camera!r}; cameras: {', '.join(CAMERAS)}")
        return int(cid)

    def render(self, camera: str = "overhead") -> NDArray[np.uint8]:
        """Render ``camera`` as RGB, shape (480, 640, 3), uint8 (a fresh array)."""
        cid = self._camera_id(camera)
        if self._vis_scene is None:
            self._vis_scene = render.make_scene(self.model)
        mujoco.mj_forward(self.model, self.data)
        return render.render_rgb(
            self.model, self.data, self._vis_scene, cid, IMAGE_HEIGHT, IMAGE_WIDTH
        )

    def observe(self, camera: str = "overhead") -> NDArray[np.uint8]:
        """Rest the arm if it is not at rest, let the cubes settle, then render ``camera``."""
        if not self.arm_at_rest():
            self.rest_arm()
        self.settle()
        return self.render(camera)

    def camera_model(self, camera: str = "overhead") -> CameraModel:
        """Intrinsics and extrinsics of ``camera`` in the current state."""
        cid = self._camera_id(camera)
        mujoco.mj_forward(self.model, self.data)
        pos = self.data.cam_xpos[cid]
        xm = self.data.cam_xmat[cid].reshape(3, 3)
        return CameraModel(
            name=camera,
            width=IMAGE_WIDTH,
            height=IMAGE_HEIGHT,
            fovy_deg=float(self.model.cam_fovy[cid]),
            pos=(float(pos[0]), float(pos[1]), float(pos[2])),
            xmat=(
                (float(xm[0, 0]), float(xm[0, 1]), float(xm[0, 2])),
                (float(xm[1, 0]), float(xm[1, 1]), float(xm[1, 2])),
                (float(xm[2, 0]), float(xm[2, 1]), float(xm[2, 2])),
            ),
            table_z=TABLE_Z,
        )

    # -------------------------------------------------------------- ground truth
    def cube_poses(self) -> dict[str, CubePose]:
        """Ground-truth pose and zone of every cube, by body name (spec order)."""
        out = {}
        for n in self.cube_names:
            a = self._cube_qadr[n]
            p = self.data.qpos[a : a + 3]
            q = self.data.qpos[a + 3 : a + 7]
            q = q / np.linalg.norm(q)
            d = float(self.borderline.signed_distance(p[:2]))
            zone = None if abs(d) < self.straddle_margin else (Zone.FAR if d > 0 else Zone.NEAR)
            out[n] = CubePose(
                name=n,
                color=self.colors[n],
                position=(float(p[0]), float(p[1]), float(p[2])),
                quaternion=(float(q[0]), float(q[1]), float(q[2]), float(q[3])),
                zone=zone,
                signed_distance_m=d,
            )
        return out

    def zone_of(self, xy: NDArray[np.float64] | tuple[float, float]) -> Zone | None:
        """Ground-truth zone of a table point (``None`` within the straddle margin)."""
        return self.borderline.zone_of(xy, self.straddle_margin)

    def set_cube_pose(
        self,
        name: str,
        position: NDArray[np.float64] | tuple[float, float, float],
        yaw: float = 0.0,
    ) -> None:
        """Teleport cube ``name`` (world metres, yaw radians) with zero velocity."""
        if name not in self._cube_qadr:
            raise NotFoundError(f"no cube named {name!r}; cubes: {', '.join(self.cube_names)}")
        a, v = self._cube_qadr[name], self._cube_dadr[name]
        self.data.qpos[a : a + 3] = np.asarray(position, dtype=np.float64)
        self.data.qpos[a + 3 : a + 7] = yaw_quat(yaw)
        self.data.qvel[v : v + 6] = 0.0

    def set_cube_quat(self, name: str, quaternion: NDArray[np.float64]) -> None:
        """Set cube ``name``'s orientation ``(w, x, y, z)`` without changing its position."""
        if name not in self._cube_qadr:
            raise NotFoundError(f"no cube named {name!r}; cubes: {', '.join(self.cube_names)}")
        a = self._cube_qadr[name]
        q = np.asarray(quaternion, dtype=np.float64)
        self.data.qpos[a + 3 : a + 7] = q / np.linalg.norm(q)
