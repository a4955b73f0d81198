"""Splitting and joining object regions (analysis resolution).

A cube seen by a camera is its lit top face plus shaded side faces. These
helpers find the top face, split one region holding several same-coloured
cubes by their top faces, join small shaded fragments to the cube next to
them, and take over objects untouched by motion from an earlier image.

A region is a boolean mask cropped to its bounding box plus the box's origin
``(x, y)``, in analysis-resolution pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.types import Blob

TOP_FACE_FRACTION = 0.85
"""Pixels at least this fraction of a region's 90th-percentile value form its top face."""

SHADED_FRACTION = 0.8
"""A same-coloured neighbour darker than this fraction of a region is its shaded face."""

_KERNEL3 = np.ones((3, 3), np.uint8)


def top_face(region: NDArray[np.bool_], value: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """The brightest part of a region: a cube's top face under light from above.

    Parameters
    ----------
    region
        The object's pixels, shape (h, w), bool.
    value
        HSV value (0-255) over the same window, shape (h, w), uint8.

    Returns
    -------
    numpy.ndarray
        Pixels of ``region`` at least :data:`TOP_FACE_FRACTION` as bright as its
        90th-percentile value, shape (h, w), bool. Side faces, shaded, drop out, so
        the centroid is the top face's centre whatever the viewing angle.
    """
    vals = value[region]
    # the 90th percentile as the histogram's cumulative count defines it: the
    # ceil(0.9 n)-th smallest value (a partial sort, no histogram)
    k = math.ceil(0.9 * vals.size) - 1
    p90 = int(np.partition(vals, k)[k]) if vals.size else 0
    # integer values: ``value >= f`` is ``value >= ceil(f)``
    return region & (value >= math.ceil(TOP_FACE_FRACTION * p90))


MERGE_GAP_PX = 3
"""Fragments of one colour closer than this (analysis pixels) to a bigger region join it."""

Region = tuple[NDArray[np.bool_], tuple[int, int]]
"""A region's mask within its bounding box, and the box's origin ``(x, y)``."""


def mean_value(region: Region, value: NDArray[np.uint8]) -> float:
    """Mean HSV value (0-255) of a region's pixels in the value channel (h, w)."""
    sub, (x, y) = region
    box = value[y : y + sub.shape[0], x : x + sub.shape[1]]
    return float(cv2.mean(box, mask=sub.view(np.uint8))[0])


def _fragment_of(area: int, darkness: float, host_area: int, host_darkness: float) -> bool:
    """A region is a fragment of a host: at most half its size, or clearly darker
    (a shaded side face beside a lit top face); darkness is mean value, any scale."""
    return host_area >= 2 * area or darkness < SHADED_FRACTION * host_darkness


def merge_fragments(
    regions: list[Region],
    hists: list[NDArray[np.int64]],
    names: list[str],
    value: NDArray[np.uint8] | None = None,
) -> tuple[list[Region], list[NDArray[np.int64]], list[str]]:
    """Join same-colour fragments to the region next to them.

    A cube's shaded side face can come out as a separate region of the same hue
    (noise at low brightness breaks it off). A region whose bounding box is
    within :data:`MERGE_GAP_PX` of a same-coloured region's is merged into it
    if it is at most half its size, or (given ``value``) clearly darker: mean
    value below :data:`SHADED_FRACTION` of the other's.

    Parameters
    ----------
    regions
        Regions at analysis resolution.
    hists
        Hue histogram of each region (256 HSV_FULL hue codes).
    names
        Colour name of each region.
    value
        HSV value channel of the frame, shape (h, w), for the darkness rule.

    Returns
    -------
    tuple
        The merged regions, their hue histograms and names.
    """
    if len(set(names)) == len(names):
        return regions, hists, names
    areas = [int(h.sum()) for h in hists]
    boxes = [(x, y, x + sub.shape[1], y + sub.shape[0]) for sub, (x, y) in regions]
    dark = [mean_value(r, value) if value is not None else 1.0 for r in regions]
    order = sorted(range(len(regions)), key=lambda i: areas[i])
    merged: dict[int, int] = {}
    for i in order:
        best = None
        for j in range(len(regions)):
            if j == i or j in merged or names[j] != names[i] or areas[j] < areas[i]:
                continue
            if not _fragment_of(areas[i], dark[i], areas[j], dark[j]):
                continue
            a, b = boxes[i], boxes[j]
            gap = max(a[0] - b[2], b[0] - a[2], a[1] - b[3], b[1] - a[3])
            if gap <= MERGE_GAP_PX and (best is None or areas[j] > areas[best]):
                best = j
        if best is not None:
            merged[i] = best
    if not merged:
        return regions, hists, names

    def root(i: int) -> int:
        while i in merged:
            i = merged[i]
        return i

    groups: dict[int, list[int]] = {}
    for i in range(len(regions)):
        groups.setdefault(root(i), []).append(i)
    out: list[Region] = []
    out_hists: list[NDArray[np.int64]] = []
    out_names: list[str] = []
    for r, members in groups.items():
        out_names.append(names[r])
        out_hists.append(np.sum([hists[i] for i in members], axis=0))
        if len(members) == 1:
            out.append(regions[members[0]])
            continue
        x0 = min(boxes[i][0] for i in members)
        y0 = min(boxes[i][1] for i in members)
        x1 = max(boxes[i][2] for i in members)
        y1 = max(boxes[i][3] for i in members)
        union = np.zeros((y1 - y0, x1 - x0), dtype=bool)
        for i in members:
            sub, (x, y) = regions[i]
            union[y - y0 : y - y0 + sub.shape[0], x - x0 : x - x0 + sub.shape[1]] |= sub
        out.append((union, (x0, y0)))
    return out, out_hists, out_names


Kept = tuple[tuple[str, float, float], NDArray[np.bool_], tuple[int, int], Blob]
"""An object with its region: sort key ``(colour, u, v)``, its mask in its box,
the box origin ``(x, y)`` (analysis resolution), and the blob."""


def take_over(
    blobs: Sequence[Blob],
    labels: NDArray[np.int32],
    motion: NDArray[np.uint8],
    mask: NDArray[np.uint8],
    scale: int,
) -> list[Kept]:
    """Earlier objects untouched by motion; their pixels are cleared from ``mask``.

    Parameters
    ----------
    blobs, labels
        Objects of the earlier image and their label image (analysis resolution).
    motion
        Motion mask between the earlier and the current image, shape (h, w).
    mask
        Object mask of the current image, shape (h, w), uint8; modified in place.
    scale
        Analysis downscale factor.

    Returns
    -------
    list
        One :data:`Kept` per earlier object with no motion in its box (grown by
        one pixel).
    """
    h, w = mask.shape
    kept = []
    for blob in blobs:
        u, v, bw, bh = (c // scale for c in blob.bbox)
        x0, y0 = max(0, u - 1), max(0, v - 1)
        x1, y1 = min(w, u + bw + 1), min(h, v + bh + 1)
        if cv2.countNonZero(motion[y0:y1, x0:x1]) > 0:
            continue
        region = labels[y0:y1, x0:x1] == blob.label
        grown = cv2.dilate(region.view(np.uint8), _KERNEL3).view(bool)
        mask[y0:y1, x0:x1][grown] = 0
        kept.append(((blob.color, blob.pixel[0], blob.pixel[1]), region, (x0, y0), blob))
    return kept


def absorb_into_kept(
    regions: list[Region],
    hists: list[NDArray[np.int64]],
    names: list[str],
    medians: list[float],
    kept: list[Kept],
    darkness: list[float],
    kept_darkness: list[float],
) -> tuple[list[Region], list[NDArray[np.int64]], list[str], list[float], list[Kept]]:
    """New fragments next to a taken-over object of their colour become part of it.

    A shaded side face too dark to count in the earlier image may pass the
    thresholds in a brighter later one; it belongs to the unchanged cube beside
    it, which keeps its earlier values. Only regions clearly darker than the
    cube (mean value below :data:`SHADED_FRACTION` of its) join: a lit region
    next to a still cube is another cube (e.g. one just put there).

    Parameters
    ----------
    regions, hists, names, medians
        The new regions with their hue histograms, colour names and median hues.
    kept
        Objects taken over from the earlier image (:func:`take_over`).
    darkness, kept_darkness
        Mean value of each new region and of each kept object, both relative to
        their own image's table brightness.
    """
    out_r, out_h, out_n, out_m = [], [], [], []
    kept = list(kept)
    for region, hist, name, med, dark in zip(regions, hists, names, medians, darkness, strict=True):
        sub, (x, y) = region
        a = (x, y, x + sub.shape[1], y + sub.shape[0])
        area = int(hist.sum())
        host = None
        for k, (_, ksub, (kx, ky), blob) in enumerate(kept):
            b = (kx, ky, kx + ksub.shape[1], ky + ksub.shape[0])
            gap = max(a[0] - b[2], b[0] - a[2], a[1] - b[3], b[1] - a[3])
            # only a shaded face joins: a lit top face next to a still cube is a cube
            if (
                blob.color == name
                and gap <= MERGE_GAP_PX
                and int(ksub.sum()) >= area
                and dark < SHADED_FRACTION * kept_darkness[k]
            ):
                host = k
                break
        if host is None:
            out_r.append(region)
            out_h.append(hist)
            out_n.append(name)
            out_m.append(med)
            continue
        key, ksub, (kx, ky), blob = kept[host]
        x0, y0 = min(a[0], kx), min(a[1], ky)
        x1 = max(a[2], kx + ksub.shape[1])
        y1 = max(a[3], ky + ksub.shape[0])
        union = np.zeros((y1 - y0, x1 - x0), dtype=bool)
        union[ky - y0 : ky - y0 + ksub.shape[0], kx - x0 : kx - x0 + ksub.shape[1]] |= ksub
        union[y - y0 : y - y0 + sub.shape[0], x - x0 : x - x0 + sub.shape[1]] |= sub
        kept[host] = (key, union, (x0, y0), blob)
    return out_r, out_h, out_n, out_m, kept


def split_by_top_faces(
    region: NDArray[np.bool_], top: NDArray[np.bool_], min_area: float
) -> list[tuple[NDArray[np.bool_], NDArray[np.bool_]]]:
    """Split a region holding several same-coloured cubes, one per top face.

    Seen obliquely, two cubes of one colour can overlap in the image and form
    one region; their top faces (the brightest parts) stay apart. Top-face
    components of at least ``min_area / 2`` pixels and a third of the largest
    one each make an object; every region pixel goes to the nearest top face.

    Parameters
    ----------
    region, top
        The region and its top face (:func:`top_face`), shape (h, w), bool.
    min_area
        Smallest object area at analysis resolution, pixels.

    Returns
    -------
    list of tuple
        ``(part, part_top)`` masks, shape (h, w) each; ``[(region, top)]`` when
        there is one top face.
    """
    top8 = cv2.morphologyEx(top.view(np.uint8), cv2.MORPH_OPEN, _KERNEL3)
    n, lab, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        top8, 8, cv2.CV_32S, cv2.CCL_GRANA
    )
    if n <= 2:
        return [(region, top)]
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = [k + 1 for k, a in enumerate(areas) if a >= max(min_area / 2.0, areas.max() / 3.0)]
    if len(keep) <= 1:
        return [(region, top)]
    rr, cc = np.nonzero(region)
    # nearest top face by distance to any of its pixels (a distance map per face)
    dists = []
    for k in keep:
        face = np.where(lab == k, 0, 1).astype(np.uint8)
        dists.append(cv2.distanceTransform(face, cv2.DIST_L2, 3)[rr, cc])
    owner = np.argmin(np.stack(dists), axis=0)
    parts = []
    for idx, k in enumerate(keep):
        part = np.zeros_like(region)
        part[rr[owner == idx], cc[owner == idx]] = True
        parts.append((part, lab == k))
    return parts


__all__ = [
    "MERGE_GAP_PX",
    "SHADED_FRACTION",
    "TOP_FACE_FRACTION",
    "Kept",
    "Region",
    "absorb_into_kept",
    "mean_value",
    "merge_fragments",
    "split_by_top_faces",
    "take_over",
    "top_face",
]
