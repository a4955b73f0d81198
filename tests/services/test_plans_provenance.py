"""The PDDL the service serves says where it came from: demonstrations, when, operations."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from services.db.models import DOMAIN_ROW_ID, DemonstrationRow, DomainRow
from tests.services.helpers import demonstrate, new_scene, new_task

pytestmark = pytest.mark.sim

FAR2 = [{"color": "orange", "zone": "far"}, {"color": "green", "zone": "far"}]


def _comment_above(text: str, form: str) -> str:
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.strip().startswith(form))
    return lines[k - 1].strip()


def _newest_demo_time(client: TestClient, task: str) -> str:
    """When the task's newest demonstration was stored (UTC, to the second), from the DB."""
    with client.app.state.session_factory() as db:  # type: ignore[attr-defined]
        stored = db.scalars(
            select(DemonstrationRow.created_at).where(DemonstrationRow.task_id == task)
        ).all()
    newest = max(t if t.tzinfo else t.replace(tzinfo=UTC) for t in stored)
    return newest.astimezone(UTC).replace(microsecond=0).isoformat()


def test_served_pddl_carries_the_stored_provenance(client: TestClient) -> None:
    pulls = new_task(client, "pull them")
    pushes = new_task(client, "push one")
    before = datetime.now(UTC).replace(microsecond=0)
    demonstrate(client, pulls, FAR2, [("orange", "pull"), ("green", "pull")], seed=1)
    after = datetime.now(UTC)
    demonstrate(client, pushes, [{"color": "green", "zone": "near"}], [("green", "push")],
                seed=2)

    domain = client.get("/domain.pddl").text
    assert _comment_above(domain, "(:action pull") == ";; learned from 2 operations: far -> near"
    assert _comment_above(domain, "(:action push") == ";; learned from 1 operation: near -> far"

    scene = new_scene(client, FAR2, seed=3)
    first = client.post(f"/tasks/{pulls}/plans", json={"scene_id": scene})
    assert first.status_code == 201, first.text
    pid = first.json()["id"]
    problem = client.get(f"/plans/{pid}/problem.pddl").text
    when = _newest_demo_time(client, pulls)
    assert before <= datetime.fromisoformat(when) <= after
    assert problem.splitlines()[0] == (
        f";; Task pull-them, learned by vsl-sp from 1 demonstration (the last on {when})."
    )
    plan_domain = client.get(f"/plans/{pid}/domain.pddl").text
    assert ";; learned from 2 operations: far -> near" in plan_domain
    assert ";; learned from 1 operation: near -> far" in plan_domain

    # Deterministic: the same stored task on the same scene gives the same bytes.
    again = client.post(f"/tasks/{pulls}/plans", json={"scene_id": scene})
    assert again.status_code == 201, again.text
    assert client.get(f"/plans/{again.json()['id']}/problem.pddl").text == problem
    assert client.get(f"/plans/{again.json()['id']}/domain.pddl").text == plan_domain

    # A domain stored before revision 0007 has no counts: its actions say only what they do.
    with client.app.state.session_factory() as db:  # type: ignore[attr-defined]
        db.get(DomainRow, DOMAIN_ROW_ID).operations = None
        db.commit()
    assert _comment_above(client.get("/domain.pddl").text, "(:action pull") == ";; far -> near"

    # A further demonstration: the counts and the time follow what is stored.
    demonstrate(client, pulls, FAR2, [("green", "pull"), ("orange", "pull")], seed=4)
    domain = client.get("/domain.pddl").text
    assert _comment_above(domain, "(:action pull") == ";; learned from 4 operations: far -> near"
    later = client.post(f"/tasks/{pulls}/plans", json={"scene_id": scene})
    assert later.status_code == 201, later.text
    header = client.get(f"/plans/{later.json()['id']}/problem.pddl").text.splitlines()[0]
    assert header == (
        ";; Task pull-them, learned by vsl-sp from 2 demonstrations "
        f"(the last on {_newest_demo_time(client, pulls)})."
    )
