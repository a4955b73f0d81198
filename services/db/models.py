"""SQLAlchemy 2 ORM models of everything the service persists.

The schema itself is created and evolved by the Alembic migrations in
``services/migrations`` (never by ``metadata.create_all``); these classes must
stay in step with the latest revision (``tests/services/test_db.py`` checks).

Ids are generated 32-character hex strings (``uuid4().hex``); they are the only
request-visible strings ever used in artifact file names.
"""

from __future__ import annotations

import uuid
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import (
    JSON,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    text,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


def new_id() -> str:
    """A fresh random id: 32 lowercase hex characters."""
    return uuid.uuid4().hex


def utcnow() -> datetime:
    """The current time, timezone-aware UTC."""
    return datetime.now(UTC)


class Base(DeclarativeBase):
    """Declarative base of all service tables."""


class SceneRow(Base):
    """A simulated world: the spec it was built from and the cubes' current poses.

    ``version`` counts the changes of ``state`` (tutor moves, executions); a
    change is stored only if the version is still the one it started from
    (:func:`services.store.set_scene_state_if`), so concurrent changes from
    several workers or replicas cannot overwrite each other.
    """

    __tablename__ = "scenes"

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), default=utcnow, onupdate=utcnow
    )
    seed: Mapped[int] = mapped_column(Integer)
    spec: Mapped[dict[str, Any]] = mapped_column(JSON)
    state: Mapped[dict[str, Any]] = mapped_column(JSON)
    version: Mapped[int] = mapped_column(Integer, default=0, server_default="0")


class TaskRow(Base):
    """A task demonstrated by a tutor.

    ``model`` is the learned goal and order (JSON), learned once when a
    demonstration of the task was accepted; ``model_version`` is the
    demonstrations version (:attr:`DomainRow.version`) it was learned at.
    """

    __tablename__ = "tasks"

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    name: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    model: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    model_version: Mapped[int | None] = mapped_column(Integer, nullable=True)
    goal_learning: Mapped[str] = mapped_column(String(16), default="rules",
                                               server_default="rules")

    demonstrations: Mapped[list[DemonstrationRow]] = relationship(
        back_populates="task", order_by="DemonstrationRow.index", cascade="all, delete-orphan"
    )


class DemonstrationRow(Base):
    """One submitted demonstration of a task (a sequence of operations).

    ``symbolic`` is the demonstration as perceived (actions as given,
    :func:`services.codec.demonstration_to_json`); ``actions`` the action of
    each operation after identification; ``perception`` perception's record of
    each operation (:meth:`vsl_sp.perception.PairObservation.to_json`).
    """

    __tablename__ = "demonstrations"

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    task_id: Mapped[str] = mapped_column(ForeignKey("tasks.id", ondelete="CASCADE"), index=True)
    index: Mapped[int] = mapped_column(Integer)
    camera: Mapped[str] = mapped_column(String(32))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    symbolic: Mapped[dict[str, Any]] = mapped_column(JSON)
    actions: Mapped[list[str | None]] = mapped_column(JSON)
    perception: Mapped[list[dict[str, Any]]] = mapped_column(JSON)
    source: Mapped[str] = mapped_column(String(16), default="tutor", server_default="tutor")

    task: Mapped[TaskRow] = relationship(back_populates="demonstrations")


#: The one row of :class:`DomainRow`.
DOMAIN_ROW_ID = 1


class DomainRow(Base):
    """The shared action library, learned once per accepted submission (one row).

    ``version`` is the number of stored demonstrations it was learned from
    (the demonstrations version); ``actions`` the models
    (:func:`services.codec.action_model_to_json` each); ``operations`` how many
    demonstrated operations each was learned from (printed in the PDDL files).
    """

    __tablename__ = "learned_domain"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), default=utcnow, onupdate=utcnow
    )
    version: Mapped[int] = mapped_column(Integer)
    n_operations: Mapped[int] = mapped_column(Integer)
    actions: Mapped[list[dict[str, Any]]] = mapped_column(JSON)
    support: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    operations: Mapped[dict[str, int] | None] = mapped_column(JSON, nullable=True)
    """Action name -> how many demonstrated operations it was learned from (revision 0007)."""


class SkillRow(Base):
    """A movement primitive: the fitted DMP as JSON, and how it was obtained."""

    __tablename__ = "skills"

    name: Mapped[str] = mapped_column(String(64), primary_key=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), default=utcnow, onupdate=utcnow
    )
    source: Mapped[str] = mapped_column(String(32))
    n_demos: Mapped[int] = mapped_column(Integer)
    rmse_m: Mapped[float] = mapped_column(Float)
    dmp: Mapped[dict[str, Any]] = mapped_column(JSON)


