"""Engine and session factory for any SQLAlchemy URL (SQLite in WAL mode by default)."""

from __future__ import annotations

import importlib.util
import logging
import time
from typing import Any

from sqlalchemy import URL, Engine, create_engine, event, text
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker


def normalize_url(url: str) -> URL:
    """``url`` parsed; a bare ``postgresql://`` gets a driver that is installed.

    SQLAlchemy 2.1 reads a bare ``postgresql://`` as psycopg 3; the service
    depends on psycopg2, so that one is used when psycopg 3 is not installed.
    """
    parsed = make_url(url)
    if parsed.drivername == "postgresql" and importlib.util.find_spec("psycopg") is None:
        parsed = parsed.set(drivername="postgresql+psycopg2")
    return parsed


def make_engine(url: str) -> Engine:
    """Create an engine for ``url``.

    SQLite files get WAL journaling, foreign keys and a busy timeout so that
    the threadpool's concurrent requests (and several processes) can share one
    file; other databases use SQLAlchemy's defaults with pre-ping.
    """
    parsed = normalize_url(url)
    if parsed.get_backend_name() == "sqlite":
        engine = create_engine(
            parsed, connect_args={"check_same_thread": False, "timeout": 30.0}, pool_pre_ping=True
        )
        in_memory = parsed.database in (None, "", ":memory:")

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:
            cur = dbapi_conn.cursor()
            if not in_memory:
                cur.execute("PRAGMA journal_mode=WAL")
                cur.execute("PRAGMA synchronous=NORMAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA busy_timeout=30000")
            cur.close()

        return engine
    return create_engine(parsed, pool_pre_ping=True)


def make_session_factory(engine: Engine) -> sessionmaker[Session]:
    """Sessions that keep loaded objects usable after commit."""
    return sessionmaker(bind=engine, expire_on_commit=False, autoflush=True)


class DatabaseProbe:
    """Whether the database answers, as of its last check (made off the request path).

    ``GET /health`` reads :attr:`ok` and :meth:`age_s` (no query, no thread: it
    answers at once however busy the database or the machine is); the
    service's periodic housekeeping (:class:`services.jobs.queue.Reaper`, every
    ``job_heartbeat_s``) calls :meth:`check` in a worker thread.
    """

    def __init__(self, engine: Engine, interval_s: float = 1.0) -> None:
        self.engine, self.interval_s = engine, interval_s
        self.ok: bool | None = None
        self.error: str | None = None
        self.checked_at = 0.0

    def check(self) -> bool:
        """Run ``SELECT 1`` now (blocks); remember and return whether it answered."""
        try:
            with self.engine.connect() as conn:
                conn.execute(text("SELECT 1"))
            self.ok, self.error = True, None
        except Exception as exc:  # any failure to answer is "unreachable"
            self.ok, self.error = False, f"{type(exc).__name__}: {str(exc)[:200]}"
            logging.getLogger("services").warning("the database does not answer: %s", exc)
        self.checked_at = time.monotonic()
        return self.ok

    def age_s(self) -> float:
        """Seconds since the last check."""
        return time.monotonic() - self.checked_at
