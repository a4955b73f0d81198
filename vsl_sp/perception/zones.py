"""far / near / straddling from the signed distance to the borderline.

The robot's side of the line is *near*. An object whose centre lies within a
margin of the line's centre is *straddling*: no zone is claimed for it (the
pipeline refuses to build an operation from a straddling moved object).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from vsl_sp.perception.camera import CameraModel
from vsl_sp.perception.rectify import (
    apply_homography,
    borderline_on_table,
    image_homography,
)
from vsl_sp.perception.types import Blob, Borderline, ObjectView
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine

MARGIN_PX = 6.0
"""Default straddling margin in pixels (used without a camera model)."""

MARGIN_M = 0.008
"""Default straddling margin in metres on the table (used with a camera model)."""

CENTER_HEIGHT_M = 0.05
"""Height above the table of the objects' top faces (a 5 cm cube), metres: pixel
rays through a region's top-face centre are cut with the plane at this height,
which gives the object's centre (x, y) on the table."""


def classify(signed_distance: float, margin: float) -> tuple[Zone | None, bool]:
    """Zone from a signed distance (positive far).

    Parameters
    ----------
    signed_distance
        Distance of the object's centre to the line's centre, positive on the
        far side (pixels or metres).
    margin
        Half-width of the straddling band, same unit (>= 0).

    Returns
    -------
    tuple
        ``(zone, straddling)``: ``(Zone.FAR, False)``, ``(Zone.NEAR, False)``, or
        ``(None, True)`` when ``|signed_distance| <= margin``.
    """
    if abs(signed_distance) <= margin:
        return None, True
    return (Zone.FAR if signed_distance > 0 else Zone.NEAR), False


@lru_cache(maxsize=64)
def _inverse_plane_homography(camera: CameraModel, height: float) -> np.ndarray:
    """Image -> plane ``height`` above the table homography of ``camera`` (cached)."""
    H = image_homography(camera, height)
    inv = np.linalg.inv(H)
    inv.flags.writeable = False
    return inv


@dataclass(frozen=True)
class ZoneRule:
    """How objects of one image are placed relative to its borderline.

    Attributes
    ----------
    borderline
        The image's borderline.
    camera
        Camera model, or ``None`` to reason in pixels.
    margin_px, margin_m
        Straddling margins without / with a camera model.
    center_height_m
        See :data:`CENTER_HEIGHT_M`.
    """

    borderline: Borderline
    camera: CameraModel | None = None
    margin_px: float = MARGIN_PX
    margin_m: float = MARGIN_M
    center_height_m: float = CENTER_HEIGHT_M

    @cached_property
    def _table_line(self) -> TableLine | None:
        return None if self.camera is None else borderline_on_table(self.borderline, self.camera)

    @cached_property
    def _pixel_to_center_plane(self) -> np.ndarray | None:
        if self.camera is None:
            return None
        try:
            return _inverse_plane_homography(self.camera, self.center_height_m)
        except TypeError:  # unhashable camera fields: no cache
            return _inverse_plane_homography.__wrapped__(self.camera, self.center_height_m)

    def view(self, blob: Blob) -> ObjectView:
        """The blob as an :class:`ObjectView` with table position and zone."""
        return self.views((blob,))[0]

    def views(self, blobs: Sequence[Blob]) -> tuple[ObjectView, ...]:
        """:meth:`view` of several blobs at once (one homography for all)."""
        if not blobs:
            return ()
        uv = np.array([b.pixel for b in blobs], dtype=np.float64)
        line, Hinv = self._table_line, self._pixel_to_center_plane
        if line is None or Hinv is None:
            tables: list[tuple[float, float] | None] = [None] * len(blobs)
            dists = self.borderline.signed_distance(uv)
            unit, margin = "px", self.margin_px
        else:
            xy = apply_homography(Hinv, uv)
            tables = [(float(x), float(y)) for x, y in xy]
            dists = line.signed_distance(xy)
            unit, margin = "m", self.margin_m
        out = []
        for blob, table, dist in zip(blobs, tables, dists, strict=True):
            zone, straddling = classify(float(dist), margin)
            out.append(
                ObjectView(
                    color=blob.color,
                    pixel=blob.pixel,
                    table=table,
                    signed_distance=float(dist),
                    distance_unit=unit,
                    zone=zone,
                    straddling=straddling,
                    area_px=blob.area_px,
                    bbox=blob.bbox,
                )
            )
        return tuple(out)


__all__ = ["CENTER_HEIGHT_M", "MARGIN_M", "MARGIN_PX", "ZoneRule", "classify"]
