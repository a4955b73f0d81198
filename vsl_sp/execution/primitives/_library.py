"""``PrimitiveLibrary``: learned sub-action DMPs turned into push/pull trajectories."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vsl_sp.dmp import DmpConfig, DmpModel, ScalingMode, dmp_imitate, dmp_rollout
from vsl_sp.errors import InvalidInputError, NotFoundError, SkillError
from vsl_sp.execution.geometry import (
    ActionGoals,
    LineLike,
    MotionSpeeds,
    PrimitiveGeometry,
    action_goals,
    clearance_violation,
    task_frame,
    unit2,
)
from vsl_sp.execution.min_jerk import MIN_JERK_PEAK_RATIO, min_jerk
from vsl_sp.execution.primitives._motion import (
    ACTION_SUB_ACTIONS,
    ActionMotion,
    MotionSegment,
    SubAction,
)
from vsl_sp.execution.primitives._recordings import (
    RecordingInput,
    recording_arrays,
    to_task_frame,
)

FloatArray = NDArray[np.float64]

FORMAT = "vsl-sp.primitives/1"
"""Format tag of :meth:`PrimitiveLibrary.to_dict`."""


_MODES = (ScalingMode.GOAL, ScalingMode.AMPLITUDE, ScalingMode.AMPLITUDE)


class PrimitiveLibrary:
    """Learned sub-action DMPs and the geometry that turns them into push/pull trajectories.

    Parameters
    ----------
    geometry
        Sizes and clearances.
    speeds
        Peak speeds and shortest duration.
    dmp_config
        Hyper-parameters used by :meth:`learn`.
    skills
        Already learned sub-actions (e.g. from :meth:`from_dict`).
    """

    def __init__(
        self,
        geometry: PrimitiveGeometry | None = None,
        speeds: MotionSpeeds | None = None,
        dmp_config: DmpConfig | None = None,
        skills: Mapping[SubAction, DmpModel] | None = None,
    ) -> None:
        self.geometry = geometry or PrimitiveGeometry()
        self.speeds = speeds or MotionSpeeds()
        self.dmp_config = dmp_config or DmpConfig()
        self._skills: dict[SubAction, DmpModel] = dict(skills or {})

    # -- learning ----------------------------------------------------------------
    def learn(
        self,
        recordings: Mapping[SubAction, Sequence[RecordingInput]]
        | Mapping[str, Sequence[RecordingInput]],
    ) -> PrimitiveLibrary:
        """Learn (or re-learn) the sub-actions present in ``recordings``; returns ``self``.

        Parameters
        ----------
        recordings
            Per sub-action, recordings of the palm contact point (world frame,
            metres), each a :class:`RecordingLike` or a ``(positions, dt)`` pair.

        Raises
        ------
        InvalidInputError
            Unknown sub-action name, empty or malformed recordings.
        """
        items: list[tuple[str, Sequence[RecordingInput]]] = list(recordings.items())
        for key, recs in items:
            try:
                sub = SubAction(key)
            except ValueError as exc:
                raise InvalidInputError(
                    f"unknown sub-action {key!r}; known: {[s.value for s in SubAction]}"
                ) from exc
            arrays, dts = recording_arrays(recs, sub.value)
            local = [to_task_frame(a, (1.0, 0.0)) for a in arrays]
            self._skills[sub] = dmp_imitate(local, dts, self.dmp_config, _MODES)
        return self

    @property
    def skills(self) -> dict[SubAction, DmpModel]:
        """The learned sub-actions (a copy)."""
        return dict(self._skills)

    def skill(self, sub: SubAction) -> DmpModel:
        """The DMP of one sub-action.

        Raises
        ------
        SkillError
            When it has not been learned.
        """
        try:
            return self._skills[sub]
        except KeyError:
            raise SkillError(
                f"sub-action {sub.value!r} has not been learned; "
                f"learned: {sorted(s.value for s in self._skills)}"
            ) from None

    @property
    def is_complete(self) -> bool:
        """True when the sub-actions of push and pull are learned (the slide is optional)."""
        return not self.missing

    @property
    def missing(self) -> list[str]:
        """Sub-actions of push and pull not learned yet, sorted."""
        need = {s for a in ("push", "pull") for s in ACTION_SUB_ACTIONS[a]}
        return sorted(s.value for s in need - set(self._skills))

    @property
    def can_slide(self) -> bool:
        """True when the clearing slide's sub-actions are learned too."""
        return set(ACTION_SUB_ACTIONS["slide"]) <= set(self._skills)

    # -- generation -----------------------------------------------------------------
    def sub_action_trajectory(
        self,
        sub: SubAction,
        start: ArrayLike,
        goal: ArrayLike,
        dt: float,
        fallback_direction: ArrayLike = (1.0, 0.0),
        *,
        duration: float | None = None,
    ) -> FloatArray:
        """Roll out one sub-action from ``start`` to ``goal`` at its speed.

        Parameters
        ----------
        sub
            Which sub-action.
        start, goal
            World positions, shape (3,), metres.
        dt
            Sampling period, seconds (the robot's control period).
        fallback_direction
            Task-frame axis when start and goal are vertically aligned (world xy).
        duration
            Seconds the motion lasts; by default what its peak speed allows
            (``speeds``), at least ``speeds.min_duration``.

        Returns
        -------
        numpy.ndarray
            Shape (T, 3), world metres, from ``start`` to (within 1 mm of) ``goal``.
        """
        model = self.skill(sub)
        y0 = np.asarray(start, dtype=np.float64)
        g = np.asarray(goal, dtype=np.float64)
        R = task_frame(y0, g, fallback_direction)
        g_local = (g - y0) @ R
        zero = np.zeros(3)
        if duration is None:
            probe = dmp_rollout(model, zero, g_local)  # path shape does not depend on tau
            peak = float(np.linalg.norm(probe.velocities, axis=1).max())
            speed = self.speeds.contact_speed if sub.in_contact else self.speeds.free_speed
            tau = max(self.speeds.min_duration, model.tau * peak / speed) if peak > 0 else model.tau
        else:
            tau = float(duration)
        local = dmp_rollout(model, zero, g_local, duration=tau, dt=dt).positions
        out: FloatArray = y0 + local @ R.T
        return out

    def motion(
        self, action: str, cube_xy: ArrayLike, borderline: LineLike, start: ArrayLike, dt: float
    ) -> ActionMotion:
        """The segments of ``action`` on the cube at ``cube_xy`` from palm position ``start``,
        moving along the line's normal (:func:`~vsl_sp.execution.geometry.action_goals`).

        Raises
        ------
        NotFoundError
            Unknown action.
        SkillError
            A needed sub-action is not learned, or the reach-after would not clear the cube.
        """
        goals = action_goals(action, cube_xy, borderline, self.geometry)
        return self.motion_for(goals, borderline, start, dt)

    def motion_for(
        self, goals: ActionGoals, borderline: LineLike, start: ArrayLike, dt: float
    ) -> ActionMotion:
        """The segments reaching ``goals.reach_goal`` then moving to ``goals.move_goal``.

        ``goals`` may come from :func:`~vsl_sp.execution.geometry.action_goals`
        or from the geometric refinement (:mod:`vsl_sp.execution.refine`: any
        destination and direction, and the clearing ``"slide"``).

        Raises
        ------
        NotFoundError
            Unknown action.
        SkillError
            A needed sub-action is not learned, or the reach would take the hand
            too low over the cube it moves.
        """
        g = self.geometry
        if goals.action not in ACTION_SUB_ACTIONS:
            raise NotFoundError(
                f"no primitive for action {goals.action!r}; known: {sorted(ACTION_SUB_ACTIONS)}"
            )
        reach_sub, move_sub = ACTION_SUB_ACTIONS[goals.action]
        y0 = np.asarray(start, dtype=np.float64).reshape(-1)
        if y0.shape != (3,) or not np.all(np.isfinite(y0)):
            raise InvalidInputError(f"start must be a finite (x, y, z), got {start!r}")
        reach = self.sub_action_trajectory(reach_sub, y0, goals.reach_goal, dt, goals.direction)
        n = unit2(borderline.normal, "borderline normal")
        required = g.table_z + 2.0 * g.cube_half + g.min_clearance + g.hand_depth
        shortfall = clearance_violation(reach, goals.cube_start, n, g, required)
        if shortfall > 0.0:
            raise SkillError(
                f"{reach_sub.value} would take the hand {shortfall * 1e3:.0f} mm too low over "
                f"the cube at ({goals.cube_start[0]:.3f}, {goals.cube_start[1]:.3f})",
                details={"shortfall_m": shortfall, "sub_action": reach_sub.value},
            )
        move = self.sub_action_trajectory(move_sub, reach[-1], goals.move_goal, dt, goals.direction)
        end = move[-1]
        back = end - np.append(goals.direction * g.retreat, 0.0)
        up = np.array([back[0], back[1], max(back[2], g.approach_z)])
        v_free, v_contact = self.speeds.free_speed, self.speeds.contact_speed
        back_s = max(0.1, MIN_JERK_PEAK_RATIO * g.retreat / v_contact)
        up_s = max(0.1, MIN_JERK_PEAK_RATIO * float(up[2] - back[2]) / v_free)
        off_face, lift = min_jerk(end, back, back_s, dt), min_jerk(back, up, up_s, dt)
        retreat = np.concatenate([off_face, lift[1:]])
        return ActionMotion(
            goals=goals,
            segments=(
                MotionSegment(reach_sub.value, reach, dt),
                MotionSegment(move_sub.value, move, dt),
                MotionSegment("retreat", retreat, dt),
            ),
        )

    def trajectory(
        self,
        action: str,
        cube_xy: ArrayLike,
        borderline: LineLike,
        start: ArrayLike,
        dt: float = 0.01,
    ) -> FloatArray:
        """The whole palm trajectory of ``action``, shape (T, 3), world metres every ``dt`` s."""
        return self.motion(action, cube_xy, borderline, start, dt).positions

    # -- storage --------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of everything (geometry, speeds, DMP config, skills)."""
        return {
            "format": FORMAT,
            "geometry": asdict(self.geometry),
            "speeds": asdict(self.speeds),
            "dmp_config": self.dmp_config.to_dict(),
            "skills": {s.value: m.to_dict() for s, m in sorted(self._skills.items())},
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PrimitiveLibrary:
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        InvalidInputError
            Wrong format tag or malformed content.
        """
        if data.get("format") != FORMAT:
            raise InvalidInputError(
                f"not a primitive library (format {data.get('format')!r}, expected {FORMAT!r})"
            )
        try:
            geometry = PrimitiveGeometry(**data["geometry"])
            speeds = MotionSpeeds(**data["speeds"])
            config = DmpConfig.from_dict(data["dmp_config"])
            skills = {SubAction(k): DmpModel.from_dict(v) for k, v in data["skills"].items()}
        except InvalidInputError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidInputError(f"malformed primitive library: {exc!r}") from exc
        return cls(geometry, speeds, config, skills)

    def save(self, path: str | Path) -> Path:
        """Write the library as one JSON document (``*.json``) or a directory of them.

        A directory gets ``library.json`` (geometry, speeds, config) and one
        ``<sub_action>.json`` DMP document per learned sub-action. Returns ``path``.
        """
        p = Path(path)
        data = self.to_dict()
        if p.suffix == ".json":
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(json.dumps(data, indent=1), encoding="utf-8")
            return p
        p.mkdir(parents=True, exist_ok=True)
        skills = data.pop("skills")
        data["skills"] = sorted(skills)
        (p / "library.json").write_text(json.dumps(data, indent=1), encoding="utf-8")
        for name, doc in skills.items():
            (p / f"{name}.json").write_text(json.dumps(doc), encoding="utf-8")
        return p

    @classmethod
    def load(cls, path: str | Path) -> PrimitiveLibrary:
        """Read a library written by :meth:`save` (file or directory).

        Raises
        ------
        NotFoundError
            The path does not exist.
        InvalidInputError
            Unreadable or malformed content.
        """
        p = Path(path)
        if not p.exists():
            raise NotFoundError(f"no primitive library at {p}")
        try:
            if p.is_dir():
                data = json.loads((p / "library.json").read_text(encoding="utf-8"))
                data["skills"] = {
                    name: json.loads((p / f"{name}.json").read_text(encoding="utf-8"))
                    for name in data["skills"]
                }
            else:
                data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError, TypeError) as exc:
            raise InvalidInputError(f"cannot read primitive library {p}: {exc}") from exc
        if not isinstance(data, dict):
            raise InvalidInputError(f"primitive library {p} is not a JSON object")
        return cls.from_dict(data)
