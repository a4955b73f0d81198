"""Tasks, their demonstrations, the learned domain and the exploration trials."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

from sqlalchemy import func, select, text
from sqlalchemy.exc import OperationalError
from sqlalchemy.orm import Session, selectinload

from services.codec import (
    action_model_from_json,
    action_model_to_json,
    demonstration_from_json,
    demonstration_to_json,
    task_model_from_json,
    task_model_to_json,
)
from services.db.models import (
    DOMAIN_ROW_ID,
    DemonstrationRow,
    DomainRow,
    ExplorationTrialRow,
    TaskRow,
)
from services.errors import BusyError
from services.store._rows import _get, _insert, _not_found, is_id
from vsl_sp.symbols import ActionModel, Demonstration, TaskModel


# --------------------------------------------------------------------------- tasks
def create_task(db: Session, name: str, goal_learning: str = "rules") -> TaskRow:
    """Store a new task (no demonstrations, nothing learned yet)."""
    return _insert(db, TaskRow(name=name, goal_learning=goal_learning))


def get_task(db: Session, task_id: str) -> TaskRow:
    """The task ``task_id`` with its demonstrations loaded."""
    if not is_id(task_id):
        raise _not_found("task", task_id)
    row = db.scalar(
        select(TaskRow).where(TaskRow.id == task_id).options(selectinload(TaskRow.demonstrations))
    )
    if row is None:
        raise _not_found("task", task_id)
    return row


def list_tasks(db: Session) -> Sequence[TaskRow]:
    """Every task, oldest first."""
    return db.scalars(select(TaskRow).order_by(TaskRow.created_at)).all()


def get_task_row(db: Session, task_id: str) -> TaskRow:
    """The task ``task_id`` alone (nothing eagerly loaded)."""
    return _get(db, TaskRow, task_id, "task")


@dataclass(frozen=True)
class StoredDemonstration:
    """A stored demonstration's id, task, position in its task and symbolic content."""

    id: str
    task_id: str
    index: int
    demonstration: Demonstration
    source: str = "tutor"


_PARSED: dict[str, Demonstration] = {}
_PARSED_LOCK = threading.Lock()


def demonstrations(db: Session, task_id: str | None = None) -> list[StoredDemonstration]:
    """Every stored demonstration (of one task if given), oldest first.

    Demonstrations are never modified once stored, so each is parsed from JSON
    once per process and reused (a read of the id column tells what exists).
    """
    query = select(
        DemonstrationRow.id,
        DemonstrationRow.task_id,
        DemonstrationRow.index,
        DemonstrationRow.source,
    )
    if task_id is not None:
        query = query.where(DemonstrationRow.task_id == task_id)
    rows = db.execute(
        query.order_by(DemonstrationRow.created_at, DemonstrationRow.index, DemonstrationRow.id)
    ).all()
    with _PARSED_LOCK:
        missing = [r[0] for r in rows if r[0] not in _PARSED]
    if missing:
        fetched = db.execute(
            select(DemonstrationRow.id, DemonstrationRow.symbolic).where(
                DemonstrationRow.id.in_(missing)
            )
        ).all()
        parsed = {r.id: demonstration_from_json(r.symbolic) for r in fetched}
        with _PARSED_LOCK:
            _PARSED.update(parsed)
    with _PARSED_LOCK:
        return [StoredDemonstration(i, t, int(k), _PARSED[i], src) for i, t, k, src in rows]


#: PostgreSQL advisory lock key of the shared domain ("VSLDOM"); distinct from
#: :data:`services.db.migrate.MIGRATION_LOCK_KEY`.
DOMAIN_LOCK_KEY = 0x56534C444F4D


#: How long a submission waits for the domain lock before answering 409 ``busy``.
DOMAIN_LOCK_TIMEOUT_S = 30.0


