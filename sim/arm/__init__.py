"""The simulated arm: differential IK, ``SimRobot``, scripted push and pull.

* :class:`SimRobot` implements :class:`vsl_sp.execution.robot.Robot` on
  ``sim.simulator.Simulator`` (mink differential IK at 100 Hz, position
  actuators, 2 ms physics).
* :func:`scripted_path` and the ``*_goal`` functions give the scripted
  minimum-jerk reference motions of the four sub-actions (reach-before,
  move-forward, reach-after, move-backward) from a cube position and the line.
"""

from sim.arm._actions import ActionOutcome, is_upright, run_scripted, run_sub_action
from sim.arm._config import (
    HOME_POSE,
    PALM_SITE,
    REST_POSE,
    RETRACT_LOW_POSE,
    ArmSettings,
    SimulatorLike,
)
from sim.arm._corridor import corridor_geometry, refiner, workspace
from sim.arm._ik import IKSettings, PalmIK, box_qp, palm_toward_robot
from sim.arm._landing import LANDING, measure_landing
from sim.arm._paths import min_jerk_profile, min_jerk_segment, segment_duration, via_point_path
from sim.arm._robot import SimRobot, kinematic_model, resample
from sim.arm._scripted import (
    Action,
    ContactGeometry,
    SubAction,
    move_backward_goal,
    move_forward_goal,
    reach_after_goal,
    reach_before_goal,
    retreat_vias,
    scripted_path,
    sub_action_vias,
)
from sim.simulator import ARM_JOINTS, TORSO_JOINTS

__all__ = [
    "ARM_JOINTS",
    "HOME_POSE",
    "LANDING",
    "PALM_SITE",
    "REST_POSE",
    "RETRACT_LOW_POSE",
    "TORSO_JOINTS",
    "Action",
    "ActionOutcome",
    "ArmSettings",
    "ContactGeometry",
    "IKSettings",
    "PalmIK",
    "SimRobot",
    "SimulatorLike",
    "SubAction",
    "box_qp",
    "corridor_geometry",
    "is_upright",
    "kinematic_model",
    "measure_landing",
    "min_jerk_profile",
    "min_jerk_segment",
    "move_backward_goal",
    "move_forward_goal",
    "palm_toward_robot",
    "reach_after_goal",
    "reach_before_goal",
    "refiner",
    "resample",
    "retreat_vias",
    "run_scripted",
    "run_sub_action",
    "scripted_path",
    "segment_duration",
    "sub_action_vias",
    "via_point_path",
    "workspace",
]
