"""Where execution jobs go: an RQ queue on Redis, or the service's own worker processes.

* :class:`RqQueue` (``VSL_SP_BROKER_URL=redis://...``): jobs are enqueued with
  `RQ <https://python-rq.org>`_ and taken by ``vsl-sp worker`` processes on
  any machine (:mod:`services.jobs.worker`).
* :class:`LocalQueue` (no broker): ``vsl-sp serve`` starts ``local_workers``
  worker processes of its own (a ``spawn`` :class:`ProcessPoolExecutor`, so
  no MuJoCo or EGL state is inherited) and hands them the jobs. A worker
  process that dies (``kill -9``) fails the job it was running at once, with
  the reason; jobs still queued are handed to a fresh pool.

Either way the job itself (status, events, report) lives in the database and
the worker runs :func:`services.jobs.runner.run_job`. :class:`Reaper` fails
running jobs whose lease expired (their worker was killed or cut off), so no
job stays ``running`` for more than ``job_lease_s`` + ``job_heartbeat_s``
after its worker is gone.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import multiprocessing
import threading
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from sqlalchemy.orm import Session, sessionmaker

from services.db.engine import DatabaseProbe
from services.db.models import ExecutionRow
from services.errors import QueueUnavailableError
from services.jobs import store as jobs
from services.jobs.model import EventType, JobStatus
from services.jobs.notify import EventHub
from services.settings import Settings

log = logging.getLogger("services.jobs")

#: RQ queue name of the executions.
RQ_QUEUE = "vsl-sp-executions"

#: Seconds an RQ job may run before RQ itself gives up on it (the service's
#: own budget, ``execution_budget_s``, stops the arm long before).
RQ_JOB_TIMEOUT_MARGIN_S = 600


class JobQueue(Protocol):
    """What the API needs from a queue."""

    kind: str

    def submit(self, execution_id: str) -> None:
        """Hand the job to a worker (raises :class:`QueueUnavailableError`)."""

    def health(self) -> dict[str, Any]:
        """``{"kind", "reachable", ...}`` for ``/health`` (cached: answers at once)."""

    def check(self) -> None:
        """Refresh what :meth:`health` says (may block on the network)."""

    def close(self) -> None:
        """Stop (the local workers; nothing for a broker)."""


def fail_job(
    sessions: sessionmaker[Session],
    execution_id: str,
    reason: str,
    notify: Callable[[str], None] | None = None,
) -> bool:
    """Fail a queued or running job with ``reason`` (False if it had already ended).

    ``notify(execution_id)`` (:meth:`services.jobs.notify.EventHub.publish`)
    wakes its event streams.
    """
    with sessions() as db:
        ok = jobs.finish(
            db,
            execution_id,
            JobStatus.FAILED,
            event=EventType.FAILED,
            data={"reason": reason},
            from_status=jobs.ACTIVE,
            error=reason,
        )
        db.commit()
    if ok and notify is not None:
        notify(execution_id)
    return ok


class RqQueue:
    """Jobs on an RQ queue in Redis (taken by ``vsl-sp worker``)."""

    kind = "rq"

    def __init__(self, url: str, settings: Settings) -> None:
        from redis import Redis
        from rq import Queue

        self.url = url
        self.connection = Redis.from_url(url, socket_connect_timeout=2, socket_timeout=5)
        self.queue = Queue(RQ_QUEUE, connection=self.connection)
        self.job_timeout = int(settings.execution_budget_s) + RQ_JOB_TIMEOUT_MARGIN_S
        self._health: dict[str, Any] = {"kind": self.kind, "reachable": None}

    def submit(self, execution_id: str) -> None:
        from redis.exceptions import RedisError

        try:
            self.queue.enqueue(
                "services.jobs.runner.run_job",
                execution_id,
                job_id=f"execution-{execution_id}",
                job_timeout=self.job_timeout,
                result_ttl=3600,
                failure_ttl=24 * 3600,
            )
        except RedisError as exc:
            raise QueueUnavailableError(
                f"the job queue ({redact(self.url)}) cannot be reached: {exc}; nothing was queued"
            ) from exc

    def health(self) -> dict[str, Any]:
        return dict(self._health)

    def check(self) -> None:
        """Refresh :meth:`health` (called by the reaper's loop, never by a request)."""
        from redis.exceptions import RedisError
        from rq import Worker

        try:
            self._health = {
                "kind": self.kind,
                "reachable": True,
                "queued": len(self.queue),
                "workers": len(Worker.all(connection=self.connection)),
            }
        except RedisError as exc:
            self._health = {"kind": self.kind, "reachable": False, "error": str(exc)[:200]}

    def close(self) -> None:
        self.connection.close()


def redact(url: str) -> str:
    """``url`` without its password."""
    from sqlalchemy.engine import make_url

    try:
        return make_url(url).render_as_string(hide_password=True)
    except Exception:
        return url.split("@")[-1]


class LocalQueue:
    """``workers`` worker processes of this service (no broker)."""

    kind = "local"

    def __init__(
        self,
        settings: Settings,
        sessions: sessionmaker[Session],
        workers: int,
        hub: EventHub | None = None,
    ) -> None:
        self.settings, self.sessions, self.workers = settings, sessions, workers
        self.hub = hub
        self._notify = None if hub is None else hub.publish
        self._lock = threading.Lock()
        self._closed = False
        self._pool: ProcessPoolExecutor | None = None  # started by the first job

    def _new_pool(self) -> ProcessPoolExecutor:
        from services.jobs.runner import init_process

        return ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=init_process,
            initargs=(self.settings, None, None if self.hub is None else self.hub.address),
        )

    def pids(self) -> list[int]:
        """Process ids of the local workers (for tests and the benchmark)."""
        procs = getattr(self._pool, "_processes", None) or {}
        return sorted(int(p) for p in procs)

    def submit(self, execution_id: str) -> None:
        from services.jobs.runner import run_job

        with self._lock:
            if self._closed:
                raise QueueUnavailableError("the service is shutting down; nothing was queued")
            if self._pool is None:
                self._pool = self._new_pool()
            try:
                future = self._pool.submit(run_job, execution_id)
            except BrokenProcessPool:  # a worker died: start fresh ones
                self._pool = self._new_pool()
                future = self._pool.submit(run_job, execution_id)
        future.add_done_callback(lambda f: self._done(execution_id, f))

    def _done(self, execution_id: str, future: Future[str]) -> None:
        exc = future.exception()
        if exc is None or self._closed:
            return
        if isinstance(exc, BrokenProcessPool):
            threading.Thread(target=self._recover, args=(execution_id,), daemon=True).start()
            return
        log.error("execution %s: worker error %r", execution_id, exc)
        fail_job(
            self.sessions, execution_id, f"internal error in the worker: {exc}", self._notify
        )

    def _recover(self, execution_id: str) -> None:
        """A worker process died: fail the job it ran, queue again the ones it had not started."""
        with self.sessions() as db:
            row = db.get(ExecutionRow, execution_id)
            status = None if row is None else row.status
        if status == JobStatus.RUNNING.value:
            fail_job(
                self.sessions,
                execution_id,
                "the worker process running this execution died (killed or crashed); "
                "the scene keeps the state stored before the execution",
                self._notify,
            )
            return
        if status == JobStatus.QUEUED.value:  # submit() replaces the broken pool
            with contextlib.suppress(QueueUnavailableError):
                self.submit(execution_id)

    def health(self) -> dict[str, Any]:
        return {"kind": self.kind, "reachable": True, "workers": self.workers}

    def check(self) -> None:
        return None

    def close(self) -> None:
        with self._lock:
            self._closed = True
            if self._pool is not None:
                self._pool.shutdown(wait=False, cancel_futures=True)


