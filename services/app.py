"""The FastAPI application: ``create_app(settings)``.

Startup (in the lifespan): open the database, run the Alembic migrations,
build the planner registry and the live-scene registry, and (unless
disabled) teach the movement primitives if none are stored.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from starlette.concurrency import run_in_threadpool

from services import routers, web
from services.db import make_engine, make_session_factory, upgrade
from services.db.engine import DatabaseProbe
from services.errors import install_error_handlers
from services.guard import RequestGuardMiddleware
from services.jobs.notify import EventHub
from services.jobs.queue import Reaper, make_queue
from services.middleware import BodySizeLimitMiddleware
from services.planners import PlannerRegistry
from services.scenes import SceneRegistry
from services.schemas.examples import document_examples
from services.settings import Settings
from services.skills import teach_if_needed
from vsl_sp import __version__

log = logging.getLogger("services")

DESCRIPTION = """
REST API of **vsl-sp**: Visuospatial Skill Learning with Symbolic Planning.

* **Scenes**: simulated tables with coloured cubes and a borderline; a tutor
  demonstrates push/pull operations in them.
* **Skills** (IL): push/pull sub-actions as Dynamic Movement Primitives.
* **Tasks** (VSL): demonstrations (pre/post images) -> action models, goal, order.
* **Plans** (SP): PDDL 3.0 from the learned models and a perceived state.
* **Executions**: plans carried out by the simulated arm.

Errors are always `{"error": code, "detail": message}`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the application (nothing is opened until startup).

    Parameters
    ----------
    settings
        Configuration; read from ``VSL_SP_*`` environment variables if ``None``.
    """
    cfg = settings if settings is not None else Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        engine = make_engine(cfg.database_url)
        if cfg.run_migrations:
            await run_in_threadpool(upgrade, engine)
        app.state.engine = engine
        app.state.db_probe = DatabaseProbe(engine, cfg.job_heartbeat_s)
        await run_in_threadpool(app.state.db_probe.check)
        app.state.session_factory = make_session_factory(engine)
        app.state.planners = PlannerRegistry(cfg)
        app.state.scenes = SceneRegistry(
            capacity=cfg.max_live_scenes, budget_bytes=cfg.live_scenes_budget_mb << 20
        )
        cfg.artifacts_dir.mkdir(parents=True, exist_ok=True)
        if cfg.teach_on_startup:
            await run_in_threadpool(
                teach_if_needed,
                app.state.session_factory,
                cfg.teach_demos_per_skill,
                cfg.teach_seed,
                cfg.artifacts_dir,
            )
        app.state.events = EventHub(cfg.broker_url)
        await app.state.events.start()
        app.state.jobs = make_queue(cfg, app.state.session_factory, app.state.events)
        app.state.reaper = Reaper(
            cfg,
            app.state.session_factory,
            app.state.jobs,
            app.state.events.publish,
            app.state.db_probe,
        )
        app.state.reaper.start()
        try:
            yield
        finally:
            await app.state.reaper.stop()
            await run_in_threadpool(app.state.jobs.close)
            await app.state.events.stop()
            await run_in_threadpool(app.state.scenes.close_all)
            engine.dispose()

    app = FastAPI(
        title="vsl-sp",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        docs_url=None,  # served from packaged assets by services.web (no CDN)
        redoc_url=None,
    )
    app.state.settings = cfg
    install_error_handlers(app)
    app.add_middleware(BodySizeLimitMiddleware, max_bytes=cfg.max_body_bytes)
    app.add_middleware(
        RequestGuardMiddleware,
        allowed_hosts=cfg.allowed_hosts,
        cors_origins=cfg.cors_origins,
        api_key=cfg.api_key.get_secret_value() if cfg.api_key is not None else None,
        body_timeout_s=cfg.body_timeout_s,
    )
    if cfg.cors_origins:  # outermost: preflight requests are answered before the guard
        app.add_middleware(
            CORSMiddleware,
            allow_origins=cfg.cors_origins,
            allow_methods=["GET", "POST", "OPTIONS"],
            allow_headers=["Authorization", "Content-Type"],
        )
    for router in routers.ALL:
        app.include_router(router)
    web.install(app)
    _document_manual_bodies(app)
    return app


def _document_manual_bodies(app: FastAPI) -> None:
    """Add the schemas of bodies read by hand (JSON or multipart) to the OpenAPI components."""
    from fastapi.openapi.utils import get_openapi

    from services.openapi_doc import document_body_enum, document_error_responses
    from services.schemas.tasks import DemonstrationIn

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            spec = get_openapi(
                title=app.title,
                version=app.version,
                description=app.description,
                routes=app.routes,
            )
            schema = DemonstrationIn.model_json_schema(ref_template="#/components/schemas/{model}")
            components = spec.setdefault("components", {}).setdefault("schemas", {})
            components.update(schema.pop("$defs", {}))
            components["DemonstrationIn"] = schema
            document_error_responses(spec)
            document_examples(spec)
            planners = getattr(app.state, "planners", None) or PlannerRegistry(app.state.settings)
            document_body_enum(spec, "/tasks/{task_id}/plans", "post", "planner", planners.names())
            app.openapi_schema = spec
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
