"""The borderline on the table plane: one line in world ``(x, y)`` metres.

Every stage that reasons about the borderline in the world uses :class:`TableLine`:
the simulator poses its stripe with it (``sim.scene.SceneSpec.borderline``),
perception maps the line it found in an image onto the table as one
(:func:`vsl_sp.perception.rectify.borderline_on_table`), and execution plans
pushes and pulls across it (:mod:`vsl_sp.execution.geometry`).

What an image shows of the line -- pixels, thickness, confidence, endpoints -- is
a different thing, :class:`vsl_sp.perception.types.Borderline`; rectification turns
one into the other.

World frame: ``x`` away from the robot, ``y`` to the robot's left; the *far* side
is the one the normal points to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vsl_sp.errors import InvalidInputError
from vsl_sp.symbols import Zone

__all__ = ["TableLine", "signed_distance"]


def signed_distance(xy: ArrayLike, point: ArrayLike, normal: ArrayLike) -> NDArray[np.float64]:
    """Signed distance of table points to the line through ``point`` with unit ``normal``.

    Parameters
    ----------
    xy
        Points, shape (2,) or (N, 2); extra trailing coordinates (e.g. ``z``) are ignored.
    point, normal
        The line: a point on it and its unit normal towards the far side, shape (2,).

    Returns
    -------
    numpy.ndarray
        Metres, positive on the far side; shape () for one point, (N,) for N.
    """
    p = np.asarray(xy, dtype=np.float64)
    q = np.asarray(point, dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64)
    return np.asarray((p[..., 0] - q[0]) * n[0] + (p[..., 1] - q[1]) * n[1])


def _pair(v: ArrayLike, name: str) -> tuple[float, float]:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise InvalidInputError(f"borderline {name} must be two finite numbers, got {v!r}")
    return float(a[0]), float(a[1])


@dataclass(frozen=True)
class TableLine:
    """The borderline's centre line on the table plane (world xy, metres).

    The normal is made a unit vector on construction, so every user may rely on it.

    Attributes
    ----------
    point
        A point of the centre line, world ``(x, y)`` metres.
    normal
        Unit normal pointing to the far side (away from the robot), world ``(x, y)``.

    Raises
    ------
    InvalidInputError
        When ``point`` or ``normal`` is not two finite numbers, or ``normal`` is zero.
    """

    point: tuple[float, float]
    normal: tuple[float, float]

    def __post_init__(self) -> None:
        p = _pair(self.point, "point")
        nx, ny = _pair(self.normal, "normal")
        norm = math.hypot(nx, ny)
        if norm < 1e-12:
            raise InvalidInputError(f"borderline normal must be non-zero, got {self.normal!r}")
        object.__setattr__(self, "point", p)
        object.__setattr__(self, "normal", (nx / norm, ny / norm))

    @classmethod
    def through(cls, point: ArrayLike, tilt_deg: float = 0.0) -> TableLine:
        """The line through ``point`` along world ``y`` rotated by ``tilt_deg`` about ``z``
        (zero tilt: the far side is ``+x``)."""
        t = math.radians(tilt_deg)
        return cls(_pair(point, "point"), (math.cos(t), math.sin(t)))

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector along the line: the normal turned by +90 degrees (the robot's left
        for zero tilt)."""
        return (-self.normal[1], self.normal[0])

    @property
    def yaw(self) -> float:
        """Rotation of the line about world z, radians (0 = along world y)."""
        return math.atan2(self.normal[1], self.normal[0])

    def signed_distance(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Signed distance of points to the centre line, metres, positive on the far side
        (see :func:`signed_distance`)."""
        return signed_distance(xy, self.point, self.normal)

    def zone_of(self, xy: ArrayLike, margin: float = 0.0) -> Zone | None:
        """Zone of one point (its ``x, y``), or ``None`` when it is within ``margin``
        metres of the centre line (no such band by default)."""
        d = float(self.signed_distance(np.asarray(xy, dtype=np.float64).reshape(-1)[:2]))
        if abs(d) < margin:
            return None
        return Zone.FAR if d > 0 else Zone.NEAR
