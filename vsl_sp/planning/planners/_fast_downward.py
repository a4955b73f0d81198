"""The default planner: Fast Downward ``lama-first``, translated in-process.

Pipeline (UP's model stays the source of truth):

1. the task's UP problem (:func:`vsl_sp.planning.up_model.to_up`);
2. constraints implied by the goal dropped (:func:`._compile.drop_goal_implied`:
   a ``sometime-after`` whose second argument is part of the goal), the others
   compiled away by UP's ``TrajectoryConstraintsRemover``
   (:mod:`._compile`);
3. the compiled UP problem converted straight into the translator's task
   objects (:mod:`._to_fd`; writing and re-parsing PDDL text costs ~0.15 s at
   100 objects);
4. Fast Downward's translator (the ``fast_downward.translate`` package) run in
   this process -- the FD driver's ~0.2 s is mostly starting Python processes;
5. the FD search binary from ``up_fast_downward`` run directly on the SAS task
   (stdin) with the ``lama-first`` configuration, in its own process group,
   killed at the deadline;
6. the plan mapped back through the converter's names and the compiler's
   ``map_back_action_instance`` to the original actions.

Timing keys: ``model_build`` (1), ``compile`` (2), ``translate`` (3 and 4),
``search`` (5, process start-up included).

The translator runs in-process and cannot be pre-empted: the deadline is
checked after it, and the search gets what remains of the budget.
"""

from __future__ import annotations

import contextlib
import importlib.resources
import io
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from unified_planning.plans import ActionInstance

from vsl_sp.errors import PlannerFailedError, PlannerTimeoutError, UnsolvableError
from vsl_sp.planning.planners._compile import build_and_compile
from vsl_sp.planning.planners._outcome import Outcome
from vsl_sp.planning.planners._process import run_planner
from vsl_sp.planning.planners._to_fd import FdNames, up_to_fd_task
from vsl_sp.planning.problem import PlanningTask
from vsl_sp.planning.up_model import UP_LOCK
from vsl_sp.symbols import PlanStep

__all__ = ["LAMA_FIRST", "search_binary", "solve_fast_downward", "translate_to_sas"]

#: Fast Downward's ``lama-first`` alias (driver/aliases.py of FD 26.6).
LAMA_FIRST: tuple[str, ...] = (
    "--search",
    "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),"
    "pref=false),cost_type=one),let(hff, eval_modify_costs(ff(),cost_type=one),"
    "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false)))",
)

#: Translator options: binary variables only. Invariant synthesis finds nothing
#: useful in the one-predicate VSL-SP domain and, on compiled monitoring atoms with
#: conditional effects, cost up to ~0.3 s at 100 objects.
TRANSLATE_OPTIONS: tuple[str, ...] = ("--invariant-generation-max-candidates", "0")

_SEARCH_UNSOLVABLE = {11, 12}  # SEARCH_UNSOLVABLE, SEARCH_UNSOLVED_INCOMPLETE
_SEARCH_OUT_OF_TIME = {23}
_TRANSLATE_LOCK = threading.Lock()


def search_binary() -> Path:
    """Path of the FD search executable shipped in ``up_fast_downward``."""
    res = importlib.resources.files("up_fast_downward").joinpath(
        "downward/builds/release/bin/downward"
    )
    return Path(str(res))


def _translate(build_task: Callable[[], Any]) -> str:
    """Run FD's translator in-process on the task ``build_task`` returns; SAS text."""
    try:
        from fast_downward.translate import main as translate_main
        from fast_downward.translate import normalize, options
    except ImportError as exc:  # pragma: no cover - installation problem
        raise PlannerFailedError(
            f"Fast Downward's translator is not installed ({exc}); pip install up-fast-downward"
        ) from exc

    with _TRANSLATE_LOCK:
        log = io.StringIO()
        try:
            with contextlib.redirect_stdout(log):
                options.set_options(["domain.pddl", "problem.pddl", *TRANSLATE_OPTIONS])
                task = build_task()
                normalize.normalize(task)
                sas = translate_main.pddl_to_sas(task)
                out = io.StringIO()
                sas.output(out)
        except PlannerFailedError:
            raise
        except (Exception, SystemExit) as exc:
            raise PlannerFailedError(f"Fast Downward translator failed: {exc}") from exc
    return out.getvalue()


