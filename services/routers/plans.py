"""Plans (SP): plan a task on a perceived scene; read the plan and its PDDL files."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import PlainTextResponse

from services import store
from services.codec import iso_utc
from services.db.models import PlanRow
from services.deps import DbSession, PlannersDep, ScenesDep, SettingsDep, WriteAccess
from services.schemas.common import error_responses
from services.schemas.plans import PlanCreate, PlanOut, PlanStateOut, PlanStepOut
from services.sp import plan_task

router = APIRouter(tags=["plans"])


#: The files of a plan the API serves (``GET /plans/{id}/<name>``).
PLAN_FILES: tuple[str, ...] = ("domain.pddl", "problem.pddl", "plan.txt")


def plan_out(row: PlanRow) -> PlanOut:
    """The API view of a stored plan; ``files`` are API links, never server paths."""
    extra = row.details or {}
    return PlanOut(
        id=row.id,
        task_id=row.task_id,
        scene_id=row.scene_id,
        planner=row.planner,
        use_order=row.use_order,
        order_encoding=extra.get("order_encoding", "constraints"),
        camera=extra.get("camera", "overhead"),
        actions=[PlanStepOut.model_validate(a) for a in row.actions],
        valid=row.valid,
        state=PlanStateOut.model_validate(row.state),
        goal=extra.get("goal", []),
        constraints=extra.get("constraints", []),
        notes=extra.get("notes", []),
        timings=row.timings,
        files={name: f"/plans/{row.id}/{name}" for name in PLAN_FILES},
        created_at=iso_utc(row.created_at),
    )


@router.post(
    "/tasks/{task_id}/plans",
    status_code=201,
    response_model=PlanOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 404, 409, 422),
    summary="Plan a task on a perceived scene",
)
def create_plan(
    task_id: str,
    body: PlanCreate,
    db: DbSession,
    scenes: ScenesDep,
    planners: PlannersDep,
    settings: SettingsDep,
) -> PlanOut:
    """Perceive the scene's camera (or the given image), ground the learned task, plan.

    The state is what perception sees, not the simulator's ground truth. The
    plan is validated (preconditions, goal, order constraints) before it is
    returned; no valid plan is 422 (``unsolvable``, ``planner_timeout``...).
    """
    row = plan_task(
        db,
        scenes,
        planners,
        settings,
        task_id,
        scene_id=body.scene_id,
        observation_png=body.observation_png,
        camera=body.camera,
        use_order=body.use_order,
        planner=body.planner,
        timeout_s=body.timeout_s,
        order_encoding=body.order_encoding,
    )
    return plan_out(row)


@router.get(
    "/plans/{plan_id}", response_model=PlanOut, responses=error_responses(404), summary="A plan"
)
def get_plan(plan_id: str, db: DbSession) -> PlanOut:
    """The stored plan, its perceived initial state, goal, constraints and timings."""
    return plan_out(store.get_plan(db, plan_id))


def _text_doc(example: str) -> dict[int | str, dict[str, Any]]:
    return {
        200: {"content": {"text/plain": {"example": example}}, "description": "File text"},
        **error_responses(404),
    }


@router.get(
    "/plans/{plan_id}/domain.pddl",
    response_class=PlainTextResponse,
    responses=_text_doc("(define (domain vsl-sp) ...)"),
    summary="The plan's PDDL domain file",
)
def get_plan_domain(plan_id: str, db: DbSession) -> PlainTextResponse:
    """The domain the plan was made with."""
    return PlainTextResponse(store.get_plan(db, plan_id).domain_pddl)


@router.get(
    "/plans/{plan_id}/problem.pddl",
    response_class=PlainTextResponse,
    responses=_text_doc("(define (problem keep-all-near) ...)"),
    summary="The plan's PDDL problem file",
)
def get_plan_problem(plan_id: str, db: DbSession) -> PlainTextResponse:
    """The problem: perceived objects and state, the goal, the order constraints."""
    return PlainTextResponse(store.get_plan(db, plan_id).problem_pddl)


@router.get(
    "/plans/{plan_id}/plan.txt",
    response_class=PlainTextResponse,
    responses=_text_doc("(pull b_orange)\n; cost = 1 (unit cost)\n"),
    summary="The plan as IPC text",
)
def get_plan_text(plan_id: str, db: DbSession) -> PlainTextResponse:
    """One ``(action object)`` per line."""
    return PlainTextResponse(store.get_plan(db, plan_id).plan_text)
