"""The API side of execution jobs: start, wait, cancel, stream events, serve the video.

Called by :mod:`services.routers.executions` (which only translates HTTP).
A job is stored and committed *before* it is handed to the queue, so the
worker that takes it always finds it; if the queue refuses it, it is deleted
again and the request stores nothing.
"""

from __future__ import annotations

import json
import re
import time
from collections.abc import AsyncIterator, Mapping
from pathlib import Path
from typing import Any

from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from services import store
from services.codec import iso_utc, plan_steps_from_json
from services.db.models import ExecutionRow
from services.errors import ConflictError
from services.execution import check_feasible, primitive_library
from services.jobs import store as jobs
from services.jobs.model import TERMINAL_EVENTS, EventType, JobStatus
from services.jobs.notify import FALLBACK_POLL_S, EventHub
from services.jobs.queue import JobQueue, QueueUnavailableError
from services.jobs.runner import execution_dir
from services.scenes import SceneRegistry, check_camera, live_scene
from services.schemas.executions import (
    ExecutionCreate,
    ExecutionOut,
    KeyframesOut,
    ProgressOut,
    VideoOut,
)
from services.settings import Settings
from services.vsl import stored_domain
from vsl_sp.errors import InvalidInputError, NotFoundError

#: A comment line sent on an idle event stream this often, seconds (keeps proxies open).
KEEPALIVE_S = 15.0

#: Most events one read of a stream takes from the database.
EVENTS_PER_READ = 500

_PREFER_WAIT = re.compile(r"(?:^|[,;\s])wait\s*=\s*\"?([^\s,;\"]+)\"?", re.IGNORECASE)


# ------------------------------------------------------------------------------ views
def execution_out(row: ExecutionRow) -> ExecutionOut:
    """The API view of a stored execution job."""
    base = f"/executions/{row.id}"
    links = {"self": base, "events": f"{base}/events", "cancel": f"{base}/cancel"}
    artifacts = row.artifacts or {}
    video = artifacts.get("video")
    video_out = None
    if video:
        links["video"] = f"{base}/video"
        video_out = VideoOut(url=f"{base}/video", **{k: v for k, v in video.items() if k != "file"})
    keyframes = [
        KeyframesOut(
            index=k["index"],
            pre=f"{base}/keyframes/{k['index']}/pre.png" if "pre" in k else None,
            post=f"{base}/keyframes/{k['index']}/post.png" if "post" in k else None,
        )
        for k in artifacts.get("keyframes", [])
    ]
    return ExecutionOut(
        id=row.id,
        plan_id=row.plan_id,
        scene_id=row.scene_id,
        status=row.status,  # type: ignore[arg-type]  # a JobStatus value
        camera=row.camera,
        record_video=row.record_video,
        created_at=iso_utc(row.created_at),
        started_at=iso_utc(row.started_at) if row.started_at else None,
        finished_at=iso_utc(row.finished_at) if row.finished_at else None,
        progress=ProgressOut(**(row.progress or {})),
        error=row.error,
        cancel_requested=row.cancel_requested,
        links=links,
        video=video_out,
        keyframes=keyframes,
        **(row.report or {}),
    )


def is_finished(row: ExecutionRow) -> bool:
    """Whether the job has ended."""
    return JobStatus(row.status).finished


# ------------------------------------------------------------------------------ start
def start_execution(
    db: Session, queue: JobQueue, scenes: SceneRegistry, plan_id: str, body: ExecutionCreate
) -> ExecutionRow:
    """Check the request, store the queued job, commit, and hand it to the queue.

    The scene as stored is checked first with the executor's own feasibility
    check (:func:`services.execution.check_feasible`, on this process's live
    scene): a plan the arm could not carry out is refused before it is queued.

    Raises
    ------
    NotFoundError
        Unknown plan or scene.
    ConflictError
        The primitives are not learned yet, or the scene has an execution queued
        or running (also when another start on the scene wins a race: the database
        holds at most one active execution per scene).
    InfeasibleSceneError
        ``infeasible_scene`` (422): the refinement finds no way to carry the plan
        out in the scene (the details name the cubes and the reason).
    QueueUnavailableError
        The queue cannot be reached (nothing is stored).
    """
    plan = store.get_plan(db, plan_id)
    scene = store.get_scene(db, body.scene_id)
    # by default the executor perceives with the camera the plan was made from
    camera = check_camera(body.camera or (plan.details or {}).get("camera", "overhead"))
    library = primitive_library({r.name: r.dmp for r in store.list_skills(db)})
    busy = jobs.active_on_scene(db, scene.id)
    if busy is not None:
        raise jobs.scene_busy(busy)
    task = store.task_model(store.get_task_row(db, plan.task_id))
    if task is not None:
        check_feasible(
            live_scene(db, scenes, scene.id),
            library,
            stored_domain(db).models,
            task,
            plan_steps_from_json(plan.actions),
            camera=camera,
            use_order=plan.use_order,
        )
    row = jobs.add_job(
        db, plan.id, body.scene_id, camera=camera, record_video=body.record_video
    )
    db.commit()
    try:
        queue.submit(row.id)
    except QueueUnavailableError:
        jobs.delete_job(db, row.id)
        db.commit()
        raise
    return row


