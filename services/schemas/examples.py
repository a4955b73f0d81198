"""Examples of the OpenAPI document, made by the service's own code from real objects.

The learned task, goal, order, rules and shared domain are what
:func:`services.vsl.learn_all` (the learning every submission runs) makes of
the paper's demonstrations: Table 3's push and the four Fig. 24 pull
demonstrations (:data:`vsl_sp.planning.scenarios.FIG24_DEMONSTRATIONS`). The
perceived operation is the one cube's table position as the overhead camera's
model (:func:`vsl_sp.perception.builtin_camera`) sees it, with its zone and
distance from the nominal borderline. The skill is a DMP fitted by
:func:`services.skills.fit_skill` to a minimum-jerk reach, and the rollout is
that DMP's.

:func:`document_examples` writes them into the document's component schemas
when it is generated; each is built through its schema's own constructor, so
it validates (``tests/services/test_schema_examples.py`` checks every example of
the document against its schema).
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime
from functools import cache
from typing import Any

import numpy as np
from pydantic import BaseModel

from services.db.models import DemonstrationRow, SkillRow
from services.schemas.skills import RolloutIn, RolloutOut, SkillDetailOut, SkillOut, TeachOut
from services.schemas.tasks import (
    DemonstrationOut,
    DomainOut,
    ObjectViewOut,
    PerceivedOperation,
    RuleLearningOut,
    StoredDemonstrationOut,
    TaskModelOut,
    TaskOut,
)
from services.skills import fit_skill, rollout
from services.store import StoredDomain
from services.vsl import Learned, learn_all
from sim.scene import nominal_borderline
from vsl_sp.perception import ObjectView, builtin_camera
from vsl_sp.perception.rectify import table_to_pixel
from vsl_sp.perception.zones import CENTER_HEIGHT_M
from vsl_sp.planning.scenarios import FIG24_DEMONSTRATIONS, symbolic_demonstration
from vsl_sp.symbols import Demonstration, Zone

__all__ = ["EXAMPLES", "document_examples"]

_TASK_ID = "3f2a9c0e4b1d4e6f8a7b6c5d4e3f2a1b"
_WHEN = datetime(2026, 12, 14, 17, 0, tzinfo=UTC)
_TASK_NAME = "pull in order"


def _demo_id(index: int) -> str:
    return f"{index:02d}0e4b1d4e6f8a7b6c5d4e3f2a1b3f2a"


@cache
def _paper() -> tuple[list[Demonstration], Learned]:
    """Fig. 24's task learned as the fourth submission, after Table 3's push (another task)."""
    push = symbolic_demonstration([("push", "orange", Zone.NEAR, Zone.FAR)], {"orange": Zone.NEAR})
    pulls = [
        symbolic_demonstration([("pull", c, Zone.FAR, Zone.NEAR) for c in pulled], initial)
        for pulled, initial in FIG24_DEMONSTRATIONS
    ]
    stored = [("table 3 push", push)] + [(f"fig. 24 #{i}", d) for i, d in enumerate(pulls[:-1])]
    return pulls, learn_all(_TASK_NAME, stored, pulls[:-1], pulls[-1])


def _domain() -> DomainOut:
    pulls, learned = _paper()
    n_ops = 1 + sum(len(d.operations) for d in pulls)
    return DomainOut.of(StoredDomain(learned.domain, n_ops, 1 + len(pulls), learned.support))


def _task() -> TaskOut:
    pulls, learned = _paper()
    assert learned.task is not None and learned.rule_learning is not None
    model = TaskModelOut.of(learned.task)
    demos = [
        StoredDemonstrationOut.of(
            DemonstrationRow(
                id=_demo_id(i), index=i, camera="overhead", source="tutor",
                actions=[o.action for o in d.operations],
            ),
            d,
        )
        for i, d in enumerate(pulls)
    ]
    return TaskOut(
        id=_TASK_ID,
        name=_TASK_NAME,
        created_at=_WHEN.isoformat(),
        n_demonstrations=len(pulls),
        goal=model.goal,
        order=model.order,
        goal_learning=model.goal_learning,
        rules=RuleLearningOut.model_validate(learned.rule_learning.as_dict()),
        demonstrations=demos,
    )


def _seen(color: str, xy: tuple[float, float]) -> ObjectViewOut:
    """A cube at table ``xy`` as the overhead camera's model sees its top-face centre."""
    line = nominal_borderline()
    u, v = table_to_pixel(builtin_camera("overhead"), np.array([xy]), height=CENTER_HEIGHT_M)[0]
    d = float(line.signed_distance(xy))
    view = ObjectView(
        color=color, pixel=(float(u), float(v)), table=xy, signed_distance=d,
        distance_unit="m", zone=line.zone_of(xy), straddling=False, area_px=0.0, bbox=(0, 0, 0, 0),
    )
    return ObjectViewOut.of(view)


