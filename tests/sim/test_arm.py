"""SimRobot: differential IK tracking, joint limits, home and rest poses."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import (
    ContactGeometry,
    SimRobot,
    SubAction,
    scripted_path,
)
from sim.scene import REACHABLE_AREA
from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.robot import Robot, TrackingReport
from vsl_sp.symbols import Zone

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def empty_sim() -> Iterator[Simulator]:
    """A scene without cubes (pure arm kinematics and dynamics)."""
    with Simulator(SceneSpec(())) as s:
        yield s


def _grid() -> list[tuple[float, float]]:
    a = REACHABLE_AREA
    return [
        (float(x), float(y))
        for x in np.linspace(a.x_min, a.x_max, 5)
        for y in np.linspace(a.y_min, a.y_max, 4)
    ]


def test_sim_robot_satisfies_the_robot_protocol(empty_sim: Simulator) -> None:
    robot = SimRobot(empty_sim)
    assert isinstance(robot, Robot)
    assert robot.control_dt == pytest.approx(0.01)


def test_ik_reaches_approach_points_across_the_reachable_area(empty_sim: Simulator) -> None:
    """From home, the scripted reaches end on their goal within 2 cm everywhere, ~mm typically."""
    robot = SimRobot(empty_sim)
    line = empty_sim.borderline
    geo = ContactGeometry()
    lim = robot.joint_limits()
    errors = []
    for xy in _grid():
        near = line.signed_distance(xy) < 0
        sub = SubAction.REACH_BEFORE if near else SubAction.REACH_AFTER
        robot.place("home")
        path = scripted_path(sub, robot.palm_position(), xy, line, robot.control_dt, geo)
        report = robot.follow(path, robot.control_dt)
        assert isinstance(report, TrackingReport)
        errors.append(report.final_error_m)
        # joint limits hold inside the solver: commands never leave the ranges
        cmd = robot.commanded_positions()
        assert np.all(cmd >= lim[:, 0] - 1e-9) and np.all(cmd <= lim[:, 1] + 1e-9)
    assert max(errors) < 0.02, errors
    assert float(np.median(errors)) < 0.003, errors


def test_joint_limits_hold_even_for_unreachable_targets(empty_sim: Simulator) -> None:
    """Targets far out of reach drive joints onto their limits, never past them."""
    robot = SimRobot(empty_sim)
    lim = robot.joint_limits()
    for target in ([0.9, -0.2, 0.02], [0.1, 0.6, 0.05], [0.1, -0.2, -0.3]):
        robot.place("home")
        here = robot.palm_position()
        path = np.linspace(here, np.array(target), 150)
        report = robot.follow(path, robot.control_dt)
        assert report.final_error_m > 0.05  # genuinely unreachable
        trace_q = robot.joint_positions()
        cmd = robot.commanded_positions()
        assert np.all(cmd >= lim[:, 0] - 1e-9) and np.all(cmd <= lim[:, 1] + 1e-9)
        assert np.all(trace_q >= lim[:, 0] - 0.02) and np.all(trace_q <= lim[:, 1] + 0.02)


def test_home_and_rest_poses_round_trip_without_touching_cubes() -> None:
    spec = SceneSpec(
        (ObjectSpec("red", Zone.NEAR), ObjectSpec("blue", Zone.FAR), ObjectSpec("green")), seed=4
    )
    with Simulator(spec) as sim:
        robot = SimRobot(sim, start="rest")
        assert sim.arm_at_rest()
        before = {k: np.array(v.position) for k, v in sim.cube_poses().items()}
        robot.go_home()
        np.testing.assert_allclose(robot.joint_positions(), robot.home_q, atol=0.02)
        assert robot.palm_position()[2] > 0.10  # well above the cube tops (5 cm)
        robot.rest()
        assert sim.arm_at_rest()
        after = {k: np.array(v.position) for k, v in sim.cube_poses().items()}
        for k in before:
            assert np.linalg.norm(after[k] - before[k]) < 1e-3, k


def test_follow_tracks_a_free_space_trajectory_and_reports(empty_sim: Simulator) -> None:
    robot = SimRobot(empty_sim)
    robot.reset_timings()
    start = robot.palm_position()
    goal = start + np.array([0.0, -0.08, -0.04])
    path = np.linspace(start, goal, 101)  # 0.09 m in 1 s, sampled at 100 Hz
    report = robot.follow(path, 0.01)
    assert report.max_error_m < 0.03
    assert report.final_error_m < 0.003
    assert report.duration_s == pytest.approx(1.0 + robot.settings.settle_s, abs=0.02)
    assert report.wall_s > 0.0
    assert robot.last_trace.shape == (101 + round(robot.settings.settle_s / 0.01) + 1, 3)
    assert robot.timings["ik"] > 0.0 and robot.timings["physics"] > 0.0
    assert robot.counts["physics_steps"] == 5 * robot.counts["control_steps"]


def test_follow_resamples_other_sample_periods(empty_sim: Simulator) -> None:
    robot = SimRobot(empty_sim)
    start = robot.palm_position()
    path = np.linspace(start, start + np.array([0.05, 0.0, 0.0]), 26)  # dt 0.04 -> 1 s
    report = robot.follow(path, 0.04)
    assert report.duration_s == pytest.approx(1.0 + robot.settings.settle_s, abs=0.02)
    assert report.final_error_m < 0.003


@pytest.mark.parametrize(
    ("positions", "dt"),
    [(np.zeros((5, 2)), 0.01), (np.full((5, 3), np.nan), 0.01), (np.zeros((5, 3)), 0.0)],
)
def test_follow_rejects_unusable_trajectories(
    empty_sim: Simulator, positions: np.ndarray, dt: float
) -> None:
    robot = SimRobot(empty_sim)
    with pytest.raises(InvalidInputError):
        robot.follow(positions, dt)


def test_home_keyframe_of_the_model_is_the_arm_home(empty_sim: Simulator) -> None:
    from sim.arm import ARM_JOINTS, HOME_POSE, TORSO_JOINTS

    key = empty_sim.model.key("home")
    for j in TORSO_JOINTS + ARM_JOINTS:
        adr = empty_sim.model.jnt_qposadr[empty_sim.model.joint(j).id]
        assert key.qpos[adr] == pytest.approx(HOME_POSE[j]), j


def test_ik_runs_on_the_robot_alone_with_the_same_kinematics() -> None:
    import mujoco

    from sim.arm import kinematic_model

    spec = SceneSpec((ObjectSpec("red"), ObjectSpec("blue"), ObjectSpec("green")), seed=2)
    with Simulator(spec) as sim:
        kin, qmap = kinematic_model(sim)
        assert kin.nq == kin.nv == 10  # no cube free joints in the IK's QP
        rng = np.random.default_rng(0)
        d = mujoco.MjData(kin)
        for _ in range(5):
            q = rng.uniform(kin.jnt_range[:, 0], kin.jnt_range[:, 1])
            sim.data.qpos[qmap] = q
            mujoco.mj_kinematics(sim.model, sim.data)
            d.qpos[:] = q
            mujoco.mj_kinematics(kin, d)
            np.testing.assert_allclose(
                d.site("palm_contact").xpos, sim.data.site("palm_contact").xpos, atol=1e-12
            )
