"""Where the hand meets a cube: the borderline, the hand's sizes and speeds, push/pull goals.

Pure functions over numpy arrays and frozen dataclasses; the single source of
the contact geometry for the primitive library (:mod:`vsl_sp.execution.primitives`)
and for the simulator's scripted reference motions (``sim.arm``, which imports it).

Goals from the perceived cube
-----------------------------
With ``n`` the borderline's unit normal pointing far and ``c`` the perceived
cube centre (table plane):

* reach-before ends with the hand's leading surface ``standoff`` before the
  near face at contact height; move-forward then pushes along ``+n`` until the
  cube centre lies ``zone_depth`` past the line's centre, clearly inside the
  far zone;
* reach-after ends ``standoff`` beyond the far face at contact height, having
  passed over the cube (trajectories taking the hand within ``min_clearance``
  of the cube top are refused); move-backward drags along ``-n`` until the
  centre is ``zone_depth`` on the near side;
* a short retreat (back off the face, then up to approach height) ends every
  action so the return to rest cannot touch the cube
  (:class:`~vsl_sp.execution.primitives.PrimitiveLibrary`).

``h`` is half the cube size; the palm point is offset from the hand's leading
surface by ``push_face_offset`` / ``pull_face_offset`` (see
:class:`PrimitiveGeometry`, whose defaults describe the simulated hand). Heights
are world ``z`` with the table at ``table_z``; positions are world metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vsl_sp.errors import InvalidInputError, NotFoundError
from vsl_sp.table_line import signed_distance as _line_distance

FloatArray = NDArray[np.float64]

_SIGN = {"push": 1.0, "pull": -1.0}
"""Direction of each action along the borderline's far normal."""


