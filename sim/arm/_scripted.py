"""Scripted push and pull: minimum-jerk via-point reference motions from the cube pose.

The four sub-actions of the paper (Section 5.2):

* **reach-before**: from the start pose to above the robot-side (near) face of
  the cube, then down behind it to contact height;
* **move-forward**: along the line's far-pointing normal until the cube centre
  is ``zone_depth`` beyond the line's centre;
* **reach-after**: from the start pose to above the cube, over it to above its
  far face, then down to contact height;
* **move-backward**: along the normal toward the robot until the cube centre
  is ``zone_depth`` on the near side.

push = reach-before + move-forward, pull = reach-after + move-backward; a short
**retreat** (back off 1 cm, lift) follows either. Goal points are pure
functions of the cube centre, the line and :class:`ContactGeometry`, all from
:mod:`vsl_sp.execution.geometry`: the DMP primitive library computes its goals
with the same code.

Frames and units: world frame (x away from the robot, z up), metres; the table
top is ``z = table_z``. The palm point is the ``palm_contact`` site. In the home
orientation the palm faces the robot, so the knuckle bar (the site) leads when
the hand moves toward the robot (pull), and the back of the hand, about
``push_face_offset`` ahead of the site, leads when it moves away (push).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.arm._paths import via_point_path
from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import (
    ActionGoals,
    MotionSpeeds,
    PrimitiveGeometry,
    cube_position,
    move_backward_goal,
    move_forward_goal,
    reach_after_goal,
    reach_before_goal,
)
from vsl_sp.execution.primitives import ACTION_SUB_ACTIONS, SubAction
from vsl_sp.table_line import TableLine


class Action(StrEnum):
    """The two primitive actions."""

    PUSH = "push"
    PULL = "pull"

    @property
    def sub_actions(self) -> tuple[SubAction, SubAction]:
        """(reach, move) sub-actions of this action (the primitive library's)."""
        return ACTION_SUB_ACTIONS[self.value]


@dataclass(frozen=True)
class ContactGeometry(PrimitiveGeometry):
    """The library's contact geometry plus the peak speeds of the scripted segments.

    Every size, clearance and the ``contact_z`` / ``approach_z`` heights are
    those of :class:`vsl_sp.execution.geometry.PrimitiveGeometry` (the single
    source; see there, e.g. for the measured hand clearance behind
    ``hand_depth``); lengths in metres.

    Attributes
    ----------
    free_speed, contact_speed
        Peak speeds of free-space and in-contact segments, m/s (defaults those
        of :class:`vsl_sp.execution.geometry.MotionSpeeds`).
    """

    free_speed: float = MotionSpeeds.free_speed
    contact_speed: float = MotionSpeeds.contact_speed


def _at(xy: NDArray[np.float64], z: float) -> NDArray[np.float64]:
    return np.array([xy[0], xy[1], z])


def sub_action_vias(
    sub: SubAction,
    cube_xy: ArrayLike,
    line: TableLine,
    g: ContactGeometry,
    slide: ActionGoals | None = None,
) -> tuple[list[NDArray[np.float64]], list[float]]:
    """Via points (each shape (3,)) and peak speeds of one scripted sub-action.

    The reaches start wherever the palm is; the moves start at the end of their
    reach. The clearing slide's sub-actions (reach-beside: above the point
    beside the cube, then down; move-sideways: along the line) need its goals
    (``slide``, from :func:`vsl_sp.execution.refine.motion_goals`).
    Returns ``(vias, speeds)``.
    """
    c = cube_position(cube_xy)
    if sub in (SubAction.REACH_BESIDE, SubAction.MOVE_SIDEWAYS):
        if slide is None:
            raise InvalidInputError(f"{sub.value} needs the slide's goals")
        if sub is SubAction.MOVE_SIDEWAYS:
            return [slide.move_goal], [g.contact_speed]
        down = slide.reach_goal
        return [_at(down[:2], g.approach_z), down], [g.free_speed, g.free_speed]
    if sub is SubAction.REACH_BEFORE:
        down = reach_before_goal(c, line, g)
        above = _at(down[:2], g.approach_z)
        return [above, down], [g.free_speed, g.free_speed]
    if sub is SubAction.REACH_AFTER:
        down = reach_after_goal(c, line, g)
        over = _at(c, g.approach_z)
        above = _at(down[:2], g.approach_z)
        return [over, above, down], [g.free_speed, g.free_speed, g.free_speed]
    if sub is SubAction.MOVE_FORWARD:
        return [move_forward_goal(c, line, g)], [g.contact_speed]
    return [move_backward_goal(c, line, g)], [g.contact_speed]


def retreat_vias(
    action: Action, palm: ArrayLike, line: TableLine, g: ContactGeometry
) -> tuple[list[NDArray[np.float64]], list[float]]:
    """Back off ``retreat`` from the cube, then lift to approach height."""
    u = np.asarray(line.normal)
    p = np.asarray(palm, dtype=np.float64)
    sign = -1.0 if action is Action.PUSH else 1.0
    back = _at(p[:2] + sign * g.retreat * u, p[2])
    up = _at(back[:2], g.approach_z)
    return [back, up], [g.contact_speed, g.free_speed]


def scripted_path(
    sub: SubAction,
    start: ArrayLike,
    cube_xy: ArrayLike,
    line: TableLine,
    dt: float,
    g: ContactGeometry | None = None,
) -> NDArray[np.float64]:
    """The scripted minimum-jerk palm trajectory of one sub-action, shape (T, 3).

    Parameters
    ----------
    sub
        Which sub-action.
    start
        Palm position it starts from, shape (3,), world metres.
    cube_xy
        Cube centre, shape (2,) or (3,), world metres.
    line
        The borderline.
    dt
        Sample period, seconds.
    g
        Contact geometry (defaults if ``None``).
    """
    geo = g or ContactGeometry()
    vias, speeds = sub_action_vias(sub, cube_xy, line, geo)
    return via_point_path(np.asarray(start, dtype=np.float64), vias, speeds, dt)
