"""Scene specification and cube placement (pure geometry, no MuJoCo).

World frame: x forward (away from the robot), y to the robot's left, z up,
metres; the table top is the plane ``z = TABLE_Z = 0``.

The borderline
--------------
A black stripe ``BORDERLINE_WIDTH_M`` wide across the table, parallel to the
robot's chest. Nominally it passes through ``BORDERLINE_POINT = (0.15, -0.18)``
along world ``y``; :class:`SceneSpec` shifts it along ``x`` by
``borderline_offset`` (|offset| <= ``MAX_BORDERLINE_OFFSET_M``) and rotates it
about ``z`` by ``borderline_tilt_deg`` (|tilt| <= ``MAX_BORDERLINE_TILT_DEG``).
The side away from the robot is *far*; the robot's side is *near*.

The reachable area
------------------
Cube centres must lie in the rectangle ``REACHABLE_AREA``:
``x in [-0.02, 0.32]``, ``y in [-0.36, 0.00]`` (world metres). Within it, the
right arm's palm contact point can reach 4.5 cm beyond each cube on the side
away from the line (the approach point for pushing from the near side or
pulling from the far side) at cube-centre height, and 10 cm above it; this is
checked with the arm's own kinematics by ``tests/sim/test_scene_reach.py``
(position-only damped least-squares IK over torso and arm joints: all 140
grid points reached; with the palm face also aligned with the push/pull
direction, 136 of 140 -- the misses are forward pushes at table height right
in front of the chest).
Zone-placed cubes go in the part of the rectangle on their side of the line
whose centres are at least ``ZONE_MARGIN_M`` (5 cm) from the line's centre
(the cube then clears the 1.5 cm stripe by 1.75 cm when square to the table,
0.7 cm even at 45 degrees), at least ``MIN_CLEARANCE_M`` (3 cm) from every
other cube's footprint. With the nominal line each side is a 0.12 m x 0.36 m
region of centres (0.09 m x 0.36 m on the narrow side at the largest offset):
room for ten cubes in a 2 x 5 grid. Five random cubes per side were placed
without a failure in 1200 seeded scenes at the extreme offsets and tilts.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vsl_sp.errors import OverlapError, SceneError, UnreachablePositionError
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine

from .appearance import Appearance
from .footprint import CUBE_SIZE_M, footprint_gap, square_corners
from .palette import rgb

__all__ = [
    "BORDERLINE_POINT",
    "BORDERLINE_WIDTH_M",
    "CUBE_FRICTION",
    "CUBE_HALF_M",
    "CUBE_MASS_KG",
    "CUBE_SIZE_M",
    "MAX_BORDERLINE_OFFSET_M",
    "MAX_BORDERLINE_TILT_DEG",
    "MIN_CLEARANCE_M",
    "REACHABLE_AREA",
    "STRADDLE_MARGIN_M",
    "TABLE_Z",
    "ZONE_MARGIN_M",
    "ObjectSpec",
    "PlacedCube",
    "Region",
    "SceneSpec",
    "cube_name",
    "footprint_gap",
    "nominal_borderline",
    "place_objects",
    "sample_free_position",
    "square_corners",
    "zones_of",
]

TABLE_Z = 0.0
"""Height of the table top, metres (world z)."""
CUBE_HALF_M = CUBE_SIZE_M / 2.0
"""Half edge length of a cube, metres."""
CUBE_MASS_KG = 0.1
"""Mass of every cube, kg."""
CUBE_FRICTION = 0.4
"""Sliding friction coefficient of cubes (and of the table top)."""
MIN_CLEARANCE_M = 0.03
"""Minimum gap between the footprints of two cubes, metres."""
ZONE_MARGIN_M = 0.05
"""Minimum distance of a zone-placed cube's centre from the line's centre, metres."""
STRADDLE_MARGIN_M = 0.02
"""Default ground-truth straddle margin: a cube whose centre is closer than this to
the line's centre has zone ``None``."""
BORDERLINE_WIDTH_M = 0.015
"""Width of the black borderline stripe, metres."""
BORDERLINE_POINT = (0.15, -0.18)
"""Nominal point of the borderline (world xy, metres), at zero offset."""
MAX_BORDERLINE_OFFSET_M = 0.03
"""Largest accepted ``|SceneSpec.borderline_offset|``, metres."""
MAX_BORDERLINE_TILT_DEG = 10.0
"""Largest accepted ``|SceneSpec.borderline_tilt_deg|``, degrees."""

