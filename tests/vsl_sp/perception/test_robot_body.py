"""The robot's own dark body and arm in view are not the borderline (rendered world).

The robot's materials are made near-black and its right arm is posed reaching
across the table, so a long dark band with table on both sides lies across
both cameras' views; the line found must still be the stripe, and a pair with
the arm in view must still name the moved cube and its zones.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim import ObjectSpec, SceneSpec, Simulator
from vsl_sp.perception import detect_borderline, perceive_pair
from vsl_sp.perception.linecache import BorderlineCache
from vsl_sp.perception.rectify import borderline_on_table

pytestmark = pytest.mark.sim

ROBOT_MATERIALS = ("robot_white", "robot_dark", "robot_skin")
ARM_POSES = (
    {"r_shoulder_pitch": -1.3, "r_shoulder_roll": 0.3, "r_elbow": 0.5},
    {"r_shoulder_pitch": -1.1, "r_shoulder_roll": 0.6, "r_elbow": 0.9, "torso_yaw": 0.3},
)


def _dark_robot(sim: Simulator, grey: float) -> None:
    for name in ROBOT_MATERIALS:
        mid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_MATERIAL, name)
        assert mid >= 0, name
        sim.model.mat_rgba[mid, :3] = grey


@pytest.mark.parametrize("pose", range(len(ARM_POSES)))
@pytest.mark.parametrize("camera", ["overhead", "eye"])
def test_dark_arm_across_the_table_is_not_the_borderline(pose: int, camera: str) -> None:
    rng = np.random.default_rng(pose)
    spec = SceneSpec(
        (ObjectSpec("red", x=0.06, y=-0.01), ObjectSpec("green"), ObjectSpec("yellow")),
        seed=11 + pose,
        borderline_tilt_deg=float(rng.uniform(-6, 6)),
    )
    with Simulator(spec) as sim:
        _dark_robot(sim, float(rng.uniform(0.02, 0.08)))
        sim.set_arm_pose(ARM_POSES[pose])
        cam = sim.camera_model(camera)
        pre = sim.render(camera)
        line = borderline_on_table(detect_borderline(pre), cam)
        truth = sim.borderline
        # the found line is the stripe: same direction, through the stripe's centre
        n_true = np.asarray(truth.normal)
        assert abs(float(np.dot(line.normal, n_true))) > np.cos(np.radians(2.0))
        assert abs(float(np.dot(np.asarray(line.point) - truth.point, n_true))) < 0.006
        # the red cube goes across the line; the arm stays where it is
        before = sim.cube_poses()["cube_red"]
        sim.set_cube_pose("cube_red", (0.24, -0.01, 0.0255), 0.0)
        sim.settle()
        after = sim.cube_poses()["cube_red"]
        post = sim.render(camera)
    assert before.zone is not after.zone
    obs = perceive_pair(pre, post, cam, cache=BorderlineCache())
    assert obs.moved.color == "red"
    assert obs.moved.pre.zone is before.zone
    assert obs.moved.post.zone is after.zone
