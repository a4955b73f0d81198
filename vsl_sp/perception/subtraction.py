"""The one moved object, by background subtraction between pre and post.

1. Both images are brought to the same brightness (gain from each table's
   median value), so a global lighting change is not motion.
2. ``absdiff`` of the normalized images, thresholded on the largest channel
   difference and opened with a 3x3 square, is the *motion mask*.
3. Objects (coloured regions, :mod:`vsl_sp.perception.objects`) are found in
   both images. An object *stayed* if the other image has an object of the
   same hue covering the same pixels (intersection over union at least
   :data:`STAYED_IOU`); it *moved* if it did not stay and the motion mask
   covers at least :data:`MOVED_FRACTION` of it. The pre-image region of a
   moved object is where it was, the post-image region where it is; the
   colour of each region tells which is which.
4. Moved pre and post regions are paired by hue, then by distance. Exactly one
   pair must remain.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import NothingMovedError, PerceptionError, SeveralMovedError
from vsl_sp.perception.colors import hue_distance
from vsl_sp.perception.frame import Frame
from vsl_sp.perception.objects import Detections
from vsl_sp.perception.types import Blob

MOTION_THRESHOLD = 45
"""Largest per-channel difference (0-255, after brightness normalization) that is motion."""

MOVED_FRACTION = 0.3
"""Fraction of an object's region the motion mask must cover for it to have moved."""

STAYED_IOU = 0.6
"""Overlap (IoU) with a same-hue object in the other image above which an object stayed."""

SAME_HUE_DEG = 20.0
"""Hues closer than this are the same object's colour across the two images."""

VISIBLE_INSIDE = 0.7
"""A partly hidden object's post region lies at least this much within its pre region."""

MIN_VISIBLE = 0.1
"""...and shows at least this fraction of it."""

HIDDEN_FRACTION = 0.6
"""Most (this fraction) of what is missing of it is covered by an object of another hue."""

SHIFTED_FRACTION = 0.1
"""A same-hue post object overlapping a pre object is that object displaced, not
the same one in place, when motion both uncovered table where it was and covered
table where it was not, each over at least this fraction of the pre object: a
cube slid by a centimetre still overlaps itself (IoU 0.6) but gains and loses a
strip of its side (17 % or more); a cube partly hidden or revealed by another
only loses or gains pixels of that other, and one in place neither."""

_REFERENCE_VALUE = 160.0
_KERNEL3 = np.ones((3, 3), np.uint8)


def motion_mask(pre: Frame, post: Frame, *, threshold: int = MOTION_THRESHOLD) -> NDArray[np.uint8]:
    """Pixels that changed between pre and post, after brightness normalization.

    Parameters
    ----------
    pre, post
        Frames of the same size.
    threshold
        See :data:`MOTION_THRESHOLD`.

    Returns
    -------
    numpy.ndarray
        Mask at analysis resolution, shape (h, w), uint8 in {0, 1}.
    """
    a = cv2.convertScaleAbs(pre.small, alpha=_REFERENCE_VALUE / max(1.0, pre.background_value))
    b = cv2.convertScaleAbs(post.small, alpha=_REFERENCE_VALUE / max(1.0, post.background_value))
    # largest channel difference (split into planes: cheaper than strided channel views)
    c0, c1, c2 = cv2.split(cv2.absdiff(a, b))
    diff = cv2.max(cv2.max(c0, c1), c2)
    _, mask = cv2.threshold(diff, threshold, 1, cv2.THRESH_BINARY)
    return np.asarray(cv2.morphologyEx(mask, cv2.MORPH_OPEN, _KERNEL3), dtype=np.uint8)


@dataclass(frozen=True)
class Motion:
    """The moved object's region in each image.

    Attributes
    ----------
    pre
        The object where it was (pre image).
    post
        The object where it is (post image).
    changed_px
        Pixels of the motion mask, full resolution (for diagnostics).
    occluded
        Pre-image objects hidden entirely in the post image by another object
        (where they were, the post image shows a different colour): not moved,
        not vanished; their zone is the last one seen.
    """

    pre: Blob
    post: Blob
    changed_px: int
    occluded: tuple[Blob, ...] = ()


