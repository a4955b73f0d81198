"""Running one execution job in a worker process (embedded or ``vsl-sp worker``).

:func:`run_job` is what the queue calls with an execution id. It claims the
job (``queued`` -> ``running``; a job that is not queued any more, cancelled
or failed meanwhile, is skipped), loads the plan, task, domain, skills and
scene from the database, and runs :func:`services.execution.execute` with
:class:`JobHooks`, which

* turn the executor's events into stored, numbered events (each committed at
  once, so ``/events`` streams them) and keep ``progress`` up to date;
* count control steps, so that ``sub_action`` events come when the arm starts
  each part of its trajectory, and stop the arm at the next control step once
  a cancel was requested;
* record the video (:class:`~services.jobs.recorder.VideoRecorder`) and each
  step's pre and post keyframes.

A :class:`_Lease` thread renews the job's heartbeat every
``job_heartbeat_s`` and polls for a cancel request five times as often. The
job ends ``succeeded`` or ``failed`` by the report's success (event
``finished``), ``cancelled`` (with the partial report: the steps finished so
far), or ``failed`` with the reason (event ``failed``) when no report could be
made. The scene's state is stored whenever the arm ran, cancelled or not.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sqlalchemy import Engine
from sqlalchemy.orm import Session, sessionmaker

from services import store
from services.codec import plan_steps_from_json
from services.db import make_engine, make_session_factory
from services.db.models import ExecutionRow
from services.execution import (
    ExecutionStopped,
    execute,
    primitive_library,
    report_json,
    step_json,
)
from services.images import encode_png
from services.jobs import store as jobs
from services.jobs.model import EventType, JobStatus
from services.jobs.notify import Notifier, NullNotifier, UdpAddress, make_notifier
from services.jobs.priority import lower_priority
from services.jobs.recorder import VideoRecorder, h264_encoder
from services.scenes import LiveScene, SceneRegistry, sim_state, spec_from_json
from services.settings import Settings
from services.vsl import stored_domain
from vsl_sp.errors import VslError
from vsl_sp.execution import ExecutionReport, ExecutorEvent, StepReport

log = logging.getLogger("services.jobs")

#: Live scenes a worker keeps (each holds a simulator and its renderer).
WORKER_LIVE_SCENES = 4


def execution_dir(settings: Settings, execution_id: str) -> Path:
    """Where an execution's video and keyframes are written."""
    return settings.artifacts_dir / "executions" / execution_id


@dataclass
class WorkerContext:
    """What a worker process keeps between jobs: database, live scenes, its name, and
    who to tell when it stores events (:mod:`services.jobs.notify`)."""

    settings: Settings
    engine: Engine
    sessions: sessionmaker[Session]
    scenes: SceneRegistry
    name: str
    notifier: Notifier = field(default_factory=NullNotifier)

    @classmethod
    def open(
        cls,
        settings: Settings,
        name: str | None = None,
        notify_address: UdpAddress | None = None,
    ) -> WorkerContext:
        """Connect to the database and prepare an empty scene registry."""
        engine = make_engine(settings.database_url)
        label = name or f"{socket.gethostname()}:{os.getpid()}"
        return cls(
            settings,
            engine,
            make_session_factory(engine),
            SceneRegistry(WORKER_LIVE_SCENES),
            label,
            make_notifier(settings.broker_url, notify_address),
        )

    def close(self) -> None:
        """Close the live scenes and the database connections."""
        self.scenes.close_all()
        self.engine.dispose()
        self.notifier.close()


_context: WorkerContext | None = None


def init_process(
    settings: Settings | None = None,
    name: str | None = None,
    notify_address: UdpAddress | None = None,
) -> None:
    """Set up this process as a worker (the embedded pool's initializer, ``vsl-sp worker``).

    ``notify_address``: the UDP address of the API process's
    :class:`~services.jobs.notify.EventHub` (embedded workers, no broker).
    """
    global _context
    os.environ.setdefault("MUJOCO_GL", "egl")
    if _context is None:
        cfg = settings or Settings()
        if cfg.worker_niceness:  # batch work: the API's requests go first
            lower_priority(cfg.worker_niceness)
        _context = WorkerContext.open(cfg, name, notify_address)
        import sim.arm  # noqa: F401  (import the simulator before the first job, not during it)


def run_job(execution_id: str) -> str:
    """Run the execution ``execution_id`` in this worker process; returns its final status."""
    if _context is None:
        init_process()
    assert _context is not None
    return run_execution(_context, execution_id)


