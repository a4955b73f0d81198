"""Kinesthetic teaching in the simulator: a scripted tutor guides the hand, the arm records.

A human teaching the iCub by kinesthetic guidance moves the compliant hand
along smooth, slightly different paths each time (paper Section 5.2, Fig.
18-19). Here a scripted tutor produces such paths for the four sub-actions
and the arm is driven along them through its own differential IK and
physics; what is **recorded is the palm trajectory the arm actually went
through** (``SimRobot.last_trace``), sampled at the control rate (100 Hz).
These recordings are what the DMPs learn from.

Variation between demonstrations (all drawn from the seeded generator):

* start pose: the reach starts from home displaced by up to
  ``start_spread`` in x and y and ``start_spread / 2`` in z;
* cube position: a fresh scene per demonstration (cube in the zone the
  action starts from, random line offset and tilt by default);
* speed: each demonstration is ``speed_scale`` in ``[0.75, 1.3]`` times the
  nominal peak speed (0.25 m/s free, 0.08 m/s in contact);
* shape: via points jittered by a few millimetres, approach height by up
  to 1 cm, and a lateral bow of the move of up to 4 mm;
* noise: a slow smooth tremor (Gaussian-filtered, ~1 Hz) of 1 mm rms,
  tapered to zero at both ends.

The tutor's path is a cubic spline through its via points (no stops
between them, unlike the scripted reference motions of :mod:`sim.arm`),
traversed with a minimum-jerk time law: a bell-shaped speed profile.
Push demonstrations record reach-before then move-forward on the same cube
(the move really pushes it); pull demonstrations record reach-after then
move-backward.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from sim.arm import (
    Action,
    ContactGeometry,
    SimRobot,
    SubAction,
    min_jerk_profile,
    retreat_vias,
    sub_action_vias,
    via_point_path,
)
from sim.arm._corridor import corridor_geometry
from sim.scene import (
    CUBE_HALF_M,
    MAX_BORDERLINE_OFFSET_M,
    MAX_BORDERLINE_TILT_DEG,
    REACHABLE_AREA,
    TABLE_Z,
    ObjectSpec,
    SceneSpec,
)
from sim.simulator import Simulator
from vsl_sp.errors import InvalidInputError
from vsl_sp.execution.geometry import ActionGoals
from vsl_sp.execution.min_jerk import MIN_JERK_PEAK_RATIO
from vsl_sp.execution.primitives import ACTION_SUB_ACTIONS
from vsl_sp.execution.refine import motion_goals
from vsl_sp.symbols import Zone
from vsl_sp.table_line import TableLine

__all__ = [
    "Recording",
    "TutorStyle",
    "human_path",
    "record_demonstrations",
    "smooth_noise",
    "teach",
]

SceneSource = Callable[[np.random.Generator], Simulator] | SceneSpec | None
"""Where demonstrations happen: a factory ``rng -> Simulator``, a spec whose first
cube in the right zone is used (re-seeded per demonstration), or ``None`` for a
random one-cube scene with a random line offset and tilt."""


@dataclass(frozen=True)
class Recording:
    """One recorded sub-action demonstration.

    Attributes
    ----------
    sub_action
        Which sub-action was demonstrated.
    dt
        Sample period, seconds (the robot's control period).
    positions
        Actual palm contact-point positions, shape (T, 3), world metres; row 0
        is where the hand was when the demonstration started.
    cube_xy
        Centre of the demonstrated cube at the start of the sub-action, world metres.
    start
        ``positions[0]`` as a tuple, world metres.
    """

    sub_action: SubAction
    dt: float
    positions: NDArray[np.float64]
    cube_xy: tuple[float, float]
    start: tuple[float, float, float]

    @property
    def goal(self) -> NDArray[np.float64]:
        """Last recorded position, shape (3,), metres."""
        return np.asarray(self.positions[-1], dtype=np.float64)

    @property
    def duration_s(self) -> float:
        """``(T - 1) * dt``, seconds."""
        return (len(self.positions) - 1) * self.dt


@dataclass(frozen=True)
class TutorStyle:
    """How much demonstrations vary (metres, seconds, unitless scales).

    Attributes
    ----------
    start_spread
        Half-range of the start offset from the home palm point in x and y
        (half of it in z), metres.
    speed_range
        Range of the per-demonstration speed scale.
    via_jitter
        Standard deviation of the via-point jitter, metres.
    height_jitter
        Half-range of the approach-height variation, metres.
    bow
        Half-range of the lateral bow of the moves, metres.
    tremor
        RMS of the smooth tremor noise, metres.
    """

    start_spread: float = 0.05
    speed_range: tuple[float, float] = (0.75, 1.3)
    via_jitter: float = 0.003
    height_jitter: float = 0.01
    bow: float = 0.004
    tremor: float = 0.001


def smooth_noise(
    n: int, rms: float, rng: np.random.Generator, width: int = 12
) -> NDArray[np.float64]:
    """Smooth 3-D noise, shape (n, 3), tapered to zero at both ends, metres.

    White Gaussian noise filtered by a Gaussian kernel of standard deviation
    ``width`` samples (a slow, ~1 Hz tremor at 100 Hz), rescaled to ``rms``
    overall, multiplied by ``sin(pi t)`` so that the start and the end of the
    trajectory are unchanged.
    """
    if n < 2:
        return np.zeros((max(n, 0), 3))
    half = 3 * width
    window = 2 * half + 1
    white = rng.standard_normal((n + window - 1, 3))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / width) ** 2)
    kernel /= kernel.sum()
    smooth = np.stack([np.convolve(white[:, k], kernel, mode="valid") for k in range(3)], 1)
    smooth *= rms / max(float(smooth.std()), 1e-12)
    return np.asarray(smooth * np.sin(np.linspace(0.0, np.pi, n))[:, None])


def human_path(
    points: Sequence[NDArray[np.float64]], peak_speed: float, dt: float
) -> NDArray[np.float64]:
    """A smooth path through ``points`` with a bell-shaped speed profile.

    Parameters
    ----------
    points
        Via points, at least two, each shape (3,), world metres; the first is
        the start.
    peak_speed
        Approximate peak speed, m/s (duration ``1.875 * length / peak_speed``).
    dt
        Sample period, seconds.

    Returns
    -------
    numpy.ndarray
        Shape (T, 3): a natural cubic spline through the points (chord-length
        parameter, so its speed along the parameter is about 1) traversed with
        a minimum-jerk time law; row 0 is the start, the last row the last point.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise InvalidInputError("human_path needs at least two 3-D points")
    chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([[True], chord > 1e-6])
    pts = pts[keep]
    if len(pts) < 2:
        return pts[:1].copy()
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    spline = CubicSpline(u, pts, axis=0, bc_type="natural")
    dense = spline(np.linspace(0.0, u[-1], 400))
    length = float(np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1)))
    n = max(2, round(MIN_JERK_PEAK_RATIO * length / peak_speed / dt))
    s = np.concatenate([[0.0], min_jerk_profile(n)])
    return np.asarray(spline(s * u[-1]))


