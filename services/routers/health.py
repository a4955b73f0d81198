"""``GET /health``."""

from __future__ import annotations

from fastapi import APIRouter, Request

from services.deps import PlannersDep
from services.schemas.health import HealthOut
from vsl_sp import __version__

router = APIRouter(tags=["health"])


@router.get("/health", response_model=HealthOut, summary="Liveness, version and planners")
async def health(planners: PlannersDep, request: Request) -> HealthOut:
    """``ok`` when the database answered its last check, else ``degraded`` with the reason;
    the planners requests may name. Answered on the event loop from what is cached (the
    database is checked every `VSL_SP_JOB_HEARTBEAT_S` in the background, the queue too):
    nothing here waits for a query, a thread or the network, so it stays fast while
    executions run."""
    probe = request.app.state.db_probe
    overdue = probe.age_s() > 5 * probe.interval_s + 10
    error = probe.error if not probe.ok else ("its last check is overdue" if overdue else None)
    return HealthOut(
        status="ok" if error is None else "degraded",
        version=__version__,
        planners=planners.names(),
        default_planner=planners.default,
        database=probe.engine.dialect.name,
        database_error=error,
        queue=request.app.state.jobs.health(),
    )
