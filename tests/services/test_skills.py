"""Skill endpoints: DMP fitting, reading, rollout, bad trajectories."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from fastapi.testclient import TestClient

from services.app import create_app
from services.settings import Settings
from vsl_sp.dmp import DmpModel
from vsl_sp.execution import PrimitiveLibrary, SubAction


def _demo(offset: float = 0.0, n: int = 200) -> list[list[float]]:
    t = np.linspace(0.0, 1.0, n)
    x = 0.2 + 0.15 * t + offset
    y = -0.1 + 0.02 * np.sin(np.pi * t)
    z = 0.1 - 0.07 * t
    return np.stack([x, y, z], axis=1).tolist()


def test_fit_read_and_rollout(client: TestClient) -> None:
    r = client.post(
        "/skills/pull_approach/demonstrations",
        json={"dt": 0.005, "trajectories": [_demo(), _demo(0.01), _demo(-0.01)]},
    )
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["name"] == "pull_approach"
    assert body["n_demos"] == 3
    assert 0.0 <= body["rmse_m"] < 0.005
    assert [s["name"] for s in client.get("/skills").json()] == ["pull_approach"]
    detail = client.get("/skills/pull_approach").json()
    assert detail["dmp"]
    r = client.post(
        "/skills/pull_approach/rollout",
        json={"start": [0.2, -0.1, 0.1], "goal": [0.3, -0.05, 0.03], "dt": 0.01},
    )
    assert r.status_code == 200, r.text
    pos = np.asarray(r.json()["positions"])
    assert pos.shape[1] == 3
    assert np.allclose(pos[0], [0.2, -0.1, 0.1])
    assert np.linalg.norm(pos[-1] - [0.3, -0.05, 0.03]) < 0.01


def test_refit_replaces_the_skill(client: TestClient) -> None:
    for n in (1, 2):
        r = client.post(
            "/skills/push_stroke/demonstrations",
            json={"dt": 0.005, "trajectories": [_demo(0.001 * i) for i in range(n)]},
        )
        assert r.status_code == 201
    assert client.get("/skills/push_stroke").json()["n_demos"] == 2
    assert len(client.get("/skills").json()) == 1


def test_bad_trajectories_are_422_and_store_nothing(
    client: TestClient, counts: Callable[[], dict[str, int]]
) -> None:
    bad = [
        {"dt": 0.01, "trajectories": [[[0, 0, 0], [1, 1, 1]]]},  # two samples
        {"dt": 0.01, "trajectories": [[[0, 0, 0], [1, 1], [2, 2, 2]]]},  # ragged
        {"dt": 0.01, "trajectories": [[[0, 0], [1, 1], [2, 2]]]},  # 2-D
        {"dt": 0.01, "trajectories": []},
        {"dt": 0.0, "trajectories": [_demo()]},
        {"dt": 0.01, "trajectories": "nope"},
        {"dt": 0.01, "trajectories": [_demo()], "extra": True},
    ]
    for body in bad:
        r = client.post("/skills/s/demonstrations", json=body)
        assert r.status_code == 422, (body, r.text)
        assert set(r.json()) >= {"error", "detail"}
    nan = b'{"dt": 0.01, "trajectories": [[[0, 0, 0], [NaN, 1, 1], [2, 2, 2]]]}'
    r = client.post(
        "/skills/s/demonstrations", content=nan, headers={"content-type": "application/json"}
    )
    assert r.status_code == 422
    r = client.post("/skills/Bad-Name/demonstrations", json={"dt": 0.01, "trajectories": [_demo()]})
    assert r.status_code == 422
    assert counts()["skills"] == 0


def test_unknown_skill_is_404(client: TestClient) -> None:
    assert client.get("/skills/nope").status_code == 404
    assert client.post("/skills/nope/rollout", json={}).status_code == 404


def test_absurd_rollout_is_422(client: TestClient) -> None:
    client.post("/skills/a/demonstrations", json={"dt": 0.005, "trajectories": [_demo()]})
    r = client.post("/skills/a/rollout", json={"duration_s": 600, "dt": 0.000001})
    assert r.status_code == 422
    r = client.post("/skills/a/rollout", json={"start": [1, 2]})
    assert r.status_code == 422


def test_sub_action_skill_is_learned_in_its_task_frame(client: TestClient) -> None:
    """A sub-action fitted through the API generalizes to another direction as the executor's."""
    r = client.post(
        "/skills/reach_before/demonstrations",
        json={"dt": 0.005, "trajectories": [_demo(), _demo(0.01)]},
    )
    assert r.status_code == 201, r.text
    assert r.json()["rmse_m"] < 0.005
    start, goal = [0.1, 0.0, 0.1], [0.1, -0.2, 0.03]  # a different heading than demonstrated
    r = client.post("/skills/reach_before/rollout", json={"start": start, "goal": goal})
    assert r.status_code == 200, r.text
    pos = np.asarray(r.json()["positions"])
    assert np.allclose(pos[0], start, atol=1e-6)
    assert np.linalg.norm(pos[-1] - goal) < 0.01



