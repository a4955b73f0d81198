"""Executions behind the execution endpoints: a plan carried out by the simulated arm.

The executor (:class:`vsl_sp.execution.PlanExecutor`) drives ``sim.arm.SimRobot``
on the scene's own simulator, on the scene's thread; it checks every step
with perception, retries, and replans with the task's planner when the world
does not do what the plan expected. Executions run as jobs in worker processes
(:mod:`services.jobs.runner` calls :func:`execute` with its hooks).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from services.errors import ConflictError
from services.planners import VSL_PLANNER
from services.scenes import LiveScene, sim_state
from vsl_sp.dmp import DmpModel
from vsl_sp.errors import PlanningError, SkillError
from vsl_sp.execution import (
    ExecutionReport,
    ExecutorEvent,
    ExecutorSettings,
    PlanExecutor,
    PrimitiveLibrary,
    StepReport,
    SubAction,
    planning_replanner,
)
from vsl_sp.execution.robot import Robot, TrackingReport
from vsl_sp.perception.camera import CameraModel
from vsl_sp.planning import DEFAULT_PLANNER
from vsl_sp.symbols import ActionModel, PlanStep, SymbolicState, TaskModel

#: Longest palm trajectory one primitive may hand the arm, seconds of motion
#: (the taught sub-actions last about a second; their DMPs at most 20 s).
MAX_FOLLOW_S = 30.0


def primitive_library(skills: Mapping[str, Mapping[str, Any]]) -> PrimitiveLibrary:
    """The executor's library from stored skills (name -> DMP JSON).

    Raises
    ------
    ConflictError
        A sub-action the executor needs is not stored (teach the skills first).
    """
    learned = {SubAction(n): DmpModel.from_dict(d) for n, d in skills.items() if n in _SUBS}
    lib = PrimitiveLibrary(skills=learned)
    if not lib.is_complete:
        missing = lib.missing
        raise ConflictError(
            f"the robot cannot execute: skills {', '.join(missing)} are not learned yet "
            "(POST /skills/teach, or demonstrate them with POST /skills/{name}/demonstrations)",
            details={"missing": missing},
        )
    return lib


_SUBS = frozenset(s.value for s in SubAction)


class BudgetedRobot:
    """A :class:`~vsl_sp.execution.robot.Robot` that starts no motion past a wall-clock deadline.

    Past the deadline :meth:`go_home` and :meth:`follow` raise
    :class:`~vsl_sp.errors.SkillError` (the executor reports the attempt
    failed and retries or replans, which :meth:`replanner` refuses too), while
    :meth:`rest`, :meth:`observe` and the rest still work, so the executor
    finishes its report. :meth:`follow` also refuses any trajectory longer
    than ``max_follow_s`` seconds of motion, so no single primitive runs
    unbounded. A motion already started is not interrupted.

    Parameters
    ----------
    robot
        The arm that moves.
    budget_s
        Wall-clock budget from construction, seconds.
    max_follow_s
        Longest trajectory :meth:`follow` accepts, seconds of motion.
    clock
        Monotonic clock, seconds (``time.monotonic``).
    """

    def __init__(
        self,
        robot: Robot,
        budget_s: float,
        *,
        max_follow_s: float = MAX_FOLLOW_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.robot = robot
        self.budget_s = float(budget_s)
        self.max_follow_s = float(max_follow_s)
        self._clock = clock
        self._deadline = clock() + self.budget_s
        self.exhausted = False

    def _check(self) -> None:
        if self._clock() >= self._deadline:
            self.exhausted = True
            raise SkillError(self.message)

    @property
    def message(self) -> str:
        """Why motion stopped once the budget ran out."""
        return f"the execution's wall-clock budget of {self.budget_s:g} s ran out"

    @property
    def control_dt(self) -> float:
        """The arm's control period, seconds."""
        return self.robot.control_dt

    def palm_position(self) -> NDArray[np.float64]:
        """The palm position, shape (3,), world metres."""
        return self.robot.palm_position()

    def follow(self, positions: NDArray[np.float64], dt: float) -> TrackingReport:
        """Track ``positions`` (shape (T, 3), world metres, every ``dt`` s) within the budget.

        Raises
        ------
        SkillError
            The budget has run out, or the trajectory lasts longer than ``max_follow_s``.
        """
        self._check()
        duration = (len(positions) - 1) * float(dt)
        if not duration <= self.max_follow_s:
            raise SkillError(
                f"a primitive's trajectory lasts {duration:g} s; at most "
                f"{self.max_follow_s:g} s of motion is executed (re-teach the skills)"
            )
        return self.robot.follow(positions, dt)

    def go_home(self) -> None:
        """Move home unless the budget has run out (then :class:`SkillError`)."""
        self._check()
        self.robot.go_home()

    def rest(self) -> None:
        """Move to rest (always allowed: it ends every attempt)."""
        self.robot.rest()

    def clear_view(self, camera: str) -> None:
        """Out of ``camera``'s view the quick way (always allowed, like :meth:`rest`)."""
        clear = getattr(self.robot, "clear_view", None)
        if callable(clear):
            clear(camera)
        else:
            self.robot.rest()

    def observe(self, camera: str) -> NDArray[np.uint8]:
        """An RGB image of ``camera``, shape (H, W, 3)."""
        return self.robot.observe(camera)

    def camera_model(self, camera: str) -> CameraModel:
        """The model of ``camera``."""
        return self.robot.camera_model(camera)

    def replanner(
        self, inner: Callable[[SymbolicState], Sequence[PlanStep]]
    ) -> Callable[[SymbolicState], Sequence[PlanStep]]:
        """``inner`` refusing (:class:`PlanningError`) to replan once the budget has run out."""

        def replan(state: SymbolicState) -> Sequence[PlanStep]:
            try:
                self._check()
            except SkillError as exc:
                raise PlanningError(str(exc)) from exc
            return inner(state)

        return replan