class PlanRow(Base):
    """A plan for a task on a perceived state, with its PDDL texts and timings."""

    __tablename__ = "plans"

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    task_id: Mapped[str] = mapped_column(ForeignKey("tasks.id", ondelete="CASCADE"), index=True)
    scene_id: Mapped[str | None] = mapped_column(String(32), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    planner: Mapped[str] = mapped_column(String(64))
    use_order: Mapped[bool] = mapped_column(Boolean)
    valid: Mapped[bool] = mapped_column(Boolean)
    actions: Mapped[list[Any]] = mapped_column(JSON)
    state: Mapped[dict[str, Any]] = mapped_column(JSON)
    timings: Mapped[dict[str, Any]] = mapped_column(JSON)
    domain_pddl: Mapped[str] = mapped_column(Text)
    problem_pddl: Mapped[str] = mapped_column(Text)
    plan_text: Mapped[str] = mapped_column(Text)
    details: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    """Ground goal, constraints, grounding notes and artifact paths (revision 0002)."""


#: The unique partial index that allows one active execution per scene.
ACTIVE_EXECUTION_INDEX = "uq_executions_active_scene"

#: Its condition: the job statuses that are not finished (``services.jobs.store.ACTIVE``).
ACTIVE_EXECUTION_WHERE = "status IN ('queued', 'running')"


class ExecutionRow(Base):
    """One execution of a plan in a scene, run as a job (revision 0003).

    ``status`` goes ``queued`` -> ``running`` -> ``succeeded`` | ``failed`` |
    ``cancelled`` (or ``queued`` -> ``cancelled``); ``report`` is the executor's
    report once it ran to its end (or was cancelled), ``error`` why it failed
    without one. ``heartbeat_at`` is refreshed by the worker running it; a
    running job whose heartbeat is older than the lease is failed by the reaper
    (:mod:`services.jobs`).
    """

    __tablename__ = "executions"
    __table_args__ = (
        # at most one queued or running execution per scene (revision 0008): of two
        # racing starts, the second insert fails and is answered 409
        Index(
            ACTIVE_EXECUTION_INDEX,
            "scene_id",
            unique=True,
            sqlite_where=text(ACTIVE_EXECUTION_WHERE),
            postgresql_where=text(ACTIVE_EXECUTION_WHERE),
        ),
    )

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    plan_id: Mapped[str] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"), index=True)
    scene_id: Mapped[str] = mapped_column(String(32))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    success: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    report: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    status: Mapped[str] = mapped_column(String(16), index=True, default="queued")
    camera: Mapped[str] = mapped_column(String(32), default="overhead")
    record_video: Mapped[bool] = mapped_column(Boolean, default=True)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    progress: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    worker: Mapped[str | None] = mapped_column(String(200), nullable=True)
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    heartbeat_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    artifacts: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    """Video and keyframe files under the artifacts directory (relative paths)."""


class ExecutionEventRow(Base):
    """One numbered event of an execution (what ``/executions/{id}/events`` streams)."""

    __tablename__ = "execution_events"

    execution_id: Mapped[str] = mapped_column(
        ForeignKey("executions.id", ondelete="CASCADE"), primary_key=True
    )
    seq: Mapped[int] = mapped_column(Integer, primary_key=True)
    type: Mapped[str] = mapped_column(String(32))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    data: Mapped[dict[str, Any]] = mapped_column(JSON)


#: Every table, in dependency order (for counting rows in tests).
ALL_TABLES: tuple[str, ...] = (
    "scenes",
    "tasks",
    "demonstrations",
    "learned_domain",
    "skills",
    "plans",
    "executions",
    "execution_events",
    "exploration_trials",
)


class ExplorationTrialRow(Base):
    """One trial of the robot's own skills (``POST /skills/explore``), crossed or not.

    A crossed trial is also stored as a one-operation demonstration (source
    ``robot``) of the exploration task, ``demonstration_id``; a failed one only
    here, with its ``outcome`` and ``message``, and it teaches nothing.
    """

    __tablename__ = "exploration_trials"

    id: Mapped[str] = mapped_column(String(32), primary_key=True, default=new_id)
    task_id: Mapped[str] = mapped_column(ForeignKey("tasks.id", ondelete="CASCADE"), index=True)
    scene_id: Mapped[str] = mapped_column(String(32))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    index: Mapped[int] = mapped_column(Integer)
    action: Mapped[str] = mapped_column(String(64))
    obj: Mapped[str] = mapped_column(String(64))
    color: Mapped[str] = mapped_column(String(64))
    outcome: Mapped[str] = mapped_column(String(32))
    before: Mapped[str | None] = mapped_column(String(8), nullable=True)
    after: Mapped[str | None] = mapped_column(String(8), nullable=True)
    message: Mapped[str] = mapped_column(Text, default="")
    demonstration_id: Mapped[str | None] = mapped_column(String(32), nullable=True)
