"""Planners behind one call: :func:`plan`.

Planner names
-------------
``"fast-downward"`` (default)
    Fast Downward ``lama-first`` on the task with its trajectory constraints
    compiled away by UP's ``TrajectoryConstraintsRemover``, translated
    in-process (:mod:`._fast_downward`). Constraints implied by the goal
    (``sometime-after``/``sometime`` whose formula is part of the goal) are left
    out of the compilation; the validator still checks them.
any installed unified-planning engine, e.g. ``"fast-downward-opt"``
    Run through UP's ``OneshotPlanner`` on the compiled problem; ``"up:<name>"``
    forces the UP engine even where a name is taken above (``"up:fast-downward"``
    is UP's own Fast Downward integration, driver and all).
an :class:`ExternalPlanner` of the ``external`` registry passed by the caller
    A command template with ``{domain}``, ``{problem}`` (and optionally
    ``{plan}``) placeholders, given the task's PDDL files adapted to what it
    can read (``constraints: keep|compile|drop``, ``negative_preconditions:
    keep|compile``, see :mod:`._adapters`) in a fresh temporary directory; the
    plan is read from the ``{plan}`` file if it exists, else from standard
    output (:mod:`._output`: Fast Downward, LAMA, OPTIC/POPF, LPG, ENHSP, SymK),
    and mapped back. Its exit code is not trusted. Commands never come from a
    request: the registry is configuration, read by
    :func:`parse_external_planners` (CLI ``--planners``, ``VSL_SP_EXTERNAL_PLANNERS``,
    the service's settings).

Every planner child process runs in its own process group, dies with this
process (even on ``kill -9``) and at its own deadline (:mod:`._process`).
Heavy planners (by default the optimal UP engines) run at most
``VSL_SP_HEAVY_PLANNER_SLOTS`` at once, their children nice-d, so that quick
plans keep the CPU (:mod:`._schedule`).

Outcomes
--------
A well-formed request always gets a :class:`PlanResult`: ``SOLVED`` (with a
validated plan), ``UNSOLVABLE``, ``TIMEOUT``, ``UNSUPPORTED`` (the planner
cannot take this kind of task: the message names the feature and a planner
that can) or ``ERROR`` (planner crashed, unusable output), with the reason in
``message``. Misuse and broken planners
raise: :class:`~vsl_sp.errors.UnknownPlannerError` for a name that is neither
installed nor configured, and :class:`~vsl_sp.errors.InvalidPlanError` when a
planner returns a plan that fails validation (an invalid plan is never
returned). :meth:`PlanResult.raise_for_status` turns the no-plan statuses into
:class:`~vsl_sp.errors.UnsolvableError`,
:class:`~vsl_sp.errors.PlannerTimeoutError`,
:class:`~vsl_sp.errors.UnsupportedProblemError` and
:class:`~vsl_sp.errors.PlannerFailedError` for callers who prefer exceptions.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType

from vsl_sp.errors import (
    InvalidInputError,
    PlannerFailedError,
    PlannerTimeoutError,
    PlanningError,
    UnknownPlannerError,
    UnsolvableError,
    UnsupportedProblemError,
)
from vsl_sp.planning.planners._external import (
    ENV_VAR,
    EXAMPLE_EXTERNAL_PLANNERS,
    ExternalPlanner,
    configured_external_planners,
    load_external_planners,
    parse_external_planners,
    solve_external,
)
from vsl_sp.planning.planners._fast_downward import solve_fast_downward
from vsl_sp.planning.planners._output import plan_from_output
from vsl_sp.planning.planners._schedule import (
    SchedulingPolicy,
    planner_slot,
    policy_from_env,
    scheduling_policy,
    set_scheduling_policy,
    up_engine_name,
)
from vsl_sp.planning.planners._up_engine import is_up_planner, solve_up_engine, up_planner_names
from vsl_sp.planning.problem import PlanningTask
from vsl_sp.planning.validate import ensure_valid
from vsl_sp.symbols import PlanStep

__all__ = [
    "DEFAULT_PLANNER",
    "ENV_VAR",
    "EXAMPLE_EXTERNAL_PLANNERS",
    "ExternalPlanner",
    "PlanResult",
    "PlanStatus",
    "SchedulingPolicy",
    "available_planners",
    "configured_external_planners",
    "load_external_planners",
    "parse_external_planners",
    "plan",
    "plan_from_output",
    "policy_from_env",
    "scheduling_policy",
    "set_scheduling_policy",
]

DEFAULT_PLANNER = "fast-downward"


class PlanStatus(StrEnum):
    """Outcome of a planner call."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    UNSUPPORTED = "unsupported"
    ERROR = "error"


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan` returns.

    Attributes
    ----------
    status
        See :class:`PlanStatus`.
    steps
        The plan (empty unless ``SOLVED``).
    valid
        True iff ``status`` is ``SOLVED``: every returned plan has been validated.
    planner
        The planner name used.
    timings
        Seconds per phase: ``model_build``, ``compile``, ``pddl_write``,
        ``translate``, ``search`` (whichever the planner has), ``validate``,
        ``total``.
    message
        Human-readable reason for a non-solved status (empty when solved).
    """

    status: PlanStatus
    steps: tuple[PlanStep, ...]
    valid: bool
    planner: str
    timings: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    message: str = ""

    def raise_for_status(self) -> PlanResult:
        """Return ``self`` if solved, else raise the matching planning error."""
        if self.status is PlanStatus.SOLVED:
            return self
        err: type[PlanningError] = {
            PlanStatus.UNSOLVABLE: UnsolvableError,
            PlanStatus.TIMEOUT: PlannerTimeoutError,
            PlanStatus.UNSUPPORTED: UnsupportedProblemError,
        }.get(self.status, PlannerFailedError)
        raise err(self.message, details={"planner": self.planner})


def available_planners(external: Mapping[str, ExternalPlanner] | None = None) -> list[str]:
    """Names :func:`plan` accepts: the default, installed UP planners, configured externals."""
    names = [DEFAULT_PLANNER, *(n for n in up_planner_names() if n != DEFAULT_PLANNER)]
    names += [f"up:{n}" for n in up_planner_names()]
    return names + sorted(external or {})


def plan(
    task: PlanningTask,
    planner: str = DEFAULT_PLANNER,
    timeout_s: float = 30.0,
    *,
    external: Mapping[str, ExternalPlanner] | None = None,
) -> PlanResult:
    """Find a validated plan for ``task``.

    Parameters
    ----------
    task
        The planning task (with its trajectory constraints).
    planner
        A planner name (see the module documentation).
    timeout_s
        Wall-clock budget for the planner, in seconds (> 0).
    external
        Configured external planners by name.

    Returns
    -------
    PlanResult

    Raises
    ------
    UnknownPlannerError
        ``planner`` is not available.
    InvalidPlanError
        The planner returned a plan that fails validation (names what failed).
    """
    if timeout_s <= 0:
        raise InvalidInputError(f"timeout must be positive, got {timeout_s:g} s")
    start = time.perf_counter()
    registry = dict(external or {})
    timings: dict[str, float] = {}
    name = up_engine_name(planner)
    if planner not in registry and planner != DEFAULT_PLANNER and not is_up_planner(name):
        raise UnknownPlannerError(
            f"unknown planner {planner!r}; available: " + ", ".join(available_planners(registry)),
            details={"planner": planner},
        )
    try:
        with planner_slot(planner, timeout_s) as left_s:
            if planner in registry:
                limit = min(left_s, registry[planner].timeout_s)
                outcome = solve_external(task, registry[planner], limit)
            elif planner == DEFAULT_PLANNER:
                outcome = solve_fast_downward(task, left_s)
            else:
                outcome = solve_up_engine(task, name, left_s)
    except UnsolvableError as exc:
        return _no_plan(PlanStatus.UNSOLVABLE, planner, exc, start)
    except PlannerTimeoutError as exc:
        return _no_plan(PlanStatus.TIMEOUT, planner, exc, start)
    except UnsupportedProblemError as exc:
        return _no_plan(PlanStatus.UNSUPPORTED, planner, exc, start)
    except PlannerFailedError as exc:
        return _no_plan(PlanStatus.ERROR, planner, exc, start)
    timings.update(outcome.timings)
    t = time.perf_counter()
    ensure_valid(task, outcome.steps, planner=planner)
    timings["validate"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - start
    return PlanResult(
        status=PlanStatus.SOLVED,
        steps=outcome.steps,
        valid=True,
        planner=planner,
        timings=MappingProxyType(timings),
    )


def _no_plan(status: PlanStatus, planner: str, exc: Exception, start: float) -> PlanResult:
    return PlanResult(
        status=status,
        steps=(),
        valid=False,
        planner=planner,
        timings=MappingProxyType({"total": time.perf_counter() - start}),
        message=str(exc),
    )
