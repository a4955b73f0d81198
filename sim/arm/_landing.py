"""Where the simulated cubes land under the learned motions: the refinement's :class:`Landing`.

:func:`measure_landing` executes pushes, pulls and clearing slides of single
cubes in the simulator, each commanded (no landing model) to a destination
the refinement offers, at several angles and both ways, and fits per action
the affine map from the commanded cube displacement to the one the ground
truth shows (least squares, hand frame). The refinement inverts it
(:meth:`vsl_sp.execution.refine.Landing.command`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sim.arm._corridor import refiner
from sim.arm._robot import SimRobot
from sim.scene import ObjectSpec, SceneSpec
from sim.simulator import Simulator
from vsl_sp.execution.primitives import PrimitiveLibrary
from vsl_sp.execution.refine import Landing, hand_frame
from vsl_sp.symbols import Zone

ANGLES_DEG = (-20.0, -10.0, 0.0, 10.0, 20.0)
"""Approach angles of the measured pushes and pulls (from the line's normal)."""
SLIDE_M = 0.05
"""Length of the measured slides."""


LANDING = (
    Landing("push", ((1.0, 0.004), (0.0, 0.583)), (-0.0015, 0.0118)),
    Landing("pull", ((1.0, 0.017), (0.0, 0.670)), (0.0002, -0.0138)),
    Landing("slide", ((1.0, 0.154), (0.0, 0.960)), (-0.0016, 0.0002)),
)
"""The simulator's landing maps, as :func:`measure_landing` printed them for the library
``bench/execution.py --scenarios`` learns (5 kinesthetic demonstrations per action, tutor
seed 17; ``repeats=2``, seed 0): a push or pull carries the cube only ~60 % of the
sideways travel and drifts it ~12 mm sideways (push to +y, pull to -y) even when
straight; a slide carries it 96 % and drifts it along the line's normal by 15 % of its
length. ``tests/sim/test_landing.py`` measures again and compares."""


def _start(action: str, rng: np.random.Generator) -> tuple[Zone, float, float]:
    if action == "pull":
        return Zone.FAR, float(rng.uniform(0.24, 0.28)), float(rng.uniform(-0.24, -0.1))
    x = float(rng.uniform(0.02, 0.06)) if action == "push" else float(rng.uniform(0.04, 0.09))
    return Zone.NEAR, x, float(rng.uniform(-0.26, -0.1))


def _fit(cmd: np.ndarray, got: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares ``got = m @ cmd + offset`` (rows); a commanded component that varies
    by less than 2 cm (the travel of pushes and pulls along the hand axis, always about
    the same; a slide's, zero) keeps the identity column: its share would only trade
    off against the offset."""
    varies = cmd.std(axis=0) > 0.02
    m = np.eye(2)
    design = np.hstack([cmd[:, varies], np.ones((len(cmd), 1))])
    rest = got - cmd[:, ~varies] @ m[:, ~varies].T
    coef, *_ = np.linalg.lstsq(design, rest, rcond=None)
    m[:, varies] = coef[:-1].T
    return m, coef[-1]


def measure_landing(
    library: PrimitiveLibrary, seed: int = 0, repeats: int = 1
) -> tuple[Landing, ...]:
    """The landing map of push, pull (and slide, when learned) under ``library``'s motions.

    ``repeats`` moves per angle of :data:`ANGLES_DEG` (push and pull), and
    ``repeats * len(ANGLES_DEG) // 2 + 1`` slides of :data:`SLIDE_M` each way;
    cube positions drawn from ``seed``. Each move is commanded without a
    landing map, the ground truth says where the cube went.
    """
    rng = np.random.default_rng(seed)
    actions = ["push", "pull"] + (["slide"] if library.can_slide else [])
    out = []
    for action in actions:
        wanted = (
            [a for a in ANGLES_DEG for _ in range(repeats)]
            if action != "slide"
            else [s for s in (1.0, -1.0) for _ in range(repeats * len(ANGLES_DEG) // 2 + 1)]
        )
        cmd_rows, got_rows = [], []
        for want in wanted:
            zone, x, y = _start(action, rng)
            with Simulator(SceneSpec((ObjectSpec("red", zone, x, y),))) as sim:
                robot = SimRobot(sim)
                ref = refiner(sim.model, library.geometry)
                ref = dataclasses.replace(
                    ref, settings=dataclasses.replace(ref.settings, landing=())
                )
                name = sim.cube_names[0]
                c = np.array(sim.cube_poses()[name].position[:2], dtype=np.float64)
                opts = ref.options(action, name, {name: (float(c[0]), float(c[1]))}, sim.borderline)
                if action == "slide":
                    opts = [
                        o
                        for o in opts
                        if np.sign(o.approach[1]) == want
                        and abs(float(np.hypot(*(o.goals.cube_target - c))) - SLIDE_M) < 1e-3
                    ]
                    pick = opts[0] if opts else None
                else:
                    straight = [o for o in opts if abs(o.angle_deg - want) < 1e-6]
                    pick = min(
                        straight,
                        key=lambda o: float(np.hypot(*(o.goals.cube_target - c))),
                        default=None,
                    )
                if pick is None:
                    continue
                robot.go_home()
                motion = library.motion_for(
                    pick.goals, sim.borderline, robot.palm_position(), robot.control_dt
                )
                robot.follow(motion.positions, robot.control_dt)
                robot.rest()
                sim.settle()
                end = np.array(sim.cube_poses()[name].position[:2], dtype=np.float64)
                frame = hand_frame(ref.corridor)
                cmd_rows.append(frame @ (pick.goals.cube_target - c))
                got_rows.append(frame @ (end - c))
        cmd = np.asarray(cmd_rows)
        got = np.asarray(got_rows)
        m, offset = _fit(cmd, got)
        out.append(
            Landing(
                action,
                ((float(m[0, 0]), float(m[0, 1])), (float(m[1, 0]), float(m[1, 1]))),
                (float(offset[0]), float(offset[1])),
            )
        )
    return tuple(out)


__all__ = ["ANGLES_DEG", "SLIDE_M", "measure_landing"]
