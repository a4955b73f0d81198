"""The job model in one process: status changes, the reaper, the event stream, the
request checks, an unreachable broker (issue #9). The real worker, Redis and
``vsl-sp serve`` are exercised in ``test_jobs_live.py``."""

from __future__ import annotations

import threading
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker

from services.app import create_app
from services.db import make_engine, make_session_factory, new_id, upgrade
from services.db.models import ExecutionRow, PlanRow, TaskRow, utcnow
from services.errors import ConflictError
from services.jobs import store as jobs
from services.jobs.model import EventType, JobStatus
from services.jobs.queue import Reaper
from services.jobs.service import parse_wait
from services.settings import Settings
from services.store import row_counts
from vsl_sp.errors import InvalidInputError


def _plan(db: Session) -> str:
    """A stored task and a plan of it (no simulator involved); flushed, not committed."""
    task = TaskRow(name="t")
    db.add(task)
    db.flush()
    plan = PlanRow(
        task_id=task.id,
        planner="fast-downward",
        use_order=False,
        valid=True,
        actions=[],
        state={},
        timings={},
        domain_pddl="",
        problem_pddl="",
        plan_text="",
    )
    db.add(plan)
    db.flush()
    return plan.id


def _job(app: FastAPI, status: JobStatus = JobStatus.QUEUED, scene: str | None = None) -> str:
    """A stored plan and an execution job of it (each in a scene of its own by default)."""
    with app.state.session_factory() as db:
        plan_id = _plan(db)
        row = jobs.add_job(db, plan_id, scene or new_id(), camera="overhead", record_video=False)
        if status is not JobStatus.QUEUED:
            assert jobs.claim(db, row.id, "w1")
        db.commit()
        return row.id


def _status(app: FastAPI, execution_id: str) -> ExecutionRow:
    with app.state.session_factory() as db:
        row = db.get(ExecutionRow, execution_id)
        assert row is not None
        return row