# ----------------------------------------------------------------------------- hooks
@dataclass
class _Progress:
    """The live progress of a running execution (``ExecutionOut.progress``)."""

    started: float = field(default_factory=time.monotonic)
    control_dt: float = 0.0
    control_steps: int = 0
    step_index: int | None = None
    plan_length: int | None = None
    steps_done: int = 0
    action: str | None = None
    objects: list[str] = field(default_factory=list)
    sub_action: str | None = None

    def as_json(self) -> dict[str, Any]:
        return {
            "step_index": self.step_index,
            "plan_length": self.plan_length,
            "steps_done": self.steps_done,
            "action": self.action,
            "objects": list(self.objects),
            "sub_action": self.sub_action,
            "motion_s": round(self.control_steps * self.control_dt, 3),
            "wall_s": round(time.monotonic() - self.started, 3),
        }


class JobHooks:
    """:class:`services.execution.ExecutionHooks` of one job: events, cancel, video, keyframes."""

    def __init__(self, ctx: WorkerContext, row: ExecutionRow, cancel: threading.Event) -> None:
        self.ctx = ctx
        self.execution_id = row.id
        self.camera = row.camera
        self.record_video = row.record_video
        self.cancel = cancel
        self.progress = _Progress()
        self.steps: list[StepReport] = []
        self.crossed: list[str] = []
        self.keyframes: dict[int, dict[str, str]] = {}
        self.recorder: VideoRecorder | None = None
        self.directory = execution_dir(ctx.settings, row.id)
        self._image: Any = None
        self._segments: list[tuple[str, int]] = []
        self._segment_k = 0
        self._lock = threading.Lock()
        #: The stored scene version the run started from: its end is stored
        #: only if the scene is still there (compare-and-set, see :func:`_end`).
        self.scene_version = -1

    # -- events ------------------------------------------------------------------
    def emit(self, kind: EventType, data: Mapping[str, Any]) -> None:
        """Store one event with the current progress (one committed transaction)."""
        with self.ctx.sessions() as db:
            event = jobs.event_json(jobs.append_event(db, self.execution_id, kind, data))
            row = db.get(ExecutionRow, self.execution_id)
            if row is not None:
                row.progress = self.progress.as_json()
            db.commit()
        self.ctx.notifier.notify(self.execution_id, [event])

    def attach(self, sim: Any, robot: Any) -> None:
        self.progress.control_dt = float(robot.control_dt)
        if self.record_video:
            s = self.ctx.settings
            self.recorder = VideoRecorder(
                sim.model,
                sim.data,
                self.camera,
                self.directory,
                fps=s.video_fps,
                width=s.video_width,
                height=s.video_height,
                codec=h264_encoder(s.video_codecs),
            )

    def detach(self) -> None:
        self._segments = []

    def on_observation(self, image: Any, scene: Any) -> None:
        self._image = image

    def on_control_step(self) -> None:
        self.progress.control_steps += 1
        if self.cancel.is_set():
            raise ExecutionStopped("cancelled")
        if self.recorder is not None:
            self.recorder.tick()
        if self._segments:
            self._segment_k += 1
            _name, end = self._segments[0]
            if self._segment_k >= end:
                self._segments.pop(0)
                if self._segments:
                    self._sub_action(self._segments[0][0])

    def _sub_action(self, name: str) -> None:
        self.progress.sub_action = name
        self.emit(EventType.SUB_ACTION, {"index": self.progress.step_index, "name": name})

    def _keyframe(self, index: int, which: str) -> None:
        if self._image is None or not self.record_video:  # recording off: no keyframes either
            return
        name = f"keyframes/step-{index:03d}-{which}.png"
        path = self.directory / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(encode_png(self._image))
        self.keyframes.setdefault(index, {})[which] = name

    def on_event(self, event: ExecutorEvent, payload: Mapping[str, Any]) -> None:
        p = self.progress
        if event is ExecutorEvent.MOTION:
            ends, total = [], 0
            for name, samples in payload["segments"]:
                total += int(samples)
                ends.append((str(name), total))
            self._segments, self._segment_k = ends, 0
            if ends:
                self._sub_action(ends[0][0])
            return
        data = dict(payload)
        if event is ExecutorEvent.STEP_STARTED:
            index = int(payload["index"])
            p.step_index, p.action = index, str(payload["action"])
            p.objects, p.sub_action = list(payload["objects"]), None
            p.plan_length = index + 1 + int(payload["remaining"])
            self._keyframe(index, "pre")
        elif event is ExecutorEvent.STEP_FINISHED:
            report: StepReport = payload["report"]
            self.steps.append(report)
            p.steps_done, p.sub_action = len(self.steps), None
            self._keyframe(report.index, "post")
            data = {"index": report.index, "step": step_json(report)}
        elif event is ExecutorEvent.CROSSED:
            self.crossed.append(str(payload["object"]))
        self.emit(EventType(event.value), data)

    # -- the end -------------------------------------------------------------------
    def finish_recording(self) -> dict[str, Any]:
        """Close the video (waiting for queued frames); the execution's artifacts as JSON."""
        video = self.recorder.close() if self.recorder is not None else None
        self.recorder = None
        return {
            "dir": f"executions/{self.execution_id}",
            "video": None if video is None else video.as_json(),
            "keyframes": [{"index": i, **k} for i, k in sorted(self.keyframes.items())],
        }

    def partial_report(self, message: str) -> dict[str, Any]:
        """The report of an execution stopped before its end: the steps finished so far."""
        steps = tuple(self.steps)
        report = ExecutionReport(
            success=False,
            goal_met_perceived=None,
            goal_met_ground_truth=None,
            steps=steps,
            crossing_order=tuple(self.crossed),
            disturbed=tuple(sorted({d for s in steps for d in s.disturbed})),
            replans=0,
            plans=(),
            initial_zones=(),
            final_zones=steps[-1].zones_after if steps else (),
            motion_s=sum(s.motion_s for s in steps),
            wall_s=time.monotonic() - self.progress.started,
            message=message,
        )
        return report_json(report, {})


