"""Shared corridors in the simulator: the geometric refinement chooses destinations,
approaches, order and clearing slides; the simulator's ground truth judges.

Ground truth at every observation the executor makes: between two
observations the cube that moved most is the one acted on; every other cube
must keep its zone (bystanders nudged by more than 5 mm are counted by
``bench/execution.py --scenarios``, not failed here).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from sim_teaching import taught_library
from test_sim_executor import push_pull_models as models

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import SimRobot, refiner
from vsl_sp.errors import InfeasibleSceneError
from vsl_sp.execution import ExecutionReport, PerceivedScene, PlanExecutor, planning_replanner
from vsl_sp.planning import build_task, plan
from vsl_sp.symbols import TaskGoal, TaskModel, Zone

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def run(
    objects: Sequence[ObjectSpec], task: TaskModel
) -> tuple[ExecutionReport, list[str], dict[str, Any]]:
    """Perceive, plan, execute with the refinement; report, ground-truth violations, final GT."""
    m = models()
    snaps: list[dict[str, tuple[np.ndarray, Zone | None]]] = []
    with Simulator(SceneSpec(tuple(objects))) as sim:

        def snap(_image: Any, _scene: PerceivedScene) -> None:
            snaps.append(
                {k: (np.array(p.position[:2]), p.zone) for k, p in sim.cube_poses().items()}
            )

        executor = PlanExecutor(
            SimRobot(sim),
            taught_library(),
            m,
            replanner=planning_replanner(m, task),
            ground_truth=lambda: [(p.color, p.zone) for p in sim.cube_poses().values()],
            on_observation=snap,
            refiner=refiner(sim.model, taught_library().geometry),
        )
        view = executor.look()
        steps = plan(build_task(m, view.symbolic_state(task.goal), task)).raise_for_status().steps
        report = executor.execute(steps, task.goal, view, order=task.order or None)
        final = {p.color: p.zone for p in sim.cube_poses().values()}
    bad = []
    for i, (before, after) in enumerate(itertools.pairwise(snaps)):
        dist = {k: float(np.linalg.norm(after[k][0] - before[k][0])) for k in before}
        acted = max(dist, key=lambda k: dist[k])
        bad += [
            f"observation {i + 1}: {k} moved {d * 1e3:.0f} mm, zone {before[k][1]} -> {after[k][1]}"
            for k, d in dist.items()
            if k != acted and after[k][1] is not before[k][1]
        ]
    return report, bad, final


def by_colour(**zones: Zone) -> TaskModel:
    return TaskModel("sort", TaskGoal(by_color=tuple(sorted(zones.items()))))


def angle_deg(report: ExecutionReport, symbol: str) -> float:
    """Angle from the line's normal (world x here: no tilt) of the action on ``symbol``."""
    step = next(s for s in report.steps if s.kind == "action" and s.objects == (symbol,))
    assert step.approach is not None
    return math.degrees(math.atan2(abs(step.approach[1]), abs(step.approach[0])))


def check(report: ExecutionReport, bad: list[str]) -> None:
    assert report.success, report.message
    assert report.goal_met_ground_truth is True
    assert report.replans == 0
    assert bad == []
    for s in report.steps:
        assert s.clearance_m is not None and s.clearance_m > 0.0, s


def test_two_cubes_in_one_corridor_crossing_in_opposite_directions() -> None:
    """Red must cross to far and green to near along the same corridor (the case the executor
    used to give up on): an order, a diagonal and/or a slide keeps them apart."""
    report, bad, final = run(
        (ObjectSpec("red", Zone.NEAR, 0.05, -0.14), ObjectSpec("green", Zone.FAR, 0.23, -0.14)),
        by_colour(red=Zone.FAR, green=Zone.NEAR),
    )
    check(report, bad)
    assert final == {"red": Zone.FAR, "green": Zone.NEAR}
    avoided = report.reordered or report.clearing_moves > 0
    assert avoided or max(angle_deg(report, "b_red"), angle_deg(report, "b_green")) >= 5.0


def test_three_cubes_in_a_row_behind_each_other() -> None:
    """All far: two near cubes one behind the other, a far one in line with them."""
    report, bad, final = run(
        (
            ObjectSpec("red", Zone.NEAR, 0.0, -0.18),
            ObjectSpec("green", Zone.NEAR, 0.08, -0.18),
            ObjectSpec("blue", Zone.FAR, 0.25, -0.18),
        ),
        TaskModel("keep-all-far", TaskGoal(all_objects=Zone.FAR)),
    )
    check(report, bad)
    assert set(final.values()) == {Zone.FAR}
    # the back cube's straight corridor runs through the front one: it goes after it, or
    # diagonally, or after a clearing slide
    actions = [s.objects[0] for s in report.order_used]
    avoided = report.clearing_moves > 0 or angle_deg(report, "b_red") >= 5.0
    assert actions.index("b_green") < actions.index("b_red") or avoided


