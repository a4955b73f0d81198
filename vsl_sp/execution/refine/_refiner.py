"""``Refiner``: destination, approach, order and clearing moves from the perceived cubes."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import LineLike, PrimitiveGeometry, unit2
from vsl_sp.execution.refine._geometry import (
    CorridorGeometry,
    Workspace,
    box_gaps,
    commanded_targets,
    contact_palms,
    corridor_gaps,
    footprint_boxes,
    hand_frame,
    hand_points,
    motion_goals,
    polyline,
    push_pull_targets,
    slide_targets,
)
from vsl_sp.execution.refine._types import (
    MOVE_SIGN,
    Blocked,
    Refinement,
    RefinerSettings,
    Schedule,
    ScheduledMove,
    StepKey,
    _Candidates,
    eligible,
)

FloatArray = NDArray[np.float64]
_V = TypeVar("_V")

Boxes = tuple[FloatArray, FloatArray]
"""Rectangles in the hand frame: centres (M, 2) and half extents (M, 2), world metres."""


@dataclass
class Refiner:
    """Chooses where each push or pull goes and how, from the perceived cube positions.

    Parameters
    ----------
    primitive
        The library's contact geometry (faces, standoff, ``zone_depth``).
    corridor
        Cube and hand footprints and the margin (from the robot's model).
    workspace
        Allowed cube centres and palm points.
    settings
        Search ranges.
    """

    primitive: PrimitiveGeometry
    corridor: CorridorGeometry
    workspace: Workspace
    settings: RefinerSettings = field(default_factory=RefinerSettings)
    _cache: dict[object, _Candidates] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _ways: dict[object, tuple[tuple[Refinement, ...], Refinement] | None] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    # -- one motion ------------------------------------------------------------------
    def _candidates(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        reserved: Boxes | None = None,
    ) -> _Candidates:
        return _memo(
            self._cache,
            _memo_key(action, symbol, positions, line, reserved),
            lambda: self._evaluate(action, symbol, positions, line, reserved),
            limit=20000,
        )

    def _evaluate(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        reserved: Boxes | None,
    ) -> _Candidates:
        if action not in MOVE_SIGN and action != "slide":
            raise InvalidInputError(f"no motion for action {action!r}")
        if symbol not in positions:
            raise InvalidInputError(f"no position for {symbol!r}; known: {sorted(positions)}")
        s, p, g = self.settings, self.primitive, self.corridor
        c = np.asarray(positions[symbol], dtype=np.float64)
        n = unit2(line.normal, "borderline normal")
        point = np.asarray(line.point, dtype=np.float64)
        if action == "slide":
            targets, _ = slide_targets(c, n, np.asarray(s.slide_distances))
            angles = np.zeros(len(targets))
            cost = np.linalg.norm(targets - c, axis=1)
        else:
            k = math.floor(s.max_angle_deg / s.angle_step_deg)
            angles = np.radians(s.angle_step_deg * np.arange(-k, k + 1))
            depths = p.zone_depth + np.asarray(s.extra_depths)
            targets, _, angles = push_pull_targets(
                c, MOVE_SIGN[action], point, n, angles, depths, p.min_travel
            )
            extra = np.abs((targets - point) @ n) - p.zone_depth
            cost = np.abs(angles) + 2.0 * extra
        commands = commanded_targets(c, targets, s.landing_of(action), g)
        reach, end, dirs, offset = contact_palms(action, c, commands, p, g)
        palms = hand_points(reach, end, dirs, p)
        keep = (
            self.workspace.cubes_inside(targets)
            & self.workspace.palms_inside(palms).all(-1)
            & (offset <= g.hand_half_width - g.cube_half)  # the hand's face covers the cube's
        )
        names = tuple(sorted(o for o in positions if o != symbol))
        others = np.array([positions[o] for o in names], dtype=np.float64).reshape(-1, 2)
        targets, commands, angles = targets[keep], commands[keep], angles[keep]
        palms, cost = palms[keep], cost[keep]
        start = np.broadcast_to(c, targets.shape)
        if s.landing_of(action) is None:  # the cube lags somewhere between
            along = ((targets - c) @ n)[:, None] * n
            other = c + along + s.lateral_follow * (targets - c - along)
        else:  # it lands at the target, or follows the hand further
            other = commands
        cube_path = np.concatenate(
            [
                polyline(np.stack([start, targets], axis=1)),
                polyline(np.stack([start, other], axis=1)),
            ],
            axis=1,
        )
        gaps = corridor_gaps(cube_path, polyline(palms), others, g)
        clearance = gaps.min(axis=1) if gaps.shape[1] else np.full(len(targets), math.inf)
        clear = clearance >= g.margin
        if reserved is not None and len(reserved[0]) and len(targets):
            # a destination in another pending step's corridor would block it later
            square = (g.cube_half, g.cube_half)
            frame = hand_frame(g)
            dest = box_gaps(targets, square, reserved[0], reserved[1], frame).min(axis=-1)
            cost = cost + np.where(dest < g.margin, 1.0, 0.0)
        # clear ones first, cheapest first; then blocked ones, largest clearance first
        order = np.lexsort((np.where(clear, cost, -clearance), ~clear))
        return _Candidates(
            action,
            symbol,
            c,
            targets[order],
            commands[order],
            angles[order],
            gaps[order],
            clear[order],
            names,
        )

    def options(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> list[Refinement]:
        """Every admissible motion of ``action`` on ``symbol``, best first.

        Clear motions come first, straightest and shallowest first (slides:
        shortest first); then the blocked ones, largest clearance first. Empty
        when no destination fits the workspace.

        Raises
        ------
        InvalidInputError
            Unknown action or cube.
        """
        cands = self._candidates(action, symbol, positions, line)
        return [self._refinement(cands, i) for i in range(len(cands.targets))]

    def _refinement(self, cands: _Candidates, i: int) -> Refinement:
        g = self.corridor
        row = cands.gaps[i]
        j = int(np.argmin(row)) if row.size else -1
        return Refinement(
            action=cands.action,
            symbol=cands.symbol,
            goals=dataclasses.replace(
                motion_goals(cands.action, cands.start, cands.commands[i], self.primitive, g),
                cube_target=cands.targets[i].copy(),  # where it lands (settings.landing)
            ),
            clearance_m=float(row[j]) if j >= 0 else math.inf,
            nearest=cands.names[j] if j >= 0 else None,
            blockers=tuple(cands.names[m] for m in np.nonzero(row < g.margin)[0]),
            angle_deg=float(np.degrees(cands.angles[i])),
        )

    def refine(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        reserved: Boxes | None = None,
    ) -> Refinement | None:
        """The best motion (:meth:`options`), ``None`` when none fits the workspace.

        Destinations inside ``reserved`` (the corridors of the steps still to
        come, :meth:`corridor_of`) are taken only when nothing else is clear.
        """
        cands = self._candidates(action, symbol, positions, line, reserved)
        return self._refinement(cands, 0) if len(cands.targets) else None

    # -- clearing moves ------------------------------------------------------------
    def clear_way(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        depth: int | None = None,
        reserved: Boxes | None = None,
    ) -> tuple[tuple[Refinement, ...], Refinement] | None:
        """Clearing slides (fewest, then shortest) after which ``action`` on ``symbol`` is clear.

        The cubes slid are those in the way of any considered corridor and the
        moved cube itself; each slide runs along the line (its zone unchanged)
        and must itself be clear. ``None`` when no combination of at most
        ``depth`` (default ``settings.max_clearing``) slides works.
        """
        budget = self.settings.max_clearing if depth is None else depth
        return _memo(
            self._ways,
            (budget, _memo_key(action, symbol, positions, line, reserved)),
            lambda: self._clear_way(action, symbol, positions, line, budget, reserved),
            limit=5000,
        )

    def _clear_way(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        budget: int,
        reserved: Boxes | None,
    ) -> tuple[tuple[Refinement, ...], Refinement] | None:
        cands = self._candidates(action, symbol, positions, line, reserved)
        if not len(cands.targets):
            return None
        if cands.clear[0]:
            return (), self._refinement(cands, 0)
        if budget <= 0:
            return None
        blocking = np.nonzero((cands.gaps < self.corridor.margin).any(axis=0))[0]
        movers = [symbol, *(cands.names[j] for j in blocking)]
        for depth in range(1, budget + 1):  # fewest slides first: one slide if one does
            best: tuple[tuple[Refinement, ...], Refinement] | None = None
            best_key = math.inf
            for mover in movers:
                slides = self._candidates("slide", mover, positions, line, reserved)
                found: list[tuple[tuple[Refinement, ...], Refinement]] = []
                for i in range(len(slides.targets)):
                    if not slides.clear[i] or len(found) >= 2:
                        break
                    way = slides.targets[i] - slides.start
                    if found and float(way @ found[0][0][0].approach) <= 0.0:
                        continue  # the next length the same way, not the other way
                    to = (float(slides.targets[i][0]), float(slides.targets[i][1]))
                    moved = {**positions, mover: to}
                    rest = self.clear_way(action, symbol, moved, line, depth - 1, reserved)
                    if rest is not None:
                        found.append(((self._refinement(slides, i), *rest[0]), rest[1]))
                # one slide length beyond the shortest that opens the corridor, where that
                # opens it too: a slide's landing scatter (~1 cm) then leaves it open
                pick = found[-1] if found else None
                if pick is None:
                    continue
                length = sum(
                    float(np.hypot(*(r.goals.cube_target - r.goals.cube_start))) for r in pick[0]
                )
                if length < best_key:
                    best, best_key = pick, length
            if best is not None:
                return best
        return None

    # -- many steps ----------------------------------------------------------------
    def schedule(
        self,
        steps: Sequence[StepKey],
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> Schedule:
        """Order ``steps`` and choose every motion, predicting where each cube ends.

        A schedule without clearing moves is searched first, then one with them.
        Depth-first over the steps that may go next (:func:`eligible`, in plan
        order, so a demonstrated order is never broken and a step whose corridor
        is clear, or that clears another's, goes first) and over a few distinct
        clear destinations of each (best first; a clearing move when none is
        clear), until every step is placed or ``settings.max_expansions`` is
        spent. When no complete schedule is found, the greedy one says which
        step is blocked and why (``Schedule.blocked``).
        """
        for clearing in (False, True):  # a schedule without clearing moves if there is one
            if clearing and self.settings.max_clearing <= 0:
                break
            budget = [self.settings.max_expansions]
            pending = list(range(len(steps)))
            found = self._search(steps, pending, dict(positions), line, budget, clearing)
            if found is not None:
                return Schedule(found)
        return self._greedy(steps, positions, line)

    def _choices(
        self,
        steps: Sequence[StepKey],
        pending: Sequence[int],
        i: int,
        pos: Mapping[str, tuple[float, float]],
        line: LineLike,
        clearing: bool,
    ) -> list[ScheduledMove]:
        """Clear motions of step ``i`` (``clearing``: those needing clearing slides first)."""
        key = steps[i]
        reserved = self._reserved(steps, pending, i, pos, line)
        cands = self._candidates(key.action, key.symbol, pos, line, reserved)
        picks: list[ScheduledMove] = []
        for j in range(len(cands.targets)):
            if not cands.clear[j] or len(picks) >= self.settings.branching:
                break
            t = cands.targets[j]
            if any(np.hypot(*(t - m.motion.goals.cube_target)) < 0.02 for m in picks):
                continue
            picks.append(ScheduledMove(i, (), self._refinement(cands, j)))
        if not clearing:
            return picks
        if not picks:
            way = self.clear_way(key.action, key.symbol, pos, line, None, reserved)
            return [ScheduledMove(i, way[0], way[1])] if way is not None else []
        picks = []
        if self.settings.max_clearing > 0:
            # or first slide the cube itself, one shortest slide each way: another start
            # may leave the later steps' corridors free
            slides = self._candidates("slide", key.symbol, pos, line, reserved)
            ways: set[tuple[float, float]] = set()
            for j in range(len(slides.targets)):
                if not slides.clear[j]:
                    break
                way2 = (slides.targets[j] - cands.start).round(3)
                side = (float(np.sign(way2[0])), float(np.sign(way2[1])))
                if side in ways:
                    continue
                ways.add(side)
                slide = self._refinement(slides, j)
                moved = {**pos, key.symbol: slide.destination}
                r = self.refine(key.action, key.symbol, moved, line, reserved)
                if r is not None and r.clear:
                    picks.append(ScheduledMove(i, (slide,), r))
        return picks

    def _search(
        self,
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
            for move in self._choices(steps, pending, i, pos, line, clearing):
                budget[0] -= 1
                if budget[0] < 0:
                    return None
                after = dict(pos)
                for r in (*move.clearing, move.motion):
                    after[r.symbol] = r.destination
                rest = self._search(
                    steps, [j for j in pending if j != i], after, line, budget, slides
                )
                if rest is not None:
                    return (move, *rest)
        return None

    def _greedy(
        self,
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
                    if (c := self._choices(steps, pending, i, pos, line, clearing))
                ),
                None,
            )
            if chosen is None:
                return Schedule(tuple(moves), self._why(free[0], steps[free[0]], pos, line))
            for r in (*chosen.clearing, chosen.motion):
                pos[r.symbol] = r.destination
            moves.append(chosen)
            pending.remove(chosen.index)
        return Schedule(tuple(moves))

    def corridor_of(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> Boxes:
        """The straight corridor of ``action`` on ``symbol`` (along the normal, ``zone_depth``)."""
        p, g = self.primitive, self.corridor
        c = np.asarray(positions[symbol], dtype=np.float64)
        n = unit2(line.normal, "borderline normal")
        targets, _, _ = push_pull_targets(
            c,
            MOVE_SIGN[action],
            np.asarray(line.point, dtype=np.float64),
            n,
            np.zeros(1),
            np.array([p.zone_depth]),
            p.min_travel,
        )
        if not len(targets):
            return np.zeros((0, 2)), np.zeros((0, 2))
        reach, end, dirs, _ = contact_palms(action, c, targets, p, g)
        cube_path = polyline(np.stack([c, targets[0]])[None])[0]
        hand_path = polyline(hand_points(reach, end, dirs, p))[0]
        return footprint_boxes(cube_path, hand_path, g)

    def _reserved(
        self,
        steps: Sequence[StepKey],
        pending: Sequence[int],
        chosen: int,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> Boxes:
        parts = [
            self.corridor_of(steps[j].action, steps[j].symbol, positions, line)
            for j in pending
            if j != chosen and steps[j].symbol != steps[chosen].symbol
        ]
        if not parts:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.concatenate([a for a, _ in parts]), np.concatenate([b for _, b in parts])

    def _why(
        self,
        index: int,
        key: StepKey,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
    ) -> Blocked:
        opts = self.options(key.action, key.symbol, positions, line)
        m = self.corridor.margin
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
            f"{self.settings.max_angle_deg:g} degrees of the line's normal passes within "
            f"{m * 1e3:.0f} mm of {', '.join(blockers)} (best clearance "
            f"{best.clearance_m * 1e3:.0f} mm, to {best.nearest}), and no "
            f"{self.settings.max_clearing} slides along the line keeping the cubes in their "
            "zones open one",
        )


def _memo(cache: dict[object, _V], key: object, compute: Callable[[], _V], *, limit: int) -> _V:
    """``cache[key]``, computed once by ``compute``; the cache empties past ``limit`` entries."""
    if key in cache:
        return cache[key]
    value = cache[key] = compute()
    if len(cache) > limit:
        cache.clear()
    return value


def _memo_key(
    action: str,
    symbol: str,
    positions: Mapping[str, tuple[float, float]],
    line: LineLike,
    reserved: Boxes | None,
) -> tuple[object, ...]:
    """What a candidate evaluation depends on (the memo of one :class:`Refiner`)."""
    return (
        action,
        symbol,
        tuple(sorted(positions.items())),
        None if reserved is None else reserved[0].tobytes(),
        (tuple(line.point), tuple(line.normal)),
    )


__all__ = ["Refiner"]
