"""Pinhole camera model of a simulated or real camera looking at the table.

Frames
------
World: x forward (away from the robot, across the table), y to the robot's
left, z up; metres. The table top is the plane ``z = table_z``.
Camera (MuJoCo convention): the camera looks along its local ``-z`` with ``+y``
up in the image and ``+x`` to the right. ``xmat`` is MuJoCo's ``cam_xmat``:
the 3x3 rotation whose columns are the camera axes expressed in world
coordinates (camera-to-world).
Image: pixel ``(u, v)``, ``u`` to the right, ``v`` down, origin top-left.
The model's image coordinates are *continuous* (OpenGL's, as MuJoCo renders):
pixel ``(i, j)`` covers ``[i, i + 1) x [j, j + 1)`` and the principal point is
the image centre ``(width / 2, height / 2)``. Perception reports pixel-centre
*index* coordinates (pixel ``(i, j)`` at ``(i, j)``, OpenCV's), half a pixel
less; :func:`vsl_sp.perception.rectify.image_homography` converts.

Built-in models
---------------
The simulated world's two cameras (``overhead``, ``eye``) ship with the package
as JSON (``vsl_sp/perception/cameras/<name>.json``, :meth:`CameraModel.to_dict`'s
shape, written from ``sim.Simulator(...).camera_model(name)``); the library reads
them with :func:`builtin_camera` and never imports ``sim``. A ``sim`` test
checks they still match the world; regenerate them with
``MUJOCO_GL=egl python -m tests.vsl_sp.perception.test_builtin_cameras``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import InvalidInputError


@dataclass(frozen=True)
class CameraModel:
    """Intrinsics and extrinsics of one camera.

    Attributes
    ----------
    name
        Camera name (``"overhead"``, ``"eye"``).
    width, height
        Image size in pixels.
    fovy_deg
        Vertical field of view in degrees; focal length in pixels is
        ``f = (height / 2) / tan(fovy / 2)``.
    pos
        Camera centre in world coordinates, shape (3,), metres.
    xmat
        Camera-to-world rotation, shape (3, 3) (MuJoCo ``cam_xmat``).
    table_z
        Height of the table top in world coordinates, metres.
    """

    name: str
    width: int
    height: int
    fovy_deg: float
    pos: tuple[float, float, float]
    xmat: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
    table_z: float

    @property
    def focal_px(self) -> float:
        """Focal length in pixels (square pixels, principal point at the centre)."""
        return float((self.height / 2.0) / np.tan(np.deg2rad(self.fovy_deg) / 2.0))

    def intrinsics(self) -> NDArray[np.float64]:
        """The 3x3 intrinsic matrix K (OpenCV convention, +y down in the image)."""
        f = self.focal_px
        return np.array([[f, 0.0, self.width / 2.0], [0.0, f, self.height / 2.0], [0.0, 0.0, 1.0]])

    def rotation(self) -> NDArray[np.float64]:
        """Camera-to-world rotation as an array, shape (3, 3)."""
        return np.asarray(self.xmat, dtype=np.float64)

    def projection(self) -> NDArray[np.float64]:
        """The 3x4 projection matrix P: world point (homogeneous) to pixel (homogeneous).

        ``P = K @ diag(1, -1, -1) @ [R^T | -R^T pos]``: the flip turns MuJoCo's
        camera frame (looking along -z, y up) into OpenCV's (along +z, y down).
        """
        R = self.rotation()
        pos = np.asarray(self.pos, dtype=np.float64)
        flip = np.diag([1.0, -1.0, -1.0])
        ext = np.hstack([R.T, (-R.T @ pos)[:, None]])
        return self.intrinsics() @ flip @ ext

    def project(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Project world points to pixels.

        Parameters
        ----------
        points
            World coordinates, shape (N, 3) or (3,), metres.

        Returns
        -------
        numpy.ndarray
            Pixels ``(u, v)``, shape (N, 2) or (2,). Points behind the camera give
            meaningless pixels; check :meth:`depth` when that matters.
        """
        p = np.asarray(points, dtype=np.float64)
        hom = np.concatenate([p, np.ones((*p.shape[:-1], 1))], axis=-1)
        q = hom @ self.projection().T
        return q[..., :2] / q[..., 2:3]

    def depth(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance of world points in front of the camera along its axis, metres (N,)."""
        p = np.asarray(points, dtype=np.float64) - np.asarray(self.pos, dtype=np.float64)
        return -(p @ self.rotation()[:, 2])

    def plane_homography(self, z: float | None = None) -> NDArray[np.float64]:
        """Homography from the horizontal plane at height ``z`` to the image.

        Parameters
        ----------
        z
            Plane height in world metres; the table top (``table_z``) by default.

        Returns
        -------
        numpy.ndarray
            H, shape (3, 3): ``[u, v, 1] ~ H @ [x, y, 1]`` for world ``(x, y, z)``.
        """
        z0 = self.table_z if z is None else z
        P = self.projection()
        return np.column_stack([P[:, 0], P[:, 1], P[:, 2] * z0 + P[:, 3]])

    def to_dict(self) -> dict[str, object]:
        """JSON-ready fields (the shape :meth:`from_dict` reads)."""
        return {
            "name": self.name,
            "width": self.width,
            "height": self.height,
            "fovy_deg": self.fovy_deg,
            "pos": list(self.pos),
            "xmat": [list(r) for r in self.xmat],
            "table_z": self.table_z,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> CameraModel:
        """Build a model from :meth:`to_dict`'s shape (e.g. a JSON file).

        Raises
        ------
        InvalidInputError
            A field is missing or malformed.
        """
        try:
            pos = tuple(float(c) for c in data["pos"])
            xmat = tuple(tuple(float(c) for c in row) for row in data["xmat"])
            model = cls(
                name=str(data.get("name", "camera")),
                width=int(data["width"]),
                height=int(data["height"]),
                fovy_deg=float(data["fovy_deg"]),
                pos=(pos[0], pos[1], pos[2]),
                xmat=(
                    (xmat[0][0], xmat[0][1], xmat[0][2]),
                    (xmat[1][0], xmat[1][1], xmat[1][2]),
                    (xmat[2][0], xmat[2][1], xmat[2][2]),
                ),
                table_z=float(data.get("table_z", 0.0)),
            )
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise InvalidInputError(
                f"camera model: missing or malformed field ({exc}); expected name, width, "
                "height, fovy_deg, pos[3], xmat[3][3], table_z"
            ) from exc
        if len(pos) != 3 or any(len(r) != 3 for r in xmat) or len(xmat) != 3:
            raise InvalidInputError("camera model: pos must have 3 numbers and xmat 3x3")
        if model.width <= 0 or model.height <= 0 or not 0.0 < model.fovy_deg < 180.0:
            raise InvalidInputError("camera model: width/height must be > 0, 0 < fovy_deg < 180")
        return model


CameraName = Literal["overhead", "eye"]
"""The name of a built-in camera, as a type (the service's schemas use it)."""

BUILTIN_CAMERAS: tuple[str, ...] = get_args(CameraName)
"""Names of the simulated world's cameras whose models ship with the package."""


def builtin_camera(name: str) -> CameraModel:
    """The shipped model of one of the simulated world's cameras.

    Parameters
    ----------
    name
        ``"overhead"`` (straight down, robot at the bottom of the image) or
        ``"eye"`` (the head camera's oblique view); see :data:`BUILTIN_CAMERAS`.

    Returns
    -------
    CameraModel
        The camera's 640x480 intrinsics and world-frame extrinsics in the robot's
        rest pose, table top at ``z = 0``.

    Raises
    ------
    InvalidInputError
        ``name`` is not a built-in camera.
    """
    if name not in BUILTIN_CAMERAS:
        raise InvalidInputError(
            f"no built-in camera model {name!r}; built-in: {', '.join(BUILTIN_CAMERAS)}"
        )
    return _read_builtin(name)


BUILTIN_POSE_TOLERANCE = 1e-6
"""A camera model within this of a built-in one (position in metres, rotation
entries, field of view in degrees) is that built-in camera."""


def is_builtin_pose(camera: CameraModel) -> bool:
    """Whether ``camera`` is one of the built-in cameras, as shipped (same name,
    image size, field of view and pose within :data:`BUILTIN_POSE_TOLERANCE`)."""
    if camera.name not in BUILTIN_CAMERAS:
        return False
    ref = _read_builtin(camera.name)
    tol = BUILTIN_POSE_TOLERANCE
    return (
        (camera.width, camera.height) == (ref.width, ref.height)
        and abs(camera.fovy_deg - ref.fovy_deg) <= tol
        and abs(camera.table_z - ref.table_z) <= tol
        and bool(np.allclose(camera.pos, ref.pos, rtol=0.0, atol=tol))
        and bool(np.allclose(camera.xmat, ref.xmat, rtol=0.0, atol=tol))
    )


def builtin_table_polygon(camera: CameraModel | None) -> NDArray[np.float64] | None:
    """The simulated world's table top (world ``(x, y)`` corners, shape (4, 2),
    metres, at ``camera.table_z``) when ``camera`` is a built-in camera, else ``None``.

    Shipped as ``vsl_sp/perception/cameras/table.json`` (the ``table_top`` geom of
    ``sim/scene.xml``; a ``sim`` test checks they agree).
    """
    if camera is None or not is_builtin_pose(camera):
        return None
    return _read_table_polygon()


@cache
def _read_table_polygon() -> NDArray[np.float64]:
    text = resources.files("vsl_sp.perception").joinpath("cameras", "table.json").read_text()
    poly = np.asarray(json.loads(text)["polygon_xy"], dtype=np.float64)
    poly.flags.writeable = False
    return poly


@cache
def _read_builtin(name: str) -> CameraModel:
    text = resources.files("vsl_sp.perception").joinpath("cameras", f"{name}.json").read_text()
    return CameraModel.from_dict(json.loads(text))


__all__ = [
    "BUILTIN_CAMERAS",
    "BUILTIN_POSE_TOLERANCE",
    "CameraModel",
    "CameraName",
    "builtin_camera",
    "builtin_table_polygon",
    "is_builtin_pose",
]
