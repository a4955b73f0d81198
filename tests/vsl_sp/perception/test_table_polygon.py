"""A built-in camera knows where the table is: the borderline is searched inside
the table's projected polygon, not on a floor coloured like the table."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from tests.vsl_sp.perception.synthetic import Square, draw_scene
from vsl_sp.perception import builtin_camera
from vsl_sp.perception.borderline import borderline_candidates, detect_borderline_frame
from vsl_sp.perception.camera import CameraModel, builtin_table_polygon, is_builtin_pose
from vsl_sp.perception.frame import make_frame
from vsl_sp.perception.table import POLYGON_MARGIN_M, polygon_mask

LINE_X_M = 0.15
"""World x of the stripe drawn across the table (as ``scene.xml``'s, untilted)."""


def _segment(cam: CameraModel, x: float, y0: float, y1: float) -> tuple[tuple[int, int], ...]:
    a, b = cam.project(np.array([[x, y0, cam.table_z], [x, y1, cam.table_z]]))
    return tuple(np.round(a).astype(int)), tuple(np.round(b).astype(int))  # type: ignore[return-value]


def _eye_image(floor_line_x: float, seed: int) -> NDArray[np.uint8]:
    """The eye camera's view drawn: the floor beyond the table's near edge coloured
    like the table, the stripe across the table, and a dark line on the floor."""
    cam = builtin_camera("eye")
    img = draw_scene([Square("red", 300, 120)], line=None, noise=2.0, seed=seed)
    for x, y0, y1 in ((LINE_X_M, -0.6, 0.5), (floor_line_x, -0.8, 0.6)):
        a, b = _segment(cam, x, y0, y1)
        cv2.line(img, a, b, (18, 18, 18), 12, cv2.LINE_AA)
    return img


def _inside(mask: NDArray[np.uint8], scale: int, point: tuple[float, float]) -> bool:
    u, v = (round(c / scale) for c in point)
    h, w = mask.shape
    return 0 <= u < w and 0 <= v < h and bool(mask[v, u])


@pytest.mark.parametrize("seed", range(3))
def test_a_line_on_a_table_coloured_floor_is_outside_the_known_table(seed: int) -> None:
    rng = np.random.default_rng(seed)
    floor_x = float(rng.uniform(-0.13, -0.09))  # 3-7 cm beyond the table's near edge
    cam = builtin_camera("eye")
    frame = make_frame(_eye_image(floor_x, seed))
    table = polygon_mask(frame, cam, builtin_table_polygon(cam))  # type: ignore[arg-type]
    # without the camera the floor is table to the colour test, its line a candidate
    found = borderline_candidates(frame)
    assert any(not _inside(table, frame.scale, line.point) for line, _ in found)
    # with it, every candidate lies on the table, and the line is the stripe
    for line, _ in borderline_candidates(frame, camera=cam):
        assert _inside(table, frame.scale, line.point)
    line = detect_borderline_frame(frame, camera=cam)
    a, b = _segment(cam, LINE_X_M, -0.6, 0.5)
    assert abs(float(line.signed_distance(np.array(a, dtype=np.float64)))) < 3.0
    assert abs(float(line.signed_distance(np.array(b, dtype=np.float64)))) < 3.0


def test_the_polygon_is_the_projected_table_grown_by_the_margin() -> None:
    cam = builtin_camera("overhead")
    poly = builtin_table_polygon(cam)
    assert poly is not None
    frame = make_frame(draw_scene([], line=None))
    mask = polygon_mask(frame, cam, poly)
    # the table's near edge (x = -0.06 m) is at row 398 of the overhead view; the
    # margin takes the mask a few centimetres beyond it, and no further
    near = poly[:, 0].min()
    v_in = cam.project(np.array([near - 0.5 * POLYGON_MARGIN_M, -0.1, 0.0]))[1]
    v_out = cam.project(np.array([near - 1.5 * POLYGON_MARGIN_M, -0.1, 0.0]))[1]
    u = cam.project(np.array([near, -0.1, 0.0]))[0]
    assert _inside(mask, frame.scale, (u, v_in))
    assert not _inside(mask, frame.scale, (u, v_out))


def test_only_a_builtin_camera_as_shipped_has_a_known_table() -> None:
    cam = builtin_camera("overhead")
    assert is_builtin_pose(cam)
    moved = replace(cam, pos=(cam.pos[0] + 0.01, cam.pos[1], cam.pos[2]))
    assert not is_builtin_pose(moved)
    assert builtin_table_polygon(moved) is None
    assert builtin_table_polygon(replace(cam, name="wrist")) is None
    assert builtin_table_polygon(None) is None


@pytest.mark.sim
def test_shipped_table_polygon_is_the_simulated_table_top() -> None:
    import mujoco

    from sim import SceneSpec, Simulator

    with Simulator(SceneSpec(())) as sim:
        gid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
        assert gid >= 0
        cx, cy = sim.data.geom_xpos[gid][:2]
        hx, hy = sim.model.geom_size[gid][:2]
        cam = sim.camera_model("overhead")
    poly = builtin_table_polygon(cam)
    assert poly is not None
    np.testing.assert_allclose(np.sort(poly[:, 0]), [cx - hx] * 2 + [cx + hx] * 2, atol=1e-9)
    np.testing.assert_allclose(np.sort(poly[:, 1]), [cy - hy] * 2 + [cy + hy] * 2, atol=1e-9)
