"""Hue classes within one region: splitting touching cubes, naming a region (private)."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.perception.colors import histogram_median_hue, hue_distance
from vsl_sp.perception.objects._mask import _KERNEL3
from vsl_sp.perception.regions import Region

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

MIN_RELIABLE_FRACTION = 0.03
"""A region is named by its unclipped pixels when they are at least this fraction
of it and 8 pixels (else by all its pixels): seen from above, a clipped cube
shows little more than the unclipped rim of its side faces."""

CLIP_SHIFT_DEG = 21.0
"""A hue class of a region with too few unclipped pixels to be placed on the hue
circle (:func:`_enough_reliable`: a lit face brighter than the sensor's range) is
the false hue of the nearest placed class within this distance (measured to that
class's unclipped pixels), and joins it: a clipped orange top face reads 49 degrees
(yellow) over a 32-degree side face (17 degrees); the clipped top of a yellow cube
partly hidden by an orange one, 57.7 degrees, is 25 degrees from the orange cube's
unclipped pixels and stays apart (appearance seeds 558 and 1338)."""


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
        (:data:`RELIABLE_CLASS_FRACTION`) takes its median from them; one with
        too few of them to be placed (:func:`_enough_reliable`) joins the nearest
        placed class within :data:`CLIP_SHIFT_DEG`.

    Returns
    -------
    list of list of int
        Groups of classes (single linkage on the median hues), each sorted, in
        order of their first class.
    """
    medians: list[float] = []
    placed = []
    rel_medians: dict[int, float] = {}  # where a placed class sits by its unclipped pixels
    for k in classes:
        own = np.where(lut == k, hist, 0)
        ok = True
        if reliable_hist is not None:
            rel = np.where(lut == k, reliable_hist, 0)
            n_rel, n = int(rel.sum()), int(own.sum())
            ok = _enough_reliable(n_rel, n)
            if n_rel >= RELIABLE_CLASS_FRACTION * n:
                own = rel
            elif ok:
                rel_medians[len(medians)] = histogram_median_hue(rel)
        medians.append(histogram_median_hue(own))
        placed.append(ok)
    group = list(range(len(classes)))

    def join(i: int, j: int) -> None:
        nonlocal group
        gi, gj = group[i], group[j]
        group = [gi if g == gj else g for g in group]

    for i in range(len(classes)):
        for j in range(i + 1, len(classes)):
            if float(hue_distance(medians[i], medians[j])) < min_gap_deg:
                join(i, j)
    for i in (i for i in range(len(classes)) if not placed[i]):
        near = [
            (float(hue_distance(medians[i], rel_medians.get(j, medians[j]))), j)
            for j in range(len(classes))
        ]
        near = [(d, j) for d, j in near if placed[j] and d <= CLIP_SHIFT_DEG]
        if near:
            join(min(near)[1], i)
    out: dict[int, list[int]] = {}
    for k, g in zip(classes, group, strict=True):
        out.setdefault(g, []).append(k)
    return [sorted(v) for v in out.values()]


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


def split_by_hue(
    sub: NDArray[np.bool_],
    origin: tuple[int, int],
    hue: NDArray[np.uint8],
    reliable: NDArray[np.bool_],
    lut: NDArray[np.uint8],
    n_classes: int,
    min_small: float,
) -> list[tuple[NDArray[np.bool_], NDArray[np.int64]]]:
    """One connected region split into one piece per hue mode (touching cubes of
    different colours), each with its hue histogram.

    Parameters
    ----------
    sub, origin
        The region's mask within its bounding box and the box's origin ``(x, y)``.
    hue, reliable
        The frame's hue codes and :func:`reliable_hue_mask`, shape (h, w).
    lut, n_classes
        Hue code to class index (:meth:`Palette.hue_lut`) and the number of classes
        (palette colours plus one).
    min_small
        Smallest piece kept, analysis pixels.

    Returns
    -------
    list of (mask, histogram)
        The region itself when it holds one hue mode; else its pieces (masks within
        the same box), each opened with a 3x3 square.
    """
    x, y = origin
    bh, bw = sub.shape
    area = int(np.count_nonzero(sub))
    hbox = hue[y : y + bh, x : x + bw]
    hist = np.bincount(hbox[sub], minlength=256)
    counts = np.bincount(lut, weights=hist, minlength=n_classes)
    floor = max(min_small, SPLIT_CLASS_FRACTION * area)
    major = [k for k in range(1, n_classes) if counts[k] >= floor]
    if len(major) > 1:
        rel = sub & reliable[y : y + bh, x : x + bw]
        rhist = np.bincount(hbox[rel], minlength=256)
        rcounts = np.bincount(lut, weights=rhist, minlength=n_classes)
        if any(not _enough_reliable(int(rcounts[k]), int(counts[k])) for k in major):
            # a clipped face may join a class too small to split off on its own
            major += [
                k
                for k in range(1, n_classes)
                if k not in major and _enough_reliable(int(rcounts[k]), int(counts[k]))
            ]
        groups = hue_class_groups(hist, lut, major, reliable_hist=rhist)
    else:
        groups = [major]
    if len(groups) <= 1:
        return [(sub, hist)]
    cls_box = lut[hbox]
    out: list[tuple[NDArray[np.bool_], NDArray[np.int64]]] = []
    for ks in groups:
        part = cv2.morphologyEx(
            (sub & np.isin(cls_box, ks)).astype(np.uint8), cv2.MORPH_OPEN, _KERNEL3
        )
        m, plab, pstats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
            part, 8, cv2.CV_32S, cv2.CCL_GRANA
        )
        for j in range(1, m):
            if pstats[j, cv2.CC_STAT_AREA] >= min_small:
                piece = plab == j
                out.append((piece, np.bincount(hbox[piece], minlength=256)))
    return out
