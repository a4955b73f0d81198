"""Primitive library: goals from the cube, learned trajectories, storage (no simulator)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from synthetic_recordings import recordings

from vsl_sp.errors import InvalidInputError, NotFoundError, SkillError
from vsl_sp.execution.primitives import (
    ACTION_SUB_ACTIONS,
    PrimitiveGeometry,
    PrimitiveLibrary,
    RecordingInput,
    SubAction,
    action_goals,
    clearance_violation,
    task_frame,
)
from vsl_sp.table_line import TableLine

LINE = TableLine((0.15, -0.14), (1.0, 0.0))
TILTED = TableLine((0.15, -0.14), (float(np.cos(0.15)), float(np.sin(0.15))))
START = np.array([-0.05, -0.15, 0.18])
DT = 0.01


@pytest.fixture(scope="module")
def library() -> PrimitiveLibrary:
    return PrimitiveLibrary().learn(recordings(seed=1))


def test_push_and_pull_are_made_of_the_papers_sub_actions() -> None:
    assert ACTION_SUB_ACTIONS["push"] == (SubAction.REACH_BEFORE, SubAction.MOVE_FORWARD)
    assert ACTION_SUB_ACTIONS["pull"] == (SubAction.REACH_AFTER, SubAction.MOVE_BACKWARD)


@pytest.mark.parametrize("line", [LINE, TILTED])
def test_goals_put_the_cube_clearly_inside_the_target_zone(line: TableLine) -> None:
    g = PrimitiveGeometry()
    n = np.asarray(line.normal)
    for action, cube, sign in (("push", (0.06, -0.1), 1.0), ("pull", (0.26, -0.2), -1.0)):
        goals = action_goals(action, cube, line, g)
        d_after = float((goals.cube_target - np.asarray(line.point)) @ n)
        assert d_after == pytest.approx(sign * g.zone_depth)
        np.testing.assert_allclose(goals.direction, sign * n)
        # Reach ends a standoff before the face the hand leads with, at contact height.
        lead = g.push_face_offset if action == "push" else g.pull_face_offset
        gap = float((np.asarray(cube) - goals.reach_goal[:2]) @ goals.direction) - g.cube_half
        assert gap == pytest.approx(g.standoff + lead)
        assert goals.reach_goal[2] == pytest.approx(g.contact_z)
        # Move ends with the leading surface on the cube's (displaced) face.
        moved = float((goals.cube_target - goals.move_goal[:2]) @ goals.direction) - g.cube_half
        assert moved == pytest.approx(lead)


def test_goals_reject_bad_input() -> None:
    g = PrimitiveGeometry()
    with pytest.raises(NotFoundError, match="poke"):
        action_goals("poke", (0.1, 0.0), LINE, g)
    with pytest.raises(InvalidInputError):
        action_goals("push", (np.nan, 0.0), LINE, g)
    with pytest.raises(InvalidInputError):
        action_goals("push", (0.1, 0.0), TableLine((0.0, 0.0), (0.0, 0.0)), g)


def test_task_frame_is_a_rotation_about_z() -> None:
    R = task_frame(np.zeros(3), np.array([0.1, 0.2, -0.1]), (1.0, 0.0))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], [0.0, 0.0, 1.0])
    vertical = task_frame(np.zeros(3), np.array([0.0, 0.0, -0.1]), (0.0, 1.0))
    np.testing.assert_allclose(vertical[:, 0], [0.0, 1.0, 0.0])


@pytest.mark.parametrize("line", [LINE, TILTED])
@pytest.mark.parametrize(
    ("action", "cube"),
    [
        ("push", (0.03, -0.05)),
        ("push", (0.08, -0.28)),
        ("pull", (0.24, 0.0)),
        ("pull", (0.28, -0.3)),
    ],
)
def test_trajectories_reach_their_goals_and_clear_the_cube(
    library: PrimitiveLibrary, line: TableLine, action: str, cube: tuple[float, float]
) -> None:
    motion = library.motion(action, cube, line, START, DT)
    g = library.geometry
    names = [s.name for s in motion.segments]
    assert names == [*(s.value for s in ACTION_SUB_ACTIONS[action]), "retreat"]
    reach, move, retreat = (s.positions for s in motion.segments)
    np.testing.assert_allclose(reach[0], START)
    assert np.linalg.norm(reach[-1] - motion.goals.reach_goal) < 1e-3
    assert np.linalg.norm(move[-1] - motion.goals.move_goal) < 1e-3
    np.testing.assert_allclose(move[0], reach[-1])
    np.testing.assert_allclose(retreat[0], move[-1])
    assert retreat[-1, 2] == pytest.approx(g.approach_z)
    # The hand never dips into the cube on the way.
    n = np.asarray(line.normal) / np.linalg.norm(line.normal)
    top = g.table_z + 2 * g.cube_half + g.hand_depth
    assert clearance_violation(reach, np.asarray(cube), n, g, top + g.min_clearance) == 0.0
    # In contact the palm stays at contact height and moves along the push direction.
    assert np.abs(move[:, 2] - g.contact_z).max() < 3e-3
    lateral = (move[:, :2] - move[0, :2]) @ np.array([-n[1], n[0]])
    assert np.abs(lateral).max() < 3e-3
    # Speeds: peak free-space and in-contact speeds as configured.
    v_reach = np.linalg.norm(np.diff(reach, axis=0), axis=1) / DT
    v_move = np.linalg.norm(np.diff(move, axis=0), axis=1) / DT
    assert v_reach.max() == pytest.approx(library.speeds.free_speed, rel=0.05)
    assert v_move.max() == pytest.approx(library.speeds.contact_speed, rel=0.05)
    full = library.trajectory(action, cube, line, START, DT)
    assert full.shape == (len(reach) + len(move) + len(retreat) - 2, 3)


def test_a_reach_that_would_hit_the_cube_is_refused() -> None:
    recs = recordings(seed=2)
    flat: list[RecordingInput] = []
    for rec in recs[SubAction.REACH_AFTER]:
        p = rec.positions.copy()
        p[:, 2] = np.linspace(p[0, 2], p[-1, 2], len(p))  # straight down through the cube
        flat.append((p, rec.dt))
    back: list[RecordingInput] = list(recs[SubAction.MOVE_BACKWARD])
    lib = PrimitiveLibrary().learn({SubAction.REACH_AFTER: flat, SubAction.MOVE_BACKWARD: back})
    with pytest.raises(SkillError, match="too low"):
        lib.motion("pull", (0.25, -0.1), LINE, START, DT)


def test_missing_skill_and_bad_recordings() -> None:
    lib = PrimitiveLibrary()
    assert not lib.is_complete
    with pytest.raises(SkillError, match="reach_before"):
        lib.trajectory("push", (0.05, -0.1), LINE, START)
    with pytest.raises(InvalidInputError, match="unknown sub-action"):
        lib.learn({"wave": [(np.zeros((10, 3)), 0.01)]})
    with pytest.raises(InvalidInputError, match="shape"):
        lib.learn({"reach_before": [(np.zeros((10, 2)), 0.01)]})
    with pytest.raises(InvalidInputError, match="no recordings"):
        lib.learn({"reach_before": []})


@pytest.mark.parametrize("name", ["library.json", "library_dir"])
def test_library_round_trips_through_json(
    library: PrimitiveLibrary, tmp_path: Path, name: str
) -> None:
    assert library.is_complete
    path = library.save(tmp_path / name)
    back = PrimitiveLibrary.load(path)
    assert back.to_dict() == library.to_dict()
    for action, cube in (("push", (0.05, -0.1)), ("pull", (0.25, -0.1))):
        np.testing.assert_array_equal(
            back.trajectory(action, cube, LINE, START),
            library.trajectory(action, cube, LINE, START),
        )


def test_loading_rejects_missing_and_malformed(tmp_path: Path) -> None:
    with pytest.raises(NotFoundError):
        PrimitiveLibrary.load(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(InvalidInputError):
        PrimitiveLibrary.load(bad)
    bad.write_text('{"format": "something else"}', encoding="utf-8")
    with pytest.raises(InvalidInputError, match="format"):
        PrimitiveLibrary.load(bad)
