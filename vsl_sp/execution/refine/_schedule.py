"""The schedule search: order the steps and choose every motion (see :meth:`Refiner.schedule`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from vsl_sp.execution.geometry import LineLike
from vsl_sp.execution.refine._clearing import DISTINCT_M
from vsl_sp.execution.refine._types import (
    Blocked,
    Refinement,
    Schedule,
    ScheduledMove,
    StepKey,
    _Candidates,
    eligible,
)

if TYPE_CHECKING:
    from vsl_sp.execution.refine._refiner import Boxes, Refiner


def schedule(
    ref: Refiner,
    steps: Sequence[StepKey],
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
) -> Schedule:
    """:meth:`Refiner.schedule` (its docstring says how)."""
    for clearing in (False, True):  # a schedule without clearing moves if there is one
        if clearing and ref.settings.max_clearing <= 0:
            break
        budget = [ref.settings.max_expansions]
        pending = list(range(len(steps)))
        found = _search(ref, steps, pending, dict(positions), line, budget, clearing)
        if found is not None:
            return Schedule(found)
    return _greedy(ref, steps, positions, line)


def _choices(
    ref: Refiner,
    steps: Sequence[StepKey],
    pending: Sequence[int],
    i: int,
    pos: Mapping[str, tuple[float, float]],
    line: LineLike,
    clearing: bool,
) -> list[ScheduledMove]:
    """Clear motions of step ``i`` (``clearing``: those needing clearing slides first)."""
    key = steps[i]
    reserved = _reserved(ref, steps, pending, i, pos, line)
    cands = ref._candidates(key.action, key.symbol, pos, line, reserved)
    picks = [ScheduledMove(i, (), r) for r in _distinct_clear(ref, cands, ref.settings.branching)]
    if not clearing:
        return picks
    if not picks:
        ways = ref.clearing_ways(key.action, key.symbol, pos, line, None, reserved)
        return [ScheduledMove(i, w[0], w[1]) for w in ways[: ref.settings.branching]]
    # clear already, but its clear destinations may block a later step: slides of
    # the cubes in the way of its other destinations first
    ways = ref.clearing_ways(key.action, key.symbol, pos, line, None, reserved, others=True)
    picks = [ScheduledMove(i, w[0], w[1]) for w in ways[: ref.settings.branching] if w[0]]
    if ref.settings.max_clearing > 0:
        # or first slide the cube itself (every clear length): another start may
        # leave the later steps' corridors free
        slides = ref._candidates("slide", key.symbol, pos, line, reserved)
        for j in range(len(slides.targets)):
            if not slides.clear[j]:
                break
            slide = ref._refinement(slides, j)
            moved = {**pos, key.symbol: slide.destination}
            after = ref._candidates(key.action, key.symbol, moved, line, reserved)
            for m in _distinct_clear(ref, after, 2):
                picks.append(ScheduledMove(i, (slide,), m))
    return picks


def _distinct_clear(ref: Refiner, cands: _Candidates, limit: int) -> list[Refinement]:
    """Up to ``limit`` clear motions of ``cands``, best first, destinations 2 cm apart."""
    out: list[Refinement] = []
    for j in range(len(cands.targets)):
        if not cands.clear[j] or len(out) >= limit:
            break
        t = cands.targets[j]
        if any(np.hypot(*(t - r.goals.cube_target)) < DISTINCT_M for r in out):
            continue
        out.append(ref._refinement(cands, j))
    return out


def _search(
    ref: Refiner,
    steps: Sequence[StepKey],
    pending: list[int],
    pos: dict[str, tuple[float, float]],
    line: LineLike,
    budget: list[int],
    slides: bool = True,
) -> tuple[ScheduledMove, ...] | None:
    if not pending:
        return ()
    free = [pending[k] for k in eligible([steps[j] for j in pending])]
    tries = [(i, False) for i in free] + ([(i, True) for i in free] if slides else [])
    for i, clearing in tries:
        for move in _choices(ref, steps, pending, i, pos, line, clearing):
            budget[0] -= 1
            if budget[0] < 0:
                return None
            after = dict(pos)
            for r in (*move.clearing, move.motion):
                after[r.symbol] = r.destination
            rest = _search(ref, steps, [j for j in pending if j != i], after, line, budget, slides)
            if rest is not None:
                return (move, *rest)
    return None


def _greedy(
    ref: Refiner,
    steps: Sequence[StepKey],
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
) -> Schedule:
    pending = list(range(len(steps)))
    pos = dict(positions)
    moves: list[ScheduledMove] = []
    while pending:
        free = [pending[i] for i in eligible([steps[i] for i in pending])]
        chosen = next(
            (
                c[0]
                for clearing in (False, True)
                for i in free
                if (c := _choices(ref, steps, pending, i, pos, line, clearing))
            ),
            None,
        )
        if chosen is None:
            return Schedule(tuple(moves), _why(ref, free[0], steps[free[0]], pos, line))
        for r in (*chosen.clearing, chosen.motion):
            pos[r.symbol] = r.destination
        moves.append(chosen)
        pending.remove(chosen.index)
    return Schedule(tuple(moves))


def _reserved(
    ref: Refiner,
    steps: Sequence[StepKey],
    pending: Sequence[int],
    chosen: int,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
) -> Boxes:
    parts = [
        ref.corridor_of(steps[j].action, steps[j].symbol, positions, line)
        for j in pending
        if j != chosen and steps[j].symbol != steps[chosen].symbol
    ]
    if not parts:
        return np.zeros((0, 2)), np.zeros((0, 2))
    return np.concatenate([a for a, _ in parts]), np.concatenate([b for _, b in parts])


def _why(
    ref: Refiner,
    index: int,
    key: StepKey,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
) -> Blocked:
    opts = ref.options(key.action, key.symbol, positions, line)
    m = ref.corridor.margin
    if not opts:
        return Blocked(
            index,
            key.symbol,
            (key.symbol,),
            f"{key.action} {key.symbol}: no destination in the target zone lies within "
            "the arm's reach",
        )
    blockers = sorted({b for o in opts for b in o.blockers})
    best = opts[0]
    return Blocked(
        index,
        key.symbol,
        (key.symbol, *blockers),
        f"{key.action} {key.symbol}: every corridor within "
        f"{ref.settings.max_angle_deg:g} degrees of the line's normal passes within "
        f"{m * 1e3:.0f} mm of {', '.join(blockers)} (best clearance "
        f"{best.clearance_m * 1e3:.0f} mm, to {best.nearest}), and no "
        f"{ref.settings.max_clearing} slides along the line keeping the cubes in their "
        "zones open one",
    )


__all__ = ["schedule"]
