"""Finding the dark straight borderline across the table.

Dark pixels are those much darker than the table (a fraction of the median
brightness of the grey background, so the threshold follows the lighting).
A Hough transform on a min-pooled copy of the dark mask finds the dominant
straight line, robust to other dark clutter; a least-squares fit of the
dark pixels within a band around it gives the centre line, and the dark-pixel
density along it gives the stripe thickness. The far side is the side away
from the robot, which sits at the bottom centre of the image.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import AmbiguousBorderlineError, NoBorderlineError
from vsl_sp.perception.camera import CameraModel, builtin_table_polygon
from vsl_sp.perception.frame import Frame, make_frame
from vsl_sp.perception.image import Image
from vsl_sp.perception.linescore import AMBIGUITY_MARGIN, CONFIDENCE_MIN, LineScore, score_line
from vsl_sp.perception.table import polygon_mask, table_region
from vsl_sp.perception.types import Borderline

DARK_FRACTION = 0.45
"""A pixel is dark when its value is below this fraction of the table's value."""

_KERNEL3 = np.ones((3, 3), np.uint8)
_WIDE = cv2.getStructuringElement(cv2.MORPH_RECT, (9, 9))
"""Opening kernel (quarter resolution) of dark areas too wide to be the stripe."""

REFITS = 2
"""Least-squares refits on the dark pixels within the stripe's band."""

CLEAN_THICKNESS = 1.5
"""Stretches of the line darker over more than this times the stripe's thickness
(something dark touches the stripe there) are left out of the fit."""

MIN_COVERAGE = 0.5
"""The line must be visibly dark over at least this fraction of its length in the image."""


def dark_mask(frame: Frame, *, dark_fraction: float = DARK_FRACTION) -> NDArray[np.uint8]:
    """Pixels darker than ``dark_fraction`` of the table brightness.

    Computed once per frame and threshold (:meth:`Frame.memo`): detection, the
    borderline cache and the pre/post comparison all ask for it.

    Returns
    -------
    numpy.ndarray
        Mask at analysis resolution, shape (h, w), uint8 in {0, 1}, read-only.
    """
    return frame.memo(("dark_mask", float(dark_fraction)), lambda f: _dark_mask(f, dark_fraction))


def _dark_mask(frame: Frame, dark_fraction: float) -> NDArray[np.uint8]:
    thr = max(8.0, dark_fraction * frame.background_value)
    _, mask = cv2.threshold(frame.value, thr, 1, cv2.THRESH_BINARY_INV)
    return np.asarray(mask, dtype=np.uint8)


MAX_CANDIDATES = 4
"""Distinct Hough lines scored as borderline candidates."""


def _hough_seeds(mask: NDArray[np.uint8], limit: int = MAX_CANDIDATES) -> list[tuple[float, float]]:
    """The strongest distinct Hough lines ``(rho, theta)`` of ``mask`` (analysis resolution).

    The mask is min-pooled to half size (thin lines survive), and large dark
    areas (floor, robot, shadows: anything surviving an opening wider than a
    stripe) are removed before voting, at 1 px and 2 degree resolution (the
    least-squares refinement gives the precise line). Lines within 4 degrees and
    6 px of a stronger one are the same candidate.
    """
    pooled = cv2.erode(1 - mask, np.ones((2, 2), np.uint8))  # min-pool the background
    quarter = np.ascontiguousarray(1 - pooled[::2, ::2])
    blobs = cv2.morphologyEx(quarter, cv2.MORPH_OPEN, _WIDE)
    thin = cv2.subtract(quarter, blobs)
    votes = max(8, int(0.3 * min(quarter.shape)))
    lines = cv2.HoughLines(thin, 1, np.pi / 90.0, votes)
    if lines is None or len(lines) == 0:
        return []
    seeds: list[tuple[float, float]] = []
    for rho, theta in (tuple(float(x) for x in ln[0]) for ln in lines[: 20 * limit]):
        if any(
            (abs(theta - t) < np.radians(4.0) and abs(rho - r) < 6.0)
            or (abs(abs(theta - t) - np.pi) < np.radians(4.0) and abs(rho + r) < 6.0)
            for r, t in seeds
        ):
            continue
        seeds.append((rho, theta))
        if len(seeds) >= limit:
            break
    return [(2.0 * r - 0.5 * (np.cos(t) + np.sin(t)), t) for r, t in seeds]