def lock_domain(db: Session, timeout_s: float = DOMAIN_LOCK_TIMEOUT_S) -> None:
    """Serialize domain-changing transactions: block until this one may write the domain.

    Call it in the submission's transaction *before* reading the stored
    demonstrations; the lock is held until the transaction commits or rolls
    back, so read -> learn -> write is serializable across threads, workers and
    replicas sharing the database.

    * PostgreSQL: ``pg_advisory_xact_lock(DOMAIN_LOCK_KEY)`` under a
      transaction-local ``lock_timeout``. With the default READ COMMITTED
      isolation every later statement sees what the previous holder committed.
    * SQLite: ``BEGIN IMMEDIATE``, taking the database's write lock before the
      read (under a busy timeout of ``timeout_s``, the connection's own one
      restored afterwards). If the connection is already in a transaction it
      has written in (pysqlite opens one only for a write), so it already
      holds the write lock.
    * Other backends: no lock (not supported by the service).

    Parameters
    ----------
    timeout_s
        Longest wait for the lock, seconds.

    Raises
    ------
    services.errors.BusyError
        The lock stayed held by another transaction for ``timeout_s``.
    """
    conn = db.connection()
    backend = conn.dialect.name
    wait_ms = max(1, int(timeout_s * 1000))
    try:
        if backend == "postgresql":
            conn.execute(text("SELECT set_config('lock_timeout', :t, true)"), {"t": f"{wait_ms}ms"})
            conn.execute(text("SELECT pg_advisory_xact_lock(:k)"), {"k": DOMAIN_LOCK_KEY})
        elif backend == "sqlite":
            dbapi = conn.connection.dbapi_connection
            if dbapi is None or getattr(dbapi, "in_transaction", False):
                return
            cur = dbapi.cursor()
            try:
                own_ms = int(cur.execute("PRAGMA busy_timeout").fetchone()[0])
                cur.execute(f"PRAGMA busy_timeout={wait_ms}")
                try:
                    conn.exec_driver_sql("BEGIN IMMEDIATE")
                finally:
                    cur.execute(f"PRAGMA busy_timeout={own_ms}")
            finally:
                cur.close()
    except OperationalError as exc:
        raise BusyError(
            f"the shared domain is being changed by another request (waited {timeout_s:g} s);"
            " retry later",
            details={"lock": "domain"},
        ) from exc


def add_demonstration(
    db: Session,
    task: TaskRow,
    camera: str,
    demonstration: Demonstration,
    actions: Sequence[str | None],
    perception: Sequence[dict[str, Any]],
    source: str = "tutor",
) -> DemonstrationRow:
    """Append a demonstration to ``task``.

    Parameters
    ----------
    demonstration
        The demonstration as perceived (actions as given).
    actions
        The action of each operation after identification.
    perception
        Perception's record of each operation (JSON).
    source
        Who performed it: ``"tutor"`` or ``"robot"`` (the robot's own trials).
    """
    index = int(
        db.scalar(
            select(func.count())
            .select_from(DemonstrationRow)
            .where(DemonstrationRow.task_id == task.id)
        )
        or 0
    )
    demo = DemonstrationRow(
        task_id=task.id,
        index=index,
        camera=camera,
        symbolic=demonstration_to_json(demonstration),
        actions=list(actions),
        perception=list(perception),
        source=source,
    )
    return _insert(db, demo)


def demonstration_of(row: DemonstrationRow) -> Demonstration:
    """The symbolic demonstration of a stored row (parsed once per process)."""
    with _PARSED_LOCK:
        known = _PARSED.get(row.id)
    if known is None:
        known = demonstration_from_json(row.symbolic)
        with _PARSED_LOCK:
            _PARSED[row.id] = known
    return known


@dataclass(frozen=True)
class StoredDomain:
    """The shared action library as stored.

    Attributes
    ----------
    models
        Action name -> model (empty before any demonstration).
    n_operations
        Operations of every demonstration it was learned from.
    version
        The demonstrations version it was learned at: how many demonstrations
        were stored (:func:`demonstrations_version`).
    support
        Per action, per precondition and effect literal, how many operations
        of each source support it (empty before any demonstration).
    operations
        ``(action, n)``: how many demonstrated operations each action was
        learned from (empty for a domain stored before revision 0007).
    """

    models: dict[str, ActionModel]
    n_operations: int
    version: int
    support: dict[str, Any] = field(default_factory=dict)
    operations: tuple[tuple[str, int], ...] = ()


