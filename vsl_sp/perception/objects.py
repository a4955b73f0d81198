"""Every coloured object (cube) in one image.

Objects are saturated regions on a grey (low-saturation) table: saturation
and hue do not change when the light gets brighter or dimmer, so the same
thresholds work under different lighting. Touching objects of different
palette colours are split by hue class (only between distinct hue modes, not
across a window boundary that one cube's hue happens to sit on),
same-coloured ones overlapping in an oblique view by their top faces, and
shaded side-face fragments join their cube (:mod:`vsl_sp.perception.regions`).
Objects must be clearly coloured; grey, white or black objects are not detected
(the borderline is black).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.colors import (
    DEFAULT_PALETTE,
    Palette,
    histogram_median_hue,
    hue_distance,
    hue_within,
)
from vsl_sp.perception.frame import LOW_SATURATION, Frame
from vsl_sp.perception.regions import (
    TOP_FACE_FRACTION,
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

MIN_SATURATION = 90
"""HSV saturation (0-255) from which a pixel belongs to a coloured object."""

MIN_VALUE_FRACTION = 0.25
"""Object pixels must be at least this fraction of the table's brightness."""

MIN_AREA_PX = 120.0
"""Smallest object region, full-resolution pixels (a 5 cm cube spans far more)."""

TABLE_HUE_MARGIN_DEG = 20.0
"""On a saturated table, object pixels differ from its hue by more than this..."""

TABLE_SAT_MARGIN = 60
"""...or are more saturated than it by more than this (0-255)."""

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

MIN_SPLIT_HUE_GAP_DEG = 9.0
"""A region is split by hue class only between classes whose pixels' median hues
(within the region) are at least this far apart: one cube whose hue lies near
the boundary of two palette windows has pixels on both sides but a single hue
mode, and stays whole. Neighbouring palette hues are 26 degrees or more apart
(orange and yellow), and cubes 8 degrees off them towards each other are 10
degrees apart; classes mostly unclipped are placed by their unclipped pixels
(:data:`RELIABLE_CLASS_FRACTION`), so a clipped face's false hue does not split
its cube."""

RELIABLE_CLASS_FRACTION = 0.3
"""A hue class of a region with at least this fraction of its pixels unclipped
is placed on the hue circle by those (for splitting touching cubes apart)."""

SPLIT_CLASS_FRACTION = 0.06
"""A hue class takes part in splitting a region when it holds at least this
fraction of its pixels (and the smallest object's area): what is still visible
of a cube partly hidden by another, or a small cube touching several big ones,
is a small share of their joint region."""

CLIP_VALUE = 245
"""A pixel with a channel at or above this (0-255) is clipped: a lit face brighter
than the sensor's range loses its brightest channel, and its hue turns towards
the next primary (a bright orange face reads yellow). Such pixels, and their
neighbours, do not name a colour."""

MIN_RELIABLE_FRACTION = 0.03
"""A region is named by its unclipped pixels when they are at least this fraction
of it and 8 pixels (else by all its pixels): seen from above, a clipped cube
shows little more than the unclipped rim of its side faces."""

_KERNEL3 = np.ones((3, 3), np.uint8)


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


Window = tuple[slice, slice]
"""A rectangle of the analysis image as ``(rows, cols)`` slices."""

ROI_MARGIN_PX = 8
"""The region of interest of a later image is the motion's bounding box, with every
earlier object it touches, grown by this (analysis pixels)."""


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
    w, h = frame.size
    return (
        *(float(x) for x in bins),
        mean_sat / 255.0,
        mean_val / max(1.0, frame.background_value),
        float(np.sqrt(area_px) / np.hypot(w, h)),
    )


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
    u, v = frame.to_full(np.array([tmom["m10"] / tmom["m00"] + x, tmom["m01"] / tmom["m00"] + y]))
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


def hue_class_groups(
    hist: NDArray[np.int64],
    lut: NDArray[np.uint8],
    classes: list[int],
    min_gap_deg: float = MIN_SPLIT_HUE_GAP_DEG,
    reliable_hist: NDArray[np.int64] | None = None,
) -> list[list[int]]:
    """Group a region's hue classes that belong to one hue mode.

    Parameters
    ----------
    hist
        Counts of the region's OpenCV ``HSV_FULL`` hue codes, shape (256,).
    lut
        Hue code to class index, shape (256,) (:meth:`Palette.hue_lut`).
    classes
        The classes to group (each holds a good share of the region's pixels).
    min_gap_deg
        Classes whose pixels' median hues are closer than this are one group.
    reliable_hist
        The same counts over the region's unclipped pixels only
        (:func:`reliable_hue_mask`): a class whose pixels are mostly unclipped
        (:func:`_enough_reliable`) takes its median from them.

    Returns
    -------
    list of list of int
        Groups of classes (single linkage on the median hues), each sorted, in
        order of their first class.
    """
    medians = []
    for k in classes:
        own = np.where(lut == k, hist, 0)
        if reliable_hist is not None:
            rel = np.where(lut == k, reliable_hist, 0)
            if int(rel.sum()) >= RELIABLE_CLASS_FRACTION * int(own.sum()):
                own = rel
        medians.append(histogram_median_hue(own))
    group = list(range(len(classes)))
    for i in range(len(classes)):
        for j in range(i + 1, len(classes)):
            if float(hue_distance(medians[i], medians[j])) < min_gap_deg:
                gi, gj = group[i], group[j]
                group = [gi if g == gj else g for g in group]
    out: dict[int, list[int]] = {}
    for k, g in zip(classes, group, strict=True):
        out.setdefault(g, []).append(k)
    return [sorted(v) for v in out.values()]


