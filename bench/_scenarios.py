"""Scenario sets of ``bench/execution.py --scenarios``: tasks, seeded scenes, one trial.

Each trial builds a seeded random scene, perceives it with the overhead
camera, plans with the planning module (Fast Downward) and executes with the
real :class:`~vsl_sp.execution.PlanExecutor` (perception in the loop, replans
allowed), with the geometric refinement (:mod:`vsl_sp.execution.refine`) or,
``legacy``, without it (every move along the line's normal, in plan order).
The simulator's ground truth judges: success = the executor reports success
and the ground-truth zones meet the goal. At every observation the executor
makes, the bench snapshots the ground-truth cube positions; between two
snapshots the cube that moved most is the acted one and every other cube is
a bystander (moved > 5 mm, zone flipped).

Sets (tasks learned from symbolic demonstrations with :func:`vsl_sp.learning.learn_task`):

* ``mixed3``: the paper's pull/push/pull task (demonstrated: pull c1, push c2,
  pull c3; goal and order learned), executed on scenes with the same start
  zones (c1, c3 far; c2 near) at random positions, line offset and tilt;
* ``crowded``: keep all near (learned from two demonstrations) with 4 to 6
  cubes in random zones, at least one far cube whose straight pull corridor
  passes within the margin of another cube;
* ``order4``: a four-cube demonstrated order (pull, push, pull, push);
* ``packed``: a wall of five cubes 3 cm apart across the whole reach in the near
  zone, with one or two far cubes behind it that keep-all-near must pull through
  it: the executor must refuse before any motion. (A wall in the far zone is not
  infeasible under keep-all-near: the task then pulls the wall's own cubes, and
  the refinement found that through the gaps, ground truth agreeing.)
"""

from __future__ import annotations

import dataclasses
import itertools
import multiprocessing
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import SimRobot, refiner
from sim.scene import MAX_BORDERLINE_OFFSET_M, MAX_BORDERLINE_TILT_DEG, REACHABLE_AREA
from vsl_sp.errors import InfeasibleSceneError, VslError
from vsl_sp.execution import (
    ExecutorEvent,
    ExecutorSettings,
    PerceivedScene,
    PlanExecutor,
    PrimitiveLibrary,
    perceive_with_vsl,
    planning_replanner,
)
from vsl_sp.execution.geometry import LineLike
from vsl_sp.execution.refine import Refiner, Schedule, StepKey, box_gaps, hand_frame
from vsl_sp.learning import learn_action_models, learn_task
from vsl_sp.planning import build_task, plan
from vsl_sp.symbols import ActionModel, Demonstration, Operation, TaskModel, Zone

SETS = ("mixed3", "crowded", "order4", "packed")
COLOURS = ("red", "green", "blue", "yellow", "orange", "purple")
MOVED_M = 0.005
"""A bystander counts as moved beyond this displacement (ground truth), metres."""


def _demo(ops: list[tuple[str, str]]) -> Demonstration:
    """A symbolic demonstration: each ``(action, colour)`` moves that cube across."""
    start = {"push": Zone.NEAR, "pull": Zone.FAR}
    end = {"push": Zone.FAR, "pull": Zone.NEAR}
    return Demonstration.build(
        [Operation(a, f"b_{c}", c, start[a], end[a]) for a, c in ops],
        initial={f"b_{c}": start[a] for a, c in ops},
        final={f"b_{c}": end[a] for a, c in ops},
        colors={f"b_{c}": c for _, c in ops},
    )


def domain() -> dict[str, ActionModel]:
    """Push and pull learned from one demonstration of each (paper Table 3)."""
    return dict(learn_action_models([_demo([("push", "red"), ("pull", "blue")])]))


def task_of(name: str) -> TaskModel:
    """The learned task of a scenario set."""
    models = domain()
    if name == "mixed3":
        return learn_task(
            name, [_demo([("pull", "red"), ("push", "green"), ("pull", "blue")])], models
        )
    if name == "order4":
        ops = [("pull", "red"), ("push", "green"), ("pull", "blue"), ("push", "yellow")]
        return learn_task(name, [_demo(ops)], models)
    # keep all near: two demonstrations with different colours generalize the goal
    demos = [_demo([("pull", "green"), ("pull", "orange")]), _demo([("pull", "orange")])]
    return learn_task(name, demos, models)


def _line(rng: np.random.Generator) -> tuple[float, float]:
    return (
        float(rng.uniform(-1, 1) * MAX_BORDERLINE_OFFSET_M),
        float(rng.uniform(-1, 1) * MAX_BORDERLINE_TILT_DEG),
    )


