"""Images to observations: the perception stages tied together.

``perceive_scene`` turns one image into every object with its zone;
``perceive_pair`` turns a pre/post pair into the one moved object with its
zone before and after (what an :class:`~vsl_sp.symbols.Operation` needs).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import AmbiguousColorError, StraddlingObjectError
from vsl_sp.perception import borderline as _borderline
from vsl_sp.perception import objects as _objects
from vsl_sp.perception import subtraction as _subtraction
from vsl_sp.perception import zones as _zones
from vsl_sp.perception.camera import CameraModel
from vsl_sp.perception.colors import DEFAULT_PALETTE, Palette
from vsl_sp.perception.frame import Frame, make_frame
from vsl_sp.perception.image import Image, check_same_size
from vsl_sp.perception.linecache import DEFAULT_CACHE, BorderlineCache
from vsl_sp.perception.rectify import check_camera_matches
from vsl_sp.perception.types import (
    Blob,
    Borderline,
    MovedObject,
    ObjectView,
    PairObservation,
    SceneObservation,
)

COLOR_MARGIN_DEG = 3.0
"""Default :attr:`PerceptionConfig.color_margin_deg`."""


@dataclass(frozen=True)
class PerceptionConfig:
    """Every tunable threshold of the perception pipeline (defaults suit VGA views).

    Attributes
    ----------
    palette
        Colours to name objects by.
    margin_px, margin_m
        Straddling margins without / with a camera model (pixels / metres).
    center_height_m
        Height above the table of the objects' top faces, metres.
    dark_fraction, min_coverage
        Borderline detection (see :func:`~vsl_sp.perception.borderline.detect_borderline`).
    color_margin_deg
        The moved object's hue must be at least this far from where two palette
        colours' windows meet, or the pair is refused (``ambiguous_color``).
    confidence_min, ambiguity_margin
        A borderline scoring below ``confidence_min`` is refused (``no_borderline``);
        a second one within ``ambiguity_margin`` of the best is reported
        (``ambiguous_borderline``), see :mod:`vsl_sp.perception.linescore`.
    min_area_px, min_saturation, min_value_fraction
        Object detection (see :mod:`vsl_sp.perception.objects`).
    motion_threshold, moved_fraction, stayed_iou
        Background subtraction (see :mod:`vsl_sp.perception.subtraction`).
    """

    palette: Palette = DEFAULT_PALETTE
    margin_px: float = _zones.MARGIN_PX
    margin_m: float = _zones.MARGIN_M
    center_height_m: float = _zones.CENTER_HEIGHT_M
    dark_fraction: float = _borderline.DARK_FRACTION
    min_coverage: float = _borderline.MIN_COVERAGE
    color_margin_deg: float = COLOR_MARGIN_DEG
    confidence_min: float = _borderline.CONFIDENCE_MIN
    ambiguity_margin: float = _borderline.AMBIGUITY_MARGIN
    min_area_px: float = _objects.MIN_AREA_PX
    min_saturation: int = _objects.MIN_SATURATION
    min_value_fraction: float = _objects.MIN_VALUE_FRACTION
    motion_threshold: int = _subtraction.MOTION_THRESHOLD
    moved_fraction: float = _subtraction.MOVED_FRACTION
    stayed_iou: float = _subtraction.STAYED_IOU


DEFAULT_CONFIG = PerceptionConfig()


def _config(
    config: PerceptionConfig | None, margin_px: float | None, margin_m: float | None
) -> PerceptionConfig:
    cfg = config or DEFAULT_CONFIG
    if margin_px is not None:
        cfg = replace(cfg, margin_px=float(margin_px))
    if margin_m is not None:
        cfg = replace(cfg, margin_m=float(margin_m))
    return cfg


def _detect(frame: Frame, cfg: PerceptionConfig, camera: CameraModel | None) -> Borderline:
    return _borderline.detect_borderline_frame(
        frame,
        dark_fraction=cfg.dark_fraction,
        min_coverage=cfg.min_coverage,
        confidence_min=cfg.confidence_min,
        ambiguity_margin=cfg.ambiguity_margin,
        camera=camera,
    )


def _analyse(
    frame: Frame,
    camera: CameraModel | None,
    cfg: PerceptionConfig,
    line: Borderline | None = None,
    unchanged_from: _objects.Detections | None = None,
    motion: NDArray[np.uint8] | None = None,
    cache: BorderlineCache | None = None,
) -> tuple[Borderline, _objects.Detections, _zones.ZoneRule]:
    """Borderline (unless given; through ``cache`` if one is given), objects and the
    zone rule of one frame."""
    if camera is not None:
        check_camera_matches(camera, frame.image)
    if line is None:
        if cache is None:
            line = _detect(frame, cfg, camera)
        else:
            line = cache.get(
                frame, camera, lambda f: _detect(f, cfg, camera), dark_fraction=cfg.dark_fraction
            )
    det = _objects.find_objects_frame(
        frame,
        palette=cfg.palette,
        min_area_px=cfg.min_area_px,
        min_saturation=cfg.min_saturation,
        min_value_fraction=cfg.min_value_fraction,
        unchanged_from=unchanged_from,
        motion=motion,
    )
    rule = _zones.ZoneRule(line, camera, cfg.margin_px, cfg.margin_m, cfg.center_height_m)
    return line, det, rule


def _check_color_is_clear(pre: Blob, post: Blob, cfg: PerceptionConfig) -> None:
    """Refuse to name the moved object by a hue on the edge of two palette windows."""
    for when, blob in (("before", pre), ("after", post)):
        d = cfg.palette.boundary_distance(blob.hue_deg)
        if d < cfg.color_margin_deg:
            near = sorted(
                {
                    cfg.palette.name_for_hue(blob.hue_deg + k)
                    for k in (-cfg.color_margin_deg, cfg.color_margin_deg)
                }
            )
            raise AmbiguousColorError(
                f"the moved object's hue {blob.hue_deg:.0f} deg ({when} the action) is "
                f"{d:.1f} deg from the boundary between {' and '.join(near)}: its colour "
                "would be a guess",
                details={"hue_deg": round(blob.hue_deg, 1), "colors": near, "when": when},
            )


def perceive_scene(
    image: Image,
    camera: CameraModel | None = None,
    *,
    margin_px: float | None = None,
    margin_m: float | None = None,
    config: PerceptionConfig | None = None,
    cache: BorderlineCache | None = DEFAULT_CACHE,
) -> SceneObservation:
    """Every object in one image with its colour, position and zone.

    Parameters
    ----------
    image
        RGB uint8, shape (H, W, 3); the robot at the bottom of the image.
    camera
        Model of the camera that took it: gives table coordinates and zones
        decided on the table plane (metres). Without it, zones are decided in
        pixels and table coordinates are ``None``.
    margin_px, margin_m
        Override the straddling margin (pixels without a camera, metres with).
    config
        Thresholds; :data:`DEFAULT_CONFIG` by default.
    cache
        Where the borderline of each camera pose is kept and reused while the
        stripe is where it was (:class:`~vsl_sp.perception.linecache.BorderlineCache`;
        the process-wide one by default); ``None`` finds it afresh.

    Returns
    -------
    SceneObservation
        Objects (straddling ones flagged, zone ``None``) and the borderline.

    Raises
    ------
    UnusableImageError
        The image is not usable.
    InvalidInputError
        The camera model's size differs from the image's.
    NoBorderlineError
        No borderline was found.
    """
    cfg = _config(config, margin_px, margin_m)
    line, det, rule = _analyse(make_frame(image), camera, cfg, cache=cache)
    views = rule.views(det.blobs)
    return SceneObservation(views, line, None if camera is None else camera.name)


def perceive_pair(
    pre: Image,
    post: Image,
    camera: CameraModel | None = None,
    *,
    margin_px: float | None = None,
    margin_m: float | None = None,
    config: PerceptionConfig | None = None,
    allow_straddling: bool = False,
    cache: BorderlineCache | None = DEFAULT_CACHE,
    recompute: bool = False,
) -> PairObservation:
    """The one moved object between a pre- and a post-action image.

    Parameters
    ----------
    pre, post
        RGB uint8 images of the same size, shape (H, W, 3).
    camera
        Model of the camera that took both (see :func:`perceive_scene`).
    margin_px, margin_m, config
        See :func:`perceive_scene`.
    allow_straddling
        If False (the default, for building operations), a moved object that
        straddles the line before or after raises :class:`StraddlingObjectError`.
        If True, it is returned with ``zone=None`` and ``straddling=True``.
    cache
        See :func:`perceive_scene`.
    recompute
        If False (the default), work only where the images differ: the post
        image's borderline is the pre image's when its stripe is unchanged, and
        objects the motion mask does not touch are taken over from the pre image.
        If True, analyse both images completely and independently (no cache): the
        slow path the fast one must agree with.

    Returns
    -------
    PairObservation
        The moved object (colour, pre and post views, features), every object in
        each image, and the borderline.

    Raises
    ------
    UnusableImageError
        An image is unusable, or the two differ in size.
    NoBorderlineError
        No borderline in one of the images.
    NothingMovedError, SeveralMovedError
        Not exactly one object moved.
    StraddlingObjectError
        The moved object straddles the line (unless ``allow_straddling``).
    """
    cfg = _config(config, margin_px, margin_m)
    f_pre = make_frame(pre, name="pre")
    f_post = make_frame(post, name="post")
    check_same_size(f_pre.image, f_post.image)
    mask = _subtraction.motion_mask(f_pre, f_post, threshold=cfg.motion_threshold)
    if recompute:
        line_pre, det_pre, rule_pre = _analyse(f_pre, camera, cfg)
        line_post, det_post, rule_post = _analyse(f_post, camera, cfg)
    else:
        line_pre, det_pre, rule_pre = _analyse(f_pre, camera, cfg, cache=cache)
        # the line is found again in the post image unless its stripe is unchanged
        # there; objects untouched by motion are taken over from the pre image
        same = _borderline.same_borderline(line_pre, f_pre, f_post, dark_fraction=cfg.dark_fraction)
        line_post, det_post, rule_post = _analyse(
            f_post, camera, cfg, line_pre if same else None, det_pre, mask, cache=cache
        )
    motion = _subtraction.find_moved(
        det_pre,
        det_post,
        mask,
        scale=f_pre.scale,
        stayed_iou=cfg.stayed_iou,
        moved_fraction=cfg.moved_fraction,
    )
    views_pre = rule_pre.views(det_pre.blobs)
    views_post = rule_post.views(det_post.blobs)
    v_pre: ObjectView = views_pre[motion.pre.label - 1]
    v_post: ObjectView = views_post[motion.post.label - 1]
    color = motion.post.color
    _check_color_is_clear(motion.pre, motion.post, cfg)
    if not allow_straddling:
        for when, v in (("before", v_pre), ("after", v_post)):
            if v.straddling:
                raise StraddlingObjectError(
                    f"the moved {color} object straddles the borderline {when} the action "
                    f"(centre {v.signed_distance:+.4g} {v.distance_unit} from the line, "
                    "within the margin): neither far nor near",
                    details={
                        "color": color,
                        "when": when,
                        "signed_distance": v.signed_distance,
                        "unit": v.distance_unit,
                    },
                )
    moved = MovedObject(color, v_pre, v_post, motion.post.features)
    return PairObservation(
        moved,
        views_pre,
        views_post,
        line_pre,
        line_post,
        None if camera is None else camera.name,
        tuple(views_pre[b.label - 1] for b in motion.occluded),
    )


__all__ = [
    "COLOR_MARGIN_DEG",
    "DEFAULT_CONFIG",
    "PerceptionConfig",
    "perceive_pair",
    "perceive_scene",
]
