"""Pixels to the table plane, and the top-down (rectified) view of the table.

Both cameras are pinhole cameras without distortion, so the table plane (or
any horizontal plane) maps to the image by a homography computed from the
:class:`~vsl_sp.perception.camera.CameraModel`
(:func:`image_homography`, from
:meth:`~vsl_sp.perception.camera.CameraModel.plane_homography`). Perception
maps the few points it needs (object centres, the borderline's end points)
through that homography rather than warping whole images; straight lines stay
straight under a homography, so the borderline can be found in the camera's
own view. :func:`rectify_image` warps the whole view to a top-down picture of
the table (robot at the bottom) for display, like the paper's Figure 21.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import InvalidInputError
from vsl_sp.perception.camera import CameraModel
from vsl_sp.perception.image import Image, validate_image
from vsl_sp.perception.types import Borderline
from vsl_sp.table_line import TableLine


def apply_homography(H: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Map 2-D points through a 3x3 homography.

    Parameters
    ----------
    H
        Homography, shape (3, 3).
    points
        Points, shape (N, 2) or (2,).

    Returns
    -------
    numpy.ndarray
        Mapped points, same shape as ``points``.
    """
    p = np.asarray(points, dtype=np.float64)
    hom = np.concatenate([p, np.ones((*p.shape[:-1], 1))], axis=-1) @ H.T
    return hom[..., :2] / hom[..., 2:3]


_CONTINUOUS_TO_INDEX = np.array([[1.0, 0.0, -0.5], [0.0, 1.0, -0.5], [0.0, 0.0, 1.0]])
"""Continuous image coordinates (pixel ``i`` spans ``[i, i + 1)``, as the camera model
and OpenGL use) to pixel-centre index coordinates (pixel ``i`` is at ``i``, as
perception and OpenCV use)."""


def image_homography(camera: CameraModel, height: float = 0.0) -> NDArray[np.float64]:
    """Homography from the plane ``height`` above the table to pixel indices.

    Parameters
    ----------
    camera
        The camera.
    height
        Plane height above the table top, metres.

    Returns
    -------
    numpy.ndarray
        H, shape (3, 3): ``[u, v, 1] ~ H @ [x, y, 1]`` where ``(u, v)`` are the
        pixel-centre index coordinates perception reports (half a pixel less than
        :meth:`CameraModel.project`'s continuous coordinates).
    """
    return _CONTINUOUS_TO_INDEX @ camera.plane_homography(camera.table_z + height)


def pixel_to_table(
    camera: CameraModel, uv: NDArray[np.float64], *, height: float = 0.0
) -> NDArray[np.float64]:
    """Where pixel rays meet the horizontal plane ``height`` metres above the table.

    Parameters
    ----------
    camera
        The camera that took the image.
    uv
        Pixel-centre index coordinates (pixel ``(i, j)`` at ``(i, j)``, as
        perception reports them), shape (N, 2) or (2,).
    height
        Plane height above the table top, metres (e.g. a cube's side for the
        centre of its top face).

    Returns
    -------
    numpy.ndarray
        World ``(x, y)`` on that plane, metres, same shape as ``uv``.
    """
    H = image_homography(camera, height)
    return apply_homography(np.asarray(np.linalg.inv(H), dtype=np.float64), uv)


def table_to_pixel(
    camera: CameraModel, xy: NDArray[np.float64], *, height: float = 0.0
) -> NDArray[np.float64]:
    """Pixel-centre index coordinates of world ``(x, y)`` on the plane ``height`` above
    the table, shape (N, 2) (half a pixel less than :meth:`CameraModel.project`)."""
    return apply_homography(image_homography(camera, height), xy)


def borderline_on_table(borderline: Borderline, camera: CameraModel) -> TableLine:
    """Map an image borderline to the table plane.

    Parameters
    ----------
    borderline
        Line found in the image taken by ``camera``.
    camera
        Camera model; its image size must match the borderline's image.

    Returns
    -------
    TableLine
        The line in world ``(x, y)``, normal towards the far side (cached: the
        same line seen by the same camera maps once).
    """
    try:
        return _borderline_on_table(borderline, camera)
    except TypeError:  # unhashable fields (e.g. a camera built with lists): no cache
        return _borderline_on_table.__wrapped__(borderline, camera)


@lru_cache(maxsize=256)
def _borderline_on_table(borderline: Borderline, camera: CameraModel) -> TableLine:
    p = np.asarray(borderline.point)
    d = np.asarray(borderline.direction)
    n = np.asarray(borderline.normal)
    span = 0.25 * float(min(borderline.image_size))
    pts = np.stack([p - span * d, p + span * d, p + 10.0 * n])
    a, b, far = pixel_to_table(camera, pts)
    dt = (b - a) / np.linalg.norm(b - a)
    nt = np.array([-dt[1], dt[0]])
    if float((far - a) @ nt) < 0:
        nt = -nt
    return TableLine((float(a[0]), float(a[1])), (float(nt[0]), float(nt[1])))


