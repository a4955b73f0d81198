"""Naming colours by hue.

Hue does not change when the light gets brighter or dimmer (a global gain on
R, G and B), which is why objects are named by hue rather than by RGB
distance. Each palette colour owns the hues up to halfway to its neighbouring
palette hue on either side (so the windows tile the hue circle), but never more
than :data:`MAX_HALF_WINDOW_DEG` from its own hue. A hue that falls in no
palette colour's window (more than that cap from every palette hue) gets a
stable name derived from its 10-degree hue bin (``hue_080``), never a wrong
palette name.

With the default palette only the yellow-green gap (53 to 125 degrees) is wider
than twice the cap: hues from about 85 to 93 degrees are unknown.

Hues are degrees in [0, 360). OpenCV's ``COLOR_RGB2HSV_FULL`` stores hue as
``round(deg * 256 / 360) mod 256``; :func:`hue_lut` works on that encoding.
"""

from __future__ import annotations

import colorsys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np
from numpy.typing import NDArray

#: Reference RGB of each palette colour (0-255); the same hues as the simulated
#: world's palette (``sim.palette``, checked by a test). Only the hue is used.
PALETTE_RGB: dict[str, tuple[int, int, int]] = {
    "red": (217, 20, 20),
    "orange": (250, 115, 5),
    "yellow": (235, 209, 10),
    "green": (26, 166, 38),
    "cyan": (5, 178, 199),
    "blue": (26, 51, 224),
    "purple": (133, 36, 194),
    "magenta": (230, 31, 148),
}

MAX_HALF_WINDOW_DEG = 32.0
"""Widest hue window on either side of a palette hue, degrees.

A colour more than this far from every palette hue is not a palette colour.
It is large enough that the default palette's neighbours up to 64 degrees
apart tile without a gap (green to cyan is 61 degrees); only the 72-degree
yellow-green gap keeps unknown hues between its windows.
"""

UNKNOWN_BIN_DEG = 10
"""Width of the hue bins naming unknown colours, degrees."""


def hue_within(hsv: NDArray[np.uint8], hue_deg: float, max_deg: float) -> NDArray[np.uint8]:
    """Pixels of an ``HSV_FULL`` image whose hue is within ``max_deg`` of ``hue_deg``.

    Returns
    -------
    numpy.ndarray
        Shape (h, w), uint8 in {0, 255}.
    """
    codes = np.arange(256, dtype=np.float64) * (360.0 / 256.0)
    near = (hue_distance(codes, hue_deg) <= max_deg).astype(np.uint8) * 255
    return np.asarray(cv2.LUT(cv2.extractChannel(hsv, 0), near), dtype=np.uint8)


def rgb_hue_deg(rgb: Sequence[float]) -> float:
    """Hue of an RGB colour (0-255 channels), degrees in [0, 360)."""
    r, g, b = (float(c) / 255.0 for c in rgb)
    return float(colorsys.rgb_to_hsv(r, g, b)[0] * 360.0) % 360.0


def hue_distance(a: float | NDArray[np.float64], b: float) -> NDArray[np.float64]:
    """Circular distance between hues, degrees in [0, 180]."""
    d = np.abs((np.asarray(a, dtype=np.float64) - b) % 360.0)
    return np.minimum(d, 360.0 - d)


@dataclass(frozen=True)
class Palette:
    """Palette colours with their hue windows.

    Attributes
    ----------
    names
        Colour names, in class order (class ``i + 1`` is ``names[i]``; 0 = unknown).
    hues_deg
        Reference hue of each colour, degrees.
    windows_deg
        ``(below, above)`` of each colour: the accepted deviation from its
        reference hue towards lower and higher hues, degrees. Each side is half
        the gap to the neighbouring palette hue on that side (the windows meet
        halfway, without overlap or holes), capped at the palette's
        ``max_half_window_deg``.
    """

    names: tuple[str, ...]
    hues_deg: tuple[float, ...]
    windows_deg: tuple[tuple[float, float], ...]

    @classmethod
    def from_rgb(
        cls,
        colors: Mapping[str, tuple[int, int, int]],
        *,
        max_half_window_deg: float = MAX_HALF_WINDOW_DEG,
    ) -> Palette:
        """Build a palette from reference RGB colours (0-255).

        Parameters
        ----------
        colors
            Reference RGB of each colour, by name; only the hue is used.
        max_half_window_deg
            Cap on each side of every window, degrees.
        """
        names = tuple(colors)
        hues = [rgb_hue_deg(colors[n]) for n in names]
        return cls(names, tuple(hues), hue_windows(hues, max_half_window_deg))

    @property
    def half_windows_deg(self) -> tuple[float, ...]:
        """Widest side of each colour's window, degrees."""
        return tuple(max(w) for w in self.windows_deg)

    def name_for_hue(self, hue_deg: float) -> str:
        """The palette name whose window holds ``hue_deg``, else ``hue_<bin>``."""
        cls_idx = int(self._lut[round(hue_deg * 256.0 / 360.0) % 256])
        if cls_idx > 0:
            return self.names[cls_idx - 1]
        return unknown_color_name(hue_deg)

    def class_of_hue(self, hue_deg: float) -> int:
        """Class index (1-based) of the palette colour holding ``hue_deg``; 0 if none.

        A hue exactly on the boundary of two windows goes to the nearer palette
        hue, and to the earlier colour on a tie.
        """
        best, best_d = 0, 1e9
        for i, (h, (below, above)) in enumerate(zip(self.hues_deg, self.windows_deg, strict=True)):
            s = signed_hue_offset(hue_deg, h)
            if -below <= s <= above and abs(s) < best_d:
                best, best_d = i + 1, abs(s)
        return best

    def boundary_distance(self, hue_deg: float) -> float:
        """Degrees from ``hue_deg`` to the nearest hue where one palette colour's window
        meets another's (``inf`` when no two windows meet): how sure its name is."""
        edges = self._shared_edges_deg
        if not edges:
            return float("inf")
        return float(min(float(hue_distance(hue_deg, e)) for e in edges))

    @cached_property
    def _shared_edges_deg(self) -> tuple[float, ...]:
        lut = self._lut
        out = []
        for code in range(256):
            a, b = int(lut[code]), int(lut[(code + 1) % 256])
            if a and b and a != b:
                out.append(((code + 0.5) * 360.0 / 256.0) % 360.0)
        return tuple(out)

    def hue_lut(self) -> NDArray[np.uint8]:
        """Lookup table from OpenCV ``HSV_FULL`` hue (0-255) to class index, shape (256,)."""
        return self._lut

    @cached_property
    def _lut(self) -> NDArray[np.uint8]:
        lut = np.zeros(256, dtype=np.uint8)
        for code in range(256):
            lut[code] = self.class_of_hue(code * 360.0 / 256.0)
        lut.flags.writeable = False
        return lut