class NoQueue:
    """No broker and no local workers: jobs stay queued (for a worker started later)."""

    kind = "none"

    def submit(self, execution_id: str) -> None:
        return None

    def health(self) -> dict[str, Any]:
        return {"kind": self.kind, "reachable": True, "workers": 0}

    def check(self) -> None:
        return None

    def close(self) -> None:
        return None


def make_queue(
    settings: Settings, sessions: sessionmaker[Session], hub: EventHub | None = None
) -> JobQueue:
    """The queue the settings ask for (see the module docstring); local workers notify
    ``hub`` (started: it has its UDP address) of the events they store."""
    if settings.broker_url:
        return RqQueue(settings.broker_url, settings)
    if settings.local_workers > 0:
        return LocalQueue(settings, sessions, settings.local_workers, hub)
    return NoQueue()


class Reaper:
    """Fails running jobs whose lease expired, every ``job_heartbeat_s`` (an asyncio task).

    The same tick refreshes what ``/health`` reads: the database ``probe``
    (:class:`services.db.engine.DatabaseProbe`) and the queue's state.
    """

    def __init__(
        self,
        settings: Settings,
        sessions: sessionmaker[Session],
        queue: JobQueue | None = None,
        notify: Callable[[str], None] | None = None,
        probe: DatabaseProbe | None = None,
    ) -> None:
        self.settings, self.sessions, self.queue = settings, sessions, queue
        self.notify, self.probe = notify, probe
        self._task: asyncio.Task[None] | None = None

    def reap(self) -> list[str]:
        """Fail every running job whose worker has not renewed its lease in ``job_lease_s``."""
        lease = self.settings.job_lease_s
        with self.sessions() as db:
            lost = jobs.lost_jobs(db, lease)
        reason = (
            f"the worker running this execution stopped renewing its lease for {lease:g} s "
            "(killed, crashed or cut off); the scene keeps the state stored before the execution"
        )
        return [i for i in lost if fail_job(self.sessions, i, reason, self.notify)]

    async def _loop(self) -> None:
        while True:
            await asyncio.sleep(self.settings.job_heartbeat_s)
            try:
                if self.probe is not None:
                    await asyncio.to_thread(self.probe.check)
                if self.queue is not None:
                    await asyncio.to_thread(self.queue.check)
                failed = await asyncio.to_thread(self.reap)
            except Exception:
                log.warning("reaper: database error", exc_info=True)
                continue
            for i in failed:
                log.warning("execution %s failed: its worker's lease expired", i)

    def start(self) -> None:
        """Start reaping in the running event loop."""
        self._task = asyncio.get_running_loop().create_task(self._loop())

    async def stop(self) -> None:
        """Stop reaping."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task


__all__ = [
    "RQ_QUEUE",
    "JobQueue",
    "LocalQueue",
    "NoQueue",
    "QueueUnavailableError",
    "Reaper",
    "RqQueue",
    "fail_job",
    "make_queue",
]
