"""Skill (IL) logic behind the skill endpoints: fit a DMP, measure it, roll it out.

Pure functions over numpy arrays; positions are palm positions in the world
frame, metres, sampled every ``dt`` seconds.

The four sub-actions the executor chains into push and pull
(``reach_before``, ``move_forward``, ``reach_after``, ``move_backward``) are
learned exactly as :class:`vsl_sp.execution.PrimitiveLibrary` learns them: in
each recording's own task frame (start at the origin, first axis towards the
goal), so a skill demonstrated through the API is the one the robot executes.
Any other name is a plain world-frame DMP.
"""

from __future__ import annotations

import logging
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session, sessionmaker

from services.db.models import SkillRow
from services.schemas.skills import MAX_COORD_M
from vsl_sp.dmp import DmpModel, dmp_imitate, dmp_rollout
from vsl_sp.errors import InvalidInputError
from vsl_sp.execution import PrimitiveLibrary, SubAction
from vsl_sp.execution.primitives import to_task_frame

log = logging.getLogger("services")

#: Skill names the executor uses (learned in the task frame).
SUB_ACTIONS: frozenset[str] = frozenset(s.value for s in SubAction)

#: Skill names: lower-case identifiers (they are never used in file paths either way).
SKILL_NAME_RE = re.compile(r"^[a-z][a-z0-9_]{0,63}$")

#: Largest number of samples a rollout request may ask for (``duration_s / dt``): with three
#: coordinates of at most 24 characters each, a rollout response is at most
#: :data:`MAX_ROLLOUT_RESPONSE_BYTES`, and costs a few milliseconds of CPU.
MAX_ROLLOUT_SAMPLES = 10_000

#: Upper bound on the size of a rollout response body, bytes (documented in the README).
MAX_ROLLOUT_RESPONSE_BYTES = (MAX_ROLLOUT_SAMPLES + 1) * (3 * 24 + 4) + 64

#: A sub-action demonstration lasts at least this long, seconds (the tutor's last about 1 s).
MIN_PRIMITIVE_DURATION_S = 0.2

#: ... and at most this long, seconds (a longer primitive would hold the scene's arm for minutes).
MAX_PRIMITIVE_DURATION_S = 20.0

#: ... and its palm moves at least this far from its start, metres.
MIN_PRIMITIVE_EXTENT_M = 0.01

#: ... and never faster than this between two samples, m/s (the tutor peaks near 0.4 m/s).
MAX_PRIMITIVE_SPEED_M_S = 3.0


@dataclass(frozen=True)
class FittedSkill:
    """A DMP fitted to demonstrations, with its reproduction error.

    Attributes
    ----------
    model
        The learned DMP.
    n_demos
        Number of demonstrations it was fitted to.
    rmse_m
        Root-mean-square distance between each demonstration and the DMP's
        rollout from that demonstration's start to its goal over its duration,
        pooled over every sample of every demonstration, metres.
    """

    model: DmpModel
    n_demos: int
    rmse_m: float


def check_skill_name(name: str) -> str:
    """``name`` if it is a valid skill name, else :class:`InvalidInputError`."""
    if not SKILL_NAME_RE.match(name):
        raise InvalidInputError(
            f"skill names are lower-case identifiers ([a-z][a-z0-9_]*, at most 64), "
            f"got {name[:80]!r}"
        )
    return name


def check_primitive_demo(name: str, index: int, demo: NDArray[np.float64], dt: float) -> None:
    """Refuse a recording that cannot be one of the executor's sub-actions.

    Parameters
    ----------
    name
        The sub-action (one of :data:`SUB_ACTIONS`).
    index
        The recording's index in the request (for the message).
    demo
        Palm positions, shape (T, 3), world metres.
    dt
        Sampling period, seconds.

    Raises
    ------
    InvalidInputError
        Shorter than :data:`MIN_PRIMITIVE_DURATION_S` or longer than
        :data:`MAX_PRIMITIVE_DURATION_S`, moving less than
        :data:`MIN_PRIMITIVE_EXTENT_M` from its start, or faster than
        :data:`MAX_PRIMITIVE_SPEED_M_S`; the message says which and by how much.
    """
    duration = (demo.shape[0] - 1) * dt
    if duration < MIN_PRIMITIVE_DURATION_S:
        raise InvalidInputError(
            f"{name} is a sub-action the robot executes: demonstration {index} lasts "
            f"{duration:g} s ({demo.shape[0]} samples every {dt:g} s); at least "
            f"{MIN_PRIMITIVE_DURATION_S:g} s is needed"
        )
    if duration > MAX_PRIMITIVE_DURATION_S:
        raise InvalidInputError(
            f"{name} is a sub-action the robot executes: demonstration {index} lasts "
            f"{duration:g} s; at most {MAX_PRIMITIVE_DURATION_S:g} s is allowed"
        )
    extent = float(np.max(np.linalg.norm(demo - demo[0], axis=1)))
    if extent < MIN_PRIMITIVE_EXTENT_M:
        raise InvalidInputError(
            f"{name} is a sub-action the robot executes: the palm in demonstration {index} "
            f"moves at most {extent:g} m from its start; at least {MIN_PRIMITIVE_EXTENT_M:g} m "
            "is needed"
        )
    speed = float(np.max(np.linalg.norm(np.diff(demo, axis=0), axis=1))) / dt
    if speed > MAX_PRIMITIVE_SPEED_M_S:
        raise InvalidInputError(
            f"{name} is a sub-action the robot executes: the palm in demonstration {index} "
            f"reaches {speed:g} m/s; at most {MAX_PRIMITIVE_SPEED_M_S:g} m/s is allowed"
        )


