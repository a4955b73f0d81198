"""Schemas of the skill endpoints (IL: DMPs).

The examples of the skills, the rollout and teaching come from a real fitted DMP
(:mod:`services.schemas.examples`).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from services.codec import iso_utc
from services.db.models import SkillRow
from services.schemas.tasks import DomainOut
from vsl_sp.dmp import DmpModel
from vsl_sp.perception.camera import CameraName

#: Largest coordinate magnitude accepted, metres (the arm reaches about one metre).
MAX_COORD_M = 10.0

#: Sampling period bounds, seconds.
MIN_DT_S = 1e-4
MAX_DT_S = 1.0

Coordinate = Annotated[
    float,
    Field(
        strict=True,
        ge=-MAX_COORD_M,
        le=MAX_COORD_M,
        allow_inf_nan=False,
        description="Metres.",
    ),
]
Point = list[Coordinate]


class SkillDemonstrationsIn(BaseModel):
    """``POST /skills/{name}/demonstrations``: palm trajectories to fit a DMP to."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "dt": 0.002,
                    "trajectories": [
                        [[0.30, -0.10, 0.05], [0.31, -0.10, 0.05], [0.32, -0.10, 0.05]]
                    ],
                }
            ]
        },
    )

    dt: float = Field(
        strict=True, ge=MIN_DT_S, le=MAX_DT_S, description="Sampling period, seconds."
    )
    trajectories: list[list[Point]] = Field(
        min_length=1, max_length=100, description="World-frame palm positions [x, y, z], metres."
    )


class SkillOut(BaseModel):
    """A stored skill."""

    name: str
    n_demos: int
    rmse_m: float
    source: str
    n_basis: int
    duration_s: float
    dt: float
    start: list[float]
    goal: list[float]
    updated_at: str

    @classmethod
    def of(cls, row: SkillRow) -> SkillOut:
        """The API summary of a stored skill."""
        model = DmpModel.from_dict(row.dmp)
        return cls(
            name=row.name,
            n_demos=row.n_demos,
            rmse_m=row.rmse_m,
            source=row.source,
            n_basis=model.config.n_basis,
            duration_s=model.tau,
            dt=model.dt,
            start=[float(v) for v in model.start],
            goal=[float(v) for v in model.goal],
            updated_at=iso_utc(row.updated_at),
        )


class SkillDetailOut(SkillOut):
    """A stored skill with its DMP parameters."""

    dmp: dict[str, Any]


class RolloutIn(BaseModel):
    """``POST /skills/{name}/rollout``."""

    model_config = ConfigDict(extra="forbid")

    start: Point | None = Field(default=None, min_length=3, max_length=3)
    goal: Point | None = Field(default=None, min_length=3, max_length=3)
    duration_s: float | None = Field(default=None, strict=True, gt=0, le=600)
    dt: float | None = Field(default=None, strict=True, ge=MIN_DT_S, le=MAX_DT_S)


class RolloutOut(BaseModel):
    """A generated palm trajectory."""

    dt: float
    positions: list[Point]


class TeachIn(BaseModel):
    """``POST /skills/teach``: kinesthetic teaching of the four sub-actions in the simulator."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"demos_per_skill": 5, "seed": 0}]}
    )

    demos_per_skill: int = Field(default=5, strict=True, ge=1, le=20)
    seed: int = Field(default=0, strict=True, ge=0, le=2**31 - 1)


class TeachOut(BaseModel):
    """The skills taught."""

    skills: list[SkillOut]
    wall_s: float


class ExploreIn(BaseModel):
    """``POST /skills/explore``: the robot tries its own skills on a scene (paper, Fig. 20)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"scene_id": "5b1d4e6f8a7b6c5d4e3f2a1b3f2a9c0e",
                                         "trials": 4}]},
    )

    scene_id: str = Field(max_length=64, description="The scene the robot explores.")
    trials: int = Field(default=4, ge=1, le=20, description="Trials (pull a far cube, push a "
                        "near one, alternating).")
    camera: CameraName = Field(default="overhead",
                                               description="The camera the robot perceives with.")
    seed: int = Field(default=0, ge=0, le=2**31 - 1, description="Which cube is tried.")


class TrialOut(BaseModel):
    """One trial of the robot's own skills."""

    index: int
    action: str
    object: str
    color: str
    outcome: Literal["crossed", "not_crossed", "nothing_moved", "other_moved", "several_moved",
                     "skill_failed", "unperceived", "refused"] = Field(
        description="'crossed': learned from (stored as a robot demonstration); anything "
        "else: stored as a failed trial, it teaches nothing."
    )
    before: str | None
    after: str | None
    message: str
    demonstration_id: str | None


class ExploreOut(BaseModel):
    """What the exploration did and the domain learned with it."""

    task_id: str = Field(description="The dedicated exploration task.")
    scene_id: str
    camera: str
    n_trials: int
    n_crossed: int
    trials: list[TrialOut]
    domain: DomainOut
