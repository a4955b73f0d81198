"""Benchmark push and pull execution on the simulated arm: success, speed, where the time goes.

For each motion source and action, ``--trials`` random one-cube scenes (cube
in the action's start zone, random borderline offset within +-3 cm and tilt
within +-10 deg, all from ``--seed``) are built; the arm starts at home and
executes the action on the cube's ground-truth position (this measures the
arm, not perception); success = the cube ends in the target zone (far for
push, near for pull; not within the 2 cm straddle margin of the line) and
upright. With ``--cubes K > 1`` the other cubes are placed at random too and
``disturbed_others`` counts trials that moved any of them by more than 5 mm
(the pushed cube running into a neighbour in its path counts) and
``rezoned_others`` those that changed another cube's zone. After the
action the overhead camera is rendered twice, as the executor observes: the
first frame of a scene includes creating its renderer (reported separately),
the second is the steady-state cost of one frame.

Motion sources:

* ``scripted``: the minimum-jerk via-point reference motions of ``sim.arm``;
* ``dmp``: the primitive library of ``vsl_sp.execution.primitives`` learned
  from ``--demos`` kinesthetic demonstrations per action
  (``sim.kinesthetic.teach``).

Timing is ``time.perf_counter`` accounting inside ``SimRobot`` (IK, physics,
rendering); ``other`` is the rest of the action's wall time (trajectory
generation, Python bookkeeping). Real-time factor = simulated seconds / wall
seconds of the action (reach + move + retreat, no rendering). ``cpu s`` is the
process CPU time of the action (``time.process_time``): on a loaded machine the
wall figures grow with contention, the CPU figure much less. Single process,
single thread.

Run: ``MUJOCO_GL=egl python bench/execution.py [--trials 50] [--json out.json]``.

Scenario sets (``--scenarios mixed3,crowded,order4,packed``): whole tasks
through the real executor with perception in the loop, judged by ground truth
(``bench/_scenarios.py`` says what each set is and how bystanders are
counted); ``--legacy SETS`` also runs those sets without the geometric
refinement (every move along the line's normal, plan order), for a
before/after from the same run. Per set: success, bystander zone flips (in
successful runs), bystanders moved > 5 mm, clearing moves, replans,
refused-before-motion, and the median and 90th percentile wall time per
action (the arm's motions of one step: home, primitive, rest) and per
executed step (perception, bookkeeping and the refinement's schedule search
that chose the step included), plus the process CPU
time per step. The per-step breakdown is the mean over every execution of a
set (from the plan's first step to the final rest): ``ik`` and ``physics``
(``SimRobot``'s accounting of the differential IK and ``mj_step``),
``render`` (overhead camera frames), ``perception`` (the executor's image to
scene), ``refine`` (the refinement's schedule searches, which the executor runs
before each step and once before any motion, outside the step's own report),
``rest`` (everything else: trajectory generation, the control loop's Python,
plan checks, bookkeeping). ``--jobs N`` runs a set's
trials in N worker processes; the scenes are drawn in the same order as the
serial run, so the outcomes are the same (the wall times are not: workers
share the CPUs).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench._scenarios import SETS, run_set
from sim import ObjectSpec, SceneSpec, Simulator
from sim.arm import Action, SimRobot, is_upright, run_scripted
from sim.kinesthetic import teach
from sim.scene import MAX_BORDERLINE_OFFSET_M, MAX_BORDERLINE_TILT_DEG
from vsl_sp.symbols import Zone

Runner = Callable[[SimRobot, Simulator, Action, str], None]


def _scripted_runner() -> Runner:
    def run(robot: SimRobot, sim: Simulator, action: Action, cube: str) -> None:
        run_scripted(robot, sim, action, cube, go_home=False)

    return run


def _dmp_runner(demos: int, seed: int) -> tuple[Runner, dict[str, Any]]:
    from vsl_sp.execution.primitives import PrimitiveLibrary

    t0 = time.perf_counter()
    recordings = teach(demos, seed)
    t_teach = time.perf_counter() - t0
    t0 = time.perf_counter()
    library = PrimitiveLibrary().learn(recordings)
    t_learn = time.perf_counter() - t0

    def run(robot: SimRobot, sim: Simulator, action: Action, cube: str) -> None:
        xy = sim.cube_poses()[cube].position[:2]
        path = library.trajectory(
            action.value, xy, sim.borderline, robot.palm_position(), robot.control_dt
        )
        robot.follow(path, robot.control_dt)

    info = {
        "demos_per_action": demos,
        "teach_wall_s": t_teach,
        "learn_wall_s": t_learn,
        "recordings": {k: len(v) for k, v in recordings.items()},
    }
    return run, info


_OTHERS = ("green", "blue", "orange", "yellow", "cyan", "purple", "magenta")


def _trial_specs(action: Action, trials: int, seed: int, cubes: int) -> list[SceneSpec]:
    rng = np.random.default_rng(seed + (0 if action is Action.PUSH else 1))
    zone = Zone.NEAR if action is Action.PUSH else Zone.FAR
    others = tuple(ObjectSpec(c) for c in _OTHERS[: max(0, cubes - 1)])
    return [
        SceneSpec(
            (ObjectSpec("red", zone), *others),
            seed=int(rng.integers(1 << 31)),
            borderline_offset=float(rng.uniform(-1, 1) * MAX_BORDERLINE_OFFSET_M),
            borderline_tilt_deg=float(rng.uniform(-1, 1) * MAX_BORDERLINE_TILT_DEG),
        )
        for _ in range(trials)
    ]


@dataclass(frozen=True)
class Trial:
    """One executed action: outcome and time accounting (seconds)."""

    success: bool
    signed_distance_m: float
    wall_s: float
    cpu_s: float
    sim_s: float
    ik_s: float
    physics_s: float
    first_render_s: float
    render_s: float
    others_moved_m: float
    others_rezoned: int
    error: str | None


def run_trials(
    runner: Runner, action: Action, specs: list[SceneSpec], render: bool
) -> dict[str, Any]:
    """Execute ``action`` once per scene; success rate and time accounting."""
    target = Zone.FAR if action is Action.PUSH else Zone.NEAR
    rows = []
    for spec in specs:
        with Simulator(spec) as sim:
            robot = SimRobot(sim)
            cube = sim.cube_names[0]
            poses0 = sim.cube_poses()
            before = {k: np.array(p.position) for k, p in poses0.items()}
            robot.reset_timings()
            t_sim0 = float(sim.data.time)
            w0 = time.perf_counter()
            c0 = time.process_time()
            error = None
            try:
                runner(robot, sim, action, cube)
            except Exception as exc:  # a refused/failed motion is a failed trial
                error = f"{type(exc).__name__}: {exc}"
            wall = time.perf_counter() - w0
            cpu = time.process_time() - c0
            sim_s = float(sim.data.time) - t_sim0
            timings = dict(robot.timings)
            first = steady = 0.0
            if render:  # the first frame of a scene includes creating its renderer
                robot.observe("overhead")
                first = robot.timings["render"]
                robot.observe("overhead")
                steady = robot.timings["render"] - first
            sim.settle()
            after = sim.cube_poses()
            pose = after[cube]
            moved = [float(np.linalg.norm(after[k].position - v)) for k, v in before.items()]
            others_moved = max(
                (m for k, m in zip(before, moved, strict=True) if k != cube), default=0.0
            )
            rows.append(
                Trial(
                    success=bool(pose.zone is target and is_upright(pose.quaternion)),
                    signed_distance_m=pose.signed_distance_m,
                    wall_s=wall,
                    cpu_s=cpu,
                    sim_s=sim_s,
                    ik_s=timings["ik"],
                    physics_s=timings["physics"],
                    first_render_s=first,
                    render_s=steady,
                    others_moved_m=others_moved,
                    others_rezoned=sum(
                        after[k].zone is not poses0[k].zone for k in before if k != cube
                    ),
                    error=error,
                )
            )
    ok = sum(r.success for r in rows)
    walls = [r.wall_s for r in rows]
    total_wall = sum(walls)
    ik = sum(r.ik_s for r in rows)
    phys = sum(r.physics_s for r in rows)
    rend = sum(r.render_s for r in rows)
    return {
        "trials": len(rows),
        "successes": ok,
        "success_rate": ok / max(1, len(rows)),
        "wall_s_median": statistics.median(walls),
        "wall_s_max": max(walls),
        "cpu_s_median": statistics.median(r.cpu_s for r in rows),
        "rtf_cpu_median": statistics.median(r.sim_s / r.cpu_s for r in rows),
        "sim_s_median": statistics.median(r.sim_s for r in rows),
        "rtf_median": statistics.median(r.sim_s / r.wall_s for r in rows),
        "ik_ms_per_action": 1e3 * ik / len(rows),
        "physics_ms_per_action": 1e3 * phys / len(rows),
        "other_ms_per_action": 1e3 * (total_wall - ik - phys) / len(rows),
        "render_ms_per_frame": 1e3 * rend / len(rows) if render else None,
        "first_render_ms": 1e3 * sum(r.first_render_s for r in rows) / len(rows)
        if render
        else None,
        "disturbed_others": sum(r.others_moved_m > 0.005 for r in rows),
        "rezoned_others": sum(r.others_rezoned > 0 for r in rows),
        "share_ik": ik / total_wall,
        "share_physics": phys / total_wall,
        "share_render_incl": rend / (total_wall + rend) if render else None,
        "failures": [
            {"trial": i, "signed_distance_m": r.signed_distance_m, "error": r.error}
            for i, r in enumerate(rows)
            if not r.success
        ],
    }


def scenarios(args: argparse.Namespace) -> int:
    """``--scenarios``: whole tasks per set (see the module docstring)."""
    from vsl_sp.execution.primitives import PrimitiveLibrary

    names = [n for n in args.scenarios.split(",") if n]
    legacy = [n for n in args.legacy.split(",") if n]
    unknown = sorted(set(names + legacy) - set(SETS))
    if unknown:
        print(f"unknown scenario sets {unknown}; known: {', '.join(SETS)}", file=sys.stderr)
        return 2
    trials = 200 if args.trials_given is None else args.trials_given
    t0 = time.perf_counter()
    library = PrimitiveLibrary().learn(teach(args.demos, args.seed + 17))
    teach_s = time.perf_counter() - t0
    runs = [(n, False) for n in names] + [(n, True) for n in legacy]
    results: dict[str, Any] = {}

    def write() -> None:  # after every set, so a long run that is stopped keeps what it did
        if args.json:
            payload = {
                "benchmark": "execution-scenarios",
                "command": " ".join(sys.argv),
                "trials_per_set": trials,
                "seed": args.seed,
                "python": platform.python_version(),
                "cpu_count": os.cpu_count(),
                "results": results,
            }
            Path(args.json).write_text(json.dumps(payload, indent=2))

    for name, old in runs:
        key = f"{name}_legacy" if old else name
        w0 = time.perf_counter()
        results[key] = run_set(name, trials, args.seed, library, legacy=old, jobs=args.jobs)
        results[key]["wall_s"] = time.perf_counter() - w0
        print(f"  {key}: done in {results[key]['wall_s']:.0f} s", file=sys.stderr, flush=True)
        write()

    def f(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)

    header = (
        f"{'set':<16}{'success':>11}{'flips':>7}{'moved>5mm':>11}{'clearing':>10}"
        f"{'replans med':>12}{'refused':>10}{'act wall med/p90 s':>20}{'step wall med/p90 s':>21}"
        f"{'step cpu s':>11}"
    )
    print(header)
    print("-" * len(header))
    for key, r in results.items():
        print(
            f"{key:<16}{r['successes']:>5}/{r['trials']:<5}{r['flips_in_successful']:>7}"
            f"{r['bystanders_moved_5mm']:>11}{r['clearing_moves']:>10}"
            f"{f(r['replans_median'], '.0f'):>12}"
            f"{r['refused_before_motion']:>5}/{r['trials']:<4}"
            f"{f(r['action_wall_s_median'], '.2f'):>13}/{f(r['action_wall_s_p90'], '.2f'):<6}"
            f"{f(r['step_wall_s_median'], '.2f'):>14}/{f(r['step_wall_s_p90'], '.2f'):<6}"
            f"{f(r['step_cpu_s_mean'], '.2f'):>11}"
        )
    print(
        f"seed {args.seed}, {trials} trials per set, library from {args.demos} kinesthetic "
        f"demonstrations per action ({teach_s:.0f} s), {os.cpu_count()} CPUs, "
        f"{args.jobs} worker process(es)"
    )
    print("\nwall time per executed step (mean over the sets' executions), seconds:")
    parts = ("ik", "physics", "render", "perception", "refine", "rest", "total")
    print(f"{'set':<16}" + "".join(f"{p:>12}" for p in parts))
    for key, r in results.items():
        b = r.get("step_breakdown_s_mean")
        if b:
            print(f"{key:<16}" + "".join(f"{b[p]:>12.3f}" for p in parts))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--trials",
        type=int,
        default=None,
        dest="trials_given",
        help="trials per action and source (default 50), or per scenario set (default 200)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--source", choices=("scripted", "dmp", "both"), default="both", help="motion source"
    )
    parser.add_argument("--demos", type=int, default=5, help="demonstrations per action (dmp)")
    parser.add_argument("--no-render", action="store_true", help="skip the per-action render")
    parser.add_argument(
        "--cubes", type=int, default=1, help="cubes per scene (the red one is acted on)"
    )
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    parser.add_argument(
        "--scenarios", metavar="SETS", help="comma-separated scenario sets: " + ",".join(SETS)
    )
    parser.add_argument(
        "--legacy", metavar="SETS", default="", help="also run these sets without the refinement"
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="worker processes for the scenario trials (same seeded scenes and outcomes)",
    )
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    if args.scenarios:
        return scenarios(args)
    args.trials = 50 if args.trials_given is None else args.trials_given

    sources: dict[str, Runner] = {}
    extra: dict[str, Any] = {}
    if args.source in ("scripted", "both"):
        sources["scripted"] = _scripted_runner()
    if args.source in ("dmp", "both"):
        runner, info = _dmp_runner(args.demos, args.seed + 17)
        sources["dmp"] = runner
        extra["dmp_library"] = info

    results: dict[str, Any] = {}
    for name, runner in sources.items():
        for action in (Action.PUSH, Action.PULL):
            specs = _trial_specs(action, args.trials, args.seed, args.cubes)
            results[f"{name}_{action.value}"] = run_trials(
                runner, action, specs, render=not args.no_render
            )

    header = (
        f"{'source/action':<16}{'success':>9}{'wall s':>8}{'max s':>7}{'cpu s':>7}{'sim s':>7}"
        f"{'RTF':>6}"
        f"{'IK ms':>8}{'phys ms':>9}{'other ms':>9}{'render ms':>10}{'1st render':>11}"
        f"{'disturbed':>10}{'rezoned':>8}"
    )
    print(header)
    print("-" * len(header))
    for key, r in results.items():
        render = f"{r['render_ms_per_frame']:.0f}" if r["render_ms_per_frame"] is not None else "-"
        first = f"{r['first_render_ms']:.0f}" if r["first_render_ms"] is not None else "-"
        print(
            f"{key:<16}{r['successes']:>4}/{r['trials']:<4}{r['wall_s_median']:>8.2f}"
            f"{r['wall_s_max']:>7.2f}{r['cpu_s_median']:>7.2f}{r['sim_s_median']:>7.1f}"
            f"{r['rtf_median']:>6.1f}"
            f"{r['ik_ms_per_action']:>8.0f}{r['physics_ms_per_action']:>9.0f}"
            f"{r['other_ms_per_action']:>9.0f}{render:>10}{first:>11}"
            f"{r['disturbed_others']:>10}{r['rezoned_others']:>8}"
        )
    if "dmp_library" in extra:
        info = extra["dmp_library"]
        print(
            f"dmp library: {info['demos_per_action']} demonstrations per action, "
            f"teaching {info['teach_wall_s']:.1f} s, learning {info['learn_wall_s'] * 1e3:.0f} ms"
        )
    payload = {
        "benchmark": "execution",
        "trials_per_action": args.trials,
        "cubes_per_scene": args.cubes,
        "seed": args.seed,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "results": results,
        **extra,
    }
    for key, r in results.items():  # flat headline keys
        payload[f"{key}_success_rate"] = r["success_rate"]
        payload[f"{key}_wall_s"] = r["wall_s_median"]
        payload[f"{key}_cpu_s"] = r["cpu_s_median"]
        payload[f"{key}_rtf"] = r["rtf_median"]
    if args.json:
        Path(args.json).write_text(json.dumps(payload, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
