"""Differential inverse kinematics of the palm with mink (joint limits inside the QP).

The solver works on its own kinematic copy of the simulation model (a separate
``MjData``): it integrates the *commanded* joint configuration, which the
position actuators then track in the physics. Tasks:

* primary: the position of the ``palm_contact`` site (orientation cost small:
  the hand tilt is left mostly free, which keeps the wrist inside its range);
* secondary: a posture task pulling every arm joint toward the fixed home pose
  (keeps the solution on the known-good IK branch);
* hard: mink ``ConfigurationLimit`` (joint ranges as QP inequalities, so the arm
  slides along a limit instead of stalling as it would with clipping) and a
  ``DofFreezingTask`` equality on the torso and on every non-arm degree of
  freedom (the cubes' free joints).

Solving: the QP's constraints are a box on the joint step (the limits; the
frozen degrees of freedom are held at zero), so :meth:`PalmIK.step` builds the
same objective as ``mink.solve_ik`` (the frame task's weighted residual with
mink's compiled SE(3) operations, the posture task, the damping) and solves it
with :func:`box_qp`: ``mujoco.mju_boxQP`` finds the joints on a limit, the
free ones are then solved exactly, and a KKT check certifies the optimum; if
it cannot, the QP goes to mink and ``IKSettings.solver`` as before. Half the
control steps of a push or pull have a wrist joint on its limit. Measured
(replaying the 1800 control steps of a scripted push and pull, CPU time,
machine loaded): 280-370 us per IK step with the QP solver, 83 us with the
box solve; the arm's and cube's trajectories agree to 1e-15 m.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from vsl_sp.errors import ExecutionError

try:  # mink's compiled Lie-group operations, as mink.FrameTask itself uses them
    from mink.lie import _lie_ops_c as _lie
except ImportError:  # pragma: no cover - older mink: FrameTask.compute_qp_residual
    _lie = None  # type: ignore[assignment]

#: Joint types with one degree of freedom whose posture error and limit step are plain
#: differences of qpos (the closed form handles only these).
_ONE_DOF = frozenset({int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)})


def palm_toward_robot(tilt_rad: float) -> tuple[tuple[float, ...], ...]:
    """Palm site rotation with the palm facing the robot and the knuckle bar level.

    Parameters
    ----------
    tilt_rad
        How far the palm normal is tilted down from horizontal (the fingers then
        point that far forward from straight down), radians.

    Returns
    -------
    tuple
        Site-to-world rotation, row-major 3x3: columns are the knuckle-bar axis
        (world +y), the palm normal ``(-cos t, 0, -sin t)`` and the hand's
        wrist-ward axis ``(-sin t, 0, cos t)``.
    """
    c, s = float(np.cos(tilt_rad)), float(np.sin(tilt_rad))
    normal = np.array([-c, 0.0, -s])
    up = np.array([-s, 0.0, c])
    rot = np.stack([np.cross(normal, up), normal, up], axis=1)
    return tuple(tuple(float(v) for v in row) for row in rot)


@dataclass(frozen=True)
class IKSettings:
    """Weights and gains of the differential IK.

    Attributes
    ----------
    position_cost
        Weight of the palm position task (per metre of error).
    orientation_cost
        Weight of the palm orientation task (per radian); small, so that the
        hand tilt stays a soft secondary preference (the wrist would run out of
        range if the orientation were enforced).
    posture_cost
        Weight of the posture task toward home (per radian) of the arm joints.
    torso_posture_cost
        Posture weight of the torso joints when they take part in the IK
        (larger: the torso moves only when the arm alone cannot reach).
    lm_damping
        Levenberg-Marquardt damping of the position task.
    damping
        Global damping of the QP (all degrees of freedom).
    limit_gain
        mink ``ConfigurationLimit`` gain in (0, 1].
    solver
        qpsolvers backend name.
    closed_form
        Solve the QP with :func:`box_qp` (the same optimum, certified by a KKT
        check, joint limits included; see the module docstring), falling back
        to the QP solver when the check fails; ``False``: always the QP solver.
    orientation_target
        Palm site rotation (site-to-world, row-major 3x3 as nested tuples) the
        orientation task pulls toward; ``None``: the site rotation at home.
        Default: palm toward the robot, tilted 20 degrees down, knuckle bar level
        (:func:`palm_toward_robot`): a level bar pulls the cube straight instead
        of sliding it sideways, which the home orientation alone (bar inclined
        about 40 degrees) did in a third of the pulls.
    """

    position_cost: float = 3.0
    orientation_cost: float = 0.1
    posture_cost: float = 0.02
    torso_posture_cost: float = 0.1
    lm_damping: float = 1e-3
    damping: float = 1e-5
    limit_gain: float = 0.95
    solver: str = "daqp"
    closed_form: bool = True
    orientation_target: tuple[tuple[float, ...], ...] | None = field(
        default_factory=lambda: palm_toward_robot(np.deg2rad(20.0))
    )


class PalmIK:
    """Differential IK of one site over a chosen set of hinge joints.

    Parameters
    ----------
    model
        The simulation model (shared, read only).
    site
        Name of the controlled site (``"palm_contact"``).
    arm_joints
        Names of the joints the IK may move.
    home
        Home configuration of the arm joints, shape (len(arm_joints),), radians;
        the posture and orientation targets.
    posture_costs
        Posture weight per joint of ``arm_joints``, shape (len(arm_joints),);
        default ``settings.posture_cost`` for all.
    settings
        Weights and gains.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        site: str,
        arm_joints: Sequence[str],
        home: NDArray[np.float64],
        settings: IKSettings | None = None,
        posture_costs: NDArray[np.float64] | None = None,
    ) -> None:
        self.settings = settings or IKSettings()
        self.model = model
        self.site = site
        self.arm_joints = tuple(arm_joints)
        jids = [model.joint(name).id for name in self.arm_joints]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in jids], dtype=np.intp)
        self.dof_adr = np.array([model.jnt_dofadr[j] for j in jids], dtype=np.intp)
        self.lower = np.array([model.jnt_range[j][0] for j in jids])
        self.upper = np.array([model.jnt_range[j][1] for j in jids])
        frozen = sorted(set(range(model.nv)) - {int(d) for d in self.dof_adr})
        self.configuration = mink.Configuration(model)
        self._frame = mink.FrameTask(
            site,
            "site",
            position_cost=self.settings.position_cost,
            orientation_cost=self.settings.orientation_cost,
            lm_damping=self.settings.lm_damping,
        )
        posture_cost = np.zeros(model.nv)
        posture_cost[self.dof_adr] = (
            self.settings.posture_cost if posture_costs is None else np.asarray(posture_costs)
        )
        self._posture = mink.PostureTask(model, cost=posture_cost)
        self._limits = [mink.ConfigurationLimit(model, gain=self.settings.limit_gain)]
        self._constraints = [mink.DofFreezingTask(model, dof_indices=frozen)] if frozen else []
        self._home = np.asarray(home, dtype=np.float64).copy()
        self._home_rotation: mink.SO3 | None = None
        self._free = np.array(sorted(int(d) for d in self.dof_adr), dtype=np.intp)
        self._all_free = bool(np.array_equal(self._free, np.arange(model.nv)))
        self._free_qadr, cost = self._free_joint_data(model, posture_cost)
        self._cost2 = cost * cost
        self._diag = self._cost2 + self.settings.damping
        self._posture_target = np.zeros(len(self._free))
        self._box = _limit_box(model, self._limits[0])
        self._last: NDArray[np.float64] | None = None
        self._site_id = model.site(site).id
        self._jac = np.zeros((6, model.nv))
        self._target = np.zeros(7)  # palm target pose, wxyz_xyz
        self._lo = np.full(model.nv, -mujoco.mjMAXVAL)
        self._hi = np.full(model.nv, mujoco.mjMAXVAL)
        self.solver_calls = 0
        """Control steps whose IK went to the QP solver (closed form off, or its check failed)."""
        self.reset(self.configuration.q, self._home)

    def _free_joint_data(
        self, model: mujoco.MjModel, posture_cost: NDArray[np.float64]
    ) -> tuple[NDArray[np.intp] | None, NDArray[np.float64]]:
        """qpos address and posture weight of every free (IK) degree of freedom.

        The qpos addresses are ``None`` (closed form off) unless every IK joint
        is a hinge or slide, whose posture error is a plain difference.
        """
        jnts = model.dof_jntid[self._free]
        cost = np.asarray(posture_cost, dtype=np.float64)[self._free].copy()
        if not all(int(model.jnt_type[j]) in _ONE_DOF for j in jnts):
            return None, cost
        return np.asarray(model.jnt_qposadr[jnts], dtype=np.intp), cost

    # ------------------------------------------------------------------ state
    def reset(self, qpos: NDArray[np.float64], arm_q: NDArray[np.float64] | None = None) -> None:
        """Set the commanded configuration from a full ``qpos`` (optionally overriding the arm).

        Parameters
        ----------
        qpos
            Full model configuration, shape (nq,).
        arm_q
            Arm joint values, shape (n_arm,), radians; default: those of ``qpos``.
        """
        self._last = None
        q = np.array(qpos, dtype=np.float64)
        if arm_q is not None:
            q[self.qpos_adr] = arm_q
        self.configuration.update(q)
        if self._home_rotation is None:
            home_q = q.copy()
            home_q[self.qpos_adr] = self._home
            self.configuration.update(home_q)
            target = self.settings.orientation_target
            self._home_rotation = (
                self.configuration.get_transform_frame_to_world(self.site, "site").rotation()
                if target is None
                else mink.SO3.from_matrix(np.asarray(target, dtype=np.float64))
            )
            self._posture.set_target(home_q)
            self._target[:4] = self._home_rotation.wxyz
            if self._free_qadr is not None:
                self._posture_target = home_q[self._free_qadr].copy()
            self.configuration.update(q)

    @property
    def arm_q(self) -> NDArray[np.float64]:
        """Commanded arm joint values, shape (n_arm,), radians."""
        return self.configuration.data.qpos[self.qpos_adr].copy()

    def site_position(self) -> NDArray[np.float64]:
        """Site position of the commanded configuration, shape (3,), world metres."""
        return self.configuration.data.site(self.site).xpos.copy()

    # ------------------------------------------------------------------- step
    def step(self, target: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
        """One IK step toward ``target``; returns the new commanded arm joints.

        Parameters
        ----------
        target
            Desired site position, shape (3,), world metres.
        dt
            Control period, seconds (the step's integration time).

        Returns
        -------
        numpy.ndarray
            Shape (n_arm,), radians, inside the joint limits.

        Raises
        ------
        ExecutionError
            If the QP has no solution.
        """
        assert self._home_rotation is not None
        self._target[4:] = target
        v = self._closed_form(dt) if self.settings.closed_form else None
        if v is None:
            self._frame.set_target(mink.SE3(self._target.copy()))
            v = self._solve_qp(dt)
        self.configuration.integrate_inplace(v, dt)
        return self.arm_q

    def _closed_form(self, dt: float) -> NDArray[np.float64] | None:
        """The QP's solution by :func:`box_qp`, or ``None`` (then the QP solver runs).

        Objective as ``mink.solve_ik`` builds it: ``H = W^T W + (damping + mu) I``
        and ``c = -W^T e`` with ``W, e`` the stacked cost-weighted task Jacobians
        and errors; here over the free degrees of freedom only (the frozen ones
        are held at zero by the equality constraints), with the joint-limit box
        of ``mink.ConfigurationLimit``, solved by :func:`box_qp` warm-started
        from the previous step's active bounds.
        """
        if self._free_qadr is None or self._box is None:
            return None
        w_frame, e_frame, mu = self._frame_residual()
        q = self.configuration.data.qpos
        jac = w_frame if self._all_free else w_frame[:, self._free]
        h = jac.T @ jac
        h.flat[:: len(self._free) + 1] += self._diag + mu  # mink: damping + LM terms
        c = jac.T @ e_frame + self._cost2 * (self._posture_target - q[self._free_qadr])
        lower, upper, qadr, dofs = self._box
        gain = self.settings.limit_gain
        q_lim = q[qadr]
        lo, hi = self._lo, self._hi
        lo[dofs] = gain * (lower - q_lim)  # as mink.ConfigurationLimit writes them
        hi[dofs] = gain * (upper - q_lim)
        dq = box_qp(h, c, lo[self._free], hi[self._free], self._last)
        if dq is None:
            return None
        self._last = dq
        if self._all_free:
            return dq / dt
        step = np.zeros(self.model.nv)
        step[self._free] = dq
        return step / dt

    def _frame_residual(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """``mink.FrameTask.compute_qp_residual`` toward ``self._target``, the same operations.

        Cost-weighted Jacobian ``W`` (6, nv), cost-weighted error ``e`` (6,) and the
        Levenberg-Marquardt term; computed with mink's compiled SE(3) operations
        directly (mink's own method adds Python layers that cost more than the maths).
        """
        cfg = self.configuration
        if _lie is None:
            self._frame.set_target(mink.SE3(self._target.copy()))
            w, e, mu = self._frame.compute_qp_residual(cfg)
            return w, e, float(mu)
        data = cfg.data
        xmat = data.site_xmat[self._site_id]
        frame = _lie.xmat_xpos_to_wxyz_xyz(xmat, data.site_xpos[self._site_id])
        jac = self._jac
        mujoco.mj_jacSite(self.model, data, jac[:3], jac[3:], self._site_id)
        body_jac = _lie.se3_rotation_adjoint_from_xmat(xmat) @ jac
        error = _lie.se3_rminus(self._target, frame)
        jacobian = -_lie.se3_jlog(_lie.se3_inverse_multiply(self._target, frame)) @ body_jac
        task = self._frame
        weighted_error = task.cost * (-task.gain * error)
        weighted_jacobian = task.cost[:, None] * jacobian
        return (
            weighted_jacobian,
            weighted_error,
            task.lm_damping * float(weighted_error @ weighted_error),
        )

    def _solve_qp(self, dt: float) -> NDArray[np.float64]:
        """The QP through ``mink.solve_ik`` (joint limits as inequalities)."""
        self.solver_calls += 1
        try:
            v = mink.solve_ik(
                self.configuration,
                [self._frame, self._posture],
                dt,
                self.settings.solver,
                damping=self.settings.damping,
                limits=self._limits,
                constraints=self._constraints,
            )
        except mink.NoSolutionFound as exc:
            raise ExecutionError(f"differential IK found no solution: {exc}") from exc
        return np.asarray(v, dtype=np.float64)


def box_qp(
    h: NDArray[np.float64],
    c: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    x0: NDArray[np.float64] | None = None,
    tol: float = 1e-9,
) -> NDArray[np.float64] | None:
    """Minimize ``x^T h x / 2 - c^T x`` subject to ``lower <= x <= upper``, exactly.

    ``mujoco.mju_boxQP`` (projected Newton, in C) finds which variables sit at
    a bound; it stops at a tolerance of about 1e-6, so the free variables are
    then solved exactly from the reduced system ``h_FF x_F = c_F - h_FA x_A``
    with the Cholesky factor it returns. The result is accepted only if it
    meets the KKT conditions (free variables inside their bounds with zero
    gradient, bound ones with the gradient pushing outward, within ``tol``:
    ``x == clip(x - grad, lower, upper)``), which for a strictly convex QP make
    it the unique solution.

    Parameters
    ----------
    h
        Shape (n, n), symmetric positive definite.
    c
        Shape (n,).
    lower, upper
        Shape (n,), finite, ``lower <= upper``.
    x0
        Warm start, shape (n,) (e.g. the previous control step's solution).
    tol
        KKT tolerance.

    Returns
    -------
    numpy.ndarray or None
        The solution, shape (n,); ``None`` when the KKT check fails.

    >>> box_qp(np.eye(2), np.array([2.0, -0.5]), -np.ones(2), np.ones(2)).tolist()
    [1.0, -0.5]
    """
    n = len(c)
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=np.float64)
    chol = np.zeros(n * (n + 7))
    free = np.zeros(n, dtype=np.int32)
    n_free = mujoco.mju_boxQP(x, chol, free, h, -c, lower, upper)
    if n_free < 0:
        return None
    if n_free == n:
        mujoco.mju_cholSolve(x, chol[: n * n].reshape(n, n), c)
    elif n_free > 0:
        f = free[:n_free].astype(np.intp)
        bound = np.ones(n, dtype=bool)
        bound[f] = False
        x_f = np.empty(n_free)
        rhs = c[f] - h[f][:, bound] @ x[bound]
        mujoco.mju_cholSolve(x_f, chol[: n_free * n_free].reshape(n_free, n_free), rhs)
        x[f] = x_f
    # KKT for a box: x is a fixed point of the projected gradient step
    # (free: zero gradient; at a bound: the gradient points out of the box)
    grad = h @ x - c
    ok = float(np.abs(np.minimum(np.maximum(x - grad, lower), upper) - x).max()) <= tol
    return x if ok else None


def _limit_box(
    model: mujoco.MjModel, limit: mink.ConfigurationLimit
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp], NDArray[np.intp]] | None:
    """Joint-limit box of the QP: ``(lower, upper, qpos address, dof address)``.

    Each limited joint bounds its step ``dq`` to ``gain (lower - q) <= dq <=
    gain (upper - q)`` (``mink.ConfigurationLimit``). ``None`` when a limited
    joint is not a hinge or slide (the QP solver then always runs).
    """
    dofs = np.asarray(limit.indices, dtype=np.intp)
    jnts = model.dof_jntid[dofs]
    if not all(int(model.jnt_type[j]) in _ONE_DOF for j in jnts):
        return None
    qadr = np.asarray(model.jnt_qposadr[jnts], dtype=np.intp)
    lower = np.asarray(limit.lower[qadr], dtype=np.float64)
    upper = np.asarray(limit.upper[qadr], dtype=np.float64)
    return lower, upper, qadr, dofs