def _check_finite(what: str, values: NDArray[np.float64]) -> None:
    """:class:`InvalidInputError` unless every value is finite (never serve NaN as null)."""
    if not np.all(np.isfinite(values)):
        raise InvalidInputError(
            f"{what} is not finite (the numbers given overflow the DMP); "
            "use coordinates of a table-top workspace, metres"
        )


def reproduction_rmse(
    model: DmpModel, demos: Sequence[NDArray[np.float64]], dt: float, *, task_frame: bool = False
) -> float:
    """Pooled RMSE (metres) of the DMP reproducing each demonstration (see :class:`FittedSkill`).

    Parameters
    ----------
    demos
        Demonstrations, each shape (T_i, 3), world metres.
    dt
        Their sampling period, seconds.
    task_frame
        The model was learned in each recording's task frame (sub-actions).
    """
    sq, n = 0.0, 0
    for world in demos:
        demo = to_task_frame(world, (1.0, 0.0)) if task_frame else world
        duration = (demo.shape[0] - 1) * dt
        traj = dmp_rollout(model, start=demo[0], goal=demo[-1], duration=duration, dt=dt)
        m = min(len(traj.positions), len(demo))
        err = traj.positions[:m] - demo[:m]
        sq += float(np.sum(err * err))
        n += m
    return float(np.sqrt(sq / max(n, 1)))


