"""Executions as jobs with real components (issue #9): a real ``vsl-sp serve``, real
``vsl-sp worker`` subprocesses on a real Redis (db 1 unless ``VSL_SP_TEST_REDIS_URL``).

One service and one worker serve the whole module (the primitives are taught
once, at the service's startup); each test builds its own scene. The task is
"pull in order" (orange, green, yellow), so an execution has three steps.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import signal
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest

from services.local import free_port, spawn, spawn_serve, stop, wait_for_health

pytestmark = [pytest.mark.sim, pytest.mark.slow, pytest.mark.redis]

REDIS_URL = os.environ.get("VSL_SP_TEST_REDIS_URL", "redis://127.0.0.1:6379/1")
ORDER = ("orange", "green", "yellow")
TERMINAL = {"finished", "failed", "cancelled"}
LEASE_S = 6.0
HEARTBEAT_S = 0.5


def _redis_or_skip() -> None:
    from redis import Redis
    from redis.exceptions import RedisError
    from rq import Queue

    from services.jobs.queue import RQ_QUEUE

    try:
        conn = Redis.from_url(REDIS_URL, socket_connect_timeout=1)
        conn.ping()
    except RedisError as exc:
        pytest.skip(f"no Redis at {REDIS_URL}: {exc}")
    Queue(RQ_QUEUE, connection=conn).empty()  # nothing left over from an earlier run


@dataclass
class Live:
    url: str
    tmp: Path
    env: dict[str, str]
    worker: Any
    task: str

    def client(self) -> httpx.Client:
        return httpx.Client(base_url=self.url, timeout=120)

    def start_worker(self) -> Any:
        return _spawn(["worker", "--log-level", "info"], self.env, self.tmp, "worker.log")

    def plan(self, c: httpx.Client) -> tuple[str, str]:
        """A new scene with the three cubes far, and a plan for it (three pulls)."""
        cubes = [{"color": col, "zone": "far"} for col in ("green", "yellow", "orange")]
        scene = c.post("/scenes", json={"objects": cubes, "seed": 41})  # as in test_e2e
        assert scene.status_code == 201, scene.text
        sid = scene.json()["id"]
        plan = c.post(f"/tasks/{self.task}/plans", json={"scene_id": sid})
        assert plan.status_code == 201, plan.text
        assert len(plan.json()["actions"]) == 3
        return plan.json()["id"], sid


def _teach_order(c: httpx.Client) -> str:
    task = c.post("/tasks", json={"name": "pull in order"}).json()["id"]
    cubes = [{"color": col, "zone": "far"} for col in ("yellow", "orange", "green")]
    sid = c.post("/scenes", json={"objects": cubes, "seed": 21}).json()["id"]
    ops = []
    for color in ORDER:
        move = c.post(f"/scenes/{sid}/tutor", json={"action": "pull", "object": color}).json()
        ops.append({"action": "pull", "pre_png": move["pre_png"], "post_png": move["post_png"]})
    r = c.post(f"/tasks/{task}/demonstrations", json={"operations": ops})
    assert r.status_code == 201, r.text
    return str(task)


def _spawn(args: list[str], env: dict[str, str], tmp: Path, log: str) -> Any:
    """``vsl-sp ARGS`` with ``env`` over this process's environment, output to ``tmp/log``."""
    with open(tmp / log, "ab") as out:
        return spawn(args, env={**os.environ, **env}, cwd=tmp, stdout=out)


def _serve(env: dict[str, str], tmp: Path, log: str, *args: str) -> tuple[Any, str]:
    """``vsl-sp serve`` on a free port, like :func:`_spawn`; the process and its URL."""
    with open(tmp / log, "ab") as out:
        full = {**os.environ, **env}
        return spawn_serve(["--log-level", "warning", *args], env=full, cwd=tmp, stdout=out)


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Live]:
    _redis_or_skip()
    tmp = tmp_path_factory.mktemp("jobs")
    env = {
        "VSL_SP_DATABASE_URL": f"sqlite:///{tmp / 'jobs.db'}",
        "VSL_SP_ARTIFACTS_DIR": str(tmp / "artifacts"),
        "VSL_SP_BROKER_URL": REDIS_URL,
        "VSL_SP_JOB_LEASE_S": str(LEASE_S),
        "VSL_SP_JOB_HEARTBEAT_S": str(HEARTBEAT_S),
        "VSL_SP_TEACH_DEMOS_PER_SKILL": "12",  # the primitives of test_e2e's teach()
        "VSL_SP_TEACH_SEED": "1",
        # A worker at niceness 10 yields to every other session's CPU-bound work, and
        # the machines running these tests are shared: the module's worker runs at the
        # API's priority (the priority test starts one at the default niceness).
        "VSL_SP_WORKER_NICENESS": "0",
    }
    serve, url = _serve(env, tmp, "serve.log")
    procs: list[Any] = [serve]
    try:
        if not wait_for_health(serve, url, timeout_s=180):
            pytest.fail(f"vsl-sp serve did not start:\n{(tmp / 'serve.log').read_text()}")
        with httpx.Client(base_url=url, timeout=120) as c:
            task = _teach_order(c)
        state = Live(url, tmp, env, None, task)
        state.worker = state.start_worker()
        procs.append(state.worker)
        yield state
        procs.append(state.worker)
    finally:
        for p in procs:
            if p is not None:
                stop(p)