def _shares_corridor(spec: SceneSpec, far_colours: set[str]) -> bool:
    """True when some far cube's straight pull corridor passes within the margin of another."""
    from sim.scene import place_objects

    cubes = place_objects(spec)
    with Simulator(spec) as sim:
        ref = refiner(sim.model)
    pos = {c.name: (c.x, c.y) for c in cubes}
    g = ref.corridor
    for c in cubes:
        if c.color not in far_colours:
            continue
        centres, halves = ref.corridor_of("pull", c.name, pos, spec.borderline)
        others = np.array([pos[o] for o in pos if o != c.name])
        gaps = box_gaps(others, (g.cube_half, g.cube_half), centres, halves, hand_frame(g))
        if float(gaps.min()) < g.margin:
            return True
    return False


def scene_of(name: str, rng: np.random.Generator) -> SceneSpec:
    """One seeded random scene of a set."""
    offset, tilt = _line(rng)
    seed = int(rng.integers(1 << 31))
    if name == "mixed3":
        objs = (
            ObjectSpec("red", Zone.FAR),
            ObjectSpec("green", Zone.NEAR),
            ObjectSpec("blue", Zone.FAR),
        )
        return SceneSpec(objs, seed=seed, borderline_offset=offset, borderline_tilt_deg=tilt)
    if name == "order4":
        objs = (
            ObjectSpec("red", Zone.FAR),
            ObjectSpec("green", Zone.NEAR),
            ObjectSpec("blue", Zone.FAR),
            ObjectSpec("yellow", Zone.NEAR),
        )
        return SceneSpec(objs, seed=seed, borderline_offset=offset, borderline_tilt_deg=tilt)
    if name == "crowded":
        for _ in range(200):
            k = int(rng.integers(4, 7))
            zones = [Zone.FAR if rng.random() < 0.5 else Zone.NEAR for _ in range(k)]
            zones[0] = Zone.FAR
            objs = tuple(ObjectSpec(c, z) for c, z in zip(COLOURS, zones, strict=False))
            spec = SceneSpec(
                objs,
                seed=int(rng.integers(1 << 31)),
                borderline_offset=offset,
                borderline_tilt_deg=tilt,
            )
            far = {o.color for o in objs if o.zone is Zone.FAR}
            if _shares_corridor(spec, far):
                return spec
        raise RuntimeError("no crowded scene with a shared corridor in 200 draws")
    if name == "packed":
        return _packed(rng, offset)
    raise ValueError(f"unknown scenario set {name!r}; known: {SETS}")


def _packed(rng: np.random.Generator, offset: float) -> SceneSpec:
    """A near wall of five cubes 3 cm apart across the reach, one or two far cubes behind it."""
    line_x = 0.15 + offset
    depth = float(rng.uniform(0.075, 0.095))
    wall_x = line_x - depth
    wall_zone, other_zone = Zone.NEAR, Zone.FAR
    pitch = 0.08  # 5 cm cubes, 3 cm gaps: sim.scene.MIN_CLEARANCE_M
    y0 = REACHABLE_AREA.y_min + 0.02
    objs = [ObjectSpec(COLOURS[i], wall_zone, wall_x, y0 + i * pitch) for i in range(5)]
    movers = int(rng.integers(1, 3))
    ys = rng.choice(np.arange(5), size=movers, replace=False)
    shift = float(rng.uniform(-0.01, 0.01))  # one for all: two movers keep the wall's pitch
    for j, i in enumerate(sorted(ys)):
        x = line_x + 0.1  # across the line, behind the wall
        y = y0 + i * pitch + shift
        objs.append(ObjectSpec(("cyan", "magenta")[j], other_zone, x, y))
    return SceneSpec(tuple(objs), seed=int(rng.integers(1 << 31)), borderline_offset=offset)


