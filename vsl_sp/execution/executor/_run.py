"""``PlanExecutor``: runs a plan step by step with perception in the loop (package docstring)."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vsl_sp.errors import (
    ExecutionError,
    InfeasibleSceneError,
    InvalidInputError,
    NotFoundError,
    PlanningError,
    VslError,
)
from vsl_sp.execution.executor._crossings import (
    Crossing,
    follow_order,
    initial_sides,
    order_kept,
    premature,
    record_crossings,
    relevant_order,
)
from vsl_sp.execution.executor._events import EventHook, ExecutorEvent
from vsl_sp.execution.executor._perceive import (
    GroundTruthFn,
    ObservationHook,
    PerceivedScene,
    PerceiveFn,
    perceive_with_vsl,
)
from vsl_sp.execution.executor._replan import (
    Replanner,
    effect_goal,
    expected_zones,
    remaining_plan_ok,
)
from vsl_sp.execution.executor._reports import (
    ExecutionReport,
    ExecutorSettings,
    StepOutcome,
    StepReport,
)
from vsl_sp.execution.executor._world import (
    WorldView,
    changes,
    first_view,
    match_view,
    with_clear_margin,
    zones_meet_goal,
)
from vsl_sp.execution.geometry import ActionGoals, action_goals
from vsl_sp.execution.primitives import ActionMotion, PrimitiveLibrary
from vsl_sp.execution.refine import (
    MOVE_SIGN,
    Refinement,
    Refiner,
    ScheduledMove,
    StepKey,
)
from vsl_sp.execution.robot import Robot, TrackingReport
from vsl_sp.symbols import (
    ActionModel,
    GroundAction,
    OrderStep,
    PlanStep,
    SymbolicState,
    TaskGoal,
    Zone,
)


@dataclass
class _Attempt:
    outcome: StepOutcome
    view: WorldView
    motion_s: float = 0.0
    tracking_error: float = 0.0
    message: str = ""
    motion: Refinement | None = None
    goals: ActionGoals | None = None
    arm_wall_s: float = 0.0


@dataclass
class _Run:
    steps: list[StepReport] = field(default_factory=list)
    crossing: list[str] = field(default_factory=list)
    disturbed: set[str] = field(default_factory=set)
    plans: list[tuple[PlanStep, ...]] = field(default_factory=list)
    replans: int = 0
    message: str = ""
    clashes: dict[tuple[str, str], int] = field(default_factory=dict)
    sides: dict[str, Zone | None] = field(default_factory=dict)
    events: list[Crossing] = field(default_factory=list)
    repairs: int = 0
    forced: PlanStep | None = None
    executed: list[PlanStep] = field(default_factory=list)
    reordered: bool = False
    clearing: list[int] = field(default_factory=list)


class PlanExecutor:
    """Executes plans on a :class:`~vsl_sp.execution.robot.Robot` with perception in the loop.

    Parameters
    ----------
    robot
        The arm and its cameras.
    library
        Learned primitives.
    models
        Action models by name (the expected effects and preconditions).
    settings
        Bounds and thresholds.
    perceive
        Image to :class:`PerceivedScene`; default :func:`perceive_with_vsl`.
    replanner
        Called with the perceived state when the plan must change; ``None``
        disables replanning (failed steps are still retried).
    ground_truth
        Optional simulator ground truth for the final report.
    on_observation
        Optional callback given every image the executor checks (RGB, shape
        (H, W, 3)) with what was perceived in it, e.g. to save frames of an execution.
    on_event
        Optional observer of the execution's progress (see
        :mod:`vsl_sp.execution.executor._events`); an exception it raises stops
        the execution and leaves :meth:`execute`.
    refiner
        The geometric refinement (:mod:`vsl_sp.execution.refine`): destination,
        approach and order of every push and pull, clearing slides (when the
        library has learned the slide), and the refusal of infeasible scenes
        before any motion. ``None``: every move along the line's normal, in
        plan order (the behaviour before the refinement existed).
    """

    def __init__(
        self,
        robot: Robot,
        library: PrimitiveLibrary,
        models: Mapping[str, ActionModel] | Sequence[ActionModel],
        *,
        settings: ExecutorSettings | None = None,
        perceive: PerceiveFn | None = None,
        replanner: Replanner | None = None,
        ground_truth: GroundTruthFn | None = None,
        on_observation: ObservationHook | None = None,
        on_event: EventHook | None = None,
        refiner: Refiner | None = None,
    ) -> None:
        self.robot = robot
        self.library = library
        self.models: dict[str, ActionModel] = (
            dict(models) if isinstance(models, Mapping) else {m.name: m for m in models}
        )
        self.settings = settings or ExecutorSettings()
        if self.settings.max_attempts < 1 or self.settings.max_replans < 0:
            raise InvalidInputError("max_attempts must be >= 1 and max_replans >= 0")
        self.perceive = perceive or perceive_with_vsl
        self.replanner = replanner
        self.ground_truth = ground_truth
        self.on_observation = on_observation
        self.on_event = on_event
        if refiner is not None and not library.can_slide:
            no_slides = dataclasses.replace(refiner.settings, max_clearing=0)
            refiner = dataclasses.replace(refiner, settings=no_slides)
        self.refiner = refiner

    def _emit(self, event: ExecutorEvent, **payload: object) -> None:
        if self.on_event is not None:
            self.on_event(event, payload)

    # -- perception ------------------------------------------------------------------
    def _scene(self) -> PerceivedScene:
        cam = self.settings.camera
        image = self.robot.observe(cam)
        scene = with_clear_margin(
            self.perceive(image, self.robot.camera_model(cam)), self.settings.clear_margin_m
        )
        if self.on_observation is not None:
            self.on_observation(image, scene)
        return scene

    def _clear_view(self) -> None:
        """Out of the checking camera's view: ``robot.clear_view`` if it has one, else rest."""
        clear = getattr(self.robot, "clear_view", None)
        if callable(clear):
            clear(self.settings.camera)
        else:
            self.robot.rest()

    def look(self) -> WorldView:
        """Move to rest, observe, and name the objects (the view plans should use)."""
        self.robot.rest()
        view = first_view(self._scene())
        self._emit(ExecutorEvent.PERCEIVED, index=None, zones=_zones_json(view))
        return view

    # -- one attempt -------------------------------------------------------------------
    def _move(
        self, goals: ActionGoals, view: WorldView, symbol: str, index: int = 0
    ) -> tuple[WorldView, float, float, float]:
        """Home, the motion to ``goals``, rest, observe.

        Returns ``(view after, motion seconds, largest tracking error, arm wall seconds)``.

        Raises
        ------
        ExecutionError, NotFoundError
            The motion cannot be generated or tracked (the arm is back at rest).
        """
        wall0 = time.perf_counter()
        try:
            self.robot.go_home()
            motion: ActionMotion = self.library.motion_for(
                goals, view.line, self.robot.palm_position(), self.robot.control_dt
            )
            self._emit(
                ExecutorEvent.MOTION,
                index=index,
                segments=[
                    (s.name, len(s.positions) - (1 if i else 0))  # shared ends count once
                    for i, s in enumerate(motion.segments)
                ],
                dt=self.robot.control_dt,
            )
            report: TrackingReport = self.robot.follow(motion.positions, self.robot.control_dt)
        finally:
            self._clear_view()
        arm_s = time.perf_counter() - wall0
        target = (float(goals.cube_target[0]), float(goals.cube_target[1]))
        after = match_view(view, self._scene(), {symbol: target})
        self._emit(ExecutorEvent.PERCEIVED, index=index, zones=_zones_json(after))
        return after, report.duration_s, report.max_error_m, arm_s

    def _attempt(
        self,
        step: PlanStep,
        ground: GroundAction,
        view: WorldView,
        motion: Refinement | None,
        index: int = 0,
    ) -> _Attempt:
        obj = view.get(step.objects[0]) if len(step.objects) == 1 else None
        if len(step.objects) != 1:
            return _Attempt(
                StepOutcome.SKILL_FAILED, view, message=f"{step} does not name exactly one object"
            )
        if obj is None or not obj.visible:
            return _Attempt(
                StepOutcome.OBJECT_NOT_SEEN, view, message=f"{step.objects[0]} is not visible"
            )
        try:
            goals = (
                motion.goals
                if motion is not None
                else action_goals(step.name, obj.xy, view.line, self.library.geometry)
            )
            after, motion_s, err, arm_s = self._move(goals, view, obj.symbol, index)
        except (ExecutionError, NotFoundError) as exc:
            return _Attempt(StepOutcome.SKILL_FAILED, view, message=str(exc), motion=motion)
        want = expected_zones(ground)
        got = after.zones()
        if all(got.get(o) is z for o, z in want.items()):
            return _Attempt(StepOutcome.SUCCEEDED, after, motion_s, err, "", motion, goals, arm_s)
        seen = ", ".join(f"{o} {got.get(o)}" for o in want)
        expected = ", ".join(f"{o} {z}" for o, z in want.items())
        return _Attempt(
            StepOutcome.EFFECT_NOT_OBSERVED,
            after,
            motion_s,
            err,
            f"expected {expected}; perceived {seen}",
            motion,
            goals,
            arm_s,
        )

    def _clearing_step(
        self, index: int, slide: Refinement, view: WorldView, run: _Run
    ) -> tuple[StepReport, WorldView]:
        """Slide one cube along the line to make room; success: no zone changed."""
        wall0 = time.perf_counter()
        motion_s = err = arm_s = 0.0
        message = ""
        after = view
        try:
            after, motion_s, err, arm_s = self._move(slide.goals, view, slide.symbol, index)
        except (ExecutionError, NotFoundError) as exc:
            message = str(exc)
        before, got = view.zones(), after.zones()
        moved_zone = sorted(o for o, z in got.items() if z is not before.get(o))
        if not message and moved_zone:
            message = f"the clearing slide changed the zone of {', '.join(moved_zone)}"
        _, d = changes(view, after, (slide.symbol,), self.settings.disturb_threshold_m)
        seen = record_crossings(run.sides, got, (slide.symbol,), index)
        run.events += seen
        report = StepReport(
            index=index,
            action=slide.action,
            objects=(slide.symbol,),
            success=not message,
            outcome=StepOutcome.SKILL_FAILED if message else StepOutcome.SUCCEEDED,
            attempts=1,
            zones_after=tuple(sorted(got.items())),
            crossed=tuple(c.symbol for c in seen),
            disturbed=tuple(d),
            motion_s=motion_s,
            wall_s=time.perf_counter() - wall0,
            max_tracking_error_m=err,
            message=message,
            kind="clearing",
            destination=slide.destination,
            approach=slide.approach,
            clearance_m=slide.clearance_m,
            bystanders=self._bystanders(view, after, (slide.symbol,)),
            action_wall_s=arm_s,
        )
        return report, after

    def _bystanders(
        self, before: WorldView, after: WorldView, named: Sequence[str]
    ) -> tuple[tuple[str, float], ...]:
        out = []
        for b in before.objects:
            a = after.get(b.symbol)
            if b.symbol in named or a is None or not (a.visible and b.visible):
                continue
            moved = float(np.hypot(a.xy[0] - b.xy[0], a.xy[1] - b.xy[1]))
            if moved > self.settings.bystander_threshold_m:
                out.append((b.symbol, moved))
        return tuple(out)

    # -- geometric refinement ----------------------------------------------------------
    def _keys(
        self, steps: Sequence[PlanStep], view: WorldView, run: _Run, wanted: Sequence[OrderStep]
    ) -> list[StepKey] | None:
        """Scheduler keys of ``steps`` (``None`` when the refinement cannot handle them)."""
        colors = view.colors()
        done = follow_order(run.events, colors, wanted).fulfilled if wanted else 0
        keys = []
        for step in steps:
            obj = view.get(step.objects[0]) if len(step.objects) == 1 else None
            model = self.models.get(step.name)
            if step.name not in MOVE_SIGN or obj is None or not obj.visible or model is None:
                return None
            try:
                zone = expected_zones(model.ground(step.objects)).get(obj.symbol)
            except ValueError:
                return None
            rank = next(
                (
                    k
                    for k in range(done, len(wanted))
                    if wanted[k].color == obj.color and wanted[k].zone is zone
                ),
                None,
            )
            keys.append(StepKey(step.name, obj.symbol, rank))
        return keys

    def _next(
        self, queue: Sequence[PlanStep], view: WorldView, run: _Run, wanted: Sequence[OrderStep]
    ) -> ScheduledMove | None:
        """What to do next: the refinement's first move, or ``None`` (queue front, unrefined)."""
        if self.refiner is None:
            return None
        steps = queue[:1] if run.forced is not None and queue[:1] == [run.forced] else queue
        keys = self._keys(steps, view, run, wanted)
        if not keys:
            return None
        positions = {o.symbol: o.xy for o in view.objects if o.visible}
        refiner = self.refiner
        since = len(_pending(run))  # clearing steps run for the step about to go
        if (
            len(run.clearing) >= self.settings.max_clearing_steps
            or since >= refiner.settings.max_clearing
        ):
            no_slides = dataclasses.replace(refiner.settings, max_clearing=0)
            refiner = dataclasses.replace(refiner, settings=no_slides)
        schedule = refiner.schedule(keys, positions, view.line)
        if (
            not schedule.moves
            and refiner is not self.refiner
            and self.refiner.settings.max_clearing
            and len(run.clearing) < self.settings.max_clearing_steps
        ):
            # the slides so far left the way blocked (a cube landed off its prediction):
            # slide again from where the cubes are now, within max_clearing_steps
            schedule = self.refiner.schedule(keys, positions, view.line)
        if schedule.moves:
            return schedule.moves[0]
        # blocked after a disturbance: the least blocked motion of the first free step
        assert schedule.blocked is not None
        i = schedule.blocked.index
        best = refiner.refine(keys[i].action, keys[i].symbol, positions, view.line)
        return ScheduledMove(i, (), best) if best is not None else None

    def check_feasible(
        self,
        plan: Sequence[PlanStep],
        view: WorldView,
        order: Sequence[OrderStep] | None = None,
    ) -> None:
        """Refuse a plan the refinement cannot schedule in ``view``, before any motion.

        Raises
        ------
        InfeasibleSceneError
            Naming the cube that cannot be moved, the cubes in its way and why.
        """
        if self.refiner is None:
            return
        wanted = relevant_order(order, view.colors()) if order is not None else ()
        keys = self._keys(plan, view, _Run(sides=initial_sides(view.zones())), wanted)
        if not keys:
            return
        positions = {o.symbol: o.xy for o in view.objects if o.visible}
        blocked = self.refiner.schedule(keys, positions, view.line).blocked
        if blocked is None:
            return
        colors = view.colors()
        raise InfeasibleSceneError(
            f"refused before any motion: {blocked.reason}",
            details={
                "cubes": list(blocked.cubes),
                "colors": [colors.get(c, c) for c in blocked.cubes],
                "step": f"{plan[blocked.index]}",
                "reason": blocked.reason,
            },
        )

    # -- one step ----------------------------------------------------------------------
    def _step(
        self,
        index: int,
        step: PlanStep,
        view: WorldView,
        goal: TaskGoal | None,
        run: _Run,
        motion: Refinement | None = None,
    ) -> tuple[StepReport, WorldView]:
        wall0 = time.perf_counter()
        start = view
        model = self.models.get(step.name)
        attempts, motion_s, err, arm_s = 0, 0.0, 0.0, 0.0
        last: _Attempt | None = None
        crossed: list[str] = []
        disturbed: list[str] = []
        if model is None:
            outcome, message = StepOutcome.NOT_APPLICABLE, f"no action model {step.name!r}"
        else:
            try:
                ground = model.ground(step.objects)
            except ValueError as exc:
                ground, outcome, message = None, StepOutcome.NOT_APPLICABLE, str(exc)
            else:
                outcome, message = StepOutcome.NOT_APPLICABLE, ""
            while ground is not None and attempts < self.settings.max_attempts:
                if not ground.applicable(view.symbolic_state(effect_goal(ground, view, goal))):
                    outcome = StepOutcome.NOT_APPLICABLE
                    message = message or f"{step} is not applicable in the perceived state"
                    break
                if attempts and motion is not None and self.refiner is not None:
                    positions = {o.symbol: o.xy for o in view.objects if o.visible}
                    if step.objects[0] in positions:  # retry from where the cube is now
                        motion = self.refiner.refine(
                            step.name, step.objects[0], positions, view.line
                        )
                attempts += 1
                res = last = self._attempt(step, ground, view, motion, index)
                arm_s += res.arm_wall_s
                _, d = changes(view, res.view, step.objects, self.settings.disturb_threshold_m)
                seen = record_crossings(run.sides, res.view.zones(), step.objects, index)
                for c in seen:
                    self._emit(
                        ExecutorEvent.CROSSED, index=index, object=c.symbol, zone=str(c.zone)
                    )
                if d:
                    self._emit(ExecutorEvent.DISTURBED, index=index, objects=list(d))
                run.events += seen
                crossed += [c.symbol for c in seen]
                disturbed += [s for s in d if s not in disturbed]
                view, outcome, message = res.view, res.outcome, res.message
                motion_s += res.motion_s
                err = max(err, res.tracking_error)
                if outcome in (StepOutcome.SUCCEEDED, StepOutcome.OBJECT_NOT_SEEN):
                    break
        success = outcome is StepOutcome.SUCCEEDED
        report = StepReport(
            index=index,
            action=step.name,
            objects=tuple(step.objects),
            success=success,
            outcome=outcome,
            attempts=attempts,
            zones_after=tuple(sorted(view.zones().items())),
            crossed=tuple(crossed),
            disturbed=tuple(disturbed),
            motion_s=motion_s,
            wall_s=time.perf_counter() - wall0,
            max_tracking_error_m=err,
            message="" if success else message,
            destination=_xy(last.goals.cube_target) if last and last.goals is not None else None,
            approach=_xy(last.goals.direction) if last and last.goals is not None else None,
            clearance_m=last.motion.clearance_m if last and last.motion is not None else None,
            bystanders=self._bystanders(start, view, step.objects),
            action_wall_s=arm_s,
        )
        self._emit(ExecutorEvent.STEP_FINISHED, index=index, report=report)
        return report, view

    # -- whole plan --------------------------------------------------------------------
    def execute(
        self,
        plan: Sequence[PlanStep],
        goal: TaskGoal | None = None,
        view: WorldView | None = None,
        order: Sequence[OrderStep] | None = None,
    ) -> ExecutionReport:
        """Execute ``plan`` step by step (see :mod:`vsl_sp.execution.executor`).

        Parameters
        ----------
        plan
            A validated plan over the symbols of ``view``.
        goal
            The task goal: enables replanning on disturbances and the goal checks.
        view
            The observation the plan was made on (from :meth:`look`); observed
            afresh when ``None``.
        order
            The task's demonstrated order (``TaskModel.order``): cubes of these
            colours must cross into these zones in this sequence. Steps whose
            colour is not in the scene are ignored. When a disturbance crosses
            a cube ahead of its turn, the executor moves it back (an action whose
            effect is its previous zone, at most ``max_repairs`` times) so it
            crosses again in its turn; otherwise it stops and says so. Success
            then also requires the order kept (``ExecutionReport.order_kept``).

        Returns
        -------
        ExecutionReport

        Raises
        ------
        InvalidInputError
            The plan names objects that are not in the view.
        PerceptionError
            The scene cannot be perceived at all (no borderline...).
        """
        wall0 = time.perf_counter()
        current = view if view is not None else self.look()
        known = {o.symbol for o in current.objects}
        unknown = sorted({o for s in plan for o in s.objects} - known)
        if unknown:
            raise InvalidInputError(
                f"the plan names objects not in the scene: {unknown}; seen: {sorted(known)}"
            )
        self.check_feasible(plan, current, order)
        run = _Run(plans=[tuple(plan)], sides=initial_sides(current.zones()))
        colors = current.colors()
        wanted = (relevant_order(order, colors) or None) if order is not None else None
        initial = tuple(sorted(current.zones().items()))
        queue = list(plan)
        while queue:
            move = self._next(queue, current, run, wanted or ())
            if move is not None and move.clearing:
                self._emit(
                    ExecutorEvent.STEP_STARTED,
                    index=len(run.steps),
                    action=move.clearing[0].action,
                    objects=[move.clearing[0].symbol],
                    remaining=len(queue),
                    kind="clearing",
                )
                report, current = self._clearing_step(
                    len(run.steps), move.clearing[0], current, run
                )
                run.clearing.append(report.index)
            else:
                pick = move.index if move is not None else 0
                run.reordered |= pick > 0
                step = queue.pop(pick)
                run.forced = None
                self._emit(
                    ExecutorEvent.STEP_STARTED,
                    index=len(run.steps),
                    action=step.name,
                    objects=list(step.objects),
                    remaining=len(queue),
                )
                report, current = self._step(
                    len(run.steps),
                    step,
                    current,
                    goal,
                    run,
                    move.motion if move is not None else None,
                )
                report = dataclasses.replace(report, clearing=_pending(run))
                run.executed.append(step)
            run.steps.append(report)
            run.crossing += report.crossed
            run.disturbed.update(report.disturbed)
            for pair in {(a, d) for a in report.objects for d in report.disturbed}:
                run.clashes[pair] = run.clashes.get(pair, 0) + 1
            limit = self.settings.max_clashes
            repeated = sorted(p for p, n in run.clashes.items() if n >= limit)
            if repeated and goal is not None and not current.goal_met(goal):
                pairs = ", ".join(f"moving {a} disturbed {d}" for a, d in repeated)
                run.message = (
                    f"giving up: {pairs} {limit} times; they lie in each other's push/pull "
                    "corridor and replanning the order does not separate them"
                )
                break
            state = current.symbolic_state(goal)
            early = premature(run.events, colors, wanted) if wanted else None
            if early is not None:
                fix = self._repair(early, state) if early.disturbed else None
                if fix is None or run.repairs >= self.settings.max_repairs:
                    run.message = _order_broken(early, wanted or (), fix is not None)
                    break
                run.repairs += 1
                queue.insert(0, fix)
                self._emit(
                    ExecutorEvent.REPAIRED,
                    index=len(run.steps),
                    action=fix.name,
                    objects=list(fix.objects),
                )
                run.forced = fix
                continue
            if report.success and remaining_plan_ok(queue, state, self.models, goal):
                continue
            if goal is not None and not queue and current.goal_met(goal):
                break
            if self.replanner is None or run.replans >= self.settings.max_replans:
                if not report.success:
                    run.message = f"step {report.index} {step} failed: {report.message}"
                    break
                if goal is not None:
                    run.message = "the rest of the plan no longer reaches the goal"
                    break
                continue
            run.replans += 1
            try:
                new_plan = tuple(self.replanner(state))
            except (PlanningError, VslError) as exc:
                run.message = f"replanning failed: {exc}"
                break
            run.plans.append(new_plan)
            queue = list(new_plan)
            self._emit(
                ExecutorEvent.REPLANNED,
                replans=run.replans,
                plan=[[s.name, list(s.objects)] for s in new_plan],
            )
        if run.steps:
            self.robot.rest()  # between steps the arm only cleared the camera's view
        met = current.goal_met(goal) if goal is not None else None
        truth: bool | None = None
        if goal is not None and self.ground_truth is not None:
            truth = zones_meet_goal(self.ground_truth(), goal)
        success = bool(met) if goal is not None else all(s.success for s in run.steps)
        if goal is not None and not met and not run.message:
            run.message = "the plan ran to its end but the goal is not perceived as met"
        kept = order_kept(run.events, colors, wanted) if wanted is not None else None
        if kept is False and not run.message:
            run.message = (
                "the cubes did not cross in the task's order: expected "
                + ", ".join(f"{o.color} {o.zone}" for o in wanted or ())
                + "; crossed "
                + (", ".join(f"{c.symbol} {c.zone}" for c in run.events) or "nothing")
            )
        return ExecutionReport(
            success=success and kept is not False and not (goal is None and run.message),
            goal_met_perceived=met,
            goal_met_ground_truth=truth,
            steps=tuple(run.steps),
            crossing_order=tuple(run.crossing),
            disturbed=tuple(sorted(run.disturbed)),
            replans=run.replans,
            plans=tuple(run.plans),
            initial_zones=initial,
            final_zones=tuple(sorted(current.zones().items())),
            motion_s=sum(s.motion_s for s in run.steps),
            wall_s=time.perf_counter() - wall0,
            message=run.message,
            order_kept=kept,
            crossings=tuple(run.events),
            repairs=run.repairs,
            order_used=tuple(run.executed),
            reordered=run.reordered,
            clearing_moves=len(run.clearing),
            refined=self.refiner is not None,
        )

    def _repair(self, crossing: Crossing, state: SymbolicState) -> PlanStep | None:
        """A one-object step taking ``crossing.symbol`` back to ``crossing.from_zone``."""
        if crossing.from_zone is None:
            return None
        for name in sorted(self.models):
            model = self.models[name]
            if len(model.parameters) != 1:
                continue
            ground = model.ground((crossing.symbol,))
            back = expected_zones(ground).get(crossing.symbol) is crossing.from_zone
            if back and ground.applicable(state):
                return PlanStep(name, (crossing.symbol,))
        return None