def test_a_cube_right_behind_the_pushed_one() -> None:
    """The push's reach comes down where green stands: green is slid aside first (or the
    push comes in diagonally), and green ends where it was moved to, near."""
    report, bad, final = run(
        (ObjectSpec("red", Zone.NEAR, 0.07, -0.18), ObjectSpec("green", Zone.NEAR, -0.01, -0.18)),
        by_colour(red=Zone.FAR, green=Zone.NEAR),
    )
    check(report, bad)
    assert final == {"red": Zone.FAR, "green": Zone.NEAR}
    assert report.clearing_moves >= 1
    clearing = [s for s in report.steps if s.kind == "clearing"]
    assert all(s.action == "slide" and s.success for s in clearing)
    push = next(s for s in report.steps if s.kind == "action")
    assert push.clearing == tuple(s.index for s in clearing)


def test_a_cube_beside_the_line_in_the_way_of_a_diagonal() -> None:
    """Red is pulled past green (in its straight corridor); blue beside it blocks the
    diagonal to its side, so the pull goes diagonally the other way."""
    report, bad, final = run(
        (
            ObjectSpec("red", Zone.FAR, 0.25, -0.18),
            ObjectSpec("green", Zone.NEAR, 0.07, -0.15),
            ObjectSpec("blue", Zone.NEAR, 0.07, -0.07),
        ),
        TaskModel("keep-all-near", TaskGoal(all_objects=Zone.NEAR)),
    )
    check(report, bad)
    assert set(final.values()) == {Zone.NEAR}
    pull = next(s for s in report.steps if s.kind == "action")
    assert pull.approach is not None and pull.approach[1] < -0.05  # away from blue


def test_a_packed_scene_is_refused_before_any_motion() -> None:
    wall = [
        ObjectSpec(c, Zone.NEAR, 0.07, -0.34 + 0.08 * i)
        for i, c in enumerate(("green", "blue", "yellow", "orange", "purple"))
    ]
    objects = (*wall, ObjectSpec("red", Zone.FAR, 0.25, -0.18))
    m = models()
    task = TaskModel("keep-all-near", TaskGoal(all_objects=Zone.NEAR))
    with Simulator(SceneSpec(objects)) as sim:
        before = {k: np.array(p.position) for k, p in sim.cube_poses().items()}
        executor = PlanExecutor(SimRobot(sim), taught_library(), m, refiner=refiner(sim.model))
        view = executor.look()
        steps = plan(build_task(m, view.symbolic_state(task.goal), task)).raise_for_status().steps
        with pytest.raises(InfeasibleSceneError) as err:
            executor.execute(steps, task.goal, view)
        after = {k: np.array(p.position) for k, p in sim.cube_poses().items()}
    details = err.value.details or {}
    assert details["cubes"][0] == "b_red" and len(details["cubes"]) >= 2
    assert "red" in details["colors"] and err.value.code == "infeasible_scene"
    assert max(float(np.linalg.norm(after[k] - before[k])) for k in before) < 1e-3


def test_a_cube_at_the_reachable_areas_y_edge_can_be_slid_inward() -> None:
    """The palm stands beside a cube to slide it (side of the hand, standoff): the
    workspace lets it stand there for a cube at either y edge of the reachable area."""
    from sim.scene import REACHABLE_AREA

    with Simulator(SceneSpec((ObjectSpec("red", Zone.NEAR),))) as sim:
        ref = refiner(sim.model, taught_library().geometry)
        line = sim.borderline
    a = REACHABLE_AREA
    for y, inward in ((a.y_min, 1.0), (a.y_max, -1.0)):
        opts = ref.options("slide", "r", {"r": (0.05, y)}, line)
        assert any(o.approach[1] * inward > 0.9 for o in opts), (y, [o.approach for o in opts])


