"""External planners configured as command templates, and their one configuration reader.

An :class:`ExternalPlanner` is configuration (never built from a request): a
command as an argument list whose items contain ``{domain}`` and
``{problem}`` (and optionally ``{plan}``), replaced by paths in a fresh
temporary directory holding the task's PDDL files -- adapted to what the
planner can read (``constraints``, ``negative_preconditions``, see
:mod:`._adapters`). The plan is read from the ``{plan}`` file when the planner
wrote one (or from the highest-numbered ``{plan}.N`` an anytime planner
wrote), else from standard output (:func:`._output.plan_from_output`), and
mapped back to the task's actions. The exit code is not trusted: some planners
exit 0 on failure or ignore constraints, and the caller validates every plan.
Output with no plan means "no plan": reported as unsolvable if the output says
so (``unsolvable``, ``no solution``, ``no plan``), else as a planner failure.

:func:`parse_external_planners` is the ONE reader of planner configurations:
``vsl-sp plan --planners FILE``, ``VSL_SP_EXTERNAL_PLANNERS`` (read by the CLI
through :func:`configured_external_planners` and by the service's settings)
all go through it, with one validation.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from typing import Literal as TypingLiteral

from unified_planning.plans import ActionInstance

from vsl_sp.errors import (
    InvalidInputError,
    PlannerFailedError,
    UnsolvableError,
)
from vsl_sp.planning.pddl_io import PddlFiles, write_pddl, write_up_pddl_with_names
from vsl_sp.planning.planners._adapters import (
    CONSTRAINT_MODES,
    NEGATIVE_MODES,
    adapt_for_features,
    ground_goal,
    positive_dual,
)
from vsl_sp.planning.planners._compile import build_and_compile
from vsl_sp.planning.planners._outcome import Outcome
from vsl_sp.planning.planners._output import plan_from_output
from vsl_sp.planning.planners._process import run_planner
from vsl_sp.planning.problem import PlanningTask
from vsl_sp.planning.up_model import UP_LOCK
from vsl_sp.symbols import PlanStep

__all__ = [
    "ENV_VAR",
    "EXAMPLE_EXTERNAL_PLANNERS",
    "ExternalPlanner",
    "configured_external_planners",
    "load_external_planners",
    "parse_external_planners",
    "solve_external",
]

ENV_VAR = "VSL_SP_EXTERNAL_PLANNERS"
"""Environment variable holding the external planners as JSON (CLI and service)."""

PLACEHOLDERS: tuple[str, ...] = ("{domain}", "{problem}", "{plan}")
_REQUIRED = ("{domain}", "{problem}")
_PLACEHOLDER_RE = re.compile(r"\{[^{}]*\}")
_KEYS = ("command", "timeout_s", "constraints", "negative_preconditions")
_NO_PLAN_RE = re.compile(r"unsolvable|no solution|no plan|search stopped without finding", re.I)

EXAMPLE_EXTERNAL_PLANNERS: dict[str, dict[str, Any]] = {
    "lama": {
        "command": [
            "fast-downward",
            "--alias",
            "lama-first",
            "--plan-file",
            "{plan}",
            "{domain}",
            "{problem}",
        ],
        "timeout_s": 60,
        "constraints": "compile",
    },
}
"""The documented example: Fast Downward's own driver, which reads no
``:constraints``, given the compiled task (ordered problems plan)."""


@dataclass(frozen=True)
class ExternalPlanner:
    """A planner run as a command.

    Attributes
    ----------
    name
        The name requests use.
    command
        Argument list (no shell); its items must contain ``{domain}`` and
        ``{problem}`` and may contain ``{plan}`` (no other ``{...}``).
    timeout_s
        Upper bound on its wall-clock time (seconds); a request may only lower it.
    constraints
        ``"keep"``: the PDDL 3.0 files with ``(:constraints ...)``;
        ``"compile"``: unified-planning's compiled task (no constraints; needs
        conditional effects); ``"drop"``: the files without them (its plans are
        still validated against them).
    negative_preconditions
        ``"keep"`` or ``"compile"``: a positive dual predicate (``near``)
        instead of negative literals (for planners refusing ADL, e.g. OPTIC).

    Raises
    ------
    InvalidInputError
        Any of the above does not hold (the message says which).
    """

    name: str
    command: tuple[str, ...]
    timeout_s: float = 60.0
    constraints: TypingLiteral["keep", "compile", "drop"] = "keep"
    negative_preconditions: TypingLiteral["keep", "compile"] = "keep"

    def __post_init__(self) -> None:
        what = f"external planner {self.name!r}"
        object.__setattr__(self, "command", tuple(self.command))
        if not self.name:
            raise InvalidInputError("an external planner needs a name")
        if not self.command or not all(isinstance(a, str) and a for a in self.command):
            raise InvalidInputError(f"{what}: the command must be a non-empty list of strings")
        text = " ".join(self.command)
        unknown = sorted(set(_PLACEHOLDER_RE.findall(text)) - set(PLACEHOLDERS))
        if unknown:
            raise InvalidInputError(
                f"{what}: unknown placeholder {', '.join(unknown)} in the command; "
                f"known: {', '.join(PLACEHOLDERS)}"
            )
        absent = [p for p in _REQUIRED if p not in text]
        if absent:
            raise InvalidInputError(
                f"{what}: the command must contain {' and '.join(absent)} "
                "(the planner has to be given the task's files)"
            )
        if not self.timeout_s > 0:
            raise InvalidInputError(f"{what}: timeout_s must be positive")
        if self.constraints not in CONSTRAINT_MODES:
            raise InvalidInputError(
                f"{what}: constraints must be one of {', '.join(CONSTRAINT_MODES)}"
            )
        if self.negative_preconditions not in NEGATIVE_MODES:
            raise InvalidInputError(
                f"{what}: negative_preconditions must be one of {', '.join(NEGATIVE_MODES)}"
            )

    def argv(self, domain: str, problem: str, plan: str) -> list[str]:
        """The command with its placeholders replaced."""
        return [
            arg.replace("{domain}", domain).replace("{problem}", problem).replace("{plan}", plan)
            for arg in self.command
        ]

    def capped(self, max_timeout_s: float) -> ExternalPlanner:
        """The same planner with its time limit at most ``max_timeout_s``."""
        return dataclasses.replace(self, timeout_s=min(self.timeout_s, max_timeout_s))


def parse_external_planners(
    value: str | Mapping[str, Any] | None, source: str = ENV_VAR
) -> dict[str, ExternalPlanner]:
    """External planners from JSON text or its parsed mapping (the one reader).

    The value maps names to ``{"command": [...], "timeout_s": 60, "constraints":
    "keep", "negative_preconditions": "keep"}`` (all but ``command`` optional),
    e.g. :data:`EXAMPLE_EXTERNAL_PLANNERS`.

    Raises
    ------
    InvalidInputError
        Not JSON, not that shape, an unknown key, or a planner that
        :class:`ExternalPlanner` refuses; the message names ``source``.
    """
    if value is None or value == "":
        return {}
    data: Any = value
    if isinstance(value, str):
        try:
            data = json.loads(value)
        except ValueError as exc:
            raise InvalidInputError(f"{source}: not JSON: {exc}") from exc
    if not isinstance(data, Mapping):
        raise InvalidInputError(f"{source}: expected an object of planner names")
    out: dict[str, ExternalPlanner] = {}
    for name, spec in data.items():
        if isinstance(spec, ExternalPlanner):
            out[str(name)] = spec
            continue
        if not isinstance(spec, Mapping) or not isinstance(spec.get("command"), list):
            raise InvalidInputError(f"{source}: planner {name!r} needs a command list")
        extra = sorted(set(spec) - set(_KEYS))
        if extra:
            raise InvalidInputError(
                f"{source}: planner {name!r}: unknown key {', '.join(map(repr, extra))} "
                f"(known: {', '.join(_KEYS)})"
            )
        timeout = spec.get("timeout_s", 60.0)
        if isinstance(timeout, bool) or not isinstance(timeout, int | float):
            raise InvalidInputError(f"{source}: planner {name!r}: timeout_s must be a number")
        try:
            out[str(name)] = ExternalPlanner(
                name=str(name),
                command=tuple(spec["command"]),
                timeout_s=float(timeout),
                constraints=spec.get("constraints", "keep"),
                negative_preconditions=spec.get("negative_preconditions", "keep"),
            )
        except InvalidInputError as exc:
            raise InvalidInputError(f"{source}: {exc}") from None
    return out


def load_external_planners(path: str | Path) -> dict[str, ExternalPlanner]:
    """:func:`parse_external_planners` on a JSON file.

    Raises
    ------
    InvalidInputError
        The file cannot be read or is refused.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"cannot read planner configuration {path}: {exc}") from exc
    return parse_external_planners(text, source=str(path))


