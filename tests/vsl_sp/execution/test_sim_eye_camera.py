"""A plan made from the eye camera's observation is executed perceiving with the eye camera."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from sim_teaching import taught_library

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import SimRobot
from vsl_sp.execution import ExecutorSettings, PerceivedScene, PlanExecutor
from vsl_sp.learning import learn_action_models
from vsl_sp.planning import build_task, plan
from vsl_sp.symbols import Demonstration, Operation, TaskGoal, TaskModel, Zone

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def test_eye_camera_plan_and_execution() -> None:
    pull = Demonstration.build(
        [Operation("pull", "b_o", "orange", Zone.FAR, Zone.NEAR)],
        {"b_o": Zone.FAR},
        {"b_o": Zone.NEAR},
        {"b_o": "orange"},
    )
    models = learn_action_models([pull])
    task = TaskModel("keep-all-near", TaskGoal(all_objects=Zone.NEAR))
    scene = SceneSpec(
        (ObjectSpec("red", Zone.FAR, 0.25, -0.02), ObjectSpec("blue", Zone.NEAR, 0.05, -0.28)),
        seed=3,
    )
    images: list[NDArray[np.uint8]] = []

    def seen(image: NDArray[np.uint8], _: PerceivedScene) -> None:
        images.append(image)

    with Simulator(scene) as sim:
        executor = PlanExecutor(
            SimRobot(sim),
            taught_library(),
            models,
            settings=ExecutorSettings(camera="eye"),
            on_observation=seen,
        )
        view = executor.look()

        # what the executor looked at is the eye camera's image, not the overhead one
        def gap(a: NDArray[np.uint8], b: NDArray[np.uint8]) -> float:
            return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean())

        eye, overhead = sim.observe("eye"), sim.observe("overhead")
        assert gap(images[0], eye) < 0.2 * gap(images[0], overhead)
        state = view.symbolic_state(task.goal)
        assert state.zones() == {"b_blue": Zone.NEAR, "b_red": Zone.FAR}
        steps = plan(build_task(models, state, task)).raise_for_status().steps
        assert [str(s) for s in steps] == ["(pull b_red)"]
        report = executor.execute(steps, task.goal, view)
        truth = {p.color: p.zone for p in sim.cube_poses().values()}
    assert report.success, report.message
    assert truth == {"red": Zone.NEAR, "blue": Zone.NEAR}
    assert len(images) == 2  # the first look and the check after the pull