# ------------------------------------------------------------------------------- wait
def parse_wait(query: str | None, prefer: str | None, max_wait_s: float) -> float | None:
    """Seconds to wait from ``?wait=S`` or else ``Prefer: wait=S`` (RFC 7240); ``None``: none.

    >>> parse_wait("2.5", None, 60), parse_wait(None, "respond-async, wait=10", 60)
    (2.5, 10.0)
    >>> parse_wait(None, None, 60) is None
    True
    """
    raw = query
    if raw is None and prefer:
        m = _PREFER_WAIT.search(prefer)
        raw = m.group(1) if m else None
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError:
        value = float("nan")
    if not 0.0 <= value <= max_wait_s:  # NaN fails too
        raise InvalidInputError(
            f"wait must be a number of seconds from 0 to {max_wait_s:g}, got {raw[:32]!r}",
            details={"max_wait_s": max_wait_s},
        )
    return value


def load(sessions: sessionmaker[Session], execution_id: str) -> ExecutionRow:
    """The stored job (404 for an unknown id), read in a session of its own."""
    with sessions() as db:
        return store.get_execution(db, execution_id)


async def wait_until_finished(
    sessions: sessionmaker[Session], hub: EventHub, execution_id: str, timeout_s: float
) -> ExecutionRow:
    """The job once it has ended, or as it is after ``timeout_s`` seconds.

    Reads the database when the job's events are notified (its terminal event
    among them), and at least every :data:`~services.jobs.notify.FALLBACK_POLL_S`.
    """
    deadline = time.monotonic() + timeout_s
    with hub.waiter(execution_id) as news:
        while True:
            news.clear()
            row = await run_in_threadpool(load, sessions, execution_id)
            left = deadline - time.monotonic()
            if is_finished(row) or left <= 0:
                return row
            await news.wait(min(FALLBACK_POLL_S, left))
            news.take(0)  # the pushed events themselves are not needed here


# ----------------------------------------------------------------------------- cancel
def cancel_execution(db: Session, hub: EventHub, execution_id: str) -> ExecutionRow:
    """Cancel a queued job now, or ask its worker to stop the arm at the next control step.

    Raises
    ------
    ConflictError
        The job has already ended.
    """
    row = store.get_execution(db, execution_id)
    if jobs.finish(
        db,
        execution_id,
        JobStatus.CANCELLED,
        event=EventType.CANCELLED,
        data={"step": None, "action": None, "objects": []},
        from_status=(JobStatus.QUEUED.value,),
        report=None,
    ):
        db.commit()
        hub.publish(execution_id)  # its streams end with the cancelled event
    elif not jobs.request_cancel(db, execution_id):
        db.refresh(row)
        raise ConflictError(
            f"the execution has already ended ({row.status}); there is nothing to cancel",
            details={"status": row.status},
        )
    else:
        db.commit()
    db.refresh(row)
    return row


# ----------------------------------------------------------------------------- events
def format_event(event: Mapping[str, Any]) -> bytes:
    """One Server-Sent Event: ``id``, ``event`` and a one-line JSON ``data``
    (``event`` is :func:`services.jobs.store.event_json` of a stored event)."""
    text = json.dumps(event, separators=(",", ":"), allow_nan=False)
    return f"id: {event['seq']}\nevent: {event['type']}\ndata: {text}\n\n".encode()


