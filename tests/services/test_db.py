"""Persistence: migrations create exactly the ORM schema, on SQLite and PostgreSQL;
data survives a restart; a failed request's writes are rolled back."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from fastapi.testclient import TestClient
from sqlalchemy import inspect, text

from services import store
from services.app import create_app
from services.db import ALL_TABLES, Base, make_engine, make_session_factory, upgrade
from services.db.migrate import MIGRATIONS_DIR, downgrade
from services.deps import DbSession
from services.settings import Settings
from vsl_sp.errors import NotFoundError


def _assert_schema_matches_models(url: str) -> None:
    engine = make_engine(url)
    try:
        upgrade(engine)
        with engine.connect() as conn:
            diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
            assert diff == [], diff
            tables = set(inspect(conn).get_table_names())
        assert set(ALL_TABLES) <= tables
        downgrade(engine)
        with engine.connect() as conn:
            assert not set(ALL_TABLES) & set(inspect(conn).get_table_names())
        upgrade(engine)
    finally:
        engine.dispose()


def test_migrations_ship_with_the_package() -> None:
    assert (MIGRATIONS_DIR / "env.py").is_file()
    assert list((MIGRATIONS_DIR / "versions").glob("0001_*.py"))


def test_sqlite_schema_comes_from_migrations(tmp_path: Path) -> None:
    _assert_schema_matches_models(f"sqlite:///{tmp_path / 'm.db'}")


def test_sqlite_file_uses_wal(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'w.db'}")
    with engine.connect() as conn:
        assert conn.execute(text("PRAGMA journal_mode")).scalar() == "wal"
    engine.dispose()


def test_data_survives_a_restart(make: Callable[..., Settings]) -> None:
    settings = make()
    with TestClient(create_app(settings)) as c:
        task_id = c.post("/tasks", json={"name": "survivor"}).json()["id"]
    with TestClient(create_app(settings)) as c:
        r = c.get(f"/tasks/{task_id}")
        assert r.status_code == 200
        assert r.json()["name"] == "survivor"


def test_request_writes_are_one_transaction(make: Callable[..., Settings]) -> None:
    """A request that fails after writing leaves nothing behind."""

    settings = make()
    app = create_app(settings)

    @app.post("/_test/fail-after-write")
    def _fail(db: DbSession) -> None:
        store.create_task(db, "half-written")
        raise NotFoundError("deliberately failing after a write")

    with TestClient(app) as c:
        r = c.post("/_test/fail-after-write")
        assert r.status_code == 404
        with app.state.session_factory() as db:
            assert store.row_counts(db)["tasks"] == 0


@pytest.mark.postgres
def test_postgres_schema_comes_from_migrations(pg_url: str) -> None:
    _assert_schema_matches_models(pg_url)


@pytest.mark.postgres
def test_postgres_store_round_trip_and_restart(pg_url: str, tmp_path: Path) -> None:
    settings = Settings(
        database_url=pg_url, artifacts_dir=tmp_path / "artifacts", teach_on_startup=False
    )
    with TestClient(create_app(settings)) as c:
        assert c.get("/health").json()["database"] == "postgresql"
        task_id = c.post("/tasks", json={"name": "shared"}).json()["id"]
    engine = make_engine(pg_url)
    with make_session_factory(engine)() as db:
        assert store.get_task(db, task_id).name == "shared"
        store.upsert_skill(db, "pull_approach", "test", 3, 0.001, {"weights": [1.0, 2.0]})
        db.commit()
    with make_session_factory(engine)() as db:
        assert store.get_skill(db, "pull_approach").dmp == {"weights": [1.0, 2.0]}
    engine.dispose()
    with TestClient(create_app(settings)) as c:
        assert c.get(f"/tasks/{task_id}").json()["name"] == "shared"


@pytest.mark.postgres
@pytest.mark.sim
def test_postgres_learn_plan_and_restart(pg_url: str, tmp_path: Path) -> None:
    """Demonstrations, learned models and plans on PostgreSQL survive a restart."""
    from tests.services.helpers import demonstrate, new_scene, new_task

    settings = Settings(
        database_url=pg_url, artifacts_dir=tmp_path / "artifacts", teach_on_startup=False
    )
    cubes = [{"color": "orange", "zone": "far"}, {"color": "green", "zone": "near"}]
    with TestClient(create_app(settings)) as c:
        task = new_task(c, "pull the orange one")
        demonstrate(c, task, cubes, [("orange", "pull")], seed=81)
        scene = new_scene(c, cubes, seed=82)
        first = c.post(f"/tasks/{task}/plans", json={"scene_id": scene})
        assert first.status_code == 201, first.text
        bad = c.post(f"/tasks/{task}/demonstrations", json={"operations": [{"pre_png": "x"}]})
        assert bad.status_code == 422
    with TestClient(create_app(settings)) as c:
        t = c.get(f"/tasks/{task}").json()
        assert t["n_demonstrations"] == 1
        again = c.post(f"/tasks/{task}/plans", json={"scene_id": scene})
        assert again.status_code == 201, again.text
        assert (
            again.json()["actions"]
            == first.json()["actions"]
            == [{"name": "pull", "objects": ["b_orange"]}]
        )
        assert c.get(f"/plans/{first.json()['id']}/problem.pddl").status_code == 200


@pytest.mark.postgres
def test_postgres_replicas_migrating_together_do_not_collide(pg_url: str) -> None:
    """Several replicas starting at once: the advisory lock serializes their migrations."""
    from concurrent.futures import ThreadPoolExecutor

    engines = [make_engine(pg_url) for _ in range(3)]
    try:
        downgrade(engines[0])
        with ThreadPoolExecutor(3) as pool:
            list(pool.map(upgrade, engines))
        with engines[0].connect() as conn:
            assert set(ALL_TABLES) <= set(inspect(conn).get_table_names())
    finally:
        for e in engines:
            e.dispose()
