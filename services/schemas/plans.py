"""Schemas of the plan endpoints (SP)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from services.schemas.tasks import ObjectViewOut
from vsl_sp.perception.camera import CameraName

_PLAN_EXAMPLE: dict[str, Any] = {
    "id": "7b6c5d4e3f2a1b3f2a9c0e4b1d4e6f8a",
    "task_id": "3f2a9c0e4b1d4e6f8a7b6c5d4e3f2a1b",
    "scene_id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e",
    "planner": "fast-downward",
    "use_order": True,
    "actions": [{"name": "pull", "objects": ["b_orange"]}],
    "valid": True,
    "state": {"zones": {"b_orange": "far"}, "colors": {"b_orange": "orange"}},
    "goal": ["(not (far b_orange))"],
    "constraints": [],
    "notes": [],
    "timings": {"perception": 0.05, "ground": 0.001, "planner_total": 0.08, "total": 0.2},
    "files": {
        "domain.pddl": "/plans/7b6c2d9e0f1a4b3c5d6e7f8091a2b3c4/domain.pddl",
        "problem.pddl": "/plans/7b6c2d9e0f1a4b3c5d6e7f8091a2b3c4/problem.pddl",
        "plan.txt": "/plans/7b6c2d9e0f1a4b3c5d6e7f8091a2b3c4/plan.txt",
    },
    "created_at": "2026-12-14T17:00:00+00:00",
}


class PlanCreate(BaseModel):
    """``POST /tasks/{id}/plans``: plan the task on a perceived scene."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "scene_id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e",
                    "camera": "overhead",
                    "use_order": True,
                    "planner": "fast-downward",
                    "timeout_s": 30,
                }
            ]
        },
    )

    scene_id: str | None = Field(default=None, max_length=64)
    observation_png: str | None = Field(default=None, description="Base64 PNG of the scene.")
    camera: CameraName = "overhead"
    use_order: bool = Field(default=True, strict=True)
    order_encoding: Literal["constraints", "preconditions"] = Field(
        default="constraints",
        description="How the order is kept (with use_order): 'constraints', PDDL 3.0 "
        "trajectory constraints from the demonstrated order; 'preconditions', the rules' "
        "remaining conditions as action preconditions ('pull green IF orange is near', "
        "paper Fig. 24; tasks with goal_learning 'rules').",
    )
    planner: str | None = Field(default=None, max_length=100)
    timeout_s: float | None = Field(default=None, strict=True, gt=0, le=3600, allow_inf_nan=False)

    @model_validator(mode="after")
    def _one_source(self) -> PlanCreate:
        if (self.scene_id is None) == (self.observation_png is None):
            raise ValueError("give exactly one of scene_id and observation_png")
        return self


class PlanStepOut(BaseModel):
    """One step of a plan: a learned action on an object."""

    name: str = Field(description="The action, e.g. 'pull'.")
    objects: list[str] = Field(description="Its arguments, e.g. ['b_orange'].")


class PerceivedObjectOut(ObjectViewOut):
    """One object of the perceived scene, with the symbol the plan names it by."""

    object: str


class PlanStateOut(BaseModel):
    """The state the plan starts from, as perceived."""

    zones: dict[str, str] = Field(description="Object symbol -> 'far' or 'near'.")
    colors: dict[str, str | None] = Field(description="Object symbol -> colour.")
    objects: list[PerceivedObjectOut] = Field(
        default=[], description="What perception saw (plans stored before it was kept: empty)."
    )


class PlanOut(BaseModel):
    """A validated plan."""

    model_config = ConfigDict(json_schema_extra={"examples": [_PLAN_EXAMPLE]})

    id: str
    task_id: str
    scene_id: str | None
    planner: str
    use_order: bool
    order_encoding: str = "constraints"
    camera: str = Field(
        default="overhead",
        description="The camera the state was perceived "
        "with; executions perceive with it unless they say otherwise.",
    )
    actions: list[PlanStepOut] = Field(description="The primitive steps the robot executes.")
    valid: bool
    state: PlanStateOut = Field(description="The perceived initial state.")
    goal: list[str]
    constraints: list[str]
    notes: list[str]
    timings: dict[str, float]
    files: dict[str, str] = Field(
        description="API links (paths from the API root) of the plan's files, by file name."
    )
    created_at: str
