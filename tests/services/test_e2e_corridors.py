"""Issue #8 through HTTP: the pull/push/pull task on a scene where two cubes share a corridor.

The task is demonstrated with the tutor (pull c1, push c2, pull c3), skills are
taught by kinesthetic demonstration, the new scene puts c1 (to be pulled first)
right in front of c2's push corridor and c2 in c1's pull corridor. The
execution succeeds, the simulator's ground truth agrees, and the report shows
how the conflict was avoided (a diagonal approach or a clearing slide, every
corridor clear); a packed scene is refused at POST with a 422 naming the cubes (and by
the worker, for a job queued past that check).
"""

from __future__ import annotations

import json
import math

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from services.jobs import store as jobs
from services.store import row_counts
from tests.services.helpers import demonstrate, new_scene, new_task, teach

pytestmark = [pytest.mark.sim, pytest.mark.slow]

START = [
    {"color": "orange", "zone": "far"},
    {"color": "green", "zone": "near"},
    {"color": "yellow", "zone": "far"},
]
MOVES = [("orange", "pull"), ("green", "push"), ("yellow", "pull")]


def pull_push_pull(client: TestClient) -> str:
    task = new_task(client, "pull push pull")
    demonstrate(client, task, START, MOVES, seed=51)
    return task


def test_pull_push_pull_with_a_shared_corridor(client: TestClient) -> None:
    teach(client)
    task = pull_push_pull(client)
    scene = new_scene(
        client,
        [
            {"color": "orange", "zone": "far", "x": 0.24, "y": -0.13},
            {"color": "green", "zone": "near", "x": 0.04, "y": -0.15},
            {"color": "yellow", "zone": "far", "x": 0.26, "y": -0.30},
        ],
        seed=52,
    )
    plan = client.post(f"/tasks/{task}/plans", json={"scene_id": scene}).json()
    assert [a["name"] for a in plan["actions"]] == ["pull", "push", "pull"], plan
    r = client.post(f"/plans/{plan['id']}/executions?wait=600", json={"scene_id": scene})
    assert r.status_code == 201, r.text
    report = r.json()
    assert report["success"] is True, report
    assert report["goal_met_ground_truth"] is True, report
    assert report["order_kept"] is True and report["replans"] == 0, report
    truth = {o["color"]: o["zone"] for o in client.get(f"/scenes/{scene}").json()["objects"]}
    assert truth == {"orange": "near", "green": "far", "yellow": "near"}
    assert report["refined"] is True
    actions = [s for s in report["steps"] if s["kind"] == "action"]
    assert [s["action"] for s in actions] == ["pull", "push", "pull"]
    for s in report["steps"]:
        assert s["clearance_m"] is not None and s["clearance_m"] > 0.0, s
        assert len(s["destination"]) == 2 and len(s["approach"]) == 2, s
    # the choice that avoided the conflict: orange's pull is not along the normal (the
    # straight pull would end on green) or a clearing slide made room for it
    first = actions[0]
    angle = math.degrees(math.atan2(abs(first["approach"][1]), abs(first["approach"][0])))
    assert angle >= 5.0 or report["clearing_moves"] > 0, report
    assert all(b["distance_m"] > 0.005 for s in report["steps"] for b in s["bystanders_moved"])


def test_a_packed_scene_is_refused_before_motion_naming_the_cubes(client: TestClient) -> None:
    teach(client)
    task = pull_push_pull(client)
    wall = [
        {"color": c, "zone": "near", "x": 0.07, "y": -0.34 + 0.08 * i}
        for i, c in enumerate(("green", "red", "blue", "purple", "cyan"))
    ]
    scene = new_scene(
        client,
        [
            *wall,
            {"color": "orange", "zone": "far", "x": 0.25, "y": -0.18},
            {"color": "yellow", "zone": "far", "x": 0.25, "y": -0.30},
        ],
        seed=53,
    )
    before = client.get(f"/scenes/{scene}").json()["objects"]
    plan = client.post(f"/tasks/{task}/plans", json={"scene_id": scene}).json()
    app = client.app
    assert isinstance(app, FastAPI)
    with app.state.session_factory() as db:
        stored = row_counts(db)
    # refused at POST, before anything is queued: 422 naming the cubes and the reason
    r = client.post(f"/plans/{plan['id']}/executions?wait=600", json={"scene_id": scene})
    assert r.status_code == 422, r.text
    body = r.json()
    assert body["error"] == "infeasible_scene", body
    assert body["detail"].startswith("refused before any motion"), body
    cubes, reason = body["details"]["cubes"], body["details"]["reason"]
    assert len(cubes) >= 2 and cubes[0] in ("b_orange", "b_green"), body
    scene_colors = {"orange", "green", "red", "blue", "purple", "cyan", "yellow"}
    assert set(body["details"]["colors"]) <= scene_colors, body  # the scene's cubes, named
    assert reason and reason in body["detail"], body
    with app.state.session_factory() as db:
        assert row_counts(db) == stored  # no job, no event
    assert client.get(f"/scenes/{scene}").json()["objects"] == before
    # the worker checks again (the scene may change between POST and run): a job queued
    # past the API's check ends failed before the arm moves, its failed event naming the cubes
    with app.state.session_factory() as db:
        row = jobs.add_job(db, plan["id"], scene, camera="overhead", record_video=False)
        db.commit()
        eid = row.id
    app.state.jobs.submit(eid)
    body = client.get(f"/executions/{eid}?wait=600").json()
    assert body["status"] == "failed" and body["success"] is not True, body
    assert body["error"].startswith("infeasible_scene: refused before any motion"), body
    assert body["steps"] == [] and body["progress"]["steps_done"] == 0, body
    events = client.get(f"/executions/{eid}/events").text
    failed = json.loads(events.split("event: failed\n", 1)[1].split("data: ", 1)[1].split("\n")[0])
    assert failed["details"]["cubes"] == cubes, failed
    assert client.get(f"/scenes/{scene}").json()["objects"] == before