def _events(
    c: httpx.Client, execution_id: str, last: int | None = None, stop_at: str | None = None
) -> list[dict[str, Any]]:
    """The SSE events (after ``last``) until the stream closes or one of type ``stop_at``."""
    headers = {"Last-Event-ID": str(last)} if last is not None else {}
    out: list[dict[str, Any]] = []
    with c.stream("GET", f"/executions/{execution_id}/events", headers=headers) as r:
        assert r.status_code == 200
        assert r.headers["content-type"].startswith("text/event-stream")
        event: dict[str, Any] = {}
        for line in r.iter_lines():
            if line.startswith("id: "):
                event["id"] = int(line[4:])
            elif line.startswith("event: "):
                event["event"] = line[7:]
            elif line.startswith("data: "):
                event["data"] = json.loads(line[6:])
            elif line == "" and "id" in event:
                out.append(event)
                if event["event"] == stop_at:
                    return out
                event = {}
    return out


def _threads(pid: int) -> list[tuple[str, int, int]]:
    """``(name, niceness, scheduling policy)`` of every thread of process ``pid`` (Linux)."""
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        with contextlib.suppress(FileNotFoundError):  # a thread that just ended
            stat = Path(f"/proc/{pid}/task/{tid}/stat").read_text()
            name, fields = stat[stat.find("(") + 1 : stat.rfind(")")], stat[stat.rfind(")") + 2 :]
            rest = fields.split()
            out.append((name, int(rest[16]), int(rest[38])))  # stat fields 19 and 41
    return out


def _autogroup_nice(pid: int) -> int | None:
    """The niceness of process ``pid``'s autogroup (None: autogroups off here)."""
    from services.jobs.priority import autogroup_niceness

    return autogroup_niceness(Path(f"/proc/{pid}/autogroup"))


def _children(pid: int) -> list[int]:
    """Process ids of ``pid``'s children (Linux)."""
    kids: list[int] = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        with contextlib.suppress(FileNotFoundError):
            kids += [int(k) for k in Path(f"/proc/{pid}/task/{tid}/children").read_text().split()]
    return kids


def _wait_status(c: httpx.Client, execution_id: str, timeout_s: float) -> dict[str, Any]:
    body: dict[str, Any] = c.get(f"/executions/{execution_id}", params={"wait": timeout_s}).json()
    return body


def test_async_execution_streams_its_events_to_the_end(live: Live) -> None:
    """202 + Location; the SSE stream (resumed once with Last-Event-ID) matches the report."""
    with live.client() as c:
        plan, scene = live.plan(c)
        r = c.post(f"/plans/{plan}/executions", json={"scene_id": scene})
        assert r.status_code == 202, r.text
        body = r.json()
        assert body["status"] == "queued"
        assert r.headers["location"] == f"/executions/{body['id']}" == body["links"]["self"]
        eid = body["id"]
        first = _events(c, eid, stop_at="step_started")  # then the client goes away
        rest = _events(c, eid, last=first[-1]["id"])
        events = first + rest
        report = c.get(f"/executions/{eid}").json()
    assert [e["id"] for e in events] == list(range(1, len(events) + 1))
    kinds = [e["event"] for e in events]
    assert kinds[:2] == ["queued", "started"]
    assert kinds[-1] == "finished" and kinds.count("finished") == 1
    assert report["status"] == ("succeeded" if report["success"] else "failed")
    assert events[-1]["data"]["success"] is report["success"] is True, report["message"]
    finished = [e["data"]["step"] for e in events if e["event"] == "step_finished"]
    assert finished == report["steps"]
    started = [e["data"] for e in events if e["event"] == "step_started"]
    assert [(s["action"], s["objects"]) for s in started] == [
        (s["action"], s["objects"]) for s in report["steps"]
    ]
    crossed = [e["data"]["object"] for e in events if e["event"] == "crossed"]
    assert crossed == report["crossing_order_objects"]
    subs = [e["data"]["name"] for e in events if e["event"] == "sub_action"]
    assert subs[:3] == ["reach_after", "move_backward", "retreat"]
    assert kinds.count("perceived") == 1 + sum(s["attempts"] for s in report["steps"])
    assert report["progress"]["steps_done"] == len(report["steps"]) == 3
    assert report["progress"]["motion_s"] > 0