def reliable_hue_mask(frame: Frame, window: Window | None = None) -> NDArray[np.bool_]:
    """Pixels whose hue is trustworthy: no channel clipped (:data:`CLIP_VALUE`) at the
    pixel or next to it (analysis resolution, bool; only within ``window`` if
    given, True elsewhere)."""
    hsv = frame.hsv if window is None else frame.hsv[window]
    rgb_max = np.ascontiguousarray(hsv[:, :, 2])  # HSV value is max(R, G, B)
    _, clipped = cv2.threshold(rgb_max, CLIP_VALUE - 1, 1, cv2.THRESH_BINARY)
    rel = np.asarray(cv2.dilate(clipped, _KERNEL3) == 0)
    if window is None:
        return rel
    out = np.ones(frame.hsv.shape[:2], dtype=bool)
    out[window] = rel
    return out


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


def naming_hist(
    region: Region, hue: NDArray[np.uint8], reliable: NDArray[np.bool_]
) -> NDArray[np.int64]:
    """Hue histogram (256 codes) that names a region: of its reliable pixels
    (:func:`reliable_hue_mask`) when there are enough of them
    (:data:`MIN_RELIABLE_FRACTION`), else of all of them."""
    sub, (x, y) = region
    bh, bw = sub.shape
    hbox = hue[y : y + bh, x : x + bw]
    rel = sub & reliable[y : y + bh, x : x + bw]
    if _enough_reliable(int(np.count_nonzero(rel)), int(np.count_nonzero(sub))):
        return np.bincount(hbox[rel], minlength=256)
    return np.bincount(hbox[sub], minlength=256)


def _enough_reliable(n_reliable: int, n: int) -> bool:
    """Whether ``n_reliable`` unclipped pixels of a region of ``n`` can name it."""
    return n_reliable >= max(8.0, MIN_RELIABLE_FRACTION * n)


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
        hbox = hue[y : y + bh, x : x + bw]
        hist = np.bincount(hbox[sub], minlength=256)
        counts = np.bincount(lut, weights=hist, minlength=n_classes)
        floor = max(min_small, SPLIT_CLASS_FRACTION * area)
        major = [k for k in range(1, n_classes) if counts[k] >= floor]
        if len(major) > 1:
            rel = sub & reliable[y : y + bh, x : x + bw]
            rhist = np.bincount(hbox[rel], minlength=256)
            groups = hue_class_groups(hist, lut, major, reliable_hist=rhist)
        else:
            groups = [major]
        if len(groups) <= 1:
            regions.append((sub, (x, y)))
            hists.append(hist)
            continue
        cls_box = lut[hbox]
        for ks in groups:
            part = (sub & np.isin(cls_box, ks)).astype(np.uint8)
            part = cv2.morphologyEx(part, cv2.MORPH_OPEN, _KERNEL3)
            m, plab, pstats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
                part, 8, cv2.CV_32S, cv2.CCL_GRANA
            )
            for j in range(1, m):
                if pstats[j, cv2.CC_STAT_AREA] >= min_small:
                    piece = plab == j
                    regions.append((piece, (x, y)))
                    hists.append(np.bincount(hbox[piece], minlength=256))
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
            [mean_value(r, frame.hsv[:, :, 2]) / bg for r in regions],
            [k[3].features[_VALUE_FEATURE] for k in kept],
        )
    merged_regions, merged_hists, merged_names = merge_fragments(
        regions, hists, names, frame.hsv[:, :, 2]
    )
    if len(merged_regions) != len(regions):
        regions, hists, names = merged_regions, merged_hists, merged_names
        medians = [histogram_median_hue(naming_hist(r, hue, reliable)) for r in regions]
    val_ch = frame.hsv[:, :, 2]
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


__all__ = [
    "CLIP_VALUE",
    "HUE_BINS",
    "MAX_AREA_FRACTION",
    "MAX_EXTENT_FRACTION",
    "MIN_AREA_PX",
    "MIN_RELIABLE_FRACTION",
    "MIN_SATURATION",
    "MIN_SPLIT_HUE_GAP_DEG",
    "MIN_VALUE_FRACTION",
    "RELIABLE_CLASS_FRACTION",
    "ROI_MARGIN_PX",
    "SPLIT_CLASS_FRACTION",
    "TABLE_HUE_MARGIN_DEG",
    "TABLE_SAT_MARGIN",
    "TOP_FACE_FRACTION",
    "Detections",
    "blob_features",
    "find_objects_frame",
    "hue_class_groups",
    "merge_fragments",
    "motion_window",
    "naming_hist",
    "object_mask",
    "reliable_hue_mask",
    "split_by_top_faces",
    "top_face",
]
