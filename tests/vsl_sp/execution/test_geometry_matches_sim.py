"""The library's contact geometry must describe the simulated hand (no simulation run)."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from sim.arm import (
    ContactGeometry,
    move_backward_goal,
    move_forward_goal,
    reach_after_goal,
    reach_before_goal,
)
from sim.scene import nominal_borderline
from vsl_sp.execution.primitives import MotionSpeeds, PrimitiveGeometry, action_goals
from vsl_sp.table_line import TableLine

SHARED = (
    "cube_half",
    "table_z",
    "push_face_offset",
    "pull_face_offset",
    "standoff",
    "hand_depth",
    "contact_clearance",
    "approach_clearance",
    "zone_depth",
    "retreat",
)


def test_defaults_match_the_simulated_hand() -> None:
    ours, theirs = PrimitiveGeometry(), ContactGeometry()
    for name in SHARED:
        assert getattr(ours, name) == pytest.approx(getattr(theirs, name)), name
    assert ours.contact_z == pytest.approx(theirs.contact_z)
    assert ours.approach_z == pytest.approx(theirs.approach_z)
    speeds = MotionSpeeds()
    assert speeds.free_speed == pytest.approx(theirs.free_speed)
    assert speeds.contact_speed == pytest.approx(theirs.contact_speed)


@pytest.mark.parametrize("tilt", [0.0, 0.17])
def test_goals_match_the_scripted_reference_motions(tilt: float) -> None:
    line = TableLine((0.15, -0.14), (float(np.cos(tilt)), float(np.sin(tilt))))
    frame = line
    g = ContactGeometry()
    near, far = (0.06, -0.1), (0.26, -0.2)
    push = action_goals("push", near, line, PrimitiveGeometry())
    pull = action_goals("pull", far, line, PrimitiveGeometry())
    np.testing.assert_allclose(push.reach_goal, reach_before_goal(near, frame, g))
    np.testing.assert_allclose(push.move_goal, move_forward_goal(near, frame, g))
    np.testing.assert_allclose(pull.reach_goal, reach_after_goal(far, frame, g))
    np.testing.assert_allclose(pull.move_goal, move_backward_goal(far, frame, g))


def test_the_simulated_hand_uses_the_library_geometry() -> None:
    """One source: sim.arm's geometry and goal functions are the library's."""
    from vsl_sp.execution import geometry

    assert issubclass(ContactGeometry, PrimitiveGeometry)
    assert {f.name for f in fields(ContactGeometry)} - {
        f.name for f in fields(PrimitiveGeometry)
    } == {
        "free_speed",
        "contact_speed",
    }
    assert reach_before_goal is geometry.reach_before_goal
    assert reach_after_goal is geometry.reach_after_goal
    assert move_forward_goal is geometry.move_forward_goal
    assert move_backward_goal is geometry.move_backward_goal
    assert isinstance(nominal_borderline(0.0, 8.0), TableLine)  # the simulator's line
    assert TableLine((0.0, 0.0), (2.0, 0.0)).normal == (1.0, 0.0)
