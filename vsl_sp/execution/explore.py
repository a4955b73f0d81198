"""Self-grounding (paper, Section 5.4 and Fig. 20): the robot tries its own primitives.

:func:`explore` runs ``trials`` trials on a :class:`~vsl_sp.execution.robot.Robot`:
each time the robot rests and looks (the pre-action observation), picks a
cube and executes a learned primitive on it with its DMPs -- ``pull`` on a
far cube, ``push`` on a near one, alternating, the paper's "the robot first
perceives the initial workspace in which one object is placed in far. Then
the robot is asked to execute the pull action" -- then rests and looks again
(the post-action observation). Nothing here decides what the action *does*:
the images go to VSL exactly like a tutor's demonstration (labelled with the
action the robot executed), and the preconditions and effects are learned
from them. A trial whose motion could not even be run (a skill refusing
the geometry) says so in :attr:`Trial.message`.

Choices are seeded (``rng``): which cube of the wanted zone is tried.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import ExecutionError, InvalidInputError, NotFoundError
from vsl_sp.execution.executor import ExecutorSettings, PerceivedScene, PlanExecutor
from vsl_sp.execution.primitives import PrimitiveLibrary
from vsl_sp.execution.robot import Robot
from vsl_sp.symbols import Zone

__all__ = ["EXPLORED_ACTIONS", "MAX_TRIALS", "Trial", "explore"]

EXPLORED_ACTIONS: tuple[tuple[str, Zone], ...] = (("pull", Zone.FAR), ("push", Zone.NEAR))
"""The primitives tried, each on a cube in this zone, alternating."""

MAX_TRIALS = 20
"""Most trials one exploration runs (each is a few seconds of simulated motion)."""


@dataclass(frozen=True)
class Trial:
    """One trial of one primitive.

    Attributes
    ----------
    index
        0-based trial number.
    action
        The primitive executed (``"pull"``, ``"push"``).
    symbol, color
        The cube tried, as the robot named it when it looked.
    pre, post
        The camera images before and after (RGB, ``(H, W, 3)``).
    message
        Why the motion did not run (empty when it ran; whether the cube
        crossed is for perception to say).
    """

    index: int
    action: str
    symbol: str
    color: str
    pre: NDArray[np.uint8]
    post: NDArray[np.uint8]
    message: str = ""


def explore(
    robot: Robot,
    library: PrimitiveLibrary,
    trials: int,
    *,
    rng: np.random.Generator,
    camera: str = "overhead",
    actions: Sequence[tuple[str, Zone]] = EXPLORED_ACTIONS,
) -> list[Trial]:
    """Run ``trials`` trials (module docstring); the robot ends at rest.

    Raises
    ------
    InvalidInputError
        ``trials`` outside 1..:data:`MAX_TRIALS`, or no cube is seen.
    PerceptionError
        The scene cannot be perceived (no borderline...).
    """
    if not 1 <= trials <= MAX_TRIALS:
        raise InvalidInputError(f"trials must be between 1 and {MAX_TRIALS}, got {trials}")
    images: list[NDArray[np.uint8]] = []

    def keep(image: NDArray[np.uint8], _: PerceivedScene) -> None:
        images.append(image)

    looker = PlanExecutor(
        robot, library, {}, settings=ExecutorSettings(camera=camera), on_observation=keep
    )
    out: list[Trial] = []
    for i in range(trials):
        view = looker.look()
        pre = images[-1]
        seen = [o for o in view.objects if o.visible and o.zone is not None]
        if not seen:
            raise InvalidInputError("the robot sees no cube to try its skills on")
        turn = [actions[(i + k) % len(actions)] for k in range(len(actions))]
        action, zone = next(((a, z) for a, z in turn if any(o.zone is z for o in seen)), turn[0])
        candidates = [o for o in seen if o.zone is zone] or seen
        obj = candidates[int(rng.integers(len(candidates)))]
        message = ""
        try:
            robot.go_home()
            motion = library.motion(
                action, obj.xy, view.line, robot.palm_position(), robot.control_dt
            )
            robot.follow(motion.positions, robot.control_dt)
        except (ExecutionError, NotFoundError) as exc:
            message = str(exc)
        robot.rest()
        post = robot.observe(camera)
        out.append(Trial(i, action, obj.symbol, obj.color, pre, post, message))
    return out
