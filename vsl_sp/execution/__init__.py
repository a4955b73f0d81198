"""Plans to motion: the robot contract, the primitive library and the plan executor.

* :mod:`~vsl_sp.execution.robot` -- :class:`Robot`, what the executor drives;
* :mod:`~vsl_sp.execution.geometry` -- :class:`PrimitiveGeometry`: where the hand
  meets a cube, push and pull goals from the perceived cube and the line;
* :mod:`~vsl_sp.execution.primitives` -- :class:`PrimitiveLibrary`: push and pull
  as learned sub-action DMPs;
* :mod:`~vsl_sp.execution.executor` -- :class:`PlanExecutor`: runs a plan step
  by step, checks every effect with perception, retries or replans.
"""

from vsl_sp.execution.executor import (
    EventHook,
    ExecutionReport,
    ExecutorEvent,
    ExecutorSettings,
    ObservationHook,
    PerceivedObject,
    PerceivedScene,
    PlanExecutor,
    StepOutcome,
    StepReport,
    WorldView,
    perceive_with_vsl,
    planning_replanner,
)
from vsl_sp.execution.primitives import (
    ACTION_SUB_ACTIONS,
    ActionGoals,
    ActionMotion,
    MotionSpeeds,
    PrimitiveGeometry,
    PrimitiveLibrary,
    Recording,
    SubAction,
    action_goals,
)
from vsl_sp.execution.robot import Robot, TrackingReport

__all__ = [
    "ACTION_SUB_ACTIONS",
    "ActionGoals",
    "ActionMotion",
    "EventHook",
    "ExecutionReport",
    "ExecutorEvent",
    "ExecutorSettings",
    "MotionSpeeds",
    "ObservationHook",
    "PerceivedObject",
    "PerceivedScene",
    "PlanExecutor",
    "PrimitiveGeometry",
    "PrimitiveLibrary",
    "Recording",
    "Robot",
    "StepOutcome",
    "StepReport",
    "SubAction",
    "TrackingReport",
    "WorldView",
    "action_goals",
    "perceive_with_vsl",
    "planning_replanner",
]