def fit_skill(trajectories: Sequence[Any], dt: float, name: str = "skill") -> FittedSkill:
    """Fit one DMP to demonstrated palm trajectories.

    Parameters
    ----------
    trajectories
        Each a list of ``[x, y, z]`` world positions in metres (or an array of
        shape (T, 3)), at least 3 samples.
    dt
        Sampling period, seconds.

    Raises
    ------
    InvalidInputError
        No trajectory, fewer than 3 samples, NaN/inf, ragged or not 3-D data.
    """
    if not trajectories:
        raise InvalidInputError("no trajectories given")
    demos: list[NDArray[np.float64]] = []
    for i, tr in enumerate(trajectories):
        try:
            arr = np.asarray(tr, dtype=np.float64)
        except (ValueError, TypeError) as exc:
            raise InvalidInputError(f"trajectory {i} is ragged or not numeric: {exc}") from exc
        if arr.ndim != 2 or arr.shape[1] != 3:
            raise InvalidInputError(
                f"trajectory {i} must be a list of [x, y, z] points, got shape {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"trajectory {i} has non-finite coordinates")
        if name in SUB_ACTIONS:
            check_primitive_demo(name, i, arr, dt)
        demos.append(arr)
    if name in SUB_ACTIONS:
        model = PrimitiveLibrary().learn({name: [(d, dt) for d in demos]}).skill(SubAction(name))
    else:
        model = dmp_imitate(demos, dt)
    _check_finite("the fitted DMP", np.asarray(model.weights, dtype=np.float64))
    rmse = reproduction_rmse(model, demos, dt, task_frame=name in SUB_ACTIONS)
    _check_finite("the reproduction error", np.asarray([rmse]))
    return FittedSkill(model=model, n_demos=len(demos), rmse_m=rmse)


def _check_rollout(positions: NDArray[np.float64], dt: float) -> None:
    """:class:`InvalidInputError` unless every position is finite and within the workspace bound.

    An explicit Euler step that is large for the DMP's gains (``dt`` of 0.2 s)
    makes the rollout diverge; that is the request's fault (422), and a
    position beyond :data:`services.schemas.skills.MAX_COORD_M` is never served.
    """
    _check_finite("the rollout", positions)
    worst = float(np.max(np.abs(positions))) if positions.size else 0.0
    if worst > MAX_COORD_M:
        raise InvalidInputError(
            f"the rollout diverges (a coordinate reaches {worst:.3g} m, beyond"
            f" {MAX_COORD_M:g} m) with dt = {dt:g} s; use a smaller dt",
            details={"max_abs_coordinate_m": worst, "dt": dt},
        )


def rollout(
    name: str,
    model: DmpModel,
    start: Sequence[float] | None,
    goal: Sequence[float] | None,
    duration_s: float | None,
    dt: float | None,
) -> tuple[float, NDArray[np.float64]]:
    """Roll the DMP out; returns ``(dt, positions)`` with positions shape (T, 3), metres.

    Raises
    ------
    InvalidInputError
        Non-finite or non-positive duration/dt, or more than
        :data:`MAX_ROLLOUT_SAMPLES` samples requested.
    """
    tau = model.tau if duration_s is None else float(duration_s)
    step = model.dt if dt is None else float(dt)
    if not (np.isfinite(tau) and tau > 0 and np.isfinite(step) and step > 0):
        raise InvalidInputError(f"duration_s and dt must be finite and > 0, got {tau:g}, {step:g}")
    if tau / step > MAX_ROLLOUT_SAMPLES:
        raise InvalidInputError(
            f"duration_s / dt = {tau / step:.0f} samples; at most {MAX_ROLLOUT_SAMPLES}"
        )
    if name not in SUB_ACTIONS:
        traj = dmp_rollout(model, start=start, goal=goal, duration=tau, dt=step)
        _check_rollout(traj.positions, step)
        return step, traj.positions
    # task-frame skill, rolled out as the executor does: the demonstrated start/goal are
    # the frame's origin and first axis
    y0 = np.zeros(3) if start is None else np.asarray(start, dtype=np.float64)
    if goal is None:
        g = y0 + np.array([float(np.linalg.norm(model.goal - model.start)), 0.0, 0.0])
    else:
        g = np.asarray(goal, dtype=np.float64)
    if not (np.all(np.isfinite(y0)) and np.all(np.isfinite(g))):
        raise InvalidInputError("start and goal must be finite")
    sub = SubAction(name)
    library = PrimitiveLibrary(skills={sub: model})
    out = library.sub_action_trajectory(sub, y0, g, step, duration=tau)
    _check_rollout(out, step)
    return step, out


def teach_skills(
    db: Session, demos_per_skill: int, seed: int, artifacts_dir: Path | None = None
) -> tuple[list[SkillRow], float]:
    """Record the four sub-actions in the simulator, fit and store their DMPs.

    With ``artifacts_dir``, the recordings are kept there too (the dashboard's
    Fig. 19-like plots, :mod:`services.gallery`). Returns the stored rows and
    the wall time in seconds.
    """
    from services import store
    from services.gallery import save_skill_recordings
    from services.teaching import record

    t0 = time.perf_counter()
    source, (dt, recordings) = record(demos_per_skill, seed)
    rows = []
    for name in sorted(recordings):
        fitted = fit_skill(recordings[name], dt, name)
        if artifacts_dir is not None:
            save_skill_recordings(artifacts_dir, name, dt, recordings[name])
        rows.append(
            store.upsert_skill(
                db, name, source, fitted.n_demos, fitted.rmse_m, fitted.model.to_dict()
            )
        )
    return rows, time.perf_counter() - t0


def has_primitives(db: Session) -> bool:
    """True when every sub-action the executor needs is stored."""
    from services import store

    return {r.name for r in store.list_skills(db)} >= SUB_ACTIONS


def teach_if_needed(
    factory: sessionmaker[Session],
    demos_per_skill: int,
    seed: int,
    artifacts_dir: Path | None = None,
) -> None:
    """Teach the primitives at startup unless some are stored (failures are logged).

    Another replica may be teaching at the same time; the service serves anyway
    (``POST /skills/teach`` retries).
    """
    try:
        with factory() as db:
            if has_primitives(db):
                return
            rows, wall = teach_skills(db, demos_per_skill, seed, artifacts_dir)
            db.commit()
            log.info("taught %d primitives at startup in %.1f s", len(rows), wall)
    except Exception:
        log.exception("teaching the primitives at startup failed; POST /skills/teach to retry")
