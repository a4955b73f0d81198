"""Frozen results and settings of the geometric refinement (see :mod:`vsl_sp.execution.refine`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import ActionGoals

FloatArray = NDArray[np.float64]

MOVE_SIGN = {"push": 1.0, "pull": -1.0}
"""Direction of each zone-changing action along the line's far normal."""


@dataclass(frozen=True)
class Refinement:
    """One chosen (or considered) motion of one cube.

    Attributes
    ----------
    action
        ``"push"``, ``"pull"`` or ``"slide"`` (a clearing move).
    symbol
        The cube it moves.
    goals
        Reach and move goals, start and destination of the cube.
    clearance_m
        Smallest gap of the swept corridor to any other cube, metres
        (``inf`` when the cube is alone).
    nearest
        The cube that gap is to (``None`` when alone).
    blockers
        Cubes closer to the corridor than the margin (empty: the corridor is clear).
    angle_deg
        Angle of the move from the line's normal (push/pull; 0 for slides), degrees.
    """

    action: str
    symbol: str
    goals: ActionGoals
    clearance_m: float
    nearest: str | None
    blockers: tuple[str, ...]
    angle_deg: float = 0.0

    @property
    def clear(self) -> bool:
        """True when the corridor keeps the margin from every other cube."""
        return not self.blockers

    @property
    def destination(self) -> tuple[float, float]:
        """Where the cube centre should end, world xy metres."""
        t = self.goals.cube_target
        return (float(t[0]), float(t[1]))

    @property
    def approach(self) -> tuple[float, float]:
        """Unit direction of the move, world xy."""
        u = self.goals.direction
        return (float(u[0]), float(u[1]))


@dataclass(frozen=True)
class ScheduledMove:
    """One step of a :class:`Schedule`: clearing moves, then the step's own motion."""

    index: int
    clearing: tuple[Refinement, ...]
    motion: Refinement


@dataclass(frozen=True)
class Blocked:
    """Why a step cannot be done: the cube, the cubes in its way, a sentence."""

    index: int
    symbol: str
    cubes: tuple[str, ...]
    reason: str


@dataclass(frozen=True)
class Schedule:
    """The steps in the order they can be done, with their clearing moves.

    ``blocked`` is the first step no order, corridor or clearing move makes
    possible (``None``: every step is scheduled).
    """

    moves: tuple[ScheduledMove, ...]
    blocked: Blocked | None = None


@dataclass(frozen=True)
class _Candidates:
    """Candidate motions of one cube as arrays, best first (see :meth:`Refiner.options`)."""

    action: str
    symbol: str
    start: FloatArray
    targets: FloatArray
    commands: FloatArray
    angles: FloatArray
    gaps: FloatArray
    clear: NDArray[np.bool_]
    names: tuple[str, ...]
    cube_path: FloatArray
    """Moved-cube centres along each motion, shape (K, S, 2)."""
    hand_path: FloatArray
    """Palm points along each motion's low part, shape (K, S', 2)."""


@dataclass(frozen=True)
class StepKey:
    """What the scheduler needs of a plan step: its action, cube and demonstrated rank.

    ``rank`` is the position of the step's crossing in the task's demonstrated
    order (``None``: the order says nothing about it, so it is free relative to
    the others).
    """

    action: str
    symbol: str
    rank: int | None = None


def eligible(keys: Sequence[StepKey]) -> list[int]:
    """Indices of the steps that may go first without breaking any order.

    A step may not overtake an earlier step on the same cube, nor an earlier
    step of lower demonstrated rank.

    >>> eligible([StepKey("pull", "a", 0), StepKey("push", "b"), StepKey("pull", "c", 1)])
    [0, 1]
    >>> eligible([StepKey("pull", "a"), StepKey("push", "a")])
    [0]
    """
    out = []
    for i, k in enumerate(keys):
        before = keys[:i]
        if any(b.symbol == k.symbol for b in before):
            continue
        if k.rank is not None and any(b.rank is not None and b.rank < k.rank for b in before):
            continue
        out.append(i)
    return out


