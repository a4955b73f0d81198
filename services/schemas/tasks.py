"""Schemas of the task endpoints (VSL).

The examples of the learned task, submission and domain are learned from the paper's
demonstrations by the service's own code (:mod:`services.schemas.examples`).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from services.codec import action_model_to_json, iso_utc
from services.db.models import DemonstrationRow, TaskRow
from services.store import StoredDomain, demonstration_of, task_model
from services.vsl import Submitted, SubmittedOperation
from vsl_sp.perception import ObjectView
from vsl_sp.perception.camera import CameraName
from vsl_sp.symbols import ActionModel, Demonstration, OrderStep, Rule, TaskGoal, TaskModel

ActionName = Literal["pull", "push"]
GoalLearningName = Literal["rules", "final_state"]
SourceName = Literal["tutor", "robot"]


class TaskCreate(BaseModel):
    """``POST /tasks``."""

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"name": "keep all near"}]}
    )

    name: str = Field(min_length=1, max_length=200, pattern=r"^[^\x00]*$")
    goal_learning: GoalLearningName = Field(
        default="rules",
        description="'rules': the paper's rule learner (eq. 10); 'final_state': the "
        "consensus of the demonstrations' final states.",
    )


class TaskCreated(BaseModel):
    """The new task."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"id": "3f2a9c0e4b1d4e6f8a7b6c5d4e3f2a1b", "name": "x"}]}
    )

    id: str
    name: str
    goal_learning: GoalLearningName = "rules"


class OperationIn(BaseModel):
    """One operation of a demonstration: the tutor's label and the two observations."""

    model_config = ConfigDict(extra="forbid")

    action: ActionName | None = Field(
        default=None, description="'pull', 'push', or null to identify it from the effect."
    )
    pre_png: str = Field(description="Base64 PNG seen before the operation.")
    post_png: str = Field(description="Base64 PNG seen after the operation.")


class DemonstrationIn(BaseModel):
    """``POST /tasks/{id}/demonstrations`` (JSON form)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "camera": "overhead",
                    "operations": [
                        {"action": "pull", "pre_png": "iVBORw0KGgo...", "post_png": "iVBORw0..."}
                    ],
                }
            ]
        },
    )

    camera: CameraName = "overhead"
    operations: list[OperationIn] = Field(min_length=1, max_length=64)


class ObjectViewOut(BaseModel):
    """Perception's view of one object in one image."""

    color: str
    zone: str | None = Field(description="'far', 'near', or null when straddling the line.")
    pixel: list[float] = Field(description="Top-face centre (u, v), pixels.")
    table: list[float] | None = Field(
        description="Table-plane (x, y), metres, with a camera model."
    )
    straddling: bool
    signed_distance: float
    distance_unit: str

    @classmethod
    def of(cls, view: ObjectView) -> ObjectViewOut:
        """The API view of a perceived object."""
        return cls.model_validate(view.to_json())


class PerceivedOperation(BaseModel):
    """What perception extracted from one operation."""

    index: int
    object: str = Field(description="Object symbol within the demonstration, e.g. 'b_orange'.")
    color: str
    given_action: str | None
    action: str | None = Field(description="The action: the label given, or identified.")
    before: str = Field(description="'far' or 'near' before the operation.")
    after: str
    pre: ObjectViewOut = Field(description="The moved object in the pre image (pixel, table).")
    post: ObjectViewOut

    @classmethod
    def of(cls, op: SubmittedOperation) -> PerceivedOperation:
        """The API view of one accepted operation."""
        return cls(
            index=op.index,
            object=op.given.obj,
            color=op.given.color,
            given_action=op.given.action,
            action=op.labelled.action,
            before=op.given.before.value,
            after=op.given.after.value,
            pre=ObjectViewOut.of(op.pair.moved.pre),
            post=ObjectViewOut.of(op.pair.moved.post),
        )


class ActionModelOut(BaseModel):
    """A learned lifted action (STRIPS with negative preconditions)."""

    name: str
    parameters: list[str]
    pre_pos: list[list[str]]
    pre_neg: list[list[str]]
    add: list[list[str]]
    delete: list[list[str]]

    @classmethod
    def of(cls, model: ActionModel) -> ActionModelOut:
        """The API view of an action model (atoms sorted)."""
        return cls.model_validate(action_model_to_json(model))


class GoalOut(BaseModel):
    """A learned goal: every object in one zone, or per colour."""

    all_objects: str | None = Field(description="'far' or 'near' if every object ends there.")
    by_color: list[tuple[str, str]] = Field(description="(colour, zone) pairs.")

    @classmethod
    def of(cls, goal: TaskGoal) -> GoalOut:
        """The API view of a goal."""
        return cls(
            all_objects=goal.all_objects.value if goal.all_objects else None,
            by_color=[(c, z.value) for c, z in goal.by_color],
        )


class OrderStepOut(BaseModel):
    """One step of a learned order: a cube of this colour reaches this zone."""

    color: str
    zone: str

    @classmethod
    def of(cls, step: OrderStep) -> OrderStepOut:
        """The API view of an order step."""
        return cls(color=step.color, zone=step.zone.value)


class ConditionOut(BaseModel):
    """The right part of a rule: ``<B_color is zone>``."""

    color: str
    zone: str


class RuleOut(BaseModel):
    """A learned rule (eq. 10); ``color`` null once the colour is eliminated (``<B? -> near>``)."""

    color: str | None
    zone: str
    conditions: list[ConditionOut]
    text: str = Field(description="The paper's notation, e.g. '<B_green -> near> IF ...'.")

    @classmethod
    def of(cls, rule: Rule) -> RuleOut:
        """The API view of a rule."""
        return cls(color=rule.color, zone=rule.zone.value,
                   conditions=[ConditionOut(color=c.color, zone=c.zone.value)
                               for c in rule.conditions],
                   text=str(rule))


