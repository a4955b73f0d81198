"""Swept corridors of a push, pull or slide and their clearance from the other cubes (pure).

Footprints
----------
Everything is in the table plane, world metres. A cube is a square of half
edge ``cube_half``; the hand, seen from above, is a rectangle around the palm
point: ``hand_behind`` toward the knuckle side and ``hand_ahead`` toward the
back of the hand along ``hand_axis`` (the horizontal direction the back of the
hand faces), ``hand_half_width`` to either side across it. Cube squares are
taken square to the hand frame (the simulated cubes stand square to the table
and the hand faces the robot); the ``margin`` absorbs the small yaw a push
leaves them with.

A motion's corridor is what its low part sweeps: the moved cube's square from
its start to its destination, and the hand's rectangle from where the reach
comes down (``reach_goal``) along the move to the end of the retreat. The
clearance of a motion from another cube is the smallest gap between that
cube's square and any of those footprints (negative: they overlap). A
motion is clear when every clearance is at least ``margin``.

Where a move may go
-------------------
A push or pull ends with the cube centre ``depth`` inside its target zone
(``depth`` at least the library's ``zone_depth``: clear of the straddle band),
reached along a straight line at ``angle`` from the line's normal (diagonal
moves are as good as straight ones for a DMP). A slide (clearing move) moves
a cube along the line, so its zone never changes. Cube centres must stay in
``Workspace.cube_min .. cube_max`` (the arm's reachable area, clear of the
table edge) and every palm point of the corridor in ``palm_min .. palm_max``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import ActionGoals, PrimitiveGeometry, unit2
from vsl_sp.execution.refine._types import Landing

FloatArray = NDArray[np.float64]

SAMPLES = 12
"""Samples per straight piece of a corridor (a 10 cm move: one every 9 mm, well under
the 5 cm cube it is checked against)."""


@dataclass(frozen=True)
class CorridorGeometry:
    """Footprints of the cubes and the hand (world metres; module docstring).

    No defaults: the simulator reads them from its MJCF by name
    (``sim.footprint.corridor_geometry``); a real robot passes its own.

    Attributes
    ----------
    cube_half
        Half edge of a cube.
    hand_half_width
        Half width of the hand across ``hand_axis`` (to the ends of the knuckle bar).
    hand_ahead
        Distance from the palm point to the back of the hand, along ``hand_axis``.
    hand_behind
        Distance from the palm point to the front of the knuckle bar, against ``hand_axis``.
    hand_axis
        Horizontal unit direction the back of the hand faces, world xy.
    side_contact
        Offset along ``hand_axis`` from the palm point to the part of the hand's side
        that meets a cube in a slide (the end of the knuckle bar); a slide lines it
        up with the cube centre so the cube is not turned.
    margin
        Least clearance a corridor must keep from every other cube.
    """

    cube_half: float
    hand_half_width: float
    hand_ahead: float
    hand_behind: float
    hand_axis: tuple[float, float]
    side_contact: float
    margin: float

    def __post_init__(self) -> None:
        sizes = (self.cube_half, self.hand_half_width, self.hand_ahead, self.margin)
        if not all(math.isfinite(v) and v > 0.0 for v in sizes) or not self.hand_behind >= 0.0:
            raise InvalidInputError(f"corridor geometry sizes must be positive, got {self}")
        unit2(self.hand_axis, "hand_axis")

    @property
    def slide_lead(self) -> float:
        """Palm point to the side of the hand that pushes a cube sideways."""
        return self.hand_half_width

    @property
    def hand_centre(self) -> float:
        """Offset of the hand rectangle's centre from the palm point along ``hand_axis``."""
        return (self.hand_ahead - self.hand_behind) / 2.0