def _default_scene(zone: Zone) -> Callable[[np.random.Generator], Simulator]:
    def build(rng: np.random.Generator) -> Simulator:
        return Simulator(
            SceneSpec(
                (ObjectSpec("red", zone),),
                seed=int(rng.integers(1 << 31)),
                borderline_offset=float(rng.uniform(-1, 1) * MAX_BORDERLINE_OFFSET_M),
                borderline_tilt_deg=float(rng.uniform(-1, 1) * MAX_BORDERLINE_TILT_DEG),
            )
        )

    return build


def _slide_scene(rng: np.random.Generator) -> Simulator:
    """A one-cube scene for a slide demonstration: the cube in either zone, away from the
    reachable area's sides so the hand fits beside it on either side."""
    line = float(rng.uniform(-1, 1) * MAX_BORDERLINE_OFFSET_M)
    zone = Zone.FAR if rng.random() < 0.5 else Zone.NEAR
    base = 0.15 + line
    x = base + (1.0 if zone is Zone.FAR else -1.0) * float(rng.uniform(0.07, 0.11))
    y = float(rng.uniform(REACHABLE_AREA.y_min + 0.1, REACHABLE_AREA.y_max - 0.1))
    return Simulator(
        SceneSpec(
            (ObjectSpec("red", zone, x, y),),
            seed=int(rng.integers(1 << 31)),
            borderline_offset=line,
        )
    )


