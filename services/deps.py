"""Request dependencies (all overridable through ``app.dependency_overrides``).

``get_db`` gives each request one session inside one transaction: committed
when the endpoint returns, rolled back on any exception, so a request's writes
are all stored or none is.
"""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from typing import Annotated, Any

from fastapi import Depends, Path, Query, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session, sessionmaker

from services.errors import UnauthorizedError
from services.jobs.notify import EventHub
from services.jobs.queue import JobQueue
from services.planners import PlannerRegistry
from services.scenes import SceneRegistry
from services.settings import Settings
from services.skills import SKILL_NAME_RE, SUB_ACTIONS
from vsl_sp.perception.camera import CameraName


def _state(request: Request, name: str) -> Any:
    return getattr(request.app.state, name)


def get_settings(request: Request) -> Settings:
    """The settings the app was created with."""
    settings: Settings = _state(request, "settings")
    return settings


def get_session_factory(request: Request) -> sessionmaker[Session]:
    """The app's session factory."""
    factory: sessionmaker[Session] = _state(request, "session_factory")
    return factory


def get_db(
    factory: Annotated[sessionmaker[Session], Depends(get_session_factory)],
) -> Iterator[Session]:
    """One session and one transaction per request (commit on success, rollback on error)."""
    session = factory()
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


def get_jobs(request: Request) -> JobQueue:
    """Where execution jobs go (:mod:`services.jobs.queue`)."""
    queue: JobQueue = _state(request, "jobs")
    return queue


def get_events(request: Request) -> EventHub:
    """The wake-ups of event streams and waits (:mod:`services.jobs.notify`)."""
    hub: EventHub = _state(request, "events")
    return hub


def get_planners(request: Request) -> PlannerRegistry:
    """The planners requests may name."""
    planners: PlannerRegistry = _state(request, "planners")
    return planners


def get_scenes(request: Request) -> SceneRegistry:
    """The app's live-scene registry."""
    registry: SceneRegistry = _state(request, "scenes")
    return registry


_bearer = HTTPBearer(auto_error=False, description="VSL_SP_API_KEY, when the server sets one")


def require_write_access(
    settings: Annotated[Settings, Depends(get_settings)],
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> None:
    """Allow the request if no API key is configured or the bearer token matches it."""
    if settings.api_key is None:
        return
    expected = settings.api_key.get_secret_value().encode()
    given = (credentials.credentials if credentials else "").encode()
    if not hmac.compare_digest(expected, given):
        raise UnauthorizedError("this server requires 'Authorization: Bearer <VSL_SP_API_KEY>'")


DbSession = Annotated[Session, Depends(get_db, scope="function")]
SettingsDep = Annotated[Settings, Depends(get_settings)]
PlannersDep = Annotated[PlannerRegistry, Depends(get_planners)]
ScenesDep = Annotated[SceneRegistry, Depends(get_scenes)]
JobsDep = Annotated[JobQueue, Depends(get_jobs)]
EventsDep = Annotated[EventHub, Depends(get_events)]
SessionsDep = Annotated[sessionmaker[Session], Depends(get_session_factory)]
WriteAccess = Depends(require_write_access)

# -- path parameters shared by routers ----------------------------------------------

#: The sub-actions the executor chains (the live registry); any other name is a world-frame DMP.
_SKILL_EXAMPLES = sorted(SUB_ACTIONS)

SkillName = Annotated[
    str,
    Path(
        max_length=64,
        description="Skill name: a sub-action the executor uses (the enum, from the primitive"
        " library's registry; stored at startup unless teaching is disabled). A skill fitted"
        " under another name (a world-frame DMP) is served too.",
        examples=_SKILL_EXAMPLES,
        json_schema_extra={"enum": _SKILL_EXAMPLES},
    ),
]
NewSkillName = Annotated[
    str,
    Path(
        max_length=64,
        pattern=SKILL_NAME_RE.pattern,
        description="Skill name: a sub-action (learned in its task frame) or any lower-case"
        " identifier (a world-frame DMP).",
        examples=_SKILL_EXAMPLES,
    ),
]

# -- query parameters shared by routers --------------------------------------------

CameraQuery = Annotated[CameraName, Query(description="The camera.")]
