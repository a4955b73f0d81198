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
from vsl_sp.execution.refine._clearing import Way, find_ways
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
from vsl_sp.execution.refine._schedule import schedule
from vsl_sp.execution.refine._types import (
    MOVE_SIGN,
    Refinement,
    RefinerSettings,
    Schedule,
    StepKey,
    _Candidates,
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
    _ways: dict[object, list[Way]] = field(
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
            cost = (
                np.abs(angles) + 2.0 * np.abs(extra) + np.where(extra < -1e-9, s.shallow_cost, 0.0)
            )
        commands = commanded_targets(c, targets, s.landing_of(action), g)
        reach, end, dirs, offset = contact_palms(action, c, commands, p, g)
        palms = hand_points(reach, end, dirs, p)
        keep = (
            self.workspace.cubes_inside(targets)
            & self.workspace.reaching(c).palms_inside(palms).all(-1)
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
        hand_path = polyline(palms)
        gaps = corridor_gaps(cube_path, hand_path, others, g)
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
            cube_path[order],
            hand_path[order],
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
    ) -> Way | None:
        """Clearing slides (fewest, then shortest) after which ``action`` on ``symbol`` is clear.

        Searched jointly with the destination (:mod:`~vsl_sp.execution.refine._clearing`):
        the cubes in the way of one candidate corridor are slid along the line
        (their zones unchanged) out of it, or the moved cube itself is slid
        first; each slide must itself be clear. ``None`` when no way with at
        most ``depth`` (default ``settings.max_clearing``) slides is found.
        """
        ways = self.clearing_ways(action, symbol, positions, line, depth, reserved)
        return ways[0] if ways else None

    def clearing_ways(
        self,
        action: str,
        symbol: str,
        positions: Mapping[str, tuple[float, float]],
        line: LineLike,
        depth: int | None = None,
        reserved: Boxes | None = None,
        others: bool = False,
    ) -> list[Way]:
        """Every way :meth:`clear_way` found, best first; ``others``: only slides of other
        cubes, even when the move is clear as it is (another destination may be better)."""
        budget = self.settings.max_clearing if depth is None else depth
        return _memo(
            self._ways,
            (budget, others, _memo_key(action, symbol, positions, line, reserved)),
            lambda: find_ways(self, action, symbol, positions, line, budget, reserved, others),
            limit=5000,
        )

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
        clear destinations of each (best first; with clearing slides when none
        is clear, or the cube itself slid first), until every step is placed or
        ``settings.max_expansions`` is spent. When no complete schedule is
        found, the greedy one says which step is blocked and why
        (``Schedule.blocked``).
        """
        return schedule(self, steps, positions, line)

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