@dataclass
class _TimedRefiner(Refiner):
    """A :class:`Refiner` whose schedule searches add their wall seconds to ``clock[0]``.

    The executor runs a schedule search before every step (and one before any
    motion, the feasibility check), outside the step's own ``wall_s``; the bench
    adds it to the step it leads to. ``clock`` is a dataclass field, so the copies
    the executor makes with other settings (``dataclasses.replace``) share it.
    """

    clock: list[float] = field(default_factory=lambda: [0.0])

    def schedule(
        self,
        steps: Sequence[StepKey],
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> Schedule:
        t0 = time.perf_counter()
        try:
            return super().schedule(steps, positions, line)
        finally:
            self.clock[0] += time.perf_counter() - t0


def _timed(ref: Refiner) -> _TimedRefiner:
    init = {f.name: getattr(ref, f.name) for f in dataclasses.fields(ref) if f.init}
    return _TimedRefiner(**init)


@dataclass
class Trial:
    """One execution judged by ground truth."""

    success: bool = False
    refused: bool = False
    refused_cubes: tuple[str, ...] = ()
    moved_before_refusal_m: float = 0.0
    flips: int = 0
    moved: int = 0
    moved_m: list[float] = field(default_factory=list)
    clearing: int = 0
    replans: int = 0
    reordered: bool = False
    action_wall_s: list[float] = field(default_factory=list)
    step_wall_s: list[float] = field(default_factory=list)
    refine_wall_s: list[float] = field(default_factory=list)
    step_cpu_s: float = 0.0
    execute_wall_s: float = 0.0
    breakdown_s: dict[str, float] = field(default_factory=dict)
    steps: int = 0
    error: str = ""
    message: str = ""
    events: list[str] = field(default_factory=list)


def run_trial(
    spec: SceneSpec,
    task: TaskModel,
    models: dict[str, ActionModel],
    library: PrimitiveLibrary,
    *,
    legacy: bool,
) -> Trial:
    """Perceive, plan, execute ``task`` on ``spec``; the ground truth judges."""
    out = Trial()
    with Simulator(spec) as sim:
        robot = SimRobot(sim)
        snaps: list[dict[str, Any]] = []

        def snapshot(_image: Any, _scene: PerceivedScene) -> None:
            snaps.append(
                {k: (np.array(p.position[:2]), p.zone) for k, p in sim.cube_poses().items()}
            )

        perceive_s = [0.0]
        ref = None if legacy else _timed(refiner(sim.model, library.geometry))
        searched: dict[int, float] = {}  # schedule-search seconds leading to each step

        def on_event(event: ExecutorEvent, payload: Mapping[str, Any]) -> None:
            if event is ExecutorEvent.STEP_STARTED and ref is not None:
                searched[int(payload["index"])] = ref.clock[0]
                ref.clock[0] = 0.0

        def perceive(image: Any, camera: Any) -> PerceivedScene:
            t0 = time.perf_counter()
            scene = perceive_with_vsl(image, camera)
            perceive_s[0] += time.perf_counter() - t0
            return scene

        executor = PlanExecutor(
            robot,
            library,
            models,
            settings=ExecutorSettings(),
            perceive=perceive,
            replanner=planning_replanner(models, task),
            ground_truth=lambda: [(p.color, p.zone) for p in sim.cube_poses().values()],
            on_observation=snapshot,
            refiner=ref,
            on_event=on_event,
        )
        try:
            view = executor.look()
            state = view.symbolic_state(task.goal)
            steps = plan(build_task(models, state, task)).raise_for_status().steps
            robot.reset_timings()
            perceive_s[0] = 0.0
            if ref is not None:
                ref.clock[0] = 0.0
            c0, w0 = time.process_time(), time.perf_counter()
            report = executor.execute(steps, task.goal, view, order=task.order or None)
            out.step_cpu_s = time.process_time() - c0
            out.execute_wall_s = time.perf_counter() - w0
            out.breakdown_s = {
                **robot.timings,
                "perception": perceive_s[0],
                "refine": sum(searched.values()) + (ref.clock[0] if ref is not None else 0.0),
            }
        except InfeasibleSceneError as exc:
            out.refused = True
            out.refused_cubes = tuple((exc.details or {}).get("cubes", ()))
            now = sim.cube_poses()
            first = snaps[0]
            out.moved_before_refusal_m = max(
                float(np.linalg.norm(np.array(now[k].position[:2]) - first[k][0])) for k in now
            )
            out.message = str(exc)
            return out
        except VslError as exc:
            out.error = f"{type(exc).__name__}: {exc}"
            return out
        out.success = bool(report.success and report.goal_met_ground_truth)
        out.message = report.message
        out.replans = report.replans
        out.reordered = report.reordered
        out.clearing = report.clearing_moves
        out.steps = len(report.steps)
        out.action_wall_s = [s.action_wall_s for s in report.steps if s.attempts]
        # a step's wall time includes the schedule search that chose it (and, for the
        # first, the feasibility check), which the executor runs outside the step
        out.refine_wall_s = [searched.get(s.index, 0.0) for s in report.steps if s.attempts]
        out.step_wall_s = [
            s.wall_s + searched.get(s.index, 0.0) for s in report.steps if s.attempts
        ]
        for before, after in itertools.pairwise(snaps):
            dist = {k: float(np.linalg.norm(after[k][0] - before[k][0])) for k in before}
            acted = max(dist, key=lambda k: dist[k])
            for k, d in dist.items():
                if k == acted:
                    continue
                if d > MOVED_M:
                    out.moved += 1
                    out.moved_m.append(d)
                if after[k][1] is not before[k][1]:
                    out.flips += 1
                    out.events.append(
                        f"{k} {before[k][1]}->{after[k][1]} moved {d:.3f} (acted {acted})"
                    )
    return out


def summarize(trials: list[Trial]) -> dict[str, Any]:
    """Figures of one set."""
    n = len(trials)
    ok = [t for t in trials if t.success]
    walls = [w for t in trials for w in t.action_wall_s]
    steps = [w for t in trials for w in t.step_wall_s]
    n_steps = sum(len(t.step_wall_s) for t in trials)

    def q(xs: list[float], p: float) -> float | None:
        return float(np.percentile(xs, p)) if xs else None

    timed = [t for t in trials if t.breakdown_s and t.steps]
    n_timed = sum(t.steps for t in timed)
    breakdown: dict[str, float] | None = None
    if n_timed:
        parts = ("ik", "physics", "render", "perception", "refine")
        breakdown = {k: sum(t.breakdown_s[k] for t in timed) / n_timed for k in parts}
        total = sum(t.execute_wall_s for t in timed) / n_timed
        breakdown["rest"] = total - sum(breakdown.values())
        breakdown["total"] = total

    return {
        "trials": n,
        "successes": len(ok),
        "success_rate": len(ok) / max(1, n),
        "flips_in_successful": sum(t.flips for t in ok),
        "flips_all": sum(t.flips for t in trials),
        "bystanders_moved_5mm": sum(t.moved for t in trials),
        "bystanders_moved_5mm_in_successful": sum(t.moved for t in ok),
        "bystander_moved_max_m": max((m for t in trials for m in t.moved_m), default=0.0),
        "clearing_moves": sum(t.clearing for t in trials),
        "reordered_trials": sum(t.reordered for t in trials),
        "replans_median": float(np.median([t.replans for t in trials])) if trials else None,
        "replans_total": sum(t.replans for t in trials),
        "refused_before_motion": sum(t.refused for t in trials),
        "refused_with_cubes_named": sum(t.refused and bool(t.refused_cubes) for t in trials),
        "moved_before_refusal_max_m": max(
            (t.moved_before_refusal_m for t in trials if t.refused), default=0.0
        ),
        "action_wall_s_median": q(walls, 50),
        "action_wall_s_p90": q(walls, 90),
        "step_wall_s_median": q(steps, 50),
        "step_wall_s_p90": q(steps, 90),
        "refine_wall_s_median": q([w for t in trials for w in t.refine_wall_s], 50),
        "step_cpu_s_mean": sum(t.step_cpu_s for t in trials) / n_steps if n_steps else None,
        "step_breakdown_s_mean": breakdown,
        "errors": [t.error for t in trials if t.error],
        "failures": [t.message for t in trials if not t.success and not t.refused][:20],
        "flip_events": [f"trial {i}: {e}" for i, t in enumerate(trials) for e in t.events][:40],
        "refused_trials": [i for i, t in enumerate(trials) if t.refused],
        "failed_trials": [i for i, t in enumerate(trials) if not t.success and not t.refused],
    }


def scenes(name: str, trials: int, seed: int) -> list[SceneSpec]:
    """The ``trials`` seeded scenes of one set, in order (one generator per set)."""
    rng = np.random.default_rng([seed, SETS.index(name)])
    return [scene_of(name, rng) for _ in range(trials)]


_WORKER: dict[str, Any] = {}


def _init_worker(library: PrimitiveLibrary, name: str, legacy: bool) -> None:
    _WORKER.update(library=library, task=task_of(name), models=domain(), legacy=legacy)


def _run_one(spec: SceneSpec) -> Trial:
    w = _WORKER
    return run_trial(spec, w["task"], w["models"], w["library"], legacy=w["legacy"])


def run_set(
    name: str,
    trials: int,
    seed: int,
    library: PrimitiveLibrary,
    *,
    legacy: bool = False,
    progress: Callable[[int, Trial], None] | None = None,
    jobs: int = 1,
) -> dict[str, Any]:
    """Run ``trials`` seeded scenes of one set; its figures.

    ``jobs > 1`` runs the trials in that many worker processes (spawned, each
    with its own renderer); the scenes are drawn here, in order, so the trials
    and their outcomes are those of the serial run.
    """
    specs = scenes(name, trials, seed)
    if jobs > 1:
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(jobs, initializer=_init_worker, initargs=(library, name, legacy)) as pool:
            rows = []
            for i, t in enumerate(pool.imap(_run_one, specs)):
                rows.append(t)
                if progress is not None:
                    progress(i, t)
        return summarize(rows)
    models = domain()
    task = task_of(name)
    rows = []
    for i, spec in enumerate(specs):
        t = run_trial(spec, task, models, library, legacy=legacy)
        rows.append(t)
        if progress is not None:
            progress(i, t)
    return summarize(rows)