@dataclass(frozen=True)
class Landing:
    """Where a cube lands when the hand is commanded to move it: an affine map.

    In the hand frame (rows of :func:`~vsl_sp.execution.refine.hand_frame`:
    along ``hand_axis``, across it), the cube's actual displacement is
    ``matrix @ commanded + offset``, where ``commanded`` is the displacement the
    motion goals are computed for. A cube slides along the hand's face when
    it is moved obliquely and drifts a little sideways even on a straight
    move; a robot measures its own (``sim.arm.measure_landing``). The
    refinement inverts the map: it chooses where the cube should land and
    commands the motion that lands it there.

    >>> lz = Landing("pull", ((1.0, 0.0), (0.0, 0.5)), (0.0, -0.01))
    >>> [round(float(v), 6) for v in lz.command(np.array([0.0, 0.02]))]
    [0.0, 0.06]
    """

    action: str
    matrix: tuple[tuple[float, float], tuple[float, float]]
    offset: tuple[float, float]

    def __post_init__(self) -> None:
        m = np.asarray(self.matrix, dtype=np.float64)
        if m.shape != (2, 2) or not np.isfinite(m).all() or abs(np.linalg.det(m)) < 0.2:
            raise InvalidInputError(f"landing matrix must be a well-conditioned 2x2, got {m}")

    def command(self, landing: FloatArray) -> FloatArray:
        """Commanded displacements (hand frame, shape (..., 2)) landing the cube at ``landing``."""
        m = np.asarray(self.matrix, dtype=np.float64)
        out: FloatArray = (landing - np.asarray(self.offset)) @ np.linalg.inv(m).T
        return out


@dataclass(frozen=True)
class RefinerSettings:
    """Search ranges of :class:`Refiner`.

    Attributes
    ----------
    max_angle_deg, angle_step_deg
        Approach directions tried: the line's normal rotated by up to
        ``max_angle_deg`` either way in steps of ``angle_step_deg``.
    extra_depths
        Destination depths tried beyond the library's ``zone_depth``, metres; a
        negative one (shallower, still well clear of the straddle band) costs
        ``shallow_cost`` more, so it is taken only where no full-depth
        destination is clear (a cube packed in beside the destination).
    shallow_cost
        Extra cost of a destination shallower than ``zone_depth`` (a radian of
        approach angle costs 1, a destination in a later step's corridor 1).
    slide_distances
        Lengths of the clearing slides tried, metres.
    max_clearing
        Clearing moves before one step at most.
    lateral_follow
        Share of a diagonal move's sideways travel the cube is sure to follow: a
        cube slides along the hand's face when pushed obliquely, so its corridor
        spans from the planned path to the one with only this share of the
        sideways travel (measured in the simulator at 20-35 degrees: 55-95 %);
        used for the actions without a ``landing`` map.
    branching
        Distinct clear destinations of one step the schedule search tries.
    max_expansions
        Motions the schedule search places at most before it gives up.
    clearing_candidates
        Blocked candidate motions (fewest cubes in the way first) whose blockers
        a clearing search tries to slide out of the way.
    landing
        How the cubes land per action (:class:`Landing`); an action without one
        lands where it is commanded.
    """

    max_angle_deg: float = 25.0
    angle_step_deg: float = 5.0
    extra_depths: tuple[float, ...] = (-0.015, 0.0, 0.015, 0.03, 0.045)
    slide_distances: tuple[float, ...] = (0.02, 0.035, 0.05, 0.065, 0.08, 0.095, 0.11)
    shallow_cost: float = 1.5
    max_clearing: int = 2
    lateral_follow: float = 0.5
    branching: int = 4
    max_expansions: int = 400
    clearing_candidates: int = 12
    landing: tuple[Landing, ...] = ()

    def landing_of(self, action: str) -> Landing | None:
        """The :class:`Landing` of ``action`` (``None``: lands where commanded)."""
        return next((lz for lz in self.landing if lz.action == action), None)
