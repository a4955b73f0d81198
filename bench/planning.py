"""Planning latency: VSL-SP's default planner against the raw Fast Downward driver.

For N = 3, 10, 30, 100 cubes (all far, goal "every cube near"), with and
without a full order chain (N - 1 sometime-before + N - 1 sometime-after
constraints, in the reverse of the order Fast Downward picks when left alone),
this measures, as the median (and the minimum, less sensitive to other load on
the machine) over ``--repeat`` runs:

* the phases of :func:`vsl_sp.planning.plan` with the default planner
  (``fast-downward``): UP model build, constraint compilation (UP's
  TrajectoryConstraintsRemover), in-process FD translation, FD search
  (``lama-first``), validation and total;
* ``pddl_write``: writing the PDDL 3.0 files with UP's PDDLWriter (what the
  service stores; not part of the default planner's path);
* ``up_engine_total``: the same task through UP's own Fast Downward engine
  (``plan(task, "up:fast-downward")``: the same compilation, then UP's
  PDDLWriter, the FD driver and UP's plan parsing), validated;
* ``raw_driver``: Fast Downward's own driver (``fast-downward.py --alias
  lama-first``) run as a fresh process on PDDL files WITHOUT trajectory
  constraints -- FD cannot read PDDL 3.0 constraints, so for the ordered case it
  gets the files (written by UP's PDDLWriter) of the problem as compiled by UP's
  TrajectoryConstraintsRemover after dropping the goal-implied constraints --
  exactly the problem the default planner's search solves; for the free case
  the plain files. It therefore measures the driver's process start-up, its
  PDDL parsing and translation and the same search.

With ``--parallel K`` it measures instead what other plans cost the default
planner: the p50 (and p90) of ``fast-downward`` plans on the ordered N = 10
task, idle, then while K threads plan the same task in a loop with
``--engine`` (default ``up:fast-downward-opt``: UP's engine, whose executable
runs without holding the process-wide UP lock). Target: busy p50 <= 1.5 x idle.
The planner scheduling policy in force (heavy planners, their slots and
niceness: ``VSL_SP_HEAVY_PLANNERS``...) is printed with the load average;
``--no-policy`` switches it off (no planner heavy), for a before/after in one
session.

Usage: ``python bench/planning.py [--repeat 5] [--sizes 3 10 30 100] [--json PATH]``,
``python bench/planning.py --parallel 3 [--repeat 30] [--engine up:fast-downward-opt]
[--no-policy]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import up_fast_downward

from vsl_sp.planning import (
    PlanningTask,
    SchedulingPolicy,
    build_task,
    plan,
    scheduling_policy,
    set_scheduling_policy,
    write_pddl,
)
from vsl_sp.planning.pddl_io import write_up_pddl
from vsl_sp.planning.planners._compile import compile_constraints, drop_goal_implied
from vsl_sp.planning.up_model import UP_LOCK, to_up
from vsl_sp.symbols import (
    FAR,
    VARIABLE,
    ActionModel,
    Atom,
    OrderStep,
    SymbolicState,
    TaskGoal,
    TaskModel,
    Zone,
    object_symbol,
)

FAR_B = Atom(FAR, (VARIABLE,))
MODELS = (
    ActionModel(
        "push", (VARIABLE,), frozenset(), frozenset({FAR_B}), frozenset({FAR_B}), frozenset()
    ),
    ActionModel(
        "pull", (VARIABLE,), frozenset({FAR_B}), frozenset(), frozenset(), frozenset({FAR_B})
    ),
)
DRIVER = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
PHASES = ("model_build", "compile", "translate", "search", "validate", "total")


def make_task(n: int, ordered: bool) -> PlanningTask:
    """N far cubes c0..c{n-1}; the order (if any) is c{n-1} first, c0 last."""
    colors = [f"c{i:03d}" for i in range(n)]
    scene = SymbolicState.from_zones(
        {object_symbol(c): Zone.FAR for c in colors}, {object_symbol(c): c for c in colors}
    )
    order = tuple(OrderStep(c, Zone.NEAR) for c in reversed(colors))
    task = TaskModel(f"bench-{n}", TaskGoal(all_objects=Zone.NEAR), order)
    return build_task(MODELS, scene, task, use_order=ordered)


def _driver_files(task: PlanningTask) -> tuple[str, str]:
    if not task.constraints:
        files = write_pddl(task, served=False)
        return files.domain, files.problem
    with UP_LOCK:
        compiled = compile_constraints(to_up(drop_goal_implied(task)).problem)
    files = write_up_pddl(compiled.problem)
    return files.domain, files.problem


def time_driver(task: PlanningTask) -> float:
    """Wall time of one FD driver run (fresh process) on constraint-free files."""
    domain, problem = _driver_files(task)
    with tempfile.TemporaryDirectory(prefix="vsl-sp-bench-") as tmp:
        d = Path(tmp)
        (d / "domain.pddl").write_text(domain)
        (d / "problem.pddl").write_text(problem)
        cmd = [
            sys.executable,
            str(DRIVER),
            "--plan-file",
            str(d / "plan"),
            "--alias",
            "lama-first",
            str(d / "domain.pddl"),
            str(d / "problem.pddl"),
        ]
        start = time.perf_counter()
        out = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=120)
        elapsed = time.perf_counter() - start
        if out.returncode != 0 or not (d / "plan").exists():
            raise RuntimeError(f"FD driver failed ({out.returncode}): {out.stdout[-500:]}")
    return elapsed


def bench_case(n: int, ordered: bool, repeat: int) -> dict[str, Any]:
    """Median timings (seconds) of every phase for one case."""
    samples: dict[str, list[float]] = {
        k: [] for k in (*PHASES, "pddl_write", "up_engine_total", "raw_driver")
    }
    steps = 0
    for _ in range(repeat):
        task = make_task(n, ordered)
        t = time.perf_counter()
        write_pddl(task)
        samples["pddl_write"].append(time.perf_counter() - t)
        result = plan(task)
        if not result.valid:
            raise RuntimeError(f"N={n} ordered={ordered}: {result.status} {result.message}")
        steps = len(result.steps)
        for k in PHASES:
            samples[k].append(result.timings.get(k, 0.0))
        up_result = plan(task, "up:fast-downward", timeout_s=120)
        samples["up_engine_total"].append(up_result.timings["total"])
        samples["raw_driver"].append(time_driver(task))
    row: dict[str, Any] = {"n": n, "ordered": ordered, "constraints": 2 * (n - 1) if ordered else 0}
    row["plan_length"] = steps
    row.update({k: statistics.median(v) for k, v in samples.items()})
    row["min"] = {k: min(v) for k, v in samples.items()}
    return row


def _percentile(xs: list[float], q: float) -> float:
    ordered = sorted(xs)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def bench_parallel(k: int, repeat: int, engine: str) -> dict[str, Any]:
    """p50/p90 of default-planner plans idle and while ``k`` threads plan with ``engine``."""
    import threading

    task = make_task(10, True)

    def sample() -> list[float]:
        out = []
        for _ in range(repeat):
            t = time.perf_counter()
            if not plan(task).valid:
                raise RuntimeError("fast-downward found no plan")
            out.append(time.perf_counter() - t)
        return out

    idle = sample()
    stop = threading.Event()
    background_runs = [0] * k

    def loop(i: int) -> None:
        while not stop.is_set():
            plan(task, engine, 60)
            background_runs[i] += 1

    threads = [threading.Thread(target=loop, args=(i,), daemon=True) for i in range(k)]
    for th in threads:
        th.start()
    time.sleep(1.0)  # let the background plans get going
    busy = sample()
    stop.set()
    for th in threads:
        th.join()
    row = {
        "engine": engine,
        "threads": k,
        "idle_p50": _percentile(idle, 0.5),
        "idle_p90": _percentile(idle, 0.9),
        "busy_p50": _percentile(busy, 0.5),
        "busy_p90": _percentile(busy, 0.9),
        "background_plans": sum(background_runs),
    }
    row["ratio_p50"] = row["busy_p50"] / row["idle_p50"]
    return row


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print a table (and JSON with ``--json``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[3, 10, 30, 100])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", type=Path, default=None, metavar="PATH")
    ap.add_argument("--parallel", type=int, default=0, metavar="K")
    ap.add_argument("--engine", default="up:fast-downward-opt")
    ap.add_argument(
        "--no-policy",
        action="store_true",
        help="no planner is heavy: every plan runs at once, at normal priority",
    )
    args = ap.parse_args(argv)
    if args.no_policy:
        set_scheduling_policy(SchedulingPolicy(heavy=frozenset()))
    plan(make_task(3, True))  # warm-up: imports, UP environment, FD translator modules
    if args.parallel:
        policy = scheduling_policy()
        load_before = os.getloadavg()
        row = bench_parallel(args.parallel, args.repeat, args.engine)
        row["load_average"] = [load_before, os.getloadavg()]
        row["policy"] = {
            "heavy": "auto" if policy.heavy is None else sorted(policy.heavy),
            "slots": policy.slots,
            "nice": policy.nice,
            "engine_heavy": policy.is_heavy(args.engine),
        }
        print(
            f"fast-downward (N=10, ordered) over {args.repeat} plans; {args.parallel} "
            f"threads planning with {row['engine']} ({row['background_plans']} plans)"
        )
        print(f"  policy: {row['policy']}")
        print(
            "  load average (1, 5, 15 min) before: {:.2f} {:.2f} {:.2f}, after: "
            "{:.2f} {:.2f} {:.2f}".format(*load_before, *os.getloadavg())
        )
        for key in ("idle_p50", "idle_p90", "busy_p50", "busy_p90"):
            print(f"  {key:>9}: {row[key] * 1000:8.1f} ms")
        print(f"  busy p50 / idle p50: {row['ratio_p50']:.2f}")
        if args.json is not None:
            args.json.write_text(json.dumps(row, indent=2))
        return 0
    rows = [bench_case(n, o, args.repeat) for n in args.sizes for o in (False, True)]
    cols = (
        "model_build",
        "compile",
        "translate",
        "search",
        "validate",
        "total",
        "pddl_write",
        "up_engine_total",
        "raw_driver",
    )
    header = f"{'N':>4} {'order':>5} " + " ".join(f"{c:>15}" for c in cols)
    for stat in ("median", "min"):
        print(f"{stat} seconds over {args.repeat} runs")
        print(header)
        for r in rows:
            src = r if stat == "median" else r["min"]
            vals = " ".join(f"{src[c]:>15.4f}" for c in cols)
            print(f"{r['n']:>4} {'yes' if r['ordered'] else 'no':>5} {vals}")
    if args.json is not None:
        args.json.write_text(json.dumps({"repeat": args.repeat, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