_TOL_M = 1e-9
_PLACEMENT_ATTEMPTS = 400
_PLACEMENT_RESTARTS = 60


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle of the table plane (world xy, metres)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def contains(self, x: float, y: float, tol: float = 1e-9) -> bool:
        """True if ``(x, y)`` lies in the rectangle (borders included)."""
        return (
            self.x_min - tol <= x <= self.x_max + tol and self.y_min - tol <= y <= self.y_max + tol
        )

    def describe(self) -> str:
        """Human-readable bounds, e.g. ``x in [-0.02, 0.32] m, y in [-0.36, 0.00] m``."""
        return (
            f"x in [{self.x_min:.2f}, {self.x_max:.2f}] m, "
            f"y in [{self.y_min:.2f}, {self.y_max:.2f}] m"
        )


REACHABLE_AREA = Region(x_min=-0.02, x_max=0.32, y_min=-0.36, y_max=0.0)
"""Where cube centres may be placed (world xy, metres); see the module docstring."""


def nominal_borderline(offset: float = 0.0, tilt_deg: float = 0.0) -> TableLine:
    """The nominal line (through ``BORDERLINE_POINT`` along world ``y``) shifted by
    ``offset`` (m, along +x) and rotated by ``tilt_deg`` about ``z``; its stripe is
    ``BORDERLINE_WIDTH_M`` wide."""
    return TableLine.through((BORDERLINE_POINT[0] + offset, BORDERLINE_POINT[1]), tilt_deg)


@dataclass(frozen=True)
class ObjectSpec:
    """One cube to place.

    Attributes
    ----------
    color
        Palette colour name (see :mod:`sim.palette`).
    zone
        Place randomly in this zone (``near``/``far``). With an explicit position,
        the position must be in this zone.
    x, y
        Explicit centre position on the table, world metres (both or neither).
        Without position and zone, the zone is drawn at random from the seed.
    """

    color: str
    zone: Zone | None = None
    x: float | None = None
    y: float | None = None


@dataclass(frozen=True)
class SceneSpec:
    """Everything needed to build a scene reproducibly.

    Attributes
    ----------
    objects
        The cubes, in order; repeated colours are named ``cube_<c>``, ``cube_<c>_2``...
    seed
        Seed of the placement random generator.
    borderline_offset
        Shift of the line along world +x from its nominal position, metres.
    borderline_tilt_deg
        Rotation of the line about world z, degrees.
    light_scale
        Multiplier on every light's intensity (1 = nominal).
    yaw_jitter_deg
        Zone-placed cubes get a random yaw in ``[-yaw_jitter_deg, +yaw_jitter_deg]``
        (at most 45); 0 (the default) keeps them square to the table and leaves the
        random stream, hence every position, as without this option.
    appearance
        Visual changes (colours, stripe width, cube sizes, a shadow light; see
        :class:`sim.appearance.Appearance`), or ``None`` for ``scene.xml`` as it is.
        Placement ignores it.
    """

    objects: tuple[ObjectSpec, ...]
    seed: int = 0
    borderline_offset: float = 0.0
    borderline_tilt_deg: float = 0.0
    light_scale: float = 1.0
    yaw_jitter_deg: float = 0.0
    appearance: Appearance | None = None

    @property
    def borderline(self) -> TableLine:
        """The line this spec asks for."""
        return nominal_borderline(self.borderline_offset, self.borderline_tilt_deg)


@dataclass(frozen=True)
class PlacedCube:
    """A cube with its resolved name and initial pose on the table.

    Attributes
    ----------
    name
        Body name ``cube_<color>`` or ``cube_<color>_<k>``.
    color
        Palette colour name.
    x, y
        Centre, world metres.
    yaw
        Rotation about world z, radians.
    """

    name: str
    color: str
    x: float
    y: float
    yaw: float = 0.0
    spec: ObjectSpec | None = field(default=None, compare=False)


def cube_name(color: str, index: int = 1) -> str:
    """Body name of the ``index``-th (1-based) cube of ``color``: ``cube_red``, ``cube_red_2``."""
    return f"cube_{color}" if index == 1 else f"cube_{color}_{index}"


def _num(value: float, fmt: str) -> str:
    """``value`` in ``fmt`` for ordinary magnitudes, ``%g`` past 1e6 (no 300-digit messages)."""
    return f"{value:{fmt}}" if math.isfinite(value) and abs(value) < 1e6 else f"{value:g}"


def _opt(value: float | None) -> str:
    return "None" if value is None else _num(value, "g")


