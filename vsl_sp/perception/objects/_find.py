"""Every coloured object in one frame: regions, splits, blobs and labels (private)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.colors import DEFAULT_PALETTE, Palette, histogram_median_hue
from vsl_sp.perception.frame import Frame
from vsl_sp.perception.objects._hue import naming_hist, split_by_hue
from vsl_sp.perception.objects._mask import (
    MIN_SATURATION,
    MIN_VALUE_FRACTION,
    Window,
    object_mask,
    reliable_hue_mask,
)
from vsl_sp.perception.regions import (
    Kept,
    Region,
    absorb_into_kept,
    mean_value,
    merge_fragments,
    split_by_top_faces,
    take_over,
    top_face,
)
from vsl_sp.perception.types import Blob

MIN_AREA_PX = 120.0
"""Smallest object region, full-resolution pixels (a 5 cm cube spans far more)."""

MAX_AREA_FRACTION = 0.2
"""Regions covering more of the image than this are background (a coloured table
or wall), not objects."""

MAX_EXTENT_FRACTION = 0.35
"""Regions wider or taller than this fraction of the image that are also line-like
(elongated or sparse in their box: a coloured line or edge across the image)
are not objects."""

HUE_BINS = 16
"""Bins of the hue histogram in the feature vector."""

_VALUE_FEATURE = HUE_BINS + 1
"""Index in :func:`blob_features` of the mean value relative to the table's."""


@dataclass(frozen=True, eq=False)
class Detections:
    """Objects found in one frame with their label image.

    Attributes
    ----------
    blobs
        One :class:`Blob` per object; ``blob.label`` indexes ``labels``.
    labels
        Label image at analysis resolution, shape (h, w), int32; 0 is background,
        ``i + 1`` is ``blobs[i]``.
    """

    blobs: tuple[Blob, ...]
    labels: NDArray[np.int32]


def _line_like(width: int, height: int, area: int) -> bool:
    """An elongated (aspect > 4) or sparse (under 30 % of its box) region."""
    return max(width, height) > 4 * max(1, min(width, height)) or area < 0.3 * width * height


ROI_MARGIN_PX = 8
"""The region of interest of a later image is the motion's bounding box, with every
earlier object it touches, grown by this (analysis pixels)."""


def blob_features(
    hue_hist: NDArray[np.int64],
    mean_sat: float,
    mean_val: float,
    area_px: float,
    frame: Frame,
) -> tuple[float, ...]:
    """Feature vector of a region for matching objects across observations.

    Parameters
    ----------
    hue_hist
        Histogram of the region's OpenCV ``HSV_FULL`` hue codes, shape (256,).
    mean_sat, mean_val
        Mean saturation and value (0-255) of the region.
    area_px
        Region area in full-resolution pixels.
    frame
        The frame the region comes from (for lighting and image size).

    Returns
    -------
    tuple of float
        ``HUE_BINS`` normalized hue-histogram bins, then mean saturation (0-1),
        mean value relative to the table's value, and the region's side length
        relative to the image diagonal (``sqrt(area) / diag``): 19 numbers.
    """
    bins = np.asarray(hue_hist[:256], dtype=np.float64).reshape(HUE_BINS, -1).sum(axis=1)
    bins /= max(1.0, float(bins.sum()))
    # plain floats (tolist, math.sqrt): the same values as numpy's, fewer calls
    return (
        *bins.tolist(),
        mean_sat / 255.0,
        mean_val / max(1.0, frame.background_value),
        math.sqrt(area_px) / _diagonal(frame.image.shape[1], frame.image.shape[0]),
    )


@lru_cache(maxsize=8)
def _diagonal(width: int, height: int) -> float:
    """The image diagonal, pixels (``numpy.hypot``, once per image size)."""
    return float(np.hypot(width, height))