def last_event_id(header: str | None, query: int | None) -> int:
    """Where a stream resumes: the ``Last-Event-ID`` header, else ``?after=``, else 0."""
    raw = header if header is not None else query
    if raw is None:
        return 0
    try:
        value = int(str(raw).strip())
    except ValueError:
        raise InvalidInputError(
            f"Last-Event-ID must be an event number, got {str(raw)[:32]!r}"
        ) from None
    if value < 0:
        raise InvalidInputError("Last-Event-ID must not be negative")
    return value


def _events_after(
    sessions: sessionmaker[Session], execution_id: str, after: int
) -> tuple[list[dict[str, Any]], bool]:
    with sessions() as db:
        stored = jobs.events_after(db, execution_id, after, EVENTS_PER_READ)
        rows = [jobs.event_json(e) for e in stored]
        row = db.get(ExecutionRow, execution_id)
        return rows, row is None or is_finished(row)


async def event_stream(
    sessions: sessionmaker[Session], hub: EventHub, execution_id: str, after: int
) -> AsyncIterator[bytes]:
    """The job's events numbered above ``after``, live, until the terminal event.

    The events are read from the database (the source of truth, so any API
    process serves any stream and ``Last-Event-ID`` resumes anywhere) when
    the worker notifies that it stored some (:mod:`services.jobs.notify`),
    and at least every :data:`~services.jobs.notify.FALLBACK_POLL_S`; events
    the notification carries are sent without that read when they continue
    the stream's numbering exactly. A finished job's stream replays the
    stored events and closes.
    """
    yield b"retry: 1000\n\n"
    last_sent = time.monotonic()
    terminal = {str(e) for e in TERMINAL_EVENTS}
    pushed: list[dict[str, Any]] | None = None
    with hub.waiter(execution_id) as news:
        while True:
            news.clear()  # before the read: news stored during it wakes the next wait
            if pushed is not None:  # committed, and next in line: no read needed
                rows, finished = pushed, False
            else:
                rows, finished = await run_in_threadpool(
                    _events_after, sessions, execution_id, after
                )
            for event in rows:
                yield format_event(event)
                after = int(event["seq"])
                last_sent = time.monotonic()
                if event["type"] in terminal:
                    return
            if finished and not rows:
                return
            if time.monotonic() - last_sent > KEEPALIVE_S:
                yield b": keepalive\n\n"
                last_sent = time.monotonic()
            pushed = news.take(after)
            if pushed is None and len(rows) < EVENTS_PER_READ:  # else more: read on at once
                await news.wait(FALLBACK_POLL_S)
                pushed = news.take(after)


def check_stream(db: Session, execution_id: str) -> None:
    """404 for an unknown execution (before a stream starts)."""
    store.get_execution(db, execution_id)


# ------------------------------------------------------------------------------ files
def video_file(db: Session, settings: Settings, execution_id: str) -> tuple[Path, str]:
    """The video's path and media type.

    Raises
    ------
    ConflictError
        The execution has not ended (the video is written when it ends).
    NotFoundError
        Recording was off, or nothing could be recorded.
    """
    row = store.get_execution(db, execution_id)
    video = (row.artifacts or {}).get("video")
    if not video:
        if not is_finished(row):
            raise ConflictError("the video is written when the execution ends; try again then")
        why = "recording was off for this execution" if not row.record_video else "none recorded"
        raise NotFoundError(f"this execution has no video: {why}")
    path = execution_dir(settings, row.id) / str(video["file"])
    if not path.is_file():
        raise NotFoundError("the execution's video file is missing from the artifacts directory")
    return path, str(video["media_type"])


def keyframe_file(
    db: Session, settings: Settings, execution_id: str, index: int, which: str
) -> Path:
    """The PNG of step ``index`` before (``pre``) or after (``post``) it.

    Raises
    ------
    NotFoundError
        No such step, keyframe or file.
    """
    row = store.get_execution(db, execution_id)
    for k in (row.artifacts or {}).get("keyframes", []):
        if k["index"] == index and which in k:
            path = execution_dir(settings, row.id) / str(k[which])
            if path.is_file():
                return path
    raise NotFoundError(
        f"no {which} keyframe of step {index} (keyframes are stored when the execution ends)"
    )


__all__ = [
    "EVENTS_PER_READ",
    "cancel_execution",
    "check_stream",
    "event_stream",
    "execution_out",
    "format_event",
    "is_finished",
    "keyframe_file",
    "last_event_id",
    "load",
    "parse_wait",
    "start_execution",
    "video_file",
    "wait_until_finished",
]
