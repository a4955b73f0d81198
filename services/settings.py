"""Service configuration, read from ``VSL_SP_*`` environment variables.

Every setting has a default that runs the service on one machine with an
embedded SQLite file in the working directory. Nested values (the external
planners) are given as JSON, e.g.::

    VSL_SP_EXTERNAL_PLANNERS='{"lama": {"command": ["fast-downward", "--alias",
        "lama-first", "--plan-file", "{plan}", "{domain}", "{problem}"], "timeout_s": 60,
        "constraints": "compile"}}'

(:data:`vsl_sp.planning.EXAMPLE_EXTERNAL_PLANNERS`). The external planners are
read by the library's :func:`vsl_sp.planning.parse_external_planners`, the same
function ``vsl-sp plan`` reads ``--planners FILE`` and this variable with.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

from pydantic import BeforeValidator, Field, SecretStr, field_validator, model_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from vsl_sp.errors import InvalidInputError
from vsl_sp.planning import ExternalPlanner, parse_external_planners

#: Host names served by default: loopback only (``services.guard`` checks them).
LOOPBACK_HOSTS: tuple[str, ...] = ("127.0.0.1", "localhost", "::1")

#: The internal VSL replay planner's name (``services.planners.VSL_PLANNER``).
VSL_PLANNER_NAME = "vsl"

#: H.264 encoders an execution's video tries, in order (PyAV's wheels ship libx264).
H264_ENCODERS: tuple[str, ...] = ("libx264", "h264", "libopenh264")

def _parse_planners(value: Any) -> dict[str, ExternalPlanner]:
    """``VSL_SP_EXTERNAL_PLANNERS`` (JSON text or parsed) through the library's one reader."""
    try:
        return parse_external_planners(value, source="VSL_SP_EXTERNAL_PLANNERS")
    except InvalidInputError as exc:
        raise ValueError(str(exc)) from None