class _Lease(threading.Thread):
    """Renews the job's heartbeat and watches for a cancel request, until stopped."""

    def __init__(self, ctx: WorkerContext, hooks: JobHooks) -> None:
        super().__init__(name=f"lease-{hooks.execution_id[:8]}", daemon=True)
        self.ctx, self.hooks = ctx, hooks
        self.stopped = threading.Event()
        self.lost = False

    def run(self) -> None:
        beat = self.ctx.settings.job_heartbeat_s
        poll = beat / 5
        last = 0.0
        while not self.stopped.wait(poll):
            try:
                with self.ctx.sessions() as db:
                    if time.monotonic() - last >= beat:
                        status = jobs.heartbeat(
                            db,
                            self.hooks.execution_id,
                            self.ctx.name,
                            self.hooks.progress.as_json(),
                        )
                        last = time.monotonic()
                    else:
                        row = db.get(ExecutionRow, self.hooks.execution_id)
                        running = row is not None and row.status == JobStatus.RUNNING.value
                        status = (row.cancel_requested if running else None) if row else None
                    db.commit()
            except Exception:  # the database is briefly unreachable: try again
                log.warning("lease of %s: database error", self.hooks.execution_id, exc_info=True)
                continue
            if status is None:  # the reaper failed it (lease lost) or it ended elsewhere
                self.lost = True
                self.hooks.cancel.set()
            elif status:
                self.hooks.cancel.set()


# ----------------------------------------------------------------------------- a job
def run_execution(ctx: WorkerContext, execution_id: str) -> str:
    """Claim and run one execution job (see the module docstring); its final status."""
    with ctx.sessions() as db:
        if not jobs.claim(db, execution_id, ctx.name):
            db.rollback()
            row = db.get(ExecutionRow, execution_id)
            return "missing" if row is None else row.status
        started = jobs.append_event(db, execution_id, EventType.STARTED, {"worker": ctx.name})
        event = jobs.event_json(started)
        db.commit()
        ctx.notifier.notify(execution_id, [event])
        row = db.get(ExecutionRow, execution_id)
        assert row is not None
    cancel = threading.Event()
    hooks = JobHooks(ctx, row, cancel)
    lease = _Lease(ctx, hooks)
    lease.start()
    try:
        return _run(ctx, row, hooks, lease)
    finally:
        lease.stopped.set()
        lease.join()


