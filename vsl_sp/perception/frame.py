"""One image prepared for analysis: downscaled once, converted to HSV once.

Every stage (borderline, objects, subtraction) works on the same
:class:`Frame`, so the costly conversions happen once per image.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, TypeVar

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.colors import histogram_median_hue, hue_within
from vsl_sp.perception.image import Image, validate_image

_T = TypeVar("_T")

ANALYSIS_SIDE_PX = 240
"""Target length of the analysis image's short side, pixels (VGA is halved)."""

LOW_SATURATION = 60
"""HSV saturation (0-255) below which a pixel counts as table/background grey."""

TABLE_SAT_BAND = 40.0
"""On a saturated table, its pixels are within this saturation (0-255) of the median..."""

TABLE_HUE_BAND_DEG = 25.0
"""...and within this hue of the median hue."""


@dataclass(frozen=True, eq=False)
class Frame:
    """An RGB image and its downscaled HSV analysis copy.

    Attributes
    ----------
    image
        Full-resolution RGB image, shape (H, W, 3), uint8.
    scale
        Integer downscale factor: analysis pixel ``(i, j)`` covers full-resolution
        pixels ``[scale*i, scale*(i+1))``.
    small
        Downscaled RGB, shape (H // scale, W // scale, 3), uint8.
    hsv
        ``small`` in OpenCV ``HSV_FULL`` (hue 0-255 over 360 degrees), uint8.
    background_value
        Median HSV value (0-255) of low-saturation pixels: the table's brightness,
        used to make thresholds relative to the lighting.
    background_saturation, background_hue_deg
        Median saturation (0-255) and hue (degrees) of the whole image: the
        table's colour (it covers most of the view); a saturated table (wood,
        felt) makes objects stand out by hue or by more saturation.
    """

    image: Image
    scale: int
    small: Image
    hsv: NDArray[np.uint8]
    background_value: float
    background_saturation: float = 0.0
    background_hue_deg: float = 0.0
    _memo: dict[Hashable, Any] = field(default_factory=dict, init=False, repr=False)

    def memo(self, key: Hashable, compute: Callable[[Frame], _T]) -> _T:
        """``compute(self)``, computed once per frame and key and kept with the frame
        (masks several stages and cached lines ask for again). The result is
        shared: callers must not modify it (arrays are returned read-only)."""
        try:
            out: _T = self._memo[key]
            return out
        except KeyError:
            pass
        out = compute(self)
        if isinstance(out, np.ndarray):
            out.flags.writeable = False
        self._memo[key] = out
        return out

    @property
    def value(self) -> NDArray[np.uint8]:
        """The HSV value channel (``hsv[:, :, 2]``, the largest of R, G, B) as a
        C-contiguous plane, shape (h, w), read-only; copied once per frame."""
        return self.memo("value", lambda f: np.ascontiguousarray(f.hsv[:, :, 2]))

    @property
    def size(self) -> tuple[int, int]:
        """Full-resolution ``(width, height)``."""
        return int(self.image.shape[1]), int(self.image.shape[0])

    def to_full(self, uv_small: NDArray[np.float64]) -> NDArray[np.float64]:
        """Analysis pixel coordinates to full resolution (pixel centres), shape (..., 2)."""
        return np.asarray(uv_small, dtype=np.float64) * self.scale + (self.scale - 1) / 2.0


def analysis_scale(width: int, height: int) -> int:
    """Downscale factor bringing the short side near :data:`ANALYSIS_SIDE_PX`."""
    return max(1, round(min(width, height) / ANALYSIS_SIDE_PX))


