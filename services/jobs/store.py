"""Execution jobs and their events in the database (the only ORM code of the job model).

Every status change is a compare-and-set ``UPDATE ... WHERE status = ...``, so
the API process (queueing, cancelling a queued job), the worker running a job
and the reaper failing a lost one can never both win: of two racing changes,
one updates a row and the other updates none and says so. Functions take a
session and flush; the caller commits (one transaction per change, so the
stream sees every event as soon as it is committed).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from datetime import datetime, timedelta
from typing import Any

from sqlalchemy import func, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from services.codec import iso_utc
from services.db.models import ExecutionEventRow, ExecutionRow, utcnow
from services.errors import ConflictError
from services.jobs.model import EventType, JobStatus

#: Statuses of a job that is not finished.
ACTIVE: tuple[str, ...] = (JobStatus.QUEUED.value, JobStatus.RUNNING.value)


def add_job(
    db: Session, plan_id: str, scene_id: str, *, camera: str, record_video: bool
) -> ExecutionRow:
    """Store a new queued execution and its ``queued`` event (seq 1).

    Raises
    ------
    ConflictError
        The scene has an execution queued or running (the database's unique
        partial index decides, so of two racing starts exactly one is stored;
        the session is rolled back).
    """
    busy = active_on_scene(db, scene_id)
    if busy is not None:
        raise scene_busy(busy)
    row = ExecutionRow(
        plan_id=plan_id,
        scene_id=scene_id,
        status=JobStatus.QUEUED.value,
        camera=camera,
        record_video=record_video,
        progress={},
    )
    db.add(row)
    try:
        db.flush()
    except IntegrityError:  # another start inserted first, since the look above
        db.rollback()
        busy = active_on_scene(db, scene_id)
        raise scene_busy(busy) from None
    append_event(db, row.id, EventType.QUEUED, {"plan_id": plan_id, "scene_id": scene_id})
    return row


def active_on_scene(db: Session, scene_id: str) -> ExecutionRow | None:
    """A queued or running execution in the scene ``scene_id``, if there is one."""
    stmt = select(ExecutionRow).where(
        ExecutionRow.scene_id == scene_id, ExecutionRow.status.in_(ACTIVE)
    )
    return db.scalars(stmt.limit(1)).first()


def scene_busy(busy: ExecutionRow | None) -> ConflictError:
    """The 409 of a start on a scene that has an execution queued or running (``busy``)."""
    if busy is None:  # it ended between the failed insert and this look
        return ConflictError("another execution of the scene was started at the same moment")
    return ConflictError(
        f"the scene has an execution {busy.status} ({busy.id}); wait for it to end or "
        f"cancel it (POST /executions/{busy.id}/cancel)",
        details={"execution_id": busy.id, "status": busy.status},
    )


def delete_job(db: Session, execution_id: str) -> None:
    """Forget a job that could not be queued (its events go with it)."""
    row = db.get(ExecutionRow, execution_id)
    if row is not None:
        db.delete(row)
        db.flush()


# ---------------------------------------------------------------------------- events
def append_event(
    db: Session, execution_id: str, kind: EventType | str, data: Mapping[str, Any]
) -> ExecutionEventRow:
    """Append an event to the execution's stream (numbered 1, 2, ...); the stored row."""
    last = db.scalar(
        select(func.max(ExecutionEventRow.seq)).where(
            ExecutionEventRow.execution_id == execution_id
        )
    )
    seq = int(last or 0) + 1
    row = ExecutionEventRow(execution_id=execution_id, seq=seq, type=str(kind), data=dict(data))
    db.add(row)
    db.flush()
    return row


def event_json(event: ExecutionEventRow) -> dict[str, Any]:
    """An event as its stream carries it: ``seq``, ``type``, ``at`` and its data."""
    return {"seq": event.seq, "type": event.type, "at": iso_utc(event.created_at), **event.data}


def events_after(
    db: Session, execution_id: str, after: int = 0, limit: int = 500
) -> Sequence[ExecutionEventRow]:
    """The execution's events numbered above ``after``, in order (at most ``limit``)."""
    stmt = (
        select(ExecutionEventRow)
        .where(ExecutionEventRow.execution_id == execution_id, ExecutionEventRow.seq > after)
        .order_by(ExecutionEventRow.seq)
        .limit(limit)
    )
    return db.scalars(stmt).all()


