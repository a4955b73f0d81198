"""Planner child processes: own process group, killed with their parent and at their deadline.

Every planner child runs in its own session (process group); on timeout, error
or interruption the whole group is killed, so no grandchild (Fast Downward's
driver starts the translator and the search as children) outlives the call.

They also die when this process dies, even by ``kill -9`` (nothing of ours
runs then):

* every command is started by a small watchdog, :data:`WATCHDOG`, run as
  ``python -I -S -c``: the group's leader, it gets ``SIGTERM`` as its
  parent-death signal (``prctl(PR_SET_PDEATHSIG)``, set in the watchdog itself)
  and then kills its whole group, and it kills the group itself at the child's
  own deadline (``timeout_s``), whatever the parent does.

A child can be started ``nice``-d (``nice``, by default
:func:`._schedule.current_nice`: the heavy-planner policy): the watchdog
lowers its own priority before it starts the command, which inherits it.

No code runs between ``fork`` and ``exec`` (no ``preexec_fn``): this process
has threads (the server's, MuJoCo's render thread), and a forked child that
runs Python before ``exec`` can deadlock on a lock another thread held at the
fork (seen: a Fast Downward child hung in its ``preexec_fn``).

On systems without ``prctl`` (not Linux) only the group kill on timeout and
on the parent's own exceptions remains.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from vsl_sp.errors import PlannerFailedError, PlannerTimeoutError
from vsl_sp.planning.planners._schedule import current_nice

__all__ = ["WATCHDOG", "ProcessOutput", "ProcessTimeoutError", "run_planner", "run_process"]


#: The watchdog (argv: parent pid, deadline as time.time(), niceness, "--", command...).
WATCHDOG = """
import ctypes, os, signal, subprocess, sys, time
parent, deadline, nice = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
command = sys.argv[5:]
def die(*_):
    os.killpg(0, signal.SIGKILL)
signal.signal(signal.SIGTERM, die)
try:
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)
except (OSError, AttributeError):
    pass
if os.getppid() != parent:
    die()
if nice:
    os.nice(nice)
child = subprocess.Popen(command)
try:
    code = child.wait(timeout=max(deadline - time.time(), 0.0))
except subprocess.TimeoutExpired:
    sys.stderr.write("vsl-sp watchdog: the planner's own time limit passed\\n")
    sys.stderr.flush()
    die()
os._exit(code if code >= 0 else 128 - code)
"""


class ProcessTimeoutError(Exception):
    """The child did not finish within its time limit (it has been killed)."""


@dataclass(frozen=True)
class ProcessOutput:
    """Exit code and captured output of a finished child."""

    returncode: int
    stdout: str
    stderr: str


def _has_prctl() -> bool:
    if not sys.platform.startswith("linux"):
        return False
    try:
        ctypes.CDLL(None, use_errno=True).prctl  # noqa: B018 - is it there?
    except (OSError, AttributeError):  # pragma: no cover - no libc prctl
        return False
    return True


_WATCHED = _has_prctl()


def _kill_group(proc: subprocess.Popen[str]) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(Exception):
        proc.kill()


def run_process(
    command: Sequence[str],
    *,
    timeout_s: float,
    stdin_text: str | None = None,
    cwd: str | None = None,
    nice: int | None = None,
) -> ProcessOutput:
    """Run ``command`` (no shell) and wait at most ``timeout_s`` seconds.

    Every child runs under the watchdog (see the module documentation),
    ``nice`` levels below this process (default: :func:`._schedule.current_nice`,
    what the heavy-planner policy says for the current plan).

    Raises
    ------
    ProcessTimeoutError
        The time limit passed; the child's whole process group was killed.
    OSError
        The command could not be started (e.g. no such executable).
    """
    argv = [str(c) for c in command]
    if shutil.which(argv[0]) is None:
        raise FileNotFoundError(f"no such executable: {argv[0]!r}")
    niceness = current_nice() if nice is None else nice
    if _WATCHED:
        deadline = time.time() + max(timeout_s, 0.001)
        argv = [sys.executable, "-I", "-S", "-c", WATCHDOG, str(os.getpid()), repr(deadline),
                str(niceness), "--", *argv]
    elif niceness and shutil.which("nice"):  # pragma: no cover - not Linux
        argv = ["nice", "-n", str(niceness), *argv]
    proc = subprocess.Popen(
        argv,
        stdin=subprocess.PIPE if stdin_text is not None else subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        start_new_session=True,
    )
    try:
        # A little slack: at the deadline the watchdog kills the group itself.
        out, err = proc.communicate(stdin_text, timeout=max(timeout_s, 0.001) + 0.5)
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        proc.communicate()
        raise ProcessTimeoutError(f"killed after {timeout_s:g} s") from None
    except BaseException:
        _kill_group(proc)
        proc.communicate()
        raise
    # The leader is gone; kill any grandchild it left behind in its group.
    _kill_group(proc)
    if _WATCHED and "vsl-sp watchdog: the planner's own time limit passed" in err:
        raise ProcessTimeoutError(f"killed after {timeout_s:g} s")
    return ProcessOutput(proc.returncode, out, err)


def run_planner(
    name: str,
    command: Sequence[str],
    *,
    timeout_s: float,
    limit_s: float | None = None,
    stdin_text: str | None = None,
    cwd: str | None = None,
) -> ProcessOutput:
    """:func:`run_process` for planner ``name``, its failures as planner errors.

    ``limit_s`` is the request's whole time limit, for the message (default
    ``timeout_s``, what is left of it for this process).

    Raises
    ------
    PlannerTimeoutError
        The time limit passed (the process group was killed).
    PlannerFailedError
        The command could not be started.
    """
    try:
        return run_process(command, timeout_s=timeout_s, stdin_text=stdin_text, cwd=cwd)
    except ProcessTimeoutError:
        limit = timeout_s if limit_s is None else limit_s
        raise PlannerTimeoutError(f"{name}: time limit of {limit:g} s reached") from None
    except OSError as exc:
        raise PlannerFailedError(f"{name}: cannot run {str(command[0])!r}: {exc}") from exc