def test_sub_action_rollout_is_the_executors_trajectory(client: TestClient) -> None:
    """The API's rollout of a sub-action is the primitive library's, not a copy of it."""
    r = client.post(
        "/skills/move_forward/demonstrations",
        json={"dt": 0.005, "trajectories": [_demo(), _demo(0.01)]},
    )
    assert r.status_code == 201, r.text
    model = DmpModel.from_dict(client.get("/skills/move_forward").json()["dmp"])
    library = PrimitiveLibrary(skills={SubAction.MOVE_FORWARD: model})
    start, goal = [0.1, -0.05, 0.04], [0.05, -0.25, 0.04]
    body = {"start": start, "goal": goal, "dt": 0.01, "duration_s": 0.8}
    r = client.post("/skills/move_forward/rollout", json=body)
    assert r.status_code == 200, r.text
    expected = library.sub_action_trajectory(
        SubAction.MOVE_FORWARD, start, goal, 0.01, duration=0.8
    )
    np.testing.assert_allclose(np.asarray(r.json()["positions"]), expected, atol=1e-12)

SIX = [
    "move_backward",
    "move_forward",
    "move_sideways",
    "reach_after",
    "reach_before",
    "reach_beside",
]
"""push and pull's four sub-actions and the clearing slide's two."""


@pytest.mark.sim
def test_teach_fits_the_six_sub_actions(client: TestClient) -> None:
    r = client.post("/skills/teach", json={"demos_per_skill": 3, "seed": 2})
    assert r.status_code == 201, r.text
    skills = r.json()["skills"]
    assert sorted(s["name"] for s in skills) == SIX
    assert all(s["n_demos"] == 3 and s["rmse_m"] < 0.02 for s in skills)
    assert len(client.get("/skills").json()) == 6
    assert client.post("/skills/teach", json={"demos_per_skill": 0}).status_code == 422


@pytest.mark.sim
def test_startup_teaches_when_no_skills_are_stored(make: Callable[..., Settings]) -> None:
    settings = make(teach_on_startup=True, teach_demos_per_skill=2)
    with TestClient(create_app(settings)) as c:
        names = sorted(s["name"] for s in c.get("/skills").json())
        assert names == SIX
        first = c.get("/skills/reach_after").json()["updated_at"]
    with TestClient(create_app(settings)) as c:  # already stored: not taught again
        assert c.get("/skills/reach_after").json()["updated_at"] == first


def test_every_skill_name_the_document_offers_is_served(client: TestClient) -> None:
    """The skill-name enum is the primitive registry, and no name it offers is refused
    once the primitives are stored (a server teaches them at startup)."""
    spec = client.get("/openapi.json").json()
    names = {
        path: next(p for p in op["parameters"] if p["name"] == "name")["schema"].get("enum")
        for path, ops in spec["paths"].items()
        for method, op in ops.items()
        if path.startswith("/skills/{name}") and method in ("get", "post")
    }
    registry = sorted(s.value for s in SubAction)
    assert names == {
        "/skills/{name}": registry,
        "/skills/{name}/rollout": registry,
        "/skills/{name}/figure": registry,
        "/skills/{name}/demonstrations": None,  # any identifier may be fitted: a pattern
    }
    for name in registry:
        r = client.post(
            f"/skills/{name}/demonstrations", json={"dt": 0.005, "trajectories": [_demo()]}
        )
        assert r.status_code == 201, r.text
    for name in registry:
        assert client.get(f"/skills/{name}").status_code == 200
        assert client.get(f"/skills/{name}/figure").status_code == 200
        r = client.post(f"/skills/{name}/rollout", json={"dt": 0.01})
        assert r.status_code == 200, r.text
