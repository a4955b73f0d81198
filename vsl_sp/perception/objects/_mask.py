"""Which pixels can belong to a coloured object, and which name a colour (private)."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.colors import hue_within
from vsl_sp.perception.frame import LOW_SATURATION, Frame

MIN_SATURATION = 90
"""HSV saturation (0-255) from which a pixel belongs to a coloured object."""

MIN_VALUE_FRACTION = 0.25
"""Object pixels must be at least this fraction of the table's brightness."""

TABLE_HUE_MARGIN_DEG = 20.0
"""On a saturated table, object pixels differ from its hue by more than this..."""

TABLE_SAT_MARGIN = 60
"""...or are more saturated than it by more than this (0-255)."""

CLIP_VALUE = 245
"""A pixel with a channel at or above this (0-255) is clipped: a lit face brighter
than the sensor's range loses its brightest channel, and its hue turns towards
the next primary (a bright orange face reads yellow). Such pixels, and their
neighbours, do not name a colour."""

_KERNEL3 = np.ones((3, 3), np.uint8)

Window = tuple[slice, slice]
"""A rectangle of the analysis image as ``(rows, cols)`` slices."""


def object_mask(
    frame: Frame,
    *,
    min_saturation: int = MIN_SATURATION,
    min_value_fraction: float = MIN_VALUE_FRACTION,
    window: Window | None = None,
) -> NDArray[np.uint8]:
    """Saturated, not-too-dark pixels, opened with a 3x3 square (analysis resolution).

    On a saturated table (its median saturation at least
    :data:`~vsl_sp.perception.frame.LOW_SATURATION`), a pixel must also differ
    from the table: in hue by more than :data:`TABLE_HUE_MARGIN_DEG`, or in
    saturation by more than :data:`TABLE_SAT_MARGIN`.

    Parameters
    ----------
    window
        Only this rectangle of the frame (the result is its size).

    Returns
    -------
    numpy.ndarray
        Shape (h, w) (or the window's), uint8 in {0, 255}.
    """
    hsv = frame.hsv if window is None else frame.hsv[window]
    vmin = int(min(254, max(1, min_value_fraction * frame.background_value)))
    mask = cv2.inRange(hsv, (0, min_saturation, vmin), (255, 255, 255))
    if frame.background_saturation >= LOW_SATURATION:
        strong = int(min(255, frame.background_saturation + TABLE_SAT_MARGIN))
        richer = cv2.inRange(hsv, (0, strong, vmin), (255, 255, 255))
        other_hue = cv2.bitwise_not(
            hue_within(np.ascontiguousarray(hsv), frame.background_hue_deg, TABLE_HUE_MARGIN_DEG)
        )
        mask = cv2.bitwise_and(mask, cv2.bitwise_or(richer, other_hue))
    return np.asarray(cv2.morphologyEx(mask, cv2.MORPH_OPEN, _KERNEL3), dtype=np.uint8)


def reliable_hue_mask(frame: Frame, window: Window | None = None) -> NDArray[np.bool_]:
    """Pixels whose hue is trustworthy: no channel clipped (:data:`CLIP_VALUE`) at the
    pixel or next to it (analysis resolution, bool; only within ``window`` if
    given, True elsewhere)."""
    rgb_max = frame.value if window is None else frame.value[window]  # max(R, G, B)
    _, clipped = cv2.threshold(rgb_max, CLIP_VALUE - 1, 1, cv2.THRESH_BINARY)
    rel = np.asarray(cv2.dilate(clipped, _KERNEL3) == 0)
    if window is None:
        return rel
    out = np.ones(frame.hsv.shape[:2], dtype=bool)
    out[window] = rel
    return out
