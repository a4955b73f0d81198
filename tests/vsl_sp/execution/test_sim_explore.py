"""Self-grounding in the simulator (Fig. 20): the robot's own trials give Table 3."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from sim_teaching import taught_library

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import SimRobot
from vsl_sp.errors import InvalidInputError, NothingMovedError
from vsl_sp.execution.explore import explore
from vsl_sp.execution.robot import TrackingReport
from vsl_sp.learning import build_demonstration, learn_action_models, step_from_pair
from vsl_sp.perception import perceive_pair
from vsl_sp.symbols import FAR, VARIABLE, Atom, Zone

pytestmark = [pytest.mark.sim, pytest.mark.slow]

SCENE = SceneSpec(
    (ObjectSpec("orange", Zone.FAR, 0.25, -0.02), ObjectSpec("green", Zone.NEAR, 0.05, -0.28)),
    seed=3,
)
FAR_B = Atom(FAR, (VARIABLE,))


def test_the_robots_own_trials_give_table3() -> None:
    with Simulator(SCENE) as sim:
        trials = explore(SimRobot(sim), taught_library(), 4, rng=np.random.default_rng(0))
        camera = sim.camera_model("overhead")
    assert [t.action for t in trials] == ["pull", "push", "pull", "push"]
    demos = []
    for t in trials:
        step = step_from_pair(perceive_pair(t.pre, t.post, camera), t.action)
        assert step.color == t.color and step.before is not step.after, t
        demos.append(build_demonstration([step]))
    models = learn_action_models(demos)
    assert sorted(models) == ["pull", "push"]
    pull, push = models["pull"], models["push"]
    assert (pull.pre_pos, pull.pre_neg, pull.add, pull.delete) == (
        frozenset({FAR_B}),
        frozenset(),
        frozenset(),
        frozenset({FAR_B}),
    )
    assert (push.pre_pos, push.pre_neg, push.add, push.delete) == (
        frozenset(),
        frozenset({FAR_B}),
        frozenset({FAR_B}),
        frozenset(),
    )


class _Frozen(SimRobot):
    """An arm whose motions do nothing: every trial fails."""

    def follow(self, positions: NDArray[np.float64], dt: float) -> TrackingReport:
        return TrackingReport(0.0, 0.0, 0.0, 0.0)


def test_a_trial_that_moves_nothing_teaches_nothing() -> None:
    with Simulator(SCENE) as sim:
        trials = explore(_Frozen(sim), taught_library(), 2, rng=np.random.default_rng(0))
        camera = sim.camera_model("overhead")
    for t in trials:
        try:
            step = step_from_pair(perceive_pair(t.pre, t.post, camera), t.action)
        except NothingMovedError:
            continue
        # the arm going home and back may nudge a cube, but none crosses the line
        assert step.before is step.after, step
    with pytest.raises(InvalidInputError, match="trials"):
        explore(_Frozen(sim), taught_library(), 0, rng=np.random.default_rng(0))
