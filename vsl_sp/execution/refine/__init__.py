"""Geometric refinement between the symbolic plan and the motions: TAMP in the small.

The planner says "pull b_red"; where that cube should end, from which side the
palm comes, which of two unordered steps goes first and whether another cube
must first be slid out of the way are execution choices, made here from the
perceived cube positions:

* **destination and approach** (:meth:`Refiner.options`): the cube's
  destination in its target zone and the direction of the move (straight or
  diagonal, up to ``max_angle_deg`` from the line's normal), chosen so that
  the swept corridor of the cube and the hand keeps ``margin`` from every
  other cube, the cube stays clear of the straddle band and every point stays
  in the :class:`Workspace`;
* **order** (:meth:`Refiner.schedule`): among the steps the demonstrated
  order leaves free (:func:`eligible`), the first whose corridor is clear, so
  a move that clears another's corridor goes first;
* **clearing moves** (:meth:`Refiner.clear_way`): when no corridor is clear,
  slides along the line, which keep every cube in its zone (so the symbolic
  plan is unchanged), searched together with the corridor they open: the cubes
  in the way of one candidate corridor are slid out of it, or the moved cube
  itself is slid first (``_clearing``); the schedule search is ``_schedule``;
* **landing** (:class:`Landing`): a cube moved obliquely slides along the
  hand and drifts a little sideways; the robot's measured landing map is
  inverted so the cube lands where chosen and the next steps are planned
  from there;
* **feasibility**: a :class:`Schedule` with ``blocked`` set names the cube,
  the cubes in its way and why, before anything moves.

Footprints come from the robot's model (:class:`CorridorGeometry`; the
simulator reads its MJCF by name). The maths are pure functions over numpy
arrays (``_geometry``); :class:`Refiner` is a thin class over them.
"""

from vsl_sp.execution.refine._geometry import (
    CorridorGeometry,
    Workspace,
    box_gaps,
    corridor_gaps,
    hand_frame,
    low_hand_gap,
    motion_goals,
)
from vsl_sp.execution.refine._refiner import Refiner
from vsl_sp.execution.refine._types import (
    MOVE_SIGN,
    Blocked,
    Landing,
    Refinement,
    RefinerSettings,
    Schedule,
    ScheduledMove,
    StepKey,
    eligible,
)

__all__ = [
    "MOVE_SIGN",
    "Blocked",
    "CorridorGeometry",
    "Landing",
    "Refinement",
    "Refiner",
    "RefinerSettings",
    "Schedule",
    "ScheduledMove",
    "StepKey",
    "Workspace",
    "box_gaps",
    "corridor_gaps",
    "eligible",
    "hand_frame",
    "low_hand_gap",
    "motion_goals",
]
