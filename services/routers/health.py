"""``GET /health``."""

from __future__ import annotations

from fastapi import APIRouter, Request

from services.deps import PlannersDep
from services.errors import DatabaseUnavailableError
from services.schemas.health import HealthOut
from vsl_sp import __version__

router = APIRouter(tags=["health"])


@router.get("/health", response_model=HealthOut, summary="Liveness, version and planners")
async def health(planners: PlannersDep, request: Request) -> HealthOut:
    """Answer ``ok`` when the database answered its last check; list the planners requests
    may name. Answers on the event loop from what is cached (the database is checked every
    second in the background, the queue by the reaper): nothing here waits for a query, a
    thread or the network, so it stays fast while executions run."""
    probe = request.app.state.db_probe
    if not probe.ok or probe.age_s() > 5 * probe.interval_s + 10:
        raise DatabaseUnavailableError(
            f"the database does not answer: {probe.error or 'its check is overdue'}"
        )
    return HealthOut(
        status="ok",
        version=__version__,
        planners=planners.names(),
        default_planner=planners.default,
        database=probe.engine.dialect.name,
        queue=request.app.state.jobs.health(),
    )
