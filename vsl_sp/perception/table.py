"""The table region of an image: where the borderline is searched for.

The table is the largest region coloured like the image's background (the
frame's median value, saturation and hue: the table covers most of the view),
with its holes filled (the borderline, the cubes and their shadows lie inside
it). Where the camera model tells where the table is (a built-in camera looking
at the simulated world's table, :func:`~vsl_sp.perception.camera.builtin_table_polygon`),
only table-coloured pixels inside the table's projected polygon, grown by
:data:`POLYGON_MARGIN_M`, count: a floor or wall coloured like the table, or
the robot beyond the table's edge, is then outside it too. A dark floor, the
robot's body or the black background of an oblique view are outside it, so
their edges are no candidates; a candidate line must also have table on both
sides, which a table edge has not.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.camera import CameraModel
from vsl_sp.perception.colors import hue_within
from vsl_sp.perception.frame import LOW_SATURATION, TABLE_HUE_BAND_DEG, Frame

VALUE_TOLERANCE = 0.4
"""Table pixels are within this fraction of the table's median value (shading, shadows)."""

HUE_TOLERANCE_DEG = TABLE_HUE_BAND_DEG
"""On a saturated table, table pixels are within this hue of its median hue."""

SAT_TOLERANCE = 60
"""...and within this saturation (0-255) of its median saturation."""

CLOSE_FRACTION = 0.07
"""Closing kernel of the table mask, as a fraction of the image's short side: bridges
the stripe so the two halves of the table are one region."""

POLYGON_MARGIN_M = 0.04
"""The known table polygon is grown by this on every side (metres) before it
constrains the region: a table placed a few centimetres off where the model
says stays inside."""

PART_FRACTION = 0.25
"""Table-coloured regions at least this fraction of the largest one's area are table too."""


def table_like(frame: Frame) -> NDArray[np.uint8]:
    """Pixels coloured like the table (analysis resolution, uint8 in {0, 1}).

    Value within :data:`VALUE_TOLERANCE` of the table's; on a grey table,
    saturation below :data:`~vsl_sp.perception.frame.LOW_SATURATION` (plus a
    little); on a saturated one, hue within :data:`HUE_TOLERANCE_DEG` and
    saturation within :data:`SAT_TOLERANCE` of its.
    """
    v0 = frame.background_value
    lo, hi = int(max(0, (1 - VALUE_TOLERANCE) * v0)), int(min(255, (1 + VALUE_TOLERANCE) * v0 + 8))
    s0 = frame.background_saturation
    if s0 < LOW_SATURATION:
        mask = cv2.inRange(frame.hsv, (0, 0, lo), (255, int(max(LOW_SATURATION, s0 + 30)), hi))
    else:
        s_lo, s_hi = int(max(0, s0 - SAT_TOLERANCE)), int(min(255, s0 + SAT_TOLERANCE))
        mask = cv2.inRange(frame.hsv, (0, s_lo, lo), (255, s_hi, hi))
        mask = cv2.bitwise_and(
            mask, hue_within(frame.hsv, frame.background_hue_deg, HUE_TOLERANCE_DEG)
        )
    return np.asarray(mask // 255, dtype=np.uint8)


def polygon_mask(
    frame: Frame,
    camera: CameraModel,
    polygon_xy: NDArray[np.float64],
    *,
    margin_m: float = POLYGON_MARGIN_M,
) -> NDArray[np.uint8]:
    """The table polygon (world ``(x, y)`` at ``camera.table_z``), grown by ``margin_m``,
    as seen by ``camera``: mask at analysis resolution, uint8 in {0, 1}.

    The polygon is clipped to the camera's front (depth above 1 cm) before it
    is projected.
    """
    poly = np.asarray(polygon_xy, dtype=np.float64)
    centre = poly.mean(axis=0)
    grown = []
    for p in poly:  # a convex polygon grown along each corner's diagonal
        d = p - centre
        grown.append(p + margin_m * np.sign(d) * (np.abs(d) > 1e-9))
    ring = np.asarray(grown)
    # dense outline so clipping to the camera's front keeps the shape
    t = np.linspace(0.0, 1.0, 33)[:-1, None]
    outline = np.concatenate(
        [a + t * (b - a) for a, b in zip(ring, np.roll(ring, -1, 0), strict=True)]
    )
    world = np.column_stack([outline, np.full(len(outline), camera.table_z)])
    front = camera.depth(world) > 0.01
    h, w = frame.hsv.shape[:2]
    mask = np.zeros((h, w), np.uint8)
    if front.sum() < 3:
        return mask
    uv = camera.project(world[front]) / frame.scale - 0.5
    uv = np.clip(uv, -4.0 * max(w, h), 4.0 * max(w, h))
    cv2.fillPoly(mask, [np.round(uv * 16).astype(np.int32)], 1, cv2.LINE_8, 4)
    return mask


def table_region(
    frame: Frame,
    like: NDArray[np.uint8] | None = None,
    *,
    within: NDArray[np.uint8] | None = None,
) -> NDArray[np.uint8]:
    """The table: the largest table-coloured region, holes filled (uint8 in {0, 1}).

    Parameters
    ----------
    frame
        The prepared image.
    like
        :func:`table_like` of the frame, if already computed.
    within
        Where the table can be (:func:`polygon_mask` of a known table), uint8 in
        {0, 1}; table-coloured pixels outside it do not count, and the region
        never leaves it.

    Returns
    -------
    numpy.ndarray
        Shape (h, w) at analysis resolution. The whole image when no region
        covers a fifth of it (then nothing is excluded).
    """
    like = table_like(frame) if like is None else like
    if within is not None:
        like = np.asarray(cv2.bitwise_and(like, within), dtype=np.uint8)
    h, w = like.shape
    k = max(3, int(CLOSE_FRACTION * min(h, w)) | 1)
    closed = cv2.morphologyEx(
        like, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (k, k))
    )
    n, lab, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        closed, 4, cv2.CV_32S, cv2.CCL_GRANA
    )
    everywhere = np.ones_like(like) if within is None else within.copy()
    if n <= 1:
        return everywhere
    areas = stats[1:, cv2.CC_STAT_AREA]
    if int(areas.sum()) < 0.2 * h * w:
        return everywhere
    # the largest region, and any other large one (the far half of the table when
    # a wide stripe was not bridged)
    keep = np.flatnonzero(areas >= PART_FRACTION * areas.max()) + 1
    lut = np.zeros(n, dtype=np.uint8)
    lut[keep] = 1
    region = lut[lab]
    contours, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros_like(region)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    return filled if within is None else np.asarray(cv2.bitwise_and(filled, within), np.uint8)


__all__ = [
    "CLOSE_FRACTION",
    "HUE_TOLERANCE_DEG",
    "PART_FRACTION",
    "POLYGON_MARGIN_M",
    "SAT_TOLERANCE",
    "VALUE_TOLERANCE",
    "polygon_mask",
    "table_like",
    "table_region",
]