def test_a_finished_stream_replays_and_closes_and_resumes(live: Live) -> None:
    with live.client() as c:
        plan, scene = live.plan(c)
        done = c.post(f"/plans/{plan}/executions?wait=300", json={"scene_id": scene}).json()
        assert done["status"] in ("succeeded", "failed")
        t0 = time.monotonic()
        everything = _events(c, done["id"])
        assert time.monotonic() - t0 < 5  # replayed from storage, then closed
        tail = _events(c, done["id"], last=4)
        assert tail == everything[4:]
        assert _events(c, done["id"], last=everything[-1]["id"]) == []
        bad = c.get(f"/executions/{done['id']}/events", headers={"Last-Event-ID": "x"})
        assert bad.status_code == 422


def test_wait_returns_the_finished_report_and_the_video_decodes(live: Live) -> None:
    import av

    with live.client() as c:
        plan, scene = live.plan(c)
        r = c.post(
            f"/plans/{plan}/executions", json={"scene_id": scene}, headers={"Prefer": "wait=300"}
        )
        assert r.status_code == 201, r.text
        assert r.headers["preference-applied"] == "wait=300"
        report = r.json()
        assert report["status"] == "succeeded", report
        assert report["success"] is True and len(report["steps"]) == 3
        assert report["crossing_order"] == list(ORDER)
        video = report["video"]
        assert video["format"] == "mp4" and video["codec"] == "h264"
        v = c.get(report["links"]["video"])
        assert v.status_code == 200 and v.headers["content-type"] == "video/mp4"
        path = live.tmp / "video.mp4"
        path.write_bytes(v.content)
        pre = c.get(report["keyframes"][0]["pre"])
        post = c.get(report["keyframes"][0]["post"])
        assert pre.status_code == post.status_code == 200
        assert pre.headers["content-type"] == "image/png" and pre.content != post.content
    with av.open(str(path)) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(frames) == video["frames"] >= 10 * report["motion_s"] * 0.5
    assert frames[0].shape == (video["height"], video["width"], 3) == (240, 320, 3)
    diffs = [float(np.abs(b.astype(int) - a).mean()) for a, b in itertools.pairwise(frames)]
    moving = sum(d > 0.05 for d in diffs) / len(diffs)
    assert moving > 0.8, moving  # the arm moves between most consecutive frames
    assert max(diffs) > 1.0


def test_cancel_stops_the_arm_and_stores_the_state(live: Live) -> None:
    with live.client() as c:
        plan, scene = live.plan(c)
        body = {"scene_id": scene, "record_video": False}  # and recording is off
        eid = c.post(f"/plans/{plan}/executions", json=body).json()["id"]
        seen = _events(c, eid, stop_at="step_finished")  # step 0 done: orange pulled
        _events(c, eid, last=seen[-1]["id"], stop_at="sub_action")  # the arm moves again
        t0 = time.monotonic()
        r = c.post(f"/executions/{eid}/cancel")
        assert r.status_code == 202, r.text
        body = _wait_status(c, eid, 30)
        took = time.monotonic() - t0
        assert body["status"] == "cancelled", body
        assert took < 5, took
        events = _events(c, eid)
        assert events[-1]["event"] == "cancelled"
        assert events[-1]["data"]["step"] == 1
        assert body["success"] is False and len(body["steps"]) == 1
        assert "cancelled by request at step 1" in body["message"]
        motion = body["progress"]["motion_s"]
        time.sleep(1.0)
        again = c.get(f"/executions/{eid}").json()
        assert again["progress"] == body["progress"] and again["progress"]["motion_s"] == motion
        assert len(_events(c, eid)) == len(events)  # nothing happens after the cancel
        zones = {o["color"]: o["zone"] for o in c.get(f"/scenes/{scene}").json()["objects"]}
        assert zones["orange"] == "near" and zones["yellow"] == "far", zones
        assert body["video"] is None and body["keyframes"] == []
        assert c.get(f"/executions/{eid}/video").status_code == 404
        conflict = c.post(f"/executions/{eid}/cancel")
        assert conflict.status_code == 409 and conflict.json()["error"] == "conflict"
        # the scene is free again, and starts from the stored state
        plan2 = c.post(f"/tasks/{live.task}/plans", json={"scene_id": scene}).json()
        assert plan2["actions"][0]["objects"] != ["b_orange"]


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads Linux's /proc")
def test_every_thread_of_a_running_worker_is_batch_work_and_so_is_its_autogroup(
    live: Live,
) -> None:
    """While a worker at the default niceness (10) runs an execution (simulator, video
    recorder, renderers, lease, Redis), every thread of it is that nice or nicer under
    ``SCHED_BATCH``; and, as it leads its session (``spawn`` starts it in one of its
    own), its autogroup is as nice, so that its threads' niceness counts against the
    API's session at all. The module's worker is replaced by such a worker meanwhile."""
    stop(live.worker)
    env = {**live.env, "VSL_SP_WORKER_NICENESS": "10"}
    niced = _spawn(["worker", "--log-level", "info"], env, live.tmp, "niced-worker.log")
    try:
        with live.client() as c:
            plan, scene = live.plan(c)
            eid = c.post(f"/plans/{plan}/executions", json={"scene_id": scene}).json()["id"]
            _events(c, eid, stop_at="sub_action")  # the arm moves: every thread is up
            threads = _threads(niced.pid)
            group = _autogroup_nice(niced.pid)
            assert c.post(f"/executions/{eid}/cancel").status_code == 202
            assert _wait_status(c, eid, 100)["status"] == "cancelled"
    finally:
        stop(niced)
        live.worker = live.start_worker()
    assert len(threads) >= 3, threads  # main, lease, recorder at least
    assert [t for t in threads if t[1] < 10 or t[2] != os.SCHED_BATCH] == [], threads
    if group is not None:  # autogroups on (most Linux machines outside CPU cgroups)
        assert group >= 10, group

