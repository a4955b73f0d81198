"""Scheduling of planner calls: heavy planners yield the CPU to quick ones.

On a machine with few cores, plans share the CPU. An optimal planner
(``fast-downward-opt``) searches for seconds; a satisficing one (the default
``fast-downward``) answers in a fraction of one. Left alone, three concurrent
optimal plans nearly double the default planner's latency. The policy:

* **heavy planners** are, by default, the unified-planning engines that
  declare optimal plans (``OptimalityGuarantee.SOLVED_OPTIMALLY``:
  ``fast-downward-opt``, ``pyperplan-opt``), with or without ``up:``; or the
  names listed in :data:`HEAVY_ENV` (external planners included);
* **at most** :attr:`SchedulingPolicy.slots` heavy plans run at once (default:
  one fewer than the usable cores, at least one); a further heavy plan waits
  for a slot, and the wait counts against its own time limit (a plan that
  cannot get a slot in time is a ``timeout``);
* the **child processes** of a heavy plan (the planner's executable and its
  own children) run ``nice``-d by :attr:`SchedulingPolicy.nice` (default 10):
  the kernel gives the quick plans' processes the CPU first;
* every other plan never waits for a slot and runs at normal priority.

The policy is read once from the environment (:func:`policy_from_env`) by the
first plan, or set with :func:`set_scheduling_policy` (tests, benchmarks). It
decides who runs when, never what a plan is.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import threading
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from vsl_sp.errors import InvalidInputError, PlannerTimeoutError

__all__ = [
    "HEAVY_ENV",
    "NICE_ENV",
    "SLOTS_ENV",
    "SchedulingPolicy",
    "current_nice",
    "planner_slot",
    "policy_from_env",
    "scheduling_policy",
    "set_scheduling_policy",
    "up_engine_name",
]

HEAVY_ENV = "VSL_SP_HEAVY_PLANNERS"
"""Comma-separated heavy planner names; ``auto`` (the default) for the optimal UP
engines, ``none`` (or empty) for no heavy planner."""

NICE_ENV = "VSL_SP_HEAVY_PLANNER_NICE"
"""Niceness added to the child processes of heavy planners (0-19; default 10)."""

SLOTS_ENV = "VSL_SP_HEAVY_PLANNER_SLOTS"
"""How many heavy plans may run at once (>= 1; default: usable cores - 1, at least 1)."""

DEFAULT_NICE = 10


def usable_cores() -> int:
    """The CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def default_slots() -> int:
    """One heavy plan fewer than the usable cores (at least one): a core stays for quick plans."""
    return max(1, usable_cores() - 1)


def up_engine_name(planner: str) -> str:
    """The unified-planning engine a planner name stands for (``up:`` prefix dropped).

    Here, not in ``_up_engine``, so that the scheduler (imported by the planner
    processes' watchdog) needs no unified-planning import.

    >>> up_engine_name("up:pyperplan"), up_engine_name("fast-downward")
    ('pyperplan', 'fast-downward')
    """
    return planner.removeprefix("up:")


@dataclass(frozen=True)
class SchedulingPolicy:
    """Which planners are heavy, how many run at once, and how nice their children are.

    Attributes
    ----------
    heavy
        Heavy planner names (``up:`` prefixes ignored); ``None``: the UP engines
        declaring optimal plans.
    slots
        Heavy plans allowed to run at once (>= 1).
    nice
        Niceness added to a heavy plan's child processes (0-19; 0: none).
    """

    heavy: frozenset[str] | None = None
    slots: int = 1
    nice: int = DEFAULT_NICE

    def __post_init__(self) -> None:
        if self.slots < 1:
            raise InvalidInputError(f"heavy planner slots must be >= 1, got {self.slots}")
        if not 0 <= self.nice <= 19:
            raise InvalidInputError(f"heavy planner niceness must be 0-19, got {self.nice}")

    def is_heavy(self, planner: str) -> bool:
        """Whether plans with ``planner`` are heavy under this policy."""
        name = up_engine_name(planner)
        if self.heavy is not None:
            return name in {up_engine_name(h) for h in self.heavy}
        return _declares_optimal(name)


