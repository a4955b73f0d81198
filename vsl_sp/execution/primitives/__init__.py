"""The primitive action library: push and pull as chains of learned sub-action DMPs.

``push = reach-before + move-forward`` and ``pull = reach-after + move-backward``
(paper section 5.2). Each sub-action is one :class:`~vsl_sp.dmp.DmpModel`
learned from kinesthetic recordings of the palm contact point (world frame).

Task frame of a sub-action
--------------------------
Every recording is expressed in its own frame before learning: origin at its
start, first axis the horizontal direction from start to goal, second axis
horizontal to the left of it, third axis world ``z``. In that frame a sub-action
always travels along +axis 1 with zero lateral displacement, so generalizing
to a new start and goal is a rotation plus a per-axis scaling that never
changes sign. Axis 1 uses goal scaling (the shape stretches with the distance);
the lateral and vertical axes are amplitude-preserving (the demonstrated
sideways curvature and the lift over a cube keep their size in metres; see
:mod:`vsl_sp.dmp.model`).

Goals and timing
----------------
Where a push or a pull goes (goals from the perceived cube, clearance over it)
is in :mod:`vsl_sp.execution.geometry`, whose defaults mirror the simulated hand
and the scripted reference motions of ``sim.arm``. A DMP's path does not depend
on its duration, only its timing: each sub-action's duration is set so that the
rollout's *peak* Cartesian speed is ``free_speed`` (reaches) or
``contact_speed`` (moves).

Layout (private submodules, everything public is re-exported here)
------------------------------------------------------------------
``_motion``
    :class:`SubAction`, :class:`MotionSegment`, :class:`ActionMotion`.
``_recordings``
    :class:`Recording` and what :meth:`PrimitiveLibrary.learn` accepts.
``_library``
    :class:`PrimitiveLibrary` (learning, generation, storage).
"""

from vsl_sp.execution.geometry import (
    ActionGoals,
    LineLike,
    MotionSpeeds,
    PrimitiveGeometry,
    action_goals,
    clearance_violation,
    task_frame,
)
from vsl_sp.execution.primitives._library import FORMAT, PrimitiveLibrary
from vsl_sp.execution.primitives._motion import (
    ACTION_SUB_ACTIONS,
    ActionMotion,
    MotionSegment,
    SubAction,
)
from vsl_sp.execution.primitives._recordings import (
    Recording,
    RecordingInput,
    RecordingLike,
    to_task_frame,
)

__all__ = [
    "ACTION_SUB_ACTIONS",
    "FORMAT",
    "ActionGoals",
    "ActionMotion",
    "LineLike",
    "MotionSegment",
    "MotionSpeeds",
    "PrimitiveGeometry",
    "PrimitiveLibrary",
    "Recording",
    "RecordingInput",
    "RecordingLike",
    "SubAction",
    "action_goals",
    "clearance_violation",
    "task_frame",
    "to_task_frame",
]
