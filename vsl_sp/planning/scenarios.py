"""The paper's reference scenarios, learned from symbolic demonstrations.

Each scenario is built the way the system builds every task: symbolic
demonstrations (what perception would report) go through the learning API
(:func:`vsl_sp.learning.learn_action_models`, :func:`vsl_sp.learning.learn_task`),
the learned models are grounded on a fixed new scene with
:func:`~vsl_sp.planning.problem.build_task`, written with
:func:`~vsl_sp.planning.pddl_io.write_pddl` and planned with the default planner.
``vsl-sp pddl regenerate`` writes them to ``pddl/<scenario>/{domain.pddl,
problem.pddl, plan.txt}``; ``vsl-sp pddl check`` reports drift.

Scenarios
---------
``table3-push-pull``
    The domain learned from one push demonstration (orange cube near -> far) and
    one pull demonstration (green cube far -> near): exactly the paper's Table 3.
    The problem: a new scene (orange near, green far) with the goal of the two
    demonstrations (orange far, green near); the two primitive demonstrations
    have no common order, so none is encoded.
``keep-all-near``
    Three demonstrations with a green and an orange cube from different initial
    configurations, each ending with every cube near: the goal generalizes to
    "every object near" and is applied to a scene with three cubes, one of a
    colour never demonstrated (yellow).
``pull-in-order``
    One demonstration pulling orange, then green, then yellow; the new scene has
    the three cubes far. The order is encoded, so the plan keeps it (although
    Fast Downward left alone prefers another one, see the next scenario).
``pull-in-order-free``
    The same task with the order switched off.
``move-twice``
    One demonstration moving a cube twice: pull orange, push green out, pull
    green back, planned on the demonstration's own initial scene (orange far,
    green near). Each move is its own order step; the plan is the tutor's.
``pull-in-order-preconditions``
    The order learned by the rule learner from four demonstrations with
    different initial configurations (paper, Fig. 24) and written as
    preconditions ("pull green IF orange is near": ``pull-green``,
    ``pull-yellow``), no trajectory constraints; the new scene has the three
    cubes far.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from vsl_sp.errors import NotFoundError, PlanningError
from vsl_sp.learning import learn_action_models, learn_task
from vsl_sp.planning.pddl_io import write_pddl
from vsl_sp.planning.planners import plan
from vsl_sp.planning.preconditions import precondition_task
from vsl_sp.planning.problem import PlanningTask, Provenance, build_task, operations_per_action
from vsl_sp.symbols import ActionModel, Demonstration, Operation, SymbolicState, Zone, object_symbol

__all__ = [
    "SCENARIOS",
    "ScenarioFiles",
    "build_scenario",
    "check_scenarios",
    "default_pddl_dir",
    "regenerate",
    "render_scenario",
    "symbolic_demonstration",
]

N, F = Zone.NEAR, Zone.FAR


def symbolic_demonstration(
    ops: list[tuple[str | None, str, Zone, Zone]], initial: Mapping[str, Zone]
) -> Demonstration:
    """A demonstration from ``(action, colour, before, after)`` operations."""
    zones = {object_symbol(c): z for c, z in initial.items()}
    colors = {object_symbol(c): c for c in initial}
    start = dict(zones)
    operations = []
    for action, color, before, after in ops:
        sym = object_symbol(color)
        assert zones[sym] is before, "scenario demonstration is inconsistent"
        operations.append(Operation(action, sym, color, before, after))
        zones[sym] = after
    return Demonstration.build(operations, start, zones, colors)


def _scene(zones: Mapping[str, Zone]) -> SymbolicState:
    return SymbolicState.from_zones(
        {object_symbol(c): z for c, z in zones.items()}, {object_symbol(c): c for c in zones}
    )


def _primitive_models() -> tuple[list[Demonstration], dict[str, ActionModel]]:
    push = symbolic_demonstration([("push", "orange", N, F)], {"orange": N})
    pull = symbolic_demonstration([("pull", "green", F, N)], {"green": F})
    return [push, pull], learn_action_models([push, pull])


def _provenance(task_demos: list[Demonstration]) -> Provenance:
    """The task's demonstration count; the domain's operations are the primitive ones."""
    primitive, models = _primitive_models()
    ops = operations_per_action(primitive, models.values())
    return Provenance(demonstrations=len(task_demos), operations=ops)


def _table3() -> PlanningTask:
    demos, models = _primitive_models()
    task = learn_task("table3-push-pull", demos, models)
    scene = _scene({"orange": N, "green": F})
    return build_task(
        models.values(), scene, task, use_order=False, provenance=_provenance(demos)
    )


def _keep_all_near() -> PlanningTask:
    _, models = _primitive_models()
    demos = [
        symbolic_demonstration([("pull", "orange", F, N)], {"green": N, "orange": F}),
        symbolic_demonstration([("pull", "green", F, N)], {"green": F, "orange": N}),
        symbolic_demonstration(
            [(None, "green", F, N), ("pull", "orange", F, N)], {"green": F, "orange": F}
        ),
    ]
    task = learn_task("keep-all-near", demos, models)
    scene = _scene({"orange": F, "green": N, "yellow": F})
    return build_task(models.values(), scene, task, provenance=_provenance(demos))


def _pull_in_order(use_order: bool) -> PlanningTask:
    _, models = _primitive_models()
    demo = symbolic_demonstration(
        [("pull", "orange", F, N), ("pull", "green", F, N), ("pull", "yellow", F, N)],
        {"orange": F, "green": F, "yellow": F},
    )
    task = learn_task("pull-in-order", [demo], models)
    scene = _scene({"yellow": F, "green": F, "orange": F})
    name = "pull-in-order" if use_order else "pull-in-order-free"
    return build_task(
        models.values(), scene, task, use_order=use_order, name=name,
        provenance=_provenance([demo]),
    )


MOVE_TWICE_INITIAL: dict[str, Zone] = {"orange": F, "green": N}
"""The initial scene of the ``move-twice`` demonstration (and of its problem)."""

MOVE_TWICE_OPERATIONS: list[tuple[str | None, str, Zone, Zone]] = [
    ("pull", "orange", F, N),
    ("push", "green", N, F),
    ("pull", "green", F, N),
]
"""Pull orange, push green out, pull green back: one cube moved twice."""


def _move_twice() -> PlanningTask:
    _, models = _primitive_models()
    demo = symbolic_demonstration(MOVE_TWICE_OPERATIONS, MOVE_TWICE_INITIAL)
    task = learn_task("move-twice", [demo], models)
    return build_task(
        models.values(), _scene(MOVE_TWICE_INITIAL), task, provenance=_provenance([demo])
    )


FIG24_DEMONSTRATIONS: tuple[tuple[tuple[str, ...], Mapping[str, Zone]], ...] = (
    (("orange", "green", "yellow"), {"orange": F, "green": F, "yellow": F}),
    (("green",), {"orange": N, "green": F, "yellow": N}),
    (("orange", "yellow"), {"orange": F, "green": N, "yellow": F}),
    (("orange", "green"), {"orange": F, "green": F, "yellow": N}),
)
"""The ``pull-in-order-preconditions`` demonstrations: (colours pulled, initial zones)."""


def _pull_in_order_preconditions() -> PlanningTask:
    _, models = _primitive_models()
    demos = [
        symbolic_demonstration([("pull", c, F, N) for c in pulled], initial)
        for pulled, initial in FIG24_DEMONSTRATIONS
    ]
    task = learn_task("pull-in-order-preconditions", demos, models)
    scene = _scene({"yellow": F, "green": F, "orange": F})
    return precondition_task(models, scene, task)


_BUILDERS: dict[str, Callable[[], PlanningTask]] = {
    "table3-push-pull": _table3,
    "keep-all-near": _keep_all_near,
    "pull-in-order": lambda: _pull_in_order(True),
    "pull-in-order-free": lambda: _pull_in_order(False),
    "move-twice": _move_twice,
    "pull-in-order-preconditions": _pull_in_order_preconditions,
}

SCENARIOS: tuple[str, ...] = tuple(_BUILDERS)
"""Scenario names, in the order they are written."""


@dataclass(frozen=True)
class ScenarioFiles:
    """The three files of one scenario."""

    name: str
    domain: str
    problem: str
    plan: str

    def as_dict(self) -> dict[str, str]:
        """File name -> content."""
        return {"domain.pddl": self.domain, "problem.pddl": self.problem, "plan.txt": self.plan}


def build_scenario(name: str) -> PlanningTask:
    """The planning task of scenario ``name``.

    Raises
    ------
    NotFoundError
        No such scenario.
    """
    try:
        return _BUILDERS[name]()
    except KeyError:
        raise NotFoundError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None


def render_scenario(name: str) -> ScenarioFiles:
    """Domain, problem and validated plan (IPC lines) of scenario ``name``.

    Raises
    ------
    PlanningError
        The default planner found no plan (the scenarios are all solvable).
    """
    task = build_scenario(name)
    files = write_pddl(task)
    result = plan(task)
    if not result.valid:
        raise PlanningError(f"scenario {name}: {result.status}: {result.message}")
    plan_text = "".join(f"{step}\n" for step in result.steps)
    return ScenarioFiles(name, files.domain, files.problem, plan_text)


def default_pddl_dir() -> Path:
    """The repository's ``pddl/`` directory (``./pddl`` when not run from a checkout)."""
    repo = Path(__file__).resolve().parents[2]
    if (repo / "pyproject.toml").exists() and (repo / "pddl").is_dir():
        return repo / "pddl"
    return Path("pddl")


def regenerate(out_dir: Path | None = None) -> list[Path]:
    """Write every scenario under ``out_dir`` (default :func:`default_pddl_dir`).

    Returns
    -------
    list of Path
        The files written.
    """
    root = out_dir if out_dir is not None else default_pddl_dir()
    written = []
    for name in SCENARIOS:
        d = root / name
        d.mkdir(parents=True, exist_ok=True)
        for fname, text in render_scenario(name).as_dict().items():
            (d / fname).write_text(text)
            written.append(d / fname)
    return written


def check_scenarios(pddl_dir: Path | None = None) -> list[str]:
    """Differences between freshly rendered scenarios and the files in ``pddl_dir``.

    Returns
    -------
    list of str
        One line per missing or differing file (empty when up to date).
    """
    root = pddl_dir if pddl_dir is not None else default_pddl_dir()
    drift = []
    for name in SCENARIOS:
        for fname, text in render_scenario(name).as_dict().items():
            path = root / name / fname
            if not path.exists():
                drift.append(f"{path}: missing")
            elif path.read_text() != text:
                drift.append(f"{path}: differs from the regenerated file")
    return drift