@dataclass(frozen=True)
class Workspace:
    """Where cube centres and palm points may be (world xy metres, axis-aligned boxes)."""

    cube_min: tuple[float, float]
    cube_max: tuple[float, float]
    palm_min: tuple[float, float]
    palm_max: tuple[float, float]

    def cubes_inside(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Which of ``xy`` (shape (..., 2)) are allowed cube centres."""
        return np.all((xy >= np.asarray(self.cube_min)) & (xy <= np.asarray(self.cube_max)), -1)

    def palms_inside(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Which of ``xy`` (shape (..., 2)) are reachable palm points."""
        return np.all((xy >= np.asarray(self.palm_min)) & (xy <= np.asarray(self.palm_max)), -1)

    def reaching(self, cube: FloatArray) -> Workspace:
        """This workspace with the palm limits moved out by how far ``cube`` lies past the
        cube limits: a cube a clearing slide (or perception) left just outside the area
        is reached where it is, which the unrefined move would do anyway.

        >>> w = Workspace((0.0, 0.0), (1.0, 1.0), (-0.1, -0.1), (1.1, 1.1))
        >>> w.reaching(np.array([1.02, 0.5])).palm_max
        (1.12, 1.1)
        """
        c = np.asarray(cube, dtype=np.float64)
        below = np.minimum(c - np.asarray(self.cube_min), 0.0)
        above = np.maximum(c - np.asarray(self.cube_max), 0.0)
        if not below.any() and not above.any():
            return self
        lo = np.asarray(self.palm_min) + below
        hi = np.asarray(self.palm_max) + above
        return dataclasses.replace(
            self,
            palm_min=(float(lo[0]), float(lo[1])),
            palm_max=(round(float(hi[0]), 12), round(float(hi[1]), 12)),
        )


def box_gaps(
    a: FloatArray, half_a: ArrayLike, b: FloatArray, half_b: ArrayLike, frame: FloatArray
) -> FloatArray:
    """Gaps between axis-aligned rectangles (in ``frame``) centred at ``a`` and ``b``.

    Parameters
    ----------
    a
        Centres, shape (..., 2), world metres.
    half_a, half_b
        Half extents along the frame's two axes, shape (2,).
    b
        Centres, shape (N, 2).
    frame
        Rows are the frame's unit axes in world xy, shape (2, 2).

    Returns
    -------
    numpy.ndarray
        Shape (..., N): Euclidean gap between the rectangles, metres; when they
        overlap, minus the smallest overlap along an axis.

    >>> f = np.eye(2)
    >>> float(box_gaps(np.zeros((1, 2)), (0.5, 0.5), np.array([[2.0, 0.0]]), (0.5, 0.5), f)[0, 0])
    1.0
    >>> b = np.array([[0.8, 0.0]])
    >>> round(float(box_gaps(np.zeros((1, 2)), (0.5, 0.5), b, (0.5, 0.5), f)[0, 0]), 9)
    -0.2
    """
    d = np.abs((a[..., None, :] - b) @ frame.T) - (np.asarray(half_a) + np.asarray(half_b))
    out = np.where((d > 0.0).any(-1), np.hypot(*np.moveaxis(np.maximum(d, 0.0), -1, 0)), d.max(-1))
    return np.asarray(out, dtype=np.float64)


def hand_frame(g: CorridorGeometry) -> FloatArray:
    """Rows: ``hand_axis`` and the horizontal axis across it, shape (2, 2)."""
    a = unit2(g.hand_axis, "hand_axis")
    return np.array([a, [-a[1], a[0]]])


def polyline(points: FloatArray, samples: int = SAMPLES) -> FloatArray:
    """Points along straight pieces through ``points`` (shape (..., P, 2)), shape (..., S, 2)."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    pieces = [
        points[..., i : i + 1, :] * (1.0 - t) + points[..., i + 1 : i + 2, :] * t
        for i in range(points.shape[-2] - 1)
    ]
    return np.concatenate(pieces, axis=-2)


def corridor_gaps(
    cube_path: FloatArray, hand_path: FloatArray, others: FloatArray, g: CorridorGeometry
) -> FloatArray:
    """Smallest gap of a corridor to each other cube.

    Parameters
    ----------
    cube_path
        Moved-cube centres along the motion, shape (K, S, 2) (K candidate motions).
    hand_path
        Palm points along the motion's low part, shape (K, S', 2).
    others
        Centres of the other cubes, shape (N, 2).
    g
        Footprints.

    Returns
    -------
    numpy.ndarray
        Shape (K, N), metres (``inf`` columns when ``N == 0`` are absent: shape (K, 0)).
    """
    if others.shape[0] == 0:
        return np.zeros((cube_path.shape[0], 0))
    frame = hand_frame(g)
    cube = (g.cube_half, g.cube_half)
    hand_half = ((g.hand_ahead + g.hand_behind) / 2.0, g.hand_half_width)
    hand_centres = hand_path + g.hand_centre * frame[0]
    cube_gap = box_gaps(cube_path, cube, others, cube, frame).min(axis=-2)
    hand_gap = box_gaps(hand_centres, hand_half, others, cube, frame).min(axis=-2)
    out: FloatArray = np.minimum(cube_gap, hand_gap)
    return out


def footprint_boxes(
    cube_path: FloatArray, hand_path: FloatArray, g: CorridorGeometry
) -> tuple[FloatArray, FloatArray]:
    """A corridor as rectangles in the hand frame: ``(centres (M, 2), half extents (M, 2))``.

    ``cube_path`` (S, 2) are moved-cube centres, ``hand_path`` (S', 2) palm points.
    """
    frame = hand_frame(g)
    cube = np.tile([g.cube_half, g.cube_half], (len(cube_path), 1))
    hand = np.tile([(g.hand_ahead + g.hand_behind) / 2.0, g.hand_half_width], (len(hand_path), 1))
    centres = np.concatenate([cube_path, hand_path + g.hand_centre * frame[0]])
    return centres, np.concatenate([cube, hand])


def rotate(v: FloatArray, angles: FloatArray) -> FloatArray:
    """``v`` (shape (2,)) rotated by each of ``angles`` (radians, shape (K,)), shape (K, 2)."""
    c, s = np.cos(angles), np.sin(angles)
    return np.stack([c * v[0] - s * v[1], s * v[0] + c * v[1]], axis=-1)


def push_pull_targets(
    cube_xy: FloatArray,
    sign: float,
    point: FloatArray,
    normal: FloatArray,
    angles: FloatArray,
    depths: FloatArray,
    min_travel: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Destinations of a push (``sign`` +1) or pull (-1) for every angle and depth.

    Returns ``(targets, directions, angle_of_each)``, shapes (K, 2), (K, 2), (K,):
    the cube centre ends ``depth`` inside the target zone (signed distance
    ``sign * depth``) reached along the normal rotated by ``angle``; moves shorter
    than ``min_travel`` are dropped.
    """
    dirs = rotate(sign * normal, angles)  # (A, 2)
    d0 = float((cube_xy - point) @ normal)
    along = dirs @ normal  # signed component along the normal: sign * cos(angle)
    travel = (sign * depths[None, :] - d0) / along[:, None]  # (A, D)
    keep = travel >= min_travel
    a_idx, _ = np.nonzero(keep)
    t = travel[keep]
    targets = cube_xy + t[:, None] * dirs[a_idx]
    return targets, dirs[a_idx], angles[a_idx]


def slide_targets(
    cube_xy: FloatArray, normal: FloatArray, distances: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Destinations of a slide along the line, both ways: ``(targets, directions)``, (2D, 2)."""
    along = np.array([-normal[1], normal[0]])
    dirs = np.concatenate(
        [np.tile(along, (len(distances), 1)), np.tile(-along, (len(distances), 1))]
    )
    dist = np.concatenate([distances, distances])
    return cube_xy + dist[:, None] * dirs, dirs


def contact_palms(
    action: str,
    cube_xy: FloatArray,
    targets: FloatArray,
    prim: PrimitiveGeometry,
    corridor: CorridorGeometry,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Palm points of each candidate move of the cube at ``cube_xy`` to ``targets`` (K, 2).

    The hand keeps its orientation (its faces square to ``hand_axis``), so a
    diagonal move meets the cube face obliquely: the palm stands off and leads
    by the face distances divided by the cosine between the move and the
    face's normal (``hand_axis`` for push and pull, the axis across it for a
    slide). Push and pull lead with the faces of :class:`PrimitiveGeometry`
    (``push_face_offset``, ``pull_face_offset``); a slide with the side of the
    hand (``corridor.slide_lead``), the end of the knuckle bar level with the cube
    centre along ``hand_axis`` (``corridor.side_contact``).

    Returns
    -------
    reach, end, directions, offset
        Where the reach comes down and where the move ends (palm points, world
        xy), the unit directions of the moves (K, 2), and how far the palm point
        is from the cube centre across the contact face while in contact (K,),
        metres.

    Raises
    ------
    InvalidInputError
        Unknown action.
    """
    frame = hand_frame(corridor)
    d = targets - cube_xy
    dirs = d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-12)
    if action in ("push", "pull"):
        lead = prim.push_face_offset if action == "push" else prim.pull_face_offset
        face, across, shift = frame[0], frame[1], np.zeros(2)
    elif action == "slide":
        lead = corridor.slide_lead
        face, across = frame[1], frame[0]
        shift = -corridor.side_contact * frame[0]
    else:
        raise InvalidInputError(f"no motion goals for action {action!r}")
    k = 1.0 / np.maximum(np.abs(dirs @ face), 1e-6)  # oblique contact: longer along the move
    touch = (prim.cube_half + lead) * k
    reach = cube_xy - dirs * (touch + prim.standoff * k)[..., None] + shift
    end = targets - dirs * touch[..., None] + shift
    offset = np.abs(((end + (-shift)) - targets) @ across)
    return reach, end, dirs, offset


def motion_goals(
    action: str,
    cube_xy: ArrayLike,
    target_xy: ArrayLike,
    prim: PrimitiveGeometry,
    corridor: CorridorGeometry,
) -> ActionGoals:
    """Reach and move goals of ``action`` taking the cube from ``cube_xy`` to ``target_xy``
    (palm points of :func:`contact_palms` at ``prim.contact_z``).

    Raises
    ------
    InvalidInputError
        Unknown action, or start and target less than 1 mm apart.
    """
    c = np.asarray(cube_xy, dtype=np.float64)[:2]
    t = np.asarray(target_xy, dtype=np.float64)[:2]
    if float(np.hypot(*(t - c))) < 1e-3:
        raise InvalidInputError(f"{action} target {t.tolist()} is where the cube is")
    reach, end, dirs, _ = contact_palms(action, c, t[None, :], prim, corridor)
    z = prim.contact_z
    return ActionGoals(
        action=action,
        direction=dirs[0],
        reach_goal=np.array([reach[0, 0], reach[0, 1], z]),
        move_goal=np.array([end[0, 0], end[0, 1], z]),
        cube_start=c,
        cube_target=t,
    )


def commanded_targets(
    cube_xy: FloatArray,
    landings: FloatArray,
    landing: Landing | None,
    corridor: CorridorGeometry,
) -> FloatArray:
    """Where to command each move (K, 2) so the cube at ``cube_xy`` lands at ``landings`` (K, 2).

    ``landing`` maps a commanded displacement to the actual one in the hand
    frame (:class:`~vsl_sp.execution.refine.Landing`); ``None``: the cube lands
    where commanded.
    """
    if landing is None:
        return np.array(landings, dtype=np.float64)
    frame = hand_frame(corridor)
    cmd = landing.command((landings - cube_xy) @ frame.T)
    out: FloatArray = cube_xy + cmd @ frame
    return out


def hand_points(
    reach: FloatArray, end: FloatArray, dirs: FloatArray, prim: PrimitiveGeometry
) -> FloatArray:
    """Palm points of the low part of each candidate: reach goal, move end, retreat end.

    Shape (K, 3, 2) from the outputs of :func:`contact_palms`.
    """
    return np.stack([reach, end, end - dirs * prim.retreat], axis=1)


def low_hand_gap(
    positions: FloatArray, others: FloatArray, g: CorridorGeometry, low_z: float
) -> float:
    """Smallest gap between the hand and the other cubes while the palm point is below ``low_z``.

    The check of a generated trajectory (shape (T, 3), world metres) against
    the cubes it must avoid (centres, shape (N, 2)): only samples low enough
    for the hand to touch a cube count (``low_z``: the palm height at which
    the hand's lowest point is level with the cube tops plus a clearance).
    ``inf`` when no sample is that low or there are no cubes.
    """
    low = positions[positions[:, 2] < low_z, :2]
    if low.shape[0] == 0 or others.shape[0] == 0:
        return math.inf
    frame = hand_frame(g)
    hand_half = ((g.hand_ahead + g.hand_behind) / 2.0, g.hand_half_width)
    gaps = box_gaps(low + g.hand_centre * frame[0], hand_half, others, (g.cube_half,) * 2, frame)
    return float(gaps.min())


__all__ = [
    "SAMPLES",
    "CorridorGeometry",
    "Workspace",
    "box_gaps",
    "commanded_targets",
    "contact_palms",
    "corridor_gaps",
    "footprint_boxes",
    "hand_frame",
    "hand_points",
    "low_hand_gap",
    "motion_goals",
    "polyline",
    "push_pull_targets",
    "rotate",
    "slide_targets",
]