def _blob(
    sub: NDArray[np.bool_],
    top: NDArray[np.bool_],
    origin: tuple[int, int],
    hue_hist: NDArray[np.int64],
    name: str,
    median_hue: float,
    frame: Frame,
) -> Kept:
    """A blob (label 0, set later) from a region and its top face, with its sort key."""
    x, y = origin
    bh, bw = sub.shape
    s = frame.scale
    sub8 = sub.view(np.uint8)
    bx, by, bbw, bbh = cv2.boundingRect(sub8)
    tmom = cv2.moments(top.view(np.uint8), binaryImage=True)
    if tmom["m00"] <= 0:  # pragma: no cover - top_face keeps the brightest pixels
        tmom = cv2.moments(sub8, binaryImage=True)
    # Frame.to_full in plain floats (the same operations, no arrays)
    half = (s - 1) / 2.0
    u = (tmom["m10"] / tmom["m00"] + x) * s + half
    v = (tmom["m01"] / tmom["m00"] + y) * s + half
    area_full = float(hue_hist.sum()) * s * s
    _, mean_s, mean_v, _ = cv2.mean(frame.hsv[y : y + bh, x : x + bw], mask=sub8)
    blob = Blob(
        color=name,
        hue_deg=median_hue,
        pixel=(float(u), float(v)),
        area_px=area_full,
        bbox=((bx + x) * s, (by + y) * s, bbw * s, bbh * s),
        label=0,
        features=blob_features(hue_hist, mean_s, mean_v, area_full, frame),
    )
    return (name, float(u), float(v)), sub, (x, y), blob