def _fit(points: NDArray[np.float32]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Least-squares line through ``points`` (N, 2): a point and a unit direction (du >= 0)."""
    vx, vy, x0, y0 = cv2.fitLine(points, cv2.DIST_L2, 0, 0.01, 0.01).ravel()
    d = np.array([vx, vy], dtype=np.float64)
    d /= np.linalg.norm(d)
    if d[0] < 0 or (d[0] == 0 and d[1] < 0):
        d = -d
    return np.array([x0, y0], dtype=np.float64), d


def _along_counts(
    pts: NDArray[np.float64],
    p0: NDArray[np.float64],
    d: NDArray[np.float64],
    n: NDArray[np.float64],
    band: float,
    w: int,
    h: int,
    bin_w: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Dark pixels within ``band`` of the line per ``bin_w`` of its length, and each
    point's bin: ``(counts (nbins,), idx (N,))``."""
    span = line_in_rect(p0, d, w, h)
    t = (pts - p0) @ d
    t_lo, t_hi = (
        (float(t.min()), float(t.max()))
        if span is None
        else (float((span[0] - p0) @ d), float((span[1] - p0) @ d))
    )
    nbins = max(1, int(np.ceil((t_hi - t_lo) / bin_w)))
    idx = np.clip(((t - t_lo) / bin_w).astype(np.int64), 0, nbins - 1)
    in_band = np.abs((pts - p0) @ n) < band
    return np.bincount(idx[in_band], minlength=nbins), idx


def line_in_rect(
    point: NDArray[np.float64], direction: NDArray[np.float64], width: float, height: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Where the infinite line enters and leaves the rectangle ``[0, width] x [0, height]``.

    Returns
    -------
    tuple of numpy.ndarray or None
        The two end points, each shape (2,), ordered along ``direction``; ``None``
        if the line misses the rectangle.
    """
    t_lo, t_hi = -np.inf, np.inf
    for axis, size in ((0, width), (1, height)):
        if abs(direction[axis]) < 1e-12:
            if not 0.0 <= point[axis] <= size:
                return None
            continue
        a = (0.0 - point[axis]) / direction[axis]
        b = (size - point[axis]) / direction[axis]
        t_lo, t_hi = max(t_lo, min(a, b)), min(t_hi, max(a, b))
    if t_hi <= t_lo:
        return None
    return point + t_lo * direction, point + t_hi * direction


@dataclass(frozen=True)
class _Fit:
    """A refined candidate at analysis resolution."""

    point: NDArray[np.float64]
    direction: NDArray[np.float64]
    thickness: float
    coverage: float
    crisp: float
    pixels: NDArray[np.int64]
    """Linear indices (``v * w + u``) of the stripe's dark pixels, sorted."""


def _refine(mask: NDArray[np.uint8], seed: tuple[float, float]) -> _Fit | None:
    """Least-squares centre line, thickness and coverage of the stripe near a Hough seed."""
    h, w = mask.shape
    rho, theta = seed
    normal0 = np.array([np.cos(theta), np.sin(theta)])
    band = max(4.0, 0.06 * min(w, h))
    # only dark pixels in a corridor around the Hough line matter from here on
    corridor = np.zeros_like(mask)
    foot = normal0 * rho
    along = np.array([-normal0[1], normal0[0]]) * 2.0 * (w + h)
    a, b = np.round(foot - along).astype(int), np.round(foot + along).astype(int)
    cv2.line(corridor, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), 1, int(2 * band + 3))
    nz = cv2.findNonZero(cv2.bitwise_and(mask, corridor))
    if nz is None:
        return None
    pts = nz.reshape(-1, 2).astype(np.float64)
    near = np.abs(pts @ normal0 - rho) < band
    if near.sum() < 2:
        return None
    p0, d = _fit(pts[near].astype(np.float32))
    n = np.array([-d[1], d[0]])
    pts = pts[np.abs((pts - p0) @ n) < band]  # the wide band: all that matters from here
    s = (pts - p0) @ n
    # thickness: dark pixels per unit length along the line (area density is 1 per px^2)
    bin_w = 2.0
    counts, idx = _along_counts(pts, p0, d, n, band, w, h, bin_w)
    occupied = counts[counts > 0]
    thickness = float(np.median(occupied)) / bin_w if occupied.size else 1.0
    band2 = thickness / 2.0 + 1.5
    for _ in range(REFITS):
        # the stripe's own pixels, where nothing else dark touches it: stretches of
        # the line much thicker than the stripe (a cube's shaded face or shadow next
        # to it) would pull the fit
        clean = (counts <= CLEAN_THICKNESS * thickness * bin_w + 1.0)[idx]
        inl = (np.abs(s) < band2) & clean
        if inl.sum() < max(2, 0.25 * float((np.abs(s) < band2).sum())):
            inl = np.abs(s) < band2
        if inl.sum() < 2:
            break
        p0, d = _fit(pts[inl].astype(np.float32))
        n = np.array([-d[1], d[0]])
        s = (pts - p0) @ n
        counts, idx = _along_counts(pts, p0, d, n, band, w, h, bin_w)
    inl = np.abs(s) < band2
    t = (pts - p0) @ d
    span = line_in_rect(p0, d, w, h)
    if span is None:  # pragma: no cover
        return None
    t_lo, t_hi = float((span[0] - p0) @ d), float((span[1] - p0) @ d)
    cov_w = 4.0
    ncov = max(1, int(np.ceil((t_hi - t_lo) / cov_w)))
    cov_counts = np.bincount(
        np.clip(((t[inl] - t_lo) / cov_w).astype(np.int64), 0, ncov - 1), minlength=ncov
    )
    coverage = float(np.count_nonzero(cov_counts >= max(1.0, 0.5 * thickness))) / ncov
    wide = np.abs(s) < band
    crisp = float(inl.sum()) / max(1.0, float(wide.sum()))
    own = pts[inl].astype(np.int64)
    pixels = np.unique(own[:, 1] * w + own[:, 0])
    return _Fit(p0, d, thickness, coverage, crisp, pixels)


SAME_BAND_OVERLAP = 0.5
"""Two candidates whose stripe pixels are at least this much (of the smaller set)
the same pixels are one band found twice."""


def _same_line(a: _Fit, b: _Fit) -> bool:
    """Two fits of one stripe: nearly parallel and through each other's band, or
    mostly made of the same dark pixels (one wide band seen in perspective is a
    trapezoid, and a fit to either half of it can lean several degrees off the
    other)."""
    cos = abs(float(a.direction @ b.direction))
    n = np.array([-a.direction[1], a.direction[0]])
    dist = abs(float((b.point - a.point) @ n))
    if cos > np.cos(np.radians(3.0)) and dist < max(a.thickness, b.thickness) + 3.0:
        return True
    smaller = min(a.pixels.size, b.pixels.size)
    if smaller == 0:
        return False
    shared = np.intersect1d(a.pixels, b.pixels, assume_unique=True).size
    return shared >= SAME_BAND_OVERLAP * smaller


def _to_borderline(frame: Frame, fit: _Fit, confidence: float) -> Borderline:
    """A fit at analysis resolution as a full-resolution :class:`Borderline`."""
    d = fit.direction
    p_full = frame.to_full(fit.point)
    W, H = frame.size
    n_full = np.array([-d[1], d[0]])
    robot = np.array([W / 2.0, float(H)])
    side = float((robot - p_full) @ n_full)
    if side > 0 or (side == 0 and n_full[1] > 0):
        n_full = -n_full
    ends = line_in_rect(p_full, d, W - 1.0, H - 1.0) or (p_full, p_full)
    return Borderline(
        point=(float(p_full[0]), float(p_full[1])),
        direction=(float(d[0]), float(d[1])),
        normal=(float(n_full[0]), float(n_full[1])),
        thickness_px=float(fit.thickness * frame.scale),
        confidence=float(np.clip(confidence, 0.0, 1.0)),
        endpoints=(
            (float(ends[0][0]), float(ends[0][1])),
            (float(ends[1][0]), float(ends[1][1])),
        ),
        image_size=(W, H),
    )


def search_region(frame: Frame, camera: CameraModel | None = None) -> NDArray[np.uint8]:
    """Where the borderline is searched for: the table region
    (:func:`~vsl_sp.perception.table.table_region`), inside the table's projected
    polygon when ``camera`` is a built-in camera whose table is known
    (:func:`~vsl_sp.perception.camera.builtin_table_polygon`)."""
    poly = builtin_table_polygon(camera)
    if camera is None or poly is None:
        return table_region(frame)
    return table_region(frame, within=polygon_mask(frame, camera, poly))


def borderline_candidates(
    frame: Frame,
    *,
    dark_fraction: float = DARK_FRACTION,
    camera: CameraModel | None = None,
) -> list[tuple[Borderline, LineScore]]:
    """Every distinct candidate line with its scores, best first.

    The dark pixels searched are those inside the table region
    (:func:`search_region`, shrunk by a pixel); each
    Hough candidate is refined (least squares on its stripe) and scored
    (:func:`~vsl_sp.perception.linescore.score_line`); the confidence of each
    returned :class:`Borderline` is its score.
    """
    mask = dark_mask(frame, dark_fraction=dark_fraction)
    region = search_region(frame, camera)
    search = np.asarray(cv2.bitwise_and(mask, cv2.erode(region, _KERNEL3)), dtype=np.uint8)
    W, H = frame.size
    fits: list[tuple[_Fit, LineScore]] = []
    for seed in _hough_seeds(search):
        fit = _refine(search, seed)
        if fit is None:
            continue
        score = score_line(
            mask,
            region,
            fit.point,
            fit.direction,
            scale=frame.scale,
            full_short_side=min(W, H),
            hsv=frame.hsv,
        )
        fits.append((fit, score))
    # one candidate per stripe: the fit from its strongest Hough seed
    distinct: list[tuple[_Fit, LineScore]] = []
    for fit, score in fits:
        if not any(_same_line(fit, f) for f, _ in distinct):
            distinct.append((fit, score))
    distinct.sort(key=lambda fs: -fs[1].confidence)
    return [(_to_borderline(frame, f, sc.confidence), sc) for f, sc in distinct] if distinct else []


def _describe(line: Borderline) -> str:
    return (
        f"through ({line.point[0]:.0f}, {line.point[1]:.0f}) px at {line.angle_deg:+.1f} deg, "
        f"confidence {line.confidence:.2f}"
    )


def detect_borderline_frame(
    frame: Frame,
    *,
    dark_fraction: float = DARK_FRACTION,
    min_coverage: float = MIN_COVERAGE,
    confidence_min: float = CONFIDENCE_MIN,
    ambiguity_margin: float = AMBIGUITY_MARGIN,
    camera: CameraModel | None = None,
) -> Borderline:
    """:func:`detect_borderline` on a prepared :class:`Frame` (``camera``: see
    :func:`search_region`)."""
    mask = dark_mask(frame, dark_fraction=dark_fraction)
    h, w = mask.shape
    count = int(cv2.countNonZero(mask))
    if count < 0.25 * min(w, h):
        raise NoBorderlineError(
            "no borderline: the image has almost no pixels darker than "
            f"{dark_fraction:.0%} of the table brightness",
            details={"dark_pixels": count * frame.scale**2},
        )
    cands = borderline_candidates(frame, dark_fraction=dark_fraction, camera=camera)
    if not cands:
        raise NoBorderlineError(
            "no borderline: the dark pixels do not form a straight line across the table"
        )
    best, score = cands[0]
    if best.confidence < confidence_min:
        if score.coverage < min_coverage:
            raise NoBorderlineError(
                f"no borderline: the best straight dark line covers only {score.coverage:.0%} "
                f"of its length across the table (at least {min_coverage:.0%} needed)",
                details={"coverage": round(score.coverage, 3), "candidate": score.to_json()},
            )
        raise NoBorderlineError(
            "no borderline: no dark straight line looks like the borderline (a thin dark "
            "band of even width with table on both sides, crossing the table); the best, "
            f"{_describe(best)}, is below {confidence_min:.2f}",
            details={"candidate": {**best.to_json(), **score.to_json()}},
        )
    rivals = [
        (line, sc)
        for line, sc in cands[1:]
        if line.confidence >= confidence_min
        and line.confidence >= best.confidence - ambiguity_margin
    ]
    if rivals:
        other, osc = rivals[0]
        raise AmbiguousBorderlineError(
            f"ambiguous borderline: two dark lines both look like it, one {_describe(best)} "
            f"and one {_describe(other)}; make sure only the borderline crosses the table",
            details={
                "candidates": [
                    {**best.to_json(), **score.to_json()},
                    {**other.to_json(), **osc.to_json()},
                ]
            },
        )
    return best


def same_borderline(
    line: Borderline,
    frame: Frame,
    other: Frame,
    *,
    dark_fraction: float = DARK_FRACTION,
    tolerance: float = 0.05,
) -> bool:
    """Whether ``other`` shows the stripe exactly where ``line`` was found in ``frame``.

    Compares the two dark masks in a corridor of the line's thickness plus two
    pixels: if they differ in at most ``tolerance`` of the stripe's pixels,
    the line has not moved and need not be detected again.

    Parameters
    ----------
    line
        Borderline detected in ``frame``.
    frame, other
        Frames of the same size (e.g. a pre- and a post-action image).
    dark_fraction
        See :func:`dark_mask`.
    tolerance
        Largest accepted fraction of differing stripe pixels.
    """
    if frame.hsv.shape != other.hsv.shape:
        return False
    a = dark_mask(frame, dark_fraction=dark_fraction)
    b = dark_mask(other, dark_fraction=dark_fraction)
    corridor = np.zeros_like(a)
    (u0, v0), (u1, v1) = line.endpoints
    sc = frame.scale
    p0 = (round((u0 - (sc - 1) / 2) / sc), round((v0 - (sc - 1) / 2) / sc))
    p1 = (round((u1 - (sc - 1) / 2) / sc), round((v1 - (sc - 1) / 2) / sc))
    cv2.line(corridor, p0, p1, 1, max(1, round(line.thickness_px / sc) + 2))
    stripe = cv2.bitwise_and(a, corridor)
    n = int(cv2.countNonZero(stripe))
    if n == 0:
        return False
    changed = int(cv2.countNonZero(cv2.bitwise_xor(stripe, cv2.bitwise_and(b, corridor))))
    return changed <= tolerance * n


def detect_borderline(
    image: Image,
    *,
    dark_fraction: float = DARK_FRACTION,
    min_coverage: float = MIN_COVERAGE,
) -> Borderline:
    """Find the dark straight borderline in an RGB image.

    Parameters
    ----------
    image
        RGB uint8 image, shape (H, W, 3); the robot is at the bottom of the image.
    dark_fraction
        Pixels below this fraction of the table's brightness count as dark.
    min_coverage
        Minimum fraction of the line's length across the image that must be dark.

    Returns
    -------
    Borderline
        Centre line (pixels), far-pointing normal, thickness and confidence.

    Raises
    ------
    UnusableImageError
        The image is not usable.
    NoBorderlineError
        No dark straight line crosses the image.
    """
    return detect_borderline_frame(
        make_frame(image), dark_fraction=dark_fraction, min_coverage=min_coverage
    )


__all__ = [
    "AMBIGUITY_MARGIN",
    "CONFIDENCE_MIN",
    "DARK_FRACTION",
    "MAX_CANDIDATES",
    "MIN_COVERAGE",
    "SAME_BAND_OVERLAP",
    "borderline_candidates",
    "dark_mask",
    "detect_borderline",
    "detect_borderline_frame",
    "line_in_rect",
    "same_borderline",
    "search_region",
]