_Box = tuple[slice, slice]


def _small_box(blob: Blob, scale: int) -> _Box:
    """The blob's bounding box at analysis resolution, as array slices (rows, cols)."""
    u, v, w, h = (c // scale for c in blob.bbox)
    return slice(v, v + h), slice(u, u + w)


def _hue_gap(a: float, b: float) -> float:
    """:func:`~vsl_sp.perception.colors.hue_distance` of two scalar hues, in plain
    floats (the same value; called for every pre/post pair of objects)."""
    d = abs((a - b) % 360.0)
    return min(d, 360.0 - d)


def _same_hue(a: Blob, b: Blob) -> bool:
    return a.color == b.color or _hue_gap(a.hue_deg, b.hue_deg) <= SAME_HUE_DEG


def _visibility(
    pre: Detections,
    post: Detections,
    boxes_pre: list[_Box],
    regions_pre: list[NDArray[np.bool_]],
    same: list[list[bool]] | None = None,
) -> list[tuple[dict[int, int], int]]:
    """Per pre object: post labels of its own hue over its region (label -> pixels),
    and its pixels now covered by post objects of another hue (hidden by them).

    ``same[i][j]`` is :func:`_same_hue` of pre object ``i`` and post object ``j``
    (0-based), if already known."""
    out = []
    for i, (p, box, reg) in enumerate(zip(pre.blobs, boxes_pre, regions_pre, strict=True)):
        under = post.labels[box][reg]
        counts = np.bincount(under, minlength=len(post.blobs) + 1)
        own: dict[int, int] = {}
        hidden = 0
        for j in np.flatnonzero(counts[1:]).tolist():
            like = _same_hue(p, post.blobs[j]) if same is None else same[i][j]
            if like:
                own[j + 1] = int(counts[j + 1])
            else:
                hidden += int(counts[j + 1])
        out.append((own, hidden))
    return out


def _still_visible(
    i: int,
    same: list[int],
    regions_pre: list[NDArray[np.bool_]],
    areas_post: list[int],
    visibility: tuple[dict[int, int], int],
    area_pre: int | None = None,
) -> set[int] | None:
    """Post labels showing what is still visible of pre object ``i`` (partly hidden),
    or ``None`` if it is not seen where it was.

    The object stayed if same-hue post regions lie (almost) entirely within
    where it was, and most of what is missing of it is now covered by an
    object of another hue: it shrank only where something came in front of it.
    ``area_pre`` is its pixel count, if already known.
    """
    own, hidden = visibility
    area = float(regions_pre[i].sum() if area_pre is None else area_pre)
    seen: set[int] = set()
    inside = 0
    for j, n in own.items():
        q_area = float(areas_post[j - 1])
        if j - 1 in same and n >= VISIBLE_INSIDE * q_area:
            seen.add(j)
            inside += n
    if not seen or inside < MIN_VISIBLE * area:
        return None
    missing = area - inside
    if missing > (1.0 - STAYED_IOU) * area and hidden < HIDDEN_FRACTION * missing:
        return None
    return seen


def find_moved(
    pre: Detections,
    post: Detections,
    mask: NDArray[np.uint8],
    *,
    scale: int,
    stayed_iou: float = STAYED_IOU,
    moved_fraction: float = MOVED_FRACTION,
) -> Motion:
    """The one object that moved between two observations.

    Parameters
    ----------
    pre, post
        Objects of the pre and post images (label images of the same shape as
        ``mask``).
    mask
        Motion mask from :func:`motion_mask`, shape (h, w).
    scale
        Analysis downscale factor of the frames (``Frame.scale``).
    stayed_iou, moved_fraction
        See :data:`STAYED_IOU`, :data:`MOVED_FRACTION`.

    Raises
    ------
    NothingMovedError
        No object moved.
    SeveralMovedError
        More than one object moved; ``details["colors"]`` names them.
    PerceptionError
        One object vanished or appeared without a counterpart.
    """
    moving = mask.astype(bool)
    changed_px = int(np.count_nonzero(moving)) * scale * scale
    boxes_pre = [_small_box(b, scale) for b in pre.blobs]
    boxes_post = [_small_box(b, scale) for b in post.blobs]
    regions_pre = [pre.labels[sl] == b.label for b, sl in zip(pre.blobs, boxes_pre, strict=True)]
    regions_post = [
        post.labels[sl] == b.label for b, sl in zip(post.blobs, boxes_post, strict=True)
    ]
    areas_pre = [int(np.count_nonzero(r)) for r in regions_pre]
    areas_post = [int(np.count_nonzero(r)) for r in regions_post]
    # same hue, per (pre, post) pair of objects (0-based)
    same_hue = [[_same_hue(p, q) for q in post.blobs] for p in pre.blobs]
    ious: dict[tuple[int, int], float] = {}

    def iou(i: int, j: int) -> float:
        """Overlap of pre blob i and post blob j (0-based), on their label masks."""
        if (i, j) in ious:
            return ious[i, j]
        a, b = boxes_pre[i], boxes_post[j]
        r0, r1 = max(a[0].start, b[0].start), min(a[0].stop, b[0].stop)
        c0, c1 = max(a[1].start, b[1].start), min(a[1].stop, b[1].stop)
        if r0 >= r1 or c0 >= c1:
            ious[i, j] = 0.0
            return 0.0
        ra, rb = regions_pre[i], regions_post[j]
        inter = int(
            np.count_nonzero(
                ra[r0 - a[0].start : r1 - a[0].start, c0 - a[1].start : c1 - a[1].start]
                & rb[r0 - b[0].start : r1 - b[0].start, c0 - b[1].start : c1 - b[1].start]
            )
        )
        na, nb = areas_pre[i], areas_post[j]
        ious[i, j] = inter / max(1, na + nb - inter)
        return ious[i, j]

    def moved(
        regions: list[NDArray[np.bool_]], boxes: list[_Box], areas: list[int], k: int
    ) -> bool:
        return int(np.count_nonzero(moving[boxes[k]] & regions[k])) >= moved_fraction * areas[k]

    def shifted(i: int, j: int) -> bool:
        """Pre blob i and post blob j (0-based) are one object displaced a little."""
        least = SHIFTED_FRACTION * areas_pre[i]
        if np.count_nonzero(moving[boxes_pre[i]]) < least:
            return False  # it lost no strip to motion (the common case: it stayed)
        a, b = boxes_pre[i], boxes_post[j]
        rows = slice(min(a[0].start, b[0].start), max(a[0].stop, b[0].stop))
        cols = slice(min(a[1].start, b[1].start), max(a[1].stop, b[1].stop))
        was = pre.labels[rows, cols] == pre.blobs[i].label
        now = post.labels[rows, cols] == post.blobs[j].label
        moving_box = moving[rows, cols]
        gained = now & ~was & (pre.labels[rows, cols] == 0) & moving_box
        lost = was & ~now & (post.labels[rows, cols] == 0) & moving_box
        return int(np.count_nonzero(gained)) >= least and int(np.count_nonzero(lost)) >= least

    hidden_by = _visibility(pre, post, boxes_pre, regions_pre, same_hue)
    stayed_pre: set[int] = set()
    stayed_post: set[int] = set()
    occluded: list[int] = []
    shifted_pre: set[int] = set()
    shifted_post: set[int] = set()
    for i in range(len(pre.blobs)):
        displaced = {
            j for j in range(len(post.blobs)) if same_hue[i][j] and iou(i, j) > 0 and shifted(i, j)
        }
        if displaced:
            shifted_pre.add(i + 1)
            shifted_post.update(j + 1 for j in displaced)
        same = [j for j in range(len(post.blobs)) if same_hue[i][j] and j not in displaced]
        kept = [j for j in same if iou(i, j) >= stayed_iou]
        if kept:
            stayed_pre.add(i + 1)
            stayed_post.update(j + 1 for j in kept)
            continue
        seen = _still_visible(i, same, regions_pre, areas_post, hidden_by[i], areas_pre[i])
        if seen is not None:
            stayed_pre.add(i + 1)
            stayed_post.update(seen)
        elif hidden_by[i][1] >= HIDDEN_FRACTION * float(areas_pre[i]):
            occluded.append(i + 1)
    P = [
        i + 1
        for i in range(len(pre.blobs))
        if i + 1 not in stayed_pre
        and i + 1 not in occluded
        and (i + 1 in shifted_pre or moved(regions_pre, boxes_pre, areas_pre, i))
    ]
    Q = [
        j + 1
        for j in range(len(post.blobs))
        if j + 1 not in stayed_post
        and (j + 1 in shifted_post or moved(regions_post, boxes_post, areas_post, j))
        and not any(
            same_hue[i][j] and iou(i, j) >= stayed_iou and j + 1 not in shifted_post
            for i in range(len(pre.blobs))
        )
    ]
    candidates: list[tuple[int, float, float, int, int]] = []
    for i in P:
        for j in Q:
            p, q = pre.blobs[i - 1], post.blobs[j - 1]
            if same_hue[i - 1][j - 1]:
                dist = float(np.hypot(p.pixel[0] - q.pixel[0], p.pixel[1] - q.pixel[1]))
                hue_d = float(hue_distance(p.hue_deg, q.hue_deg))
                candidates.append((0 if p.color == q.color else 1, hue_d, dist, i, j))
    candidates.sort()
    pairs: list[tuple[int, int]] = []
    used_p: set[int] = set()
    used_q: set[int] = set()
    for *_, i, j in candidates:
        if i not in used_p and j not in used_q:
            pairs.append((i, j))
            used_p.add(i)
            used_q.add(j)
    vanished = [pre.blobs[i - 1].color for i in P if i not in used_p]
    appeared = [post.blobs[j - 1].color for j in Q if j not in used_q]
    moved_colors = [post.blobs[j - 1].color for _, j in pairs]
    total = len(pairs) + len(vanished) + len(appeared)
    details = {
        "moved": moved_colors,
        "vanished": vanished,
        "appeared": appeared,
        "changed_px": changed_px,
    }
    if total == 0:
        extra = f" ({changed_px} px changed, but no coloured object moved)" if changed_px else ""
        raise NothingMovedError(
            f"nothing moved between the pre and post images{extra}", details=details
        )
    if total > 1:
        names = (
            moved_colors
            + [f"{c} (vanished)" for c in vanished]
            + [f"{c} (appeared)" for c in appeared]
        )
        raise SeveralMovedError(
            f"{total} objects moved between the pre and post images: {', '.join(names)}; "
            "exactly one may move per operation",
            details={**details, "colors": names},
        )
    if vanished:
        raise PerceptionError(
            f"the {vanished[0]} object left the view (no post-action region found)",
            details=details,
        )
    if appeared:
        raise PerceptionError(
            f"a {appeared[0]} object appeared without a pre-action region",
            details=details,
        )
    i, j = pairs[0]
    hidden = tuple(pre.blobs[k - 1] for k in occluded)
    return Motion(pre.blobs[i - 1], post.blobs[j - 1], changed_px, hidden)


__all__ = [
    "MOTION_THRESHOLD",
    "MOVED_FRACTION",
    "SAME_HUE_DEG",
    "SHIFTED_FRACTION",
    "STAYED_IOU",
    "Motion",
    "find_moved",
    "motion_mask",
]
