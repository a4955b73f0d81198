"""Executions as jobs: a queue, worker processes, stored events, cancel, video.

An execution is a row of ``executions`` with a ``status`` (``queued``,
``running``, ``succeeded``, ``failed``, ``cancelled``), a live ``progress`` and,
once it ran, the executor's report; its events are rows of
``execution_events``, numbered from 1. The API stores a job and hands its id
to a queue (:mod:`~services.jobs.queue`: RQ on Redis, or the service's own
worker processes); a worker runs it (:mod:`~services.jobs.runner`), writing
events, progress, the video and keyframes (:mod:`~services.jobs.recorder`) as
it goes. Everything a client reads comes from the database, so any API
process can answer for any worker.

Modules
-------
``model``
    :class:`JobStatus`, :class:`EventType`.
``store``
    Jobs and events in the database (compare-and-set status changes).
``queue``
    :class:`RqQueue`, :class:`LocalQueue`, :class:`Reaper` (lost workers' jobs).
``priority``
    :func:`lower_priority`: worker threads and autogroup below the API.
``runner``
    One job in a worker process: hooks into the executor, lease, the end.
``recorder``
    :class:`VideoRecorder` (MP4 H.264 through PyAV, animated WebP fallback).
``service``
    The API side: start, wait, cancel, the event stream, the files.
``worker``
    ``vsl-sp worker``: an RQ worker that keeps going when Redis is away.
"""

from services.jobs.model import TERMINAL_EVENTS, EventType, JobStatus

__all__ = ["TERMINAL_EVENTS", "EventType", "JobStatus"]
