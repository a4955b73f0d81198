"""PalmIK's closed-form QP solve: the same answer as mink's QP solver, joint limits included."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers

from sim import SceneSpec, Simulator
from sim.arm import HOME_POSE, ArmSettings, IKSettings, SimRobot, box_qp, kinematic_model
from sim.arm._ik import PalmIK
from sim.simulator import ARM_JOINTS, TORSO_JOINTS


def _daqp(h: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The reference: the box QP through qpsolvers/daqp as two-sided inequalities."""
    n = len(c)
    g = np.vstack([np.eye(n), -np.eye(n)])
    x = qpsolvers.solve_qp(h, -c, g, np.concatenate([hi, -lo]), solver="daqp")
    assert x is not None
    return np.asarray(x)


def test_box_qp_matches_the_qp_solver_with_bounds_active() -> None:
    rng = np.random.default_rng(3)
    active = 0
    for _ in range(200):
        n = int(rng.integers(2, 11))
        a = rng.normal(size=(n + 3, n))
        h = a.T @ a + 1e-3 * np.eye(n)
        c = rng.normal(size=n)
        lo = -rng.uniform(0.0, 0.5, n)
        hi = rng.uniform(0.0, 0.5, n)
        x = box_qp(h, c, lo, hi, x0=rng.uniform(lo, hi))
        assert x is not None
        ref = _daqp(h, c, lo, hi)
        np.testing.assert_allclose(x, ref, atol=1e-8)
        active += int(np.any(np.isclose(x, lo) | np.isclose(x, hi)))
    assert active > 100  # most problems had a bound active: the check covers the active set


def test_box_qp_refuses_what_it_cannot_certify() -> None:
    """A singular Hessian gives no certified optimum: None (the caller then runs the QP solver)."""
    h = np.zeros((2, 2))
    assert box_qp(h, np.array([1.0, 0.0]), -np.ones(2), np.ones(2)) is None


def _ik_pair(sim: Simulator) -> tuple[PalmIK, PalmIK]:
    model, _ = kinematic_model(sim)
    joints = TORSO_JOINTS + ARM_JOINTS
    home = np.array([HOME_POSE[j] for j in joints])
    costs = np.array([0.1 if j in TORSO_JOINTS else 0.02 for j in joints])
    fast = PalmIK(model, "palm_contact", joints, home, IKSettings(), costs)
    ref = PalmIK(model, "palm_contact", joints, home, IKSettings(closed_form=False), costs)
    return fast, ref


def test_closed_form_ik_follows_the_qp_solver_step_for_step_into_the_joint_limits() -> None:
    """Targets far outside the reach drive joints onto their limits; every step agrees.

    Both solve from the same configuration at every step (the QP solver's),
    to 1e-7 rad: with several joints on their limits and the palm far from an
    unreachable target the QP solver's own tolerances show (measured: 4e-9 rad
    per step); on the scripted motions the two agree to 1e-15.
    """
    with Simulator(SceneSpec(())) as sim:
        fast, ref = _ik_pair(sim)
        start = fast.site_position()
        far = [
            start + np.array([0.6, -0.5, -0.3]),
            start + np.array([-0.4, 0.5, 0.4]),
            start + np.array([0.5, 0.4, -0.4]),
        ]
        at_limit = 0
        for goal in far:
            for k in range(150):
                target = start + (goal - start) * min(1.0, (k + 1) / 50)
                fast.configuration.update(ref.configuration.q)
                q_fast = fast.step(target, 0.01)
                q_ref = ref.step(target, 0.01)
                np.testing.assert_allclose(q_fast, q_ref, atol=1e-7)
                gap = np.minimum(q_fast - fast.lower, fast.upper - q_fast)
                at_limit += int(gap.min() < 1e-3)
        assert at_limit > 50  # the limits were reached and held
        assert fast.solver_calls == 0  # ... and solved without the QP solver
        assert ref.solver_calls == 450


@pytest.mark.sim
@pytest.mark.slow
def test_scripted_push_is_the_same_motion_with_either_solver() -> None:
    """The whole physical push (arm and cube) agrees to 1e-9 m with the closed form on or off."""
    from sim import ObjectSpec
    from sim.arm import run_scripted
    from vsl_sp.symbols import Zone

    ends, traces = [], []
    for closed in (True, False):
        spec = SceneSpec((ObjectSpec("red", Zone.NEAR), ObjectSpec("blue")), seed=4)
        with Simulator(spec) as sim:
            robot = SimRobot(sim, ArmSettings(ik=IKSettings(closed_form=closed)))
            out = run_scripted(robot, sim, "push", sim.cube_names[0], go_home=False)
            ends.append(np.array([p.position for p in sim.cube_poses().values()]))
            traces.append(robot.last_trace)
            assert out.success
    np.testing.assert_allclose(ends[0], ends[1], atol=1e-9)
    np.testing.assert_allclose(traces[0], traces[1], atol=1e-9)