@runtime_checkable
class LineLike(Protocol):
    """What execution reads of the borderline: the shape of :class:`vsl_sp.table_line.TableLine`."""

    @property
    def point(self) -> tuple[float, float]:
        """A point of the line's centre, world ``(x, y)`` metres."""
        ...

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal pointing to the far side, world ``(x, y)``."""
        ...


@dataclass(frozen=True)
class PrimitiveGeometry:
    """How the hand meets a cube (world metres); defaults match the simulated hand.

    The palm point is the robot's palm contact point (``Robot.palm_position``).
    Moving away from the robot (push) the back of the hand leads,
    ``push_face_offset`` ahead of the palm point; moving toward it (pull) the
    palm point itself leads (``pull_face_offset``).

    Attributes
    ----------
    cube_half
        Half the cube edge length.
    table_z
        Height of the table top.
    push_face_offset, pull_face_offset
        Horizontal distance from the palm point to the leading surface of the
        hand when pushing / pulling.
    standoff
        Gap between the leading surface and the cube face where a reach comes down.
    hand_depth
        Nominal height of the palm point above the lowest point of the hand.
        Conservative: with the orientation preference of the simulated arm's IK
        the hand is more upright than assumed and, measured over 16 moves, its
        lowest point stays 1.6-2.8 cm above the table while the palm point is at
        ``contact_z`` (3.9 cm); the knuckle bar then meets the cube face 1.1 cm
        below the cube's top edge, which worked in every benchmarked push and pull.
    contact_clearance
        Height of the hand's lowest point above the table while in contact.
    approach_clearance
        Height of the hand's lowest point above the cube top when passing over it.
    min_clearance
        Least accepted height of the hand's lowest point above the cube top while
        the hand is over the cube: trajectories that go lower are refused.
    hand_half_width
        Half width of the hand across the direction of motion (for that check).
    zone_depth
        Signed distance from the line's centre the move leaves the cube centre at
        (inside the target zone, clear of the line).
    min_travel
        Shortest cube displacement of a move.
    retreat
        Back-off distance after the move, before lifting to approach height.
    """

    cube_half: float = 0.025
    table_z: float = 0.0
    push_face_offset: float = 0.05
    pull_face_offset: float = 0.0
    standoff: float = 0.02
    hand_depth: float = 0.035
    contact_clearance: float = 0.004
    approach_clearance: float = 0.045
    min_clearance: float = 0.01
    hand_half_width: float = 0.036
    zone_depth: float = 0.065
    min_travel: float = 0.02
    retreat: float = 0.01

    @property
    def contact_z(self) -> float:
        """Palm point height while in contact."""
        return self.table_z + self.contact_clearance + self.hand_depth

    @property
    def approach_z(self) -> float:
        """Palm point height when passing above a cube."""
        return self.table_z + 2.0 * self.cube_half + self.approach_clearance + self.hand_depth


@dataclass(frozen=True)
class MotionSpeeds:
    """Peak Cartesian speeds (m/s) and the shortest sub-action duration (s)."""

    free_speed: float = 0.25
    contact_speed: float = 0.08
    min_duration: float = 0.3


@dataclass(frozen=True)
class ActionGoals:
    """Where one push or pull goes, computed from the perceived cube.

    Attributes
    ----------
    action
        ``"push"`` or ``"pull"``.
    direction
        Unit horizontal direction of the move, world xy, shape (2,).
    reach_goal
        End of the reach (start of the move), world, shape (3,).
    move_goal
        End of the move, world, shape (3,).
    cube_start, cube_target
        Cube centre before and (planned) after, world xy, shape (2,).
    """

    action: str
    direction: FloatArray
    reach_goal: FloatArray
    move_goal: FloatArray
    cube_start: FloatArray
    cube_target: FloatArray


# ------------------------------------------------------------------ pure geometry
def task_frame(start: FloatArray, goal: FloatArray, fallback: ArrayLike) -> FloatArray:
    """Rotation whose columns are the task-frame axes in world coordinates, shape (3, 3).

    Axis 1 is the horizontal direction from ``start`` to ``goal`` (``fallback``,
    a world xy direction, when they are less than 1 mm apart horizontally);
    axis 2 is horizontal to its left; axis 3 is world ``z``.
    """
    d = np.asarray(goal, dtype=np.float64)[:2] - np.asarray(start, dtype=np.float64)[:2]
    norm = float(np.hypot(d[0], d[1]))
    if norm < 1e-3:
        d = np.asarray(fallback, dtype=np.float64)[:2]
        norm = float(np.hypot(d[0], d[1]))
    e1 = np.array([d[0] / norm, d[1] / norm, 0.0])
    e2 = np.array([-e1[1], e1[0], 0.0])
    return np.stack([e1, e2, np.array([0.0, 0.0, 1.0])], axis=1)


def unit2(v: ArrayLike, name: str) -> FloatArray:
    """``v`` as a unit 2-vector, shape (2,).

    Raises
    ------
    InvalidInputError
        When ``v`` is not a finite non-zero 2-vector (``name`` says which).
    """
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (2,) or not np.all(np.isfinite(a)) or float(np.hypot(*a)) < 1e-9:
        raise InvalidInputError(f"{name} must be a finite non-zero 2-vector, got {v!r}")
    out: FloatArray = a / float(np.hypot(*a))
    return out


def cube_position(cube_xy: ArrayLike) -> FloatArray:
    """A cube centre as world ``(x, y)`` metres, shape (2,), from shape (2,) or (3,).

    Raises
    ------
    InvalidInputError
        When it has fewer than two values or ``x``/``y`` is not finite.
    """
    c = np.asarray(cube_xy, dtype=np.float64).reshape(-1)
    if c.shape[0] < 2 or not np.isfinite(c[:2]).all():
        raise InvalidInputError(f"cube position must be finite (x, y[, z]), got {cube_xy!r}")
    out: FloatArray = c[:2]
    return out


def signed_distance(xy: FloatArray, point: ArrayLike, normal: FloatArray) -> float:
    """Signed distance of ``xy`` (shape (2,)) to the line through ``point`` with unit
    ``normal`` (shape (2,)), positive on the far side, metres."""
    return float(_line_distance(xy, point, normal))


def reach_goal(
    cube_xy: FloatArray, direction: FloatArray, lead: float, geometry: PrimitiveGeometry
) -> FloatArray:
    """Palm point where a reach comes down before a move along ``direction``, shape (3,).

    The hand's leading surface (``lead`` ahead of the palm point) is ``standoff``
    before the cube face that the move will push; the height is ``contact_z``.

    Parameters
    ----------
    cube_xy
        Cube centre, world xy metres, shape (2,).
    direction
        Unit horizontal direction of the following move, world xy, shape (2,).
    lead
        ``push_face_offset`` or ``pull_face_offset`` of ``geometry``.
    geometry
        Sizes.
    """
    g = geometry
    xy = cube_xy - direction * (g.cube_half + g.standoff + lead)
    return np.array([xy[0], xy[1], g.contact_z])


def move_goal(
    cube_target: FloatArray, direction: FloatArray, lead: float, geometry: PrimitiveGeometry
) -> FloatArray:
    """Palm point at the end of a move along ``direction`` leaving the cube at ``cube_target``.

    The leading surface touches the cube face; height ``contact_z``; shape (3,),
    world metres (arguments as in :func:`reach_goal`).
    """
    g = geometry
    xy = cube_target - direction * (g.cube_half + lead)
    return np.array([xy[0], xy[1], g.contact_z])


def reach_before_goal(
    cube_xy: ArrayLike, line: LineLike, geometry: PrimitiveGeometry
) -> FloatArray:
    """Palm point behind the cube's near face at contact height, shape (3,).

    ``line.normal`` must already be a unit vector (as a :class:`~vsl_sp.table_line.TableLine`'s is).
    """
    n = np.asarray(line.normal)
    return reach_goal(cube_position(cube_xy), n, geometry.push_face_offset, geometry)


def reach_after_goal(cube_xy: ArrayLike, line: LineLike, geometry: PrimitiveGeometry) -> FloatArray:
    """Palm point beyond the cube's far face at contact height, shape (3,).

    ``line.normal`` must already be a unit vector.
    """
    n = np.asarray(line.normal)
    return reach_goal(cube_position(cube_xy), -n, geometry.pull_face_offset, geometry)


def move_forward_goal(
    cube_xy: ArrayLike, line: LineLike, geometry: PrimitiveGeometry
) -> FloatArray:
    """Palm point at the end of move-forward: cube centre ``zone_depth`` beyond the line.

    Unlike :func:`action_goals` the travel is not bounded below by ``min_travel``
    (a cube already deeper in the far zone is pushed back toward it). Unit
    ``line.normal``; shape (3,), world metres.
    """
    n = np.asarray(line.normal)
    c = cube_position(cube_xy)
    travel = geometry.zone_depth - signed_distance(c, line.point, n)
    return move_goal(c + travel * n, n, geometry.push_face_offset, geometry)


def move_backward_goal(
    cube_xy: ArrayLike, line: LineLike, geometry: PrimitiveGeometry
) -> FloatArray:
    """Palm point at the end of move-backward: cube centre ``zone_depth`` on the near side.

    As :func:`move_forward_goal`, toward the robot.
    """
    n = np.asarray(line.normal)
    c = cube_position(cube_xy)
    travel = geometry.zone_depth + signed_distance(c, line.point, n)
    return move_goal(c - travel * n, -n, geometry.pull_face_offset, geometry)


def action_goals(
    action: str, cube_xy: ArrayLike, line: LineLike, geometry: PrimitiveGeometry
) -> ActionGoals:
    """Reach and move goals of ``action`` on the cube at ``cube_xy`` (module docstring).

    Raises
    ------
    NotFoundError
        For an action other than push or pull.
    InvalidInputError
        For a non-finite cube position or a degenerate line normal.
    """
    if action not in _SIGN:
        raise NotFoundError(f"no primitive for action {action!r}; known: {sorted(_SIGN)}")
    c = cube_position(cube_xy)
    n = unit2(line.normal, "borderline normal")
    sign = _SIGN[action]
    u = sign * n  # direction of the move
    d0 = signed_distance(c, line.point, n)
    travel = max(geometry.zone_depth - sign * d0, geometry.min_travel)
    target = c + travel * u
    lead = geometry.push_face_offset if action == "push" else geometry.pull_face_offset
    return ActionGoals(
        action=action,
        direction=u,
        reach_goal=reach_goal(c, u, lead, geometry),
        move_goal=move_goal(target, u, lead, geometry),
        cube_start=c,
        cube_target=target,
    )


def clearance_violation(
    positions: FloatArray,
    cube_xy: FloatArray,
    normal: FloatArray,
    geometry: PrimitiveGeometry,
    min_height: float,
) -> float:
    """How far below ``min_height`` the palm point gets while the hand is over the cube.

    The hand spans ``[a - pull_face_offset, a + push_face_offset]`` along the
    far normal around the palm point's coordinate ``a`` (relative to the cube
    centre) and ``hand_half_width`` across; it is over the cube when that span,
    widened by half the standoff, overlaps the cube's footprint (any yaw:
    half-diagonal across). Reach goals, a full standoff from the face, are outside.

    Parameters
    ----------
    positions
        Palm trajectory, shape (T, 3), world metres.
    cube_xy
        Cube centre, shape (2,).
    normal
        Unit far normal of the borderline, shape (2,).
    geometry
        Sizes.
    min_height
        Required palm point height (world z) while over the cube.

    Returns
    -------
    float
        Largest shortfall in metres (0 when the trajectory clears the cube).
    """
    g = geometry
    h = g.cube_half
    m = g.standoff / 2.0
    rel = positions[:, :2] - cube_xy[None, :]
    along = rel @ normal
    lateral = rel @ np.array([-normal[1], normal[0]])
    inside = (
        (along >= -h - g.push_face_offset - m)
        & (along <= h + g.pull_face_offset + m)
        & (np.abs(lateral) <= h * math.sqrt(2.0) + g.hand_half_width)
    )
    if not inside.any():
        return 0.0
    return float(max(0.0, min_height - float(positions[inside, 2].min())))


__all__ = [
    "ActionGoals",
    "LineLike",
    "MotionSpeeds",
    "PrimitiveGeometry",
    "action_goals",
    "clearance_violation",
    "cube_position",
    "move_backward_goal",
    "move_forward_goal",
    "move_goal",
    "reach_after_goal",
    "reach_before_goal",
    "reach_goal",
    "signed_distance",
    "task_frame",
    "unit2",
]