def configured_external_planners(
    path: str | Path | None = None, environ: Mapping[str, str] | None = None
) -> dict[str, ExternalPlanner]:
    """The planners of ``path`` if given, else of ``$VSL_SP_EXTERNAL_PLANNERS`` (else none)."""
    if path is not None:
        return load_external_planners(path)
    env = os.environ if environ is None else environ
    return parse_external_planners(env.get(ENV_VAR), source=ENV_VAR)


# ---------------------------------------------------------------- running
@dataclass(frozen=True)
class _PlannerInput:
    files: PddlFiles
    actions: frozenset[str]
    to_step: Callable[[PlanStep], PlanStep]


def _planner_input(task: PlanningTask, planner: ExternalPlanner) -> _PlannerInput:
    """The files ``planner`` can read and the way back (see :mod:`._adapters`)."""
    adapted = positive_dual(task) if planner.negative_preconditions == "compile" else task
    if planner.constraints == "drop":
        adapted = adapted.without_constraints()
    if planner.constraints != "compile" or not adapted.constraints:
        # Planner files declare only what the task needs: a planner may refuse a
        # requirement it does not know (Fast Downward refuses :constraints).
        files = write_pddl(adapted, served=False)
        return _PlannerInput(files, frozenset(m.name for m in task.models), lambda s: s)
    with UP_LOCK:
        compiled = build_and_compile(ground_goal(adapted), time.perf_counter(), {})
        removed = ("NEGATIVE_CONDITIONS",) if planner.negative_preconditions == "compile" else ()
        back = adapt_for_features(compiled.problem, compiled.map_back, removed)
        files, named = write_up_pddl_with_names(back.problem)
        names = frozenset(str(a.name).lower() for a in back.problem.actions)
        lookup = {n.lower(): n for n in (str(a.name) for a in back.problem.actions)}

    def to_step(step: PlanStep) -> PlanStep:
        with UP_LOCK:
            inst = ActionInstance(
                named(lookup.get(step.name, step.name)), tuple(named(a) for a in step.objects)
            )
            orig = back.map_back(inst)
            return PlanStep(str(orig.action.name), tuple(str(p) for p in orig.actual_parameters))

    return _PlannerInput(files, names, to_step)