class ExecutionStopped(Exception):  # noqa: N818 (a stop, not an error)
    """Raised by :class:`ExecutionHooks` to stop the arm where it is (e.g. a cancel).

    :func:`execute` fills ``state`` with the scene's state at that moment
    (stamped as the scene's next version) before letting it through.
    """

    def __init__(self, message: str = "stopped") -> None:
        super().__init__(message)
        self.state: dict[str, Any] | None = None


class ExecutionHooks(Protocol):
    """What observes an execution on the scene's thread (events, images, control steps)."""

    def attach(self, sim: Any, robot: Any) -> None:
        """The run starts on ``sim`` with the arm ``robot`` (``sim.arm.SimRobot``)."""

    def detach(self) -> None:
        """The run ended (normally or not)."""

    def on_event(self, event: ExecutorEvent, payload: Mapping[str, Any]) -> None:
        """An executor event (see :class:`vsl_sp.execution.ExecutorEvent`)."""

    def on_observation(self, image: Any, scene: Any) -> None:
        """An image the executor checked, and what was perceived in it."""

    def on_control_step(self) -> None:
        """After every control step of the arm; raise :class:`ExecutionStopped` to stop."""


def with_budget_message(report: ExecutionReport, robot: BudgetedRobot) -> ExecutionReport:
    """``report`` failed and saying so when ``robot``'s budget ran out, else unchanged."""
    if not robot.exhausted:
        return report
    done = sum(s.success for s in report.steps)
    message = f"{robot.message} after {done} of {len(report.steps)} steps succeeded"
    if report.message and robot.message not in report.message:
        message += f" ({report.message})"
    return dataclasses.replace(report, success=False, message=message)


def execute(
    live: LiveScene,
    library: PrimitiveLibrary,
    domain: Mapping[str, ActionModel],
    task: TaskModel,
    steps: Sequence[PlanStep],
    *,
    planner: str,
    camera: str = "overhead",
    timeout_s: float = 30.0,
    budget_s: float = 120.0,
    use_order: bool = True,
    hooks: ExecutionHooks | None = None,
) -> tuple[ExecutionReport, dict[str, str], dict[str, Any]]:
    """Run ``steps`` on the scene; returns the report, symbol -> colour, and the new state.

    With ``use_order`` (the plan was made with the task's demonstrated order)
    the executor also checks that the cubes cross the line in that order, and
    the report's ``success`` requires it. ``timeout_s`` bounds each replanning;
    ``budget_s`` the whole execution's
    wall-clock time on the scene's thread (see :class:`BudgetedRobot`): past
    it no motion starts and the report is failed, saying so.

    ``hooks`` (see :class:`ExecutionHooks`) observe the run on the scene's
    thread; an exception they raise stops it: :class:`ExecutionStopped` ends it
    with the scene state stored as the arm left it (``exc.state``), anything
    else propagates.
    """
    from sim.arm import SimRobot, refiner

    replan_with = DEFAULT_PLANNER if planner == VSL_PLANNER else planner

    def run(sim: Any) -> tuple[ExecutionReport, dict[str, str], dict[str, Any]]:
        arm = SimRobot(sim)
        robot = BudgetedRobot(arm, budget_s)
        executor = PlanExecutor(
            robot,
            library,
            domain,
            settings=ExecutorSettings(camera=camera),
            replanner=robot.replanner(planning_replanner(domain, task, replan_with, timeout_s)),
            ground_truth=lambda: [(p.color, p.zone) for p in sim.cube_poses().values()],
            on_observation=None if hooks is None else hooks.on_observation,
            on_event=None if hooks is None else hooks.on_event,
            refiner=refiner(sim.model, library.geometry),
        )
        try:
            if hooks is not None:
                hooks.attach(sim, arm)
                arm.on_control_step = hooks.on_control_step
            view = executor.look()
            order = task.order if use_order else None
            report = with_budget_message(
                executor.execute(steps, goal=task.goal, view=view, order=order), robot
            )
        except ExecutionStopped as stop:
            stop.state = live.changed_state(sim_state(sim))
            raise
        finally:
            arm.on_control_step = None
            if hooks is not None:
                hooks.detach()
        return report, view.colors(), live.changed_state(sim_state(sim))

    result: tuple[ExecutionReport, dict[str, str], dict[str, Any]] = live.run(run)
    return result