# -------------------------------------------------------------------- status changes
def claim(db: Session, execution_id: str, worker: str) -> bool:
    """``queued`` -> ``running`` for ``worker``; False if the job is not queued (any more)."""
    now = utcnow()
    result = db.execute(
        update(ExecutionRow)
        .where(ExecutionRow.id == execution_id, ExecutionRow.status == JobStatus.QUEUED.value)
        .values(status=JobStatus.RUNNING.value, worker=worker, started_at=now, heartbeat_at=now)
        .execution_options(synchronize_session=False)
    )
    return bool(getattr(result, "rowcount", 0))


def heartbeat(
    db: Session, execution_id: str, worker: str, progress: Mapping[str, Any] | None = None
) -> bool | None:
    """Refresh the lease of a running job; returns whether a cancel was requested.

    ``None`` when the job is no longer running for ``worker`` (the reaper
    failed it, or it ended): the worker must stop.
    """
    values: dict[str, Any] = {"heartbeat_at": utcnow()}
    if progress is not None:
        values["progress"] = dict(progress)
    result = db.execute(
        update(ExecutionRow)
        .where(
            ExecutionRow.id == execution_id,
            ExecutionRow.status == JobStatus.RUNNING.value,
            ExecutionRow.worker == worker,
        )
        .values(**values)
        .execution_options(synchronize_session=False)
    )
    if not getattr(result, "rowcount", 0):
        return None
    return bool(
        db.scalar(select(ExecutionRow.cancel_requested).where(ExecutionRow.id == execution_id))
    )


def finish(
    db: Session,
    execution_id: str,
    status: JobStatus,
    *,
    event: EventType,
    data: Mapping[str, Any],
    from_status: Sequence[str] = (JobStatus.RUNNING.value,),
    worker: str | None = None,
    report: dict[str, Any] | None = None,
    error: str | None = None,
    artifacts: dict[str, Any] | None = None,
    progress: Mapping[str, Any] | None = None,
) -> bool:
    """End a job (compare-and-set from ``from_status``) and append its terminal event.

    Returns False, changing nothing, if the job is not in ``from_status`` (or
    not run by ``worker``, when given): someone else ended it first.
    """
    where = [ExecutionRow.id == execution_id, ExecutionRow.status.in_(tuple(from_status))]
    if worker is not None:
        where.append(ExecutionRow.worker == worker)
    values: dict[str, Any] = {"status": status.value, "finished_at": utcnow(), "error": error}
    if report is not None:
        values.update(report=report, success=bool(report.get("success")))
    elif status is not JobStatus.SUCCEEDED:
        values["success"] = False
    if artifacts is not None:
        values["artifacts"] = artifacts
    if progress is not None:
        values["progress"] = dict(progress)
    result = db.execute(
        update(ExecutionRow)
        .where(*where)
        .values(**values)
        .execution_options(synchronize_session=False)
    )
    if not getattr(result, "rowcount", 0):
        return False
    append_event(db, execution_id, event, data)
    return True


def request_cancel(db: Session, execution_id: str) -> bool:
    """Ask the worker running the job to stop; False if it is not running."""
    result = db.execute(
        update(ExecutionRow)
        .where(ExecutionRow.id == execution_id, ExecutionRow.status == JobStatus.RUNNING.value)
        .values(cancel_requested=True)
        .execution_options(synchronize_session=False)
    )
    return bool(getattr(result, "rowcount", 0))


def lost_jobs(db: Session, lease_s: float, now: datetime | None = None) -> list[str]:
    """Ids of running jobs whose worker has not renewed the lease for ``lease_s`` seconds."""
    limit = (now or utcnow()) - timedelta(seconds=lease_s)
    stmt = select(ExecutionRow.id).where(
        ExecutionRow.status == JobStatus.RUNNING.value, ExecutionRow.heartbeat_at < limit
    )
    return list(db.scalars(stmt).all())


__all__ = [
    "ACTIVE",
    "active_on_scene",
    "add_job",
    "append_event",
    "claim",
    "delete_job",
    "event_json",
    "events_after",
    "finish",
    "heartbeat",
    "lost_jobs",
    "request_cancel",
    "scene_busy",
]