# Initial ground truth of the bench scenes the refinement refused (bench/execution.py
# --scenarios, seed 0): set, trial, line offset and tilt, cube centres, plan steps.
REFUSED_SCENES = [
    (
        "crowded",
        0,
        0.023384,
        1.142761,
        {
            "red": (0.3099, -0.2672),
            "green": (0.2995, -0.0942),
            "blue": (0.2509, -0.3590),
            "yellow": (0.0951, -0.0273),
            "orange": (0.2295, -0.2649),
            "purple": (0.0768, -0.2361),
        },
        [
            ("pull", "red", None),
            ("pull", "orange", None),
            ("pull", "green", None),
            ("pull", "blue", None),
        ],
    ),
    (
        "crowded",
        1,
        -0.029757,
        -7.833892,
        {
            "red": (0.2150, -0.2476),
            "green": (0.2282, -0.0444),
            "blue": (0.2740, -0.3399),
            "yellow": (-0.0159, -0.0272),
            "orange": (0.1533, -0.3570),
            "purple": (0.2999, -0.2076),
        },
        [
            ("pull", "red", None),
            ("pull", "purple", None),
            ("pull", "orange", None),
            ("pull", "green", None),
            ("pull", "blue", None),
        ],
    ),
    (
        "order4",
        16,
        0.004462,
        -6.063087,
        {
            "red": (0.2694, -0.0976),
            "green": (0.1193, -0.0318),
            "blue": (0.1968, -0.2700),
            "yellow": (0.0695, -0.2895),
        },
        [("pull", "red", 0), ("push", "green", 1), ("pull", "blue", 2), ("push", "yellow", 3)],
    ),
    (
        "order4",
        26,
        -0.007449,
        5.709457,
        {
            "red": (0.2832, -0.1589),
            "green": (0.0824, -0.0887),
            "blue": (0.3183, -0.3229),
            "yellow": (0.0275, -0.2996),
        },
        [("pull", "red", 0), ("push", "green", 1), ("pull", "blue", 2), ("push", "yellow", 3)],
    ),
]


@pytest.mark.parametrize(
    ("name", "trial", "offset", "tilt", "cubes", "steps"),
    REFUSED_SCENES,
    ids=[f"{s[0]}-{s[1]}" for s in REFUSED_SCENES],
)
def test_bench_scenes_once_refused_are_scheduled_clear(
    name: str,
    trial: int,
    offset: float,
    tilt: float,
    cubes: dict[str, tuple[float, float]],
    steps: list[tuple[str, str, int | None]],
) -> None:
    """crowded 0 needs a clear step's destination moved out of a later step's corridor
    by sliding the cube in the way of another destination (orange's straight pull past
    purple, not its diagonal into blue's corridor); the others a deeper schedule search.
    Every motion of the schedule must be clear, in the demonstrated order."""
    from vsl_sp.execution.refine import StepKey, eligible

    spec = SceneSpec(
        (ObjectSpec("red", Zone.FAR),), borderline_offset=offset, borderline_tilt_deg=tilt
    )
    with Simulator(spec) as sim:
        ref = refiner(sim.model)
        line = sim.borderline
    keys = [StepKey(a, s, r) for a, s, r in steps]
    schedule = ref.schedule(keys, cubes, line)
    assert schedule.blocked is None, schedule.blocked
    assert sorted(m.index for m in schedule.moves) == list(range(len(keys)))
    pending = list(range(len(keys)))
    for m in schedule.moves:
        assert m.index in [pending[k] for k in eligible([keys[j] for j in pending])]
        pending.remove(m.index)
        assert all(r.clear for r in (*m.clearing, m.motion))


def test_a_cube_perceived_just_past_the_reachable_areas_edge_is_still_pulled() -> None:
    """bench crowded, seed 0, trial 17: blue placed at x_max, perceived 0.5 mm past it
    (and red 0.6 mm past y_max); every pull of blue was refused as out of reach."""
    from vsl_sp.execution.refine import StepKey
    from vsl_sp.table_line import TableLine

    with Simulator(SceneSpec((ObjectSpec("red", Zone.FAR),))) as sim:
        ref = refiner(sim.model)
    line = TableLine((0.18144, 0.01185), (0.99939, -0.03502))
    cubes = {
        "b_blue": (0.3205, -0.1367),
        "b_green": (0.0845, -0.3251),
        "b_orange": (0.1134, -0.1057),
        "b_red": (0.2895, 0.0006),
        "b_yellow": (0.0182, -0.1788),
    }
    schedule = ref.schedule([StepKey("pull", "b_red"), StepKey("pull", "b_blue")], cubes, line)
    assert schedule.blocked is None, schedule.blocked
    assert all(r.clear for m in schedule.moves for r in (*m.clearing, m.motion))


def test_a_cube_a_slide_left_past_the_reachable_area_is_still_pulled_clear() -> None:
    """bench mixed3, seed 0, trial 17: a clearing slide of red near x_max landed 1.9 cm
    past it; with no pull inside the palm limits the executor fell back to the unrefined
    straight pull, which dragged blue 10 cm from far to near."""
    from vsl_sp.table_line import TableLine

    with Simulator(SceneSpec((ObjectSpec("red", Zone.FAR),))) as sim:
        ref = refiner(sim.model)
    line = TableLine((0.14027, -0.18), (0.99928, -0.03782))
    cubes = {"b_blue": (0.1942, -0.098), "b_green": (0.0859, -0.0225), "b_red": (0.3388, -0.1378)}
    r = ref.refine("pull", "b_red", cubes, line)
    assert r is not None and r.clear, r