def _declares_optimal(name: str) -> bool:
    from unified_planning.engines.mixins.oneshot_planner import OptimalityGuarantee

    from vsl_sp.planning.planners._up_engine import _engine_class, is_up_planner

    if not is_up_planner(name):
        return False
    return bool(_engine_class(name).satisfies(OptimalityGuarantee.SOLVED_OPTIMALLY))


def policy_from_env(environ: Mapping[str, str] | None = None) -> SchedulingPolicy:
    """The policy :data:`HEAVY_ENV`, :data:`NICE_ENV` and :data:`SLOTS_ENV` describe.

    Raises
    ------
    InvalidInputError
        A value that is not a number, or out of range (named in the message).
    """
    env = os.environ if environ is None else environ
    raw = env.get(HEAVY_ENV, "auto").strip()
    heavy: frozenset[str] | None
    if raw.lower() == "auto":
        heavy = None
    elif raw.lower() in ("", "none"):
        heavy = frozenset()
    else:
        heavy = frozenset(p.strip() for p in raw.split(",") if p.strip())
    return SchedulingPolicy(
        heavy=heavy,
        slots=_int(env, SLOTS_ENV, default_slots()),
        nice=_int(env, NICE_ENV, DEFAULT_NICE),
    )


def _int(env: Mapping[str, str], key: str, default: int) -> int:
    text = env.get(key, "").strip()
    if not text:
        return default
    try:
        return int(text)
    except ValueError:
        raise InvalidInputError(f"{key} must be an integer, got {text[:40]!r}") from None


class _Scheduler:
    def __init__(self, policy: SchedulingPolicy) -> None:
        self.policy = policy
        self.slots = threading.BoundedSemaphore(policy.slots)


_LOCK = threading.Lock()
_SCHEDULER: _Scheduler | None = None
_NICE: contextvars.ContextVar[int] = contextvars.ContextVar("vsl_sp_planner_nice", default=0)


def _scheduler() -> _Scheduler:
    global _SCHEDULER
    with _LOCK:
        if _SCHEDULER is None:
            _SCHEDULER = _Scheduler(policy_from_env())
        return _SCHEDULER


def scheduling_policy() -> SchedulingPolicy:
    """The policy in force (read from the environment on first use)."""
    return _scheduler().policy


def set_scheduling_policy(policy: SchedulingPolicy | None) -> None:
    """Put ``policy`` in force for later plans (``None``: read the environment again).

    Plans already holding a slot keep it; the new policy has its own slots.
    """
    global _SCHEDULER
    with _LOCK:
        _SCHEDULER = None if policy is None else _Scheduler(policy)


def current_nice() -> int:
    """Niceness to add to planner children started by this thread's current plan."""
    return _NICE.get()


@contextlib.contextmanager
def planner_slot(planner: str, timeout_s: float) -> Iterator[float]:
    """Run one plan with ``planner`` under the policy; yields the time left of ``timeout_s``.

    A heavy plan first waits for a slot (at most ``timeout_s``) and its child
    processes are started nice-d (:func:`current_nice`, read by
    :func:`._process.run_process`); any other plan enters at once.

    Raises
    ------
    PlannerTimeoutError
        A heavy plan found no free slot within ``timeout_s``.
    """
    sched = _scheduler()
    if not sched.policy.is_heavy(planner):
        yield timeout_s
        return
    start = time.monotonic()
    if not sched.slots.acquire(timeout=timeout_s):
        raise PlannerTimeoutError(
            f"{planner}: time limit of {timeout_s:g} s reached while waiting for one of the "
            f"{sched.policy.slots} heavy-planner slot(s) ({SLOTS_ENV})",
            details={"planner": planner},
        )
    token = _NICE.set(sched.policy.nice)
    try:
        yield max(timeout_s - (time.monotonic() - start), 0.001)
    finally:
        _NICE.reset(token)
        sched.slots.release()