def _validate_line(spec: SceneSpec) -> None:
    if abs(spec.borderline_offset) > MAX_BORDERLINE_OFFSET_M + 1e-12:
        raise SceneError(
            f"borderline_offset {_num(spec.borderline_offset, '.3f')} m is outside "
            f"[-{MAX_BORDERLINE_OFFSET_M}, {MAX_BORDERLINE_OFFSET_M}] m: one zone would not "
            "hold five reachable cubes",
            details={"borderline_offset": spec.borderline_offset},
        )
    if abs(spec.borderline_tilt_deg) > MAX_BORDERLINE_TILT_DEG + 1e-12:
        raise SceneError(
            f"borderline_tilt_deg {_num(spec.borderline_tilt_deg, '.1f')} is outside "
            f"[-{MAX_BORDERLINE_TILT_DEG}, {MAX_BORDERLINE_TILT_DEG}] degrees",
            details={"borderline_tilt_deg": spec.borderline_tilt_deg},
        )
    if not spec.light_scale > 0.0 or not math.isfinite(spec.light_scale):
        raise SceneError(
            f"light_scale must be a positive number, got {_num(spec.light_scale, 'g')}"
        )
    if not 0.0 <= spec.yaw_jitter_deg <= 45.0:
        raise SceneError(
            f"yaw_jitter_deg must be in [0, 45] degrees, got {_num(spec.yaw_jitter_deg, 'g')}"
        )


def _zone_area_text(zone: Zone, line: TableLine) -> str:
    side = "> " if zone is Zone.FAR else "< -"
    return (
        f"{REACHABLE_AREA.describe()} with signed distance to the line {side}"
        f"{ZONE_MARGIN_M:.2f} m (line through ({line.point[0]:.3f}, {line.point[1]:.3f}), "
        f"far side towards normal ({line.normal[0]:.3f}, {line.normal[1]:.3f}))"
    )


def _is_free(
    xy: tuple[float, float],
    yaw: float,
    occupied: Sequence[tuple[float, float, float]],
    clearance: float,
) -> bool:
    near = CUBE_SIZE_M + clearance  # closer centres always violate the clearance
    far = CUBE_SIZE_M * math.sqrt(2.0) + clearance  # farther centres always satisfy it
    for ox, oy, oyaw in occupied:
        d = math.hypot(xy[0] - ox, xy[1] - oy)
        if d < near - _TOL_M:
            return False
        if d < far and footprint_gap(xy, yaw, (ox, oy), oyaw) < clearance - _TOL_M:
            return False
    return True


def sample_free_position(
    rng: np.random.Generator,
    zone: Zone,
    line: TableLine,
    occupied: Sequence[tuple[float, float, float]],
    *,
    yaw: float = 0.0,
    clearance: float = MIN_CLEARANCE_M,
    margin: float = ZONE_MARGIN_M,
    attempts: int = _PLACEMENT_ATTEMPTS,
    exhaustive: bool = False,
) -> tuple[float, float] | None:
    """Draw a random free cube centre in ``zone`` within the reachable area.

    Parameters
    ----------
    rng
        Random generator (the only source of randomness).
    zone
        Side of the line to sample on.
    line
        The borderline.
    occupied
        ``(x, y, yaw)`` of cubes already on the table (world metres, radians).
    yaw
        Yaw the new cube will have, radians.
    clearance
        Minimum footprint gap to every occupied cube, metres.
    margin
        Minimum distance of the centre from the line's centre, metres.
    attempts
        Rejection-sampling attempts.
    exhaustive
        If the attempts fail, scan a 5 mm grid of the zone and draw among its free
        points, so that ``None`` means there is no free spot at all (to 5 mm).

    Returns
    -------
    ``(x, y)`` world metres, or ``None`` if no free spot was found.
    """
    a = REACHABLE_AREA
    sign = 1.0 if zone is Zone.FAR else -1.0
    for _ in range(attempts):
        x = float(rng.uniform(a.x_min, a.x_max))
        y = float(rng.uniform(a.y_min, a.y_max))
        if sign * float(line.signed_distance((x, y))) < margin:
            continue
        if _is_free((x, y), yaw, occupied, clearance):
            return (x, y)
    if not exhaustive:
        return None
    # Crowded zone: scan a 5 mm grid and draw among the free points.
    gx, gy = np.meshgrid(
        np.arange(a.x_min, a.x_max + 1e-9, 0.005), np.arange(a.y_min, a.y_max + 1e-9, 0.005)
    )
    pts = np.c_[gx.ravel(), gy.ravel()]
    pts = pts[sign * line.signed_distance(pts) >= margin]
    free = [(float(x), float(y)) for x, y in pts if _is_free((x, y), yaw, occupied, clearance)]
    if not free:
        return None
    return free[int(rng.integers(len(free)))]


def _names(objects: Iterable[ObjectSpec]) -> list[str]:
    seen: dict[str, int] = {}
    names = []
    for o in objects:
        rgb(o.color)  # raises UnknownColorError
        seen[o.color] = seen.get(o.color, 0) + 1
        names.append(cube_name(o.color, seen[o.color]))
    return names


