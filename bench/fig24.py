"""Fig. 24: how many demonstrations each order encoding needs ("pull in a given order").

For each trial a random order of ``n`` colours is drawn, and a stream of
random demonstrations of it: every cube starts far or near (probability 1/2,
at least one far) and the tutor pulls the far ones in the order. Two
encodings are compared:

* **constraints** (the paper's VSL: "a single demonstration"): the order of
  ONE demonstration as PDDL 3.0 trajectory constraints. Counted: how many
  random demonstrations are drawn until one of them, alone, suffices.
* **preconditions** (the paper's VSL-SP, "six sets of demonstrations"): the
  rule learner over the first ``k`` demonstrations, the remaining conditions
  as preconditions (``pull green IF orange is near``). Counted: the
  smallest ``k`` that suffices.

"Suffices" means: on EVERY reshuffled scene (all 2^n far/near
configurations of the ``n`` cubes), Fast Downward's validated plan pulls
exactly the far cubes, in the order. The table gives, per ``n``, the mean,
median and largest count over the trials, next to the paper's 1 vs 6
(the paper's demonstrations were chosen by hand, not drawn at random: a
demonstration with every cube far is a full order).

Run: ``python bench/fig24.py [--trials 20] [--sizes 3 4] [--max-demos 40] [--seed 0]
[--json out.json]``. CI runs it with ``--trials 1 --sizes 3``.
"""

from __future__ import annotations

import argparse
import functools
import itertools
import json
import statistics
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from vsl_sp.learning import learn_action_models, learn_task
from vsl_sp.planning import PlanningTask, build_task, plan
from vsl_sp.planning.preconditions import precondition_task, primitive_steps, pulls_problem
from vsl_sp.symbols import (
    ActionModel,
    Demonstration,
    Operation,
    SymbolicState,
    TaskModel,
    Zone,
    object_symbol,
)

F, N = Zone.FAR, Zone.NEAR
PALETTE = ("orange", "green", "yellow", "blue", "red", "purple")
PAPER = {"constraints": 1, "preconditions": 6}


def demonstration(initial: dict[str, Zone], order: Sequence[str]) -> Demonstration:
    """The tutor pulls the far cubes of ``initial`` (colour -> zone) in ``order``."""
    zones = {object_symbol(c): z for c, z in initial.items()}
    colors = {object_symbol(c): c for c in initial}
    start = dict(zones)
    ops = []
    for c in order:
        sym = object_symbol(c)
        if zones[sym] is F:
            ops.append(Operation("pull", sym, c, F, N))
            zones[sym] = N
    return Demonstration.build(ops, start, zones, colors)


def random_demonstration(rng: np.random.Generator, order: Sequence[str]) -> Demonstration:
    """Random initial zones (at least one far), the far cubes pulled in ``order``."""
    while True:
        far = rng.random(len(order)) < 0.5
        if far.any():
            break
    initial = {c: (F if f else N) for c, f in zip(order, far, strict=True)}
    return demonstration(initial, order)


def scenes(colors: Sequence[str]) -> list[SymbolicState]:
    """Every far/near configuration of one cube per colour."""
    syms = {object_symbol(c): c for c in colors}
    return [
        SymbolicState.from_zones(dict(zip(syms, zs, strict=True)), syms)
        for zs in itertools.product((F, N), repeat=len(colors))
    ]


def keeps_order(encode: Callable[[SymbolicState], PlanningTask], order: Sequence[str]) -> bool:
    """Whether Fast Downward's plan on every scene pulls exactly the far cubes in ``order``."""
    for state in scenes(order):
        task = encode(state)
        result = plan(task, timeout_s=30.0)
        if not result.valid:
            return False
        if pulls_problem(primitive_steps(task, result.steps), state, order) is not None:
            return False
    return True


Encoder = Callable[[dict[str, ActionModel], SymbolicState, TaskModel], PlanningTask]


def first_sufficient(
    tasks: Iterable[TaskModel],
    encode: Encoder,
    order: Sequence[str],
    models: dict[str, ActionModel],
    cache: dict[tuple[object, ...], bool],
) -> int | None:
    """1-based index of the first task whose encoding keeps the order everywhere."""
    for k, task in enumerate(tasks, start=1):
        key = (encode.__name__, task.goal, task.order, task.rules)
        if key not in cache:
            cache[key] = keeps_order(functools.partial(_encode, encode, models, task), order)
        if cache[key]:
            return k
    return None