def motion_window(
    blobs: Sequence[Blob], motion: NDArray[np.uint8], scale: int, margin: int = ROI_MARGIN_PX
) -> Window | None:
    """The region of interest of a later image: the motion mask's bounding box,
    joined with the box of every earlier object it touches, grown by ``margin``
    (analysis pixels); ``None`` when nothing moved."""
    pts = cv2.findNonZero(motion)
    if pts is None:
        return None
    x0, y0, w, h = cv2.boundingRect(pts)
    x1, y1 = x0 + w, y0 + h
    for b in blobs:
        u, v, bw, bh = (c // scale for c in b.bbox)
        if cv2.countNonZero(motion[max(0, v - 1) : v + bh + 1, max(0, u - 1) : u + bw + 1]):
            x0, y0 = min(x0, u), min(y0, v)
            x1, y1 = max(x1, u + bw), max(y1, v + bh)
    hh, ww = motion.shape
    return (
        slice(max(0, y0 - margin), min(hh, y1 + margin)),
        slice(max(0, x0 - margin), min(ww, x1 + margin)),
    )


def find_objects_frame(
    frame: Frame,
    *,
    palette: Palette = DEFAULT_PALETTE,
    min_area_px: float = MIN_AREA_PX,
    min_saturation: int = MIN_SATURATION,
    min_value_fraction: float = MIN_VALUE_FRACTION,
    unchanged_from: Detections | None = None,
    motion: NDArray[np.uint8] | None = None,
) -> Detections:
    """Find every coloured object in a prepared frame.

    Parameters
    ----------
    frame
        The prepared image.
    palette
        Colours to name objects by.
    min_area_px
        Smallest region kept, full-resolution pixels.
    min_saturation, min_value_fraction
        See :func:`object_mask`.
    unchanged_from, motion
        Objects of an earlier image of the same view and the motion mask between
        the two (:func:`vsl_sp.perception.subtraction.motion_mask`). An earlier
        object with no motion anywhere in its bounding box (grown by a pixel) is
        the same object in the same place: it is taken over as it was, and only
        the rest of the image is analysed.

    Returns
    -------
    Detections
        Blobs sorted by colour name then ``u``, and their label image.
    """
    kept: list[Kept] = []
    window: Window | None = None
    if unchanged_from is not None and motion is not None:
        # only where the images differ: everything else is taken over
        window = motion_window(unchanged_from.blobs, motion, frame.scale)
    if window is None:
        mask = object_mask(
            frame, min_saturation=min_saturation, min_value_fraction=min_value_fraction
        )
    else:
        mask = np.zeros(frame.hsv.shape[:2], np.uint8)
        mask[window] = object_mask(
            frame,
            min_saturation=min_saturation,
            min_value_fraction=min_value_fraction,
            window=window,
        )
    if unchanged_from is not None and motion is not None:
        kept = take_over(unchanged_from.blobs, unchanged_from.labels, motion, mask, frame.scale)
    oy, ox = (0, 0) if window is None else (window[0].start, window[1].start)
    n, lab, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask if window is None else np.ascontiguousarray(mask[window]),
        8,
        cv2.CV_32S,
        cv2.CCL_GRANA,
    )
    min_small = max(4.0, min_area_px / frame.scale**2)
    max_small = MAX_AREA_FRACTION * mask.size  # a coloured table or wall is no object
    max_h, max_w = (MAX_EXTENT_FRACTION * c for c in mask.shape)  # nor a coloured line
    lut = palette.hue_lut()
    hue = frame.hsv[:, :, 0]
    reliable = reliable_hue_mask(frame, window)
    regions: list[Region] = []
    hists: list[NDArray[np.int64]] = []
    n_classes = len(palette.names) + 1
    for i in range(1, n):
        lx, ly, bw, bh, area = (int(c) for c in stats[i])
        if area < min_small or area > max_small:
            continue
        if (bw > max_w or bh > max_h) and _line_like(bw, bh, area):
            continue
        sub = lab[ly : ly + bh, lx : lx + bw] == i
        x, y = lx + ox, ly + oy
        for piece, hist in split_by_hue(sub, (x, y), hue, reliable, lut, n_classes, min_small):
            regions.append((piece, (x, y)))
            hists.append(hist)
    names_h = [naming_hist(r, hue, reliable) for r in regions]
    medians = [histogram_median_hue(h) for h in names_h]
    names = [palette.name_for_hue(m) for m in medians]
    if kept:
        bg = max(1.0, frame.background_value)
        regions, hists, names, medians, kept = absorb_into_kept(
            regions,
            hists,
            names,
            medians,
            kept,
            [mean_value(r, frame.value) / bg for r in regions],
            [k[3].features[_VALUE_FEATURE] for k in kept],
        )
    merged_regions, merged_hists, merged_names = merge_fragments(regions, hists, names, frame.value)
    if len(merged_regions) != len(regions):
        regions, hists, names = merged_regions, merged_hists, merged_names
        medians = [histogram_median_hue(naming_hist(r, hue, reliable)) for r in regions]
    val_ch = frame.value
    found: list[Kept] = []
    for (sub, (x, y)), hue_hist, name, median_hue in zip(
        regions, hists, names, medians, strict=True
    ):
        bh, bw = sub.shape
        top = top_face(sub, val_ch[y : y + bh, x : x + bw])
        parts = split_by_top_faces(sub, top, min_small)
        if len(parts) == 1:
            found.append(_blob(sub, top, (x, y), hue_hist, name, median_hue, frame))
            continue
        hbox = hue[y : y + bh, x : x + bw]
        for part, part_top in parts:
            phist = np.bincount(hbox[part], minlength=256)
            pmed = histogram_median_hue(naming_hist((part, (x, y)), hue, reliable))
            found.append(
                _blob(part, part_top, (x, y), phist, palette.name_for_hue(pmed), pmed, frame)
            )
    found.extend(kept)
    found.sort(key=lambda f: f[0])
    labels = np.zeros(hue.shape, dtype=np.int32)
    blobs: list[Blob] = []
    for idx, (_, sub, (x, y), blob) in enumerate(found, start=1):
        bh, bw = sub.shape
        labels[y : y + bh, x : x + bw][sub] = idx
        blobs.append(replace(blob, label=idx))
    return Detections(tuple(blobs), labels)