def place_objects(spec: SceneSpec) -> tuple[PlacedCube, ...]:
    """Resolve every object of ``spec`` to a named cube pose, reproducibly from ``spec.seed``.

    Explicit positions are validated first (reachable, zone consistent, not
    overlapping); the zone-placed cubes are then drawn in spec order.

    Raises
    ------
    UnknownColorError
        A colour is not in the palette.
    UnreachablePositionError
        An explicit position lies outside :data:`REACHABLE_AREA`.
    OverlapError
        Two explicit cubes are closer than :data:`MIN_CLEARANCE_M`.
    SceneError
        Bad line parameters, half-given positions, explicit positions in the wrong
        zone, or no room left for the zone-placed cubes.
    """
    _validate_line(spec)
    names = _names(spec.objects)
    line = spec.borderline
    rng = np.random.default_rng(spec.seed)

    explicit: dict[int, PlacedCube] = {}
    for i, (o, name) in enumerate(zip(spec.objects, names, strict=True)):
        if (o.x is None) != (o.y is None):
            raise SceneError(
                f"{name}: give both x and y, or neither (got x={_opt(o.x)}, y={_opt(o.y)})"
            )
        if o.x is None or o.y is None:
            continue
        x, y = float(o.x), float(o.y)
        at = f"({_num(x, '.3f')}, {_num(y, '.3f')})"
        if not (math.isfinite(x) and math.isfinite(y)) or not REACHABLE_AREA.contains(x, y):
            raise UnreachablePositionError(
                f"{name} at {at} is outside the arm's reachable area: cube "
                f"centres must have {REACHABLE_AREA.describe()}",
                details={"cube": name, "x": x, "y": y, "area": REACHABLE_AREA.__dict__},
            )
        if o.zone is not None:
            d = float(line.signed_distance((x, y)))
            if (d > 0) != (o.zone is Zone.FAR) or abs(d) < STRADDLE_MARGIN_M:
                raise SceneError(
                    f"{name} at {at} is not in the {o.zone.value} zone "
                    f"(signed distance {d:+.3f} m; far is positive, margin "
                    f"{STRADDLE_MARGIN_M} m)",
                    details={"cube": name, "signed_distance_m": d},
                )
        for j, other in explicit.items():
            gap = footprint_gap((x, y), 0.0, (other.x, other.y), other.yaw)
            if gap < MIN_CLEARANCE_M - _TOL_M:
                raise OverlapError(
                    f"{name} at {at} is {gap * 100:.1f} cm from {other.name} "
                    f"(object {j}); cubes need at least {MIN_CLEARANCE_M * 100:.0f} cm between "
                    "them",
                    details={"cubes": [name, other.name], "gap_m": gap},
                )
        explicit[i] = PlacedCube(name, o.color, x, y, 0.0, o)

    random_idx = [i for i in range(len(spec.objects)) if i not in explicit]
    zones = {
        i: spec.objects[i].zone
        if spec.objects[i].zone is not None
        else (Zone.NEAR if rng.random() < 0.5 else Zone.FAR)
        for i in random_idx
    }
    fixed = [(c.x, c.y, c.yaw) for c in explicit.values()]
    for _ in range(_PLACEMENT_RESTARTS):
        placed: dict[int, PlacedCube] = {}
        occupied = list(fixed)
        for i in random_idx:
            zone = zones[i]
            assert zone is not None
            jitter = math.radians(spec.yaw_jitter_deg)
            yaw = float(rng.uniform(-jitter, jitter)) if jitter > 0.0 else 0.0
            xy = sample_free_position(rng, zone, line, occupied, yaw=yaw)
            if xy is None:
                break
            placed[i] = PlacedCube(
                names[i], spec.objects[i].color, xy[0], xy[1], yaw, spec.objects[i]
            )
            occupied.append((xy[0], xy[1], yaw))
        else:
            allc = {**explicit, **placed}
            return tuple(allc[i] for i in range(len(spec.objects)))
    counts = {z.value: sum(1 for i in random_idx if zones[i] is z) for z in Zone}
    raise SceneError(
        f"could not place {counts} random cubes without overlap (3 cm clearance) next to "
        f"{len(explicit)} explicit ones; zone areas: near = "
        f"{_zone_area_text(Zone.NEAR, line)}; far = {_zone_area_text(Zone.FAR, line)}",
        details={"random_per_zone": counts},
    )


def zones_of(
    poses: Mapping[str, tuple[float, float]], line: TableLine, margin: float = STRADDLE_MARGIN_M
) -> dict[str, Zone | None]:
    """Zone (or ``None`` when straddling) of each named xy position."""
    return {k: line.zone_of(v, margin) for k, v in poses.items()}
