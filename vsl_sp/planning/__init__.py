"""Planning: PDDL 3.0 generation, planners and plan validation.

Stages, one module each:

* :mod:`~vsl_sp.planning.problem` -- :class:`PlanningTask` and :func:`build_task`
  (learned models + task model + scene -> goal and order constraints);
* :mod:`~vsl_sp.planning.up_model` -- conversion to and from unified-planning;
* :mod:`~vsl_sp.planning.pddl_io` -- :func:`write_pddl`, :func:`read_pddl`,
  :func:`parse_plan`;
* :mod:`~vsl_sp.planning.planners` -- :func:`plan` (Fast Downward by default,
  any UP engine, configured external commands);
* :mod:`~vsl_sp.planning.validate` -- :func:`validate_plan` with PDDL 3.0
  trajectory-constraint semantics;
* :mod:`~vsl_sp.planning.scenarios` -- the reference scenarios under ``pddl/``.
"""

from __future__ import annotations

from vsl_sp.planning.pddl_io import DOMAIN_NAME, PddlFiles, parse_plan, read_pddl, write_pddl
from vsl_sp.planning.planners import (
    DEFAULT_PLANNER,
    EXAMPLE_EXTERNAL_PLANNERS,
    ExternalPlanner,
    PlanResult,
    PlanStatus,
    SchedulingPolicy,
    available_planners,
    configured_external_planners,
    load_external_planners,
    parse_external_planners,
    plan,
    policy_from_env,
    scheduling_policy,
    set_scheduling_policy,
)
from vsl_sp.planning.problem import (
    Always,
    AtMostOnce,
    Conjunction,
    Constraint,
    Disjunction,
    Formula,
    PlanningTask,
    Provenance,
    Sometime,
    SometimeAfter,
    SometimeBefore,
    build_task,
    is_pddl_name,
    operations_per_action,
    pddl_name,
    require_pddl_name,
)
from vsl_sp.planning.validate import (
    FailureKind,
    ValidationFailure,
    ValidationReport,
    ensure_valid,
    validate_plan,
)

__all__ = [
    "DEFAULT_PLANNER",
    "DOMAIN_NAME",
    "EXAMPLE_EXTERNAL_PLANNERS",
    "Always",
    "AtMostOnce",
    "Conjunction",
    "Constraint",
    "Disjunction",
    "ExternalPlanner",
    "FailureKind",
    "Formula",
    "PddlFiles",
    "PlanResult",
    "PlanStatus",
    "PlanningTask",
    "Provenance",
    "SchedulingPolicy",
    "Sometime",
    "SometimeAfter",
    "SometimeBefore",
    "ValidationFailure",
    "ValidationReport",
    "available_planners",
    "build_task",
    "configured_external_planners",
    "ensure_valid",
    "is_pddl_name",
    "load_external_planners",
    "operations_per_action",
    "parse_external_planners",
    "parse_plan",
    "pddl_name",
    "plan",
    "policy_from_env",
    "read_pddl",
    "require_pddl_name",
    "scheduling_policy",
    "set_scheduling_policy",
    "validate_plan",
    "write_pddl",
]