def test_status_changes_are_compare_and_set(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    eid = _job(app)
    with app.state.session_factory() as db:
        assert jobs.claim(db, eid, "w1")
        assert not jobs.claim(db, eid, "w2")  # a second worker gets nothing
        assert jobs.heartbeat(db, eid, "w2") is None  # not its job
        assert jobs.heartbeat(db, eid, "w1") is False
        assert jobs.request_cancel(db, eid)
        assert jobs.heartbeat(db, eid, "w1") is True  # the worker learns of the cancel
        ok = jobs.finish(
            db, eid, JobStatus.CANCELLED, event=EventType.CANCELLED, data={}, worker="w2"
        )
        assert not ok
        ok = jobs.finish(
            db, eid, JobStatus.CANCELLED, event=EventType.CANCELLED, data={}, worker="w1"
        )
        assert ok
        ok = jobs.finish(db, eid, JobStatus.FAILED, event=EventType.FAILED, data={}, worker="w1")
        assert not ok  # ended once, never twice
        db.commit()
        kinds = [e.type for e in jobs.events_after(db, eid)]
    assert kinds == ["queued", "cancelled"]
    assert _status(app, eid).status == "cancelled"


def test_the_reaper_fails_running_jobs_whose_lease_expired(make: Callable[..., Settings]) -> None:
    settings = make(job_lease_s=5.0, job_heartbeat_s=1.0)
    with TestClient(create_app(settings)) as c:
        app = c.app
        assert isinstance(app, FastAPI)
        stale, fresh = _job(app, JobStatus.RUNNING), _job(app, JobStatus.RUNNING)
        with app.state.session_factory() as db:
            row = db.get(ExecutionRow, stale)
            assert row is not None
            row.heartbeat_at = utcnow() - timedelta(seconds=6)
            db.commit()
        assert Reaper(settings, app.state.session_factory).reap() == [stale]
        assert Reaper(settings, app.state.session_factory).reap() == []
        body = c.get(f"/executions/{stale}").json()
        assert body["status"] == "failed"
        assert "stopped renewing its lease for 5 s" in body["error"]
        assert c.get(f"/executions/{fresh}").json()["status"] == "running"
        events = c.get(f"/executions/{stale}/events").text
        assert "event: failed" in events.splitlines()[-3]


def test_a_queued_execution_is_cancelled_at_once_and_a_finished_one_is_409(
    client: TestClient,
) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    eid = _job(app)
    r = client.post(f"/executions/{eid}/cancel")
    assert r.status_code == 202, r.text
    assert r.json()["status"] == "cancelled"
    again = client.post(f"/executions/{eid}/cancel")
    assert again.status_code == 409
    assert again.json()["error"] == "conflict"
    assert client.post(f"/executions/{'f' * 32}/cancel").status_code == 404
    with app.state.session_factory() as db:
        assert not jobs.claim(db, eid, "late-worker")  # a worker that takes it later skips it


def test_the_stream_replays_stored_events_and_resumes(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    eid = _job(app, JobStatus.RUNNING)
    with app.state.session_factory() as db:
        jobs.append_event(db, eid, EventType.STARTED, {"worker": "w1"})
        jobs.append_event(db, eid, EventType.STEP_STARTED, {"index": 0})
        jobs.finish(db, eid, JobStatus.FAILED, event=EventType.FAILED, data={"reason": "x"})
        db.commit()
    r = client.get(f"/executions/{eid}/events")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/event-stream")
    ids = [int(line[4:]) for line in r.text.splitlines() if line.startswith("id: ")]
    kinds = [line[7:] for line in r.text.splitlines() if line.startswith("event: ")]
    assert ids == [1, 2, 3, 4]
    assert kinds == ["queued", "started", "step_started", "failed"]
    resumed = client.get(f"/executions/{eid}/events", headers={"Last-Event-ID": "2"}).text
    assert [line[4:] for line in resumed.splitlines() if line.startswith("id: ")] == ["3", "4"]
    assert client.get(f"/executions/{eid}/events?after=3").text.count("id: ") == 1
    assert (
        client.get(f"/executions/{eid}/events", headers={"Last-Event-ID": "-1"}).status_code == 422
    )
    assert client.get(f"/executions/{'a' * 32}/events").status_code == 404


def test_the_video_of_a_job_without_one_is_404_and_409_while_it_runs(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    running = _job(app, JobStatus.RUNNING)
    assert client.get(f"/executions/{running}/video").status_code == 409
    with app.state.session_factory() as db:
        jobs.finish(db, running, JobStatus.FAILED, event=EventType.FAILED, data={})
        db.commit()
    r = client.get(f"/executions/{running}/video")
    assert r.status_code == 404 and "recording was off" in r.json()["detail"]
    assert client.get(f"/executions/{running}/keyframes/0/pre.png").status_code == 404
    assert client.get(f"/executions/{running}/keyframes/0/side.png").status_code == 422


@pytest.mark.parametrize("wait", ["-1", "abc", "nan", "1e9"])
def test_a_bad_wait_is_422(client: TestClient, wait: str) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    eid = _job(app)
    r = client.get(f"/executions/{eid}", params={"wait": wait})
    assert r.status_code == 422, r.text
    r = client.get(f"/executions/{eid}", headers={"Prefer": f"wait={wait}"})
    assert r.status_code == 422, r.text


def test_wait_parsing() -> None:
    assert parse_wait("0", None, 10) == 0.0
    assert parse_wait(None, "handling=lenient; wait=3", 10) == 3.0
    assert parse_wait("1", "wait=9", 10) == 1.0  # the query wins
    assert parse_wait(None, "respond-async", 10) is None
    with pytest.raises(InvalidInputError, match="from 0 to 10"):
        parse_wait("11", None, 10)


def test_a_get_with_wait_returns_when_the_job_ends_or_the_time_is_up(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    eid = _job(app)
    r = client.get(f"/executions/{eid}", params={"wait": "0.3"})
    assert r.status_code == 200 and r.json()["status"] == "queued"
    r = client.get(f"/executions/{eid}", headers={"Prefer": "wait=0.2"})
    assert r.headers["preference-applied"] == "wait=0.2"


@pytest.mark.sim
def test_an_unreachable_broker_is_409_and_stores_nothing(make: Callable[..., Settings]) -> None:
    """The API stays up; starting an execution says the queue is unreachable."""
    from services.local import free_port

    settings = make(broker_url=f"redis://127.0.0.1:{free_port()}/1")
    app = create_app(settings)
    with TestClient(app) as c:
        assert c.get("/health").status_code == 200
        eid = _job(app)  # a plan to execute
        with app.state.session_factory() as db:
            plan_id = db.get(ExecutionRow, eid).plan_id  # type: ignore[union-attr]
            jobs.delete_job(db, eid)
            db.commit()
        scene = c.post("/scenes", json={"objects": [{"color": "red", "zone": "far"}], "seed": 1})
        assert scene.status_code == 201
        sid = scene.json()["id"]
        for name in ("reach_before", "move_forward", "reach_after", "move_backward"):
            trajectory = [[0.2 + 0.001 * k, -0.1, 0.1] for k in range(50)]
            r = c.post(
                f"/skills/{name}/demonstrations", json={"dt": 0.01, "trajectories": [trajectory]}
            )
            assert r.status_code == 201, r.text
        with app.state.session_factory() as db:
            before = row_counts(db)
        r = c.post(f"/plans/{plan_id}/executions", json={"scene_id": sid})
        assert r.status_code == 409, r.text
        assert r.json()["error"] == "queue_unavailable"
        assert r.headers["retry-after"] == "5"
        with app.state.session_factory() as db:
            assert row_counts(db) == before


# ------------------------------------------------------- one active execution per scene
def _race_two_starts(sessions: sessionmaker[Session], monkeypatch: pytest.MonkeyPatch) -> None:
    """Two threads start an execution on one scene, both after looking and seeing none."""
    with sessions() as db:
        plan_id = _plan(db)
        db.commit()
    scene = new_id()
    barrier = threading.Barrier(2, timeout=30)
    looked = threading.local()
    look = jobs.active_on_scene

    def look_then_wait(db: Session, scene_id: str) -> ExecutionRow | None:
        found = look(db, scene_id)
        if not getattr(looked, "once", False):  # both threads saw the scene free
            looked.once = True
            barrier.wait()
        return found

    monkeypatch.setattr(jobs, "active_on_scene", look_then_wait)
    started: list[str] = []
    refused: list[ConflictError] = []

    def start() -> None:
        with sessions() as db:
            try:
                row = jobs.add_job(db, plan_id, scene, camera="overhead", record_video=False)
                db.commit()
                started.append(row.id)
            except ConflictError as exc:
                refused.append(exc)

    threads = [threading.Thread(target=start) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(started) == 1 and len(refused) == 1, (started, refused)
    assert refused[0].details == {"execution_id": started[0], "status": "queued"}
    monkeypatch.setattr(jobs, "active_on_scene", look)
    with sessions() as db:
        active = db.query(ExecutionRow).filter(ExecutionRow.scene_id == scene).all()
        assert [r.id for r in active] == started
        # once it has ended, the scene takes the next execution
        assert jobs.finish(
            db,
            started[0],
            JobStatus.CANCELLED,
            event=EventType.CANCELLED,
            data={},
            from_status=jobs.ACTIVE,
        )
        jobs.add_job(db, plan_id, scene, camera="overhead", record_video=False)
        db.commit()


def test_two_racing_starts_on_one_scene_queue_one_sqlite(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'race.db'}")
    try:
        upgrade(engine)
        _race_two_starts(make_session_factory(engine), monkeypatch)
    finally:
        engine.dispose()


@pytest.mark.postgres
def test_two_racing_starts_on_one_scene_queue_one_postgres(
    pg_url: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    engine = make_engine(pg_url)
    try:
        upgrade(engine)
        _race_two_starts(make_session_factory(engine), monkeypatch)
    finally:
        engine.dispose()


def test_a_start_on_a_busy_scene_is_409_naming_the_execution(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    scene = new_id()
    eid = _job(app, JobStatus.RUNNING, scene=scene)
    with app.state.session_factory() as db:
        plan_id = db.get(ExecutionRow, eid).plan_id  # type: ignore[union-attr]
        with pytest.raises(ConflictError, match=f"execution running \\({eid}\\)"):
            jobs.add_job(db, plan_id, scene, camera="overhead", record_video=False)


def test_the_list_of_executions_carries_each_jobs_stored_status(client: TestClient) -> None:
    app = client.app
    assert isinstance(app, FastAPI)
    queued, running = _job(app), _job(app, JobStatus.RUNNING)
    with app.state.session_factory() as db:
        jobs.finish(db, running, JobStatus.FAILED, event=EventType.FAILED, data={})
        db.commit()
    listed = {e["id"]: e for e in client.get("/executions").json()}
    assert listed[queued]["status"] == "queued" and listed[queued]["success"] is None
    assert listed[running]["status"] == "failed" and listed[running]["success"] is False


def test_health_answers_from_the_last_database_check(client: TestClient) -> None:
    """/health reads the probe the reaper refreshes; a database that does not answer: degraded."""
    from services.local import free_port

    app = client.app
    assert isinstance(app, FastAPI)
    probe = app.state.db_probe
    assert client.get("/health").json()["database"] == "sqlite"
    good = probe.engine
    probe.engine = make_engine(f"postgresql+psycopg2://nobody@127.0.0.1:{free_port()}/none")
    try:
        assert probe.check() is False  # a real connection refused
        r = client.get("/health")
        assert r.status_code == 200, r.text  # no 5xx; the body says it
        assert r.json()["status"] == "degraded"
        assert "OperationalError" in r.json()["database_error"]
    finally:
        probe.engine.dispose()
        probe.engine = good
    assert probe.check() is True
    assert client.get("/health").json()["status"] == "ok"


def test_pushed_events_are_used_only_when_they_continue_the_stream() -> None:
    """A notification's events skip the database read only without a gap; a datagram
    without the hub's key (another local process) is dropped."""
    import asyncio

    from services.jobs.notify import EventHub, UdpNotifier, decode, encode

    async def run() -> None:
        hub = EventHub()
        await hub.start()
        assert hub.address is not None
        try:
            with hub.waiter("e1") as w:
                hub.wake("e1", [{"seq": 3, "type": "x"}, {"seq": 2, "type": "x"}])
                assert [e["seq"] for e in w.take(1) or []] == [2, 3]  # reordered: sorted
                hub.wake("e1", [{"seq": 2, "type": "x"}, {"seq": 4, "type": "x"}])
                assert w.take(1) is None  # a gap (3 is missing): read the database
                hub.wake("e1", [{"seq": 1, "type": "x"}])
                assert w.take(1) is None  # only what was sent already
                w.clear()
                UdpNotifier(hub.address).notify("e1", [{"seq": 2, "type": "sub_action"}])
                assert await w.wait(5.0)
                assert [e["type"] for e in w.take(1) or []] == ["sub_action"]
                w.clear()
                forged = UdpNotifier((hub.address[0], hub.address[1], "not-the-key"))
                forged.notify("e1", [{"seq": 2, "type": "forged"}])
                assert not await w.wait(0.3)
        finally:
            await hub.stop()

    asyncio.run(run())
    assert decode(encode("e2", [{"seq": 1}], "k"), "k") == ("e2", [{"seq": 1}])
    assert decode(encode("e2", [{"seq": 1}], "k"), "other") == ("", [])
    assert decode(b"not json") == ("", [])


_LOWER = """
import json, os, sys, threading
from pathlib import Path
from typing import Any
from services.jobs.priority import autogroup_niceness, lower_priority
early = threading.Event()
t = threading.Thread(target=early.wait, daemon=True)  # started before: keeps nice 0 unless set
t.start()
lower_priority(10)
def thread(tid):
    stat = Path(f"/proc/self/task/{tid}/stat").read_text()
    rest = stat[stat.rfind(")") + 2 :].split()
    return [int(rest[16]), int(rest[38])]
print(json.dumps({
    "threads": [thread(tid) for tid in os.listdir("/proc/self/task")],
    "autogroup": autogroup_niceness(),
}))
"""


def _lowered(new_session: bool) -> dict[str, Any]:
    import json
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", _LOWER],
        capture_output=True,
        text=True,
        check=True,
        start_new_session=new_session,
        timeout=120,
    )
    result: dict[str, Any] = json.loads(out.stdout)
    return result


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads Linux's /proc")
def test_a_worker_leading_its_session_lowers_every_thread_and_its_autogroup() -> None:
    """Niceness 10 and SCHED_BATCH on every thread, those started before included; and the
    autogroup's niceness, without which the threads' niceness counts only inside the
    worker's own session (not against the API's)."""
    import os

    from services.jobs.priority import autogroup_niceness

    got = _lowered(new_session=True)
    assert len(got["threads"]) >= 2  # the test's own and any the imports started
    assert got["threads"] == [[10, os.SCHED_BATCH]] * len(got["threads"])
    if autogroup_niceness() is not None:  # autogroups on
        assert got["autogroup"] == 10


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads Linux's /proc")
def test_a_worker_in_someone_elses_session_leaves_the_shared_autogroup_alone() -> None:
    """An embedded pool process (or a worker started from a shell) shares its autogroup
    with the process that started it: making the group nicer would slow that one too."""
    from services.jobs.priority import autogroup_niceness

    before = autogroup_niceness()
    got = _lowered(new_session=False)
    assert got["autogroup"] == before == autogroup_niceness()
