"""Schemas of the scene endpoints (the simulated world)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from services.schemas.tasks import ActionName
from sim.palette import color_names
from vsl_sp.perception.camera import CameraName


class ObjectIn(BaseModel):
    """One cube: a colour and either a zone or an explicit position (or neither: random zone)."""

    model_config = ConfigDict(extra="forbid")

    color: str = Field(
        min_length=1,
        max_length=32,
        description="Palette colour name.",
        json_schema_extra={"enum": list(color_names())},
    )
    zone: Literal["far", "near"] | None = None
    x: float | None = Field(
        default=None, strict=True, allow_inf_nan=False, description="World x, metres."
    )
    y: float | None = Field(
        default=None, strict=True, allow_inf_nan=False, description="World y, metres."
    )

    @model_validator(mode="after")
    def _both_or_neither(self) -> ObjectIn:
        if (self.x is None) != (self.y is None):
            raise ValueError("give both x and y, or neither")
        return self


class SceneCreate(BaseModel):
    """``POST /scenes``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "objects": [
                        {"color": "orange", "zone": "far"},
                        {"color": "green", "x": 0.05, "y": -0.2},
                    ],
                    "seed": 3,
                    "borderline_offset": 0.0,
                }
            ]
        },
    )

    objects: list[ObjectIn] = Field(min_length=1, max_length=10)
    seed: int = Field(default=0, strict=True, ge=0, le=2**31 - 1)
    borderline_offset: float = Field(
        default=0.0, strict=True, allow_inf_nan=False, description="Metres."
    )
    borderline_tilt_deg: float = Field(default=0.0, strict=True, allow_inf_nan=False)
    light_scale: float = Field(default=1.0, strict=True, gt=0.0, le=4.0)


class ObjectOut(BaseModel):
    """Ground truth of one cube."""

    name: str = Field(description="Body name, e.g. 'cube_orange'.")
    color: str
    x: float = Field(description="World x of the centre, metres.")
    y: float
    yaw: float = Field(description="Rotation about world z, radians.")
    zone: str | None = Field(description="'far', 'near', or null when straddling the line.")
    signed_distance_m: float


class SceneOut(BaseModel):
    """A scene and its ground truth."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e",
                    "seed": 3,
                    "borderline_offset": 0.0,
                    "borderline_tilt_deg": 0.0,
                    "objects": [
                        {
                            "name": "cube_orange",
                            "color": "orange",
                            "x": 0.23,
                            "y": -0.12,
                            "yaw": 0.0,
                            "zone": "far",
                            "signed_distance_m": 0.08,
                        }
                    ],
                }
            ]
        }
    )

    id: str
    seed: int
    borderline_offset: float
    borderline_tilt_deg: float
    objects: list[ObjectOut]


class TutorIn(BaseModel):
    """``POST /scenes/{id}/tutor``: the tutor moves one cube across the line."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"action": "pull", "object": "orange"}]},
    )

    action: ActionName | None = Field(
        default=None, description="'push' (near->far), 'pull' (far->near), null: the other side."
    )
    object: str = Field(min_length=1, max_length=64, description="Colour, 'green_2', or body.")
    camera: CameraName = "overhead"


class TutorOut(BaseModel):
    """The demonstrated operation: observations before and after, and the ground truth."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "action": "pull",
                    "object": "cube_orange",
                    "color": "orange",
                    "camera": "overhead",
                    "pre_png": "iVBORw0KGgo...",
                    "post_png": "iVBORw0KGgo...",
                    "before": {"x": 0.23, "y": -0.12, "zone": "far"},
                    "after": {"x": 0.08, "y": -0.15, "zone": "near"},
                    "objects": [],
                }
            ]
        }
    )

    action: str
    object: str
    color: str
    camera: str
    pre_png: str = Field(description="Base64 PNG before the operation.")
    post_png: str = Field(description="Base64 PNG after the operation.")
    before: dict[str, float | str | None]
    after: dict[str, float | str | None]
    objects: list[ObjectOut] = Field(description="Ground truth of every cube afterwards.")