def _scene_factory(source: SceneSource, zone: Zone) -> Callable[[np.random.Generator], Simulator]:
    if source is None:
        return _default_scene(zone)
    if isinstance(source, SceneSpec):
        spec = source

        def from_spec(rng: np.random.Generator) -> Simulator:
            return Simulator(
                SceneSpec(
                    spec.objects,
                    seed=int(rng.integers(1 << 31)),
                    borderline_offset=spec.borderline_offset,
                    borderline_tilt_deg=spec.borderline_tilt_deg,
                    light_scale=spec.light_scale,
                )
            )

        return from_spec
    return source


def _tutor_points(
    sub: SubAction,
    start: NDArray[np.float64],
    cube_xy: NDArray[np.float64],
    line: TableLine,
    geo: ContactGeometry,
    style: TutorStyle,
    rng: np.random.Generator,
    slide: ActionGoals | None = None,
) -> tuple[list[NDArray[np.float64]], float]:
    """Jittered via points (start first) and peak speed of one tutor demonstration."""
    vias, speeds = sub_action_vias(sub, cube_xy, line, geo, slide)
    scale = float(rng.uniform(*style.speed_range))
    if sub.in_contact:
        goal = vias[-1]
        u = goal - start
        side = np.array([-u[1], u[0], 0.0]) / max(float(np.hypot(u[0], u[1])), 1e-9)
        mid = start + 0.5 * u + side * float(rng.uniform(-style.bow, style.bow))
        return [start, mid, goal], speeds[-1] * scale
    lift = float(rng.uniform(-style.height_jitter, style.height_jitter))
    points = [start]
    for v in vias[:-1]:  # free-space via points: jitter and raise/lower together
        p = v + rng.normal(0.0, style.via_jitter, 3)
        p[2] = v[2] + max(lift, -0.5 * style.height_jitter)
        points.append(p)
    final = vias[-1]
    # a point above the contact point, so the hand comes down vertically behind/beyond the cube
    above = final.copy()
    above[2] = final[2] + 0.5 * (points[-1][2] - final[2])
    points += [above, final]
    return points, speeds[0] * scale


def _slide_goals(
    sim: Simulator, cube_xy: NDArray[np.float64], geo: ContactGeometry, rng: np.random.Generator
) -> ActionGoals:
    """A random slide along the line of the cube at ``cube_xy``: 3-8 cm, toward the side with
    room (the cube stays in the reachable area)."""
    line = sim.borderline
    along = np.array([-line.normal[1], line.normal[0]])
    room = REACHABLE_AREA.y_max - cube_xy[1], cube_xy[1] - REACHABLE_AREA.y_min
    way = 1.0 if room[0] > room[1] else -1.0
    if along[1] < 0:
        way = -way
    target = cube_xy + way * float(rng.uniform(0.03, 0.08)) * along
    return motion_goals("slide", cube_xy, target, geo, corridor_geometry(sim.model, primitive=geo))