def _xy(v: object) -> tuple[float, float]:
    a = np.asarray(v, dtype=np.float64)
    return (float(a[0]), float(a[1]))


def _pending(run: _Run) -> tuple[int, ...]:
    """Clearing steps run since the last action step (they made room for the next one)."""
    out: list[int] = []
    for r in reversed(run.steps):
        if r.kind != "clearing":
            break
        out.append(r.index)
    return tuple(reversed(out))


def _order_broken(early: Crossing, order: Sequence[OrderStep], tried: bool) -> str:
    """Why the execution stops on a crossing ahead of the order."""
    expected = ", ".join(f"{o.color} {o.zone}" for o in order)
    how = "disturbed by another action" if early.disturbed else "moved by its own step"
    why = (
        "moving it back was tried too often"
        if tried
        else "no learned action moves it back"
        if early.disturbed
        else "the plan moved it early"
    )
    return (
        f"the order is broken: {early.symbol} crossed into {early.zone} at step "
        f"{early.step} ({how}) ahead of its turn in the order ({expected}); {why}"
    )


def _zones_json(view: WorldView) -> dict[str, str | None]:
    """Perceived zone of every object of ``view`` (``None`` when straddling)."""
    return {o: (None if z is None else str(z)) for o, z in sorted(view.zones().items())}
