"""Executions: start a plan's execution as a job, follow it, cancel it, watch its video.

HTTP only; the job model is :mod:`services.jobs` (see ``services/README.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Header, Path, Query, Response
from fastapi.responses import FileResponse, StreamingResponse
from starlette.concurrency import run_in_threadpool

from services.deps import (
    DbSession,
    EventsDep,
    JobsDep,
    ScenesDep,
    SessionsDep,
    SettingsDep,
    WriteAccess,
)
from services.jobs import service
from services.schemas.common import error_responses
from services.schemas.executions import ExecutionCreate, ExecutionOut

router = APIRouter(tags=["executions"])

WaitQuery = Annotated[
    str | None,
    Query(
        max_length=32,
        description="Block up to this many seconds for the execution to end "
        "(also `Prefer: wait=S`); then the response carries the finished report.",
    ),
]
PreferHeader = Annotated[str | None, Header(max_length=256)]


@dataclass(frozen=True)
class Wait:
    """How long a request asked to wait (``None``: not at all), and whether by ``Prefer``."""

    seconds: float | None
    preferred: bool

    def apply(self, response: Response) -> None:
        """Say ``Preference-Applied`` when the wait came from ``Prefer``."""
        if self.preferred and self.seconds is not None:
            response.headers["Preference-Applied"] = f"wait={self.seconds:g}"


def _wait(settings: SettingsDep, wait: WaitQuery = None, prefer: PreferHeader = None) -> Wait:
    seconds = service.parse_wait(wait, prefer, settings.max_wait_s)
    return Wait(seconds, wait is None and prefer is not None)


WaitDep = Annotated[Wait, Depends(_wait)]


@router.post(
    "/plans/{plan_id}/executions",
    status_code=202,
    response_model=ExecutionOut,
    dependencies=[WriteAccess],
    responses={
        201: {"model": ExecutionOut, "description": "Finished within `wait` (the full report)"},
        **error_responses(401, 404, 409, 422),
    },
    summary="Start executing a plan in a scene with the simulated arm",
)
async def create_execution(
    plan_id: str,
    body: ExecutionCreate,
    response: Response,
    wait: WaitDep,
    sessions: SessionsDep,
    queue: JobsDep,
    scenes: ScenesDep,
    hub: EventsDep,
) -> ExecutionOut:
    """Queue the execution; a worker runs it step by step with perception in the loop.

    202 with `{id, status: "queued", links}` and a `Location` header; follow it
    at `GET /executions/{id}` or its event stream. With `?wait=S` (or
    `Prefer: wait=S`) the request blocks up to S seconds and, if the execution
    ended by then, answers 201 with the full report. The scene changes (and
    stays changed). An execution that outlasts `VSL_SP_EXECUTION_BUDGET_S`
    (120 s) starts no further motion and is reported failed, saying so.
    Changes of one scene (executions, tutor moves) are serialized: the
    execution ends failed with `conflict` if others kept changing the scene.
    The executor perceives with ``camera``, by default the camera the plan's state
    was perceived with; the report says which (``camera``).

    Before anything is queued the scene is checked as stored: 422
    `infeasible_scene` (the details name the cubes and the reason) when the arm
    could not carry the plan out, e.g. cubes packed in each other's corridors;
    409 `conflict` when the scene already has an execution queued or running.
    """

    def start() -> str:
        with sessions() as db:
            return service.start_execution(db, queue, scenes, plan_id, body).id

    execution_id = await run_in_threadpool(start)
    row = await service.wait_until_finished(sessions, hub, execution_id, wait.seconds or 0.0)
    response.headers["Location"] = f"/executions/{execution_id}"
    wait.apply(response)
    if wait.seconds is not None and service.is_finished(row):
        response.status_code = 201
    return service.execution_out(row)


@router.get(
    "/executions/{execution_id}",
    response_model=ExecutionOut,
    responses=error_responses(404, 422),
    summary="An execution: status, progress, and the report once it ended",
)
async def get_execution(
    execution_id: str,
    response: Response,
    wait: WaitDep,
    sessions: SessionsDep,
    hub: EventsDep,
) -> ExecutionOut:
    """The job as stored; with `?wait=S` (or `Prefer: wait=S`) once it ended or S s passed."""
    row = await run_in_threadpool(service.load, sessions, execution_id)  # 404 first
    if wait.seconds:
        row = await service.wait_until_finished(sessions, hub, execution_id, wait.seconds)
    wait.apply(response)
    return service.execution_out(row)


@router.post(
    "/executions/{execution_id}/cancel",
    status_code=202,
    response_model=ExecutionOut,
    dependencies=[WriteAccess],
    responses=error_responses(401, 404, 409, 422),
    summary="Cancel an execution (the arm stops at its next control step)",
)
def cancel_execution(execution_id: str, db: DbSession, hub: EventsDep) -> ExecutionOut:
    """A queued execution is cancelled at once; a running one stops at the arm's next
    control step (`status` becomes `cancelled` within about `VSL_SP_JOB_HEARTBEAT_S` / 5,
    with the state of the scene stored as the arm left it). 409 once it has ended."""
    return service.execution_out(service.cancel_execution(db, hub, execution_id))


@router.get(
    "/executions/{execution_id}/events",
    responses={
        200: {"content": {"text/event-stream": {}}, "description": "Server-Sent Events"},
        **error_responses(404, 422),
    },
    response_class=StreamingResponse,
    summary="The execution's events as Server-Sent Events",
)
def execution_events(
    execution_id: str,
    db: DbSession,
    sessions: SessionsDep,
    hub: EventsDep,
    last_event_id: Annotated[str | None, Header(max_length=32)] = None,
    after: Annotated[int | None, Query(ge=0, description="Resume after this event number.")] = None,
) -> StreamingResponse:
    """One event per thing that happened, numbered from 1 (`id:`), typed (`event:`), with a
    JSON `data:`; `Last-Event-ID` (or `?after=N`) resumes after that number. The stream
    ends with the terminal event (`finished`, `failed` or `cancelled`); a finished
    execution's stream replays the stored events and closes."""
    service.check_stream(db, execution_id)
    start = service.last_event_id(last_event_id, after)
    return StreamingResponse(
        service.event_stream(sessions, hub, execution_id, start),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )


@router.get(
    "/executions/{execution_id}/video",
    response_class=FileResponse,
    responses={
        200: {"content": {"video/mp4": {}, "image/webp": {}}, "description": "The video"},
        **error_responses(404, 409),
    },
    summary="The video of the execution's camera (MP4 H.264, or animated WebP)",
)
def execution_video(execution_id: str, db: DbSession, settings: SettingsDep) -> FileResponse:
    """The perceiving camera while the arm moved; 409 while the execution runs."""
    path, media_type = service.video_file(db, settings, execution_id)
    name = f"execution-{execution_id}{path.suffix}"
    return FileResponse(path, media_type=media_type, filename=name)


@router.get(
    "/executions/{execution_id}/keyframes/{index}/{which}.png",
    response_class=FileResponse,
    responses={200: {"content": {"image/png": {}}}, **error_responses(404, 422)},
    summary="The camera image before or after one step",
)
def execution_keyframe(
    execution_id: str,
    index: Annotated[int, Path(ge=0, le=100_000)],
    which: Literal["pre", "post"],
    db: DbSession,
    settings: SettingsDep,
) -> FileResponse:
    """Step `index`'s image before (`pre`) or after (`post`) it, as perceived."""
    path = service.keyframe_file(db, settings, execution_id, index, which)
    return FileResponse(path, media_type="image/png")
