"""Synthetic sub-action recordings for library-level tests (the simulator's tutor
provides the real ones; these only need the same structure: world-frame palm
positions sampled at a control rate)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vsl_sp.execution.primitives import (
    ACTION_SUB_ACTIONS,
    PrimitiveGeometry,
    Recording,
    SubAction,
    action_goals,
)
from vsl_sp.table_line import TableLine


def _mj(n: int) -> NDArray[np.float64]:
    s = np.linspace(0.0, 1.0, n)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def _mj_window(s: NDArray[np.float64], t0: float, t1: float) -> NDArray[np.float64]:
    """Minimum-jerk phase that runs from 0 at time fraction t0 to 1 at t1."""
    u = np.clip((s - t0) / (t1 - t0), 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def reach(
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    top_z: float,
    n: int,
    rng: np.random.Generator,
    travel_end: float = 0.75,
    descent: tuple[float, float] = (0.72, 1.0),
) -> NDArray[np.float64]:
    """Rise to ``top_z`` while starting to travel, travel at height, descend at the end."""
    s = np.linspace(0.0, 1.0, n)
    h = _mj_window(s, 0.0, travel_end)
    y = start[None, :] + np.outer(h, goal - start)
    up = _mj_window(s, 0.0, 0.4)
    down = _mj_window(s, *descent)
    y[:, 2] = start[2] + up * (top_z - start[2]) + down * (goal[2] - top_z)
    y[:, :2] += np.outer(np.sin(np.pi * h), rng.normal(scale=0.005, size=2))
    return y + rng.normal(scale=2e-4, size=y.shape)


def recordings(
    seed: int = 0, n_demos: int = 4, dt: float = 0.01
) -> dict[SubAction, list[Recording]]:
    """Recordings of all four sub-actions toward cubes at varied positions."""
    rng = np.random.default_rng(seed)
    geo = PrimitiveGeometry()
    line = TableLine((0.15, -0.14), (1.0, 0.0))
    push_pull = {s for a in ("push", "pull") for s in ACTION_SUB_ACTIONS[a]}
    out: dict[SubAction, list[Recording]] = {s: [] for s in SubAction if s in push_pull}
    for _ in range(n_demos):
        home = np.array([-0.05, -0.15, 0.18]) + rng.normal(scale=0.02, size=3)
        near = np.array([rng.uniform(0.0, 0.09), rng.uniform(-0.28, 0.0)])
        far = np.array([rng.uniform(0.21, 0.30), rng.uniform(-0.28, 0.0)])
        push = action_goals("push", near, line, geo)
        pull = action_goals("pull", far, line, geo)
        n = int(rng.integers(150, 220))
        out[SubAction.REACH_BEFORE].append(
            Recording(reach(home, push.reach_goal, home[2], n, rng, 0.9, (0.3, 1.0)), dt)
        )
        top = geo.approach_z + rng.uniform(0.0, 0.01)
        out[SubAction.REACH_AFTER].append(Recording(reach(home, pull.reach_goal, top, n, rng), dt))
        for sub, goals in ((SubAction.MOVE_FORWARD, push), (SubAction.MOVE_BACKWARD, pull)):
            m = int(rng.integers(150, 250))
            path = goals.reach_goal + np.outer(_mj(m), goals.move_goal - goals.reach_goal)
            out[sub].append(Recording(path + rng.normal(scale=1e-4, size=path.shape), dt))
    return out