def _run(ctx: WorkerContext, row: ExecutionRow, hooks: JobHooks, lease: _Lease) -> str:
    s = ctx.settings
    state: dict[str, Any] | None = None
    live: LiveScene | None = None
    try:
        with ctx.sessions() as db:
            plan = store.get_plan(db, row.plan_id)
            task = store.get_task_row(db, plan.task_id)
            library = primitive_library({r.name: r.dmp for r in store.list_skills(db)})
            domain = stored_domain(db).models
            scene = store.get_scene(db, row.scene_id)
            spec, scene_state = spec_from_json(scene.spec), scene.state
            task_model = store.task_model(task)
            assert task_model is not None  # a stored plan's task has demonstrations
            steps = plan_steps_from_json(plan.actions)
            planner, use_order = plan.planner, plan.use_order
        hooks.scene_version = scene.version
        live = ctx.scenes.get(row.scene_id, lambda: (spec, scene_state))
        with live.lock:
            live.sync({**scene_state, "version": scene.version})
            if live.version != scene.version:  # it ran ahead of what is stored: rebuild it
                live.version = -1
                live.sync({**scene_state, "version": scene.version})
        report, colors, state = execute(
            live,
            library,
            domain,
            task_model,
            steps,
            planner=planner,
            camera=row.camera,
            timeout_s=s.planner_timeout_s,
            budget_s=s.execution_budget_s,
            use_order=use_order,
            hooks=hooks,
        )
    except ExecutionStopped as stop:
        artifacts = hooks.finish_recording()
        if lease.lost:
            log.warning("execution %s: lease lost, its result is dropped", row.id)
            return JobStatus.FAILED.value
        at = hooks.progress.step_index
        message = f"cancelled by request at step {at}" if at is not None else "cancelled"
        return _end(
            ctx,
            row.id,
            JobStatus.CANCELLED,
            EventType.CANCELLED,
            {"step": at, "action": hooks.progress.action, "objects": hooks.progress.objects},
            report=hooks.partial_report(message),
            state=stop.state,
            artifacts=artifacts,
            hooks=hooks,
        )
    except Exception as exc:
        artifacts = hooks.finish_recording()
        failed: dict[str, Any] = {}
        if isinstance(exc, VslError):
            reason = f"{exc.code}: {exc.message}"
            if exc.details:  # e.g. the cubes of an infeasible scene
                failed["details"] = dict(exc.details)
        else:
            log.exception("execution %s failed", row.id)
            reason = f"internal error in the worker: {type(exc).__name__}: {exc}"
        if live is not None and state is None:  # the arm may have moved cubes: keep them
            ran = live
            state = ran.run(lambda sim: ran.changed_state(sim_state(sim)))
        return _end(
            ctx,
            row.id,
            JobStatus.FAILED,
            EventType.FAILED,
            {"reason": reason, **failed},
            error=reason,
            state=state,
            artifacts=artifacts,
            hooks=hooks,
        )
    artifacts = hooks.finish_recording()
    data = report_json(report, colors)
    status = JobStatus.SUCCEEDED if report.success else JobStatus.FAILED
    return _end(
        ctx,
        row.id,
        status,
        EventType.FINISHED,
        {"status": status.value, "success": report.success, "message": report.message},
        report=data,
        state=state,
        artifacts=artifacts,
        hooks=hooks,
    )


def _end(
    ctx: WorkerContext,
    execution_id: str,
    status: JobStatus,
    event: EventType,
    data: dict[str, Any],
    *,
    hooks: JobHooks,
    report: dict[str, Any] | None = None,
    error: str | None = None,
    state: dict[str, Any] | None = None,
    artifacts: dict[str, Any] | None = None,
) -> str:
    """Store the end of the job and the scene's new state in one transaction.

    The state is stored by compare-and-set on the version the run started
    from: if another change of the scene (a tutor move, another execution) was
    stored meanwhile, the other change is kept, this state is not stored, and
    the job ends failed with ``conflict``, saying so (no acknowledged change
    is ever overwritten).
    """
    with ctx.sessions() as db:
        row = db.get(ExecutionRow, execution_id)
        scene_id = row.scene_id if row is not None else None
        if (
            state is not None
            and scene_id is not None
            and not store.set_scene_state_if(db, scene_id, hooks.scene_version, state)
        ):
            reason = (
                "conflict: the scene was changed by another request while this "
                "execution ran; that change is kept and this execution's end state "
                "was not stored"
            )
            status, event, error = JobStatus.FAILED, EventType.FAILED, reason
            data = {"reason": reason}
            if report is not None:
                report = {**report, "success": False, "message": reason}
            state = None
            live = ctx.scenes.peek(scene_id)
            if live is not None:
                live.version = -1  # holds a change that was not stored
        ended = jobs.finish(
            db,
            execution_id,
            status,
            event=event,
            data=data,
            worker=ctx.name,
            report=report,
            error=error,
            artifacts=artifacts,
            progress=hooks.progress.as_json(),
        )
        if not ended:  # the reaper failed it first (lease lost): keep its verdict
            db.rollback()
            return JobStatus.FAILED.value
        db.commit()
        ctx.notifier.notify(execution_id)
        if state is not None and scene_id is not None:
            live = ctx.scenes.peek(scene_id)
            if live is not None:
                live.version = hooks.scene_version + 1
    return status.value


__all__ = [
    "JobHooks",
    "WorkerContext",
    "execution_dir",
    "init_process",
    "run_execution",
    "run_job",
]
