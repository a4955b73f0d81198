"""The simulated VSL-SP world: an iCub-like robot at a table with coloured cubes.

* :mod:`sim.palette` -- cube colours.
* :mod:`sim.scene` -- scene specs, the borderline, the reachable area, placement.
* :mod:`sim.footprint` -- cube footprints and the gap between two of them.
* :mod:`sim.builder` -- the MuJoCo model of a scene (MjSpec: line pose, cubes).
* :mod:`sim.simulator` -- :class:`Simulator`: MuJoCo model, physics, cameras, ground truth.
* :mod:`sim.render` -- one offscreen GL context per process, shared by every simulator.
* :mod:`sim.tutor` -- :func:`demonstrate`: a scripted human tutor for demonstrations.
"""

from .palette import PALETTE, color_names, hue_deg, rgb
from .scene import (
    CUBE_SIZE_M,
    MIN_CLEARANCE_M,
    REACHABLE_AREA,
    STRADDLE_MARGIN_M,
    TABLE_Z,
    ZONE_MARGIN_M,
    ObjectSpec,
    PlacedCube,
    Region,
    SceneSpec,
    cube_name,
    footprint_gap,
    nominal_borderline,
    place_objects,
)
from .simulator import ARM_JOINTS, CAMERAS, ROBOT_JOINTS, TORSO_JOINTS, CubePose, Simulator
from .tutor import TutorAction, TutorDemo, demonstrate

__all__ = [
    "ARM_JOINTS",
    "CAMERAS",
    "CUBE_SIZE_M",
    "MIN_CLEARANCE_M",
    "PALETTE",
    "REACHABLE_AREA",
    "ROBOT_JOINTS",
    "STRADDLE_MARGIN_M",
    "TABLE_Z",
    "TORSO_JOINTS",
    "ZONE_MARGIN_M",
    "CubePose",
    "ObjectSpec",
    "PlacedCube",
    "Region",
    "SceneSpec",
    "Simulator",
    "TutorAction",
    "TutorDemo",
    "color_names",
    "cube_name",
    "demonstrate",
    "footprint_gap",
    "hue_deg",
    "nominal_borderline",
    "place_objects",
    "rgb",
]
