"""The documented reachable area is reachable by the robot's own kinematics.

A coarse check: damped least-squares IK of the ``palm_contact`` site over the
torso and right-arm joints (clipped to their ranges, a few seeded restarts).
For every cube centre the reachable area allows, the palm must reach the
approach point 4.5 cm behind the cube (on the robot's side for a push from the
near zone, beyond it for a pull from the far zone) at cube-centre height and
10 cm above. Position-only this holds everywhere; with the palm face also
aligned with the push/pull direction (within ~3 deg) it holds at >= 95% of the
grid (measured: 136/140; the misses are palm-face-forward pushes at table
height right in front of the chest, 7-12 cm ahead of the table edge).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from sim import SceneSpec, Simulator
from sim.scene import (
    CUBE_HALF_M,
    MAX_BORDERLINE_OFFSET_M,
    MAX_BORDERLINE_TILT_DEG,
    REACHABLE_AREA,
    ZONE_MARGIN_M,
    nominal_borderline,
)

APPROACH_M = 0.045


def _cube_x_range(zone_far: bool) -> tuple[float, float]:
    """Extreme cube-centre x a zone can hold over all allowed line offsets and tilts."""
    lines = [
        nominal_borderline(o, t)
        for o in (-MAX_BORDERLINE_OFFSET_M, MAX_BORDERLINE_OFFSET_M)
        for t in (-MAX_BORDERLINE_TILT_DEG, MAX_BORDERLINE_TILT_DEG)
    ]
    a = REACHABLE_AREA
    xs = []
    for line in lines:
        for y in (a.y_min, a.y_max):
            # x where the signed distance equals +-margin at this y
            nx, ny = line.normal
            s = ZONE_MARGIN_M if zone_far else -ZONE_MARGIN_M
            xs.append(line.point[0] + (s - ny * (y - line.point[1])) / nx)
    if zone_far:
        return max(a.x_min, min(xs)), a.x_max
    return a.x_min, min(a.x_max, max(xs))


@pytest.mark.sim
def test_reachable_area_is_reachable_by_the_arm(palm_ik: Callable[[Simulator], Any]) -> None:
    ik = palm_ik(Simulator(SceneSpec(())))
    ys = np.linspace(REACHABLE_AREA.y_min, REACHABLE_AREA.y_max, 7)
    total = oriented_ok = 0
    for far, sign in ((False, -1.0), (True, 1.0)):
        lo, hi = _cube_x_range(far)
        normal = np.array([-sign, 0.0, 0.0])  # push: palm faces +x; pull: faces -x
        for x in np.linspace(lo, hi, 5) + sign * APPROACH_M:
            for y in ys:
                for z in (CUBE_HALF_M, CUBE_HALF_M + 0.10):
                    target = np.array([x, y, z])
                    assert ik.reachable(target, None), f"palm cannot reach {target}"
                    total += 1
                    oriented_ok += ik.reachable(target, normal)
    assert oriented_ok >= 0.95 * total, f"oriented reach {oriented_ok}/{total}"
