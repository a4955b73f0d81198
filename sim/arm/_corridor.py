"""The footprints the geometric refinement needs, read from the MJCF by name.

:func:`corridor_geometry` gives :class:`vsl_sp.execution.refine.CorridorGeometry`
for a simulator: the cube half edge from a cube's box geom (``<cube>_geom``),
the hand's footprint from the palm box (``r_palm_geom``) and the knuckle bar
(``r_knuckle_geom``) around the palm point (the ``palm_contact`` site),
turned into the world by the palm orientation the arm's IK holds
(``IKSettings.orientation_target``: palm toward the robot, tilted down), and
the margin: a fraction of the knuckle bar's radius (:data:`MARGIN_SCALE`),
for what the rounded bar sweeps past the nominal footprint as the hand tilts
by the IK's orientation slack and the palm lags its target. :func:`workspace` gives the allowed cube
centres (:data:`sim.scene.REACHABLE_AREA`) and palm points (that area widened
by the reach of a push's and a pull's approach).
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.arm._config import PALM_SITE
from sim.arm._ik import IKSettings
from sim.scene import REACHABLE_AREA
from vsl_sp.execution.geometry import PrimitiveGeometry
from vsl_sp.execution.refine import CorridorGeometry, Refiner, RefinerSettings, Workspace

PALM_GEOM = "r_palm_geom"
"""The palm box."""
KNUCKLE_GEOM = "r_knuckle_geom"
"""The knuckle bar (capsule across the hand)."""


def _cube_half(model: mujoco.MjModel) -> float:
    for g in range(model.ngeom):
        body = model.geom_bodyid[g]
        name = model.geom(g).name
        jnt = model.body_jntadr[body]
        free = jnt >= 0 and model.jnt_type[jnt] == mujoco.mjtJoint.mjJNT_FREE
        if free and name == f"{model.body(body).name}_geom":
            return float(model.geom_size[g][0])
    raise ValueError("the model has no cube (a free body with a <body>_geom box)")


def _hand_points(model: mujoco.MjModel) -> NDArray[np.float64]:
    """Extreme points of the palm box and the knuckle bar, palm-body frame, relative to the site."""
    site = np.asarray(model.site(PALM_SITE).pos, dtype=np.float64)
    palm = model.geom(PALM_GEOM)
    box = [palm.pos + np.array(s) * palm.size for s in itertools.product((-1.0, 1.0), repeat=3)]
    bar = model.geom(KNUCKLE_GEOM)
    r, half = float(bar.size[0]), float(bar.size[1])
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, bar.quat)
    axis = rot.reshape(3, 3)[:, 2]  # capsule axis in the body frame
    ends = [bar.pos + s * half * axis for s in (-1.0, 1.0)]
    caps = [
        e + r * np.array(d)
        for e in ends
        for d in itertools.product((-1.0, 0.0, 1.0), repeat=3)
        if any(d)
    ]
    return np.asarray(box + ends + caps, dtype=np.float64) - site


MARGIN_SCALE = 0.25
"""Margin as a fraction of the knuckle bar's radius. Chosen with ``bench/execution.py
--scenarios``: at 1.0 (14 mm) and 0.5 (7 mm) the refinement refused 8-30 % of ordinary
``mixed3`` scenes whose corridors the hand in fact clears; at 0.25 (3.5 mm) no
bystander was moved in successful runs."""


def corridor_geometry(
    model: mujoco.MjModel,
    ik: IKSettings | None = None,
    primitive: PrimitiveGeometry | None = None,
    margin_scale: float = MARGIN_SCALE,
) -> CorridorGeometry:
    """Cube and hand footprints of ``model`` (module docstring); margin ``margin_scale``
    times the knuckle bar's radius (:data:`MARGIN_SCALE`).

    Only the parts of the hand that come lower than the cube tops while the
    palm point is at contact height (``primitive.contact_z``) count.
    """
    settings = ik or IKSettings()
    prim = primitive or PrimitiveGeometry()
    half = _cube_half(model)
    if settings.orientation_target is None:
        raise ValueError("corridor_geometry needs the IK's palm orientation target")
    rot = np.asarray(settings.orientation_target, dtype=np.float64)
    world = _hand_points(model) @ rot.T
    low = world[world[:, 2] + prim.contact_z < prim.table_z + 2.0 * half]
    palm_normal = rot[:, 1]  # the site's y axis: the palm faces that way
    axis = -palm_normal[:2] / float(np.hypot(*palm_normal[:2]))
    along = low[:, :2] @ axis
    across = low[:, :2] @ np.array([-axis[1], axis[0]])
    bar = model.geom(KNUCKLE_GEOM)
    radius = float(bar.size[0])
    site = np.asarray(model.site(PALM_SITE).pos, dtype=np.float64)
    bar_centre = (np.asarray(bar.pos, dtype=np.float64) - site) @ rot.T
    return CorridorGeometry(
        cube_half=half,
        hand_half_width=float(np.abs(across).max()),
        hand_ahead=float(max(along.max(), 0.0)),
        hand_behind=float(max(-along.min(), 0.0)),
        hand_axis=(float(axis[0]), float(axis[1])),
        side_contact=float(bar_centre[:2] @ axis),
        margin=radius * margin_scale,
    )


PERCEIVED_EDGE_M = 0.002
"""How far past :data:`sim.scene.REACHABLE_AREA` a perceived cube centre may lie, metres,
for the palm limits: the scenes place cubes right at the area's edge and the overhead
camera put two of them 0.5 and 0.6 mm past it (``bench/execution.py --scenarios crowded``,
seed 0, trial 17), which left the palm of every pull of the one at ``x_max`` outside the
limits and the scene refused. A clearing slide can also land a cube just past it: in
``order4`` trial 23 a slide of blue near ``x_max`` landed 2.5 cm further from the robot
than predicted, 1 mm past the edge; with no pull left inside the limits the executor fell
back to the unrefined straight pull, which pushed green 4 cm onto the line."""


def workspace(
    primitive: PrimitiveGeometry | None = None, corridor: CorridorGeometry | None = None
) -> Workspace:
    """Cube centres in :data:`sim.scene.REACHABLE_AREA`; palm points within a push's or
    a pull's approach of it along x and, along y, within a clearing slide's approach of it
    (the side of the hand, ``corridor.slide_lead``, a standoff beside a cube at the
    area's edge), so a cube there can be slid inward; and :data:`PERCEIVED_EDGE_M` more
    each way, for a cube at the edge perceived just past it. The arm reaches these palm
    points with the palm held square to the hand axis (``tests/sim/test_scene_reach.py``)."""
    g = primitive or PrimitiveGeometry()
    a = REACHABLE_AREA
    push = g.cube_half + g.standoff + g.push_face_offset
    pull = g.cube_half + g.standoff + g.pull_face_offset
    lead = corridor.slide_lead if corridor is not None else g.hand_half_width
    side = g.cube_half + g.standoff + lead
    e = PERCEIVED_EDGE_M
    return Workspace(
        cube_min=(a.x_min, a.y_min),
        cube_max=(a.x_max, a.y_max),
        palm_min=(a.x_min - push - e, a.y_min - side - e),
        palm_max=(a.x_max + pull + e, a.y_max + side + e),
    )


def refiner(
    model: mujoco.MjModel,
    primitive: PrimitiveGeometry | None = None,
    settings: RefinerSettings | None = None,
) -> Refiner:
    """The geometric refinement for a simulated scene: footprints from ``model``'s MJCF,
    landing maps :data:`sim.arm.LANDING` (unless ``settings`` say otherwise)."""
    from sim.arm._landing import LANDING  # _landing measures with this function

    prim = primitive or PrimitiveGeometry()
    corridor = corridor_geometry(model, primitive=prim)
    return Refiner(
        prim,
        corridor,
        workspace(prim, corridor),
        settings or RefinerSettings(landing=LANDING),
    )


__all__ = [
    "KNUCKLE_GEOM",
    "PALM_GEOM",
    "PERCEIVED_EDGE_M",
    "corridor_geometry",
    "refiner",
    "workspace",
]