def test_kill_9_of_the_worker_fails_the_job_within_the_lease(live: Live) -> None:
    with live.client() as c:
        plan, scene = live.plan(c)
        eid = c.post(f"/plans/{plan}/executions", json={"scene_id": scene}).json()["id"]
        _events(c, eid, stop_at="sub_action")
        os.kill(live.worker.pid, signal.SIGKILL)
        live.worker.wait()
        t0 = time.monotonic()
        body = _wait_status(c, eid, LEASE_S + 10)
        took = time.monotonic() - t0
        assert body["status"] == "failed", body
        assert "stopped renewing its lease" in body["error"]
        assert took <= LEASE_S + 2 * HEARTBEAT_S + 1.0, took
        assert _events(c, eid)[-1]["event"] == "failed"
        zones = {o["color"]: o["zone"] for o in c.get(f"/scenes/{scene}").json()["objects"]}
        assert set(zones.values()) == {"far"}  # the stored state from before the execution
    live.worker = live.start_worker()
    with live.client() as c:  # a fresh worker takes the next job
        done = c.post(f"/plans/{plan}/executions?wait=300", json={"scene_id": scene}).json()
        assert done["status"] == "succeeded", done


def test_a_worker_that_cannot_reach_the_broker_keeps_trying(live: Live) -> None:
    env = {**live.env, "VSL_SP_BROKER_URL": f"redis://127.0.0.1:{free_port()}/1"}
    log = live.tmp / "lonely-worker.log"
    proc = _spawn(["worker"], env, live.tmp, log.name)
    try:
        deadline = time.monotonic() + 60
        while "cannot be reached" not in log.read_text() and time.monotonic() < deadline:
            assert proc.poll() is None, log.read_text()
            time.sleep(0.5)
        assert log.read_text().count("cannot be reached") >= 1
        time.sleep(3.0)
        assert proc.poll() is None, log.read_text()  # still trying, not exited
        assert log.read_text().count("cannot be reached") >= 2
        with live.client() as c:
            assert c.get("/health").status_code == 200
    finally:
        stop(proc)


def test_embedded_worker_with_no_broker(live: Live) -> None:
    """``vsl-sp serve`` with no broker runs the job in a worker process of its own."""
    env = {k: v for k, v in live.env.items() if k != "VSL_SP_BROKER_URL"}
    env["VSL_SP_BROKER_URL"] = ""
    env["VSL_SP_WORKER_NICENESS"] = "10"  # the default (the pool shares the API's autogroup)
    serve, url = _serve(env, live.tmp, "e.log", "--no-teach")
    try:
        assert wait_for_health(serve, url, timeout_s=120), (live.tmp / "e.log").read_text()
        with httpx.Client(base_url=url, timeout=300) as c:
            assert c.get("/health").json()["queue"]["kind"] == "local"
            plan, scene = live.plan(c)
            r = c.post(f"/plans/{plan}/executions?wait=300", json={"scene_id": scene})
            assert r.status_code == 201, r.text
            assert r.json()["status"] == "succeeded"
            assert r.json()["started_at"] is not None
            if Path("/proc/self/task").is_dir():  # Linux: the pool's priority
                pool = [
                    k
                    for k in _children(serve.pid)
                    if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()
                ]
                assert pool
                for k in pool:
                    assert [t for t in _threads(k) if t[1] < 10 or t[2] != os.SCHED_BATCH] == []
                # A pool process does not lead its session: it shares the API's
                # autogroup, which it must leave alone (else the API is made nicer too).
                assert _autogroup_nice(serve.pid) in (None, 0)
    finally:
        stop(serve)
