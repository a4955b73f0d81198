"""Schemas of the execution endpoints."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from vsl_sp.perception.camera import CameraName

#: An execution job's status (``services.jobs.JobStatus``'s values), as stored.
ExecutionStatus = Literal["queued", "running", "succeeded", "failed", "cancelled"]


class ExecutionCreate(BaseModel):
    """``POST /plans/{id}/executions``: carry the plan out in a scene."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"scene_id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e"}]},
    )

    scene_id: str = Field(max_length=64)
    camera: CameraName | None = Field(
        default=None,
        description="The camera the executor perceives with; default: the one the plan's "
        "state was perceived with.",
    )
    record_video: bool = Field(
        default=True,
        description="Record a video of the camera and the steps' keyframes (off: neither).",
    )


class ProgressOut(BaseModel):
    """Where a running execution is (the last values once it ended)."""

    step_index: int | None = Field(default=None, description="Index of the current step.")
    plan_length: int | None = Field(
        default=None, description="Steps done plus the current one plus those still queued."
    )
    steps_done: int = 0
    action: str | None = None
    objects: list[str] = []
    sub_action: str | None = Field(
        default=None, description="reach_before, move_forward, reach_after, move_backward, retreat"
    )
    motion_s: float = Field(default=0.0, description="Robot time moved so far, seconds.")
    wall_s: float = Field(default=0.0, description="Wall-clock time since it started, seconds.")


class VideoOut(BaseModel):
    """The recorded video of an execution."""

    url: str
    media_type: str
    format: str
    codec: str
    frames: int
    fps: int
    width: int
    height: int


class KeyframesOut(BaseModel):
    """The camera image before and after one step (PNG URLs)."""

    index: int
    pre: str | None = None
    post: str | None = None


class ExecutionOut(BaseModel):
    """An execution job: status, progress, and the executor's report once it ran."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": "e4b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0",
                    "plan_id": "7b6c5d4e3f2a1b3f2a9c0e4b1d4e6f8a",
                    "scene_id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e",
                    "status": "succeeded",
                    "camera": "overhead",
                    "progress": {
                        "step_index": 0,
                        "plan_length": 1,
                        "steps_done": 1,
                        "action": "pull",
                        "objects": ["b_orange"],
                        "sub_action": None,
                        "motion_s": 9.8,
                        "wall_s": 3.1,
                    },
                    "links": {
                        "self": "/executions/e4b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0",
                        "events": "/executions/e4b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0/events",
                        "cancel": "/executions/e4b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0/cancel",
                        "video": "/executions/e4b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0/video",
                    },
                    "success": True,
                    "goal_met_perceived": True,
                    "goal_met_ground_truth": True,
                    "crossing_order": ["orange"],
                    "crossing_order_objects": ["b_orange"],
                    "order_kept": True,
                    "steps": [
                        {
                            "index": 0,
                            "action": "pull",
                            "objects": ["b_orange"],
                            "success": True,
                            "outcome": "succeeded",
                            "attempts": 1,
                            "kind": "action",
                            "destination": [0.085, -0.21],
                            "approach": [-0.985, -0.174],
                            "clearance_m": 0.031,
                            "clearing": [],
                            "bystanders_moved": [],
                        }
                    ],
                    "replans": 0,
                    "message": "",
                    "created_at": "2026-12-14T17:00:00+00:00",
                }
            ]
        }
    )

    id: str
    plan_id: str
    scene_id: str
    status: ExecutionStatus
    camera: str = "overhead"
    record_video: bool = True
    created_at: str
    started_at: str | None = None
    finished_at: str | None = None
    progress: ProgressOut = ProgressOut()
    error: str | None = Field(
        default=None, description="Why the job failed without a report (worker lost, ...)."
    )
    cancel_requested: bool = False
    links: dict[str, str] = {}
    video: VideoOut | None = None
    keyframes: list[KeyframesOut] = []
    # the executor's report (null / empty until the execution has run)
    success: bool | None = None
    goal_met_perceived: bool | None = None
    goal_met_ground_truth: bool | None = None
    crossing_order: list[str] = []
    crossing_order_objects: list[str] = []
    order_kept: bool | None = Field(
        default=None,
        description="Whether the cubes crossed the line in the task's demonstrated order "
        "(null when the plan was made without the order).",
    )
    repairs: int = Field(default=0, description="Cubes moved back after crossing too early.")
    steps: list[dict[str, Any]] = []
    replans: int = 0
    disturbed: list[str] = []
    plans: list[Any] = []
    initial_zones: dict[str, str | None] = {}
    final_zones: dict[str, str | None] = {}
    motion_s: float = 0.0
    wall_s: float = 0.0
    message: str = ""
    refined: bool = Field(
        default=False,
        description="Destinations, approaches, order and clearing moves were chosen by the "
        "geometric refinement (every step's destination, approach, clearance_m, clearing and "
        "bystanders_moved say what it chose and what happened).",
    )
    order_used: list[Any] = Field(
        default=[],
        description="The plan's actions in the order executed (clearing moves left out); "
        "a demonstrated order is never broken.",
    )
    reordered: bool = Field(
        default=False, description="An unordered step was executed ahead of the plan's order."
    )
    clearing_moves: int = Field(
        default=0,
        description='Clearing slides run (steps of kind "clearing": a cube slid along the '
        "line, its zone unchanged, to make room for the next action).",
    )