def _encode(
    encode: Encoder, models: dict[str, ActionModel], task: TaskModel, state: SymbolicState
) -> PlanningTask:
    return encode(models, state, task)


def count_constraints(
    demos: Sequence[Demonstration],
    order: Sequence[str],
    models: dict[str, ActionModel],
    cache: dict[tuple[object, ...], bool],
) -> int | None:
    """Demonstrations drawn until one alone (order as constraints) suffices."""
    tasks = (learn_task("pull-in-order", [d], models) for d in demos)
    return first_sufficient(tasks, build_task, order, models, cache)


def count_preconditions(
    demos: Sequence[Demonstration],
    order: Sequence[str],
    models: dict[str, ActionModel],
    cache: dict[tuple[object, ...], bool],
) -> int | None:
    """The fewest first demonstrations whose rules (as preconditions) suffice."""
    tasks = (
        learn_task("pull-in-order", list(demos[:k]), models, goal_learning="rules")
        for k in range(1, len(demos) + 1)
    )
    return first_sufficient(tasks, precondition_task, order, models, cache)


def primitive_models() -> dict[str, ActionModel]:
    """Table 3: push and pull from one demonstration each."""
    push = Demonstration.build(
        [Operation("push", "b_orange", "orange", N, F)],
        {"b_orange": N},
        {"b_orange": F},
        {"b_orange": "orange"},
    )
    pull = Demonstration.build(
        [Operation("pull", "b_green", "green", F, N)],
        {"b_green": F},
        {"b_green": N},
        {"b_green": "green"},
    )
    return learn_action_models([push, pull])


def run(n: int, trials: int, max_demos: int, seed: int) -> dict[str, Any]:
    """Counts for ``trials`` random orders of ``n`` cubes."""
    rng = np.random.default_rng([seed, n])
    models = primitive_models()
    out: dict[str, list[int | None]] = {"constraints": [], "preconditions": []}
    t0 = time.perf_counter()
    for _ in range(trials):
        order = [str(c) for c in rng.permutation(PALETTE[:n])]
        demos = [random_demonstration(rng, order) for _ in range(max_demos)]
        cache: dict[tuple[object, ...], bool] = {}
        out["constraints"].append(count_constraints(demos, order, models, cache))
        out["preconditions"].append(count_preconditions(demos, order, models, cache))
    row: dict[str, Any] = {
        "cubes": n,
        "trials": trials,
        "max_demos": max_demos,
        "seconds": time.perf_counter() - t0,
    }
    for enc, counts in out.items():
        got = [c for c in counts if c is not None]
        row[enc] = {
            "counts": counts,
            "mean": statistics.mean(got) if got else None,
            "median": statistics.median(got) if got else None,
            "max": max(got) if got else None,
            "not_reached": sum(c is None for c in counts),
            "paper": PAPER[enc],
        }
    return row


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def main(argv: list[str] | None = None) -> int:
    """Run the experiment and print (and optionally write) the table."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="random orders per size")
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 4], help="cubes per order")
    parser.add_argument("--max-demos", type=int, default=40, help="demonstrations drawn per trial")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.max_demos < 1 or any(not 2 <= n <= len(PALETTE) for n in args.sizes):
        parser.error(f"--trials and --max-demos >= 1, sizes in 2..{len(PALETTE)}")
    rows = [run(n, args.trials, args.max_demos, args.seed) for n in args.sizes]
    head = (
        f"{'cubes':>5} {'trials':>6} | {'encoding':<13} {'mean':>6} {'median':>6} "
        f"{'max':>4} {'>max':>4} | {'paper':>5}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        for enc in ("constraints", "preconditions"):
            e = r[enc]
            print(
                f"{r['cubes']:>5} {r['trials']:>6} | {enc:<13} {_fmt(e['mean']):>6} "
                f"{_fmt(e['median']):>6} {e['max'] if e['max'] is not None else '-':>4} "
                f"{e['not_reached']:>4} | {e['paper']:>5}"
            )
    print(
        "counts: random demonstrations needed until Fast Downward's plans pull exactly the "
        "far cubes in the order on all 2^n scenes (constraints: until one demonstration "
        "alone suffices; preconditions: the first k together); >max: not reached within "
        f"--max-demos {args.max_demos}"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"seed": args.seed, "rows": rows}, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