def signed_hue_offset(hue_deg: float, ref_deg: float) -> float:
    """Offset of ``hue_deg`` from ``ref_deg`` on the hue circle, degrees in [-180, 180)."""
    return float((hue_deg - ref_deg + 180.0) % 360.0 - 180.0)


def hue_windows(
    hues_deg: Sequence[float], max_half_window_deg: float = MAX_HALF_WINDOW_DEG
) -> tuple[tuple[float, float], ...]:
    """Hue window of each palette colour: half the gap to each neighbour, capped.

    Parameters
    ----------
    hues_deg
        Reference hues of the palette colours, degrees, shape (N,).
    max_half_window_deg
        Cap on each side of a window, degrees.

    Returns
    -------
    tuple of (float, float)
        ``(below, above)`` of each colour, degrees: half the circular gap to
        the nearest palette hue below / above it (a colour alone on the circle
        has gaps of 360), each at most ``max_half_window_deg``.
    """
    out = []
    for i, h in enumerate(hues_deg):
        ups = [(o - h) % 360.0 for j, o in enumerate(hues_deg) if j != i]
        gap_up = min(ups, default=360.0)
        gap_down = min(((360.0 - u) % 360.0 for u in ups), default=360.0)
        out.append(
            (min(max_half_window_deg, gap_down / 2.0), min(max_half_window_deg, gap_up / 2.0))
        )
    return tuple(out)


def unknown_color_name(hue_deg: float) -> str:
    """Stable name of a non-palette hue: its 10-degree bin centre, e.g. ``hue_200``."""
    b = int(np.floor((hue_deg % 360.0) / UNKNOWN_BIN_DEG)) * UNKNOWN_BIN_DEG
    return f"hue_{b:03d}"


DEFAULT_PALETTE = Palette.from_rgb(PALETTE_RGB)
"""The palette of the simulated scene (red, orange, yellow, green, cyan, blue, purple, magenta)."""


def circular_median_hue(hue_codes: NDArray[np.uint8]) -> float:
    """Robust central hue of a region, degrees.

    Parameters
    ----------
    hue_codes
        OpenCV ``HSV_FULL`` hue values (0-255) of the region's pixels, shape (N,).

    Returns
    -------
    float
        The median hue in degrees, computed after rotating the hue circle so that
        the region's circular mean sits at 180 (no wrap-around at red).
    """
    if hue_codes.size == 0:
        return 0.0
    ang = hue_codes.astype(np.float64) * (2.0 * np.pi / 256.0)
    mean = float(np.arctan2(np.sin(ang).mean(), np.cos(ang).mean()))
    shift = np.pi - mean
    rotated = (ang + shift) % (2.0 * np.pi)
    med = float(np.median(rotated)) - shift
    return float(np.degrees(med) % 360.0)


def histogram_median_hue(hist: NDArray[np.int64]) -> float:
    """Robust central hue of a region from its hue histogram, degrees.

    Parameters
    ----------
    hist
        Counts of OpenCV ``HSV_FULL`` hue codes (0-255), shape (256,).

    Returns
    -------
    float
        Median hue in degrees, taken on the hue circle cut opposite the
        histogram's (smoothed) peak, so red regions do not wrap around.
    """
    h = np.asarray(hist, dtype=np.float64)
    cum = h.cumsum()
    total = float(cum[-1])
    if total <= 0:
        return 0.0
    # circular sums of 5 neighbouring codes, s[k] = h[k-2] + ... + h[k+2], as
    # differences of the cumulative sum of the wrapped histogram
    pad = np.empty(261)
    pad[0] = 0.0
    pad[1:3], pad[3:259], pad[259:] = h[-2:], h, h[:2]
    wrapped = pad.cumsum()
    start = (int((wrapped[5:] - wrapped[:-5]).argmax()) + 128) % 256  # cut opposite the peak
    # the median of the circle cut at ``start``: the first code from there on whose
    # running count reaches half, read off the cumulative sum (no rolled copy)
    before = float(cum[start - 1]) if start else 0.0
    code = int(cum.searchsorted(before + total / 2.0))
    if code >= 256:  # past the end of the histogram: wrapped round to the codes below start
        code = 256 + int(cum.searchsorted(total / 2.0 - (total - before)))
    return float((code * 360.0 / 256.0) % 360.0)


__all__ = [
    "DEFAULT_PALETTE",
    "MAX_HALF_WINDOW_DEG",
    "PALETTE_RGB",
    "UNKNOWN_BIN_DEG",
    "Palette",
    "circular_median_hue",
    "histogram_median_hue",
    "hue_distance",
    "hue_windows",
    "rgb_hue_deg",
    "signed_hue_offset",
    "unknown_color_name",
]
