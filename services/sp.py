"""SP behind the plan endpoints: perceive the current state, ground, plan, write the files.

The current state always comes from perception (of a scene's camera or of a
given observation), never from the simulator's ground truth. Files go under
``<artifacts_dir>/plans/<plan id>/`` where the plan id is generated here:
no request string ever reaches a path.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import UTC
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from services import store
from services.codec import iso_utc, plan_steps_to_json, state_to_json
from services.db.models import PlanRow, new_id
from services.errors import ConflictError
from services.images import decode_upload, encode_png
from services.planners import VSL_PLANNER, PlannerRegistry
from services.scenes import SceneRegistry, check_camera, live_scene
from services.settings import Settings
from services.store import StoredDomain
from services.vsl import stored_domain
from vsl_sp.errors import InvalidPlanError, PlanningError, StraddlingObjectError, VslError
from vsl_sp.learning import reproduce
from vsl_sp.perception import (
    CameraModel,
    SceneObservation,
    annotate,
    builtin_camera,
    perceive_scene,
)
from vsl_sp.planning import (
    PddlFiles,
    PlanningTask,
    Provenance,
    build_task,
    plan,
    validate_plan,
    write_pddl,
)
from vsl_sp.planning.preconditions import precondition_task, primitive_steps
from vsl_sp.symbols import (
    ActionModel,
    Demonstration,
    PlanStep,
    SymbolicState,
    TaskModel,
    Zone,
    assign_symbols,
)

log = logging.getLogger("services")


@dataclass(frozen=True)
class PerceivedState:
    """The symbolic state of a scene as perception saw it.

    Attributes
    ----------
    state
        Objects (symbols numbered per colour in perception's order), far atoms, colours.
    observation
        What perception saw (objects with pixels/table positions, borderline).
    image
        The RGB image perceived, shape (H, W, 3) uint8.
    """

    state: SymbolicState
    observation: SceneObservation
    image: NDArray[np.uint8] = field(repr=False)

    def objects_json(self) -> list[dict[str, object]]:
        """Each perceived object with its symbol."""
        symbols = assign_symbols(o.color for o in self.observation.objects)
        return [
            {"object": s, **o.to_json()}
            for s, o in zip(symbols, self.observation.objects, strict=True)
        ]


@dataclass(frozen=True)
class PlanOutcome:
    """A validated plan and everything written for it.

    Attributes
    ----------
    task
        The grounded planning task (goal, order constraints).
    steps
        The plan.
    planner
        Planner name used.
    timings
        Seconds per phase (perception, grounding, PDDL writing, planner phases, total).
    files
        PDDL domain and problem text.
    plan_text
        The plan in IPC format, one ``(action obj)`` per line.
    """

    task: PlanningTask
    steps: tuple[PlanStep, ...]
    planner: str
    timings: dict[str, float]
    files: PddlFiles
    plan_text: str


def perceive_state(image: NDArray[np.uint8], camera: CameraModel | None) -> PerceivedState:
    """Perceive ``image`` into a symbolic state.

    Raises
    ------
    StraddlingObjectError
        An object lies on the borderline (no zone: the state is not symbolic).
    PerceptionError
        Unusable image, no borderline.
    """
    obs = perceive_scene(image, camera)
    symbols = assign_symbols(o.color for o in obs.objects)
    zones: dict[str, Zone] = {}
    colors: dict[str, str] = {}
    for sym, view in zip(symbols, obs.objects, strict=True):
        if view.zone is None:
            raise StraddlingObjectError(
                f"the {view.color} cube straddles the borderline: its zone is unknown, "
                "so the state cannot be planned from",
                details={"color": view.color, "pixel": list(view.pixel)},
            )
        zones[sym] = view.zone
        colors[sym] = view.color
    return PerceivedState(SymbolicState.from_zones(zones, colors), obs, image)


def plan_text(steps: Sequence[PlanStep]) -> str:
    """IPC plan text: one ``(name args)`` per line and a unit-cost comment."""
    lines = [str(s) for s in steps]
    lines.append(f"; cost = {len(steps)} (unit cost)")
    return "\n".join(lines) + "\n"


def _vsl_replay(
    task: PlanningTask,
    demos: Sequence[Demonstration],
    state: SymbolicState,
    domain: Mapping[str, ActionModel],
) -> tuple[PlanStep, ...]:
    """The internal VSL planner: replay the newest demonstration that reproduces validly."""
    last: VslError | None = None
    for demo in reversed(demos):
        try:
            steps = reproduce(demo, state, domain)
        except VslError as exc:
            last = exc
            continue
        report = validate_plan(task, steps)
        if report.valid:
            return steps
        last = InvalidPlanError(
            f"replaying the demonstration does not solve this scene: {report.summary()}"
        )
    assert last is not None
    raise PlanningError(
        f"the VSL planner cannot reproduce any demonstration on this scene: {last.message}",
        details={"reason": last.code},
    )


def check_task_colors_present(task_model: TaskModel, state: SymbolicState) -> None:
    """Refuse a colour-specific task on a scene with none of its colours.

    A task whose goal names colours (``by_color``, no "every object" zone)
    and whose order names colours means nothing on a scene holding none of
    them: planning it would give an empty, trivially valid plan. A task over
    every object (keep all near) applies to any scene.

    Raises
    ------
    PlanningError
        Not one of the task's colours is in ``state`` (422 at the edge).
    """
    if task_model.goal.all_objects is not None:
        return
    wanted = {c for c, _ in task_model.goal.by_color} | {o.color for o in task_model.order}
    present = set(state.colors.values())
    if wanted and not wanted & present:
        raise PlanningError(
            f"the task {task_model.name!r} is about the colours {', '.join(sorted(wanted))}, "
            f"none of which is in this scene (it holds "
            f"{', '.join(sorted(present)) or 'no objects'}): there is nothing to plan",
            details={"task_colors": sorted(wanted), "scene_colors": sorted(present)},
        )


def plan_provenance(db: Session, task_id: str, domain: StoredDomain) -> Provenance:
    """Where a plan's task came from, as stored: its demonstrations, the newest's time
    (UTC, to the second) and the operations each action of ``domain`` was learned from."""
    count, newest = store.task_learned(db, task_id)
    learned_at = None
    if newest is not None:
        moment = newest if newest.tzinfo is not None else newest.replace(tzinfo=UTC)
        learned_at = iso_utc(moment.astimezone(UTC).replace(microsecond=0))
    return Provenance(demonstrations=count, learned_at=learned_at, operations=domain.operations)


def make_plan(
    domain: Mapping[str, ActionModel],
    task_model: TaskModel,
    demos: Sequence[Demonstration],
    state: SymbolicState,
    *,
    planner: str,
    registry: PlannerRegistry,
    timeout_s: float,
    use_order: bool,
    order_encoding: str = "constraints",
    provenance: Provenance | None = None,
) -> PlanOutcome:
    """Ground the task on ``state`` and find a validated plan.

    ``provenance`` (how many demonstrations, when, the operations of each
    action) is printed in the PDDL files' comments (:func:`plan_provenance`).

    With ``order_encoding="preconditions"`` (and ``use_order``) the rules the
    task kept conditions in are written as action preconditions instead of
    trajectory constraints (paper, Fig. 24:
    :func:`vsl_sp.planning.preconditions.precondition_task`); the plan's steps
    are then the primitive actions the robot executes (``pull-green b_green
    b_orange`` is ``pull b_green``), its text the planner's own plan.

    Raises
    ------
    UnsolvableError, PlannerTimeoutError, PlannerFailedError, InvalidPlanError
        No valid plan (422 at the edge).
    PlanningError
        A colour-specific task on a scene with none of its colours
        (:func:`check_task_colors_present`).
    """
    check_task_colors_present(task_model, state)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    if use_order and order_encoding == "preconditions":
        ptask = precondition_task(domain, state, task_model, provenance=provenance)
    else:
        ptask = build_task(domain, state, task_model, use_order=use_order,
                           provenance=provenance)
    timings["ground"] = time.perf_counter() - t0
    t = time.perf_counter()
    files = write_pddl(ptask)
    timings["pddl_write"] = time.perf_counter() - t
    if planner == VSL_PLANNER:
        t = time.perf_counter()
        steps = _vsl_replay(ptask, demos, state, domain)
        timings["replay"] = time.perf_counter() - t
    else:
        result = plan(ptask, planner, timeout_s, external=registry.external).raise_for_status()
        timings.update({f"planner_{k}": float(v) for k, v in result.timings.items()})
        timings["plan_total"] = time.perf_counter() - t0
        return PlanOutcome(ptask, tuple(primitive_steps(ptask, result.steps)), planner, timings,
                           files, plan_text(result.steps))
    timings["plan_total"] = time.perf_counter() - t0
    return PlanOutcome(ptask, tuple(steps), planner, timings, files, plan_text(steps))


#: Writes the (slow to encode) observation images after the answer has gone out.
_IMAGE_WRITER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="artifacts")


def _write_images(folder: Path, perceived: PerceivedState) -> None:
    try:
        (folder / "observation.png").write_bytes(encode_png(perceived.image))
        annotated = annotate(perceived.image, perceived.observation)
        (folder / "observation_annotated.png").write_bytes(encode_png(annotated))
    except Exception:  # a full disk must not break planning; say so in the log
        log.exception("could not write the observation images to %s", folder)


def flush_artifacts() -> None:
    """Wait until every queued observation image is written (tests, shutdown)."""
    _IMAGE_WRITER.submit(lambda: None).result()


def write_artifacts(
    root: Path,
    plan_id: str,
    outcome: PlanOutcome,
    perceived: PerceivedState | None,
) -> dict[str, str]:
    """Write the plan's files under ``root/plans/<plan_id>/``; returns name -> path.

    The PDDL and plan texts are written before this returns; the observation
    images (plain and annotated) are queued and written just after (see
    :func:`flush_artifacts`). ``plan_id`` must be a generated hex id (checked).
    """
    if not (len(plan_id) == 32 and all(c in "0123456789abcdef" for c in plan_id)):
        raise ValueError(f"not a generated id: {plan_id!r}")
    folder = root.resolve() / "plans" / plan_id
    folder.mkdir(parents=True, exist_ok=True)
    out: dict[str, str] = {}
    for name, text in (
        ("domain.pddl", outcome.files.domain),
        ("problem.pddl", outcome.files.problem),
        ("plan.txt", outcome.plan_text),
    ):
        (folder / name).write_text(text, encoding="utf-8")
        out[name] = str(folder / name)
    if perceived is not None:
        out["observation.png"] = str(folder / "observation.png")
        out["observation_annotated.png"] = str(folder / "observation_annotated.png")
        _IMAGE_WRITER.submit(_write_images, folder, perceived)
    return out


def plan_task(
    db: Session,
    scenes: SceneRegistry,
    planners: PlannerRegistry,
    settings: Settings,
    task_id: str,
    *,
    scene_id: str | None,
    observation_png: str | None,
    camera: str,
    use_order: bool,
    planner: str | None,
    timeout_s: float | None,
    order_encoding: str = "constraints",
) -> PlanRow:
    """Perceive the scene's camera (or the given image), ground the learned task, plan, store.

    The state is what perception sees, not the simulator's ground truth; the
    domain and the task's model are the stored ones. The plan is validated
    before it is stored; no valid plan raises (``unsolvable``, ``planner_timeout``...).

    Raises
    ------
    ConflictError
        The task has no demonstrations yet.
    """
    t0 = time.perf_counter()
    task = store.get_task_row(db, task_id)
    resolved = planners.resolve(planner)
    task_model = store.task_model(task)
    if task_model is None:
        raise ConflictError(f"task {task.id} has no demonstrations yet: nothing to plan")
    camera = check_camera(camera)
    timeout = min(timeout_s or settings.planner_timeout_s, settings.max_planner_timeout_s)
    t = time.perf_counter()
    if scene_id is not None:
        live = live_scene(db, scenes, scene_id)
        image, cam = live.run(lambda sim: (sim.observe(camera), sim.camera_model(camera)))
    else:
        assert observation_png is not None
        image = decode_upload(observation_png, name="observation_png")
        cam = builtin_camera(camera)
    t_obs = time.perf_counter() - t
    t = time.perf_counter()
    perceived = perceive_state(image, cam)
    t_perc = time.perf_counter() - t
    domain = stored_domain(db)
    outcome = make_plan(
        domain.models,
        task_model,
        [d.demonstration for d in store.demonstrations(db, task.id)],
        perceived.state,
        planner=resolved,
        registry=planners,
        timeout_s=timeout,
        use_order=use_order,
        order_encoding=order_encoding,
        provenance=plan_provenance(db, task.id, domain),
    )
    plan_id = new_id()
    files = write_artifacts(settings.artifacts_dir, plan_id, outcome, perceived)
    timings = {"observe": t_obs, "perception": t_perc, **outcome.timings}
    timings["total"] = time.perf_counter() - t0
    state: dict[str, Any] = state_to_json(perceived.state)
    state["objects"] = perceived.objects_json()
    row = store.add_plan(
        db,
        id=plan_id,
        task_id=task.id,
        scene_id=scene_id,
        planner=resolved,
        use_order=use_order,
        valid=True,
        actions=plan_steps_to_json(outcome.steps),
        state=state,
        timings={k: round(v, 6) for k, v in timings.items()},
        domain_pddl=outcome.files.domain,
        problem_pddl=outcome.files.problem,
        plan_text=outcome.plan_text,
        details={
            "goal": [str(g) for g in outcome.task.goal],
            "constraints": [str(c) for c in outcome.task.constraints],
            "notes": list(outcome.task.notes),
            "files": files,
            "camera": camera,
            "order_encoding": order_encoding,
        },
    )
    return row