def make_frame(image: Image, *, name: str = "image") -> Frame:
    """Validate ``image`` and prepare its analysis copy.

    Parameters
    ----------
    image
        RGB uint8 image, shape (H, W, 3).
    name
        What to call the image in error messages.
    """
    img = validate_image(image, name=name)
    h, w = img.shape[:2]
    s = analysis_scale(w, h)
    small = img
    if s > 1:
        small = np.asarray(cv2.resize(img, (w // s, h // s), interpolation=cv2.INTER_AREA))
    hsv = np.asarray(cv2.cvtColor(small, cv2.COLOR_RGB2HSV_FULL), dtype=np.uint8)
    sample = every_third_pixel(hsv)
    sat, hue = background_color(sample)
    return Frame(img, s, small, hsv, background_value(sample, sat, hue), sat, hue)


@lru_cache(maxsize=8)
def _third_pixel_columns(width: int) -> NDArray[np.intp]:
    """Offsets in a row of an (h, ``width``, 3) image of the channels of every third pixel."""
    cols = ((np.arange(0, width, 3) * 3)[:, None] + np.arange(3)).ravel()
    cols.flags.writeable = False
    return cols


def every_third_pixel(image: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """``image[::3, ::3]`` as a C-contiguous copy, of a C-contiguous (h, w, 3) image.

    One gather of precomputed row offsets per image width: numpy's strided
    copy of 3-byte pixels costs several times as much.
    """
    h, w = image.shape[:2]
    cols = _third_pixel_columns(w)
    rows = image.reshape(h, w * 3)[::3]
    return np.take(rows, cols, axis=1).reshape(rows.shape[0], -1, 3)


def background_color(hsv: NDArray[np.uint8]) -> tuple[float, float]:
    """Median saturation (0-255) and hue (degrees) of an image.

    Parameters
    ----------
    hsv
        HSV_FULL image (e.g. every third row and column of a frame), shape
        (h, w, 3), uint8, C-contiguous.
    """
    sample = hsv
    sat = cv2.calcHist([sample], [1], None, [256], [0, 256]).ravel()
    cum = np.cumsum(sat)
    median_sat = float(np.searchsorted(cum, cum[-1] / 2.0))
    hue = cv2.calcHist([sample], [0], None, [256], [0, 256]).ravel()
    return median_sat, histogram_median_hue(hue.astype(np.int64))


def background_value(
    hsv: NDArray[np.uint8], saturation: float = 0.0, hue_deg: float = 0.0
) -> float:
    """Median value (0-255) of the table's pixels, or of all pixels if too few are
    table-coloured.

    On a grey table (median ``saturation`` below :data:`LOW_SATURATION`) the
    table's pixels are the low-saturation ones; on a saturated table (wood,
    felt) they are those within :data:`TABLE_SAT_BAND` of its saturation and
    :data:`TABLE_HUE_BAND_DEG` of its ``hue_deg`` (a grey robot or floor would
    otherwise set the brightness).

    Parameters
    ----------
    hsv
        HSV image (e.g. every third row and column of a frame), shape (h, w, 3),
        uint8, C-contiguous.
    saturation, hue_deg
        The image's median saturation (0-255) and hue (degrees), from
        :func:`background_color`.
    """
    sample = hsv
    if saturation < LOW_SATURATION:
        mask = cv2.inRange(sample, (0, 0, 0), (255, LOW_SATURATION - 1, 255))
    else:
        lo, hi = max(0.0, saturation - TABLE_SAT_BAND), min(255.0, saturation + TABLE_SAT_BAND)
        mask = cv2.inRange(sample, (0, int(lo), 0), (255, int(hi), 255))
        mask = cv2.bitwise_and(mask, hue_within(sample, hue_deg, TABLE_HUE_BAND_DEG))
    hist = cv2.calcHist([sample], [2], mask, [256], [0, 256]).ravel()
    if hist.sum() < 0.05 * mask.size:
        hist = cv2.calcHist([sample], [2], None, [256], [0, 256]).ravel()
    cum = np.cumsum(hist)
    return float(np.searchsorted(cum, cum[-1] / 2.0))


__all__ = [
    "ANALYSIS_SIDE_PX",
    "LOW_SATURATION",
    "TABLE_HUE_BAND_DEG",
    "TABLE_SAT_BAND",
    "Frame",
    "analysis_scale",
    "every_third_pixel",
    "make_frame",
]
