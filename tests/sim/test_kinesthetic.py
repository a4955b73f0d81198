"""Kinesthetic teaching: recordings of what the arm actually did, varied, at the control rate."""

from __future__ import annotations

import numpy as np
import pytest

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import ContactGeometry, SubAction, reach_after_goal, reach_before_goal
from sim.kinesthetic import Recording, human_path, record_demonstrations, smooth_noise, teach
from vsl_sp.errors import InvalidInputError
from vsl_sp.symbols import Zone


@pytest.fixture(scope="module")
def taught() -> dict[str, list[Recording]]:
    return teach(3, seed=11)


@pytest.mark.sim
def test_teach_records_all_four_sub_actions_at_the_control_rate(
    taught: dict[str, list[Recording]],
) -> None:
    assert set(taught) == {s.value for s in SubAction}
    for name, recs in taught.items():
        assert len(recs) == 3
        for r in recs:
            assert r.sub_action.value == name
            assert r.dt == pytest.approx(0.01)
            assert r.positions.ndim == 2 and r.positions.shape[1] == 3
            assert len(r.positions) > 50 and np.isfinite(r.positions).all()
            np.testing.assert_allclose(r.positions[0], r.start)
            # recorded at the control rate: consecutive samples a few mm apart at most
            step = np.linalg.norm(np.diff(r.positions, axis=0), axis=1)
            assert step.max() < 0.006


@pytest.mark.sim
def test_recordings_are_the_paths_the_arm_took_and_chain(
    taught: dict[str, list[Recording]],
) -> None:
    g = ContactGeometry()
    for reach, move in zip(taught["reach_before"], taught["move_forward"], strict=True):
        np.testing.assert_allclose(move.start, reach.positions[-1], atol=1e-9)
        assert move.cube_xy == reach.cube_xy
    for reach in taught["reach_before"] + taught["reach_after"]:
        # ends low, at contact height, on the correct side of the cube (within a cm)
        assert reach.goal[2] == pytest.approx(g.contact_z, abs=0.006)
    for moves, sign in ((taught["move_forward"], 1.0), (taught["move_backward"], -1.0)):
        for m in moves:
            travel = m.goal - m.positions[0]
            assert sign * travel[0] > 0.08  # pushed forward / dragged back by 8+ cm
            assert np.ptp(m.positions[:, 2]) < 0.01  # stays at contact height


@pytest.mark.sim
def test_demonstrations_vary_in_start_speed_and_shape(
    taught: dict[str, list[Recording]],
) -> None:
    for recs in taught.values():
        durations = [r.duration_s for r in recs]
        assert max(durations) - min(durations) > 0.1
        starts = np.array([r.start for r in recs])
        assert np.ptp(starts, axis=0).max() > 0.01
    peak_free = [
        float(np.max(np.linalg.norm(np.diff(r.positions, axis=0), axis=1)) / r.dt)
        for r in taught["reach_before"] + taught["reach_after"]
    ]
    peak_contact = [
        float(np.max(np.linalg.norm(np.diff(r.positions, axis=0), axis=1)) / r.dt)
        for r in taught["move_forward"] + taught["move_backward"]
    ]
    assert min(peak_free) > 0.12 and max(peak_free) < 0.45
    assert min(peak_contact) > 0.03 and max(peak_contact) < 0.15


@pytest.mark.sim
def test_teaching_is_reproducible_from_its_seed(taught: dict[str, list[Recording]]) -> None:
    again = record_demonstrations(None, "reach_before", 1, np.random.default_rng(11))
    # teach draws the push demonstrations first from the same generator
    np.testing.assert_allclose(again[0].positions, taught["reach_before"][0].positions)


@pytest.mark.sim
def test_the_demonstrated_moves_really_move_the_cube() -> None:
    sims: list[Simulator] = []

    def scene(rng: np.random.Generator) -> Simulator:
        sims.append(
            Simulator(SceneSpec((ObjectSpec("red", Zone.FAR),), seed=int(rng.integers(99))))
        )
        return sims[-1]

    recs = record_demonstrations(scene, SubAction.MOVE_BACKWARD, 2, np.random.default_rng(5))
    assert len(recs) == 2
    for sim, rec in zip(sims, recs, strict=True):
        line = sim.borderline
        after = sim.cube_poses()["cube_red"]
        assert after.zone is Zone.NEAR
        assert line.signed_distance(rec.cube_xy) > 0  # it started far
        goal = reach_after_goal(rec.cube_xy, line, ContactGeometry())
        assert np.linalg.norm(rec.start[:2] - goal[:2]) < 0.015
        assert reach_before_goal(rec.cube_xy, line, ContactGeometry())[2] == goal[2]


def test_human_path_is_smooth_and_bell_shaped() -> None:
    pts = [np.zeros(3), np.array([0.1, 0.02, 0.05]), np.array([0.2, 0.0, 0.0])]
    p = human_path(pts, 0.25, 0.01)
    np.testing.assert_allclose(p[0], pts[0], atol=1e-12)
    np.testing.assert_allclose(p[-1], pts[-1], atol=1e-12)
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.01
    assert speed.max() == pytest.approx(0.25, rel=0.15)
    assert speed[0] < 0.02 and speed[-1] < 0.02
    # passes near the middle via point
    assert np.min(np.linalg.norm(p - pts[1], axis=1)) < 2e-3
    with pytest.raises(InvalidInputError):
        human_path([np.zeros(3)], 0.25, 0.01)


def test_smooth_noise_is_small_tapered_and_seeded() -> None:
    a = smooth_noise(300, 0.001, np.random.default_rng(1))
    b = smooth_noise(300, 0.001, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert a.shape == (300, 3)
    assert np.abs(a[0]).max() == 0.0 and np.abs(a[-1]).max() < 1e-4
    assert 0.0003 < float(np.sqrt(np.mean(a**2))) < 0.0015