class Settings(BaseSettings):
    """All service settings (environment prefix ``VSL_SP_``).

    Attributes
    ----------
    database_url
        SQLAlchemy URL. The default is a SQLite file in the working directory,
        opened in WAL mode; PostgreSQL (``postgresql+psycopg2://...``) is what
        several replicas share.
    artifacts_dir
        Where PDDL files, plans and images are written for inspection by hand.
        File names under it are built only from generated ids.
    max_body_bytes
        Largest accepted request body in bytes; larger bodies get 413.
    api_key
        If set, every write (POST/PUT/PATCH/DELETE) needs ``Authorization: Bearer <key>``.
    external_planners
        Name -> subprocess planner; requests may name these or an installed engine.
    default_planner
        Planner used when a plan request names none; must be an installed
        engine, a configured external planner or ``vsl`` (checked here, so
        ``vsl-sp serve`` exits 2 on a wrong name).
    planner_timeout_s, max_planner_timeout_s
        Default and largest planner time limit, seconds.
    teach_on_startup
        Teach the four primitives with the kinesthetic tutor at startup when no
        skills are stored (turn off in tests that do not execute).
    teach_demos_per_skill, teach_seed
        Parameters of that startup teaching.
    run_migrations
        Upgrade the database schema to the latest Alembic revision at startup.
    max_live_scenes
        Simulators kept in memory; the least recently used are closed (and rebuilt
        from the database when asked for again).
    live_scenes_budget_mb
        Memory the live simulators may hold between them, MB (each about 2 MB;
        the one GL context they share, about 100 MB, is not counted): past it
        the least recently used are closed even below ``max_live_scenes``.
    execution_budget_s
        Wall-clock budget of one plan execution, seconds: past it the executor
        starts no further motion and the execution ends in a failed report.
    broker_url
        ``redis://HOST:PORT/DB``: executions are queued there (RQ) and run by
        ``vsl-sp worker`` processes on any machine sharing the database and the
        artifacts directory. Unset: ``vsl-sp serve`` runs ``local_workers``
        worker processes of its own.
    local_workers
        Worker processes ``vsl-sp serve`` starts when no broker is configured
        (0: none, executions stay queued).
    job_heartbeat_s, job_lease_s
        A worker renews the lease of the job it runs every ``job_heartbeat_s``;
        a running job whose lease is older than ``job_lease_s`` (its worker was
        killed or cut off) is failed, saying so, by the reaper of any service
        process, which checks every ``job_heartbeat_s``.
    video_fps, video_width, video_height
        Recording of each execution's camera: frames per second of robot time
        and frame size (even numbers: H.264).
    video_codecs
        H.264 encoders of PyAV's FFmpeg to try, in order (JSON list or
        comma-separated); when none is offered (or the list is empty) the video
        is an animated WebP (Pillow) instead of an MP4.
    max_wait_s
        Longest ``?wait=`` / ``Prefer: wait=`` a request may ask for, seconds.
    worker_niceness
        Niceness every thread of a worker process gives itself (0 to 19; 0:
        leave the priority alone, else also ``SCHED_BATCH``), and its autogroup
        when it leads its session (:mod:`services.jobs.priority`): executions
        are batch work, so on a shared machine the API's requests go first.
    allowed_hosts
        ``Host`` names served (JSON list or comma-separated; ``*`` any,
        ``*.example.com`` subdomains); others get 400 ``invalid_host``
        (DNS rebinding). Loopback names by default: add the public name when
        serving on another interface.
    cors_origins
        Origins (``https://app.example.com``) allowed to call the API from a
        browser on another site; empty (the default) means CORS is off and
        cross-site writes are 403.
    header_timeout_s
        A connection must send a request's complete headers within this many
        seconds of opening (or of its previous response), else it is closed.
    body_timeout_s
        A request body must arrive within this many seconds (in total, and
        between chunks), else 408 ``request_timeout`` and the connection is closed.
    limit_concurrency
        Largest number of open connections and requests per worker; past it
        uvicorn answers 503 at once instead of queueing without bound.
    """

    model_config = SettingsConfigDict(env_prefix="VSL_SP_", extra="ignore")

    database_url: str = "sqlite:///./vsl_sp.db"
    artifacts_dir: Path = Path("./artifacts")
    max_body_bytes: int = Field(default=16 * 1024 * 1024, ge=1024)
    api_key: SecretStr | None = None
    external_planners: Annotated[
        dict[str, ExternalPlanner], BeforeValidator(_parse_planners)
    ] = Field(default_factory=dict)
    default_planner: str = "fast-downward"
    planner_timeout_s: float = Field(default=30.0, gt=0)
    max_planner_timeout_s: float = Field(default=300.0, gt=0)
    teach_on_startup: bool = True
    teach_demos_per_skill: int = Field(default=5, ge=1, le=50)
    teach_seed: int = 0
    run_migrations: bool = True
    max_live_scenes: int = Field(default=16, ge=1, le=256)
    live_scenes_budget_mb: int = Field(default=128, ge=8, le=65536)
    execution_budget_s: float = Field(default=120.0, gt=0, le=3600)
    broker_url: str | None = None
    local_workers: int = Field(default=1, ge=0, le=16)
    job_heartbeat_s: float = Field(default=1.0, gt=0, le=60)
    job_lease_s: float = Field(default=10.0, gt=0, le=3600)
    video_fps: int = Field(default=10, ge=1, le=60)
    video_width: int = Field(default=320, ge=16, le=1920, multiple_of=2)
    video_height: int = Field(default=240, ge=16, le=1080, multiple_of=2)
    video_codecs: Annotated[list[str], NoDecode] = Field(
        default_factory=lambda: list(H264_ENCODERS)
    )
    max_wait_s: float = Field(default=600.0, gt=0, le=3600)
    worker_niceness: int = Field(default=10, ge=0, le=19)

    @field_validator("broker_url")
    @classmethod
    def _check_broker(cls, v: str | None) -> str | None:
        if not v:
            return None
        if not v.startswith(("redis://", "rediss://", "unix://")):
            raise ValueError("broker_url must be a redis:// (or rediss://, unix://) URL")
        return v

    @model_validator(mode="after")
    def _check_lease(self) -> Settings:
        if self.job_lease_s < 2 * self.job_heartbeat_s:
            raise ValueError("job_lease_s must be at least twice job_heartbeat_s")
        return self
    allowed_hosts: Annotated[list[str], NoDecode] = Field(
        default_factory=lambda: list(LOOPBACK_HOSTS), min_length=1
    )
    cors_origins: Annotated[list[str], NoDecode] = Field(default_factory=list)
    header_timeout_s: float = Field(default=10.0, gt=0, le=600)
    body_timeout_s: float = Field(default=30.0, gt=0, le=3600)
    limit_concurrency: int = Field(default=1024, ge=8, le=100_000)

    @field_validator("allowed_hosts", "cors_origins", "video_codecs", mode="before")
    @classmethod
    def _split_list(cls, v: object) -> object:
        """A JSON list or comma-separated names (environment variables are text)."""
        if isinstance(v, str):
            text = v.strip()
            if text.startswith("["):
                return json.loads(text)
            return [item.strip() for item in text.split(",") if item.strip()]
        return v

    @field_validator("api_key")
    @classmethod
    def _empty_key_is_none(cls, v: SecretStr | None) -> SecretStr | None:
        if v is not None and not v.get_secret_value():
            return None
        return v

    @model_validator(mode="after")
    def _check_default_planner(self) -> Settings:
        """The default planner must be one a request could name (else every plan is 422)."""
        from vsl_sp.planning import available_planners

        names = [*available_planners(), *sorted(self.external_planners), VSL_PLANNER_NAME]
        if self.default_planner not in names:
            raise ValueError(
                f"default_planner {self.default_planner[:80]!r} is not a planner of this"
                f" installation; use one of: {', '.join(names)}"
            )
        return self
