"""Scripted push and pull succeed at random cube positions (issue #3: >= 19 of 20 each)."""

from __future__ import annotations

import numpy as np
import pytest

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import (
    Action,
    ContactGeometry,
    SimRobot,
    is_upright,
    move_backward_goal,
    move_forward_goal,
    reach_after_goal,
    reach_before_goal,
    run_scripted,
)
from sim.scene import MAX_BORDERLINE_OFFSET_M, MAX_BORDERLINE_TILT_DEG, nominal_borderline
from vsl_sp.symbols import Zone


def _trials(action: Action, n: int, seed: int) -> list[bool]:
    rng = np.random.default_rng(seed)
    zone = Zone.NEAR if action is Action.PUSH else Zone.FAR
    results = []
    for k in range(n):
        spec = SceneSpec(
            (ObjectSpec("red", zone),),
            seed=seed * 1000 + k,
            borderline_offset=float(rng.uniform(-1, 1) * MAX_BORDERLINE_OFFSET_M),
            borderline_tilt_deg=float(rng.uniform(-1, 1) * MAX_BORDERLINE_TILT_DEG),
        )
        with Simulator(spec) as sim:
            robot = SimRobot(sim)
            outcome = run_scripted(robot, sim, action, sim.cube_names[0])
            results.append(outcome.success)
    return results


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("action", [Action.PUSH, Action.PULL])
def test_scripted_action_succeeds_at_19_of_20_random_positions(action: Action) -> None:
    results = _trials(action, 20, seed=3 if action is Action.PUSH else 4)
    assert sum(results) >= 19, results


@pytest.mark.sim
def test_push_carries_the_cube_clearly_into_the_far_zone() -> None:
    spec = SceneSpec((ObjectSpec("red", x=0.05, y=-0.18), ObjectSpec("blue", x=0.25, y=-0.05)))
    with Simulator(spec) as sim:
        robot = SimRobot(sim)
        out = run_scripted(robot, sim, "push", "cube_red", rest=True)
        assert out.success and out.upright
        assert out.signed_distance_m > 0.04  # not on the line
        assert out.others_moved_m < 2e-3  # the other cube was not touched
        assert out.reach.final_error_m < 0.01
        assert sim.arm_at_rest()
        back = run_scripted(robot, sim, "pull", "cube_red")
        assert back.success and back.signed_distance_m < -0.04


def test_goals_sit_on_the_right_sides_of_the_cube() -> None:
    line = nominal_borderline(0.0, 8.0)
    g = ContactGeometry()
    cube = np.array([0.05, -0.2])
    d0 = line.signed_distance(cube)
    before, after = reach_before_goal(cube, line, g), reach_after_goal(cube, line, g)
    assert line.signed_distance(before[:2]) < d0 - g.cube_half  # robot side of the near face
    assert line.signed_distance(after[:2]) > d0 + g.cube_half  # beyond the far face
    assert before[2] == pytest.approx(g.contact_z) == after[2]
    fwd = move_forward_goal(cube, line, g)
    # the cube ends zone_depth beyond the line: palm + face offset + half size
    assert line.signed_distance(fwd[:2]) + g.cube_half + g.push_face_offset == pytest.approx(
        g.zone_depth
    )
    far_cube = np.array([0.27, -0.1])
    back = move_backward_goal(far_cube, line, g)
    assert line.signed_distance(back[:2]) - g.cube_half - g.pull_face_offset == pytest.approx(
        -g.zone_depth
    )


def test_is_upright_accepts_any_face_down() -> None:
    assert is_upright((1.0, 0.0, 0.0, 0.0))
    c = np.cos(np.pi / 4)
    assert is_upright((c, c, 0.0, 0.0))  # rolled onto a side face
    tilt = np.cos(np.pi / 8), np.sin(np.pi / 8), 0.0, 0.0  # 45 deg: on an edge
    assert not is_upright(tilt)
