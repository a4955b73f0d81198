"""Schemas of ``GET /health``."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class HealthOut(BaseModel):
    """Liveness and what the server offers."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "status": "ok",
                    "version": "0.1.0",
                    "planners": ["fast-downward", "fast-downward-opt"],
                    "default_planner": "fast-downward",
                    "database": "sqlite",
                    "queue": {"kind": "local", "reachable": True, "workers": 1},
                }
            ]
        }
    )

    status: str = Field(description="ok, or degraded when the database did not answer.")
    version: str
    planners: list[str]
    default_planner: str
    database: str
    database_error: str | None = Field(
        default=None, description="Why the database's last check failed (null: it answered)."
    )
    queue: dict[str, Any] = Field(
        default_factory=dict,
        description="Where executions are queued: kind local|rq|none, whether it is reachable.",
    )
