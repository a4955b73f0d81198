"""Schemas of the read-only views the dashboard uses (lists, explanations, figures)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from services.schemas.executions import ExecutionStatus

_ID = "3f2a9c0e4b1d4e6f8a7b6c5d4e3f2a1b"


class SceneSummary(BaseModel):
    """One scene in ``GET /scenes``."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"id": _ID, "seed": 3, "colors": ["orange", "green"], "created_at": "2026-12-14"}
            ]
        }
    )

    id: str
    seed: int
    colors: list[str] = Field(description="The cubes' colours, as requested.")
    created_at: str


class PlanSummary(BaseModel):
    """One plan in ``GET /plans``."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": _ID,
                    "task_id": _ID,
                    "scene_id": _ID,
                    "planner": "fast-downward",
                    "use_order": True,
                    "valid": True,
                    "n_actions": 2,
                    "created_at": "2026-12-14T17:00:00+00:00",
                }
            ]
        }
    )

    id: str
    task_id: str
    scene_id: str | None
    planner: str
    use_order: bool
    valid: bool
    n_actions: int
    created_at: str


class ExecutionSummary(BaseModel):
    """One execution in ``GET /executions``."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": _ID,
                    "plan_id": _ID,
                    "scene_id": _ID,
                    "status": "succeeded",
                    "success": True,
                    "created_at": "2026-12-14T17:00:00+00:00",
                }
            ]
        }
    )

    id: str
    plan_id: str
    scene_id: str
    status: ExecutionStatus = Field(
        description="The job's status as stored by the last change (queued, running, ...)."
    )
    success: bool | None = Field(description="Null while the execution has not finished.")
    created_at: str


class PaletteOut(BaseModel):
    """``GET /palette``: what a scene may contain and how it may be seen."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "colors": ["red", "orange"],
                    "rgb": {"red": "#d91414", "orange": "#fa7305"},
                    "cameras": ["overhead", "eye"],
                }
            ]
        }
    )

    colors: list[str]
    rgb: dict[str, str] = Field(description="Each colour as CSS hex, as the simulator renders it.")
    cameras: list[str]


class EvidenceOut(BaseModel):
    """A stored demonstration that supports a learned fact."""

    demonstration_id: str
    index: int = Field(description="0-based position of the demonstration in its task.")


class GoalEvidenceOut(EvidenceOut):
    """A demonstration whose final scene satisfies the goal, with its final zones."""

    final: dict[str, str] = Field(description="Colour -> final zone (first cube of a colour).")


class ColorGoalOut(BaseModel):
    """One colour's part of a per-colour goal."""

    color: str
    zone: str
    pddl: str
    evidence: list[EvidenceOut]


class GoalExplanationOut(BaseModel):
    """The learned goal in words and PDDL, with the demonstrations that support it."""

    words: str
    pddl: list[str]
    by_color: list[ColorGoalOut]
    evidence: list[GoalEvidenceOut]


class OrderStepExplanationOut(BaseModel):
    """One step of the learned order, grounded, with its supporting demonstrations."""

    position: int = Field(description="1-based position in the order.")
    color: str
    zone: str
    object: str = Field(description="The object symbol the step is grounded on.")
    evidence: list[EvidenceOut]


class OrderExplanationOut(BaseModel):
    """The learned order in words and as PDDL trajectory constraints."""

    words: str
    steps: list[OrderStepExplanationOut]
    pddl: list[str]
    note: str


class TaskExplanation(BaseModel):
    """``GET /tasks/{id}/explanation``: the learned goal and order in words, PDDL, evidence."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "keep all near",
                    "n_demonstrations": 3,
                    "goal": {
                        "words": "keep all objects near",
                        "pddl": ["(forall (?b - cube) (not (far ?b)))"],
                        "by_color": [],
                        "evidence": [
                            {
                                "demonstration_id": _ID,
                                "index": 0,
                                "final": {"green": "near", "orange": "near"},
                            }
                        ],
                    },
                    "order": {"words": "no order", "steps": [], "pddl": [], "note": ""},
                }
            ]
        }
    )

    name: str
    n_demonstrations: int
    goal: GoalExplanationOut
    order: OrderExplanationOut


class SkillFigure(BaseModel):
    """``GET /skills/{name}/figure``: data of a Fig. 19-like plot."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "name": "reach_after",
                    "dt": 0.01,
                    "demonstrations": [[[0.3, 0.0, 0.2], [0.32, 0.01, 0.15]]],
                    "reproductions": [[[0.31, 0.02, 0.2], [0.32, 0.01, 0.15]]],
                    "note": "",
                }
            ]
        }
    )

    name: str
    dt: float
    demonstrations: list[list[list[float]]] = Field(
        description="The recordings the stored DMP was fitted to (world metres)."
    )
    reproductions: list[list[list[float]]] = Field(
        description="The stored DMP rolled out from a shifted start towards each recording's goal."
    )
    note: str = ""


class CubePixel(BaseModel):
    """Where one cube's centre appears in a camera's image."""

    name: str
    color: str
    u: float = Field(description="Image column, pixels from the left.")
    v: float = Field(description="Image row, pixels from the top.")


class SceneView(BaseModel):
    """``GET /scenes/{id}/pixels``: the cubes in a camera's image (to click on them)."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "camera": "overhead",
                    "cubes": [{"name": "cube_green", "color": "green", "u": 321.5, "v": 118.0}],
                }
            ]
        }
    )

    camera: str
    cubes: list[CubePixel]
