"""The executor's perceived world: naming perceived cubes and tracking them across observations."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from vsl_sp.execution.executor._perceive import PerceivedScene
from vsl_sp.execution.geometry import signed_distance
from vsl_sp.symbols import SymbolicState, TaskGoal, Zone, assign_symbols
from vsl_sp.table_line import TableLine


@dataclass(frozen=True)
class TrackedObject:
    """One object as the executor tracks it.

    Attributes
    ----------
    symbol, color
        PDDL symbol and colour.
    xy
        Last perceived centre, world ``(x, y)`` metres.
    zone
        Last perceived zone (``None``: straddling or not seen).
    visible
        False when the last observation did not find it.
    """

    symbol: str
    color: str
    xy: tuple[float, float]
    zone: Zone | None
    visible: bool = True


@dataclass(frozen=True)
class WorldView:
    """The executor's perceived world: tracked objects and the borderline."""

    objects: tuple[TrackedObject, ...]
    line: TableLine

    def get(self, symbol: str) -> TrackedObject | None:
        """The tracked object called ``symbol``."""
        for o in self.objects:
            if o.symbol == symbol:
                return o
        return None

    def zones(self) -> dict[str, Zone | None]:
        """Perceived zone of every object by symbol."""
        return {o.symbol: o.zone for o in self.objects}

    def colors(self) -> dict[str, str]:
        """Colour of every object by symbol."""
        return {o.symbol: o.color for o in self.objects}

    def symbolic_state(self, goal: TaskGoal | None = None) -> SymbolicState:
        """Closed-world state for planning (straddling: :mod:`vsl_sp.execution.executor`)."""
        zones: dict[str, Zone] = {}
        for o in self.objects:
            if o.zone is not None:
                zones[o.symbol] = o.zone
            else:
                want = goal.zone_for(o.color) if goal is not None else None
                zones[o.symbol] = Zone.NEAR if want in (None, Zone.FAR) else Zone.FAR
        return SymbolicState.from_zones(zones, self.colors())

    def goal_met(self, goal: TaskGoal) -> bool:
        """Every visible object with a goal zone is perceived in it."""
        return zones_meet_goal(((o.color, o.zone) for o in self.objects), goal)


def zones_meet_goal(items: Iterable[tuple[str, Zone | None]], goal: TaskGoal) -> bool:
    """True if every ``(colour, zone)`` with a goal zone for its colour is in that zone."""
    for color, zone in items:
        want = goal.zone_for(color)
        if want is not None and zone is not want:
            return False
    return True


def with_clear_margin(scene: PerceivedScene, margin: float) -> PerceivedScene:
    """Withdraw the zone of objects whose centre is within ``margin`` of the line's centre."""
    n = np.asarray(scene.line.normal, dtype=np.float64)
    n = n / float(np.linalg.norm(n))
    objects = tuple(
        replace(o, zone=None)
        if o.zone is not None
        and abs(signed_distance(np.asarray(o.table), scene.line.point, n)) < margin
        else o
        for o in scene.objects
    )
    return PerceivedScene(objects, scene.line)


def first_view(scene: PerceivedScene) -> WorldView:
    """Name the objects of a first observation (colour, then perception order)."""
    symbols = assign_symbols([o.color for o in scene.objects])
    return WorldView(
        tuple(
            TrackedObject(s, o.color, o.table, o.zone)
            for s, o in zip(symbols, scene.objects, strict=True)
        ),
        scene.line,
    )


def match_view(
    previous: WorldView, scene: PerceivedScene, predicted: Mapping[str, tuple[float, float]]
) -> WorldView:
    """Carry the symbols of ``previous`` over to a new observation.

    Per colour, tracked objects are assigned to perceived ones minimizing the
    total distance to their predicted positions (``predicted`` overrides the
    previous position of the named symbols). Unmatched tracked objects keep
    their last position with zone ``None`` and ``visible=False``; perceived
    objects left over are ignored.
    """
    out: dict[str, TrackedObject] = {}
    colors = sorted({o.color for o in previous.objects})
    for color in colors:
        tracked = [o for o in previous.objects if o.color == color]
        seen = [o for o in scene.objects if o.color == color]
        if seen:
            pred = np.array([predicted.get(t.symbol, t.xy) for t in tracked], dtype=np.float64)
            pos = np.array([s.table for s in seen], dtype=np.float64)
            cost = np.linalg.norm(pred[:, None, :] - pos[None, :, :], axis=2)
            rows, cols = linear_sum_assignment(cost)
            for r, c in zip(rows, cols, strict=True):
                s = seen[c]
                out[tracked[r].symbol] = TrackedObject(
                    tracked[r].symbol, color, s.table, s.zone, True
                )
        for t in tracked:
            if t.symbol not in out:
                out[t.symbol] = replace(t, zone=None, visible=False)
    return WorldView(tuple(out[o.symbol] for o in previous.objects), scene.line)


def changes(
    before: WorldView, after: WorldView, named: Sequence[str], threshold: float
) -> tuple[list[str], list[str]]:
    """``(crossed, disturbed)`` between two views: zone flips, and unnamed objects moved."""
    crossed, disturbed = [], []
    for b in before.objects:
        a = after.get(b.symbol)
        if a is None:
            continue
        if b.zone is not None and a.zone is not None and a.zone is not b.zone:
            crossed.append(b.symbol)
        if b.symbol in named:
            continue
        moved = float(np.hypot(a.xy[0] - b.xy[0], a.xy[1] - b.xy[1]))
        if moved > threshold or not a.visible or (a.zone is not b.zone):
            disturbed.append(b.symbol)
    return crossed, disturbed
