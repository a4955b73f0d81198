"""A worker process's CPU priority: batch work, below the API's requests.

Linux decides in two levels who gets a CPU. With autogroups on
(``CONFIG_SCHED_AUTOGROUP`` and ``kernel.sched_autogroup_enabled = 1``, the
default of most distributions when processes are not put into CPU cgroups), the
scheduler first shares the CPUs between *autogroups*, one per session (a
``setsid``: a terminal, a service started with ``start_new_session``, a
systemd unit), each with the weight of the autogroup's own niceness (0 unless
set in ``/proc/<pid>/autogroup``); only then does it share a group's part between
its threads, by their niceness. A thread's niceness therefore counts only
against the threads of its own session. A ``vsl-sp worker`` started in a
session of its own, at niceness 10 on every thread, still weighs as much as the
whole API process: two such workers on two cores left the API about two thirds
of a core, and a plan request took twice its idle time.

:func:`lower_priority` therefore sets both levels: every thread of the process
(``/proc/self/task``; threads started later inherit it) gets the niceness and
``SCHED_BATCH``, and, when this process leads its session (its autogroup
holds only it and its own children), the autogroup gets the same niceness.
A worker that does not lead its session shares the autogroup with whoever
started it (the embedded pool shares the API's, where the threads' niceness
is what counts); its autogroup is left alone, so that the API or a shell is
never made nicer with it.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from pathlib import Path

log = logging.getLogger("services.jobs")

#: This process's autogroup and its niceness (``/autogroup-<id> nice <n>``), on Linux.
AUTOGROUP = Path("/proc/self/autogroup")

#: Linux lets an unprivileged process change an autogroup's niceness once per 100 ms
#: (``EAGAIN`` otherwise, machine-wide): tries, 0.1 s apart.
AUTOGROUP_TRIES = 5


def autogroup_niceness(path: Path = AUTOGROUP) -> int | None:
    """The niceness of this process's autogroup; ``None`` when it is in none.

    ``None`` where the file is missing (not Linux, a kernel without
    autogroups) or empty (autogroups off, or the process is in a CPU cgroup).

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "autogroup"
    ...     _ = p.write_text("/autogroup-209 nice 10\\n")
    ...     autogroup_niceness(p), autogroup_niceness(Path(d) / "none")
    (10, None)
    """
    try:
        words = path.read_text().split()
    except OSError:
        return None
    try:
        return int(words[words.index("nice") + 1])
    except (ValueError, IndexError):
        return None


def leads_session() -> bool:
    """Whether this process is the leader of its session (``setsid`` made it)."""
    try:
        return os.getsid(0) == os.getpid()
    except OSError:
        return False


def lower_autogroup(niceness: int, path: Path = AUTOGROUP) -> bool:
    """Raise the niceness of this process's autogroup to ``niceness``; whether it is now.

    Only for a session leader (see the module docstring); never lowers it.
    """
    now = autogroup_niceness(path)
    if now is None or not leads_session():
        return False
    if now >= niceness:
        return True
    for attempt in range(AUTOGROUP_TRIES):
        try:
            path.write_text(f"{niceness}\n")
            return True
        except BlockingIOError:  # EAGAIN: another autogroup changed within 100 ms
            time.sleep(0.1 * (attempt + 1))
        except OSError as exc:
            log.warning("could not set this worker's autogroup niceness: %s", exc)
            return False
    return False


def lower_priority(niceness: int, batch: bool = True) -> None:
    """Make every thread of this process nicer, up to ``niceness``, ``SCHED_BATCH``,
    and its autogroup as nice when it leads its session (see the module docstring).

    Linux keeps a niceness per thread and ``os.nice`` changes only the
    caller's: threads started before (BLAS pools started at import time, ...)
    would keep competing with the API at its priority. ``SCHED_BATCH`` tells
    the scheduler these threads are CPU-bound, so a waking API thread
    preempts them sooner. Where the platform lacks any of it, nothing changes.
    """
    try:
        tids = [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        tids = [0]
    for tid in tids:
        with contextlib.suppress(OSError):
            now = os.getpriority(os.PRIO_PROCESS, tid)
            if niceness > now:
                os.setpriority(os.PRIO_PROCESS, tid, niceness)
        if batch and hasattr(os, "SCHED_BATCH"):
            with contextlib.suppress(OSError):
                os.sched_setscheduler(tid, os.SCHED_BATCH, os.sched_param(0))
    lower_autogroup(niceness)


__all__ = ["AUTOGROUP", "autogroup_niceness", "leads_session", "lower_autogroup", "lower_priority"]