def _demonstration() -> DemonstrationOut:
    pulls, learned = _paper()
    assert learned.task is not None
    last = learned.labelled.operations[0]
    given = pulls[-1].operations[0]
    return DemonstrationOut(
        task_id=_TASK_ID,
        demonstration_id=_demo_id(len(pulls) - 1),
        index=len(pulls) - 1,
        operations=[
            PerceivedOperation(
                index=0, object=given.obj, color=given.color, given_action=given.action,
                action=last.action, before=given.before.value, after=given.after.value,
                pre=_seen(given.color, (0.25, -0.12)), post=_seen(given.color, (0.07, -0.12)),
            )
        ],
        task=TaskModelOut.of(learned.task),
        domain=list(_domain().actions),
    )


@cache
def _skill() -> tuple[SkillRow, RolloutIn, RolloutOut]:
    """``reach_before`` fitted to three minimum-jerk reaches of 10 cm, and one rollout."""
    t = np.linspace(0.0, 1.0, 101)
    s = 10 * t**3 - 15 * t**4 + 6 * t**5
    reach = np.stack([0.2 + 0.1 * s, -0.1 + 0.0 * s, 0.1 - 0.06 * s], axis=1)
    side = np.array([0.0, 0.01, 0.0])
    fitted = fit_skill([reach, reach + side, reach - side], 0.01, "reach_before")
    row = SkillRow(
        name="reach_before", source="demonstrations", n_demos=fitted.n_demos,
        rmse_m=fitted.rmse_m, dmp=fitted.model.to_dict(), updated_at=_WHEN,
    )
    request = RolloutIn(start=[0.1, -0.15, 0.1], goal=[0.25, -0.2, 0.04], dt=0.05)
    dt, positions = rollout(
        row.name, fitted.model, request.start, request.goal, request.duration_s, request.dt
    )
    return row, request, RolloutOut(dt=dt, positions=np.round(positions, 4).tolist())


def _skill_detail() -> SkillDetailOut:
    row = _skill()[0]
    return SkillDetailOut(**SkillOut.of(row).model_dump(), dmp=row.dmp)


def _task_model() -> TaskModelOut:
    task = _paper()[1].task
    assert task is not None
    return TaskModelOut.of(task)


EXAMPLES: dict[str, Callable[[], BaseModel]] = {
    "DomainOut": _domain,
    "TaskOut": _task,
    "TaskModelOut": _task_model,
    "DemonstrationOut": _demonstration,
    "SkillOut": lambda: SkillOut.of(_skill()[0]),
    "SkillDetailOut": _skill_detail,
    "TeachOut": lambda: TeachOut(skills=[SkillOut.of(_skill()[0])], wall_s=12.5),
    "RolloutIn": lambda: _skill()[1],
    "RolloutOut": lambda: _skill()[2],
}
"""Component schema name -> the builder of its example."""


def document_examples(spec: dict[str, Any]) -> None:
    """Set the example of every component of :data:`EXAMPLES` in ``spec``, in place."""
    components = spec.get("components", {}).get("schemas", {})
    for name, build in EXAMPLES.items():
        if name in components:
            components[name]["examples"] = [
                build().model_dump(mode="json", exclude_unset=name.endswith("In"))
            ]