def check_camera_matches(camera: CameraModel, image: Image) -> None:
    """Raise :class:`InvalidInputError` if the image size differs from the camera's."""
    h, w = image.shape[:2]
    if (w, h) != (camera.width, camera.height):
        raise InvalidInputError(
            f"camera model {camera.name!r} is {camera.width}x{camera.height} but the image "
            f"is {w}x{h}",
            details={"camera": [camera.width, camera.height], "image": [w, h]},
        )


def table_footprint(camera: CameraModel, *, max_range_m: float = 1.5) -> NDArray[np.float64]:
    """Bounding box of the table area the camera sees, ``[[x0, y0], [x1, y1]]`` metres.

    Image corners whose rays miss the table (above the horizon) are replaced by
    points ``max_range_m`` in front of the camera's ground point.
    """
    w, h = camera.width, camera.height
    corners = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.float64)
    Hinv = np.linalg.inv(image_homography(camera))
    hom = np.concatenate([corners, np.ones((4, 1))], axis=1) @ Hinv.T
    ground = np.asarray(camera.pos[:2])
    pts = []
    for q in hom:
        xy = q[:2] / q[2] if abs(q[2]) > 1e-12 else None
        ok = xy is not None and float(camera.depth(np.array([xy[0], xy[1], camera.table_z]))) > 0
        if xy is None or not ok:
            continue
        off = xy - ground
        dist = float(np.linalg.norm(off))
        if dist > max_range_m:
            xy = ground + off * (max_range_m / dist)
        pts.append(xy)
    if len(pts) < 2:
        raise InvalidInputError(f"camera {camera.name!r} does not see the table plane")
    arr = np.array(pts)
    return np.array([arr.min(axis=0), arr.max(axis=0)])


def rectified_view(
    camera: CameraModel,
    *,
    extent: NDArray[np.float64] | None = None,
    px_per_m: float | None = None,
) -> tuple[NDArray[np.float64], tuple[int, int]]:
    """The homography from the camera image to a top-down table view, and its size.

    The view shows world ``x`` (away from the robot) upwards and world ``y``
    (robot's left) to the left, so the robot is at the bottom, as in the
    overhead camera.

    Parameters
    ----------
    camera
        The camera.
    extent
        Table area to show, ``[[x0, y0], [x1, y1]]`` metres; the camera's
        footprint by default.
    px_per_m
        Scale of the view; by default the view is about the camera's width.

    Returns
    -------
    tuple
        ``(M, (width, height))``: M (3, 3) maps camera pixels to view pixels.
    """
    ext = table_footprint(camera) if extent is None else np.asarray(extent, dtype=np.float64)
    (x0, y0), (x1, y1) = ext
    scale = px_per_m if px_per_m is not None else camera.width / max(1e-6, y1 - y0)
    vw, vh = max(1, round((y1 - y0) * scale)), max(1, round((x1 - x0) * scale))
    # view pixel = A @ [x, y, 1]: u' = (y1 - y) * s, v' = (x1 - x) * s
    A = np.array([[0.0, -scale, y1 * scale], [-scale, 0.0, x1 * scale], [0.0, 0.0, 1.0]])
    M = A @ np.linalg.inv(image_homography(camera))
    return M / M[2, 2], (int(vw), int(vh))


def rectify_image(
    image: Image,
    camera: CameraModel,
    *,
    extent: NDArray[np.float64] | None = None,
    px_per_m: float | None = None,
) -> tuple[Image, NDArray[np.float64]]:
    """Warp a camera image to a top-down view of the table plane.

    Parameters
    ----------
    image
        RGB uint8, shape (camera.height, camera.width, 3).
    camera
        The camera that took it.
    extent, px_per_m
        See :func:`rectified_view`.

    Returns
    -------
    tuple
        ``(view, M)``: the rectified RGB image and the 3x3 homography from camera
        pixels to view pixels.

    Raises
    ------
    InvalidInputError
        The image does not match the camera model's size.
    """
    img = validate_image(image)
    check_camera_matches(camera, img)
    M, size = rectified_view(camera, extent=extent, px_per_m=px_per_m)
    view = cv2.warpPerspective(img, M, size, flags=cv2.INTER_LINEAR, borderValue=(0, 0, 0))
    return np.asarray(view, dtype=np.uint8), M


__all__ = [
    "apply_homography",
    "borderline_on_table",
    "check_camera_matches",
    "image_homography",
    "pixel_to_table",
    "rectified_view",
    "rectify_image",
    "table_footprint",
    "table_to_pixel",
]
