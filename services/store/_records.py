"""Skills, plans and executions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.db.models import (
    ExecutionRow,
    PlanRow,
    SkillRow,
)
from services.store._rows import _get, _insert, _page, is_id
from vsl_sp.errors import InvalidInputError, NotFoundError


# -------------------------------------------------------------------------- skills
def upsert_skill(
    db: Session, name: str, source: str, n_demos: int, rmse_m: float, dmp: dict[str, Any]
) -> SkillRow:
    """Create or replace the skill ``name`` (no NUL characters: InvalidInputError)."""
    if "\x00" in name:
        raise InvalidInputError("a skill name must not contain NUL characters")
    row = db.get(SkillRow, name)
    if row is None:
        row = SkillRow(name=name, source=source, n_demos=n_demos, rmse_m=rmse_m, dmp=dmp)
        db.add(row)
    else:
        row.source, row.n_demos, row.rmse_m, row.dmp = source, n_demos, rmse_m, dmp
    db.flush()
    return row


def get_skill(db: Session, name: str) -> SkillRow:
    """The skill ``name``."""
    row = db.get(SkillRow, name) if "\x00" not in name else None
    if row is None:
        raise NotFoundError(f"no skill named {name[:64]!r}", details={"resource": "skill"})
    return row


def list_skills(db: Session) -> Sequence[SkillRow]:
    """Every skill, by name."""
    return db.scalars(select(SkillRow).order_by(SkillRow.name)).all()


# --------------------------------------------------------------------------- plans
def add_plan(db: Session, **fields: Any) -> PlanRow:
    """Store a plan (see :class:`services.db.models.PlanRow` for the fields)."""
    return _insert(db, PlanRow(**fields))


def get_plan(db: Session, plan_id: str) -> PlanRow:
    """The plan ``plan_id``."""
    return _get(db, PlanRow, plan_id, "plan")


# ---------------------------------------------------------------------- executions
def get_execution(db: Session, execution_id: str) -> ExecutionRow:
    """The execution ``execution_id``."""
    return _get(db, ExecutionRow, execution_id, "execution")


def list_plans(
    db: Session, offset: int, limit: int, task_id: str | None = None
) -> tuple[Sequence[PlanRow], int]:
    """One page of plans (of one task if given), newest first, and how many there are."""
    if task_id is not None and not is_id(task_id):
        return [], 0  # never query with it (see _get)
    where = [] if task_id is None else [PlanRow.task_id == task_id]
    return _page(db, PlanRow, offset, limit, *where)


def list_executions(
    db: Session, offset: int, limit: int, plan_id: str | None = None
) -> tuple[Sequence[ExecutionRow], int]:
    """One page of executions (of one plan if given), newest first, and how many there are."""
    if plan_id is not None and not is_id(plan_id):
        return [], 0
    where = [] if plan_id is None else [ExecutionRow.plan_id == plan_id]
    return _page(db, ExecutionRow, offset, limit, *where)
