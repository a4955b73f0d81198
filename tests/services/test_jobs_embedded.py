"""Executions on the embedded worker pool (no broker), with the real simulator (issue #9):
the WebP fallback when no H.264 encoder is offered, and a pool process killed mid-run.

The task is one pull of the orange cube, so an execution has one step; each
test has its own app (``local_workers=1``, the spawned pool of ``vsl-sp serve``).
"""

from __future__ import annotations

import io
import itertools
import os
import signal
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from services.app import create_app
from services.settings import Settings
from tests.services.helpers import demonstrate, new_scene, new_task, teach

pytestmark = [pytest.mark.sim, pytest.mark.slow]

CUBES = [{"color": "orange", "zone": "far"}, {"color": "green", "zone": "near"}]
LEASE_S = 4.0
HEARTBEAT_S = 0.5


@pytest.fixture
def run(make: Callable[..., Settings]) -> Iterator[Callable[..., TestClient]]:
    """Start an app with the given setting overrides (closed at the end)."""
    opened: list[TestClient] = []

    def _run(**overrides: Any) -> TestClient:
        settings = make(
            local_workers=1, job_lease_s=LEASE_S, job_heartbeat_s=HEARTBEAT_S, **overrides
        )
        c = TestClient(create_app(settings), raise_server_exceptions=False)
        c.__enter__()
        opened.append(c)
        return c

    yield _run
    for c in opened:
        c.__exit__(None, None, None)


def _plan(client: TestClient) -> tuple[str, str]:
    """Skills, a one-pull task, a new scene and its plan."""
    teach(client)
    task = new_task(client, "pull orange")
    demonstrate(client, task, CUBES, [("orange", "pull")], seed=61)
    scene = new_scene(client, CUBES, seed=62)
    plan = client.post(f"/tasks/{task}/plans", json={"scene_id": scene})
    assert plan.status_code == 201, plan.text
    return str(plan.json()["id"]), scene


def test_without_an_h264_encoder_the_video_is_an_animated_webp(
    run: Callable[..., TestClient],
) -> None:
    from PIL import Image, ImageSequence

    # no encoder of that name exists in PyAV's FFmpeg: the recorder takes the fallback
    client = run(video_codecs=["no-such-h264-encoder"])
    plan, scene = _plan(client)
    r = client.post(f"/plans/{plan}/executions?wait=300", json={"scene_id": scene})
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["status"] == "succeeded", body
    video = body["video"]
    assert (video["format"], video["codec"], video["media_type"]) == ("webp", "webp", "image/webp")
    got = client.get(f"/executions/{body['id']}/video")
    assert got.status_code == 200
    assert got.headers["content-type"] == "image/webp"
    image = Image.open(io.BytesIO(got.content))
    assert image.format == "WEBP" and getattr(image, "is_animated", False)
    assert image.n_frames == video["frames"] >= 10
    frames = [np.asarray(f.convert("RGB"), dtype=np.int16) for f in ImageSequence.Iterator(image)]
    assert frames[0].shape == (video["height"], video["width"], 3)
    moving = sum(float(np.abs(a - b).mean()) > 0.1 for a, b in itertools.pairwise(frames))
    assert moving >= len(frames) // 4, moving  # the arm moves: consecutive frames differ


def _wait_for(
    client: TestClient, eid: str, done: Callable[[dict[str, Any]], bool], s: float
) -> dict[str, Any]:
    deadline = time.monotonic() + s
    while time.monotonic() < deadline:
        body: dict[str, Any] = client.get(f"/executions/{eid}").json()
        if done(body):
            return body
        time.sleep(0.05)
    raise AssertionError(f"execution {eid}: {client.get(f'/executions/{eid}').json()}")


def test_a_killed_embedded_worker_fails_its_job_and_the_next_one_runs(
    run: Callable[..., TestClient],
) -> None:
    client = run()
    plan, scene = _plan(client)
    before = client.get(f"/scenes/{scene}").json()["objects"]
    r = client.post(f"/plans/{plan}/executions", json={"scene_id": scene})
    assert r.status_code == 202, r.text
    eid = r.json()["id"]
    # the arm is moving: a sub-action has started
    _wait_for(client, eid, lambda b: b["progress"]["sub_action"] is not None, 120)
    app = client.app
    assert isinstance(app, FastAPI)
    pids = app.state.jobs.pids()
    assert len(pids) == 1
    os.kill(pids[0], signal.SIGKILL)
    t0 = time.monotonic()
    body = _wait_for(client, eid, lambda b: b["status"] != "running", LEASE_S + 10)
    took = time.monotonic() - t0
    assert body["status"] == "failed", body
    assert "worker process running this execution died" in body["error"], body
    assert took <= LEASE_S + HEARTBEAT_S, took  # at once; the lease is the backstop
    events = client.get(f"/executions/{eid}/events").text
    assert events.rstrip().splitlines()[-2] == "event: failed"
    assert client.get(f"/scenes/{scene}").json()["objects"] == before  # nothing stored
    # the API is up, and a fresh pool process takes the next execution
    assert client.get("/health").status_code == 200
    r = client.post(f"/plans/{plan}/executions?wait=300", json={"scene_id": scene})
    assert r.status_code == 201, r.text
    assert r.json()["status"] == "succeeded", r.json()
    assert app.state.jobs.pids() != pids