def _demonstrate(
    sim: Simulator,
    robot: SimRobot,
    action: Action | str,
    geo: ContactGeometry,
    style: TutorStyle,
    rng: np.random.Generator,
) -> list[Recording]:
    """One push, pull or slide demonstration: its two recordings (reach, move)."""
    slide = action == "slide"
    zone = Zone.NEAR if action == "push" else Zone.FAR
    poses = sim.cube_poses()
    names = [n for n, p in poses.items() if p.zone is zone or (slide and p.zone is not None)]
    if not names:
        raise InvalidInputError(f"the demonstration scene has no cube in the {zone.value} zone")
    cube_xy = np.asarray(poses[names[0]].position[:2], dtype=np.float64)
    line = sim.borderline
    spread = style.start_spread
    offset = rng.uniform(-spread, spread, 3) * np.array([1.0, 1.0, 0.5])
    robot.move_to(robot.palm_position() + offset)  # the tutor takes the hand (not recorded)
    goals = _slide_goals(sim, cube_xy, geo, rng) if slide else None
    out = []
    for sub in ACTION_SUB_ACTIONS[str(action)]:
        start = robot.palm_position()
        points, speed = _tutor_points(sub, start, cube_xy, line, geo, style, rng, goals)
        path = human_path(points, speed, robot.control_dt)
        path = path + smooth_noise(len(path), style.tremor, rng)
        robot.follow(path, robot.control_dt)
        out.append(
            Recording(
                sub_action=sub,
                dt=robot.control_dt,
                positions=robot.last_trace.copy(),
                cube_xy=(float(cube_xy[0]), float(cube_xy[1])),
                start=(float(start[0]), float(start[1]), float(start[2])),
            )
        )
    if goals is not None:
        palm = robot.palm_position()
        back = palm - np.append(goals.direction * geo.retreat, 0.0)
        vias, speeds = (
            [back, np.array([back[0], back[1], geo.approach_z])],
            [
                geo.contact_speed,
                geo.free_speed,
            ],
        )
    else:
        vias, speeds = retreat_vias(Action(action), robot.palm_position(), line, geo)
    robot.follow(via_point_path(robot.palm_position(), vias, speeds, robot.control_dt), 0.01)
    return out


def record_demonstrations(
    scene: SceneSource,
    sub_action: SubAction | str,
    n: int,
    rng: np.random.Generator,
    *,
    style: TutorStyle | None = None,
    geometry: ContactGeometry | None = None,
) -> list[Recording]:
    """Record ``n`` kinesthetic demonstrations of one sub-action.

    Parameters
    ----------
    scene
        Where to demonstrate (see :data:`SceneSource`); one fresh scene per
        demonstration.
    sub_action
        Which sub-action's recordings to return. The moves are recorded after
        their reach on the same cube (so the move starts in contact position).
    n
        Number of demonstrations.
    rng
        The only source of randomness.
    style, geometry
        Tutor variation and contact geometry (defaults if ``None``).

    Returns
    -------
    list of Recording
        ``n`` recordings of ``sub_action``.
    """
    sub = SubAction(sub_action)
    action = next(a for a, subs in ACTION_SUB_ACTIONS.items() if sub in subs)
    index = ACTION_SUB_ACTIONS[action].index(sub)
    return [r[index] for r in _record_actions(scene, action, n, rng, style, geometry)]


def _record_actions(
    scene: SceneSource,
    action: Action | str,
    n: int,
    rng: np.random.Generator,
    style: TutorStyle | None,
    geometry: ContactGeometry | None,
) -> list[list[Recording]]:
    if n < 0:
        raise InvalidInputError(f"number of demonstrations must be >= 0, got {n}")
    zone = Zone.NEAR if action == "push" else Zone.FAR
    factory = _slide_scene if scene is None and action == "slide" else _scene_factory(scene, zone)
    geo = geometry or ContactGeometry(cube_half=CUBE_HALF_M, table_z=TABLE_Z)
    sty = style or TutorStyle()
    out = []
    for _ in range(n):
        with factory(rng) as sim:
            robot = SimRobot(sim)
            out.append(_demonstrate(sim, robot, action, geo, sty, rng))
    return out


def teach(
    n_per_skill: int,
    seed: int,
    *,
    scene: SceneSource = None,
    style: TutorStyle | None = None,
) -> dict[str, list[Recording]]:
    """Kinesthetic demonstrations of all four sub-actions.

    Parameters
    ----------
    n_per_skill
        Demonstrations per action (each push demonstration yields one
        reach-before and one move-forward recording, each pull one reach-after
        and one move-backward).
    seed
        Seed of the tutor's random generator.
    scene, style
        See :func:`record_demonstrations`.

    Returns
    -------
    dict
        Sub-action name (``"reach_before"``, ``"move_forward"``,
        ``"reach_after"``, ``"move_backward"``) -> its ``n_per_skill`` recordings.
    """
    rng = np.random.default_rng(seed)
    actions = ("push", "pull", "slide")
    out: dict[str, list[Recording]] = {s.value: [] for a in actions for s in ACTION_SUB_ACTIONS[a]}
    for action in actions:
        for pair in _record_actions(scene, action, n_per_skill, rng, style, None):
            for rec in pair:
                out[rec.sub_action.value].append(rec)
    return out
