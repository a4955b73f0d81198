"""Build the MuJoCo model of a scene: ``scene.xml`` (+ ``robot.xml``) plus the spec's cubes.

Uses the MjSpec API: the borderline geom is posed from the spec's line, one
body per cube is added (``cube_<colour>[_k]`` with a free joint
``<body>_joint``, a box geom ``<body>_geom`` and a material ``<body>_mat``),
and the robot keyframes are extended with the cubes' initial poses.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Final

import mujoco

from .appearance import EDGE_TRIMS, SHADOW_LIGHT, Appearance
from .palette import rgb
from .scene import (
    BORDERLINE_WIDTH_M,
    CUBE_FRICTION,
    CUBE_HALF_M,
    CUBE_MASS_KG,
    TABLE_Z,
    PlacedCube,
    SceneSpec,
)

__all__ = ["SCENE_XML", "build_spec", "yaw_quat"]

SCENE_XML: Final = Path(__file__).with_name("scene.xml")
"""The MJCF world (it includes ``robot.xml``)."""


def _robot_nq(spec: mujoco.MjSpec) -> int:
    sizes = {mujoco.mjtJoint.mjJNT_FREE: 7, mujoco.mjtJoint.mjJNT_BALL: 4}
    return sum(sizes.get(j.type, 1) for j in spec.joints)


def yaw_quat(yaw: float) -> list[float]:
    """Unit quaternion ``(w, x, y, z)`` of a rotation by ``yaw`` radians about world z."""
    return [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]


def _apply_appearance(spec: mujoco.MjSpec, look: Appearance) -> None:
    """Recolour the named materials, shift the table, add the shadow light."""
    for name, color in (
        ("table_mat", look.table_rgb),
        ("floor_mat", look.floor_rgb),
        ("line_mat", look.line_rgb),
    ):
        if color is not None:
            spec.material(name).rgba = [*color, 1.0]
    if look.table_shift_y:
        table = spec.body("table")
        table.pos = [table.pos[0], table.pos[1] + look.table_shift_y, table.pos[2]]
    if look.edge_trim_m > 0.0:
        table = spec.body("table")
        hx, hy, _ = spec.geom("table_top").size
        w = look.edge_trim_m
        spec.add_material(name="table_trim_mat", rgba=[*look.edge_rgb, 1.0], specular=0.0)
        for name, pos, size in (
            (EDGE_TRIMS[0], [-hx + w / 2.0, 0.0, 0.0001], [w / 2.0, hy, 0.0005]),
            (EDGE_TRIMS[1], [0.0, -hy + w / 2.0, 0.0001], [hx, w / 2.0, 0.0005]),
        ):
            table.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=pos,
                size=size,
                material="table_trim_mat",
                contype=0,
                conaffinity=0,
            )
    if look.shadow_dir is not None:
        d = look.shadow_dir
        spec.worldbody.add_light(
            name=SHADOW_LIGHT,
            type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
            pos=[0.15 - d[0], -0.16 - d[1], 1.5],
            dir=list(d),
            diffuse=[look.shadow_diffuse] * 3,
            specular=[0.0, 0.0, 0.0],
            castshadow=True,
        )


def build_spec(scene: SceneSpec, cubes: tuple[PlacedCube, ...]) -> mujoco.MjSpec:
    """The MjSpec of ``scene.xml`` with the borderline posed and the cubes added.

    Keyframes (``rest``, ``home``) are extended with the cubes' initial poses.
    """
    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    nq_robot = _robot_nq(spec)
    line = scene.borderline
    stripe = spec.geom("borderline")
    look = scene.appearance
    if look is not None:
        _apply_appearance(spec, look)
    # centre the stripe on the table's width (the geom's centre must lie on the line)
    t = (float(spec.body("table").pos[1]) - line.point[1]) / line.direction[1]
    cx, cy = line.point[0] + t * line.direction[0], line.point[1] + t * line.direction[1]
    stripe.pos = [cx, cy, stripe.pos[2]]
    stripe.quat = yaw_quat(line.yaw)
    width = BORDERLINE_WIDTH_M if look is None or look.line_width_m is None else look.line_width_m
    stripe.size = [width / 2.0, stripe.size[1], stripe.size[2]]

    cube_qpos: list[float] = []
    for c in cubes:
        r, g, b = rgb(c.color) if look is None else look.cube_rgb(c.name, rgb(c.color))
        half = CUBE_HALF_M if look is None else CUBE_HALF_M * look.cube_scale(c.name)
        spec.add_material(name=f"{c.name}_mat", rgba=[r, g, b, 1.0], specular=0.1, shininess=0.1)
        z = TABLE_Z + half + 0.0005
        body = spec.worldbody.add_body(name=c.name, pos=[c.x, c.y, z], quat=yaw_quat(c.yaw))
        body.add_freejoint(name=f"{c.name}_joint")
        body.add_geom(
            name=f"{c.name}_geom",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half] * 3,
            mass=CUBE_MASS_KG,
            friction=[CUBE_FRICTION, 0.005, 0.0001],
            material=f"{c.name}_mat",
            contype=1,
            conaffinity=3,
            condim=3,
        )
        cube_qpos += [c.x, c.y, z, *yaw_quat(c.yaw)]
    for key in spec.keys:
        q = list(key.qpos)
        if len(q) == nq_robot:
            key.qpos = q + cube_qpos
    return spec