class ExtractedRuleOut(BaseModel):
    """One rule as extracted from one operation (``r_i^j``), before elimination."""

    name: str = Field(description="r_i^j: the j-th operation of the i-th demonstration.")
    rule: str
    color: str | None
    zone: str
    conditions: list[ConditionOut]
    demonstration: str
    operation: int
    object: str
    superseded: bool


class EliminatedByOut(BaseModel):
    """What one demonstration's rules said about an eliminated condition."""

    demonstration: str
    zone: str = Field(description="'far', 'near', or 'absent' (colour not in that scene).")


class EliminationOut(BaseModel):
    """A condition eliminated from the rules of one left part, and by which demonstrations."""

    rule: str
    condition: str
    by: list[EliminatedByOut]
    text: str


class RuleLearningOut(BaseModel):
    """The rule learner's record for a task: extraction, elimination, why (not) generalized."""

    extracted: list[ExtractedRuleOut]
    eliminations: list[EliminationOut]
    rules: list[str]
    color_eliminated: bool
    notes: list[str]


class TaskModelOut(BaseModel):
    """What VSL learned about one task."""

    goal: GoalOut
    order: list[OrderStepOut]
    n_demonstrations: int
    goal_learning: GoalLearningName
    rules: list[RuleOut]

    @classmethod
    def of(cls, model: TaskModel) -> TaskModelOut:
        """The API view of a learned task."""
        return cls(
            goal=GoalOut.of(model.goal),
            order=[OrderStepOut.of(s) for s in model.order],
            n_demonstrations=model.n_demonstrations,
            goal_learning=model.goal_learning.value,
            rules=[RuleOut.of(r) for r in model.rules],
        )


class DemonstrationOut(BaseModel):
    """Result of a demonstration submission."""

    task_id: str
    demonstration_id: str
    index: int
    operations: list[PerceivedOperation]
    task: TaskModelOut | None
    domain: list[ActionModelOut]

    @classmethod
    def of(cls, submitted: Submitted) -> DemonstrationOut:
        """The API view of an accepted submission."""
        return cls(
            task_id=submitted.task_id,
            demonstration_id=submitted.demonstration_id,
            index=submitted.index,
            operations=[PerceivedOperation.of(o) for o in submitted.operations],
            task=TaskModelOut.of(submitted.task) if submitted.task is not None else None,
            domain=[ActionModelOut.of(m) for m in submitted.domain.values()],
        )


class OperationOut(BaseModel):
    """One stored operation of a demonstration."""

    object: str
    color: str
    given_action: str | None
    action: str | None
    before: str
    after: str
    source: SourceName = Field(default="tutor", description="Who performed it: the tutor, "
                               "or the robot trying its own skills (POST /skills/explore).")


class StoredDemonstrationOut(BaseModel):
    """One stored demonstration of a task."""

    id: str
    index: int
    camera: str
    source: SourceName = Field(description="Who performed it: the tutor, or the robot itself.")
    operations: list[OperationOut]

    @classmethod
    def of(cls, row: DemonstrationRow, demonstration: Demonstration) -> StoredDemonstrationOut:
        """The API view of a stored demonstration (its identified actions included)."""
        return cls(
            id=row.id,
            index=row.index,
            camera=row.camera,
            source="robot" if row.source == "robot" else "tutor",
            operations=[
                OperationOut(
                    object=o.obj,
                    color=o.color,
                    given_action=o.action,
                    action=action,
                    before=o.before.value,
                    after=o.after.value,
                    source="robot" if row.source == "robot" else "tutor",
                )
                for o, action in zip(demonstration.operations, row.actions, strict=True)
            ],
        )


class TaskOut(BaseModel):
    """``GET /tasks/{id}``."""

    id: str
    name: str
    created_at: str
    n_demonstrations: int
    goal: GoalOut | None
    order: list[OrderStepOut]
    goal_learning: GoalLearningName
    rules: RuleLearningOut | None = Field(
        description="The rule learner's record (goal_learning 'rules'): every extracted rule, "
        "which demonstrations eliminated which condition, the learned rules, and why the "
        "colour was (not) eliminated."
    )
    demonstrations: list[StoredDemonstrationOut]

    @classmethod
    def of(cls, row: TaskRow) -> TaskOut:
        """The API view of a stored task (its demonstrations loaded)."""
        model = task_model(row)
        recorded = (row.model or {}).get("rule_learning")
        return cls(
            id=row.id,
            name=row.name,
            created_at=iso_utc(row.created_at),
            n_demonstrations=len(row.demonstrations),
            goal=GoalOut.of(model.goal) if model else None,
            order=[OrderStepOut.of(s) for s in model.order] if model else [],
            goal_learning="final_state" if row.goal_learning == "final_state" else "rules",
            rules=RuleLearningOut.model_validate(recorded) if recorded else None,
            demonstrations=[
                StoredDemonstrationOut.of(d, demonstration_of(d)) for d in row.demonstrations
            ],
        )


class DomainOut(BaseModel):
    """``GET /domain``: the shared action library learned from every task."""

    n_operations: int
    actions: list[ActionModelOut]
    support: dict[str, dict[str, dict[str, dict[str, int]]]] = Field(
        default_factory=dict,
        description="Per action, per precondition and effect literal, how many operations "
        "of each source (tutor, robot) support it: {action: {'preconditions' | 'effects': "
        "{literal: {source: count}}}}.",
    )

    @classmethod
    def of(cls, domain: StoredDomain) -> DomainOut:
        """The API view of the stored shared domain."""
        return cls(
            n_operations=domain.n_operations,
            actions=[ActionModelOut.of(m) for m in domain.models.values()],
            support=domain.support,
        )