def translate_to_sas(domain: str, problem: str) -> str:
    """Run FD's translator in-process on PDDL text; returns the SAS task text.

    Raises
    ------
    PlannerFailedError
        The translator rejected the input.
    """
    from fast_downward.translate.pddl_parser import lisp_parser, parsing_functions

    def build() -> Any:
        return parsing_functions.parse_task(
            lisp_parser.parse_nested_list(io.StringIO(domain)),
            lisp_parser.parse_nested_list(io.StringIO(problem)),
        )

    return _translate(build)


def _plan_lines(text: str) -> list[tuple[str, list[str]]]:
    out = []
    for raw in text.splitlines():
        line = raw.split(";", 1)[0].strip()
        if line.startswith("(") and line.endswith(")"):
            parts = line[1:-1].split()
            if parts:
                out.append((parts[0], parts[1:]))
    return out


def _map_back(
    lines: list[tuple[str, list[str]]], names: FdNames, map_back: Callable[[Any], Any] | None
) -> tuple[PlanStep, ...]:
    steps = []
    for name, args in lines:
        action = names.actions[name]
        params = [names.objects[a] for a in args]
        inst = ActionInstance(action, tuple(params))
        if map_back is not None:
            inst = map_back(inst)
        steps.append(PlanStep(str(inst.action.name), tuple(str(p) for p in inst.actual_parameters)))
    return tuple(steps)


def solve_fast_downward(task: PlanningTask, timeout_s: float) -> Outcome:
    """Plan ``task`` with the fast path (constraints compiled, FD ``lama-first``).

    Returns
    -------
    Outcome
        Unvalidated steps (the caller validates) and timings with keys
        ``model_build``, ``compile``, ``translate``, ``search``.

    Raises
    ------
    UnsolvableError
        FD (or the compiler, for a constraint violated in the initial state)
        showed that no plan exists.
    PlannerTimeoutError
        The budget ran out.
    PlannerFailedError
        FD crashed or wrote no usable plan.
    """
    start = time.perf_counter()
    deadline = start + timeout_s
    timings: dict[str, float] = {}
    with UP_LOCK:
        compiled = build_and_compile(task, start, timings)
        t2 = time.perf_counter()
        holder: dict[str, FdNames] = {}

        def build() -> Any:
            fd_task, holder["names"] = up_to_fd_task(compiled.problem)
            return fd_task

        sas = _translate(build)
        names = holder["names"]
    t4 = time.perf_counter()
    timings["translate"] = t4 - t2
    remaining = deadline - t4
    if remaining <= 0:
        raise PlannerTimeoutError(f"fast-downward: time limit of {timeout_s:g} s reached")
    with tempfile.TemporaryDirectory(prefix="vsl-sp-fd-") as tmp:
        plan_file = Path(tmp) / "sas_plan"
        cmd = [str(search_binary()), *LAMA_FIRST, "--internal-plan-file", str(plan_file)]
        out = run_planner(
            "fast-downward", cmd, timeout_s=remaining, limit_s=timeout_s, stdin_text=sas, cwd=tmp
        )
        timings["search"] = time.perf_counter() - t4
        if out.returncode in _SEARCH_UNSOLVABLE:
            raise UnsolvableError("fast-downward: the problem has no plan")
        if out.returncode in _SEARCH_OUT_OF_TIME:
            raise PlannerTimeoutError(f"fast-downward: time limit of {timeout_s:g} s reached")
        if out.returncode != 0 or not plan_file.exists():
            tail = (out.stderr or out.stdout).strip().splitlines()[-3:]
            raise PlannerFailedError(
                f"fast-downward search exited with code {out.returncode}: {' | '.join(tail)}"
            )
        text = plan_file.read_text()
    with UP_LOCK:
        try:
            steps = _map_back(_plan_lines(text), names, compiled.map_back)
        except Exception as exc:
            raise PlannerFailedError(f"fast-downward plan could not be mapped back: {exc}") from exc
    return Outcome(steps=steps, timings=timings)
