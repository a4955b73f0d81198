"""Revision 0008 (one queued or running execution per scene) upgrades a 0007 database
that holds two active executions of one scene: the oldest stays, the other is failed
with a ``failed`` event saying why, and the index then holds; downgrading drops only
the index. SQLite and PostgreSQL."""

from __future__ import annotations

from datetime import timedelta
from pathlib import Path

import pytest
import sqlalchemy as sa
from sqlalchemy.exc import IntegrityError

from services.db import make_engine, make_session_factory, upgrade
from services.db.migrate import downgrade
from services.db.models import ExecutionEventRow, ExecutionRow, PlanRow, TaskRow, utcnow


def _check(url: str) -> None:
    engine = make_engine(url)
    sessions = make_session_factory(engine)
    try:
        downgrade(engine, "base")
        upgrade(engine, "0007")
        now = utcnow()
        with sessions() as db:
            db.add(TaskRow(id="t1", name="old"))
            db.flush()
            db.add(PlanRow(id="p1", task_id="t1", planner="fast-downward", use_order=False,
                           valid=True, actions=[], state={}, timings={}, domain_pddl="",
                           problem_pddl="", plan_text=""))
            db.flush()
            for i, status in enumerate(("running", "queued", "queued", "succeeded")):
                db.add(ExecutionRow(id=f"e{i}", plan_id="p1", scene_id="s1", status=status,
                                    created_at=now + timedelta(seconds=i), progress={}))
            db.add(ExecutionRow(id="e9", plan_id="p1", scene_id="s2", status="queued",
                                created_at=now, progress={}))
            db.flush()
            db.add(ExecutionEventRow(execution_id="e1", seq=1, type="queued", data={}))
            db.commit()
        upgrade(engine)
        with sessions() as db:
            status = {r.id: r.status for r in db.query(ExecutionRow)}
            assert status == {"e0": "running", "e1": "failed", "e2": "failed",
                              "e3": "succeeded", "e9": "queued"}
            e1 = db.get(ExecutionRow, "e1")
            assert e1 is not None and "revision 0008" in (e1.error or "")
            events = db.query(ExecutionEventRow).filter_by(execution_id="e1").all()
            assert [(e.seq, e.type) for e in events] == [(1, "queued"), (2, "failed")]
        with pytest.raises(IntegrityError), sessions() as db:
            db.add(ExecutionRow(id="e5", plan_id="p1", scene_id="s1", status="queued",
                                progress={}))
            db.commit()
        downgrade(engine, "0007")
        with engine.connect() as conn:
            names = {i["name"] for i in sa.inspect(conn).get_indexes("executions")}
            assert "uq_executions_active_scene" not in names
        downgrade(engine, "base")
    finally:
        engine.dispose()


def test_sqlite_upgrade_to_0008(tmp_path: Path) -> None:
    _check(f"sqlite:///{tmp_path / 'db.sqlite'}")


@pytest.mark.postgres
def test_postgres_upgrade_to_0008(pg_url: str) -> None:
    _check(pg_url)
