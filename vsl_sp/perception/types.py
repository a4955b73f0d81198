"""Frozen dataclasses passed between the perception stages.

Conventions
-----------
Images are RGB ``uint8`` arrays of shape (H, W, 3) (what MuJoCo renders; PNG
files are converted from OpenCV's BGR on decoding). Pixel coordinates are
``(u, v)`` floats in the full-resolution image, ``u`` to the right, ``v`` down.
Table coordinates are world ``(x, y)`` metres on the table plane (see
:mod:`vsl_sp.perception.camera`), or ``None`` when no camera model was given.
Signed distances to the borderline are positive on the far side (away from the
robot, which is at the bottom of the image).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vsl_sp.symbols import Zone


@dataclass(frozen=True)
class Borderline:
    """The dark straight borderline found in one image (pixels).

    Not the world line: this is the detection result, in the image's pixel frame, with
    what only an image has (stripe thickness in pixels, confidence, where the line
    enters and leaves the picture, the image size). The line on the table plane, in
    metres, is :class:`vsl_sp.table_line.TableLine`, which
    :func:`vsl_sp.perception.rectify.borderline_on_table` makes from this one with a
    camera model.

    Attributes
    ----------
    point
        A point on the stripe's centre line, pixels ``(u, v)``.
    direction
        Unit direction of the line in the image, ``(du, dv)``, oriented so that
        ``du >= 0`` (left to right).
    normal
        Unit normal ``(nu, nv)`` pointing to the far side (away from the robot).
    thickness_px
        Stripe thickness measured perpendicular to the line, pixels.
    confidence
        In [0, 1]: fraction of the line's length across the image covered by
        dark stripe pixels, times the fraction of the dark pixels near the line
        (within a band of 6% of the image's short side) that lie on the stripe.
    endpoints
        Where the centre line enters and leaves the image, ``((u0, v0), (u1, v1))``.
    image_size
        ``(width, height)`` of the image the line was found in.
    """

    point: tuple[float, float]
    direction: tuple[float, float]
    normal: tuple[float, float]
    thickness_px: float
    confidence: float
    endpoints: tuple[tuple[float, float], tuple[float, float]]
    image_size: tuple[int, int]

    @property
    def angle_deg(self) -> float:
        """Angle of the line to the image's horizontal, degrees in (-90, 90]; positive
        when the line rises to the right (``v`` decreasing with ``u``)."""
        return float(np.degrees(np.arctan2(-self.direction[1], self.direction[0])))

    def signed_distance(self, uv: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed distance of pixels to the centre line, positive on the far side.

        Parameters
        ----------
        uv
            Pixel coordinates, shape (N, 2) or (2,).

        Returns
        -------
        numpy.ndarray
            Distances in pixels, shape (N,) (or () for a single point).
        """
        p = np.asarray(uv, dtype=np.float64)
        return (p[..., 0] - self.point[0]) * self.normal[0] + (
            p[..., 1] - self.point[1]
        ) * self.normal[1]

    def to_json(self) -> dict[str, Any]:
        """JSON-ready summary (plain floats and lists)."""
        return {
            "point": [round(self.point[0], 2), round(self.point[1], 2)],
            "angle_deg": round(self.angle_deg, 3),
            "normal_far": [round(self.normal[0], 4), round(self.normal[1], 4)],
            "thickness_px": round(self.thickness_px, 2),
            "confidence": round(self.confidence, 3),
            "endpoints": [[round(c, 2) for c in e] for e in self.endpoints],
        }


@dataclass(frozen=True)
class Blob:
    """One coloured object region in one image (before zone reasoning).

    Attributes
    ----------
    color
        Palette colour name, or a stable ``hue_<deg>`` name for an unknown hue.
    hue_deg
        Median hue of the region, degrees in [0, 360).
    pixel
        Centre ``(u, v)`` of the region's top face (its brightest part, see
        :func:`vsl_sp.perception.objects.top_face`), full-resolution pixels.
    area_px
        Region area in full-resolution pixels.
    bbox
        ``(u, v, width, height)`` bounding box, full-resolution pixels.
    label
        Index of the region in its label image (internal; analysis resolution).
    features
        Matching feature vector (hue histogram, mean saturation and value, size);
        see :func:`vsl_sp.perception.objects.blob_features`.
    """

    color: str
    hue_deg: float
    pixel: tuple[float, float]
    area_px: float
    bbox: tuple[int, int, int, int]
    label: int
    features: tuple[float, ...]


@dataclass(frozen=True)
class ObjectView:
    """One object as seen in one observation, with its zone.

    Attributes
    ----------
    color
        Colour name (see :class:`Blob`).
    pixel
        Centre of the object's top face ``(u, v)`` in the image, pixels.
    table
        Table-plane ``(x, y)`` in world metres, or ``None`` without a camera model.
    signed_distance
        Distance to the borderline, positive far; metres when ``table`` is known
        (``distance_unit == "m"``), pixels otherwise.
    distance_unit
        ``"m"`` or ``"px"``.
    zone
        :class:`~vsl_sp.symbols.Zone`, or ``None`` when straddling.
    straddling
        True when the centre is within the margin of the line: no zone is claimed.
    area_px
        Region area, pixels.
    bbox
        ``(u, v, width, height)``, pixels.
    """

    color: str
    pixel: tuple[float, float]
    table: tuple[float, float] | None
    signed_distance: float
    distance_unit: str
    zone: Zone | None
    straddling: bool
    area_px: float
    bbox: tuple[int, int, int, int]

    def to_json(self) -> dict[str, Any]:
        """The issue's JSON shape: colour, zone, pixel, table, plus the straddling flag."""
        return {
            "color": self.color,
            "zone": None if self.zone is None else self.zone.value,
            "pixel": [round(self.pixel[0], 2), round(self.pixel[1], 2)],
            "table": None if self.table is None else [round(c, 4) for c in self.table],
            "straddling": self.straddling,
            "signed_distance": round(self.signed_distance, 4),
            "distance_unit": self.distance_unit,
        }


@dataclass(frozen=True)
class SceneObservation:
    """Every object in one image, the borderline, and how far/near was decided.

    Attributes
    ----------
    objects
        Objects sorted by colour then ``u``.
    borderline
        The borderline found in the image.
    camera
        Name of the camera model used, or ``None``.
    """

    objects: tuple[ObjectView, ...]
    borderline: Borderline
    camera: str | None = None

    def to_json(self) -> dict[str, Any]:
        """``{"objects": [...], "borderline": {...}}``."""
        return {
            "objects": [o.to_json() for o in self.objects],
            "borderline": self.borderline.to_json(),
        }


@dataclass(frozen=True)
class MovedObject:
    """The one object that moved between a pre- and a post-action image.

    Attributes
    ----------
    color
        Colour name.
    pre
        Where it was (seen in the pre image).
    post
        Where it is (seen in the post image).
    features
        Matching feature vector of the object in the post image.
    """

    color: str
    pre: ObjectView
    post: ObjectView
    features: tuple[float, ...]

    def to_json(self) -> dict[str, Any]:
        """``{"color", "pre": {...}, "post": {...}}``."""
        return {"color": self.color, "pre": self.pre.to_json(), "post": self.post.to_json()}


@dataclass(frozen=True)
class PairObservation:
    """What perception saw in a pre/post pair.

    Attributes
    ----------
    moved
        The one moved object.
    objects_pre, objects_post
        Every object in each image.
    borderline
        The borderline of the pre image (the post image's is ``borderline_post``).
    borderline_post
        The borderline found in the post image.
    camera
        Name of the camera model used, or ``None``.
    occluded
        Objects of the pre image hidden entirely in the post image (by the moved
        object), as last seen (pre view, its zone the last known one). They are
        neither moved nor vanished; they are not in ``objects_post``, and
        learning treats their post-action zone as unknown.
    """

    moved: MovedObject
    objects_pre: tuple[ObjectView, ...]
    objects_post: tuple[ObjectView, ...]
    borderline: Borderline
    borderline_post: Borderline
    camera: str | None = None
    occluded: tuple[ObjectView, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The issue's shape: ``moved``, ``objects_pre``, ``objects_post``, ``borderline``."""
        return {
            "moved": self.moved.to_json(),
            "objects_pre": [o.to_json() for o in self.objects_pre],
            "objects_post": [o.to_json() for o in self.objects_post],
            "borderline": self.borderline.to_json(),
            "occluded": [o.to_json() for o in self.occluded],
        }


__all__ = [
    "Blob",
    "Borderline",
    "MovedObject",
    "ObjectView",
    "PairObservation",
    "SceneObservation",
]
