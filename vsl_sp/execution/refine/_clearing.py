"""Clearing moves: slides that open a blocked corridor, searched jointly with its destination.

A push or pull none of whose candidate motions is clear (:meth:`Refiner.options`)
may still be done once the cubes in the way of one of them are slid along
the line, out of that candidate's swept corridor. For every candidate with at
most ``budget`` cubes in the way (fewest first), each blocker in turn (every
order) takes the shortest clear slide that leaves its square ``margin`` outside
the candidate's corridor; the slides are then checked by evaluating the move
again from the predicted positions. The moved cube may instead be slid itself
first: its corridor moves with it. A slide's landing scatters by about a
centimetre, so the next length the same way is taken when that works too.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from vsl_sp.execution.geometry import LineLike
from vsl_sp.execution.refine._geometry import box_gaps, footprint_boxes, hand_frame
from vsl_sp.execution.refine._types import Refinement, _Candidates

if TYPE_CHECKING:
    from vsl_sp.execution.refine._refiner import Boxes, Refiner

Way = tuple[tuple[Refinement, ...], Refinement]
"""Clearing slides, then the motion they make clear."""

_SOLUTIONS = 3
"""Working slide lengths of the moved cube itself kept per way along the line."""
DISTINCT_M = 0.02
"""Destinations closer than this count as one (the schedule's distinct choices)."""


def find_ways(
    ref: Refiner,
    action: str,
    symbol: str,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
    budget: int,
    reserved: Boxes | None,
    others: bool = False,
) -> list[Way]:
    """Ways to make ``action`` on ``symbol`` clear with at most ``budget`` slides, best first.

    Fewest slides first, then shortest (module docstring); ``[((), motion)]``
    when the move is clear as it is, ``[]`` when no way is found. ``others``:
    only slides of other cubes opening one of the blocked candidates, even when
    another candidate is clear already (its destination may block a later step).
    """
    cands = ref._candidates(action, symbol, positions, line, reserved)
    if not len(cands.targets):
        return []
    if cands.clear[0] and not others:
        return [((), ref._refinement(cands, 0))]
    if budget <= 0:
        return []
    found = (
        []
        if others
        else [
            ((1, _length(w[0])), w)
            for w in _own_slides(ref, action, symbol, positions, line, reserved)
        ]
    )
    blocked = cands.gaps < ref.corridor.margin
    count = blocked.sum(axis=1)
    order = [int(k) for k in np.argsort(count, kind="stable") if 0 < count[k] <= budget]
    solved: list[np.ndarray] = []
    for k in order[: ref.settings.clearing_candidates]:
        if len(solved) >= ref.settings.branching:
            break  # enough ways
        if any(np.hypot(*(cands.targets[k] - t)) < DISTINCT_M for t in solved):
            continue  # a destination a found way already goes to
        boxes = footprint_boxes(cands.cube_path[k], cands.hand_path[k], ref.corridor)
        blockers = [cands.names[j] for j in np.nonzero(blocked[k])[0]]
        for perm in itertools.permutations(blockers):
            ways = []
            for slides in _slide_out(ref, perm, boxes, positions, line, reserved):
                moved = {**positions, **{r.symbol: r.destination for r in slides}}
                after = ref._candidates(action, symbol, moved, line, reserved)
                if len(after.targets) and after.clear[0]:
                    ways.append(
                        ((len(slides), _length(slides)), (slides, ref._refinement(after, 0)))
                    )
            if ways:
                found += ways
                solved.append(cands.targets[k])
                break
    found.sort(key=lambda f: f[0][0])  # stable: own slides keep their scatter-safe order
    return [w for _, w in found]


def _length(slides: tuple[Refinement, ...]) -> float:
    return sum(float(np.hypot(*(r.goals.cube_target - r.goals.cube_start))) for r in slides)


def _own_slides(
    ref: Refiner,
    action: str,
    symbol: str,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
    reserved: Boxes | None,
) -> list[Way]:
    """Clear slides of the moved cube itself after which its move is clear, a few each way:
    the shortest of each way after the next length (landing scatter), then the rest."""
    slides = ref._candidates("slide", symbol, positions, line, reserved)
    out: list[Way] = []
    for side in _sides(slides):
        works: list[Way] = []
        for i in side:
            if not slides.clear[i] or len(works) >= _SOLUTIONS:
                break
            moved = {**positions, symbol: _xy(slides.targets[i])}
            after = ref._candidates(action, symbol, moved, line, reserved)
            if len(after.targets) and after.clear[0]:
                works.append(((ref._refinement(slides, i),), ref._refinement(after, 0)))
            elif works:
                break
        out += works[1:2] + works[:1] + works[2:]
    return out


def _sides(slides: _Candidates) -> list[list[int]]:
    """Slide indices per way along the line, shortest first."""
    length = np.linalg.norm(slides.targets - slides.start, axis=1)
    if not len(length):
        return []
    way = slides.targets - slides.start
    order = np.argsort(length, kind="stable")
    return [[int(i) for i in order if np.sign(way[i] @ way[0]) == s] for s in (1.0, -1.0)]


def _slide_out(
    ref: Refiner,
    blockers: tuple[str, ...],
    boxes: Boxes,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
    reserved: Boxes | None,
) -> list[tuple[Refinement, ...]]:
    """Clear slides of each blocker in turn, each leaving it ``margin`` outside ``boxes``:
    one per way along the line for the first blocker, the best for the others."""
    out: list[tuple[Refinement, ...]] = []
    first = _slide_picks(ref, blockers[0], boxes, positions, line, reserved)
    for r0 in first:
        pos = {**positions, r0.symbol: r0.destination}
        seq = [r0]
        for b in blockers[1:]:
            rest = _slide_picks(ref, b, boxes, pos, line, reserved)
            if not rest:
                break
            seq.append(rest[0])
            pos[b] = rest[0].destination
        else:
            out.append(tuple(seq))
    return out


def _slide_picks(
    ref: Refiner,
    mover: str,
    boxes: Boxes,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
    reserved: Boxes | None,
) -> list[Refinement]:
    """Per way along the line, the shortest clear slide of ``mover`` out of ``boxes`` (or the
    next length, when that is out too: landing scatter); shortest first."""
    g = ref.corridor
    slides = ref._candidates("slide", mover, positions, line, reserved)
    if not len(slides.targets):
        return []
    outside = box_gaps(
        slides.targets, (g.cube_half, g.cube_half), boxes[0], boxes[1], hand_frame(g)
    ).min(axis=-1)
    ok = slides.clear & (outside >= g.margin)
    length = np.linalg.norm(slides.targets - slides.start, axis=1)
    picks: list[tuple[float, int]] = []
    for idx in _sides(slides):
        for n, i in enumerate(idx):
            if ok[i]:
                pick = idx[n + 1] if n + 1 < len(idx) and ok[idx[n + 1]] else i
                picks.append((float(length[i]), pick))
                break
    return [ref._refinement(slides, i) for _, i in sorted(picks)]


def _xy(v: np.ndarray) -> tuple[float, float]:
    return (float(v[0]), float(v[1]))


__all__ = ["DISTINCT_M", "Way", "find_ways"]