class _LookingRobot:
    """A :class:`~vsl_sp.execution.robot.Robot` that only looks (the check before queueing).

    It observes the scene the way a plan request does (``sim.observe``: the arm
    at rest, the cubes settled); any motion is refused.
    """

    def __init__(self, sim: Any) -> None:
        self.sim = sim

    @property
    def control_dt(self) -> float:
        return float(self.sim.model.opt.timestep)

    def palm_position(self) -> NDArray[np.float64]:
        raise SkillError("the feasibility check does not move the arm")

    def follow(self, positions: NDArray[np.float64], dt: float) -> TrackingReport:
        raise SkillError("the feasibility check does not move the arm")

    def go_home(self) -> None:
        raise SkillError("the feasibility check does not move the arm")

    def rest(self) -> None:
        return None  # observe() rests the arm (kinematically) when it is not at rest

    def observe(self, camera: str) -> NDArray[np.uint8]:
        image: NDArray[np.uint8] = self.sim.observe(camera)
        return image

    def camera_model(self, camera: str) -> CameraModel:
        model: CameraModel = self.sim.camera_model(camera)
        return model


def check_feasible(
    live: LiveScene,
    library: PrimitiveLibrary,
    domain: Mapping[str, ActionModel],
    task: TaskModel,
    steps: Sequence[PlanStep],
    *,
    camera: str = "overhead",
    use_order: bool = True,
) -> None:
    """Refuse, before a job is queued, a plan the executor would refuse before any motion.

    The scene (as stored) is perceived with ``camera`` and the library's own
    check (:meth:`vsl_sp.execution.PlanExecutor.check_feasible`, the
    refinement's schedule with the corridor footprints of the scene's MJCF)
    runs on what is seen, exactly as the worker runs it before the first
    motion; the worker checks again (the scene may change meanwhile). A plan
    naming objects that are not seen is left to the worker to report.

    Raises
    ------
    InfeasibleSceneError
        ``infeasible_scene``: ``details`` name the cubes, their colours, the step
        and the reason.
    """
    from sim.arm import refiner

    def run(sim: Any) -> None:
        executor = PlanExecutor(
            _LookingRobot(sim),
            library,
            domain,
            settings=ExecutorSettings(camera=camera),
            refiner=refiner(sim.model, library.geometry),
        )
        view = executor.look()
        seen = {o.symbol for o in view.objects}
        if not {o for s in steps for o in s.objects} <= seen:
            return
        executor.check_feasible(steps, view, task.order if use_order else None)

    live.run(run)


def zones_json(items: Sequence[tuple[str, Any]]) -> dict[str, str | None]:
    """``(symbol, zone)`` pairs as JSON (``None`` when straddling)."""
    return {s: (None if z is None else str(z)) for s, z in items}


def step_json(s: StepReport) -> dict[str, Any]:
    """One executed step as JSON (in reports and ``step_finished`` events)."""
    return {
        "index": s.index,
        "action": s.action,
        "objects": list(s.objects),
        "success": s.success,
        "outcome": str(s.outcome),
        "attempts": s.attempts,
        "zones_after": zones_json(s.zones_after),
        "crossed": list(s.crossed),
        "disturbed": list(s.disturbed),
        "motion_s": round(s.motion_s, 4),
        "wall_s": round(s.wall_s, 4),
        "max_tracking_error_m": round(s.max_tracking_error_m, 5),
        "message": s.message,
        "kind": s.kind,
        "destination": _xy(s.destination, 4),
        "approach": _xy(s.approach, 3),
        "clearance_m": _metres(s.clearance_m),
        "clearing": list(s.clearing),
        "bystanders_moved": [{"object": o, "distance_m": round(d, 4)} for o, d in s.bystanders],
        "action_wall_s": round(s.action_wall_s, 4),
    }


def _xy(v: tuple[float, float] | None, digits: int) -> list[float] | None:
    return None if v is None else [round(v[0], digits), round(v[1], digits)]


def _metres(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else round(v, 4)


def report_json(report: ExecutionReport, colors: Mapping[str, str]) -> dict[str, Any]:
    """The executor's report as JSON (crossing order as colours, as the issue asks)."""
    return {
        "success": report.success,
        "goal_met_perceived": report.goal_met_perceived,
        "goal_met_ground_truth": report.goal_met_ground_truth,
        "crossing_order": [colors.get(s, s) for s in report.crossing_order],
        "crossing_order_objects": list(report.crossing_order),
        "order_kept": report.order_kept,
        "repairs": report.repairs,
        "disturbed": list(report.disturbed),
        "replans": report.replans,
        "plans": [[{"name": s.name, "objects": list(s.objects)} for s in p] for p in report.plans],
        "initial_zones": zones_json(report.initial_zones),
        "final_zones": zones_json(report.final_zones),
        "motion_s": round(report.motion_s, 4),
        "wall_s": round(report.wall_s, 4),
        "message": report.message,
        "steps": [step_json(s) for s in report.steps],
        "refined": report.refined,
        "order_used": [{"name": s.name, "objects": list(s.objects)} for s in report.order_used],
        "reordered": report.reordered,
        "clearing_moves": report.clearing_moves,
    }

