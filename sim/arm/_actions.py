"""Run a scripted push or pull on a cube of a :class:`sim.simulator.Simulator` scene.

This is the reference execution of the two primitive actions (used by the
tests, the execution benchmark and kinesthetic teaching): ground-truth cube
position in, ground-truth outcome out. The plan executor uses the learned
DMP primitives and perception instead.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from sim.arm._paths import via_point_path
from sim.arm._robot import SimRobot
from sim.arm._scripted import (
    Action,
    ContactGeometry,
    SubAction,
    retreat_vias,
    scripted_path,
)
from vsl_sp.errors import NotFoundError
from vsl_sp.execution.robot import TrackingReport
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine

UPRIGHT_COS = 0.95
"""A cube counts as upright if its local z axis is within acos(0.95) = 18 deg of world z."""


class _CubePoseLike(Protocol):
    @property
    def position(self) -> tuple[float, float, float]: ...
    @property
    def quaternion(self) -> tuple[float, float, float, float]: ...
    @property
    def zone(self) -> Zone | None: ...
    @property
    def signed_distance_m(self) -> float: ...


class ScriptedScene(Protocol):
    """What :func:`run_scripted` needs from the simulator (``sim.simulator.Simulator``)."""

    @property
    def borderline(self) -> TableLine:
        """The line (``point``, ``normal``)."""
        ...

    def cube_poses(self) -> Mapping[str, _CubePoseLike]:
        """Ground truth by cube body name."""
        ...

    def settle(self, max_steps: int = 2500) -> int:
        """Step until the cubes are still."""
        ...


@dataclass(frozen=True)
class ActionOutcome:
    """Result of one scripted action, from ground truth.

    Attributes
    ----------
    action
        ``push`` or ``pull``.
    cube
        Cube body name.
    success
        The cube ended in the target zone (far for push, near for pull), not
        straddling the line, and upright.
    start, end
        Cube centre before and after, world metres, shape (3,) as tuples.
    signed_distance_m
        Cube centre's signed distance to the line after the action (far > 0).
    upright
        Whether the cube still stands on a face.
    reach, move
        Tracking reports of the two sub-actions.
    sim_s
        Simulated seconds of reach + move + retreat.
    wall_s
        Wall-clock seconds of reach + move + retreat (no rendering, no home/rest).
    others_moved_m
        Largest displacement of any other cube, metres.
    """

    action: Action
    cube: str
    success: bool
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    signed_distance_m: float
    upright: bool
    reach: TrackingReport
    move: TrackingReport
    sim_s: float
    wall_s: float
    others_moved_m: float


def is_upright(quaternion: tuple[float, float, float, float]) -> bool:
    """True if a cube with orientation ``(w, x, y, z)`` rests on one of its faces.

    Any of the cube's three local axes may point up (a cube tipped onto a side
    face is still lying flat); returns False only for a cube balanced on an edge
    or corner, i.e. no axis within 18 degrees of vertical.
    """
    w, x, y, z = quaternion
    # Third row of the rotation matrix: world-z components of the local axes.
    row = np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
    return bool(np.max(np.abs(row)) >= UPRIGHT_COS)


def run_sub_action(
    robot: SimRobot,
    sub: SubAction,
    cube_xy: NDArray[np.float64],
    line: TableLine,
    geometry: ContactGeometry,
) -> TrackingReport:
    """Follow the scripted path of one sub-action from the current palm position."""
    path = scripted_path(sub, robot.palm_position(), cube_xy, line, robot.control_dt, geometry)
    return robot.follow(path, robot.control_dt)


def run_scripted(
    robot: SimRobot,
    sim: ScriptedScene,
    action: Action | str,
    cube: str,
    geometry: ContactGeometry | None = None,
    *,
    go_home: bool = True,
    rest: bool = False,
) -> ActionOutcome:
    """Push or pull ``cube`` with the scripted reference motion and report the outcome.

    Parameters
    ----------
    robot
        The arm (its simulator must be ``sim``).
    sim
        The simulator: ground-truth cube position and line.
    action
        ``"push"`` (near -> far) or ``"pull"`` (far -> near).
    cube
        Cube body name.
    geometry
        Contact geometry (defaults if ``None``).
    go_home
        Move to the home pose first (skipped when already there).
    rest
        Move to the rest pose afterwards.

    Raises
    ------
    NotFoundError
        If ``cube`` is not in the scene.
    """
    act = Action(action)
    geo = geometry or ContactGeometry()
    before = sim.cube_poses()
    if cube not in before:
        raise NotFoundError(f"no cube named {cube!r}; cubes: {', '.join(before)}")
    line = sim.borderline
    if go_home and float(np.max(np.abs(robot.joint_positions() - robot.home_q))) > 0.02:
        robot.go_home()
    start = np.asarray(before[cube].position, dtype=np.float64)
    wall0 = time.perf_counter()
    reach_sub, move_sub = act.sub_actions
    reach = run_sub_action(robot, reach_sub, start, line, geo)
    move = run_sub_action(robot, move_sub, start, line, geo)
    vias, speeds = retreat_vias(act, robot.palm_position(), line, geo)
    retreat = robot.follow(
        via_point_path(robot.palm_position(), vias, speeds, robot.control_dt), robot.control_dt
    )
    wall = time.perf_counter() - wall0
    if rest:
        robot.rest()
    sim.settle()
    after = sim.cube_poses()
    pose = after[cube]
    target = Zone.FAR if act is Action.PUSH else Zone.NEAR
    upright = is_upright(pose.quaternion)
    others = [
        float(np.linalg.norm(np.subtract(after[k].position, before[k].position)))
        for k in before
        if k != cube
    ]
    return ActionOutcome(
        action=act,
        cube=cube,
        success=bool(pose.zone is target and upright),
        start=(float(start[0]), float(start[1]), float(start[2])),
        end=(float(pose.position[0]), float(pose.position[1]), float(pose.position[2])),
        signed_distance_m=float(pose.signed_distance_m),
        upright=upright,
        reach=reach,
        move=move,
        sim_s=reach.duration_s + move.duration_s + retreat.duration_s,
        wall_s=wall,
        others_moved_m=max(others, default=0.0),
    )