def demonstrations_version(db: Session) -> int:
    """The current demonstrations version: how many demonstrations are stored.

    Demonstrations are only ever appended, under :func:`lock_domain`, so the
    count names the set of demonstrations a model was learned from.
    """
    return int(db.scalar(select(func.count()).select_from(DemonstrationRow)) or 0)


def set_task_model(
    db: Session,
    task: TaskRow,
    model: TaskModel,
    version: int,
    rule_learning: dict[str, Any] | None = None,
) -> None:
    """Store the learned goal/order of ``task``, learned at demonstrations ``version``.

    ``rule_learning`` is the rule learner's record (extracted rules and
    eliminations, :meth:`vsl_sp.learning.RuleLearning.as_dict`), served as is.
    """
    task.model = {**task_model_to_json(model), "rule_learning": rule_learning}
    task.model_version = version
    db.flush()


def task_model(task: TaskRow) -> TaskModel | None:
    """The stored goal/order of ``task`` (``None`` before its first demonstration)."""
    return None if task.model is None else task_model_from_json(task.model)


def set_domain(
    db: Session,
    models: dict[str, ActionModel],
    n_operations: int,
    version: int,
    support: dict[str, Any] | None = None,
    operations: Sequence[tuple[str, int]] = (),
) -> None:
    """Store the newly learned shared domain, learned at demonstrations ``version``.

    ``support``: per action and literal, how many operations of each source
    (tutor, robot) support it (:func:`vsl_sp.learning.literal_support`).
    ``operations``: ``(action, n)``, how many demonstrated operations each
    action was learned from (:func:`vsl_sp.planning.operations_per_action`).
    """
    actions = [action_model_to_json(m) for m in models.values()]
    counts = {name: int(n) for name, n in operations}
    row = db.get(DomainRow, DOMAIN_ROW_ID)
    if row is None:
        db.add(
            DomainRow(
                id=DOMAIN_ROW_ID,
                version=version,
                n_operations=n_operations,
                actions=actions,
                support=support,
                operations=counts,
            )
        )
    else:
        row.version, row.n_operations, row.actions = version, n_operations, actions
        row.support, row.operations = support, counts
    db.flush()


def get_domain(db: Session) -> StoredDomain:
    """The current shared domain (no models, version 0 before any demonstration)."""
    row = db.get(DomainRow, DOMAIN_ROW_ID)
    if row is None:
        return StoredDomain({}, 0, 0)
    models = [action_model_from_json(a) for a in row.actions]
    operations = tuple(sorted((str(k), int(v)) for k, v in (row.operations or {}).items()))
    return StoredDomain(
        {m.name: m for m in models}, row.n_operations, row.version, row.support or {}, operations
    )


def task_learned(db: Session, task_id: str) -> tuple[int, datetime | None]:
    """How many demonstrations ``task_id`` has, and when the newest was stored."""
    count, newest = db.execute(
        select(func.count(), func.max(DemonstrationRow.created_at)).where(
            DemonstrationRow.task_id == task_id
        )
    ).one()
    return int(count or 0), newest


def get_demonstration(db: Session, task_id: str, demonstration_id: str) -> DemonstrationRow:
    """The demonstration ``demonstration_id`` of task ``task_id`` (404 for another task's)."""
    row = _get(db, DemonstrationRow, demonstration_id, "demonstration")
    if row.task_id != task_id:
        raise _not_found("demonstration", demonstration_id)
    return row


# --------------------------------------------------------------------- exploration
def exploration_task(db: Session, name: str) -> TaskRow:
    """The dedicated task the robot's own trials are stored under (created once)."""
    row = db.scalars(
        select(TaskRow).where(TaskRow.name == name).order_by(TaskRow.created_at, TaskRow.id)
    ).first()
    return row if row is not None else create_task(db, name)


def add_trial(db: Session, **fields: Any) -> ExplorationTrialRow:
    """Store one exploration trial (its columns as keywords)."""
    return _insert(db, ExplorationTrialRow(**fields))


def trial_count(db: Session, task_id: str) -> int:
    """How many trials of the exploration task ``task_id`` are stored."""
    return int(
        db.scalar(
            select(func.count())
            .select_from(ExplorationTrialRow)
            .where(ExplorationTrialRow.task_id == task_id)
        )
        or 0
    )
