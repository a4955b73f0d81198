"""The planner scheduling policy: heavy plans wait for a slot and run nice-d; quick ones never wait.

Behaviour only (who waits, at which priority a child runs); the latency it buys is
measured by ``bench/planning.py --parallel``.
"""

from __future__ import annotations

import doctest
import os
import threading
import time

import pytest

from vsl_sp.errors import InvalidInputError
from vsl_sp.planning import (
    ExternalPlanner,
    PlanStatus,
    SchedulingPolicy,
    build_task,
    plan,
    policy_from_env,
    scheduling_policy,
    set_scheduling_policy,
)
from vsl_sp.planning.planners import _schedule
from vsl_sp.planning.planners._schedule import default_slots
from vsl_sp.symbols import TaskGoal, TaskModel, Zone

PLAN = "printf '(pull b_orange)\\n(pull b_green)\\n'"
FILES = ("sh", "{domain}", "{problem}")


@pytest.fixture(autouse=True)
def _restore_policy():
    yield
    set_scheduling_policy(None)


@pytest.fixture
def task(models, scene):
    s = scene({"orange": Zone.FAR, "green": Zone.FAR})
    return build_task(models, s, TaskModel("all near", TaskGoal(all_objects=Zone.NEAR)))


def _external(name: str, script: str) -> ExternalPlanner:
    return ExternalPlanner(name, ("/bin/sh", "-c", script, *FILES), timeout_s=30)


def test_policy_from_the_environment():
    auto = policy_from_env({})
    assert auto.heavy is None and auto.slots == default_slots() >= 1 and auto.nice == 10
    for name in ("fast-downward-opt", "up:fast-downward-opt", "pyperplan-opt"):
        assert auto.is_heavy(name), name
    for name in ("fast-downward", "up:fast-downward", "pyperplan", "tamer", "lama", "vsl"):
        assert not auto.is_heavy(name), name
    listed = policy_from_env(
        {"VSL_SP_HEAVY_PLANNERS": "lama, up:tamer", "VSL_SP_HEAVY_PLANNER_SLOTS": "3",
         "VSL_SP_HEAVY_PLANNER_NICE": "5"}
    )
    assert (listed.slots, listed.nice) == (3, 5)
    assert listed.is_heavy("lama") and listed.is_heavy("tamer") and listed.is_heavy("up:tamer")
    assert not listed.is_heavy("fast-downward-opt")
    assert not policy_from_env({"VSL_SP_HEAVY_PLANNERS": "none"}).is_heavy("fast-downward-opt")
    for env in ({"VSL_SP_HEAVY_PLANNER_SLOTS": "0"}, {"VSL_SP_HEAVY_PLANNER_SLOTS": "two"},
                {"VSL_SP_HEAVY_PLANNER_NICE": "20"}, {"VSL_SP_HEAVY_PLANNER_NICE": "-1"}):
        with pytest.raises(InvalidInputError, match=r"VSL_SP_HEAVY_PLANNER|slots|niceness"):
            policy_from_env(env)
    set_scheduling_policy(listed)
    assert scheduling_policy() is listed


def test_children_of_heavy_plans_run_nice_and_quick_ones_do_not(task, tmp_path):
    set_scheduling_policy(SchedulingPolicy(heavy=frozenset({"heavy"}), slots=1, nice=7))
    base = os.nice(0)
    seen = {}
    for name in ("heavy", "quick"):
        out = tmp_path / f"{name}.nice"
        ext = _external(name, f"nice > {out}; {PLAN}")
        result = plan(task, name, external={name: ext})
        assert result.status is PlanStatus.SOLVED, result.message
        seen[name] = int(out.read_text())
    assert seen == {"heavy": min(base + 7, 19), "quick": base}


def test_a_heavy_plan_waits_for_a_slot_and_a_quick_one_never_does(task, tmp_path):
    set_scheduling_policy(
        SchedulingPolicy(heavy=frozenset({"blocker", "heavy"}), slots=1, nice=0)
    )
    ready, release = tmp_path / "ready", tmp_path / "release"
    blocker = _external(
        "blocker", f"touch {ready}; while [ ! -e {release} ]; do sleep 0.02; done; {PLAN}"
    )
    registry = {
        "blocker": blocker,
        "heavy": _external("heavy", PLAN),
        "quick": _external("quick", PLAN),
    }
    results = {}
    holder = threading.Thread(
        target=lambda: results.update(blocker=plan(task, "blocker", 60, external=registry))
    )
    holder.start()
    try:
        deadline = time.monotonic() + 30
        while not ready.exists():
            assert time.monotonic() < deadline, "the blocking planner never started"
            time.sleep(0.02)
        # The one heavy slot is taken: another heavy plan runs out of time waiting ...
        waited = plan(task, "heavy", 0.5, external=registry)
        assert waited.status is PlanStatus.TIMEOUT
        assert "heavy-planner slot" in waited.message
        # ... while quick plans (external and the default planner) go straight through.
        assert plan(task, "quick", 30, external=registry).status is PlanStatus.SOLVED
        assert plan(task).status is PlanStatus.SOLVED
        assert holder.is_alive()
    finally:
        release.touch()
        holder.join(60)
    assert results["blocker"].status is PlanStatus.SOLVED
    # The slot is free again.
    assert plan(task, "heavy", 30, external=registry).status is PlanStatus.SOLVED


def test_doctests() -> None:
    result = doctest.testmod(_schedule)
    assert result.attempted > 0
    assert result.failed == 0