def _plan_output(plan_path: Path, stdout: str) -> str:
    """The ``{plan}`` file, else the last numbered one (anytime planners), else stdout."""
    if plan_path.exists():
        return plan_path.read_text(errors="replace")
    numbered = [
        (int(p.name.rsplit(".", 1)[1]), p)
        for p in plan_path.parent.glob(plan_path.name + ".*")
        if p.name.rsplit(".", 1)[1].isdigit()
    ]
    if numbered:
        return max(numbered)[1].read_text(errors="replace")
    return stdout


def solve_external(task: PlanningTask, planner: ExternalPlanner, timeout_s: float) -> Outcome:
    """Run ``planner`` on ``task``'s PDDL files; see the module documentation."""
    start = time.perf_counter()
    timings: dict[str, float] = {}
    given = _planner_input(task, planner)
    t1 = time.perf_counter()
    timings["pddl_write"] = t1 - start
    with tempfile.TemporaryDirectory(prefix=f"vsl-sp-{planner.name}-") as tmp:
        d = Path(tmp)
        (d / "domain.pddl").write_text(given.files.domain)
        (d / "problem.pddl").write_text(given.files.problem)
        plan_path = d / "plan.txt"
        argv = planner.argv(str(d / "domain.pddl"), str(d / "problem.pddl"), str(plan_path))
        out = run_planner(planner.name, argv, timeout_s=timeout_s, cwd=tmp)
        timings["search"] = time.perf_counter() - t1
        text = _plan_output(plan_path, out.stdout)
    raw = plan_from_output(text, given.actions)
    if not raw:
        if _NO_PLAN_RE.search(out.stdout + out.stderr):
            raise UnsolvableError(f"{planner.name}: no plan (exit code {out.returncode})")
        if not task.goal or all(g.holds_in(task.init) for g in task.goal):
            return Outcome(steps=(), timings=timings)
        tail = (out.stderr or out.stdout).strip().splitlines()[-3:]
        raise PlannerFailedError(
            f"{planner.name}: no plan in its output (exit code {out.returncode}): "
            + " | ".join(tail)
        )
    try:
        steps = tuple(given.to_step(s) for s in raw)
    except Exception as exc:  # a step naming something the compiled task does not have
        raise PlannerFailedError(f"{planner.name}: its plan cannot be mapped back: {exc}") from exc
    return Outcome(steps=steps, timings=timings)
