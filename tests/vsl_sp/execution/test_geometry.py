"""Pure contact geometry: goals of the four sub-actions from the cube and the line."""

from __future__ import annotations

import numpy as np
import pytest

from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import (
    PrimitiveGeometry,
    action_goals,
    cube_position,
    move_backward_goal,
    move_forward_goal,
    reach_after_goal,
    reach_before_goal,
    signed_distance,
)
from vsl_sp.table_line import TableLine

G = PrimitiveGeometry()


def _line(tilt: float) -> TableLine:
    return TableLine((0.15, -0.14), (float(np.cos(tilt)), float(np.sin(tilt))))


@pytest.mark.parametrize("tilt", [0.0, 0.3])
def test_reaches_come_down_standoff_before_the_face_they_push(tilt: float) -> None:
    line = _line(tilt)
    n = np.asarray(line.normal)
    c = np.array([0.08, -0.12])
    before = reach_before_goal(c, line, G)
    after = reach_after_goal(c, line, G)
    assert before[2] == pytest.approx(G.contact_z) and after[2] == pytest.approx(G.contact_z)
    # leading surface (push: push_face_offset ahead of the palm point) to the near face
    lead_before = float((before[:2] - c) @ n) + G.push_face_offset
    assert lead_before == pytest.approx(-(G.cube_half + G.standoff))
    lead_after = float((after[:2] - c) @ n) - G.pull_face_offset
    assert lead_after == pytest.approx(G.cube_half + G.standoff)
    # no lateral offset
    side = np.array([-n[1], n[0]])
    assert float((before[:2] - c) @ side) == pytest.approx(0.0, abs=1e-12)
    assert float((after[:2] - c) @ side) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("tilt", [0.0, -0.2])
def test_moves_leave_the_cube_zone_depth_inside_the_target_zone(tilt: float) -> None:
    line = _line(tilt)
    n = np.asarray(line.normal)
    c = np.array([0.1, -0.15])
    fwd = move_forward_goal(c, line, G)
    back = move_backward_goal(c, line, G)
    # the cube ends where the leading surface leaves its face
    pushed = fwd[:2] + n * (G.cube_half + G.push_face_offset)
    pulled = back[:2] - n * (G.cube_half + G.pull_face_offset)
    assert signed_distance(pushed, line.point, n) == pytest.approx(G.zone_depth)
    assert signed_distance(pulled, line.point, n) == pytest.approx(-G.zone_depth)


def test_action_goals_bound_the_travel_below_the_scripted_moves_do_not() -> None:
    line = _line(0.0)
    deep = (0.15 + G.zone_depth + 0.01, -0.1)  # already past where a push would leave it
    goals = action_goals("push", deep, line, G)
    assert float(np.linalg.norm(goals.cube_target - goals.cube_start)) == pytest.approx(
        G.min_travel
    )
    scripted = move_forward_goal(deep, line, G)
    assert scripted[0] < goals.move_goal[0]  # pushed back toward zone_depth


def test_cube_position_accepts_xy_or_xyz_and_refuses_non_finite() -> None:
    np.testing.assert_array_equal(cube_position((0.1, 0.2, 0.3)), [0.1, 0.2])
    with pytest.raises(InvalidInputError, match="cube position"):
        cube_position((0.1,))
    with pytest.raises(InvalidInputError, match="cube position"):
        cube_position((np.nan, 0.2))
